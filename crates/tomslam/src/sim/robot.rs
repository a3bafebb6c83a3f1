//! The true robot: the unicycle of [`crate::world::unicycle`] driven by commanded speed and
//! turn rate, corrupted by zero-mean Gaussian velocity noise whose standard deviation grows with
//! the commands ([`MotionNoise`]).

use crate::geometry::Pose2;
use crate::world::{MotionNoise, unicycle};
use rand::RngExt;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// The true robot of the simulation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrueRobot {
    /// The true pose.
    pub pose: Pose2,
}

impl TrueRobot {
    /// Advances the true pose by one step: samples `n_v ~ N(0, σ_v²)` and `n_ω ~ N(0, σ_ω²)`
    /// with `σ` from [`MotionNoise::sigmas`] of the commands, then applies [`unicycle`] with
    /// `(v + n_v, ω + n_ω)`. Draws exactly two normal samples from `rng`, `n_v` first.
    pub fn step<R: rand::Rng + ?Sized>(
        &mut self,
        v_m_per_s: f64,
        w_rad_per_s: f64,
        dt_s: f64,
        noise: &MotionNoise,
        rng: &mut R,
    ) {
        let (sigma_v, sigma_w) = noise.sigmas(v_m_per_s, w_rad_per_s);
        let n_v: f64 = rng.sample(StandardNormal);
        let n_w: f64 = rng.sample(StandardNormal);
        self.pose = unicycle(
            &self.pose,
            v_m_per_s + sigma_v * n_v,
            w_rad_per_s + sigma_w * n_w,
            dt_s,
        );
    }
}
