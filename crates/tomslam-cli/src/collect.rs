//! `tomslam collect`: SLAM runs that log error-bound transitions for model fitting.

use crate::common::{Bar, load_scenario, progress};
use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;

/// Options of `tomslam collect`.
#[derive(Args)]
pub struct CollectArgs {
    /// Scenario: an embedded name (`corridor`, `paper`) or a TOML file (default: the embedded corridor). Its `[collect]` table sets the
    /// protocol: runs per action pair, steps per run and the two turning thresholds.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Base seed; run i uses a seed derived from it and i.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output CSV with columns action,p_k,p_k1,d_k,heading,run,seed,step,d_min_m (d_min_m:
    /// the smallest distance to the destination reached so far in the run, m).
    #[arg(long, default_value = "data.csv")]
    pub out: PathBuf,
}

/// Runs `tomslam collect`.
pub fn run(args: &CollectArgs) -> Result<()> {
    let scenario = load_scenario(args.scenario.as_deref())?;
    tomslam::output::check_file(
        "--out",
        &args.out,
        &crate::common::inputs(args.scenario.as_deref(), []),
    )?;
    let runs = tomslam::collect::run_count(&scenario, &scenario.collect);
    let bar = Bar(progress(runs as u64, "collect"));
    let rows = tomslam::collect::collect(&scenario, &scenario.collect, args.seed, &bar)?;
    bar.0.finish_and_clear();
    let bytes = tomslam::collect::transitions_csv(&rows).context("formatting the data")?;
    tomslam::report::write_atomic(&args.out, &bytes)?;
    say!(
        "{} transitions from {} runs written to {}",
        rows.len(),
        runs,
        args.out.display()
    );
    Ok(())
}
