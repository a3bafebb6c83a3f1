//! Error-growth models of the paper, Section III-A, eqs. (9)–(11).
//!
//! For each action `ū^i` the error bound evolves as `p_{k+1} = f_i(p_k) + w_i` with
//! `|w_i| ≤ w_i0` (eqs. 9–10) and the distance to the destination as `d_{k+1} = g_i(d_k)`
//! (eq. 11); the action lasts `T(ū^i)` seconds. The kinematic part (`g_i`, `T`, which heading
//! the action needs and leaves) is an [`Action`]; this module adds `f_i` and `w_i0`.
//!
//! # Magnitude convention
//! tomslam keeps the heading as explicit state, so every `f_i` here maps the **magnitude**
//! `p = |p_signed| ≥ 0` to the next magnitude; results below zero are clamped to zero (an
//! error bound is a variance). The paper writes backward actions on its signed encoding,
//! `f_5(p) = p + 0.0092|p|^0.56` for `p ≤ −0.0005`: on a negative `p` that *shrinks* `|p|`,
//! so in magnitude form the backward laws have a negative coefficient, `α_mag = −α_paper`.
//! The rotation `f_9(p) = −p` keeps the magnitude and flips the heading ([`PMap::Identity`]).
//!
//! # JSON model format
//! ```json
//! {
//!   "description": "free text",
//!   "problem": { "delta": 0.015, "d0_m": 26.0, "p0": 0.0 },
//!   "actions": [
//!     { "action": { "name": "fwd5", "motion": { "kind": "forward", "speed_m_per_s": 0.05 },
//!                   "duration_s": 15.0 },
//!       "p_map": { "kind": "power_law", "alpha": 0.0061, "beta": 0.47, "p_floor": 0.0005 },
//!       "w0": 0.0 },
//!     { "action": { "name": "rotate", "motion": { "kind": "rotate", "rate_rad_per_s": 0.0873 },
//!                   "duration_s": 36.0 },
//!       "p_map": { "kind": "identity" } },
//!     { "action": { "...": "..." },
//!       "p_map": { "kind": "tabulated", "points": [[0.0, 0.0005], [0.02, 0.021]] } }
//!   ]
//! }
//! ```
//! * `problem` (optional): the default `δ` (error-bound limit, units of `p`), `d0_m` (distance
//!   from the start to the destination, m) and `p0` (initial error bound); all three can be
//!   overridden on the command line.
//! * `motion.kind` is `forward` / `backward` (`speed_m_per_s > 0`) or `rotate`
//!   (`rate_rad_per_s ≠ 0`, a 180° turn); `duration_s > 0` is `T(ū^i)`.
//! * `p_map.kind`: `power_law` — `f(p) = max(0, p + α p^β)` for `p ≥ p_floor`, `f(p) = p_floor`
//!   below (`p_floor` defaults to 0.0005, the paper's floor; `β > 0`); with `"floor":
//!   "continuous"`, `f(p) = max(p_floor, g(max(p, p_floor)))`, `g(p) = p + α p^β` instead
//!   ([`FloorRule`]); `identity` — `f(p) = p`;
//!   `tabulated` — piecewise linear through `points` (`[p, f(p)]`, strictly increasing `p`,
//!   first `p = 0`, last `p ≥ δ`).
//! * `w0` (default 0): the bound `w_i0 ≥ 0` on the model error of eq. (10).
//!
//! Unknown fields are rejected. [`Model::validate`] rejects non-finite numbers, empty action
//! sets, duplicate names, negative `w0` and malformed tables, naming the action and the field.

pub mod fit;
pub mod reach;

use crate::action::{Action, Heading, Motion, paper_actions};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The paper's floor: `|p|` below this maps to it (Section IV-A).
pub const PAPER_P_FLOOR: f64 = 0.0005;

fn default_p_floor() -> f64 {
    PAPER_P_FLOOR
}

