//! `tomslam variants`: the covariance planner against the best fixed-speed hysteresis on
//! variants of a scenario (fins deeper and shallower, odometry noise lower and higher, no
//! fins, a bend).

use crate::common::{Bar, load_scenario, progress};
use anyhow::{Context, Result};
use clap::Args;
use std::fmt::Write as _;
use std::path::PathBuf;
use tomslam::pipeline::ReproduceConfig;
use tomslam::report::write_atomic;
use tomslam::study::variants::{VariantResult, evaluate_variants};

/// Options of `tomslam variants`.
#[derive(Args)]
pub struct VariantsArgs {
    /// Base scenario: an embedded name (`corridor`, `paper`) or a TOML file (default: the embedded corridor).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Seeds per controller and variant.
    #[arg(long, default_value_t = 20)]
    pub runs: usize,
    /// Base seed; the same seed gives the same variants.json.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder for variants.json and variants.md.
    #[arg(long, default_value = "variants-out")]
    pub out: PathBuf,
}

fn table(results: &[VariantResult]) -> String {
    let mut md = String::from(
        "| variant | planner reached | planner time (s) | planner steps over δ | best hysteresis within δ (picked on training seeds) | its time on the same seeds as the planner (s) | planner holds |\n|---|---|---|---|---|---|---|\n",
    );
    for r in results {
        let (reached, time, over) = match &r.planner {
            Some(p) => (
                format!("{}/{}", p.reached, p.runs),
                format!("{:.0}", p.time_mean_s),
                format!("{:.1} %", 100.0 * p.share_steps_over_delta),
            ),
            None => (
                "—".to_owned(),
                r.planner_skipped.clone().unwrap_or_default(),
                "—".to_owned(),
            ),
        };
        let _ = writeln!(
            md,
            "| {} | {reached} | {time} | {over} | {} | {} | {} |",
            r.variant,
            r.best_hysteresis.as_deref().unwrap_or("none"),
            r.best_hysteresis_time_s
                .map_or("—".to_owned(), |t| format!("{t:.0}")),
            if r.planner_holds { "yes" } else { "no" }
        );
    }
    md
}

/// Runs `tomslam variants`.
pub fn run(args: &VariantsArgs) -> Result<()> {
    anyhow::ensure!(
        (1..=10_000).contains(&args.runs),
        "--runs {}: give between 1 and 10000 seeds",
        args.runs
    );
    let scenario = load_scenario(args.scenario.as_deref())?;
    let out = crate::common::out_dir(
        &args.out,
        &crate::common::inputs(args.scenario.as_deref(), []),
    )?;
    let mut config = ReproduceConfig::full(&scenario, args.seed);
    config.runs = args.runs;
    let bar = Bar(progress(1, "variants"));
    let results = evaluate_variants(&scenario, &config, &bar).context("variants failed")?;
    bar.0.finish_and_clear();
    let dir = out.path().to_path_buf();
    let md = table(&results);
    write_atomic(
        &dir.join("variants.json"),
        serde_json::to_string_pretty(&results)?.as_bytes(),
    )?;
    write_atomic(&dir.join("variants.md"), md.as_bytes())?;
    let dir = out.commit()?;
    say_raw!("{md}");
    say!("wrote {}/variants.json and variants.md", dir.display());
    Ok(())
}
