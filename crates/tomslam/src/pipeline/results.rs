//! The results of a reproduction ([`ReproduceResults`]) and its other artefacts.

use super::ReproduceConfig;
use super::evaluate::{self, ControllerKey, ControllerResult, Skipped, SweepEntry};
use super::findings;
use super::fit::{FittedAction, FittedModel};
use super::plan::{DecisionTiming, OpenLoopPlan};
use super::solve::{self, DpSummary, SolvedLaw};
use crate::collect::Transition;
use crate::mission::MissionLog;
use serde::Serialize;

/// Everything a reproduction produced, as written to `results.json`.
#[derive(Clone, Debug, Serialize)]
pub struct ReproduceResults {
    /// Scenario name.
    pub scenario: String,
    /// The configuration.
    pub config: ReproduceConfig,
    /// `δ`.
    pub delta: f64,
    /// `d0` of the DP (m): the longest leg's length, the path's without waypoints (the laws
    /// are solved for it, [`solve::solve_law`]).
    pub d0_m: f64,
    /// Transitions collected.
    pub transitions: usize,
    /// Collection runs.
    pub collection_runs: usize,
    /// The fitted model per action.
    pub fit: Vec<FittedAction>,
    /// The DP solution on the fitted model.
    pub dp: Option<DpSummary>,
    /// Why the fitted model's DP has no value from the start, if it has none.
    pub dp_infeasible: Option<String>,
    /// When the fitted model has a law from the start: whether the same data, refitted with
    /// the power laws' floor lowered from the paper's 0.0005 to [`LOW_FLOOR`], still gives one.
    /// `false` means the law owes its existence to the floor rule (below the floor every action
    /// maps `p` to the floor, so drives that start below it are almost free in the model).
    ///
    /// [`LOW_FLOOR`]: crate::pipeline::LOW_FLOOR
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dp_with_low_floor: Option<bool>,
    /// The fitted model's progress ratio at `δ` ([`crate::model::reach::progress_ratio`]):
    /// above 1, backing up lowers `p` per metre faster than driving on raises it, worst case.
    pub progress_ratio: Option<f64>,
    /// The same for the paper's published model (1.125), when its actions are the scenario's.
    pub paper_progress_ratio: Option<f64>,
    /// The DP solution on the paper's published model (Section IV-A).
    pub dp_paper_model: Option<DpSummary>,
    /// Why that has no value from the start, if it has none.
    pub dp_paper_model_infeasible: Option<String>,
    /// The paper's own solver (Section III-C) on its published model.
    pub paper_solver: Option<solve::PaperSolverSummary>,
    /// Why it did not run, if it did not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub paper_solver_not_run: Option<String>,
    /// The Section V option: models of new ground and of revisits, and their DP laws.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub two_models: Option<solve::RegimeSummary>,
    /// Why the option has no result, when it was asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub two_models_not_run: Option<String>,
    /// The open-loop plan from the start on the filter's covariance recursion.
    pub open_loop: Option<OpenLoopPlan>,
    /// Why there is none, if there is none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub open_loop_infeasible: Option<String>,
    /// Monte Carlo results: the planner, the DP laws, the heuristic and the baselines.
    pub controllers: Vec<ControllerResult>,
    /// Controllers the scenario could not support, with the reason (omitted when empty).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub skipped: Vec<Skipped>,
    /// The hysteresis sweep, on its training seeds.
    pub sweep: Vec<SweepEntry>,
    /// The excursion-rule sweep ([`evaluate::excursion_grid`]), on the same training seeds.
    pub excursion_sweep: Vec<evaluate::ExcursionEntry>,
    /// The excursion rules' margin as measured on the training seeds
    /// ([`crate::plan::margin::measure_margin`]); `None` where the configuration fixes it
    /// ([`ReproduceConfig::excursion_margin`]) or there is no excursion rule.
    pub excursion_margin: Option<crate::plan::margin::MeasuredMargin>,
    /// First seed of the sweep's training runs ([`ReproduceConfig::sweep_training_seed`];
    /// `runs` seeds from there).
    pub sweep_training_seed: u64,
    /// The DP law with the fewest failures, then the shortest mean time.
    pub best_dp: ControllerKey,
    /// Mean time of that DP law / mean time of the paper's heuristic, in our runs (`None`
    /// when the heuristic was skipped).
    pub ratio_dp_to_heuristic: Option<f64>,
    /// The paper's 1220 s / 1409 s.
    pub paper_ratio_dp_to_heuristic: f64,
    /// The findings, including why the DP law loses where it does: typed values, written
    /// to `results.json` as their plain-language text.
    pub findings: Vec<findings::Finding>,
}

impl ReproduceResults {
    /// [`ReproduceResults::d0_m`] to the centimetre, as the report and the command line show
    /// it (a leg's length has many digits).
    pub fn d0_shown_m(&self) -> f64 {
        (self.d0_m * 100.0).round() / 100.0
    }

    /// The result of a controller, if it ran.
    pub fn controller(&self, key: ControllerKey) -> Option<&ControllerResult> {
        self.controllers.iter().find(|c| c.key == key)
    }
}

/// The artefacts of a reproduction besides the results: the model, the laws, the data and one
/// recorded mission per headline controller, for figures.
pub struct ReproduceArtefacts {
    /// The fitted model, its fit report and table.
    pub fitted: FittedModel,
    /// The DP laws that have a value from the start.
    pub laws: Vec<(ControllerKey, SolvedLaw)>,
    /// The collected transitions.
    pub data: Vec<Transition>,
    /// A recorded run (base seed) of the planner, the best DP law, the paper's heuristic and
    /// the DP law on the fitted model (those that ran).
    pub runs: Vec<(ControllerKey, MissionLog)>,
    /// Wall-clock planning times: the open-loop plan (s) and the planner's decisions in the
    /// Monte Carlo runs (not deterministic, so not in the results).
    pub timings: Timings,
}

/// Wall-clock times of the planner (vary from run to run; written to `timings.json`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Timings {
    /// The open-loop plan from the start (s).
    pub open_loop_plan_s: Option<f64>,
    /// The receding-horizon planner's decisions over all Monte Carlo runs.
    pub planner_decisions: Option<DecisionTiming>,
}

impl ReproduceArtefacts {
    /// The recorded run of a controller, if any.
    pub fn run(&self, key: ControllerKey) -> Option<&MissionLog> {
        self.runs.iter().find(|(k, _)| *k == key).map(|(_, l)| l)
    }
}
