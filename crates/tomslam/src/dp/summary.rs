//! One solve with everything said about it: the law, and the summary that `tomslam solve`
//! writes to `summary.json` and the Python `solve` returns — the solver and its settings, the
//! value from the start (the certified bracket, or the paper solver's value and iterations
//! against the paper's 14), the law's worst-case rollout on the model, and optionally the exact
//! optimum from the start.

use super::certified::{DEFAULT_N_P, check_start, solve_certified_with_progress};
use super::oracle::exact_min_time;
use super::paper::{BeyondStart, PAPER_ITERATIONS, PaperOptions, solve_paper};
use super::rollout::{Noise, RolloutTermination, rollout, summarize};
use super::{ControlLaw, DpError, Problem, SolveOptions, Termination};
use crate::progress::Progress;
use serde::Serialize;
use std::time::Instant;

/// Which solver to run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Solver {
    /// Certified upper and lower bounds by label-setting ([`super::solve_certified`]).
    #[default]
    Certified,
    /// The algorithm of Section III-C as written ([`solve_paper`]); no guarantee.
    Paper,
}

impl std::fmt::Display for Solver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Solver::Certified => "certified",
            Solver::Paper => "paper",
        })
    }
}

/// The solver and its settings.
#[derive(Clone, Debug, PartialEq)]
pub struct SolveSettings {
    /// Which solver.
    pub solver: Solver,
    /// Grid nodes on `p` (default: [`DEFAULT_N_P`] certified, 100 paper).
    pub n_p: Option<usize>,
    /// Grid nodes on `d` (default: an exact spacing certified, 100 paper).
    pub n_d: Option<usize>,
    /// The paper solver's tolerance `ε` (s).
    pub epsilon: f64,
    /// The paper solver's convention for successors beyond the start.
    pub beyond_start: BeyondStart,
    /// Also run the exact oracle from the start.
    pub exact: bool,
}

impl Default for SolveSettings {
    fn default() -> Self {
        Self {
            solver: Solver::Certified,
            n_p: None,
            n_d: None,
            epsilon: 0.1,
            beyond_start: BeyondStart::Clamp,
            exact: false,
        }
    }
}

/// Labels of the exact oracle's search before it gives up.
const EXACT_MAX_LABELS: usize = 50_000_000;
/// Steps of the rollout before it gives up.
const ROLLOUT_MAX_STEPS: usize = 100_000;

/// What a solve found, field for field as `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolveSummary {
    /// Which solver.
    pub solver: Solver,
    /// What the model is (a preset name or a file).
    pub model: String,
    /// `δ`.
    pub delta: f64,
    /// `d0` (m).
    pub d0_m: f64,
    /// `p0`.
    pub p0: f64,
    /// Grid nodes on `p`.
    pub n_p: usize,
    /// Grid nodes on `d`.
    pub n_d: usize,
    /// Certified upper bound on `V(p0, d0)` (s).
    pub v_start_upper_s: Option<f64>,
    /// Certified lower bound on `V(p0, d0)` (s).
    pub v_start_lower_s: Option<f64>,
    /// The paper solver's `V(p0, d0)` (s; no guarantee).
    pub v_start_paper_s: Option<f64>,
    /// The paper solver's sweeps.
    pub iterations: Option<usize>,
    /// The paper solver's convention beyond the start.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beyond_start: Option<BeyondStart>,
    /// The sweeps the paper reports (14), beside ours.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub paper_iterations: Option<usize>,
    /// Largest change of the last sweep (s).
    pub residual: f64,
    /// How the iteration ended.
    pub termination: Termination,
    /// Wall-clock time of the solve (s).
    pub solve_time_s: f64,
    /// The law's rollout on the model with the error at its worst every step: time (s).
    pub rollout_time_s: f64,
    /// How the rollout ended.
    pub rollout_termination: RolloutTermination,
    /// Its steps with `p > δ`.
    pub rollout_violations: usize,
    /// Its actions.
    pub rollout_actions: Vec<String>,
    /// Its actions, run-length encoded (`fwd15×10`).
    pub rollout_summary: String,
    /// The exact optimum from the start (s; infinite when there is none), if asked for.
    pub exact_time_s: Option<f64>,
    /// Its actions, run-length encoded.
    pub exact_actions: Option<String>,
}

