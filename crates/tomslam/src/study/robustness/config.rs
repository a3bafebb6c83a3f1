//! The sweep's settings and its points.

use super::Perturbation;
use crate::pipeline::{LOW_FLOOR, ReproduceConfig};
use crate::scenario::{Scenario, edit};
use serde::Serialize;

/// Settings of the sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobustnessConfig {
    /// Collection protocol, seeds, DP grid and `w_i0` rule of every point (the bootstrap and
    /// the Section V option are not used).
    pub reproduce: ReproduceConfig,
    /// Factors on the odometry noise standard deviations.
    pub noise_factors: Vec<f64>,
    /// Factors on the geometry: beacon spacing, corridor width and (when the scenario has
    /// fins) fin depth.
    pub geometry_factors: Vec<f64>,
    /// Factors of [`Perturbation::BeaconStretch`], after the geometry points (default none).
    pub stretch_factors: Vec<f64>,
    /// Also refit every point with the power laws' floor lowered to this `p` (instead of the
    /// paper's 0.0005, below which every action maps `p` to the floor itself) and record
    /// whether that model still has a law from the start: whether the law owes its
    /// existence to the floor rule. `None` skips the check.
    pub floor_check: Option<f64>,
    /// Independent collections per point (at least 1): collection `c` collects its SLAM data
    /// from base seed `seed + c` and gets its own fit and law; every law runs the same
    /// closed-loop seeds. 1 is the paper's method as it is, one fit per point.
    pub collections: usize,
    /// Also run the reproduction's hysteresis sweep (speed × upper × lower threshold) at
    /// every point on its training seeds ([`ReproduceConfig::sweep_training_seed`]), and
    /// report its fastest setting that reached on every training seed with no decision step
    /// over `δ`, run again on the point's seeds ([`RobustnessPoint::best_hysteresis`]): the
    /// paper's heuristic passes `δ` on about a fifth of its steps, this baseline on none.
    /// It does not change whether a point holds.
    ///
    /// [`RobustnessPoint::best_hysteresis`]: super::RobustnessPoint::best_hysteresis
    pub hysteresis_sweep: bool,
    /// Also run the receding-horizon covariance planner ([`crate::plan`]) at every point on
    /// the same seeds ([`RobustnessPoint::planner`]): the fastest controller within `δ` in
    /// the reproduction, and whether it turns back there. It does not change whether a
    /// point holds.
    ///
    /// [`RobustnessPoint::planner`]: super::RobustnessPoint::planner
    pub planner: bool,
    /// Also run each collection's DP law after a standing start of this many rotations on
    /// the spot ([`crate::control::StandingStart`]), on the same seeds, with a verdict of its
    /// own ([`RobustnessPoint::dp_standing_start`]); 0 leaves it out. It does not change
    /// whether a point holds, which is the paper's method's verdict.
    ///
    /// [`RobustnessPoint::dp_standing_start`]: super::RobustnessPoint::dp_standing_start
    pub standing_start: usize,
}

impl RobustnessConfig {
    /// The default sweep: noise ×0.8, ×0.9, ×1.1, ×1.2 and geometry ×0.9, ×1.1, with the
    /// reproduction's settings.
    pub fn new(reproduce: ReproduceConfig) -> Self {
        Self {
            reproduce,
            noise_factors: vec![0.8, 0.9, 1.1, 1.2],
            geometry_factors: vec![0.9, 1.1],
            stretch_factors: Vec::new(),
            floor_check: Some(LOW_FLOOR),
            collections: 1,
            hysteresis_sweep: false,
            planner: false,
            standing_start: 2,
        }
    }

    /// The points of the sweep on `base`, nominal first: one perturbation at a time.
    pub fn points(&self, base: &Scenario) -> Vec<Perturbation> {
        let has_fins = edit::has_fins(&base.world.walls);
        let mut points = vec![Perturbation::Nominal];
        points.extend(
            self.noise_factors
                .iter()
                .map(|&f| Perturbation::OdometryNoise(f)),
        );
        for &f in &self.geometry_factors {
            points.push(Perturbation::BeaconSpacing(f));
        }
        for &f in &self.geometry_factors {
            points.push(Perturbation::CorridorWidth(f));
        }
        if has_fins {
            for &f in &self.geometry_factors {
                points.push(Perturbation::FinDepth(f));
            }
        }
        points.extend(
            self.stretch_factors
                .iter()
                .map(|&f| Perturbation::BeaconStretch(f)),
        );
        points
    }
}
