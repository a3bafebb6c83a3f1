//! Which observations the filter fuses: a viewpoint gate.
//!
//! A laser scans every period whatever the robot does, but two observations of one beacon
//! from one place are not independent evidence on a real robot: the beacon seen from the same
//! viewpoint returns the same systematic error (its shape, the scanner's calibration, the
//! multipath of that geometry). SLAM front ends therefore add a measurement only once the
//! robot has moved since it last used one (Karto and slam_toolbox fuse a scan after 0.5 m or
//! 0.5 rad, GMapping after 1 m or 0.5 rad, Cartographer's motion filter after 0.2 m). Without
//! such a rule a simulator with white sensor noise rewards standing still: a robot rotating
//! on the spot at the start for a minute (about 240 scans) maps the first beacons far better
//! than driving past them does, and a planner on the filter's covariance learns to do so.
//!
//! [`FusionGate`] keeps the odometry travelled (`Σ|v|·dt`, in whole micrometres so that it
//! is exact and the same in every order of summation) and, per beacon, the travel at which
//! the filter last fused an observation of it. An observation is fused if the beacon was
//! never fused, or the robot has driven at least `[filter] fuse_min_travel_m` since. Turning
//! on the spot moves no viewpoint: it brings beacons into view that were not seen from here
//! (fused, once) and re-observes the others (not fused). A threshold below one scan period's
//! travel at the slowest speed leaves every scan taken while driving whole. With the
//! threshold 0 (the default) every observation is fused. The closed loop
//! ([`crate::mission`]) and the planner's prediction ([`crate::plan`]) run the same gate on
//! the velocities they give the filter's prediction.

use crate::scenario::FilterConfig;
use crate::world::Observation;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// The threshold of a [`FusionGate`]: travel (µm) before a beacon is fused again; 0 fuses
/// every observation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct GateThreshold {
    /// Travel between two fused observations of one beacon (µm).
    pub travel_um: u64,
}

impl GateThreshold {
    /// The threshold of a scenario's `[filter]` table.
    pub fn of(config: &FilterConfig) -> Self {
        Self {
            travel_um: micro(config.fuse_min_travel_m),
        }
    }

    /// Whether the gate is off: every observation fused.
    pub fn is_open(&self) -> bool {
        self.travel_um == 0
    }
}

/// `round(x · 10⁶)` of a finite positive value (0 for anything else).
fn micro(x: f64) -> u64 {
    if x.is_finite() && x > 0.0 {
        (x * 1e6).round() as u64
    } else {
        0
    }
}

/// Odometry travelled and, per beacon, the travel at its last fused observation (see the
/// module doc). Empty and unchanging while the gate is open.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct FusionGate {
    /// Odometry travelled since the start (µm).
    pub travel_um: u64,
    /// Per beacon index, the travel at its last fused observation (`None`: never fused).
    pub last_fused_um: Vec<Option<u64>>,
}

impl FusionGate {
    /// A gate at the start with nothing fused, for contexts built by hand.
    pub fn empty() -> &'static FusionGate {
        static EMPTY: FusionGate = FusionGate {
            travel_um: 0,
            last_fused_um: Vec::new(),
        };
        &EMPTY
    }

    /// Adds one integration step of commanded speed `v` (m/s) over `dt` (s).
    pub fn advance(&mut self, threshold: &GateThreshold, v: f64, dt: f64) {
        if !threshold.is_open() {
            self.travel_um = self.travel_um.saturating_add(micro(v.abs() * dt));
        }
    }

    /// Whether an observation of `beacon` would be fused now.
    pub fn admits(&self, threshold: &GateThreshold, beacon: usize) -> bool {
        threshold.is_open()
            || match self.last_fused_um.get(beacon).copied().flatten() {
                None => true,
                Some(at) => self.travel_um - at >= threshold.travel_um,
            }
    }

    /// The observations of `scan` the filter fuses now, in their order (the whole scan,
    /// borrowed, when the gate is open); records them as fused.
    pub fn select<'a>(
        &mut self,
        threshold: &GateThreshold,
        scan: &'a [Observation],
    ) -> Cow<'a, [Observation]> {
        if threshold.is_open() {
            return Cow::Borrowed(scan);
        }
        let kept: Vec<Observation> = scan
            .iter()
            .filter(|o| self.admits(threshold, o.beacon))
            .copied()
            .collect();
        for o in &kept {
            if self.last_fused_um.len() <= o.beacon {
                self.last_fused_um.resize(o.beacon + 1, None);
            }
            self.last_fused_um[o.beacon] = Some(self.travel_um);
        }
        Cow::Owned(kept)
    }

    /// What decides the gate's future: per beacon, the travel since its last fused
    /// observation, saturated at the threshold (`u64::MAX` for never fused). Two states with
    /// the same key admit the same observations whatever the robot does next.
    pub fn key(&self, threshold: &GateThreshold) -> Vec<u64> {
        if threshold.is_open() {
            return Vec::new();
        }
        self.last_fused_um
            .iter()
            .map(|l| {
                l.map_or(u64::MAX, |at| {
                    (self.travel_um - at).min(threshold.travel_um)
                })
            })
            .collect()
    }
}
