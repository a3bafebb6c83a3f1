//! Controllers: the rule that picks the next action at each decision step (Section II-C).
//!
//! The closed-loop runner ([`crate::mission`]) asks a [`Controller`] for an action whenever the
//! previous one has finished, handing it a [`DecisionContext`] with the error bound `p_k`, the
//! distance `d_k`, the heading, the time and read access to the filter. The controller answers
//! with the index of an action in the scenario's action set; the runner rejects an action that
//! the heading does not allow (eqs. 22–23) rather than silently replacing it.

mod controller;
mod hysteresis;
mod law;
mod lookahead;
mod script;
mod standing_start;

pub(crate) use controller::find_action;
pub use controller::{ControlError, Controller, DecisionContext, LegStart};
pub use hysteresis::{Hysteresis, HysteresisSetting, PAPER_HEURISTIC};
pub use law::{LawController, NEW_GROUND, RECOVERY, RegimeLawController};
pub use lookahead::{Lookahead, LookaheadRule, Predictor};
pub use script::{MAX_SCRIPT_REPEAT, Script};
pub use standing_start::StandingStart;
