//! `tomslam plan`: the open-loop minimum-time plan from the start on the filter's own
//! covariance recursion, checked against SLAM runs of the same plan.

use crate::common::{load_scenario, make_out_dir, progress};
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use rayon::prelude::*;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;
use tomslam::control::{ControlError, Controller, DecisionContext};
use tomslam::dp::law::heading_str;
use tomslam::mission::{RunOptions, run_mission};
use tomslam::plan::{PlanOptions, PlanOutcome, PlanReport, PlanState, PriorMap, plan};
use tomslam::report::plot::plan::PlanFigure;
use tomslam::report::{plot, write_atomic};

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
    /// Scenario TOML file (default: the embedded corridor; see `tomslam scenario show`).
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

/// Replays a fixed list of action indices.
struct Replay {
    actions: Vec<usize>,
    next: usize,
}

impl Controller for Replay {
    fn name(&self) -> String {
        "plan (open loop)".to_owned()
    }

    fn choose(&mut self, _ctx: &DecisionContext<'_>) -> Result<usize, ControlError> {
        let a = *self
            .actions
            .get(self.next)
            .ok_or(ControlError::ScriptExhausted {
                steps: self.actions.len(),
            })?;
        self.next += 1;
        Ok(a)
    }

    fn reset(&mut self) {
        self.next = 0;
    }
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
    let mut realised: Vec<Vec<f64>> = Vec::new();
    let mut reached = 0;
    if let Some(p) = &found {
        let bar = progress(args.runs as u64, "SLAM runs");
        let logs: Vec<_> = (0..args.runs)
            .into_par_iter()
            .map(|i| {
                let mut c = Replay {
                    actions: p.actions.clone(),
                    next: 0,
                };
                let r = run_mission(
                    &scenario,
                    &mut c,
                    &RunOptions {
                        seed: args.seed.wrapping_add(i as u64),
                        record_scans: false,
                        ..RunOptions::default()
                    },
                );
                bar.inc(1);
                r
            })
            .collect();
        bar.finish_and_clear();
        for log in logs {
            let log = log.context("SLAM run of the plan failed")?;
            reached += usize::from(log.summary.reached);
            realised.push(log.steps.iter().map(|s| s.p).collect());
        }
    }
    let n_steps = found.as_ref().map_or(0, |p| p.steps.len());
    let column =
        |k: usize| -> Vec<f64> { realised.iter().filter_map(|r| r.get(k).copied()).collect() };
    let stats: Vec<(f64, f64, f64)> = (0..n_steps)
        .map(|k| {
            let c = column(k);
            if c.is_empty() {
                return (f64::NAN, f64::NAN, f64::NAN);
            }
            let mean = c.iter().sum::<f64>() / c.len() as f64;
            let min = c.iter().copied().fold(f64::INFINITY, f64::min);
            let max = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (mean, min, max)
        })
        .collect();
    let delta = scenario.mission.delta;

    let dir = make_out_dir(&args.out)?;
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
    if let Some(p) = &found {
        for (s, st) in p.steps.iter().zip(&stats) {
            w.write_record([
                s.step.to_string(),
                s.action.clone(),
                s.time_s.to_string(),
                s.d_m.to_string(),
                heading_str(s.heading).to_owned(),
                s.p.to_string(),
                st.0.to_string(),
                st.1.to_string(),
                st.2.to_string(),
            ])?;
        }
    }
    let csv_path = dir.join("plan.csv");
    write_atomic(&csv_path, &w.into_inner().context("formatting plan.csv")?)?;

    let (certificate, gap_s) = match &report.outcome {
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
                args.budget
            ),
            *gap_s,
        ),
        PlanOutcome::Heuristic { .. } => ("heuristic (beam) search: no proof".to_owned(), None),
    };
    let json = PlanJson {
        scenario: &scenario.name,
        outcome: report.outcome.kind(),
        certificate,
        duration_s: found.as_ref().map(|p| p.duration_s),
        lower_bound_s: report.lower_bound_s,
        gap_s,
        actions: found
            .as_ref()
            .map(|p| {
                p.actions
                    .iter()
                    .map(|&a| scenario.actions[a].name.clone())
                    .collect()
            })
            .unwrap_or_default(),
        delta,
        margin: args.margin,
        prior_map: options.prior_map == PriorMap::Scenario,
        map: options.prior_map.as_str(),
        budget: args.budget,
        planning_wall_time_s: wall_s,
        runs: realised.len(),
        seed: args.seed,
        realised_reached: reached,
        realised_max_p: realised.iter().flatten().copied().reduce(f64::max),
        realised_steps_over_delta: realised.iter().flatten().filter(|&&p| p > delta).count(),
        report: &report,
    };
    let json_path = dir.join("plan.json");
    write_atomic(&json_path, serde_json::to_string_pretty(&json)?.as_bytes())?;

    let mut files = vec![csv_path, json_path];
    if let Some(p) = &found {
        let fig = PlanFigure {
            title: format!(
                "{}: open-loop plan, {:.0} s ({}{}), predicted vs realised p",
                scenario.name,
                p.duration_s,
                report.outcome.kind(),
                if options.prior_map == PriorMap::Scenario {
                    ", prior map"
                } else {
                    ""
                }
            ),
            predicted: p.steps.iter().map(|s| s.p).collect(),
            realised_mean: stats.iter().map(|s| s.0).collect(),
            realised_min: stats.iter().map(|s| s.1).collect(),
            realised_max: stats.iter().map(|s| s.2).collect(),
            runs: realised.len(),
            delta,
            limit: delta - args.margin,
        };
        files.extend(plot::save(&fig, &dir.join("plan"))?);
    }

    match &found {
        Some(p) => say!(
            "{}: {:.0} s ({} actions), lower bound {:.0} s, {:.3} s planning, predicted max p = {:.5}; realised over {} runs: {} reached, max p = {:.5} (δ = {delta})",
            report.outcome.kind(),
            p.duration_s,
            p.actions.len(),
            report.lower_bound_s,
            wall_s,
            p.max_p,
            realised.len(),
            reached,
            json.realised_max_p.unwrap_or(f64::NAN)
        ),
        None => say!(
            "{}: no plan found ({:.3} s planning, map: {})",
            report.outcome.kind(),
            wall_s,
            options.prior_map.as_str()
        ),
    }
    for f in files {
        say!("  wrote {}", f.display());
    }
    Ok(())
}
