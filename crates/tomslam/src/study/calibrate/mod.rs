//! Calibration of the simulator to the paper's published error-growth model (Section IV-A).
//!
//! The paper fitted `f_i(p) = p + α_i|p|^β_i` to data from its own SLAM simulation, whose
//! noise levels and building it did not publish. This module searches simulator parameters —
//! odometry noise, sensor noise and geometry, the [`Knob`]s — so that the increments fitted
//! from *our* SLAM data, by the pipeline's own collection ([`crate::collect::collect`] with the
//! scenario's `[collect]` protocol) and fit ([`crate::pipeline::fit::fit_scenario_model`]),
//! match the published ones:
//!
//! `J(θ) = mean over drive actions i and grid points p_j of (ln|f̂_i(p_j) − p_j| − ln|f_i(p_j) − p_j|)²`
//!
//! on `n_grid` points log-spaced over `p ∈ [p_lo, δ]`; `√J` is the RMS relative error in log
//! terms. A p-only model does not see how `p` starts from 0 at the exactly known start, so a
//! second term keeps the paper's regime: each forward action driven all the way from the start
//! must pass `forward_margin·δ` before the destination, else `(ln(forward_margin·δ / max p))²`
//! is added. The reported `rms_log_error` is that of the first term alone. The data are collected with one fixed seed for every candidate (common random
//! numbers), so `J` is a deterministic function of `θ` and the same seed gives the same
//! calibration. The search is argmin's Nelder–Mead on `ln θ` (a linear coordinate for knobs
//! that may be 0), starting from the scenario's values; each evaluation runs the collection's
//! SLAM runs in parallel. Values are kept inside each knob's bounds (a candidate outside is
//! clamped and pays a penalty proportional to its distance). The search stops when the
//! simplex's costs agree to `sd_tolerance`, or after `max_evals` evaluations; the best
//! candidate seen is returned either way.
//!
//! * `knobs`: the [`Knob`]s, their bounds and coordinates, and a [`candidate`] scenario;
//! * `objective`: the fitted increments against the published ones ([`match_paper`]), the
//!   forward-pass term ([`forward_passes`]) and the cost function of the search;
//! * `search`: Nelder–Mead from the knobs' starts;
//! * `scenario_file`: the calibrated scenario as TOML ([`calibrated_toml`]).

mod knobs;
mod objective;
mod scenario_file;
mod search;

pub use knobs::{Knob, candidate};
pub use objective::{ForwardPass, forward_passes, match_paper};
pub use scenario_file::calibrated_toml;

use crate::progress::Progress;
use crate::scenario::edit::has_fin_walls;
use crate::scenario::{ScenarioConfig, ScenarioError};
use objective::{
    collect_and_fit, forward_penalty, law_penalty, match_model, objective_of, paper_maps,
};
use search::{Search, search};
use serde::Serialize;

/// Range of `p` over which the per-action errors are reported (the range the calibration is judged on).
pub const REPORT_RANGE: [f64; 2] = [0.003, 0.015];

/// Settings of a calibration.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CalibrateOptions {
    /// The knobs to fit, in order.
    pub knobs: Vec<Knob>,
    /// Seed of the data collection (the same for every candidate).
    pub seed: u64,
    /// Largest number of objective evaluations (each one a full data collection and fit);
    /// at least one more than the number of knobs (the first simplex).
    pub max_evals: usize,
    /// Lower end of the `p` grid of the objective; the upper end is `δ`.
    pub p_lo: f64,
    /// Points of the `p` grid.
    pub n_grid: usize,
    /// Nelder–Mead stops when the standard deviation of the simplex's costs is below this.
    pub sd_tolerance: f64,
    /// Name of the calibrated scenario.
    pub name: String,
    /// Every forward action driven all the way from the start must pass `forward_margin·δ`
    /// before the destination; each that does not adds `(ln(forward_margin·δ / max p))²` to
    /// the objective. 0 turns the term off.
    pub forward_margin: f64,
    /// The fitted model's [`progress_ratio`](crate::model::reach::progress_ratio) at `δ` must reach `law_margin`, else
    /// `(ln(law_margin / ratio))²` is added (a ratio at or below 0.01, or none, counts as 0.01):
    /// the calibrated scenario's fitted model should be able to make progress by backing up,
    /// as the paper's published one can (1.125). 0 turns the term off.
    pub law_margin: f64,
}

