//! The control actions of the paper (Section II-C, eqs. 8, 19–23).
//!
//! An action is a velocity held for a fixed duration: "go forward at 5 cm/s for 15 s", or
//! "rotate 180° at 5°/s" (36 s). The robot always drives along its own heading; *forward*
//! means along the path towards the destination (allowed only while the robot faces the
//! destination), *backward* means back along the path towards the start (allowed only while it
//! faces the start), eqs. (22)–(23). A rotation turns the robot by 180° in place and flips which
//! way it faces.
//!
//! The paper encodes the heading as the sign of `p`; tomslam keeps it as an explicit
//! [`Heading`] and uses the signed view only for figures.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Largest drive speed (m/s) a scenario or a model may ask for.
pub const MAX_SPEED_M_PER_S: f64 = 10.0;

/// Which way along the path the robot faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Heading {
    /// Facing the destination (the paper's `p ≥ 0`).
    TowardGoal,
    /// Facing the start (the paper's `p < 0`).
    TowardStart,
}

impl Heading {
    /// The other heading, after a 180° rotation.
    pub fn flipped(self) -> Self {
        match self {
            Heading::TowardGoal => Heading::TowardStart,
            Heading::TowardStart => Heading::TowardGoal,
        }
    }

    /// The paper's sign convention: `+1` facing the destination, `-1` facing the start.
    pub fn sign(self) -> f64 {
        match self {
            Heading::TowardGoal => 1.0,
            Heading::TowardStart => -1.0,
        }
    }

    /// Both headings, in a fixed order.
    pub const ALL: [Heading; 2] = [Heading::TowardGoal, Heading::TowardStart];

    /// Index 0 for [`Heading::TowardGoal`], 1 for [`Heading::TowardStart`].
    pub fn index(self) -> usize {
        match self {
            Heading::TowardGoal => 0,
            Heading::TowardStart => 1,
        }
    }
}

impl std::fmt::Display for Heading {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Heading::TowardGoal => "the destination",
            Heading::TowardStart => "the start",
        })
    }
}

/// What an action does to the robot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Motion {
    /// Drive towards the destination at the given speed (m/s); needs [`Heading::TowardGoal`].
    Forward {
        /// Speed (m/s), positive.
        speed_m_per_s: f64,
    },
    /// Drive back towards the start at the given speed (m/s); needs [`Heading::TowardStart`].
    Backward {
        /// Speed (m/s), positive.
        speed_m_per_s: f64,
    },
    /// Rotate in place by 180° at the given rate (rad/s, positive = counter-clockwise).
    Rotate {
        /// Turn rate (rad/s), non-zero.
        rate_rad_per_s: f64,
    },
}

/// One control action `ū^i`: a motion held for `duration_s` seconds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Action {
    /// Short name used in logs, tables and figures (e.g. `fwd15`).
    pub name: String,
    /// The motion.
    pub motion: Motion,
    /// How long the action lasts, `T(ū^i)` in eq. (20) (s).
    pub duration_s: f64,
}

impl Action {
    /// Forward at `speed_m_per_s` for `duration_s`.
    pub fn forward(name: &str, speed_m_per_s: f64, duration_s: f64) -> Self {
        Self {
            name: name.to_owned(),
            motion: Motion::Forward { speed_m_per_s },
            duration_s,
        }
    }

    /// Backward at `speed_m_per_s` for `duration_s`.
    pub fn backward(name: &str, speed_m_per_s: f64, duration_s: f64) -> Self {
        Self {
            name: name.to_owned(),
            motion: Motion::Backward { speed_m_per_s },
            duration_s,
        }
    }

    /// A 180° rotation at `rate_rad_per_s`; its duration is `π / |rate|`.
    pub fn rotate(name: &str, rate_rad_per_s: f64) -> Self {
        Self {
            name: name.to_owned(),
            motion: Motion::Rotate { rate_rad_per_s },
            duration_s: PI / rate_rad_per_s.abs(),
        }
    }

    /// Whether the action may be taken with the given heading (eqs. 22–23, without the
    /// error-bound part of admissibility, which depends on the error model).
    pub fn allowed(&self, heading: Heading) -> bool {
        match self.motion {
            Motion::Forward { .. } => heading == Heading::TowardGoal,
            Motion::Backward { .. } => heading == Heading::TowardStart,
            Motion::Rotate { .. } => true,
        }
    }

    /// Commanded change of the distance to the destination, `g_i(d) - d` in eq. (21) (m).
    pub fn delta_d_m(&self) -> f64 {
        match self.motion {
            Motion::Forward { speed_m_per_s } => -speed_m_per_s * self.duration_s,
            Motion::Backward { speed_m_per_s } => speed_m_per_s * self.duration_s,
            Motion::Rotate { .. } => 0.0,
        }
    }

    /// The heading after the action.
    pub fn heading_after(&self, heading: Heading) -> Heading {
        match self.motion {
            Motion::Rotate { .. } => heading.flipped(),
            _ => heading,
        }
    }

    /// Whether this is a rotation.
    pub fn is_rotation(&self) -> bool {
        matches!(self.motion, Motion::Rotate { .. })
    }

    /// The body-frame velocity command `(v, ω)` held during the action (m/s, rad/s). The robot
    /// drives along its heading both forward and backward: backward is forward driving after a
    /// rotation.
    pub fn velocity(&self) -> (f64, f64) {
        match self.motion {
            Motion::Forward { speed_m_per_s } | Motion::Backward { speed_m_per_s } => {
                (speed_m_per_s, 0.0)
            }
            Motion::Rotate { rate_rad_per_s } => (0.0, rate_rad_per_s),
        }
    }
}

/// The paper's nine actions, eq. (19): forward at 5, 7.5, 10 and 15 cm/s for 15 s, backward
/// at the same speeds, and a 180° rotation at 5°/s (36 s).
pub fn paper_actions() -> Vec<Action> {
    let speeds = [(5.0, "5"), (7.5, "7.5"), (10.0, "10"), (15.0, "15")];
    let mut actions = Vec::with_capacity(9);
    for (cm, label) in speeds {
        actions.push(Action::forward(&format!("fwd{label}"), cm / 100.0, 15.0));
    }
    for (cm, label) in speeds {
        actions.push(Action::backward(&format!("back{label}"), cm / 100.0, 15.0));
    }
    actions.push(Action::rotate("rotate", 5f64.to_radians()));
    actions
}
