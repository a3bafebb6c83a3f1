//! `tomslam reproduce`: the paper end to end on a scenario, with a report.

use crate::common::{Bar, load_scenario_or, progress};
use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;
use tomslam::pipeline::{ReproduceConfig, ReproduceResults, reproduce};
use tomslam::request::ReproduceRequest;

/// Options of `tomslam reproduce`.
#[derive(Args)]
pub struct ReproduceArgs {
    /// Scenario: an embedded name — `paper` (default: calibrated towards the paper's
    /// published error models; every speed driven all the way forward passes δ, so turning
    /// back is necessary) or `corridor` (the fin corridor, where driving forward at 7.5 cm/s
    /// stays within δ) — or a TOML file.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Output folder: report.html, report.md, results.json, model.json, data.csv and the
    /// figures (map, value, policy, pose_error, trajectory, fit) as PNG and SVG.
    #[arg(long, default_value = "reproduce-out")]
    pub out: PathBuf,
    /// A small, fast version (3 seeds, a coarser DP grid, a smaller sweep), as used by the
    /// tests.
    #[arg(long)]
    pub quick: bool,
    /// Monte Carlo seeds per controller (default 20, or 3 with --quick).
    #[arg(long)]
    pub runs: Option<usize>,
    /// Base seed; the same seed gives a byte-identical results.json.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Model-error bound w_i0 of each action as this quantile (0..1) of its |residual|
    /// (rotations: of their observed |Δp|), or with the scenario's `[fit] bound =
    /// "forward_margin"` the quantile of the forward actions' margins; 1 takes the largest,
    /// 0 is the paper's own w_i0 = 0. Default: the scenario's `[fit] w0_quantile` (0.5 for `corridor`; 0.95 for
    /// `paper`, whose `[fit] bound` takes it as the quantile of its forward margins). The report shows each bound's coverage, the share of the action's
    /// transitions inside f(p_k) ± w_i0.
    #[arg(long)]
    pub w0_quantile: Option<f64>,
    /// Bootstrap replicates over collection runs for the α, β confidence intervals (default
    /// 200, or 20 with --quick; 0 skips the bootstrap).
    #[arg(long)]
    pub bootstrap: Option<usize>,
    /// Skip the models of new ground and of revisits and their two-law controller (the
    /// paper's Section V idea), which run by default.
    #[arg(long)]
    pub no_two_models: bool,
}

/// Runs `tomslam reproduce`.
pub fn run(args: &ReproduceArgs) -> Result<()> {
    let scenario = load_scenario_or(args.scenario.as_deref(), "paper")?;
    let config = ReproduceRequest {
        quick: args.quick,
        seed: args.seed,
        runs: args.runs,
        w0_quantile: args.w0_quantile,
        bootstrap: args.bootstrap,
        two_models: !args.no_two_models,
    }
    .config(&scenario)
    .map_err(crate::common::flag)?;
    let out = crate::common::out_dir(
        &args.out,
        &crate::common::inputs(args.scenario.as_deref(), []),
    )?;
    let t0 = Instant::now();
    let bar = Bar(progress(1, "reproduce"));
    let (results, artefacts) =
        reproduce(&scenario, &config, &bar).context("reproduction failed")?;
    bar.0.finish_and_clear();
    let files =
        tomslam::report::reproduction::write_report(&scenario, &results, &artefacts, out.path())?;
    let dir = out.commit()?;
    let elapsed = t0.elapsed().as_secs_f64();

    print_results(&results, &config)?;
    say!(
        "  {} files in {} ({:.1} s); open {}",
        files.len(),
        dir.display(),
        elapsed,
        dir.join("report.html").display()
    );
    Ok(())
}

/// The results on the terminal: data, DP bracket, one line per controller, findings.
fn print_results(results: &ReproduceResults, config: &ReproduceConfig) -> Result<()> {
    say!(
        "tomslam reproduce — scenario `{}`, {} seeds{}",
        results.scenario,
        config.runs,
        if config.quick { " (quick)" } else { "" }
    );
    say!(
        "  data: {} transitions from {} SLAM runs",
        results.transitions,
        results.collection_runs
    );
    for (name, dp, why) in [
        (
            "DP on the fitted model",
            &results.dp,
            &results.dp_infeasible,
        ),
        (
            "DP on the paper's model",
            &results.dp_paper_model,
            &results.dp_paper_model_infeasible,
        ),
    ] {
        match (dp, why) {
            (Some(d), _) => say!(
                "  {name} on {}×{} grid: V(0, {} m) ∈ [{:.0}, {:.0}] s; on the model: {}",
                d.n_p,
                d.n_d,
                results.d0_shown_m(),
                d.v_lower_s,
                d.v_upper_s,
                d.rollout_actions
            ),
            (None, w) => say!(
                "  {name}: no law from the start ({})",
                w.as_deref().unwrap_or("not solved")
            ),
        }
    }
    say!(
        "  {:<52} {:>8} {:>14} {:>10} {:>8}",
        "controller",
        "reached",
        "time (s)",
        "p > δ",
        "max p"
    );
    for c in &results.controllers {
        let s = &c.stats;
        let time = if s.reached > 0 {
            format!("{:.0} ± {:.0}", s.time_mean_s, s.time_std_s)
        } else {
            "—".to_owned()
        };
        let name: String = c.description.chars().take(52).collect();
        say!(
            "  {:<52} {:>8} {:>14} {:>9.1}% {:>8.4}",
            name,
            format!("{}/{}", s.reached, s.runs),
            time,
            100.0 * s.share_steps_over_delta,
            s.max_p
        );
    }
    match results.ratio_dp_to_heuristic {
        Some(ratio) => say!(
            "  DP / heuristic mean time: {ratio:.3} (paper: 1220 s / 1409 s = {:.3})",
            results.paper_ratio_dp_to_heuristic
        ),
        None => {
            say!("  the paper's heuristic could not run on this scenario: no DP / heuristic ratio")
        }
    }
    for s in &results.skipped {
        say!("  skipped {}: {}", s.key, s.reason);
    }
    for f in &results.findings {
        say!("  • {f}");
    }
    Ok(())
}
