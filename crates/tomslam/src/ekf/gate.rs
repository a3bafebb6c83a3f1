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
//! is exact and the same in every order of summation), the odometry turned (`Σ|ω|·dt`, in
//! whole microradians) and, per beacon, both at the last fused observation of it. An
//! observation is fused if the beacon was never fused, or the robot has driven at least
//! `[filter] fuse_min_travel_m` since, or (when `[filter] fuse_min_turn_deg` is set) turned at
//! least that much since. Without the turn rule, turning on the spot moves no viewpoint: it
//! brings beacons into view that were not seen from here (fused, once) and re-observes the
//! others (not fused), so a robot that turns on the spot for long fuses nothing and its
//! heading variance grows with every turn. The turn rule is the front ends' second
//! criterion (the 0.5 rad above): a beacon is fused again once the robot has turned that far,
//! so turning on the spot fuses each beacon in view once per that angle. A travel threshold
//! below one scan period's travel at the slowest speed leaves every scan taken while driving
//! whole. With the travel threshold 0 (the default) the gate is open and every observation
//! is fused. The embedded `paper` scenario uses 0.01 m without the turn rule, so that its
//! turn-backs, not standing still, re-observe the beacons. The closed loop
//! ([`crate::mission`]) and the planner's prediction ([`crate::plan`]) run the same gate on
//! the velocities they give the filter's prediction.

use crate::scenario::FilterConfig;
use crate::world::Observation;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// The thresholds of a [`FusionGate`]: travel (µm) or turn (µrad) before a beacon is fused
/// again; a travel threshold of 0 fuses every observation, a turn threshold of 0 leaves
/// turning out of it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct GateThreshold {
    /// Travel between two fused observations of one beacon (µm).
    pub travel_um: u64,
    /// Turn between two fused observations of one beacon (µrad; 0: turning never re-admits).
    pub turn_urad: u64,
}

impl GateThreshold {
    /// The thresholds of a scenario's `[filter]` table.
    pub fn of(config: &FilterConfig) -> Self {
        Self {
            travel_um: micro(config.fuse_min_travel_m),
            turn_urad: micro(config.fuse_min_turn_deg.to_radians()),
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

/// Where the robot was, in odometry travelled and turned, at a beacon's last fused
/// observation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct GateMark {
    /// Odometry travelled then (µm).
    pub travel_um: u64,
    /// Odometry turned then (µrad).
    pub turn_urad: u64,
}

/// Odometry travelled and turned and, per beacon, both at its last fused observation (see
/// the module doc). Empty and unchanging while the gate is open.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct FusionGate {
    /// Odometry travelled since the start (µm).
    pub travel_um: u64,
    /// Odometry turned since the start, `Σ|ω|·dt` (µrad).
    pub turn_urad: u64,
    /// Per beacon index, the odometry at its last fused observation (`None`: never fused).
    pub last_fused: Vec<Option<GateMark>>,
}

impl FusionGate {
    /// A gate at the start with nothing fused, for contexts built by hand.
    pub fn empty() -> &'static FusionGate {
        static EMPTY: FusionGate = FusionGate {
            travel_um: 0,
            turn_urad: 0,
            last_fused: Vec::new(),
        };
        &EMPTY
    }

    /// Adds one integration step of commanded speed `v` (m/s) and turn rate `w` (rad/s)
    /// over `dt` (s).
    pub fn advance(&mut self, threshold: &GateThreshold, v: f64, w: f64, dt: f64) {
        if !threshold.is_open() {
            self.travel_um = self.travel_um.saturating_add(micro(v.abs() * dt));
            if threshold.turn_urad > 0 {
                self.turn_urad = self.turn_urad.saturating_add(micro(w.abs() * dt));
            }
        }
    }

    /// Whether an observation of `beacon` would be fused now.
    pub fn admits(&self, threshold: &GateThreshold, beacon: usize) -> bool {
        threshold.is_open()
            || match self.last_fused.get(beacon).copied().flatten() {
                None => true,
                Some(at) => {
                    self.travel_um - at.travel_um >= threshold.travel_um
                        || (threshold.turn_urad > 0
                            && self.turn_urad - at.turn_urad >= threshold.turn_urad)
                }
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
        let mark = GateMark {
            travel_um: self.travel_um,
            turn_urad: self.turn_urad,
        };
        for o in &kept {
            if self.last_fused.len() <= o.beacon {
                self.last_fused.resize(o.beacon + 1, None);
            }
            self.last_fused[o.beacon] = Some(mark);
        }
        Cow::Owned(kept)
    }

    /// [`FusionGate::select`] in place: keeps in `scan` the observations the filter fuses
    /// now, in their order, and records them as fused (without allocating).
    pub fn retain_fused(&mut self, threshold: &GateThreshold, scan: &mut Vec<Observation>) {
        if threshold.is_open() {
            return;
        }
        scan.retain(|o| self.admits(threshold, o.beacon));
        let mark = GateMark {
            travel_um: self.travel_um,
            turn_urad: self.turn_urad,
        };
        for o in scan.iter() {
            if self.last_fused.len() <= o.beacon {
                self.last_fused.resize(o.beacon + 1, None);
            }
            self.last_fused[o.beacon] = Some(mark);
        }
    }

    /// What decides the gate's future: per beacon, the travel since its last fused
    /// observation, saturated at the threshold (`u64::MAX` for never fused), and, with a turn
    /// threshold, the turn since, saturated likewise (two entries per beacon). Two states
    /// with the same key admit the same observations whatever the robot does next.
    pub fn key(&self, threshold: &GateThreshold) -> Vec<u64> {
        if threshold.is_open() {
            return Vec::new();
        }
        let turns = threshold.turn_urad > 0;
        let mut key = Vec::with_capacity(self.last_fused.len() * if turns { 2 } else { 1 });
        for l in &self.last_fused {
            match l {
                None => {
                    key.push(u64::MAX);
                    if turns {
                        key.push(u64::MAX);
                    }
                }
                Some(at) => {
                    key.push((self.travel_um - at.travel_um).min(threshold.travel_um));
                    if turns {
                        key.push((self.turn_urad - at.turn_urad).min(threshold.turn_urad));
                    }
                }
            }
        }
        key
    }
}
