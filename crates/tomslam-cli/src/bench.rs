//! `tomslam bench`: speed of the EKF, of the planner's prediction, of a whole default
//! mission, and the cost per scan of each SLAM back end (EKF, smoother) on `paper`.

use anyhow::Result;
use clap::Args;
use std::time::Instant;
use tomslam::control::Hysteresis;
use tomslam::ekf::EkfSlam;
use tomslam::mission::{RunOptions, run_mission};
use tomslam::plan::{PlanState, PriorMap, Recursion};
use tomslam::scenario::{Backend, Scenario};
use tomslam::sim::{TrueRobot, scan};

/// Options of `tomslam bench`.
#[derive(Args)]
pub struct BenchArgs {
    /// What to measure; without it, the EKF and one default mission.
    #[command(subcommand)]
    pub what: Option<BenchWhat>,
    /// Repetitions of the default mission, or of each mission of `bench map` (the median is
    /// reported).
    #[arg(long, default_value_t = 10, global = true)]
    pub repeat: usize,
}

/// Optional benchmark targets.
#[derive(clap::Subcommand)]
pub enum BenchWhat {
    /// Certified solve times for the paper preset on the default grid (2000 × 209) and at
    /// 100×100, 1000×1000 and 4000×1000.
    Solve,
    /// A mission on an occupancy grid against the same mission among wall segments: the
    /// embedded corridor, and the corridor with its walls drawn into a 5 cm grid instead
    /// (line of sight through the grid's cells), the same fixed script, alternating.
    Map,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// One mission recording its scans, and its wall time (s).
fn timed_run(
    scenario: &Scenario,
    controller: &mut dyn tomslam::control::Controller,
    seed: u64,
) -> Result<(f64, tomslam::mission::MissionLog)> {
    let t0 = Instant::now();
    let log = run_mission(
        scenario,
        controller,
        &RunOptions {
            seed,
            record_scans: true,
            ..RunOptions::default()
        },
    )?;
    Ok((t0.elapsed().as_secs_f64(), log))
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
        let (wall, log) = timed_run(scenario, make()?.as_mut(), seed)?;
        times.push(wall);
        sim_time = log.steps.last().map_or(0.0, |s| s.time_s);
    }
    Ok((median(times), sim_time))
}

/// Median wall times (µs) of one predicted `fwd15` action (15 s) from halfway down the
/// corridor (six `fwd15` from the start, prior map): with [`PlanState::after`] (the
/// information form), in covariance form and with the plain per-tick recursion
/// [`PlanState::after_per_tick`], in turn; and the state size.
fn time_prediction(scenario: &Scenario, rounds: usize) -> Result<([f64; 3], usize)> {
    let fwd15 = scenario
        .action_index("fwd15")
        .ok_or_else(|| anyhow::anyhow!("scenario {} has no fwd15", scenario.name))?;
    let mut mid = PlanState::start(scenario)?;
    for _ in 0..6 {
        mid = mid.after(scenario, fwd15, PriorMap::Scenario)?;
    }
    let mut times: [Vec<f64>; 3] = Default::default();
    for _ in 0..rounds {
        let t0 = Instant::now();
        std::hint::black_box(mid.after(scenario, fwd15, PriorMap::Scenario)?);
        times[0].push(t0.elapsed().as_secs_f64() * 1e6);
        let t0 = Instant::now();
        std::hint::black_box(mid.after_in(
            scenario,
            fwd15,
            PriorMap::Scenario,
            Recursion::Covariance,
        )?);
        times[1].push(t0.elapsed().as_secs_f64() * 1e6);
        let t0 = Instant::now();
        std::hint::black_box(mid.after_per_tick(scenario, fwd15, PriorMap::Scenario)?);
        times[2].push(t0.elapsed().as_secs_f64() * 1e6);
    }
    let [a, b, c] = times;
    Ok((
        [median(a), median(b), median(c)],
        mid.filter.covariance().nrows(),
    ))
}

