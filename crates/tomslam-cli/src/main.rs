//! `tomslam`: time-optimal robot motion control in SLAM, from the command line.
//!
//! The binary is thin: argument parsing, progress bars and file output. Every algorithm lives
//! in the `tomslam` library crate.

#![warn(clippy::expect_used, clippy::too_many_lines)]

/// `println!` that returns an error instead of panicking when stdout is closed (for example
/// when the output is piped into `head`).
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout(), $($arg)*)?
    }};
}

/// `print!` counterpart of [`say!`].
macro_rules! say_raw {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout(), $($arg)*)?
    }};
}

mod bank;
mod bench;
mod calibrate;
mod collect;
mod common;
mod consistency;
mod fit;
mod plan;
mod reproduce;
mod robustness;
mod scenario_cmd;
mod simulate;
mod solve;
mod sweep;
mod variants;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Time-optimal robot motion control in EKF-SLAM (Huang, Wang & Dissanayake).
///
/// A robot must reach a destination down a corridor as fast as possible while the EKF-SLAM
/// error bound p (largest diagonal entry of the robot-pose covariance) stays below δ. tomslam
/// simulates EKF-SLAM, fits error-growth models, solves the minimal-time dynamic program and
/// runs the resulting control law in closed loop.
#[derive(Parser)]
#[command(name = "tomslam", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Reproduce the paper end to end: collect SLAM data, fit the error models, solve the
    /// DP, run the control law against the heuristic and baselines, write a report.
    Reproduce(reproduce::ReproduceArgs),
    /// List, print or export the embedded scenarios, or check a scenario file.
    #[command(subcommand)]
    Scenario(scenario_cmd::ScenarioCommand),
    /// Run one closed-loop EKF-SLAM mission and write its logs and figures.
    Simulate(simulate::SimulateArgs),
    /// Run SLAM with each action held long enough to cover 0 ≤ p ≤ δ and log the
    /// transitions (action, p_k, p_k+1, d_k, heading) for model fitting.
    Collect(collect::CollectArgs),
    /// Fit per-action error-growth models p_k+1 = p_k + α|p_k|^β to logged transitions
    /// (Section III-A).
    Fit(fit::FitArgs),
    /// Compute a minimal-time control law for an error-growth model (Section III).
    Solve(solve::SolveArgs),
    /// Plan the minimum-time action sequence from the start on the filter's own covariance
    /// recursion, and compare its predicted p with SLAM runs of the plan.
    Plan(plan::PlanArgs),
    /// Run the covariance planner against the best fixed-speed hysteresis on variants of
    /// the scenario: fins 10 % deeper and shallower, odometry noise ×0.8 and ×1.2, no fins,
    /// a bend.
    Variants(variants::VariantsArgs),
    /// Run the paper's whole method (collect, fit, solve, closed loop) at points around a
    /// scenario — odometry noise ×0.8 … ×1.2, beacon spacing and corridor width ±10 % — and
    /// report at each whether the DP has a law from the start, its closed-loop time and
    /// violations, and the paper's heuristic's time on the same seeds.
    Robustness(robustness::RobustnessArgs),
    /// Build a bank of models from several environments (collect, fit and a DP law for the
    /// target in each, and one model on their pooled data) and compare the bank, each law
    /// alone, the pooled law and the planner on the target's seeds (Section V).
    Bank(bank::BankArgs),
    /// Fit simulator parameters (odometry and sensor noise, laser range, fin depth) so that
    /// the error models fitted from the scenario's SLAM data match the paper's published ones;
    /// writes the calibrated scenario.
    Calibrate(calibrate::CalibrateArgs),
    /// Check the filter's consistency: the mean NEES over seeded runs, per scan, against the
    /// 95 % χ² band, for the standard, the first-estimates and the ideal EKF (Jacobians at the
    /// true state, a simulation-only reference) and the smoother.
    Consistency(consistency::ConsistencyArgs),
    /// Run a sweep: controllers × scenario variants (a grid of scenario fields) × seeds,
    /// whole or one shard of it (`--shard I/N`, for Slurm job arrays or Kubernetes indexed
    /// jobs), and merge shards (`sweep merge`) into the same result however it was sharded.
    Sweep(sweep::SweepArgs),
    /// Measure the speed of the filter, of a whole mission and of each SLAM back end per scan
    /// (`bench`), or of the DP solver (`bench solve`).
    Bench(bench::BenchArgs),
}

/// `cmd` and its subcommands, reading a value such as `-0.5` as a value (so that the range
/// check names the option) rather than as an unknown option.
fn negative_numbers(cmd: clap::Command) -> clap::Command {
    cmd.allow_negative_numbers(true)
        .mut_subcommands(negative_numbers)
}

fn run() -> anyhow::Result<()> {
    use clap::{CommandFactory, FromArgMatches};
    let matches = negative_numbers(Cli::command()).get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    common::remove_partial_output_on_interrupt()?;
    match cli.command {
        Command::Reproduce(a) => reproduce::run(&a),
        Command::Scenario(c) => scenario_cmd::run(&c),
        Command::Simulate(a) => simulate::run(&a),
        Command::Collect(a) => collect::run(&a),
        Command::Fit(a) => fit::run(&a),
        Command::Solve(a) => solve::run(&a),
        Command::Plan(a) => plan::run(&a),
        Command::Variants(a) => variants::run(&a),
        Command::Robustness(a) => robustness::run(&a),
        Command::Bank(a) => bank::run(&a),
        Command::Calibrate(a) => calibrate::run(&a),
        Command::Consistency(a) => consistency::run(&a),
        Command::Sweep(a) => sweep::run(&a),
        Command::Bench(a) => bench::run(&a),
    }
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e)
            if e.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe) =>
        {
            // The reader went away (`tomslam ... | head`): not an error of ours.
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
