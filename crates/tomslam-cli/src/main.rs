//! `tomslam`: command-line interface of the tomslam library.

mod fit;
mod solve;

use clap::{Parser, Subcommand};

/// Time-optimal robot motion control in EKF-SLAM.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Compute a minimal-time control law for an error-growth model (paper Section III).
    Solve(solve::SolveArgs),
    /// Fit error-growth models to logged error bounds (Section III-A).
    Fit(fit::FitArgs),
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        what: BenchWhat,
    },
}

#[derive(Subcommand)]
enum BenchWhat {
    /// Certified solve times for the paper preset at 100×100, 1000×1000, 4000×1000.
    Solve,
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let res = match &cli.command {
        Command::Solve(a) => solve::run(a),
        Command::Fit(a) => fit::run(a),
        Command::Bench {
            what: BenchWhat::Solve,
        } => solve::bench_solve(),
    };
    match res {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
