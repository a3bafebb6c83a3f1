//! The robot's motion model, eq. (1): the discrete unicycle `f`, its Jacobians and the velocity
//! noise `Σ`. The simulator drives the true robot with it (plus sampled noise) and the filter
//! predicts with it, so that a consistent filter is possible in principle.

use crate::geometry::Pose2;
use nalgebra::{Matrix3, Matrix3x2};
use serde::{Deserialize, Serialize};

/// Velocity noise of the robot (the paper's `d_x` with covariance `Σ`, eq. 1).
///
/// The noise is applied to the commanded velocities, once per time step of `dt`, and held
/// over that step:
///
/// * `σ_v² = (v_floor_m_per_s + v_per_speed·|v|)² + v_var_per_speed_m_per_s·|v|` (m²/s²),
/// * `σ_ω² = (w_floor_rad_per_s + w_per_speed_rad_per_m·|v| + w_per_rate·|ω|)²
///   + w_var_per_speed_rad2_per_s_m·|v|` (rad²/s²),
///
/// so `Σ = diag(σ_v², σ_ω²)`. The first terms make the standard deviation grow with speed, so
/// that over a distance `D` driven at speed `v` the odometry error's variance grows like
/// `D·|v|` (slow driving is cheap per metre); the variance-per-speed terms make it grow like
/// `D` alone (`c·dt·D` after `D/(|v|·dt)` steps), the same per metre at every speed, as wheel
/// odometry whose errors come from the ground rolled over. Both variance terms default to 0. Because a fresh sample is drawn every step, the values are tied
/// to the step length; the defaults are tuned for `dt = 0.1 s`.
///
/// The defaults ([`MotionNoise::default`]) are those of a small differential-drive robot with
/// wheel odometry: 13 % speed error plus 3.25 mm/s; heading-rate error of 3.9°/s per m/s of
/// speed (wheel slip while driving) plus 0.065°/s (drift); and 3.25 % of the turn rate. With
/// the default [`crate::world::SensorParams`] in [`crate::world::World::corridor`] and path
/// following on the estimate, the error bound then grows from 0 to the paper's `δ = 0.015` in
/// about 10–11 actions of 15 s at 15 cm/s (about 24 m: the 26 m mission cannot be driven
/// straight at full speed without passing `δ`), falls again when the robot turns and drives
/// back over the mapped beacons, and stays lower on the next advance; the paper's heuristic
/// then needs about ten turns. `tests/it/behaviour.rs` checks this. The values were found by a
/// search over noise levels and corridor layouts: the
/// working region is narrow, and noise 20 % higher already leaves the fitted model without a
/// certified law from the start.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionNoise {
    /// Speed noise floor (m/s). Default `0.00325`.
    pub v_floor_m_per_s: f64,
    /// Speed noise per unit speed (dimensionless). Default `0.13`.
    pub v_per_speed: f64,
    /// Turn-rate noise floor (rad/s). Default `0.065°/s`.
    pub w_floor_rad_per_s: f64,
    /// Turn-rate noise per unit speed (rad/m). Default `3.9°/m`.
    pub w_per_speed_rad_per_m: f64,
    /// Turn-rate noise per unit turn rate (dimensionless). Default `0.0325`.
    pub w_per_rate: f64,
    /// Speed-noise *variance* per unit speed (m/s: (m/s)² per m/s), added to `σ_v²`. Default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub v_var_per_speed_m_per_s: f64,
    /// Turn-rate-noise *variance* per unit speed (rad²/(s·m): (rad/s)² per m/s), added to
    /// `σ_ω²`. Default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub w_var_per_speed_rad2_per_s_m: f64,
}

// serde's `skip_serializing_if` passes a reference.
#[allow(clippy::trivially_copy_pass_by_ref)]
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Default for MotionNoise {
    fn default() -> Self {
        Self {
            v_floor_m_per_s: 0.00325,
            v_per_speed: 0.13,
            w_floor_rad_per_s: 0.065_f64.to_radians(),
            w_per_speed_rad_per_m: 3.9_f64.to_radians(),
            w_per_rate: 0.0325,
            v_var_per_speed_m_per_s: 0.0,
            w_var_per_speed_rad2_per_s_m: 0.0,
        }
    }
}

