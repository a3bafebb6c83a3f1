//! `[[actions]]`: the entries of the action set `U` and their kinds.

use crate::action::{Action, Motion};
use serde::{Deserialize, Serialize};

/// One `[[actions]]` entry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionConfig {
    /// Short unique name, e.g. `"fwd15"`.
    pub name: String,
    /// `"forward"`, `"backward"` or `"rotate"` (180° in place).
    pub kind: ActionKind,
    /// Speed for forward/backward actions (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_m_per_s: Option<f64>,
    /// Duration of forward/backward actions (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// Turn rate of a rotation (deg/s); its duration is 180 / rate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_deg_per_s: Option<f64>,
}

/// The kind of an action.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionKind {
    /// Drive towards the destination.
    Forward,
    /// Drive back towards the start.
    Backward,
    /// Rotate 180° in place.
    Rotate,
}

impl ActionConfig {
    /// The config entry describing an action.
    pub fn from_action(a: &Action) -> Self {
        match a.motion {
            Motion::Forward { speed_m_per_s } | Motion::Backward { speed_m_per_s } => Self {
                name: a.name.clone(),
                kind: if matches!(a.motion, Motion::Forward { .. }) {
                    ActionKind::Forward
                } else {
                    ActionKind::Backward
                },
                speed_m_per_s: Some(speed_m_per_s),
                duration_s: Some(a.duration_s),
                rate_deg_per_s: None,
            },
            Motion::Rotate { rate_rad_per_s } => Self {
                name: a.name.clone(),
                kind: ActionKind::Rotate,
                speed_m_per_s: None,
                duration_s: None,
                rate_deg_per_s: Some(rate_rad_per_s.to_degrees()),
            },
        }
    }
}
