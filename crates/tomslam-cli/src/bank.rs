//! `tomslam bank`: a bank of models from several environments, built and compared on a target
//! scenario (Section V).

use crate::common::{Bar, add_scenario_inputs, inputs, load_scenario_or, progress};
use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;
use tomslam::pipeline::bank::bank_study;
use tomslam::report::bank::{bank_markdown, write_bank_study};
use tomslam::request::ReproduceRequest;
use tomslam::scenario::ScenarioSource;

/// Options of `tomslam bank`.
#[derive(Args)]
pub struct BankArgs {
    /// The target scenario: every law is solved for its δ and distance, and every controller
    /// runs on it (an embedded name or a TOML file; default `paper`).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// An environment to collect data in and fit a model to (an embedded name or a TOML file
    /// with the target's actions); give at least two, in the bank's order (the first is
    /// active at the start).
    #[arg(long = "env", value_name = "SCENARIO", required = true)]
    pub envs: Vec<PathBuf>,
    /// Seeds per controller on the target (default 20, or 3 with --quick).
    #[arg(long)]
    pub runs: Option<usize>,
    /// Base seed of the collections and the runs; the same seed gives the same bank.json.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// A small, fast version: each environment's quick collection, a coarser DP grid.
    #[arg(long)]
    pub quick: bool,
    /// Leave out the receding-horizon planner's row.
    #[arg(long)]
    pub no_planner: bool,
    /// Output folder: a folder per environment and `pooled/` (data.csv, model.json,
    /// control_law.csv), bank.toml (run it with `--controller bank:OUT/bank.toml`),
    /// bank.json and bank.md.
    #[arg(long, default_value = "bank-out")]
    pub out: PathBuf,
}

/// Runs `tomslam bank`.
pub fn run(args: &BankArgs) -> Result<()> {
    let target = load_scenario_or(args.scenario.as_deref(), "paper")?;
    let envs = args
        .envs
        .iter()
        .map(|e| {
            let source = ScenarioSource::of(e);
            source
                .load()
                .with_context(|| format!("--env {}", e.display()))
        })
        .collect::<Result<Vec<_>>>()?;
    let config = ReproduceRequest {
        runs: args.runs,
        ..ReproduceRequest::new(args.quick, args.seed)
    }
    .config(&target)
    .map_err(crate::common::flag)?;
    let mut ins = inputs(args.scenario.as_deref(), []);
    for e in &args.envs {
        add_scenario_inputs(&mut ins, e);
    }
    let out = crate::common::out_dir(&args.out, &ins)?;
    let bar = Bar(progress(1, "bank"));
    let (study, artefacts) =
        bank_study(&target, &envs, &config, !args.no_planner, &bar).context("bank failed")?;
    bar.0.finish_and_clear();
    let files = write_bank_study(&study, &artefacts, out.path())?;
    let dir = out.commit()?;
    say_raw!("{}", bank_markdown(&study));
    say!(
        "wrote {} files in {}; run the bank with --controller bank:{}",
        files.len(),
        dir.display(),
        dir.join("bank.toml").display()
    );
    Ok(())
}