impl MotionNoise {
    /// Standard deviations `(σ_v, σ_ω)` (m/s, rad/s) for the commands `v`, `ω`.
    pub fn sigmas(&self, v_m_per_s: f64, w_rad_per_s: f64) -> (f64, f64) {
        let v = v_m_per_s.abs();
        let sigma_v = self.v_floor_m_per_s + self.v_per_speed * v;
        let sigma_w = self.w_floor_rad_per_s
            + self.w_per_speed_rad_per_m * v
            + self.w_per_rate * w_rad_per_s.abs();
        // Without the variance terms the standard deviations are returned as computed, so
        // scenarios that do not use them give the same bytes as before the terms existed.
        let with_var = |sigma: f64, var: f64| {
            if var == 0.0 {
                sigma
            } else {
                (sigma * sigma + var * v).sqrt()
            }
        };
        (
            with_var(sigma_v, self.v_var_per_speed_m_per_s),
            with_var(sigma_w, self.w_var_per_speed_rad2_per_s_m),
        )
    }

    /// The same model with every variance multiplied by `factor` (every standard-deviation
    /// coefficient multiplied by `√factor`). Used to give a filter deliberately wrong process
    /// noise in power checks.
    pub fn scaled_variance(&self, factor: f64) -> MotionNoise {
        let s = factor.sqrt();
        MotionNoise {
            v_floor_m_per_s: self.v_floor_m_per_s * s,
            v_per_speed: self.v_per_speed * s,
            w_floor_rad_per_s: self.w_floor_rad_per_s * s,
            w_per_speed_rad_per_m: self.w_per_speed_rad_per_m * s,
            w_per_rate: self.w_per_rate * s,
            v_var_per_speed_m_per_s: self.v_var_per_speed_m_per_s * factor,
            w_var_per_speed_rad2_per_s_m: self.w_var_per_speed_rad2_per_s_m * factor,
        }
    }
}

/// The discrete unicycle motion model `f` of eq. (1), used by both the simulator and the
/// filter:
///
/// `x ← x + v·dt·cos φ`, `y ← y + v·dt·sin φ`, `φ ← wrap(φ + ω·dt)`.
///
/// The position moves along the heading held at the start of the step (explicit Euler).
pub fn unicycle(pose: &Pose2, v_m_per_s: f64, w_rad_per_s: f64, dt_s: f64) -> Pose2 {
    let (s, c) = pose.heading_rad.sin_cos();
    Pose2::new(
        pose.x_m + v_m_per_s * dt_s * c,
        pose.y_m + v_m_per_s * dt_s * s,
        pose.heading_rad + w_rad_per_s * dt_s,
    )
}

/// Jacobians `(F_x, F_u)` of [`unicycle`] at `pose` for commands `(v, ω)`:
///
/// `F_x = [[1, 0, −v·dt·sin φ], [0, 1, v·dt·cos φ], [0, 0, 1]]`,
/// `F_u = [[dt·cos φ, 0], [dt·sin φ, 0], [0, dt]]`.
pub fn motion_jacobians(
    pose: &Pose2,
    v_m_per_s: f64,
    _w_rad_per_s: f64,
    dt_s: f64,
) -> (Matrix3<f64>, Matrix3x2<f64>) {
    let (s, c) = pose.heading_rad.sin_cos();
    let vdt = v_m_per_s * dt_s;
    let f_x = Matrix3::new(1.0, 0.0, -vdt * s, 0.0, 1.0, vdt * c, 0.0, 0.0, 1.0);
    let f_u = Matrix3x2::new(dt_s * c, 0.0, dt_s * s, 0.0, 0.0, dt_s);
    (f_x, f_u)
}