impl CalibrateOptions {
    /// Defaults: the given knobs, seed 1, 150 evaluations, 12 points on `[0.002, δ]`, simplex
    /// tolerance 1e-6, forward passes beyond 1.05·δ.
    pub fn new(knobs: Vec<Knob>, name: &str) -> Self {
        Self {
            knobs,
            seed: 1,
            max_evals: 150,
            p_lo: 0.002,
            n_grid: 12,
            sd_tolerance: 1e-6,
            name: name.to_owned(),
            forward_margin: 1.05,
            law_margin: 0.0,
        }
    }
}

/// An error of the calibration.
#[derive(Debug, thiserror::Error)]
pub enum CalibrateError {
    /// A knob name that does not exist.
    #[error(
        "unknown knob `{0}`; use v_var_per_speed, w_var_per_speed, speed_noise_scale, floor_noise_scale, sensor_noise_scale, max_range, fin_depth_scale or fuse_min_travel"
    )]
    UnknownKnob(String),
    /// An option out of range.
    #[error("calibration option `{field}` = {value}: {reason}")]
    Option {
        /// The option.
        field: &'static str,
        /// Its value.
        value: String,
        /// What would be valid.
        reason: String,
    },
    /// The base scenario or a candidate is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The scenario has no drive action named like one of the paper's.
    #[error(
        "the scenario has no forward or backward action named like the paper's (fwd5 … back15), so there is nothing to compare"
    )]
    NoPaperActions,
    /// Data collection failed for a candidate.
    #[error("data collection failed for {knobs}: {message}")]
    Collect {
        /// The candidate's knob values.
        knobs: String,
        /// The failure.
        message: String,
    },
    /// The optimiser failed.
    #[error("the Nelder–Mead search failed: {0}")]
    Solver(String),
    /// No candidate gave data that could be fitted.
    #[error("no candidate gave data the fit accepts; the last failure: {0}")]
    NoFeasibleCandidate(String),
}

/// Why the search stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// The simplex's costs agree to `sd_tolerance`.
    Converged,
    /// `max_evals` evaluations were spent.
    MaxEvaluations,
}

/// One knob's result.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KnobValue {
    /// The knob.
    pub knob: Knob,
    /// What the value means.
    pub meaning: String,
    /// Start of the search.
    pub start: f64,
    /// The calibrated value.
    pub value: f64,
    /// Bounds.
    pub bounds: [f64; 2],
}

/// One action's fitted increments against the published ones.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ActionMatch {
    /// Action name.
    pub action: String,
    /// Fitted α (magnitude form; negative for backward actions), if the fit has a power law.
    pub alpha: Option<f64>,
    /// Fitted β.
    pub beta: Option<f64>,
    /// The paper's α.
    pub paper_alpha: f64,
    /// The paper's β.
    pub paper_beta: f64,
    /// Largest `|fitted / published − 1|` of the increment over [`REPORT_RANGE`].
    pub max_rel_error: f64,
    /// Root mean square of `ln(fitted / published)` over the objective's grid.
    pub rms_log_error: f64,
    /// `[p, fitted increment, published increment]` over `[p_lo, δ]` (magnitudes), for figures.
    pub curve: Vec<[f64; 3]>,
}

/// One objective evaluation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    /// Knob values, in [`CalibrateOptions::knobs`] order.
    pub values: Vec<f64>,
    /// The objective `J` (with any bound penalty).
    pub objective: f64,
}

/// The result of a calibration (written to `calibration.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Calibration {
    /// Name of the calibrated scenario.
    pub scenario: String,
    /// Name of the base scenario.
    pub base: String,
    /// The options.
    pub options: CalibrateOptions,
    /// The calibrated knobs.
    pub knobs: Vec<KnobValue>,
    /// `J` at the start.
    pub start_objective: f64,
    /// `J` at the calibrated values.
    pub objective: f64,
    /// The RMS error of the log increments (the square root of `J`'s first term).
    pub rms_log_error: f64,
    /// Why the search stopped.
    pub termination: Termination,
    /// Per action, at the calibrated values.
    pub actions: Vec<ActionMatch>,
    /// The fitted model's [`progress_ratio`](crate::model::reach::progress_ratio) at `δ`, at the calibrated values.
    pub progress_ratio: Option<f64>,
    /// Each forward action driven all the way, at the calibrated values.
    pub forward: Vec<ForwardPass>,
    /// Every evaluation, in order.
    pub history: Vec<Evaluation>,
}

impl Calibration {
    /// The largest per-action error over [`REPORT_RANGE`].
    pub fn worst_rel_error(&self) -> f64 {
        self.actions
            .iter()
            .map(|a| a.max_rel_error)
            .fold(0.0, f64::max)
    }
}

