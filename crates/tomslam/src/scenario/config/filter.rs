//! `[filter]`: the SLAM back end, the EKF's Jacobians and the fusion gate.

use super::serde_helpers::is_zero;
use serde::{Deserialize, Serialize};

/// `[filter]`: which EKF-SLAM variant the closed loop runs, and which observations it fuses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FilterConfig {
    /// Where the filter evaluates its Jacobians: `"standard"` (at the latest estimate, the
    /// textbook EKF; default), `"first_estimates"` (the first-estimates Jacobian EKF of
    /// Huang, Mourikis & Roumeliotis, consistent on long explorations; see [`crate::ekf`]) or
    /// `"ideal"` (at the true state: a simulation-only reference).
    pub jacobians: Jacobians,
    /// An observation of a beacon is fused only if the robot has driven at least this far
    /// (m, odometry) since the filter last fused one of that beacon: repeated observations
    /// from one viewpoint are not independent (see [`crate::ekf::gate`]). 0 (default): every
    /// observation.
    #[serde(skip_serializing_if = "is_zero")]
    pub fuse_min_travel_m: f64,
    /// With `fuse_min_travel_m` > 0, a beacon is also fused again once the robot has turned
    /// at least this much (degrees, odometry `Σ|ω|·dt`) since the filter last fused it, as
    /// SLAM front ends do (0.5 rad in Karto, slam_toolbox and GMapping); turning on the spot
    /// then fuses each beacon in view once per this angle. 0 (default): turning never
    /// re-admits a beacon, and a long turn on the spot fuses nothing.
    #[serde(skip_serializing_if = "is_zero")]
    pub fuse_min_turn_deg: f64,
    /// The SLAM back end: `"ekf"` (the EKF with the Jacobians above; default) or
    /// `"smoother"` (a factor-graph smoother over keyframe poses and landmarks, relinearised
    /// as it goes; see [`crate::smoother`]).
    #[serde(skip_serializing_if = "Backend::is_ekf")]
    pub backend: Backend,
}

/// Which SLAM back end the closed loop runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Backend {
    /// The EKF ([`crate::ekf`]), with the scenario's Jacobians.
    #[default]
    Ekf,
    /// The smoother ([`crate::smoother`]).
    Smoother,
}

impl Backend {
    /// The name used in scenario files and reports: `ekf` or `smoother`.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Ekf => "ekf",
            Backend::Smoother => "smoother",
        }
    }

    // serde's `skip_serializing_if` passes a reference.
    #[allow(clippy::trivially_copy_pass_by_ref)]
    fn is_ekf(&self) -> bool {
        *self == Backend::Ekf
    }
}

impl std::fmt::Display for Backend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Where the EKF evaluates the Jacobians of its motion and observation models.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Jacobians {
    /// At the latest estimate: motion Jacobians at the updated pose, observation Jacobians at
    /// the current robot and landmark estimates (the textbook EKF).
    #[default]
    Standard,
    /// First-estimates Jacobians (FEJ-EKF): motion Jacobians from the propagated poses,
    /// observation Jacobians at the robot's propagated pose and each landmark's first
    /// estimate.
    FirstEstimates,
    /// The ideal EKF, a simulation-only diagnostic: every Jacobian at the true state (the true
    /// pose before each motion step and at each scan, the true beacon positions), which only a
    /// simulation knows. It is the reference of consistency (Huang & Dissanayake 2007; Huang,
    /// Mourikis & Roumeliotis 2008). Where the truth is not given, as in the planner's
    /// prediction, it linearises at the estimate like [`Jacobians::Standard`].
    Ideal,
}

impl Jacobians {
    /// The variants a robot can run, standard first.
    pub const ALL: [Jacobians; 2] = [Jacobians::Standard, Jacobians::FirstEstimates];

    /// [`Jacobians::ALL`] and the ideal EKF, the reference of consistency in simulation.
    pub const WITH_IDEAL: [Jacobians; 3] = [
        Jacobians::Standard,
        Jacobians::FirstEstimates,
        Jacobians::Ideal,
    ];

    /// The name used in scenario files and reports: `standard`, `first_estimates` or
    /// `ideal`.
    pub fn name(self) -> &'static str {
        match self {
            Jacobians::Standard => "standard",
            Jacobians::FirstEstimates => "first_estimates",
            Jacobians::Ideal => "ideal",
        }
    }
}

impl std::fmt::Display for Jacobians {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
