//! Stage 3b of the pipeline, plan: the open-loop minimum-time plan from the start on the
//! filter's own covariance recursion ([`crate::plan`]; where turning back is necessary, the
//! sampled search's plan, [`crate::plan::sampled`]), the reference every controller's mean
//! time is compared with, and the receding-horizon planner as a controller.

use super::ReproduceConfig;
use crate::control::{ControlError, Controller, DecisionContext};
use crate::dp::rollout::summarize;
use crate::plan::sampled::SearchChoice;
use crate::plan::{PlanOptions, PlanState, Planner, PriorMap, plan};
use crate::scenario::Scenario;
use serde::Serialize;
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// The planner's options in the reproduction: the scenario's beacons as a prior map (with only
/// the beacons mapped so far no plan reaches the destination from the start of the corridor)
/// and the configured margin.
pub fn planner_options(config: &ReproduceConfig) -> PlanOptions {
    PlanOptions {
        margin: config.planner_margin,
        prior_map: PriorMap::Scenario,
        ..PlanOptions::default()
    }
}

/// The open-loop plan from the start, as `results.json` records it (no wall-clock time).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OpenLoopPlan {
    /// `optimal`, `budget` (best plan within `gap_s` of the proved bound), `infeasible`,
    /// `heuristic` or `sampled` (shown on sampled futures, `gap_s` to the proved bound).
    pub outcome: String,
    /// The plan's time to the destination (s), if there is a plan.
    pub time_s: Option<f64>,
    /// Proved lower bound on the minimum time (s).
    pub lower_bound_s: f64,
    /// `time_s − lower_bound_s`.
    pub gap_s: Option<f64>,
    /// The plan's actions, run-length encoded.
    pub actions: String,
    /// Largest predicted `p` along the plan.
    pub max_p: Option<f64>,
    /// The margin below `δ`.
    pub margin: f64,
    /// Whether the prediction assumed the scenario's beacons (prior map).
    pub prior_map: bool,
    /// Labels expanded by the search.
    pub expanded: usize,
    /// Labels generated (covariances predicted).
    pub generated: usize,
}

/// The plan stage: the open-loop plan from the start and the wall time it took (s).
pub fn plan_stage(
    scenario: &Scenario,
    config: &ReproduceConfig,
) -> Result<(OpenLoopPlan, f64), String> {
    let mut options = planner_options(config);
    options.mode = SearchChoice::Auto
        .mode(scenario, options.margin, config.plan_particles)
        .map_err(|e| e.to_string())?;
    let start = PlanState::start(scenario).map_err(|e| e.to_string())?;
    let t0 = Instant::now();
    let report = plan(scenario, &start, &options, None).map_err(|e| e.to_string())?;
    let wall_s = t0.elapsed().as_secs_f64();
    let found = report.outcome.plan();
    let summary = OpenLoopPlan {
        outcome: report.outcome.kind().to_owned(),
        time_s: found.map(|p| p.duration_s),
        lower_bound_s: report.lower_bound_s,
        gap_s: found.map(|p| p.duration_s - report.lower_bound_s),
        actions: found.map_or(String::new(), |p| {
            let names: Vec<String> = scenario.actions.iter().map(|a| a.name.clone()).collect();
            summarize(&names, &p.actions)
        }),
        max_p: found.map(|p| p.max_p),
        margin: options.margin,
        prior_map: options.prior_map == PriorMap::Scenario,
        expanded: report.counters.expanded,
        generated: report.counters.generated,
    };
    Ok((summary, wall_s))
}

/// Wall-clock time of a controller's decisions (not deterministic: never in `results.json`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct DecisionTiming {
    /// Decisions timed.
    pub decisions: usize,
    /// Total time in `choose` (s).
    pub total_s: f64,
    /// Longest single decision (s).
    pub max_s: f64,
}

impl DecisionTiming {
    /// Mean time per decision (s).
    pub fn mean_s(&self) -> f64 {
        self.total_s / self.decisions.max(1) as f64
    }
}

/// A controller whose decisions are timed into a shared [`DecisionTiming`].
#[derive(Clone)]
pub struct Timed<C> {
    inner: C,
    timing: Arc<Mutex<DecisionTiming>>,
}

impl<C> Timed<C> {
    /// Wraps `inner`; clones share `timing`.
    pub fn new(inner: C, timing: Arc<Mutex<DecisionTiming>>) -> Self {
        Self { inner, timing }
    }
}

impl<C: Controller> Controller for Timed<C> {
    fn name(&self) -> String {
        self.inner.name()
    }

    fn choose(&mut self, ctx: &DecisionContext<'_>) -> Result<usize, ControlError> {
        let t0 = Instant::now();
        let choice = self.inner.choose(ctx);
        let dt = t0.elapsed().as_secs_f64();
        if let Ok(mut t) = self.timing.lock() {
            t.decisions += 1;
            t.total_s += dt;
            t.max_s = t.max_s.max(dt);
        }
        choice
    }

    fn decided_by(&self) -> Option<&str> {
        self.inner.decided_by()
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    fn start_leg(&mut self, leg: &crate::control::LegStart) {
        self.inner.start_leg(leg);
    }
}

/// The receding-horizon planner for the reproduction.
pub fn planner(scenario: &Scenario, config: &ReproduceConfig) -> Result<Planner, String> {
    Planner::new(Arc::new(scenario.clone()), planner_options(config)).map_err(|e| e.to_string())
}