fn check_options(base: &ScenarioConfig, o: &CalibrateOptions) -> Result<(), CalibrateError> {
    let bad = |field, value: String, reason: &str| CalibrateError::Option {
        field,
        value,
        reason: reason.to_owned(),
    };
    if o.knobs.is_empty() {
        return Err(bad("knobs", "[]".to_owned(), "give at least one knob"));
    }
    for (i, k) in o.knobs.iter().enumerate() {
        if o.knobs[..i].contains(k) {
            return Err(bad("knobs", k.name().to_owned(), "each knob at most once"));
        }
        if *k == Knob::FinDepthScale && !has_fin_walls(&base.world.walls) {
            return Err(bad(
                "knobs",
                k.name().to_owned(),
                "the base scenario has no fins (walls shorter than 1 m) to scale",
            ));
        }
    }
    if o.max_evals < o.knobs.len() + 1 || o.max_evals > 100_000 {
        return Err(bad(
            "max_evals",
            o.max_evals.to_string(),
            &format!(
                "must be between {} (the first simplex of {} knobs) and 100000",
                o.knobs.len() + 1,
                o.knobs.len()
            ),
        ));
    }
    // The base scenario first, so that a bad δ is named as its field, not as `p_lo`'s bound.
    base.validate()?;
    let delta = base.mission.delta;
    if !(o.p_lo.is_finite() && o.p_lo > 0.0 && o.p_lo < delta) {
        return Err(bad(
            "p_lo",
            o.p_lo.to_string(),
            &format!("must be in (0, δ = {delta})"),
        ));
    }
    if !(2..=1000).contains(&o.n_grid) {
        return Err(bad(
            "n_grid",
            o.n_grid.to_string(),
            "must be between 2 and 1000",
        ));
    }
    if !(o.sd_tolerance.is_finite() && o.sd_tolerance > 0.0) {
        return Err(bad(
            "sd_tolerance",
            o.sd_tolerance.to_string(),
            "must be a positive number",
        ));
    }
    if !(o.forward_margin.is_finite() && (0.0..=10.0).contains(&o.forward_margin)) {
        return Err(bad(
            "forward_margin",
            o.forward_margin.to_string(),
            "must be in [0, 10] (0: no forward-pass term)",
        ));
    }
    if !(o.law_margin.is_finite() && (0.0..=10.0).contains(&o.law_margin)) {
        return Err(bad(
            "law_margin",
            o.law_margin.to_string(),
            "must be in [0, 10] (0: no progress-ratio term)",
        ));
    }
    if o.name.trim().is_empty() {
        return Err(bad("name", "\"\"".to_owned(), "give the scenario a name"));
    }
    Ok(())
}

/// Calibrates `base` (see the module docs); returns the result and the calibrated config.
/// `progress` ticks once per evaluation (at most `max_evals`).
pub fn calibrate(
    base: &ScenarioConfig,
    options: &CalibrateOptions,
    progress: &dyn Progress,
) -> Result<(Calibration, ScenarioConfig), CalibrateError> {
    check_options(base, options)?;
    if paper_maps(&base.validate()?).is_empty() {
        return Err(CalibrateError::NoPaperActions);
    }
    let Search {
        start,
        best,
        converged,
        history,
    } = search(base, options, progress)?;
    let config = candidate(base, &options.knobs, &best, &options.name)?;
    let checked = config.validate()?;
    let model =
        collect_and_fit(&checked, options.seed)?.map_err(CalibrateError::NoFeasibleCandidate)?;
    let (actions, ratio) = match_model(&checked, &model, options.p_lo, options.n_grid);
    let forward = forward_passes(&checked, options.seed)?;
    let fit_j = objective_of(&actions);
    let j = fit_j
        + if options.forward_margin > 0.0 {
            forward_penalty(&forward, checked.task.delta, options.forward_margin)
        } else {
            0.0
        }
        + if options.law_margin > 0.0 {
            law_penalty(ratio, options.law_margin)
        } else {
            0.0
        };
    let calibration = Calibration {
        scenario: options.name.clone(),
        base: base.name.clone(),
        options: options.clone(),
        knobs: options
            .knobs
            .iter()
            .zip(start.iter().zip(&best))
            .map(|(k, (&s, &v))| KnobValue {
                knob: *k,
                meaning: k.meaning().to_owned(),
                start: s,
                value: v,
                bounds: k.bounds(),
            })
            .collect(),
        start_objective: history.first().map_or(f64::NAN, |e| e.objective),
        objective: j,
        rms_log_error: fit_j.sqrt(),
        termination: if converged {
            Termination::Converged
        } else {
            Termination::MaxEvaluations
        },
        actions,
        progress_ratio: ratio,
        forward,
        history,
    };
    Ok((calibration, config))
}
