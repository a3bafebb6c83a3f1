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

use crate::collect::collect;
use crate::model::reach::progress_ratio;
use crate::model::{Model, PMap, paper_model};
use crate::pipeline::fit::fit_scenario_model;
use crate::progress::{Progress, Silent};
use crate::scenario::{Scenario, ScenarioConfig, ScenarioError};
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use serde::Serialize;
use std::sync::Mutex;

/// Walls shorter than this (m) are beacon-recess fins (as in [`crate::pipeline::variants`]).
const FIN_MAX_LENGTH_M: f64 = 1.0;
/// Cost of a candidate whose data cannot be fitted (an action without enough rows).
const INFEASIBLE_COST: f64 = 100.0;
/// Range of `p` over which the per-action errors are reported (the range the calibration is judged on).
pub const REPORT_RANGE: [f64; 2] = [0.003, 0.015];

/// A simulator parameter the calibration may change.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Knob {
    /// `robot.sigma_v_var_per_speed_m_per_s`: speed-noise variance per unit speed (m/s).
    VVarPerSpeed,
    /// `robot.sigma_w_var_per_speed_deg2_per_s_m`: turn-rate-noise variance per unit speed.
    WVarPerSpeed,
    /// Factor on `robot.sigma_v_per_speed` and `robot.sigma_w_per_speed_deg_per_m` (the
    /// standard deviations that grow with speed), relative to the base scenario.
    SpeedNoiseScale,
    /// Factor on `robot.sigma_v_floor_m_per_s` and `robot.sigma_w_floor_deg_per_s` (the noise
    /// that grows with time, not distance), relative to the base scenario.
    FloorNoiseScale,
    /// Factor on `sensor.sigma_range_m` and `sensor.sigma_bearing_deg`, relative to the base.
    SensorNoiseScale,
    /// `sensor.max_range_m` (m).
    MaxRange,
    /// Factor on the depth of the beacon-recess fins (walls shorter than 1 m), relative to the
    /// base; below 0.01 the fins are removed.
    FinDepthScale,
    /// `filter.fuse_min_travel_m` (m): the travel after which the filter fuses a beacon again.
    FuseMinTravel,
}

impl Knob {
    /// Every knob.
    pub const ALL: [Knob; 8] = [
        Knob::VVarPerSpeed,
        Knob::WVarPerSpeed,
        Knob::SpeedNoiseScale,
        Knob::FloorNoiseScale,
        Knob::SensorNoiseScale,
        Knob::MaxRange,
        Knob::FinDepthScale,
        Knob::FuseMinTravel,
    ];

