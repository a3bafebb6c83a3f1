//! `tomslam`: time-optimal robot motion control in SLAM, from the command line.
//!
//! The binary is thin: argument parsing, progress bars and file output. Every algorithm lives
//! in the `tomslam` library crate.

mod bench;
mod collect;
mod common;
mod scenario_cmd;
mod simulate;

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
    /// Print or check scenario files.
    #[command(subcommand)]
    Scenario(scenario_cmd::ScenarioCommand),
    /// Run one closed-loop EKF-SLAM mission and write its logs and figures.
    Simulate(simulate::SimulateArgs),
    /// Run SLAM with each action held long enough to cover 0 ≤ p ≤ δ and log the
    /// transitions (action, p_k, p_k+1, d_k, heading) for model fitting.
    Collect(collect::CollectArgs),
    /// Measure the speed of the filter and of a whole mission.
    Bench(bench::BenchArgs),
}

fn run() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Scenario(c) => scenario_cmd::run(&c),
        Command::Simulate(a) => simulate::run(&a),
        Command::Collect(a) => collect::run(&a),
        Command::Bench(a) => bench::run(&a),
    }
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