/// Runs `tomslam bench`.
pub fn run(args: &BenchArgs) -> Result<()> {
    anyhow::ensure!(
        (1..=1000).contains(&args.repeat),
        "--repeat {}: give between 1 and 1000 repetitions",
        args.repeat
    );
    match args.what {
        Some(BenchWhat::Solve) => return crate::solve::bench_solve(),
        Some(BenchWhat::Map) => return bench_map(args.repeat),
        None => {}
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
        let ([fast, covariance, plain], n) = time_prediction(&scenario, 400)?;
        say!(
            "planner prediction on {}: {fast:.0} µs per predicted 15 s action from midway (state of {n}; in covariance form {covariance:.0} µs, {:.2}× slower; the per-tick recursion {plain:.0} µs, {:.2}× slower)",
            scenario.name,
            covariance / fast,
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
            let (wall, log) = timed_run(&scenario, &mut c, seed)?;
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

/// The corridor with its walls drawn into an occupancy grid of 5 cm cells and no wall
/// segments: every cell a wall passes through (sampled every quarter cell) is occupied, the
/// rest of the grid, a margin of 0.5 m around the walls, free.
fn corridor_on_a_grid() -> Result<Scenario> {
    use tomslam::world::{Cell, MapFrame, OccupancyGrid};
    let mut scenario = Scenario::corridor();
    let resolution = 0.05;
    let (mut lo, mut hi) = (
        nalgebra::Point2::new(f64::INFINITY, f64::INFINITY),
        nalgebra::Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for w in &scenario.world.walls {
        for p in [w.a, w.b] {
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
    }
    let frame = MapFrame {
        resolution_m: resolution,
        origin_x_m: lo.x - 0.5,
        origin_y_m: lo.y - 0.5,
        yaw_rad: 0.0,
    };
    let width = ((hi.x - lo.x + 1.0) / resolution).ceil() as usize;
    let height = ((hi.y - lo.y + 1.0) / resolution).ceil() as usize;
    let mut cells = vec![Cell::Free; width * height];
    for w in &scenario.world.walls {
        let samples = ((w.b - w.a).norm() / (resolution / 4.0)).ceil() as usize;
        for k in 0..=samples {
            let p = w.a + (w.b - w.a) * (k as f64 / samples as f64);
            let (i, j) = (
                ((p.x - frame.origin_x_m) / resolution).floor() as usize,
                ((p.y - frame.origin_y_m) / resolution).floor() as usize,
            );
            cells[j * width + i] = Cell::Occupied;
        }
    }
    let grid = OccupancyGrid::new(width, height, frame, cells)?;
    scenario.world.walls.clear();
    scenario.world.grid = Some(std::sync::Arc::new(grid));
    Ok(scenario)
}

/// `tomslam bench map`: the fixed mission of the default bench on the corridor among its
/// walls and on the corridor drawn into a grid, alternating, `repeat` seeds each.
fn bench_map(repeat: usize) -> Result<()> {
    let walls = Scenario::corridor();
    let grid = corridor_on_a_grid()?;
    let script = "fwd5*30,rotate,back5*30,rotate,fwd5*30";
    let mut ratios = Vec::new();
    let (mut on_walls, mut on_grid) = (Vec::new(), Vec::new());
    for seed in 0..repeat as u64 {
        let mut times = [0.0; 2];
        for (k, scenario) in [&walls, &grid].into_iter().enumerate() {
            let mut c = tomslam::control::Script::parse(script, &scenario.actions)?;
            times[k] = timed_run(scenario, &mut c, seed)?.0;
        }
        on_walls.push(times[0]);
        on_grid.push(times[1]);
        ratios.push(times[1] / times[0]);
    }
    let g = grid
        .world
        .grid
        .as_deref()
        .map_or((0, 0), |g| (g.width(), g.height()));
    say!(
        "fixed mission ({script}) among {} wall segments: median {:.1} ms; on a {} × {} grid of 5 cm cells instead: median {:.1} ms; grid / walls {:.2} (median of {repeat} paired seeds)",
        walls.world.walls.len(),
        median(on_walls) * 1e3,
        g.0,
        g.1,
        median(on_grid) * 1e3,
        median(ratios)
    );
    Ok(())
}