    /// The knob's name on the command line and in results.
    pub fn name(self) -> &'static str {
        match self {
            Knob::VVarPerSpeed => "v_var_per_speed",
            Knob::WVarPerSpeed => "w_var_per_speed",
            Knob::SpeedNoiseScale => "speed_noise_scale",
            Knob::FloorNoiseScale => "floor_noise_scale",
            Knob::SensorNoiseScale => "sensor_noise_scale",
            Knob::MaxRange => "max_range",
            Knob::FinDepthScale => "fin_depth_scale",
            Knob::FuseMinTravel => "fuse_min_travel",
        }
    }

    /// The knob of a name.
    pub fn parse(name: &str) -> Result<Knob, CalibrateError> {
        Knob::ALL
            .into_iter()
            .find(|k| k.name() == name.trim())
            .ok_or_else(|| CalibrateError::UnknownKnob(name.to_owned()))
    }

    /// What the value means, with its unit.
    pub fn meaning(self) -> &'static str {
        match self {
            Knob::VVarPerSpeed => "robot.sigma_v_var_per_speed_m_per_s (m/s)",
            Knob::WVarPerSpeed => "robot.sigma_w_var_per_speed_deg2_per_s_m (deg²/(s·m))",
            Knob::SpeedNoiseScale => {
                "factor on robot.sigma_v_per_speed and robot.sigma_w_per_speed_deg_per_m"
            }
            Knob::FloorNoiseScale => {
                "factor on robot.sigma_v_floor_m_per_s and robot.sigma_w_floor_deg_per_s"
            }
            Knob::SensorNoiseScale => "factor on sensor.sigma_range_m and sensor.sigma_bearing_deg",
            Knob::MaxRange => "sensor.max_range_m (m)",
            Knob::FinDepthScale => "factor on the depth of the beacon-recess fins",
            Knob::FuseMinTravel => "filter.fuse_min_travel_m (m)",
        }
    }

    /// Bounds of the value.
    pub fn bounds(self) -> [f64; 2] {
        match self {
            Knob::VVarPerSpeed => [1e-7, 0.1],
            Knob::WVarPerSpeed => [1e-4, 1e3],
            Knob::SpeedNoiseScale | Knob::FloorNoiseScale | Knob::SensorNoiseScale => [1e-3, 10.0],
            Knob::MaxRange => [1.0, 50.0],
            Knob::FinDepthScale => [0.0, 1.6],
            Knob::FuseMinTravel => [0.005, 2.0],
        }
    }

    /// Whether the search moves in `ln value` (else in the value).
    fn logarithmic(self) -> bool {
        !matches!(self, Knob::FinDepthScale)
    }

    /// Where the search starts when the base scenario gives no usable value.
    fn default_start(self) -> f64 {
        match self {
            Knob::VVarPerSpeed => 2e-3,
            Knob::WVarPerSpeed => 2.0,
            Knob::SpeedNoiseScale
            | Knob::FloorNoiseScale
            | Knob::SensorNoiseScale
            | Knob::FinDepthScale => 1.0,
            Knob::MaxRange => 20.0,
            Knob::FuseMinTravel => 0.1,
        }
    }

    /// The knob's value in `base` (scale knobs are 1 by definition).
    fn base_value(self, base: &ScenarioConfig) -> f64 {
        match self {
            Knob::VVarPerSpeed => base.robot.sigma_v_var_per_speed_m_per_s,
            Knob::WVarPerSpeed => base.robot.sigma_w_var_per_speed_deg2_per_s_m,
            Knob::MaxRange => base.sensor.max_range_m,
            Knob::FuseMinTravel => base.filter.fuse_min_travel_m,
            Knob::SpeedNoiseScale
            | Knob::FloorNoiseScale
            | Knob::SensorNoiseScale
            | Knob::FinDepthScale => 1.0,
        }
    }

    /// Sets the knob to `value` in `config` (a copy of `base`).
    fn apply(self, config: &mut ScenarioConfig, base: &ScenarioConfig, value: f64) {
        match self {
            Knob::VVarPerSpeed => config.robot.sigma_v_var_per_speed_m_per_s = value,
            Knob::WVarPerSpeed => config.robot.sigma_w_var_per_speed_deg2_per_s_m = value,
            Knob::SpeedNoiseScale => {
                config.robot.sigma_v_per_speed = base.robot.sigma_v_per_speed * value;
                config.robot.sigma_w_per_speed_deg_per_m =
                    base.robot.sigma_w_per_speed_deg_per_m * value;
            }
            Knob::FloorNoiseScale => {
                config.robot.sigma_v_floor_m_per_s = base.robot.sigma_v_floor_m_per_s * value;
                config.robot.sigma_w_floor_deg_per_s = base.robot.sigma_w_floor_deg_per_s * value;
            }
            Knob::SensorNoiseScale => {
                config.sensor.sigma_range_m = base.sensor.sigma_range_m * value;
                config.sensor.sigma_bearing_deg = base.sensor.sigma_bearing_deg * value;
            }
            Knob::MaxRange => config.sensor.max_range_m = value,
            Knob::FinDepthScale => {
                config.world.walls = scale_fins(&base.world.walls, value);
            }
            Knob::FuseMinTravel => config.filter.fuse_min_travel_m = value,
        }
    }
}

