//! Stage 3 of the pipeline, solve (Sections III-B/C): the certified minimal-time DP on the
//! fitted model and, for comparison, on the paper's published model (Section IV-A).

use super::ReproduceConfig;
use crate::dp::certified::{SolveOptions, check_start, solve_certified};
use crate::dp::law::ControlLaw;
use crate::dp::paper::{BeyondStart, PAPER_ITERATIONS, PaperOptions, solve_paper};
use crate::dp::rollout::{Noise, rollout, summarize};
use crate::dp::{DpError, Problem, Termination};
use crate::model::{Model, paper_model};
use crate::scenario::Scenario;
use serde::Serialize;
use std::sync::Arc;

/// The DP solution from the start state.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DpSummary {
    /// Grid nodes on `p` (per heading, before floor nodes).
    pub n_p: usize,
    /// Grid nodes on `d`.
    pub n_d: usize,
    /// Certified upper bound on `V(p0, d0)` (s), worst case over the model error.
    pub v_upper_s: f64,
    /// Lower bound on `V(p0, d0)` (s).
    pub v_lower_s: f64,
    /// The law's time on the model with `w = 0` (s).
    pub rollout_time_s: f64,
    /// The law's time on the model with `w = +w_i0` at every step (s).
    pub rollout_worst_case_s: f64,
    /// The law's actions from the start on the model (`w = 0`), run-length encoded.
    pub rollout_actions: String,
}

/// The paper's own solver (Section III-C, [`crate::dp::paper`]) on the paper's published
/// model with its settings (100 × 100 grid, `ε = 0.1`, successors beyond the start clamped to
/// the value at `d0`): how many sweeps it needs against the paper's 14, and how its law does.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PaperSolverSummary {
    /// The boundary convention beyond the start.
    pub beyond_start: BeyondStart,
    /// Sweeps until `max |V_{n+1} − V_n| ≤ ε`, or the limit.
    pub iterations: usize,
    /// Why it stopped.
    pub termination: Termination,
    /// The iterations the paper reports (Section IV-B).
    pub paper_iterations: usize,
    /// Its interpolated `V(0, d0)` (s; no guarantee).
    pub v_start_s: f64,
    /// Its law's time on the model with `w = 0` (s), if the rollout reached the destination.
    pub rollout_time_s: Option<f64>,
}

/// A DP law solved on one model, with its numbers from the start.
#[derive(Clone)]
pub struct SolvedLaw {
    /// Its law.
    pub law: Arc<ControlLaw>,
    /// Numbers from the start state.
    pub summary: DpSummary,
}

/// What the solve stage produces: each law, or why it has none (a message for the report).
#[derive(Clone)]
pub struct SolvedLaws {
    /// The DP on the fitted model.
    pub fitted: Result<SolvedLaw, String>,
    /// The DP on the paper's published model.
    pub published: Result<SolvedLaw, String>,
    /// The paper's own solver on its published model.
    pub paper_solver: Result<PaperSolverSummary, String>,
}

/// The solve stage: the certified DP on the fitted model and on the paper's published model
/// (the latter only when the scenario has the paper's nine action names).
pub fn solve_stage(scenario: &Scenario, fitted: &Model, config: &ReproduceConfig) -> SolvedLaws {
    let applies = paper_model()
        .actions
        .iter()
        .all(|a| scenario.action_index(&a.action.name).is_some());
    let not_paper =
        "the scenario's actions are not the paper's nine, so the published model does not apply";
    let (published, paper_solver) = if applies {
        (
            solve_law(&paper_model(), scenario, config)
                .map_err(|e| format!("dynamic programming: {e}")),
            paper_solver_summary().map_err(|e| format!("paper solver: {e}")),
        )
    } else {
        (Err(not_paper.to_owned()), Err(not_paper.to_owned()))
    };
    SolvedLaws {
        fitted: solve_law(fitted, scenario, config)
            .map_err(|e| format!("dynamic programming: {e}")),
        published,
        paper_solver,
    }
}