/// What a power law does at and below its floor `p_floor`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FloorRule {
    /// The paper's (Section IV-A): `f(p) = p_floor` for `p < p_floor`, `max(0, g(p))` above.
    /// `f` jumps at the floor, from `p_floor` to `g(p_floor)`: a forward action from just
    /// below the floor costs nothing in `p`, and a backward action may land below it, so a DP
    /// on such a model can plan back-and-forth moves near `p = 0` that SLAM does not repay.
    #[default]
    Paper,
    /// Continuous: `f(p) = max(p_floor, g(max(p, p_floor)))`. Below the floor an action acts
    /// as from the floor, and no action takes `p` below it: the floor is the smallest error
    /// bound the model knows, as the fit (which leaves rows below the floor out) knows it.
    Continuous,
}

impl FloorRule {
    /// Whether this is the paper's rule (the default, left out of JSON).
    pub fn is_paper(&self) -> bool {
        *self == FloorRule::Paper
    }
}

/// The map `f_i` of eq. (9), on error-bound magnitudes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PMap {
    /// `f(p) = p` (the paper's rotation, `f_9(p) = −p` in signed form).
    Identity,
    /// `f(p) = max(0, p + α p^β)` for `p ≥ p_floor`, `p_floor` below (Section IV-A).
    PowerLaw {
        /// Coefficient `α` (units of `p^(1−β)`); negative when the action shrinks the error.
        alpha: f64,
        /// Exponent `β`: any finite value where `p_floor > 0` (the smooth part is evaluated at
        /// `p ≥ p_floor` only), `β > 0` where `p_floor = 0`. The paper's fits have `β` near
        /// 0.5; an increment that shrinks as `p` grows has `β < 0`.
        beta: f64,
        /// Floor: `p < p_floor` maps to `p_floor` (default 0.0005).
        #[serde(default = "default_p_floor")]
        p_floor: f64,
        /// What the map does at the floor (default: the paper's rule).
        #[serde(default, skip_serializing_if = "FloorRule::is_paper")]
        floor: FloorRule,
    },
    /// Piecewise-linear interpolation through `[p, f(p)]` points (strictly increasing `p`).
    Tabulated {
        /// The breakpoints `[p, f(p)]`.
        points: Vec<[f64; 2]>,
    },
}

impl PMap {
    /// `f(p)` for a magnitude `p ≥ 0`; never negative.
    pub fn eval(&self, p: f64) -> f64 {
        match self {
            PMap::Identity => p,
            PMap::PowerLaw {
                alpha,
                beta,
                p_floor,
                floor,
            } => match floor {
                FloorRule::Paper if p < *p_floor => *p_floor,
                FloorRule::Paper => (p + alpha * p.powf(*beta)).max(0.0),
                FloorRule::Continuous => {
                    let q = p.max(*p_floor);
                    (q + alpha * q.powf(*beta)).max(*p_floor)
                }
            },
            PMap::Tabulated { points } => {
                let k = points.partition_point(|q| q[0] <= p);
                let (a, b) = if k == 0 {
                    (points[0], points[1])
                } else if k >= points.len() {
                    (points[points.len() - 2], points[points.len() - 1])
                } else {
                    (points[k - 1], points[k])
                };
                let t = (p - a[0]) / (b[0] - a[0]);
                (a[1] + t * (b[1] - a[1])).max(0.0)
            }
        }
    }

    /// The smooth part `g(p) = p + α p^β` of a power law and its candidate extrema on `[lo, hi]`.
    fn power_candidates(alpha: f64, beta: f64, lo: f64, hi: f64, out: &mut Vec<f64>) {
        let g = |p: f64| (p + alpha * p.powf(beta)).max(0.0);
        out.push(g(lo));
        out.push(g(hi));
        // g'' = αβ(β−1)p^(β−2) has one sign, so g has at most one interior extremum, where
        // 1 + αβ p^(β−1) = 0.
        if alpha * beta < 0.0 && beta != 1.0 {
            let p_star = (-1.0 / (alpha * beta)).powf(1.0 / (beta - 1.0));
            if p_star.is_finite() && p_star > lo && p_star < hi {
                out.push(g(p_star));
            }
        }
    }

