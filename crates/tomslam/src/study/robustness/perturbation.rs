//! What one point of the sweep changes in the base scenario.

use crate::scenario::{Scenario, edit};
use serde::Serialize;

/// What one point of the sweep changes in the base scenario.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", content = "factor", rename_all = "snake_case")]
pub enum Perturbation {
    /// The base scenario itself.
    Nominal,
    /// Every odometry noise standard deviation scaled by the factor (variances by its square).
    OdometryNoise(f64),
    /// Beacon spacing scaled by the factor over the same stretch of corridor
    /// ([`respace_beacons`]): the first and the last beacon stay, and as many beacons stand
    /// evenly between them as make the gaps nearest the factor times the mean gap (on `paper`
    /// ×0.9 gives 23 beacons 1.36 m apart, ×1.1 19 beacons 1.67 m apart; 21 at 1.5 m). The
    /// density of the map changes, not where it ends.
    ///
    /// [`respace_beacons`]: edit::respace_beacons
    BeaconSpacing(f64),
    /// Every beacon's distance along `x` from the start scaled by the factor: the spacing and
    /// the extent of the beacon row change together, so ×0.9 on `paper` ends the row 0.8 m
    /// short of the destination. Not in the default sweep ([`RobustnessConfig::stretch_factors`]).
    ///
    /// [`RobustnessConfig::stretch_factors`]: super::RobustnessConfig::stretch_factors
    BeaconStretch(f64),
    /// Corridor width scaled by the factor: every wall's and beacon's offset across the
    /// corridor (along `y`) from the start.
    CorridorWidth(f64),
    /// Depth of the beacon-recess fins (walls shorter than 1 m) scaled by the factor.
    FinDepth(f64),
}

impl Perturbation {
    /// The perturbed scenario.
    pub fn apply(self, base: &Scenario) -> Scenario {
        match self {
            Perturbation::Nominal => base.clone(),
            Perturbation::OdometryNoise(f) => edit::scale_noise(base, f),
            Perturbation::FinDepth(f) => edit::scale_fins(base, f),
            Perturbation::BeaconSpacing(f) => edit::respace_beacons(base, f),
            Perturbation::BeaconStretch(f) => edit::stretch_beacons(base, f),
            Perturbation::CorridorWidth(f) => edit::scale_width(base, f),
        }
    }

    /// A short label, as in the table and the figure.
    pub fn label(self) -> String {
        match self {
            Perturbation::Nominal => "nominal".to_owned(),
            Perturbation::OdometryNoise(f) => format!("odometry noise ×{f}"),
            Perturbation::BeaconSpacing(f) => format!("beacon spacing ×{f}"),
            Perturbation::BeaconStretch(f) => format!("beacon row stretched ×{f}"),
            Perturbation::CorridorWidth(f) => format!("corridor width ×{f}"),
            Perturbation::FinDepth(f) => format!("fin depth ×{f}"),
        }
    }
}