/// Runs the paper's solver on its published model with its published settings.
pub fn paper_solver_summary() -> Result<PaperSolverSummary, DpError> {
    let problem = Problem::from_model(paper_model(), None, None, None)?;
    let opts = PaperOptions::default();
    let sol = solve_paper(&problem, &opts)?;
    let law = sol.control_law(&problem);
    let r = rollout(&problem, &law, problem.start(), Noise::Zero, 10_000);
    let start = problem.start();
    Ok(PaperSolverSummary {
        beyond_start: opts.beyond_start,
        iterations: sol.report.iterations,
        termination: sol.report.termination,
        paper_iterations: PAPER_ITERATIONS,
        v_start_s: sol.value_at(start.p, start.d_m),
        rollout_time_s: r.succeeded().then_some(r.time_s),
    })
}

/// Solves the certified DP on `model` from `(p0 = 0, d0)`, with the law's rollout on the model;
/// `d0` is the longest leg's length ([`Scenario::longest_leg_m`], the path's without
/// waypoints), so that the law covers every leg.
pub fn solve_law(
    model: &Model,
    scenario: &Scenario,
    config: &ReproduceConfig,
) -> Result<SolvedLaw, DpError> {
    let problem = Problem::from_model(
        model.clone(),
        Some(scenario.task.delta),
        Some(scenario.longest_leg_m()),
        Some(0.0),
    )?;
    let solution = solve_certified(
        &problem,
        &SolveOptions {
            n_p: config.n_p,
            n_d: config.n_d,
        },
    )?;
    let (v_lower_s, v_upper_s) = check_start(&problem, &solution)?;
    let law = Arc::new(solution.control_law(&problem));
    Ok(summarise(&problem, law, config, (v_lower_s, v_upper_s)))
}

/// The law and its numbers from the start.
fn summarise(
    problem: &Problem,
    law: Arc<ControlLaw>,
    config: &ReproduceConfig,
    (v_lower_s, v_upper_s): (f64, f64),
) -> SolvedLaw {
    let problem = problem.clone();
    let zero = rollout(&problem, &law, problem.start(), Noise::Zero, 10_000);
    let worst = rollout(&problem, &law, problem.start(), Noise::WorstCase, 10_000);
    SolvedLaw {
        summary: DpSummary {
            n_p: config.n_p,
            n_d: law.d_nodes().len(),
            v_upper_s,
            v_lower_s,
            rollout_time_s: zero.time_s,
            rollout_worst_case_s: worst.time_s,
            rollout_actions: summarize(law.action_names(), &zero.actions),
        },
        law,
    }
}

/// The certified DP on the new-ground and on the revisit model (Section V option). The
/// new-ground law is kept even when it has no value from the start (its summary is then
/// `None`): it is only consulted at the frontier, and where it has no action the revisit law
/// decides ([`crate::control::RegimeLawController`]).
pub fn solve_regimes(
    scenario: &Scenario,
    models: &super::fit::RegimeModels,
    config: &ReproduceConfig,
) -> Result<(SolvedLaw, Option<DpSummary>, SolvedLaw), String> {
    fn what(what: &'static str) -> impl Fn(DpError) -> String {
        move |e| format!("dynamic programming on the {what} model: {e}")
    }
    let revisit = solve_law(&models.revisit, scenario, config).map_err(what("revisit"))?;
    let problem = Problem::from_model(
        models.new_ground.clone(),
        Some(scenario.task.delta),
        Some(scenario.longest_leg_m()),
        Some(0.0),
    )
    .map_err(what("new-ground"))?;
    let solution = solve_certified(
        &problem,
        &SolveOptions {
            n_p: config.n_p,
            n_d: config.n_d,
        },
    )
    .map_err(what("new-ground"))?;
    let law = Arc::new(solution.control_law(&problem));
    let (new_ground, summary) = match check_start(&problem, &solution) {
        Ok(bracket) => {
            let v = summarise(&problem, law, config, bracket);
            let summary = v.summary.clone();
            (v, Some(summary))
        }
        Err(_) => (
            summarise(&problem, law, config, (f64::INFINITY, f64::INFINITY)),
            None,
        ),
    };
    Ok((new_ground, summary, revisit))
}

/// What the Section V option found: the split fits and the DP on each regime's model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RegimeSummary {
    /// Per forward action: the fits on new ground and on revisits.
    pub fits: Vec<super::fit::RegimeFit>,
    /// The DP on the new-ground model from the start (`None`: no value from the start).
    pub new_ground_dp: Option<DpSummary>,
    /// The DP on the revisit model from the start.
    pub revisit_dp: DpSummary,
}