    fn candidates_on(&self, lo: f64, hi: f64) -> Vec<f64> {
        let mut c = Vec::with_capacity(4);
        match self {
            PMap::Identity => {
                c.push(lo);
                c.push(hi);
            }
            PMap::PowerLaw {
                alpha,
                beta,
                p_floor,
                floor,
            } => {
                if lo < *p_floor {
                    // The constant part below the floor.
                    c.push(match floor {
                        FloorRule::Paper => *p_floor,
                        FloorRule::Continuous => self.eval(*p_floor),
                    });
                }
                if hi >= *p_floor {
                    Self::power_candidates(*alpha, *beta, lo.max(*p_floor), hi, &mut c);
                }
                if floor == &FloorRule::Continuous {
                    // max(p_floor, ·) is nondecreasing, so it maps the extrema of g to
                    // those of f.
                    for v in &mut c {
                        *v = v.max(*p_floor);
                    }
                }
            }
            PMap::Tabulated { points } => {
                c.push(self.eval(lo));
                c.push(self.eval(hi));
                for q in points {
                    if q[0] > lo && q[0] < hi {
                        c.push(q[1].max(0.0));
                    }
                }
            }
        }
        c
    }

    /// `sup f` over the closed interval `[lo, hi]` (exact: endpoints, breakpoints, extrema).
    pub fn sup_on(&self, lo: f64, hi: f64) -> f64 {
        self.candidates_on(lo, hi)
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// `inf f` over the closed interval `[lo, hi]`.
    pub fn inf_on(&self, lo: f64, hi: f64) -> f64 {
        self.candidates_on(lo, hi)
            .into_iter()
            .fold(f64::INFINITY, f64::min)
    }

    /// Whether `f` is nondecreasing on `[0, hi]` (checked exactly on the map's structure).
    pub fn is_nondecreasing_on(&self, hi: f64) -> bool {
        match self {
            PMap::Identity => true,
            PMap::PowerLaw {
                alpha,
                beta,
                p_floor,
                floor,
            } => {
                if *p_floor > hi {
                    return true;
                }
                if floor == &FloorRule::Continuous {
                    // Constant below the floor, max(p_floor, g) above: nondecreasing when g is.
                    let mut c = Vec::new();
                    Self::power_candidates(*alpha, *beta, *p_floor, hi, &mut c);
                    return c.len() == 2 && c[1] >= c[0];
                }
                let g_floor = (p_floor + alpha * p_floor.powf(*beta)).max(0.0);
                // The jump at the floor must go up, and the smooth part must not decrease.
                g_floor >= *p_floor && self.inf_on(*p_floor, hi) >= g_floor && {
                    let mut c = Vec::new();
                    Self::power_candidates(*alpha, *beta, *p_floor, hi, &mut c);
                    c.len() == 2 && c[1] >= c[0]
                }
            }
            PMap::Tabulated { points } => points.windows(2).all(|w| w[1][1] >= w[0][1]),
        }
    }

    fn validate(&self, action: &str) -> Result<(), ModelError> {
        let bad = |field: &'static str, value: f64, reason: &'static str| ModelError::BadValue {
            action: action.to_owned(),
            field,
            value,
            reason,
        };
        match self {
            PMap::Identity => Ok(()),
            PMap::PowerLaw {
                alpha,
                beta,
                p_floor,
                ..
            } => {
                if !alpha.is_finite() {
                    return Err(bad("alpha", *alpha, "must be finite"));
                }
                if !beta.is_finite() {
                    return Err(bad("beta", *beta, "must be finite"));
                }
                if !(p_floor.is_finite() && *p_floor >= 0.0) {
                    return Err(bad("p_floor", *p_floor, "must be finite and >= 0"));
                }
                // The smooth part is evaluated at p >= p_floor only: at p = 0 a power of
                // exponent <= 0 is not defined.
                if *beta <= 0.0 && *p_floor <= 0.0 {
                    return Err(bad(
                        "beta",
                        *beta,
                        "must be > 0 where p_floor is 0 (p^beta at p = 0)",
                    ));
                }
                Ok(())
            }
            PMap::Tabulated { points } => {
                if points.len() < 2 {
                    return Err(ModelError::BadTable {
                        action: action.to_owned(),
                        reason: format!("needs at least 2 points, got {}", points.len()),
                    });
                }
                for (k, q) in points.iter().enumerate() {
                    if !(q[0].is_finite() && q[1].is_finite()) {
                        return Err(ModelError::BadTable {
                            action: action.to_owned(),
                            reason: format!("point {k} = {q:?} is not finite"),
                        });
                    }
                    if k > 0 && q[0] <= points[k - 1][0] {
                        return Err(ModelError::BadTable {
                            action: action.to_owned(),
                            reason: format!("p must increase strictly; point {k} has p = {}", q[0]),
                        });
                    }
                }
                if points[0][0] != 0.0 {
                    return Err(ModelError::BadTable {
                        action: action.to_owned(),
                        reason: format!("first point must have p = 0, got {}", points[0][0]),
                    });
                }
                Ok(())
            }
        }
    }
}

/// One action of the model: kinematics, error map `f_i` and model-error bound `w_i0`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionModel {
    /// Kinematics: `g_i`, `T(ū^i)` and the heading rules (eqs. 20–23).
    pub action: Action,
    /// `f_i` of eq. (9), on magnitudes.
    pub p_map: PMap,
    /// `w_i0 ≥ 0` of eq. (10) (units of `p`; default 0).
    #[serde(default)]
    pub w0: f64,
    /// `w_i1 ≥ 0`: a part of the model-error bound proportional to `p`, so that
    /// `|w_i| ≤ w_i0 + w_i1 p` (dimensionless; default 0, the paper's constant bound of
    /// eq. 10). SLAM's one-step errors spread about in proportion to `p`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub w1: f64,
    /// `m_i ≥ 0`: an admissibility margin proportional to `p`. The action is admissible at
    /// `p` only if every outcome stays at or under `δ − m_i p`, i.e. `f_i(p) + w_i0 + w_i1 p +
    /// m_i p ≤ δ` (eq. 14 with a margin; dimensionless; default 0). Unlike `w_i1` it leaves the
    /// dynamics and so the value function's cost-to-go alone: a closed loop that re-decides
    /// from the measured `p` at every step keeps `p ≤ δ` as long as each step's model error
    /// stays under `m_i p`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub margin: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl ActionModel {
    /// The model-error bound at `p`: `w_i0 + w_i1 p`.
    pub fn w_at(&self, p: f64) -> f64 {
        self.w0 + self.w1 * p
    }