impl SolveSummary {
    fn new(
        settings: &SolveSettings,
        model: &str,
        problem: &Problem,
        (n_p, n_d): (usize, usize),
        (residual, termination): (f64, Termination),
    ) -> Self {
        Self {
            solver: settings.solver,
            model: model.to_owned(),
            delta: problem.delta(),
            d0_m: problem.d0_m(),
            p0: problem.p0(),
            n_p,
            n_d,
            v_start_upper_s: None,
            v_start_lower_s: None,
            v_start_paper_s: None,
            iterations: None,
            beyond_start: None,
            paper_iterations: None,
            residual,
            termination,
            solve_time_s: 0.0,
            rollout_time_s: 0.0,
            rollout_termination: RolloutTermination::MaxSteps,
            rollout_violations: 0,
            rollout_actions: vec![],
            rollout_summary: String::new(),
            exact_time_s: None,
            exact_actions: None,
        }
    }
}

/// Solves `problem` with `settings`, then rolls the law out from the start on the model with
/// the error at its worst every step (and runs the exact oracle if asked). `model` labels the
/// model in the summary; `progress` follows the certified solve.
///
/// # Errors
/// The solver's [`DpError`]s, including [`check_start`]'s when the certified law has no
/// action from the start.
pub fn solve_and_summarise(
    problem: &Problem,
    model: &str,
    settings: &SolveSettings,
    progress: &dyn Progress,
) -> Result<(ControlLaw, SolveSummary), DpError> {
    let t0 = Instant::now();
    let (law, mut summary) = match settings.solver {
        Solver::Certified => {
            let opts = SolveOptions {
                n_p: settings.n_p.unwrap_or(DEFAULT_N_P),
                n_d: settings.n_d,
            };
            let sol = solve_certified_with_progress(problem, &opts, progress)?;
            let (lo, up) = check_start(problem, &sol)?;
            let residual = sol.upper_report.residual.max(sol.lower_report.residual);
            let grid = (sol.grid.n_p(), sol.grid.n_d());
            let s = SolveSummary {
                v_start_upper_s: Some(up),
                v_start_lower_s: Some(lo),
                ..SolveSummary::new(
                    settings,
                    model,
                    problem,
                    grid,
                    (residual, sol.upper_report.termination),
                )
            };
            (sol.into_control_law(problem), s)
        }
        Solver::Paper => {
            let (n_p, n_d) = (settings.n_p.unwrap_or(100), settings.n_d.unwrap_or(100));
            let options = PaperOptions {
                n_p,
                n_d,
                epsilon: settings.epsilon,
                beyond_start: settings.beyond_start,
                ..PaperOptions::default()
            };
            let sol = solve_paper(problem, &options)?;
            let start = problem.start();
            let s = SolveSummary {
                v_start_paper_s: Some(sol.value_at(start.p, start.d_m)),
                iterations: Some(sol.report.iterations),
                beyond_start: Some(options.beyond_start),
                paper_iterations: Some(PAPER_ITERATIONS),
                ..SolveSummary::new(
                    settings,
                    model,
                    problem,
                    (n_p, n_d),
                    (sol.report.residual, sol.report.termination),
                )
            };
            (sol.control_law(problem), s)
        }
    };
    summary.solve_time_s = t0.elapsed().as_secs_f64();
    let names = problem.model().action_names();
    let start = problem.start();
    let r = rollout(problem, &law, start, Noise::WorstCase, ROLLOUT_MAX_STEPS);
    summary.rollout_time_s = r.time_s;
    summary.rollout_termination = r.termination;
    summary.rollout_violations = r.violations.len();
    summary.rollout_actions = r.actions.iter().map(|&a| names[a].clone()).collect();
    summary.rollout_summary = summarize(&names, &r.actions);
    if settings.exact {
        let ex = exact_min_time(problem, start, EXACT_MAX_LABELS)?;
        summary.exact_time_s = Some(ex.as_ref().map_or(f64::INFINITY, |e| e.time_s));
        summary.exact_actions = ex.map(|e| summarize(&names, &e.actions));
    }
    Ok((law, summary))
}
