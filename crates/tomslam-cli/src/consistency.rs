//! `tomslam consistency`: the time-resolved NEES of every estimator (the three EKFs, the
//! ideal one included, and the smoother) over seeded Monte Carlo runs of the closed loop,
//! against the 95 % χ² band.

use crate::common::{Bar, controller_prototype, load_scenario, progress};
use anyhow::{Result, bail};
use clap::Args;
use std::path::PathBuf;
use tomslam::study::consistency::{Estimator, NeesOptions, compare_estimators};

/// Options of `tomslam consistency`.
#[derive(Args)]
pub struct ConsistencyArgs {
    /// Scenario: an embedded name (`corridor`, `paper`) or a TOML file (default: the embedded corridor). Its `[filter]` back end and
    /// Jacobians are ignored: every estimator runs.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Controller, as for `tomslam simulate`: `hysteresis`, `hysteresis:SPEED,UPPER,LOWER`,
    /// `script:fwd10*12,rotate,back10*6` or `law:DIR/control_law.csv`.
    #[arg(long, default_value = "hysteresis")]
    pub controller: String,
    /// Monte Carlo runs N per estimator; the band narrows as N grows. Fewer than about 200
    /// runs make the share of scans in band depend on which seeds they are.
    #[arg(long, default_value_t = 200)]
    pub runs: usize,
    /// Base seed: run i uses seed + i, the same for every estimator.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder for nees.csv, nees.json and nees.{png,svg}.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `tomslam consistency`.
pub fn run(args: &ConsistencyArgs) -> Result<()> {
    if !(1..=100_000).contains(&args.runs) {
        bail!("--runs {}: give between 1 and 100000 runs", args.runs);
    }
    let scenario = load_scenario(args.scenario.as_deref())?;
    let law = tomslam::controllers::law_file(&args.controller);
    let out = crate::common::out_dir(
        &args.out,
        &crate::common::inputs(args.scenario.as_deref(), law),
    )?;
    let prototype = controller_prototype(&args.controller, &scenario, false)?;
    let options = NeesOptions {
        runs: args.runs,
        base_seed: args.seed,
        ..NeesOptions::default()
    };
    let bar = Bar(progress(
        (Estimator::ALL.len() * args.runs) as u64,
        "NEES runs",
    ));
    let report = compare_estimators(&scenario, || prototype.make(), &options, &bar)?;
    bar.0.finish_and_clear();
    let files: Vec<PathBuf> = tomslam::report::consistency::write_consistency(&report, out.path())?
        .iter()
        .map(|f| out.final_path(f))
        .collect();
    out.commit()?;
    say!(
        "{} — {}, {} runs per estimator; share of epochs in the 95 % band (time-mean NEES):",
        report.scenario,
        report.controller,
        args.runs
    );
    for v in &report.estimators {
        let cells: Vec<String> = v
            .verdicts()
            .iter()
            .map(|q| {
                format!(
                    "{} {:.1} % ({:.2})",
                    q.quantity.label(),
                    100.0 * q.share_in_band,
                    q.time_mean
                )
            })
            .collect();
        say!(
            "  {:15} {}{}",
            v.estimator.name(),
            cells.join(", "),
            if v.consistent() {
                ""
            } else {
                "  — inconsistent"
            }
        );
    }
    for f in files {
        say!("  wrote {}", f.display());
    }
    Ok(())
}
