//! The paper's heuristic: a fixed speed with hysteresis thresholds on `p`, and its setting.

use super::{ControlError, Controller, DecisionContext};
use crate::action::{Action, Heading, Motion};
use serde::Serialize;

/// A setting of the [`Hysteresis`] heuristic: drive at `speed_m_per_s`, turn back once
/// `p > upper`, forward again once `p ≤ lower`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HysteresisSetting {
    /// Driving speed (m/s).
    pub speed_m_per_s: f64,
    /// Turn back once `p > upper`.
    pub upper: f64,
    /// Turn forward again once `p ≤ lower`.
    pub lower: f64,
}

/// The paper's heuristic (Section IV-C): 15 cm/s, rotate back above 0.015, forward again at
/// 0.009.
pub const PAPER_HEURISTIC: HysteresisSetting = HysteresisSetting {
    speed_m_per_s: 0.15,
    upper: 0.015,
    lower: 0.009,
};

impl std::fmt::Display for HysteresisSetting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // Rounded to 1e-9 cm/s so that 0.15 m/s prints as 15, not 15.000000000000002.
        let cm_per_s = (self.speed_m_per_s * 1e11).round() / 1e9;
        write!(
            f,
            "{cm_per_s} cm/s, rotate back above {}, forward again at {}",
            self.upper, self.lower
        )
    }
}

/// The paper's heuristic (Section IV-C): drive at one fixed speed; facing the destination,
/// rotate once `p` exceeds `upper`; facing the start, drive back until `p` has fallen to
/// `lower`, then rotate and drive forward again. The paper's setting is [`PAPER_HEURISTIC`].
///
/// The thresholds are checked at decision steps, so `p` can pass `upper` by up to one step's
/// growth before the robot turns — the paper's heuristic has the same property.
#[derive(Clone, Debug, Serialize)]
pub struct Hysteresis {
    /// Forward action used while advancing.
    pub forward: usize,
    /// Backward action used while retreating.
    pub backward: usize,
    /// The rotation.
    pub rotate: usize,
    /// Turn back once `p > upper`.
    pub upper: f64,
    /// Turn forward again once `p ≤ lower`.
    pub lower: f64,
    /// The driving speed (m/s), for the name.
    pub speed_m_per_s: f64,
}

impl Hysteresis {
    /// The heuristic at `speed_m_per_s`, using the forward and backward actions of that speed
    /// and the first rotation of the action set.
    pub fn new(
        actions: &[Action],
        speed_m_per_s: f64,
        upper: f64,
        lower: f64,
    ) -> Result<Self, ControlError> {
        let pick = |want_forward: bool| {
            actions.iter().position(|a| match a.motion {
                Motion::Forward { speed_m_per_s: s } => {
                    want_forward && (s - speed_m_per_s).abs() < 1e-9
                }
                Motion::Backward { speed_m_per_s: s } => {
                    !want_forward && (s - speed_m_per_s).abs() < 1e-9
                }
                Motion::Rotate { .. } => false,
            })
        };
        let missing = |what: &str| ControlError::UnknownAction {
            name: format!("{what} at {speed_m_per_s} m/s"),
            known: actions
                .iter()
                .map(|a| a.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        };
        Ok(Self {
            forward: pick(true).ok_or_else(|| missing("forward"))?,
            backward: pick(false).ok_or_else(|| missing("backward"))?,
            rotate: actions
                .iter()
                .position(Action::is_rotation)
                .ok_or_else(|| missing("rotation"))?,
            upper,
            lower,
            speed_m_per_s,
        })
    }

    /// The paper's setting, [`PAPER_HEURISTIC`].
    pub fn paper(actions: &[Action]) -> Result<Self, ControlError> {
        let h = PAPER_HEURISTIC;
        Self::new(actions, h.speed_m_per_s, h.upper, h.lower)
    }
}

impl Controller for Hysteresis {
    fn name(&self) -> String {
        format!(
            "hysteresis({} cm/s, {}/{})",
            self.speed_m_per_s * 100.0,
            self.upper,
            self.lower
        )
    }

    fn choose(&mut self, ctx: &DecisionContext<'_>) -> Result<usize, ControlError> {
        Ok(match ctx.heading {
            Heading::TowardGoal if ctx.p > self.upper => self.rotate,
            Heading::TowardGoal => self.forward,
            Heading::TowardStart if ctx.p <= self.lower => self.rotate,
            Heading::TowardStart => self.backward,
        })
    }
}
