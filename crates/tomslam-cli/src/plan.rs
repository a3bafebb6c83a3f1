//! `tomslam plan`: the open-loop minimum-time plan from the start on the filter's own
//! covariance recursion, checked against SLAM runs of the same plan.

use crate::common::{Bar, load_scenario, progress};
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;
use tomslam::dp::law::heading_str;
use tomslam::plan::{
    Plan, PlanOptions, PlanOutcome, PlanReport, PlanState, PriorMap, Realisation, plan, realise,
};
use tomslam::report::plot::plan::PlanFigure;
use tomslam::report::{plot, write_atomic};
use tomslam::scenario::Scenario;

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

/// Options of `tomslam plan`.
#[derive(Args)]
pub struct PlanArgs {
    /// Scenario: an embedded name (`corridor`, `paper`) or a TOML file (default: the embedded corridor; see `tomslam scenario list`).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Safety margin: the plan keeps the predicted p ≤ δ − margin at every decision step.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub margin: f64,
    /// Which beacons the prediction may assume.
    #[arg(long, value_enum, default_value_t = MapArg::Scenario)]
    pub map: MapArg,
    /// Deterministic search budget: labels expanded before the search stops with the best
    /// plan found and its gap to the proved lower bound.
    #[arg(long, default_value_t = PlanOptions::default().max_expansions)]
    pub budget: usize,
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

#[derive(Serialize)]
struct PlanJson<'a> {
    scenario: &'a str,
    outcome: &'static str,
    certificate: String,
    duration_s: Option<f64>,
    lower_bound_s: f64,
    gap_s: Option<f64>,
    actions: Vec<String>,
    delta: f64,
    margin: f64,
    prior_map: bool,
    map: &'static str,
    budget: usize,
    planning_wall_time_s: f64,
    runs: usize,
    seed: u64,
    realised_reached: usize,
    realised_max_p: Option<f64>,
    realised_steps_over_delta: usize,
    report: &'a PlanReport,
}

/// What `tomslam plan` computed, for its files and its summary line.
struct Planned<'a> {
    args: &'a PlanArgs,
    scenario: &'a Scenario,
    options: PlanOptions,
    report: PlanReport,
    wall_s: f64,
    found: Option<Plan>,
    realised: Option<Realisation>,
    /// Per planned step: realised mean, min and max of p (NaN where no run got there).
    stats: Vec<[f64; 3]>,
}

/// Runs `tomslam plan`.
pub fn run(args: &PlanArgs) -> Result<()> {
    let scenario = load_scenario(args.scenario.as_deref())?;
    let options = PlanOptions {
        margin: args.margin,
        prior_map: match args.map {
            MapArg::Scenario => PriorMap::Scenario,
            MapArg::Mapped => PriorMap::Mapped,
        },
        max_expansions: args.budget,
        ..PlanOptions::default()
    };
    let start = PlanState::start(&scenario).context("building the start state")?;
    let t0 = Instant::now();
    let report = plan(&scenario, &start, &options, None).context("planning")?;
    let wall_s = t0.elapsed().as_secs_f64();
    let found = report.outcome.plan().cloned();

    // Execute the plan as a script over the seeds; the realised p per decision step.
    let bar = Bar(progress(args.runs as u64, "SLAM runs"));
    let realised = match &found {
        Some(p) => Some(
            realise(&scenario, &p.actions, args.runs, args.seed, &bar)
                .context("SLAM run of the plan failed")?,
        ),
        None => None,
    };
    bar.0.finish_and_clear();
    let stats: Vec<[f64; 3]> = match (&found, &realised) {
        (Some(p), Some(r)) => (0..p.steps.len())
            .map(|k| r.p_mean_min_max.get(k).copied().unwrap_or([f64::NAN; 3]))
            .collect(),
        _ => Vec::new(),
    };
    let planned = Planned {
        args,
        scenario: &scenario,
        options,
        report,
        wall_s,
        found,
        realised,
        stats,
    };
    let out = crate::common::OutDir::new(&args.out)?;
    let dir = out.path().to_path_buf();
    let mut files = vec![planned.write_csv(&dir)?];
    let json = planned.json();
    let json_path = dir.join("plan.json");
    write_atomic(&json_path, serde_json::to_string_pretty(&json)?.as_bytes())?;
    files.push(json_path);
    if let Some(fig) = planned.figure() {
        files.extend(plot::save(&fig, &dir.join("plan"))?);
    }
    let files: Vec<PathBuf> = files.iter().map(|f| out.final_path(f)).collect();
    out.commit()?;
    planned.print(&json)?;
    for f in files {
        say!("  wrote {}", f.display());
    }
    Ok(())
}

