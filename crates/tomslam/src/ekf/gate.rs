//! Which scans the filter fuses: the motion gate of a SLAM front end.
//!
//! A laser scans every period whatever the robot does, but scans taken from one pose are not
//! independent evidence on a real robot: the same beacon seen from the same place returns the
//! same systematic error (its shape, the scanner's calibration). SLAM systems therefore fuse a
//! scan only once the robot has moved or turned enough since the last one they fused (Karto
//! and slam_toolbox: 0.5 m or 0.5 rad; GMapping: 1 m or 0.5 rad; Cartographer's motion filter).
//! Without such a gate a simulator with white sensor noise rewards standing still: each scan
//! is new information, and a robot that rotates on the spot for a minute at the start maps
//! the first beacons far better than driving past them does.
//!
//! [`FusionGate`] keeps the odometry travelled (`Σ|v|·dt`) and turned (`Σ|ω|·dt`) since the
//! last fused scan, in whole micrometres and microradians so that it is exact and the same in
//! every order of summation; a scan is due when either reaches its threshold
//! ([`crate::scenario::FilterConfig`]`::fuse_min_travel_m` and `fuse_min_turn_deg`). With
//! both thresholds zero (the default) every scan is fused. The closed loop
//! ([`crate::mission`]) and the planner's prediction ([`crate::plan`]) run the same gate on the
//! velocities they give the filter's prediction.

use crate::scenario::FilterConfig;
use serde::{Deserialize, Serialize};

/// The thresholds of a [`FusionGate`], in micrometres and microradians.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct GateThresholds {
    /// Travel since the last fused scan that makes a scan due (µm); 0: travel never does.
    pub travel_um: u64,
    /// Turn since the last fused scan that makes a scan due (µrad); 0: turning never does.
    pub turn_urad: u64,
}

impl GateThresholds {
    /// The thresholds of a scenario's `[filter]` table.
    pub fn of(config: &FilterConfig) -> Self {
        Self {
            travel_um: micro(config.fuse_min_travel_m),
            turn_urad: micro(config.fuse_min_turn_deg.to_radians()),
        }
    }

    /// Whether the gate is off: every scan fused.
    pub fn is_open(&self) -> bool {
        self.travel_um == 0 && self.turn_urad == 0
    }
}

/// `round(x · 10⁶)` of a finite non-negative value (0 for anything else).
fn micro(x: f64) -> u64 {
    if x.is_finite() && x > 0.0 {
        (x * 1e6).round() as u64
    } else {
        0
    }
}

/// Odometry since the last fused scan (see the module doc).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize,
)]
pub struct FusionGate {
    /// Travel since the last fused scan (µm).
    pub travel_um: u64,
    /// Turn since the last fused scan (µrad).
    pub turn_urad: u64,
}

impl FusionGate {
    /// Adds one integration step of commanded velocities `v` (m/s) and `w` (rad/s) over `dt`
    /// (s). Does nothing when the gate is open, so that its state stays zero.
    pub fn advance(&mut self, thresholds: &GateThresholds, v: f64, w: f64, dt: f64) {
        if thresholds.is_open() {
            return;
        }
        self.travel_um = self.travel_um.saturating_add(micro(v.abs() * dt));
        self.turn_urad = self.turn_urad.saturating_add(micro(w.abs() * dt));
    }

    /// Whether a scan taken now is fused: the gate is open, or the travel or the turn since
    /// the last fused scan has reached its (non-zero) threshold.
    pub fn due(&self, thresholds: &GateThresholds) -> bool {
        thresholds.is_open()
            || (thresholds.travel_um > 0 && self.travel_um >= thresholds.travel_um)
            || (thresholds.turn_urad > 0 && self.turn_urad >= thresholds.turn_urad)
    }

    /// Starts counting anew after a fused scan.
    pub fn fused(&mut self) {
        *self = Self::default();
    }
}
