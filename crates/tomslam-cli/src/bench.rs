//! `tomslam bench`: speed of the EKF, of the planner's prediction, of a whole default
//! mission, and the cost per scan of each SLAM back end (EKF, smoother) on `paper`.

use anyhow::Result;
use clap::Args;
use std::time::Instant;
use tomslam::control::Hysteresis;
use tomslam::ekf::EkfSlam;
use tomslam::mission::{RunOptions, run_mission};
use tomslam::plan::{PlanState, PriorMap};
use tomslam::scenario::{Backend, Scenario};
use tomslam::sim::{TrueRobot, scan};

/// Options of `tomslam bench`.
#[derive(Args)]
pub struct BenchArgs {
    /// What to measure; without it, the EKF and one default mission.
    #[command(subcommand)]
    pub what: Option<BenchWhat>,
    /// Repetitions of the default mission (the median is reported).
    #[arg(long, default_value_t = 10)]
    pub repeat: usize,
}

/// Optional benchmark targets.
#[derive(clap::Subcommand)]
pub enum BenchWhat {
    /// Certified solve times for the paper preset on the default grid (2000 × 209) and at
    /// 100×100, 1000×1000 and 4000×1000.
    Solve,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median wall time (s) of `repeat` missions over seeds `0..repeat`, and the simulated time
/// of the last one (s).
fn time_mission(
    scenario: &Scenario,
    repeat: usize,
    make: impl Fn() -> Result<Box<dyn tomslam::control::Controller>>,
) -> Result<(f64, f64)> {
    let mut times = Vec::new();
    let mut sim_time = 0.0;
    for seed in 0..repeat as u64 {
        let mut c = make()?;
        let t0 = Instant::now();
        let log = run_mission(
            scenario,
            c.as_mut(),
            &RunOptions {
                seed,
                record_scans: true,
                ..RunOptions::default()
            },
        )?;
        times.push(t0.elapsed().as_secs_f64());
        sim_time = log.steps.last().map_or(0.0, |s| s.time_s);
    }
    Ok((median(times), sim_time))
}

/// Median wall time (µs) of one predicted `fwd15` action (15 s) from halfway down the
/// corridor (six `fwd15` from the start, prior map), with [`PlanState::after`] and with the
/// plain per-tick recursion [`PlanState::after_per_tick`], alternating; and the state size.
fn time_prediction(scenario: &Scenario, rounds: usize) -> Result<(f64, f64, usize)> {
    let fwd15 = scenario
        .action_index("fwd15")
        .ok_or_else(|| anyhow::anyhow!("scenario {} has no fwd15", scenario.name))?;
    let mut mid = PlanState::start(scenario)?;
    for _ in 0..6 {
        mid = mid.after(scenario, fwd15, PriorMap::Scenario)?;
    }
    let (mut fast, mut plain) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        let t0 = Instant::now();
        std::hint::black_box(mid.after(scenario, fwd15, PriorMap::Scenario)?);
        fast.push(t0.elapsed().as_secs_f64() * 1e6);
        let t0 = Instant::now();
        std::hint::black_box(mid.after_per_tick(scenario, fwd15, PriorMap::Scenario)?);
        plain.push(t0.elapsed().as_secs_f64() * 1e6);
    }
    Ok((median(fast), median(plain), mid.filter.covariance().nrows()))
}

/// Runs `tomslam bench`.
pub fn run(args: &BenchArgs) -> Result<()> {
    anyhow::ensure!(
        (1..=1000).contains(&args.repeat),
        "--repeat {}: give between 1 and 1000 repetitions",
        args.repeat
    );
    if let Some(BenchWhat::Solve) = args.what {
        return crate::solve::bench_solve();
    }
    use rand::SeedableRng;
    let scenario = Scenario::corridor();
    // EKF scans per second: one scan period (predictions + one update) with all landmarks
    // mapped, driving slowly along the corridor.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let start = scenario.path.point_at(0.0);
    let pose = tomslam::geometry::Pose2::new(start.x, start.y, 0.0);
    let mut robot = TrueRobot { pose };
    let mut ekf = EkfSlam::new(pose, nalgebra::Matrix3::zeros());
    let dt = scenario.robot.dt_s;
    let per_scan = (scenario.sensor.period_s / dt).round() as usize;
    let n_scans = 3000;
    let t0 = Instant::now();
    for _ in 0..n_scans {
        for _ in 0..per_scan {
            robot.step(0.05, 0.0, dt, &scenario.robot.noise, &mut rng);
            ekf.predict(0.05, 0.0, dt, &scenario.robot.noise);
        }
        let obs = scan(&scenario.world, &robot.pose, &scenario.sensor, &mut rng);
        ekf.update(&obs, &scenario.sensor, scenario.association)?;
    }
    let scan_s = t0.elapsed().as_secs_f64();
    say!(
        "EKF: {:.0} scans/s ({} predictions + 1 update each, {} landmarks mapped)",
        n_scans as f64 / scan_s,
        per_scan,
        ekf.landmark_count()
    );
    for scenario in [Scenario::paper(), Scenario::corridor()] {
        let (fast, plain, n) = time_prediction(&scenario, 400)?;
        say!(
            "planner prediction on {}: {fast:.0} µs per predicted 15 s action from midway (state of {n}; the per-tick recursion {plain:.0} µs, {:.2}× slower)",
            scenario.name,
            plain / fast
        );
    }
    let repeat = args.repeat;
    let (wall, sim_time) = time_mission(&scenario, repeat, || {
        Ok(Box::new(Hysteresis::paper(&scenario.actions)?))
    })?;
    say!(
        "default mission (paper heuristic, {sim_time:.0} s simulated): median wall time {:.1} ms over {repeat} runs",
        wall * 1e3
    );
    // A fixed 1422 s mission (forward, back, forward at 5 cm/s), the length of the paper's
    // heuristic run, so the figure does not depend on how quickly a controller finishes.
    let (wall, sim_time) = time_mission(&scenario, repeat, || {
        Ok(Box::new(tomslam::control::Script::parse(
            "fwd5*30,rotate,back5*30,rotate,fwd5*30",
            &scenario.actions,
        )?))
    })?;
    say!(
        "fixed mission ({sim_time:.0} s simulated, all scans recorded): median wall time {:.1} ms, {:.0}× faster than real time",
        wall * 1e3,
        sim_time / wall
    );
    bench_backends(repeat.min(3))
}

/// Cost per scan of each SLAM back end on `paper`: the paper's heuristic driven to the
/// scenario's time limit or the destination, median over `repeat` seeds.
fn bench_backends(repeat: usize) -> Result<()> {
    for backend in [Backend::Ekf, Backend::Smoother] {
        let mut scenario = Scenario::paper();
        scenario.filter.backend = backend;
        let mut per_scan = Vec::new();
        let mut scans = 0;
        for seed in 1..=repeat as u64 {
            let mut c = Hysteresis::paper(&scenario.actions)?;
            let t0 = Instant::now();
            let log = run_mission(
                &scenario,
                &mut c,
                &RunOptions {
                    seed,
                    record_scans: true,
                    ..RunOptions::default()
                },
            )?;
            let wall = t0.elapsed().as_secs_f64();
            scans = log.scans.len().max(1);
            per_scan.push(wall / scans as f64);
        }
        say!(
            "{backend} on paper (paper heuristic, {scans} scans in the last run): median {:.0} µs per scan over {repeat} runs",
            median(per_scan) * 1e6
        );
    }
    Ok(())
}