impl Planned<'_> {
    fn runs(&self) -> usize {
        self.realised.as_ref().map_or(0, |r| r.runs)
    }

    /// `plan.csv`: one row per planned decision step, predicted and realised p.
    fn write_csv(&self, dir: &std::path::Path) -> Result<PathBuf> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record([
            "step",
            "action",
            "time_s",
            "d_m",
            "heading",
            "predicted_p",
            "realised_p_mean",
            "realised_p_min",
            "realised_p_max",
        ])?;
        if let Some(p) = &self.found {
            for (s, st) in p.steps.iter().zip(&self.stats) {
                w.write_record([
                    s.step.to_string(),
                    s.action.clone(),
                    s.time_s.to_string(),
                    s.d_m.to_string(),
                    heading_str(s.heading).to_owned(),
                    s.p.to_string(),
                    st[0].to_string(),
                    st[1].to_string(),
                    st[2].to_string(),
                ])?;
            }
        }
        let csv_path = dir.join("plan.csv");
        write_atomic(&csv_path, &w.into_inner().context("formatting plan.csv")?)?;
        Ok(csv_path)
    }

    /// The contents of `plan.json`.
    fn json(&self) -> PlanJson<'_> {
        let (certificate, gap_s) = match &self.report.outcome {
            PlanOutcome::Optimal { .. } => (
                "optimal over the action lattice for the predicted covariance".to_owned(),
                Some(0.0),
            ),
            PlanOutcome::Infeasible => (
                "no action sequence keeps the predicted p within δ − margin (search exhausted)"
                    .to_owned(),
                None,
            ),
            PlanOutcome::Budget { gap_s, .. } => (
                format!(
                    "budget of {} expansions reached; the best plan is within the gap of the optimum",
                    self.args.budget
                ),
                *gap_s,
            ),
            PlanOutcome::Heuristic { .. } => ("heuristic (beam) search: no proof".to_owned(), None),
        };
        PlanJson {
            scenario: &self.scenario.name,
            outcome: self.report.outcome.kind(),
            certificate,
            duration_s: self.found.as_ref().map(|p| p.duration_s),
            lower_bound_s: self.report.lower_bound_s,
            gap_s,
            actions: self
                .found
                .as_ref()
                .map(|p| {
                    p.actions
                        .iter()
                        .map(|&a| self.scenario.actions[a].name.clone())
                        .collect()
                })
                .unwrap_or_default(),
            delta: self.scenario.task.delta,
            margin: self.args.margin,
            prior_map: self.options.prior_map == PriorMap::Scenario,
            map: self.options.prior_map.as_str(),
            budget: self.args.budget,
            planning_wall_time_s: self.wall_s,
            runs: self.runs(),
            seed: self.args.seed,
            realised_reached: self.realised.as_ref().map_or(0, |r| r.reached),
            realised_max_p: self.realised.as_ref().and_then(|r| r.max_p),
            realised_steps_over_delta: self.realised.as_ref().map_or(0, |r| r.steps_over_delta),
            report: &self.report,
        }
    }

    /// The predicted-against-realised figure, if there is a plan.
    fn figure(&self) -> Option<PlanFigure> {
        let p = self.found.as_ref()?;
        let delta = self.scenario.task.delta;
        Some(PlanFigure {
            title: format!(
                "{}: open-loop plan, {:.0} s ({}{}), predicted vs realised p",
                self.scenario.name,
                p.duration_s,
                self.report.outcome.kind(),
                if self.options.prior_map == PriorMap::Scenario {
                    ", prior map"
                } else {
                    ""
                }
            ),
            predicted: p.steps.iter().map(|s| s.p).collect(),
            realised_mean: self.stats.iter().map(|s| s[0]).collect(),
            realised_min: self.stats.iter().map(|s| s[1]).collect(),
            realised_max: self.stats.iter().map(|s| s[2]).collect(),
            runs: self.runs(),
            delta,
            limit: delta - self.args.margin,
        })
    }

    /// The summary line.
    fn print(&self, json: &PlanJson<'_>) -> Result<()> {
        match &self.found {
            Some(p) => say!(
                "{}: {:.0} s ({} actions), lower bound {:.0} s, {:.3} s planning, predicted max p = {:.5}; realised over {} runs: {} reached, max p = {:.5} (δ = {})",
                self.report.outcome.kind(),
                p.duration_s,
                p.actions.len(),
                self.report.lower_bound_s,
                self.wall_s,
                p.max_p,
                self.runs(),
                json.realised_reached,
                json.realised_max_p.unwrap_or(f64::NAN),
                json.delta
            ),
            None => say!(
                "{}: no plan found ({:.3} s planning, map: {})",
                self.report.outcome.kind(),
                self.wall_s,
                self.options.prior_map.as_str()
            ),
        }
        Ok(())
    }
}
