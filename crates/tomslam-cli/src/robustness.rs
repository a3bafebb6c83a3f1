//! `tomslam robustness`: the paper's whole method (collect, fit, solve, closed loop) at points
//! around a scenario — odometry noise ×0.8 … ×1.2, geometry ±10 % — against the paper's
//! heuristic on the same seeds.

use crate::common::{Bar, load_scenario_or, progress};
use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;
use tomslam::request::RobustnessRequest;
use tomslam::study::robustness::robustness;

/// Options of `tomslam robustness`.
#[derive(Args)]
pub struct RobustnessArgs {
    /// Base scenario: an embedded name (`paper`, `corridor`) or a TOML file.
    #[arg(long, default_value = "paper")]
    pub scenario: PathBuf,
    /// Seeds per controller and point (40: with ten, a DP / heuristic ratio within ±10 % of
    /// 1 is seldom told apart from 1).
    #[arg(long, default_value_t = 40)]
    pub runs: usize,
    /// Base seed of the collection and the closed-loop runs; the same seed gives a
    /// byte-identical robustness.json.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Factors on the odometry noise standard deviations, comma-separated (the option alone,
    /// without values: none).
    #[arg(long, value_delimiter = ',', num_args = 0.., default_value = "0.8,0.9,1.1,1.2")]
    pub noise: Vec<f64>,
    /// Factors on the geometry (beacon spacing over the same stretch of corridor, corridor
    /// width, and fin depth when the scenario has fins), comma-separated (the option alone,
    /// without values: none).
    #[arg(long, value_delimiter = ',', num_args = 0.., default_value = "0.9,1.1")]
    pub geometry: Vec<f64>,
    /// Also stretch the beacon row about the start by these factors, comma-separated: every
    /// beacon's distance along the corridor from the start scaled, so the row's end moves too
    /// (×0.9 on `paper` ends it 0.8 m short of the destination); default none.
    #[arg(long, value_delimiter = ',', num_args = 0..)]
    pub stretch: Vec<f64>,
    /// The quantile (0..1) of the model-error bound (or, with the scenario's `[fit] bound =
    /// "forward_margin"`, of the forward margins), as in `reproduce` (default: the scenario's
    /// `[fit] w0_quantile`: 0.95 for `paper`, 0.5 for `corridor`).
    #[arg(long)]
    pub w0_quantile: Option<f64>,
    /// Also refit every point with the power laws' floor lowered to this p (the paper's is
    /// 0.0005) and report whether that model still has a law from the start; 0 skips it.
    #[arg(long, default_value_t = tomslam::pipeline::LOW_FLOOR)]
    pub floor_check: f64,
    /// Independent collections per point: each collects its SLAM data from its own seed
    /// (`--seed`, `--seed`+1, …), fits and solves, and its law runs the same closed-loop
    /// seeds; the DP / heuristic interval then comes from a bootstrap over collections and
    /// seeds. 1 fits once per point, as the paper does.
    #[arg(long, default_value_t = 1)]
    pub collections: usize,
    /// Also run `reproduce`'s hysteresis sweep (every speed × rotate back above 1, 0.975,
    /// 0.95, 0.925, 0.9, 0.85, 0.8 or 0.7 δ × forward again at 0.1 … 0.8 δ, the lower under
    /// the upper: 152 settings, on training seeds of its own) at every point, and run its
    /// fastest setting with no decision step over δ there beside the heuristic on the point's
    /// seeds (several times the sweep's run time).
    #[arg(long)]
    pub hysteresis_sweep: bool,
    /// Also run the receding-horizon covariance planner at every point on the same seeds and
    /// report its time, its steps over δ and whether it turns back; where its search finds
    /// no plan from the start (as on `paper`) it is skipped with that reason (slow where later
    /// searches find no plan and it falls back: several seconds per run).
    #[arg(long)]
    pub planner: bool,
    /// Also run each point's DP law after a standing start of this many rotations on the spot
    /// (a p-only model cannot plan it), with a verdict of its own; 0 leaves it out.
    #[arg(long, default_value_t = 2)]
    pub standing_start: usize,
    /// Output folder for robustness.json, robustness.md and robustness.{png,svg}.
    #[arg(long, default_value = "robustness-out")]
    pub out: PathBuf,
}

/// Runs `tomslam robustness`.
pub fn run(args: &RobustnessArgs) -> Result<()> {
    let scenario = load_scenario_or(Some(args.scenario.as_path()), "paper")?;
    let config = RobustnessRequest {
        runs: args.runs,
        seed: args.seed,
        noise: Some(args.noise.clone()),
        geometry: Some(args.geometry.clone()),
        stretch: Some(args.stretch.clone()),
        w0_quantile: args.w0_quantile,
        // 0 skips the check.
        floor_check: (args.floor_check != 0.0).then_some(args.floor_check),
        collections: args.collections,
        hysteresis_sweep: args.hysteresis_sweep,
        planner: args.planner,
        standing_start: args.standing_start,
    }
    .config(&scenario)
    .map_err(|e| match e.field {
        "floor_check" => anyhow::anyhow!("{}, or 0 to skip the check", crate::common::flag(e)),
        _ => crate::common::flag(e),
    })?;
    let out = crate::common::out_dir(
        &args.out,
        &crate::common::inputs(Some(args.scenario.as_path()), []),
    )?;
    let bar = Bar(progress(1, "robustness"));
    let result = robustness(&scenario, &config, &bar).context("robustness sweep failed")?;
    bar.0.finish_and_clear();
    let files = tomslam::report::robustness::write_robustness(&result, out.path())?;
    let dir = out.commit()?;
    say_raw!("{}", tomslam::report::robustness::to_markdown(&result));
    say!("  {} files in {}", files.len(), dir.display());
    Ok(())
}
