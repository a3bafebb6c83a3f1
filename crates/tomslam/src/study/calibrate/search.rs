//! The search: Nelder–Mead (argmin) on the knobs' coordinates from their starts.

use super::knobs::Knob;
use super::objective::{BudgetSpent, INFEASIBLE_COST, Objective, Tracker};
use super::{CalibrateError, CalibrateOptions, Evaluation};
use crate::progress::Progress;
use crate::scenario::ScenarioConfig;
use argmin::core::{Executor, State};
use argmin::solver::neldermead::NelderMead;
use std::sync::Mutex;

/// The start of each knob: its value in the base if inside the bounds (and positive for a
/// logarithmic knob), else the knob's default start.
fn starts(base: &ScenarioConfig, knobs: &[Knob]) -> Vec<f64> {
    knobs
        .iter()
        .map(|k| {
            let v = k.base_value(base);
            let [lo, hi] = k.bounds();
            if v >= lo && v <= hi && (v > 0.0 || !k.logarithmic()) {
                v
            } else {
                k.default_start()
            }
        })
        .collect()
}

/// What the search returns: the start, the best values, whether it converged and the history.
pub(super) struct Search {
    pub(super) start: Vec<f64>,
    pub(super) best: Vec<f64>,
    pub(super) converged: bool,
    pub(super) history: Vec<Evaluation>,
}

/// Nelder–Mead from the knobs' starts; the best candidate seen.
pub(super) fn search(
    base: &ScenarioConfig,
    options: &CalibrateOptions,
    progress: &dyn Progress,
) -> Result<Search, CalibrateError> {
    let start = starts(base, &options.knobs);
    let to_x = |k: &Knob, v: f64| if k.logarithmic() { v.ln() } else { v };
    let x0: Vec<f64> = options
        .knobs
        .iter()
        .zip(&start)
        .map(|(k, &v)| to_x(k, v))
        .collect();
    // The first simplex: the start and one step per knob (a factor 1.6, or 0.3 linear).
    let mut simplex = vec![x0.clone()];
    for (i, k) in options.knobs.iter().enumerate() {
        let mut x = x0.clone();
        let step = if k.logarithmic() { 0.47 } else { -0.3 };
        x[i] += step;
        simplex.push(x);
    }
    progress.stage("calibrate", options.max_evals as u64);
    let tracker = Mutex::new(Tracker {
        history: Vec::new(),
        best: None,
        last_failure: None,
        error: None,
    });
    let objective = Objective {
        base,
        options,
        tracker: &tracker,
        progress,
    };
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(options.sd_tolerance)
        .map_err(|e| CalibrateError::Solver(e.to_string()))?;
    let run = Executor::new(objective, solver)
        .configure(|s| s.max_iters(options.max_evals as u64))
        .run();
    let converged = match &run {
        Ok(r) => {
            r.state().get_termination_reason()
                == Some(&argmin::core::TerminationReason::SolverConverged)
        }
        Err(e) if e.downcast_ref::<BudgetSpent>().is_some() => false,
        Err(e) => return Err(CalibrateError::Solver(e.to_string())),
    };
    let tracker = tracker
        .into_inner()
        .map_err(|e| CalibrateError::Solver(e.to_string()))?;
    if let Some(e) = tracker.error {
        return Err(e);
    }
    let (best_j, best) = tracker
        .best
        .ok_or_else(|| CalibrateError::Solver("no evaluation was made".to_owned()))?;
    if best_j >= INFEASIBLE_COST {
        return Err(CalibrateError::NoFeasibleCandidate(
            tracker.last_failure.unwrap_or_default(),
        ));
    }
    Ok(Search {
        start,
        best,
        converged,
        history: tracker.history,
    })
}
