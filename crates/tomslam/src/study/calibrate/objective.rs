//! The objective: the increments fitted from a candidate's SLAM data against the published
//! ones, the forward-pass term that keeps the paper's regime, and the cost function the
//! search minimises.

use super::knobs::candidate;
use super::{ActionMatch, CalibrateError, CalibrateOptions, Evaluation, ForwardPass, REPORT_RANGE};
use crate::collect::collect;
use crate::model::reach::progress_ratio;
use crate::model::{Model, PMap, paper_model};
use crate::pipeline::fit::fit_scenario_model;
use crate::progress::{Progress, Silent};
use crate::scenario::{Scenario, ScenarioConfig};
use argmin::core::CostFunction;
use std::sync::Mutex;

/// Cost of a candidate whose data cannot be fitted (an action without enough rows).
pub(super) const INFEASIBLE_COST: f64 = 100.0;

/// Drives every forward action of `scenario` all the way from the start (one seed) and
/// reports the largest `p` before the destination.
pub fn forward_passes(scenario: &Scenario, seed: u64) -> Result<Vec<ForwardPass>, CalibrateError> {
    let delta = scenario.task.delta;
    let mut out = Vec::new();
    for a in scenario.actions.iter().filter(|a| a.delta_d_m() < 0.0) {
        let n = (scenario.d0_m() / a.delta_d_m().abs()).ceil() as usize;
        let fail = |message: String| CalibrateError::Collect {
            knobs: format!(
                "scenario `{}`, {} driven all the way",
                scenario.name, a.name
            ),
            message,
        };
        let mut script =
            crate::control::Script::parse(&format!("{}*{n}", a.name), &scenario.actions)
                .map_err(|e| fail(e.to_string()))?;
        let opts = crate::mission::RunOptions {
            seed,
            record_scans: false,
            ..crate::mission::RunOptions::default()
        };
        let log = crate::mission::run_mission(scenario, &mut script, &opts)
            .map_err(|e| fail(e.to_string()))?;
        let before = log.steps.iter().filter(|r| r.d_m > 1e-9);
        let max_p = before.clone().map(|r| r.p).fold(0.0, f64::max);
        out.push(ForwardPass {
            action: a.name.clone(),
            max_p,
            d_first_over_delta_m: before.clone().find(|r| r.p > delta).map(|r| r.d_m),
        });
    }
    Ok(out)
}

/// The penalty of forward passes that do not pass `margin·δ`: `Σ (ln(margin·δ / max p))₊²`.
pub(super) fn forward_penalty(passes: &[ForwardPass], delta: f64, margin: f64) -> f64 {
    passes
        .iter()
        .map(|f| (margin * delta / f.max_p.max(1e-12)).ln().max(0.0).powi(2))
        .sum()
}

/// Log-spaced points on `[lo, hi]`.
fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| {
            let t = if n > 1 {
                k as f64 / (n - 1) as f64
            } else {
                0.0
            };
            (lo.ln() + t * (hi.ln() - lo.ln())).exp()
        })
        .collect()
}

/// `|f(p) − p|`, kept away from 0 so its logarithm is finite.
fn increment(map: &PMap, p: f64) -> f64 {
    (map.eval(p) - p).abs().max(1e-12)
}

/// The drive actions of `scenario` with the paper's map of the same name.
pub(super) fn paper_maps(scenario: &Scenario) -> Vec<(String, PMap)> {
    let paper = paper_model();
    scenario
        .actions
        .iter()
        .filter(|a| !a.is_rotation())
        .filter_map(|a| {
            paper
                .action_index(&a.name)
                .map(|i| (a.name.clone(), paper.actions[i].p_map.clone()))
        })
        .filter(|(_, m)| matches!(m, PMap::PowerLaw { .. }))
        .collect()
}

/// Collects the scenario's data with its own protocol, fits it as the pipeline does, and
/// compares each paper-named drive action with the published map.
pub fn match_paper(
    scenario: &Scenario,
    seed: u64,
    p_lo: f64,
    n_grid: usize,
) -> Result<Result<Vec<ActionMatch>, String>, CalibrateError> {
    let targets = paper_maps(scenario);
    if targets.is_empty() {
        return Err(CalibrateError::NoPaperActions);
    }
    let model = match collect_and_fit(scenario, seed)? {
        Ok(m) => m,
        Err(why) => return Ok(Err(why)),
    };
    Ok(Ok(match_model(scenario, &model, p_lo, n_grid).0))
}

/// The fitted `model`'s increments against the published ones, per paper-named drive action,
/// and its [`progress_ratio`] at `δ`.
pub(super) fn match_model(
    scenario: &Scenario,
    model: &Model,
    p_lo: f64,
    n_grid: usize,
) -> (Vec<ActionMatch>, Option<f64>) {
    let targets = paper_maps(scenario);
    let delta = scenario.task.delta;
    let grid = log_grid(p_lo, delta, n_grid);
    let fine = log_grid(REPORT_RANGE[0], REPORT_RANGE[1], 61);
    let curve_grid = log_grid(p_lo, delta, 60);
    let mut out = Vec::new();
    for (name, paper) in targets {
        let Some(i) = model.action_index(&name) else {
            continue;
        };
        let fitted = &model.actions[i].p_map;
        let ln_err = |p: f64| (increment(fitted, p) / increment(&paper, p)).ln();
        let rms = (grid.iter().map(|&p| ln_err(p).powi(2)).sum::<f64>() / grid.len() as f64).sqrt();
        let max_rel = fine
            .iter()
            .map(|&p| (increment(fitted, p) / increment(&paper, p) - 1.0).abs())
            .fold(0.0, f64::max);
        let (alpha, beta) = match fitted {
            PMap::PowerLaw { alpha, beta, .. } => (Some(*alpha), Some(*beta)),
            _ => (None, None),
        };
        let (paper_alpha, paper_beta) = match paper {
            PMap::PowerLaw { alpha, beta, .. } => (alpha, beta),
            _ => (f64::NAN, f64::NAN),
        };
        out.push(ActionMatch {
            action: name,
            alpha,
            beta,
            paper_alpha,
            paper_beta,
            max_rel_error: max_rel,
            rms_log_error: rms,
            curve: curve_grid
                .iter()
                .map(|&p| [p, increment(fitted, p), increment(&paper, p)])
                .collect(),
        });
    }
    (out, progress_ratio(model, delta))
}

