//! `tomslam simulate`: one closed-loop mission with logs and figures.

use crate::common::{controller_from_spec, load_scenario, progress};
use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;
use tomslam::mission::{RunOptions, run_mission_with_progress};

/// Options of `tomslam simulate`.
#[derive(Args)]
pub struct SimulateArgs {
    /// Scenario: an embedded name (`corridor`, `paper`) or a TOML file (default: the embedded corridor; see `tomslam scenario list`).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Controller: `hysteresis` (the paper's heuristic: 15 cm/s, rotate back above 0.015,
    /// forward again at 0.009), `hysteresis:SPEED_M_PER_S,UPPER,LOWER`, or
    /// `script:fwd15*8,rotate,back15*4` (action names with repeat counts), or
    /// `law:DIR/control_law.csv` (a DP control law written by `tomslam solve`; its action
    /// names must be the scenario's), or `bank:BANK.toml` (a bank of fitted models with their
    /// laws, the model that best explains the last transitions deciding; each step of
    /// `steps.csv` names it), or `planner[:MARGIN]` (replan at every decision step on
    /// the filter's covariance with the scenario's beacons as a prior map, keeping the
    /// predicted p ≤ δ − MARGIN, by default 0.0003; `planner-mapped[:MARGIN]` assumes only
    /// mapped beacons), or `excursion:NEW,REVISIT,BACK,LOWER[,MARGIN]` (drive NEW on new
    /// ground and REVISIT on ground already driven, turn back when the predicted next p passes
    /// δ − MARGIN, back up with BACK until p ≤ LOWER·δ; e.g. `excursion:fwd5,fwd15,back10,0.5`),
    /// or `turn-back:PARTICLES:EXCURSION` (that rule with every turn back chosen by rollouts
    /// in PARTICLES sampled SLAM futures; e.g. `turn-back:16:excursion:fwd5,fwd15,back10,0.5`;
    /// `turn-back-finish:PARTICLES:EXCURSION` also drives the fastest forward action that every
    /// sampled future shows finishing within δ − MARGIN). Where turning back is necessary
    /// (`paper`), `planner` runs the turn-back planner with that finish on the excursion rule
    /// its sampled search picks.
    #[arg(long, default_value = "hysteresis")]
    pub controller: String,
    /// Use a `law:` table even if it does not fit the scenario (solved for another δ or d0,
    /// or with actions a heading does not allow).
    #[arg(long)]
    pub force: bool,
    /// Seed of the motion and sensor noise; the same seed gives the same files.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder for steps.csv, scans.csv, summary.json, map.{png,svg} and
    /// pose_error.{png,svg}.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Also write the mission as an MCAP recording (the Foxglove SDK's protobuf messages, log
    /// times = simulated time): true and estimated pose, the pose covariance ellipse, beacons
    /// and their estimates, laser returns, and p and d at each decision step. Open it in
    /// Foxglove or read it with any MCAP reader.
    #[arg(long, value_name = "FILE")]
    pub mcap: Option<PathBuf>,
    /// Also write the mission as a ROS 2 bag (one MCAP file, CDR messages, standard types:
    /// the estimate with covariance on /pose, the truth on /ground_truth, the commands on
    /// /cmd_vel and /tomslam/action, /path, the returns, markers and /tf) for `ros2 bag play`
    /// and RViz; `tomslam collect --from-bag FILE` reads its transitions back.
    #[arg(long, value_name = "FILE")]
    pub bag: Option<PathBuf>,
}

/// Runs `tomslam simulate`.
pub fn run(args: &SimulateArgs) -> Result<()> {
    let scenario = load_scenario(args.scenario.as_deref())?;
    let mut controller = controller_from_spec(&args.controller, &scenario, args.force)?;
    let law = tomslam::controllers::law_file(&args.controller);
    let mut inputs = crate::common::inputs(args.scenario.as_deref(), law);
    for (option, path) in [("--mcap", &args.mcap), ("--bag", &args.bag)] {
        if let Some(path) = path {
            tomslam::output::check_file(option, path, &inputs)?;
            inputs.add_other_output(path);
        }
    }
    let out = crate::common::out_dir(&args.out, &inputs)?;
    let bar = crate::common::Bar(progress(1, "simulate"));
    let log = run_mission_with_progress(
        &scenario,
        controller.as_mut(),
        &RunOptions::simulate(
            &scenario,
            args.seed,
            args.mcap.is_some() || args.bag.is_some(),
        ),
        &bar,
    )
    .context("mission failed")?;
    bar.0.finish_and_clear();
    let files: Vec<PathBuf> = tomslam::report::mission::write_run(&scenario, &log, out.path())?
        .iter()
        .map(|f| out.final_path(f))
        .collect();
    if let Some(path) = &args.mcap {
        tomslam::report::mcap::write_mcap_file(path, &scenario, &log)
            .with_context(|| format!("--mcap {}", path.display()))?;
    }
    if let Some(path) = &args.bag {
        tomslam::bag::write_bag_file(path, &scenario, &log)
            .with_context(|| format!("--bag {}", path.display()))?;
    }
    out.commit()?;
    let s = &log.summary;
    say!(
        "{}: {} after {:.1} s, {} steps ({} rotations), max p = {:.5} (δ = {}), {} steps with p > δ",
        s.controller,
        if s.reached {
            "reached the destination"
        } else {
            "did NOT reach the destination"
        },
        s.time_s,
        s.steps,
        s.rotations,
        s.max_p,
        s.delta,
        s.steps_over_delta
    );
    print_legs(&s.legs)?;
    for f in files {
        say!("  wrote {}", f.display());
    }
    for path in [&args.mcap, &args.bag].into_iter().flatten() {
        say!("  wrote {}", path.display());
    }
    Ok(())
}

/// One line per leg of a mission with waypoints.
fn print_legs(legs: &[tomslam::mission::LegSummary]) -> Result<()> {
    for l in legs {
        say!(
            "  leg {}: {:.2} m, {:.1} s to {:.1} s ({:.1} s), p {:.5} at the start, {:.5} {}, max {:.5}",
            l.leg,
            l.d0_m,
            l.start_time_s,
            l.end_time_s,
            l.duration_s,
            l.start_p,
            l.end_p,
            if l.reached {
                "at the stop"
            } else {
                "at the end (stop NOT reached)"
            },
            l.max_p
        );
    }
    Ok(())
}
