//! `tomslam plan`: the open-loop minimum-time plan from the start on the filter's own
//! covariance recursion, checked against SLAM runs of the same plan.

use crate::common::{Bar, load_scenario, progress};
use anyhow::Result;
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use tomslam::plan::sampled::SearchChoice;
use tomslam::plan::{PlanOptions, PriorMap};
use tomslam::request::{PlanRequest, PlanRequestError};
use tomslam::study::plan::{PlanStudy, PlanSummary, study};

/// Which beacons the prediction may assume.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MapArg {
    /// The scenario's beacons are known in position (a prior map). From the start the filter
    /// has mapped only the beacons it sees at t = 0, so without this the corridor has no
    /// feasible plan.
    Scenario,
    /// Only the landmarks the filter has mapped (conservative).
    Mapped,
}

/// Which search plans.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SearchArg {
    /// `sampled` where the slowest forward action driven all the way is predicted to pass
    /// δ − margin (turning back is necessary), else `exact`.
    Auto,
    /// Best-first search on the covariance prediction, with provably safe pruning: optimal
    /// when it finishes within the budget, else the best plan and its gap.
    Exact,
    /// Excursion rules run in lockstep on sampled futures of the SLAM: the fastest rule with
    /// which every particle reaches within δ (shown on the particles, not proved).
    Sampled,
}

/// Options of `tomslam plan`.
#[derive(Args)]
pub struct PlanArgs {
    /// Scenario: an embedded name (`corridor`, `paper`) or a TOML file (default: the embedded corridor; see `tomslam scenario list`).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Safety margin: the plan keeps the predicted p ≤ δ − margin at every decision step (0
    /// gives the exact minimum-time plan for the prediction; the default is the margin of the
    /// `planner` controller, which measured best in closed loop on the corridor).
    #[arg(long, default_value_t = tomslam::plan::DEFAULT_MARGIN, allow_hyphen_values = true)]
    pub margin: f64,
    /// Which beacons the prediction may assume.
    #[arg(long, value_enum, default_value_t = MapArg::Scenario)]
    pub map: MapArg,
    /// Deterministic search budget: labels expanded before the search stops with the best
    /// plan found and its gap to the proved lower bound.
    #[arg(long, default_value_t = PlanOptions::default().max_expansions)]
    pub budget: usize,
    /// Which search plans.
    #[arg(long, value_enum, default_value_t = SearchArg::Auto)]
    pub search: SearchArg,
    /// Sampled futures of the sampled search.
    #[arg(long, default_value_t = tomslam::plan::sampled::DEFAULT_PARTICLES)]
    pub particles: usize,
    /// SLAM runs of the plan, executed as a script, for the realised p.
    #[arg(long, default_value_t = 20)]
    pub runs: usize,
    /// Base seed of those runs (run i uses seed + i).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder for plan.csv, plan.json and plan.{png,svg}.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `tomslam plan`.
pub fn run(args: &PlanArgs) -> Result<()> {
    let scenario = load_scenario(args.scenario.as_deref())?;
    let request = PlanRequest {
        margin: args.margin,
        map: match args.map {
            MapArg::Scenario => PriorMap::Scenario,
            MapArg::Mapped => PriorMap::Mapped,
        },
        budget: args.budget,
        search: match args.search {
            SearchArg::Auto => SearchChoice::Auto,
            SearchArg::Exact => SearchChoice::Exact,
            SearchArg::Sampled => SearchChoice::Sampled,
        },
        particles: args.particles,
        runs: args.runs,
        seed: args.seed,
    };
    let options = request.options(&scenario).map_err(|e| match e {
        PlanRequestError::Option(e) => crate::common::flag(e),
        other => other.into(),
    })?;
    let out = crate::common::out_dir(
        &args.out,
        &crate::common::inputs(args.scenario.as_deref(), []),
    )?;
    let bar = Bar(progress(args.runs as u64, "SLAM runs"));
    let planned = study(&scenario, options, args.runs, args.seed, &bar);
    bar.0.finish_and_clear();
    let planned = planned?;
    let files = tomslam::report::plan::write_plan(&planned, &scenario, out.path())?;
    let files: Vec<PathBuf> = files.iter().map(|f| out.final_path(f)).collect();
    out.commit()?;
    print(&planned, &planned.summary(&scenario))?;
    for f in files {
        say!("  wrote {}", f.display());
    }
    Ok(())
}

/// The summary line.
fn print(planned: &PlanStudy, json: &PlanSummary<'_>) -> Result<()> {
    match &planned.found {
        Some(p) => say!(
            "{}: {:.0} s ({} actions), lower bound {:.0} s, {:.3} s planning, predicted max p = {:.5}; realised over {} runs: {} reached, max p = {:.5} (δ = {})",
            planned.report.outcome.kind(),
            p.duration_s,
            p.actions.len(),
            planned.report.lower_bound_s,
            planned.wall_s,
            p.max_p,
            planned.runs(),
            json.realised_reached,
            json.realised_max_p.unwrap_or(f64::NAN),
            json.delta
        ),
        None => say!(
            "{}: no plan found ({:.3} s planning, map: {})",
            planned.report.outcome.kind(),
            planned.wall_s,
            planned.options.prior_map.as_str()
        ),
    }
    Ok(())
}