    /// Whether the action is admissible at `p` under `δ` (eq. 14 with the margin): its worst
    /// outcome `f(p) + w(p)` plus `m_i p` stays at or under `δ`.
    pub fn admissible_at(&self, p: f64, delta: f64) -> bool {
        self.p_map.eval(p) + self.w_at(p) + self.margin * p <= delta
    }

    /// `g_i(d)` of eq. (11) (m).
    pub fn g(&self, d_m: f64) -> f64 {
        d_m + self.action.delta_d_m()
    }
}

/// Default problem parameters stored with a model (eq. 24 for the paper).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemDefaults {
    /// Error-bound limit `δ > 0` (units of `p`).
    pub delta: f64,
    /// Distance from the start to the destination `d0 > 0` (m).
    pub d0_m: f64,
    /// Initial error bound `0 ≤ p0 ≤ δ`.
    pub p0: f64,
}

/// An error-growth model: the action set `U` with `f_i`, `g_i`, `T`, `w_i0`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Model {
    /// Free text: where the model came from.
    #[serde(default)]
    pub description: String,
    /// Default `δ`, `d0`, `p0`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub problem: Option<ProblemDefaults>,
    /// The actions.
    pub actions: Vec<ActionModel>,
}

/// Errors in a model.
#[derive(Debug, Error)]
pub enum ModelError {
    /// The action set is empty.
    #[error("the model has no actions; give at least one action")]
    EmptyActionSet,
    /// A numeric field is out of range.
    #[error("action `{action}`: {field} = {value} {reason}")]
    BadValue {
        /// Action name.
        action: String,
        /// Field name.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What is required.
        reason: &'static str,
    },
    /// A tabulated map is malformed.
    #[error("action `{action}`: tabulated p_map {reason}")]
    BadTable {
        /// Action name.
        action: String,
        /// What is wrong.
        reason: String,
    },
    /// Two actions share a name.
    #[error("action name `{0}` appears twice; names must be unique")]
    DuplicateName(String),
    /// An action name is empty.
    #[error("action {index} has an empty name")]
    EmptyName {
        /// Position in the action list.
        index: usize,
    },
    /// More actions than the solver can index.
    #[error("the model has {0} actions; at most 250 are supported")]
    TooManyActions(usize),
    /// The JSON could not be parsed.
    #[error("model JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// Unknown preset name.
    #[error("unknown model preset `{0}`; known presets: paper")]
    UnknownPreset(String),
    /// A model file cannot be read.
    #[error("reading model file: {0}")]
    Read(#[from] crate::input::InputError),
    /// A model file does not hold a valid model.
    #[error("model file {path}: {error}")]
    File {
        /// The file.
        path: String,
        /// What is wrong with its model.
        error: Box<ModelError>,
    },
}

impl Model {
    /// Checks every field; see the module docs for the rules.
    pub fn validate(&self) -> Result<(), ModelError> {
        if self.actions.is_empty() {
            return Err(ModelError::EmptyActionSet);
        }
        if self.actions.len() > 250 {
            return Err(ModelError::TooManyActions(self.actions.len()));
        }
        let mut names = std::collections::BTreeSet::new();
        for (index, am) in self.actions.iter().enumerate() {
            let name = am.action.name.as_str();
            if name.is_empty() {
                return Err(ModelError::EmptyName { index });
            }
            if !names.insert(name) {
                return Err(ModelError::DuplicateName(name.to_owned()));
            }
            let bad = |field: &'static str, value: f64, reason: &'static str| {
                Err(ModelError::BadValue {
                    action: name.to_owned(),
                    field,
                    value,
                    reason,
                })
            };
            let dur = am.action.duration_s;
            if !(dur.is_finite() && dur > 0.0) {
                return bad("duration_s", dur, "must be finite and > 0");
            }
            match am.action.motion {
                Motion::Forward { speed_m_per_s } | Motion::Backward { speed_m_per_s } => {
                    if !(speed_m_per_s.is_finite() && speed_m_per_s > 0.0) {
                        return bad("speed_m_per_s", speed_m_per_s, "must be finite and > 0");
                    }
                    if speed_m_per_s > crate::action::MAX_SPEED_M_PER_S {
                        return bad(
                            "speed_m_per_s",
                            speed_m_per_s,
                            "must be at most 10 m/s (a speed in m/s)",
                        );
                    }
                }
                Motion::Rotate { rate_rad_per_s } => {
                    if !(rate_rad_per_s.is_finite() && rate_rad_per_s != 0.0) {
                        return bad(
                            "rate_rad_per_s",
                            rate_rad_per_s,
                            "must be finite and non-zero",
                        );
                    }
                }
            }
            if !(am.w0.is_finite() && am.w0 >= 0.0) {
                return bad("w0", am.w0, "must be finite and >= 0");
            }
            if !(am.w1.is_finite() && am.w1 >= 0.0) {
                return bad("w1", am.w1, "must be finite and >= 0");
            }
            if !(am.margin.is_finite() && am.margin >= 0.0) {
                return bad("margin", am.margin, "must be finite and >= 0");
            }
            am.p_map.validate(name)?;
        }
        Ok(())
    }