/// The walls with every fin (a wall shorter than 1 m) scaled in depth by `factor` about its
/// foot (its first point, on the corridor wall); below 0.01 the fins are removed.
pub fn scale_fins(walls: &[[f64; 4]], factor: f64) -> Vec<[f64; 4]> {
    walls
        .iter()
        .filter_map(|w| {
            let len = (w[2] - w[0]).hypot(w[3] - w[1]);
            if len >= FIN_MAX_LENGTH_M {
                Some(*w)
            } else if factor < 0.01 {
                None
            } else {
                Some([
                    w[0],
                    w[1],
                    w[0] + (w[2] - w[0]) * factor,
                    w[1] + (w[3] - w[1]) * factor,
                ])
            }
        })
        .collect()
}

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
    /// The fitted model's [`progress_ratio`] at `δ` must reach `law_margin`, else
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
fn forward_penalty(passes: &[ForwardPass], delta: f64, margin: f64) -> f64 {
    passes
        .iter()
        .map(|f| (margin * delta / f.max_p.max(1e-12)).ln().max(0.0).powi(2))
        .sum()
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
    /// The fitted model's [`progress_ratio`] at `δ`, at the calibrated values.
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
fn paper_maps(scenario: &Scenario) -> Vec<(String, PMap)> {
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
fn match_model(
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
fn collect_and_fit(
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
fn law_penalty(ratio: Option<f64>, margin: f64) -> f64 {
    let r = ratio.unwrap_or(0.0).max(0.01);
    (margin / r).ln().max(0.0).powi(2)
}

/// `J` from per-action matches: the mean squared log error over actions and grid points.
fn objective_of(matches: &[ActionMatch]) -> f64 {
    if matches.is_empty() {
        return INFEASIBLE_COST;
    }
    matches.iter().map(|m| m.rms_log_error.powi(2)).sum::<f64>() / matches.len() as f64
}

/// The search's state shared with the cost function.
struct Tracker {
    history: Vec<Evaluation>,
    best: Option<(f64, Vec<f64>)>,
    last_failure: Option<String>,
    error: Option<CalibrateError>,
}

/// The objective as an argmin cost function on the search coordinates.
struct Objective<'a> {
    base: &'a ScenarioConfig,
    options: &'a CalibrateOptions,
    tracker: &'a Mutex<Tracker>,
    progress: &'a dyn Progress,
}

/// The sentinel error that ends the search when the evaluation budget is spent.
#[derive(Debug, thiserror::Error)]
#[error("evaluation budget spent")]
struct BudgetSpent;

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

/// The base config with the knobs set to `values` and the name set.
pub fn candidate(
    base: &ScenarioConfig,
    knobs: &[Knob],
    values: &[f64],
    name: &str,
) -> Result<ScenarioConfig, CalibrateError> {
    let mut c = base.clone();
    for (k, v) in knobs.iter().zip(values) {
        k.apply(&mut c, base, *v);
    }
    c.name = name.to_owned();
    c.validate()?;
    Ok(c)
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
        if *k == Knob::FinDepthScale
            && !base
                .world
                .walls
                .iter()
                .any(|w| (w[2] - w[0]).hypot(w[3] - w[1]) < FIN_MAX_LENGTH_M)
        {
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
struct Search {
    start: Vec<f64>,
    best: Vec<f64>,
    converged: bool,
    history: Vec<Evaluation>,
}

/// Nelder–Mead from the knobs' starts; the best candidate seen.
fn search(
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

/// The calibrated scenario as a TOML file with a header saying how it was made.
pub fn calibrated_toml(
    calibration: &Calibration,
    config: &ScenarioConfig,
) -> Result<String, CalibrateError> {
    let mut head = format!(
        "# tomslam scenario `{}`, calibrated by `tomslam calibrate` from `{}`: simulator\n\
         # parameters chosen so that the per-action increments fitted from this scenario's SLAM\n\
         # data (its [collect] protocol, seed {}) match the paper's published f_i (Section IV-A)\n\
         # over p in [{}, {}]. Objective J = mean squared log error = {:.5} (RMS {:.3}), from {:.5}\n\
         # at the start, after {} evaluations ({:?}). Calibrated values:\n",
        calibration.scenario,
        calibration.base,
        calibration.options.seed,
        calibration.options.p_lo,
        config.mission.delta,
        calibration.objective,
        calibration.rms_log_error,
        calibration.start_objective,
        calibration.history.len(),
        calibration.termination,
    );
    for k in &calibration.knobs {
        head.push_str(&format!(
            "#   {} = {:.6e}  ({})\n",
            k.knob.name(),
            k.value,
            k.meaning
        ));
    }
    head.push_str("# Largest relative error of the fitted increment over p in [0.003, 0.015]:\n");
    for a in &calibration.actions {
        head.push_str(&format!(
            "#   {}: {:.1} %\n",
            a.action,
            100.0 * a.max_rel_error
        ));
    }
    head.push_str("# Each forward action driven all the way from the start, largest p before the destination:\n");
    for f in &calibration.forward {
        head.push_str(&format!("#   {}: {:.4}\n", f.action, f.max_p));
    }
    head.push_str("# Fields are those of `tomslam scenario show` (documented there).\n\n");
    Ok(head + &config.to_toml_string()?)
}
