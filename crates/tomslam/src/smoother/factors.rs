//! The smoother's factors: residuals and their Jacobians, whitened by the noise they carry.
//!
//! * [`Odometry`] — the unicycle of [`crate::world::unicycle`] composed over the steps between
//!   two keyframes, in the frame of the first, with the covariance of the composed velocity
//!   noise (the EKF's own `F·P·Fᵀ + F_u·Σ·F_uᵀ` recursion, started at zero). Its residual is
//!   `[R(φ_a)ᵀ(p_b − p_a) − Δp, wrap(φ_b − φ_a − Δφ)]`.
//! * [`range_bearing`] — the sensor model of [`crate::world::observation`]: residual
//!   `[‖l − p‖ − r, wrap(atan2(l − p) − φ − b)]`.
//! * [`prior`] — the first pose: residual `[x − x₀, y − y₀, wrap(φ − φ₀)]`.
//!
//! Every residual `e` of covariance `C` enters the least-squares problem as `W·e` with
//! `WᵀW = C⁻¹` ([`whitening`]).

use crate::geometry::{Pose2, wrap_angle};
use crate::world::{MotionNoise, motion_jacobians, observation, observation_jacobians, unicycle};
use nalgebra::{Matrix2, Matrix2x3, Matrix3, Point2, Vector2, Vector3};

/// Variance (m², rad²) added to every diagonal entry of a covariance before it is inverted:
/// a pose prior of zero covariance (the paper's `p₀ = 0`) or an odometry factor of a turn on
/// the spot (no lateral noise) would otherwise have infinite information. A standard
/// deviation of 10 µm (10 µrad), far below every error this crate reports.
pub const COVARIANCE_FLOOR: f64 = 1e-10;

/// The motion between two keyframes: the composed unicycle in the frame of the first pose and
/// the covariance of its error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Odometry {
    /// The composed motion, as a pose in the frame of the start (`[Δx, Δy, Δφ]`, `Δφ` not
    /// wrapped).
    pub delta: Vector3<f64>,
    /// Its covariance, in the same frame.
    pub covariance: Matrix3<f64>,
    /// Integration steps composed.
    pub steps: usize,
}

impl Default for Odometry {
    fn default() -> Self {
        Self {
            delta: Vector3::zeros(),
            covariance: Matrix3::zeros(),
            steps: 0,
        }
    }
}

impl Odometry {
    /// Composes one more step of the commands `(v, ω)` held for `dt_s` with the velocity
    /// noise `noise`: the same mean and covariance recursion as the EKF's prediction
    /// ([`crate::ekf::EkfSlam::predict`]), in the start's frame.
    pub fn step(&mut self, v_m_per_s: f64, w_rad_per_s: f64, dt_s: f64, noise: &MotionNoise) {
        let at = Pose2 {
            x_m: self.delta[0],
            y_m: self.delta[1],
            heading_rad: self.delta[2],
        };
        let (f, f_u) = motion_jacobians(&at, v_m_per_s, w_rad_per_s, dt_s);
        let (sigma_v, sigma_w) = noise.sigmas(v_m_per_s, w_rad_per_s);
        let sigma = Matrix2::new(sigma_v * sigma_v, 0.0, 0.0, sigma_w * sigma_w);
        let q = f * self.covariance * f.transpose() + f_u * sigma * f_u.transpose();
        self.covariance = 0.5 * (q + q.transpose());
        let next = unicycle(&at, v_m_per_s, w_rad_per_s, dt_s);
        // Keep the heading unwrapped: `unicycle` wraps it, the accumulated turn does not.
        self.delta = Vector3::new(next.x_m, next.y_m, self.delta[2] + w_rad_per_s * dt_s);
        self.steps += 1;
    }

    /// The pose reached from `from` by this motion (heading wrapped).
    pub fn apply(&self, from: &Vector3<f64>) -> Vector3<f64> {
        let (s, c) = from[2].sin_cos();
        Vector3::new(
            from[0] + c * self.delta[0] - s * self.delta[1],
            from[1] + s * self.delta[0] + c * self.delta[1],
            wrap_angle(from[2] + self.delta[2]),
        )
    }

    /// The unwhitened residual between the poses `a` and `b` and its Jacobians with respect
    /// to `a` and `b`.
    pub fn residual(
        &self,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>, Matrix3<f64>) {
        let (s, c) = a[2].sin_cos();
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let e = Vector3::new(
            c * dx + s * dy - self.delta[0],
            -s * dx + c * dy - self.delta[1],
            wrap_angle(b[2] - a[2] - self.delta[2]),
        );
        let j_a = Matrix3::new(
            -c,
            -s,
            -s * dx + c * dy,
            s,
            -c,
            -c * dx - s * dy,
            0.0,
            0.0,
            -1.0,
        );
        let j_b = Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
        (e, j_a, j_b)
    }

    /// The covariance of the pose reached by this motion from a pose of covariance `p`
    /// (first order, at the start `from`), and the Jacobian of that pose with respect to the
    /// start: `(J·P·Jᵀ + G·Q·Gᵀ, J)` with `G = blkdiag(R(φ), 1)`.
    pub fn propagate(&self, from: &Vector3<f64>, p: &Matrix3<f64>) -> (Matrix3<f64>, Matrix3<f64>) {
        let (s, c) = from[2].sin_cos();
        let (dx, dy) = (self.delta[0], self.delta[1]);
        let j = Matrix3::new(
            1.0,
            0.0,
            -s * dx - c * dy,
            0.0,
            1.0,
            c * dx - s * dy,
            0.0,
            0.0,
            1.0,
        );
        let g = Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
        let out = j * p * j.transpose() + g * self.covariance * g.transpose();
        (0.5 * (out + out.transpose()), j)
    }
}

/// The whitening `W` of a covariance `C` (floored by [`COVARIANCE_FLOOR`]): `W = L⁻¹` for the
/// Cholesky factor `C = L·Lᵀ`, so that `WᵀW = C⁻¹`. `None` if `C` is not a covariance.
pub fn whitening(c: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let floored = 0.5 * (c + c.transpose()) + Matrix3::identity() * COVARIANCE_FLOOR;
    let l = floored.cholesky()?.l();
    l.try_inverse()
}

/// A range–bearing residual and its Jacobians with respect to the pose and the landmark.
pub type RangeBearing = (Vector2<f64>, Matrix2x3<f64>, Matrix2<f64>);

/// The unwhitened residual of a range–bearing measurement `z` of `landmark` from `pose`, and
/// its Jacobians with respect to the pose and the landmark.
pub fn range_bearing(
    pose: &Vector3<f64>,
    landmark: &Point2<f64>,
    z: &Vector2<f64>,
) -> RangeBearing {
    let at = Pose2 {
        x_m: pose[0],
        y_m: pose[1],
        heading_rad: pose[2],
    };
    let zhat = observation(&at, landmark);
    let e = Vector2::new(zhat[0] - z[0], wrap_angle(zhat[1] - z[1]));
    let (h_p, h_l) = observation_jacobians(&at, landmark);
    (e, h_p, h_l)
}

/// The unwhitened residual of the prior `mean` on a pose, and its Jacobian (the identity).
pub fn prior(pose: &Vector3<f64>, mean: &Vector3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
    let e = Vector3::new(
        pose[0] - mean[0],
        pose[1] - mean[1],
        wrap_angle(pose[2] - mean[2]),
    );
    (e, Matrix3::identity())
}
