//! The open-loop plan study of `tomslam plan` (and the Python `plan`): the minimum-time plan
//! from the start on the filter's covariance recursion, checked against SLAM runs of the same
//! plan — with `plan.json` ([`PlanSummary`]) and `plan.csv` ([`PlanStudy::csv`]) as both
//! front ends write them.

use crate::dp::law::heading_str;
use crate::ekf::EkfError;
use crate::mission::MissionError;
use crate::plan::{
    Plan, PlanError, PlanOptions, PlanOutcome, PlanReport, PlanState, PriorMap, Realisation, plan,
    realise,
};
use crate::progress::Progress;
use crate::scenario::Scenario;
use serde::Serialize;
use std::time::Instant;

/// What can stop a study.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The start state could not be built.
    #[error("building the start state: {0}")]
    Start(#[source] EkfError),
    /// The search failed (bad options).
    #[error("planning: {0}")]
    Plan(#[source] PlanError),
    /// A SLAM run of the plan failed.
    #[error("SLAM run of the plan failed: {0}")]
    Realise(#[source] MissionError),
}

/// What a study computed.
#[derive(Clone, Debug)]
pub struct PlanStudy {
    /// The search's settings.
    pub options: PlanOptions,
    /// Base seed of the SLAM runs.
    pub seed: u64,
    /// The search's report.
    pub report: PlanReport,
    /// Wall-clock time of the search (s; not deterministic).
    pub wall_s: f64,
    /// The plan, if the search found one.
    pub found: Option<Plan>,
    /// The SLAM runs of the plan, if there is one.
    pub realised: Option<Realisation>,
    /// Per planned step: realised mean, min and max of `p` (NaN where no run got there).
    pub stats: Vec<[f64; 3]>,
}

/// `plan.json`, field for field.
#[derive(Clone, Debug, Serialize)]
pub struct PlanSummary<'a> {
    /// The scenario's name.
    pub scenario: &'a str,
    /// `optimal`, `budget`, `heuristic` or `infeasible`.
    pub outcome: &'static str,
    /// What the outcome proves, in words.
    pub certificate: String,
    /// The plan's duration (s).
    pub duration_s: Option<f64>,
    /// The proved lower bound on the minimum time (s).
    pub lower_bound_s: f64,
    /// Duration minus lower bound, where proved (s).
    pub gap_s: Option<f64>,
    /// The plan's actions.
    pub actions: Vec<String>,
    /// `δ`.
    pub delta: f64,
    /// The margin below `δ`.
    pub margin: f64,
    /// Whether the scenario's beacons are a prior map.
    pub prior_map: bool,
    /// `scenario` or `mapped`.
    pub map: &'static str,
    /// The search's budget of expansions.
    pub budget: usize,
    /// Wall-clock time of the search (s).
    pub planning_wall_time_s: f64,
    /// SLAM runs of the plan.
    pub runs: usize,
    /// Their base seed.
    pub seed: u64,
    /// Runs that reached the destination.
    pub realised_reached: usize,
    /// Largest realised `p` at a decision step.
    pub realised_max_p: Option<f64>,
    /// Realised decision steps with `p > δ`, over all runs.
    pub realised_steps_over_delta: usize,
    /// The search's report.
    pub report: &'a PlanReport,
}

/// Plans from the start of `scenario` with `options`, then runs the plan (if any) as a script
/// over `runs` seeds from `seed`.
///
/// # Errors
/// [`StudyError`] when the start state, the search or a SLAM run fails.
pub fn study(
    scenario: &Scenario,
    options: PlanOptions,
    runs: usize,
    seed: u64,
    progress: &dyn Progress,
) -> Result<PlanStudy, StudyError> {
    let start = PlanState::start(scenario).map_err(StudyError::Start)?;
    let t0 = Instant::now();
    let report = plan(scenario, &start, &options, None).map_err(StudyError::Plan)?;
    let wall_s = t0.elapsed().as_secs_f64();
    let found = report.outcome.plan().cloned();
    let realised = match &found {
        Some(p) => {
            Some(realise(scenario, &p.actions, runs, seed, progress).map_err(StudyError::Realise)?)
        }
        None => None,
    };
    let stats: Vec<[f64; 3]> = match (&found, &realised) {
        (Some(p), Some(r)) => (0..p.steps.len())
            .map(|k| r.p_mean_min_max.get(k).copied().unwrap_or([f64::NAN; 3]))
            .collect(),
        _ => Vec::new(),
    };
    Ok(PlanStudy {
        options,
        seed,
        report,
        wall_s,
        found,
        realised,
        stats,
    })
}

/// The columns of `plan.csv`.
pub const CSV_COLUMNS: [&str; 9] = [
    "step",
    "action",
    "time_s",
    "d_m",
    "heading",
    "predicted_p",
    "realised_p_mean",
    "realised_p_min",
    "realised_p_max",
];

impl PlanStudy {
    /// SLAM runs of the plan (0 without a plan).
    pub fn runs(&self) -> usize {
        self.realised.as_ref().map_or(0, |r| r.runs)
    }

    /// The plan's action names (empty without a plan).
    pub fn action_names(&self, scenario: &Scenario) -> Vec<String> {
        self.found.as_ref().map_or_else(Vec::new, |p| {
            p.actions
                .iter()
                .map(|&a| scenario.actions[a].name.clone())
                .collect()
        })
    }

    /// The contents of `plan.json`.
    pub fn summary<'a>(&'a self, scenario: &'a Scenario) -> PlanSummary<'a> {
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
                    self.options.max_expansions
                ),
                *gap_s,
            ),
            PlanOutcome::Heuristic { .. } => ("heuristic (beam) search: no proof".to_owned(), None),
            PlanOutcome::Sampled {
                particles,
                rule,
                gap_s,
                ..
            } => (
                format!(
                    "sampled search: {} in lockstep reached within δ on {particles} sampled futures; no proof of feasibility or optimality, the gap is to the proved lower bound",
                    rule.as_deref().unwrap_or("no excursion rule")
                ),
                *gap_s,
            ),
        };
        PlanSummary {
            scenario: &scenario.name,
            outcome: self.report.outcome.kind(),
            certificate,
            duration_s: self.found.as_ref().map(|p| p.duration_s),
            lower_bound_s: self.report.lower_bound_s,
            gap_s,
            actions: self.action_names(scenario),
            delta: scenario.task.delta,
            margin: self.options.margin,
            prior_map: self.options.prior_map == PriorMap::Scenario,
            map: self.options.prior_map.as_str(),
            budget: self.options.max_expansions,
            planning_wall_time_s: self.wall_s,
            runs: self.runs(),
            seed: self.seed,
            realised_reached: self.realised.as_ref().map_or(0, |r| r.reached),
            realised_max_p: self.realised.as_ref().and_then(|r| r.max_p),
            realised_steps_over_delta: self.realised.as_ref().map_or(0, |r| r.steps_over_delta),
            report: &self.report,
        }
    }

    /// The bytes of `plan.csv`: one row per planned decision step ([`CSV_COLUMNS`]), predicted
    /// and realised `p`.
    ///
    /// # Errors
    /// The CSV writer's, which writes to memory and so fails only on a bug.
    pub fn csv(&self) -> Result<Vec<u8>, csv::Error> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(CSV_COLUMNS)?;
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
        w.into_inner().map_err(|e| csv::Error::from(e.into_error()))
    }
}
