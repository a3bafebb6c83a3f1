//! Error-growth models of the paper, Section III-A, eqs. (9)–(11).
//!
//! For each action `ū^i` the error bound evolves as `p_{k+1} = f_i(p_k) + w_i` with
//! `|w_i| ≤ w_i0` (eqs. 9–10) and the distance to the destination as `d_{k+1} = g_i(d_k)`
//! (eq. 11); the action lasts `T(ū^i)` seconds. The kinematic part (`g_i`, `T`, which heading
//! the action needs and leaves) is an [`Action`]; this module adds `f_i` and `w_i0`.
//!
//! [`Action`]: crate::action::Action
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

mod action_model;
mod action_set;
mod error;
mod load;
mod p_map;
mod paper;
mod validate;

pub use action_model::ActionModel;
pub use action_set::{Model, ProblemDefaults};
pub use error::ModelError;
pub use p_map::{FloorRule, PAPER_P_FLOOR, PMap};
pub use paper::paper_model;