/// Collects the scenario's data with its own protocol and fits it as the pipeline does (`Err`
/// inside: the data cannot be fitted).
pub(super) fn collect_and_fit(
    scenario: &Scenario,
    seed: u64,
) -> Result<Result<Model, String>, CalibrateError> {
    let data = collect(scenario, &scenario.collect, seed, &Silent).map_err(|e| {
        CalibrateError::Collect {
            knobs: format!("scenario `{}`", scenario.name),
            message: e.to_string(),
        }
    })?;
    let w0 = crate::pipeline::ReproduceConfig::full(scenario, seed).w0_rule;
    Ok(fit_scenario_model(scenario, &data, w0)
        .map(|(m, _)| m)
        .map_err(|e| e.to_string()))
}

/// The penalty of a progress ratio below `margin`: `(ln(margin / ratio))₊²`, the ratio
/// floored at 0.01.
pub(super) fn law_penalty(ratio: Option<f64>, margin: f64) -> f64 {
    let r = ratio.unwrap_or(0.0).max(0.01);
    (margin / r).ln().max(0.0).powi(2)
}

/// `J` from per-action matches: the mean squared log error over actions and grid points.
pub(super) fn objective_of(matches: &[ActionMatch]) -> f64 {
    if matches.is_empty() {
        return INFEASIBLE_COST;
    }
    matches.iter().map(|m| m.rms_log_error.powi(2)).sum::<f64>() / matches.len() as f64
}

/// The search's state shared with the cost function.
pub(super) struct Tracker {
    pub(super) history: Vec<Evaluation>,
    pub(super) best: Option<(f64, Vec<f64>)>,
    pub(super) last_failure: Option<String>,
    pub(super) error: Option<CalibrateError>,
}

/// The objective as an argmin cost function on the search coordinates.
pub(super) struct Objective<'a> {
    pub(super) base: &'a ScenarioConfig,
    pub(super) options: &'a CalibrateOptions,
    pub(super) tracker: &'a Mutex<Tracker>,
    pub(super) progress: &'a dyn Progress,
}

/// The sentinel error that ends the search when the evaluation budget is spent.
#[derive(Debug, thiserror::Error)]
#[error("evaluation budget spent")]
pub(super) struct BudgetSpent;

impl Objective<'_> {
    /// Knob values of search coordinates, clamped into bounds, and the distance outside them.
    fn values(&self, x: &[f64]) -> (Vec<f64>, f64) {
        let mut outside = 0.0;
        let values = self
            .options
            .knobs
            .iter()
            .zip(x)
            .map(|(k, &xi)| {
                let [lo, hi] = k.bounds();
                let (lo_x, hi_x) = if k.logarithmic() {
                    (lo.ln(), hi.ln())
                } else {
                    (lo, hi)
                };
                let c = xi.clamp(lo_x, hi_x);
                outside += (xi - c).abs();
                if k.logarithmic() { c.exp() } else { c }
            })
            .collect();
        (values, outside)
    }

    fn evaluate(&self, values: &[f64]) -> Result<f64, CalibrateError> {
        let scenario = candidate(self.base, &self.options.knobs, values, &self.options.name)?;
        let o = self.options;
        let checked = scenario.validate()?;
        let forward = if o.forward_margin > 0.0 {
            forward_penalty(
                &forward_passes(&checked, o.seed)?,
                checked.task.delta,
                o.forward_margin,
            )
        } else {
            0.0
        };
        Ok(forward
            + match collect_and_fit(&checked, o.seed)? {
                Ok(model) => {
                    let (m, ratio) = match_model(&checked, &model, o.p_lo, o.n_grid);
                    objective_of(&m)
                        + if o.law_margin > 0.0 {
                            law_penalty(ratio, o.law_margin)
                        } else {
                            0.0
                        }
                }
                Err(why) => {
                    if let Ok(mut t) = self.tracker.lock() {
                        t.last_failure = Some(why);
                    }
                    INFEASIBLE_COST
                }
            })
    }
}

impl CostFunction for Objective<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        let spent = self
            .tracker
            .lock()
            .map(|t| t.history.len() >= self.options.max_evals || t.error.is_some())
            .unwrap_or(true);
        if spent {
            return Err(BudgetSpent.into());
        }
        let (values, outside) = self.values(x);
        let j = match self.evaluate(&values) {
            Ok(j) => j + outside,
            Err(e) => {
                if let Ok(mut t) = self.tracker.lock() {
                    t.error = Some(e);
                }
                // Nelder–Mead's first simplex does not pass errors on; the stored error ends
                // the search at the next evaluation instead.
                INFEASIBLE_COST
            }
        };
        self.progress.tick();
        if let Ok(mut t) = self.tracker.lock() {
            if t.best.as_ref().is_none_or(|(b, _)| j < *b) {
                t.best = Some((j, values.clone()));
            }
            t.history.push(Evaluation {
                values,
                objective: j,
            });
        }
        Ok(j)
    }
}
