//! The motion and observation models of the filter and their Jacobians (Section II-A).
//!
//! * Motion `f` (eq. 1) is [`crate::sim::unicycle`]; [`motion_jacobians`] gives
//!   `F_x = ∂f/∂x_r` and `F_u = ∂f/∂(v, ω)` (the noise enters through the velocities, so
//!   `F_u` is the paper's `F_{d_x}`).
//! * Observation `h` (eq. 3): range and bearing of a landmark `(l_x, l_y)` seen from
//!   `(x, y, φ)`: `r = ‖l − p‖`, `b = wrap(atan2(l_y − y, l_x − x) − φ)`.
//! * Inverse observation `g`: the landmark from a pose and a measurement,
//!   `l = p + r·(cos(φ + b), sin(φ + b))`, used to initialise new landmarks.

use crate::geometry::{Pose2, wrap_angle};
use nalgebra::{Matrix2, Matrix2x3, Matrix3, Matrix3x2, Point2, Vector2};

/// Jacobians `(F_x, F_u)` of [`crate::sim::unicycle`] at `pose` for commands `(v, ω)`:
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

/// The observation `h(pose, landmark) = [range_m, bearing_rad]` (bearing wrapped).
pub fn observation(pose: &Pose2, landmark: &Point2<f64>) -> Vector2<f64> {
    let dx = landmark.x - pose.x_m;
    let dy = landmark.y - pose.y_m;
    Vector2::new(dx.hypot(dy), wrap_angle(dy.atan2(dx) - pose.heading_rad))
}

/// Jacobians `(H_pose, H_landmark)` (2×3, 2×2) of [`observation`]. With `Δ = l − p`,
/// `q = ‖Δ‖²`, `r = √q`:
///
/// `H_landmark = [[Δx/r, Δy/r], [−Δy/q, Δx/q]]` and `H_pose = [−H_landmark, [0, −1]ᵀ]`.
///
/// Singular at `r = 0`; the filter refuses ranges below [`super::MIN_RANGE_M`] before
/// calling it.
pub fn observation_jacobians(
    pose: &Pose2,
    landmark: &Point2<f64>,
) -> (Matrix2x3<f64>, Matrix2<f64>) {
    let dx = landmark.x - pose.x_m;
    let dy = landmark.y - pose.y_m;
    let q = dx * dx + dy * dy;
    let r = q.sqrt();
    let h_l = Matrix2::new(dx / r, dy / r, -dy / q, dx / q);
    let h_p = Matrix2x3::new(-dx / r, -dy / r, 0.0, dy / q, -dx / q, -1.0);
    (h_p, h_l)
}

/// The inverse observation `g(pose, z) = p + r·(cos(φ + b), sin(φ + b))` with
/// `z = [range_m, bearing_rad]`.
pub fn inverse_observation(pose: &Pose2, z: &Vector2<f64>) -> Point2<f64> {
    let (s, c) = (pose.heading_rad + z[1]).sin_cos();
    Point2::new(pose.x_m + z[0] * c, pose.y_m + z[0] * s)
}

/// Jacobians `(G_v, G_z)` (2×3, 2×2) of [`inverse_observation`] with respect to the pose and
/// the measurement; with `θ = φ + b`:
///
/// `G_v = [[1, 0, −r·sin θ], [0, 1, r·cos θ]]`, `G_z = [[cos θ, −r·sin θ], [sin θ, r·cos θ]]`.
pub fn inverse_observation_jacobians(
    pose: &Pose2,
    z: &Vector2<f64>,
) -> (Matrix2x3<f64>, Matrix2<f64>) {
    let (s, c) = (pose.heading_rad + z[1]).sin_cos();
    let r = z[0];
    let g_v = Matrix2x3::new(1.0, 0.0, -r * s, 0.0, 1.0, r * c);
    let g_z = Matrix2::new(c, -r * s, s, r * c);
    (g_v, g_z)
}