    /// Parses and validates a JSON model (format in the module docs).
    pub fn from_json(text: &str) -> Result<Model, ModelError> {
        let m: Model = serde_json::from_str(text)?;
        m.validate()?;
        Ok(m)
    }

    /// Pretty JSON in the documented format.
    pub fn to_json(&self) -> String {
        // Serialising plain data with string keys cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// A built-in model by name (`paper`).
    pub fn preset(name: &str) -> Result<Model, ModelError> {
        match name {
            "paper" => Ok(paper_model()),
            other => Err(ModelError::UnknownPreset(other.to_owned())),
        }
    }

    /// The model a model argument names: the preset `paper`, or else a JSON file (read with
    /// the bound [`crate::input::MAX_DOCUMENT_BYTES`]).
    ///
    /// # Errors
    /// [`ModelError::Read`] for a file that cannot be read, [`ModelError::File`] for one
    /// that does not hold a valid model.
    pub fn load(arg: &std::path::Path) -> Result<Model, ModelError> {
        if arg.to_str() == Some("paper") {
            return Ok(paper_model());
        }
        Self::from_file(arg)
    }

    /// The model of a JSON file (read with the bound [`crate::input::MAX_DOCUMENT_BYTES`]).
    ///
    /// # Errors
    /// As [`Self::load`].
    pub fn from_file(path: &std::path::Path) -> Result<Model, ModelError> {
        let text = crate::input::read_text_bounded(path, crate::input::MAX_DOCUMENT_BYTES)?;
        Model::from_json(&text).map_err(|e| ModelError::File {
            path: path.display().to_string(),
            error: Box::new(e),
        })
    }

    /// The action names, in model order.
    pub fn action_names(&self) -> Vec<String> {
        self.actions.iter().map(|a| a.action.name.clone()).collect()
    }

    /// Index of the action named `name`.
    pub fn action_index(&self, name: &str) -> Option<usize> {
        self.actions.iter().position(|a| a.action.name == name)
    }

    /// Whether every `f_i` is nondecreasing on `[0, δ]`.
    pub fn is_monotone(&self, delta: f64) -> bool {
        self.actions
            .iter()
            .all(|a| a.p_map.is_nondecreasing_on(delta))
    }

    /// Whether any action has a model-error bound (`w_i0 > 0` or `w_i1 > 0`).
    pub fn has_noise(&self) -> bool {
        self.actions.iter().any(|a| a.w0 > 0.0 || a.w1 > 0.0)
    }

    /// Actions allowed (eqs. 22–23, heading part) with the given heading, by index.
    pub fn allowed(&self, heading: Heading) -> impl Iterator<Item = usize> + '_ {
        self.actions
            .iter()
            .enumerate()
            .filter(move |(_, a)| a.action.allowed(heading))
            .map(|(i, _)| i)
    }
}

/// The paper's published model, Section IV-A: nine actions (eq. 19), the fitted power laws
/// with the floor 0.0005, `w_i0 = 0`, and `δ = 0.015`, `d0 = 26 m`, `p0 = 0` (eq. 24).
/// Backward coefficients are negated for the magnitude convention (module docs).
pub fn paper_model() -> Model {
    // (α, β) as printed in Section IV-A, in the order of eq. (19).
    let coeffs = [
        (0.0061, 0.47),
        (0.0098, 0.49),
        (0.013, 0.47),
        (0.0205, 0.47),
        (0.0092, 0.56),
        (0.0175, 0.6),
        (0.0187, 0.56),
        (0.03025, 0.58),
    ];
    let actions = paper_actions()
        .into_iter()
        .enumerate()
        .map(|(i, action)| {
            let p_map = if i < 8 {
                let (a, b) = coeffs[i];
                let alpha = if i < 4 { a } else { -a };
                PMap::PowerLaw {
                    alpha,
                    beta: b,
                    p_floor: PAPER_P_FLOOR,
                    floor: FloorRule::Paper,
                }
            } else {
                PMap::Identity
            };
            ActionModel {
                action,
                p_map,
                w0: 0.0,
                w1: 0.0,
                margin: 0.0,
            }
        })
        .collect();
    Model {
        description: "Huang, Wang & Dissanayake, Section IV-A: UTS corridor, 21 beacons".into(),
        problem: Some(ProblemDefaults {
            delta: 0.015,
            d0_m: 26.0,
            p0: 0.0,
        }),
        actions,
    }
}
