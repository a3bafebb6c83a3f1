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

mod error;
mod knobs;
mod objective;
mod run;
mod scenario_file;
mod search;

pub use error::CalibrateError;
pub use knobs::{Knob, candidate};
pub use objective::{forward_passes, match_paper};
pub use run::calibrate;
pub use scenario_file::calibrated_toml;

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

/// One forward action driven all the way from the start (seed [`CalibrateOptions::seed`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ForwardPass {
    /// Action name.
    pub action: String,
    /// Largest `p` at a decision step before the destination.
    pub max_p: f64,
    /// Distance left (m) at the first decision step with `p > δ`, if any.
    pub d_first_over_delta_m: Option<f64>,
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
