//! Analytic Jacobians of the motion, observation and inverse-observation models against
//! central differences (step 1e-6, tolerance 1e-6·max(1, ‖J‖)), over generated poses and
//! landmarks.

use nalgebra::{DMatrix, Point2, Vector2, Vector3};
use proptest::prelude::*;
use tomslam::geometry::{Pose2, wrap_angle};
use tomslam::world::{
    inverse_observation, inverse_observation_jacobians, motion_jacobians, observation,
    observation_jacobians, unicycle,
};

const H: f64 = 1e-6;

/// Central difference of `f: Rⁿ → Rᵐ` at `x`; components listed in `angles` are wrapped.
fn central_diff(f: impl Fn(&[f64]) -> Vec<f64>, x: &[f64], angles: &[usize]) -> DMatrix<f64> {
    let m = f(x).len();
    let mut j = DMatrix::zeros(m, x.len());
    for c in 0..x.len() {
        let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
        xp[c] += H;
        xm[c] -= H;
        let (fp, fm) = (f(&xp), f(&xm));
        for r in 0..m {
            let mut d = fp[r] - fm[r];
            if angles.contains(&r) {
                d = wrap_angle(d);
            }
            j[(r, c)] = d / (2.0 * H);
        }
    }
    j
}

fn assert_close(name: &str, analytic: DMatrix<f64>, numeric: DMatrix<f64>) {
    let tol = 1e-6 * analytic.norm().max(1.0);
    let err = (&analytic - &numeric).abs().max();
    assert!(
        err <= tol,
        "{name}: max error {err:e} > {tol:e}\nanalytic {analytic}numeric {numeric}"
    );
}

fn dyn_of<const R: usize, const C: usize>(m: nalgebra::SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, m.as_slice())
}

fn pose_strategy() -> impl Strategy<Value = Pose2> {
    (-30.0..30.0f64, -30.0..30.0f64, -3.2..3.2f64).prop_map(|(x, y, h)| Pose2::new(x, y, h))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn motion(pose in pose_strategy(), v in -0.5..0.5f64, w in -0.5..0.5f64, dt in 0.01..1.0f64) {
        let (f_x, f_u) = motion_jacobians(&pose, v, w, dt);
        let fx = |s: &[f64]| {
            let p = unicycle(&Pose2 { x_m: s[0], y_m: s[1], heading_rad: s[2] }, v, w, dt);
            p.to_vector().as_slice().to_vec()
        };
        assert_close("F_x", dyn_of(f_x), central_diff(fx, pose.to_vector().as_slice(), &[2]));
        let fu = |u: &[f64]| unicycle(&pose, u[0], u[1], dt).to_vector().as_slice().to_vec();
        assert_close("F_u", dyn_of(f_u), central_diff(fu, &[v, w], &[2]));
    }

    #[test]
    fn observation_model(pose in pose_strategy(), lx in -30.0..30.0f64, ly in -30.0..30.0f64) {
        let lm = Point2::new(lx, ly);
        prop_assume!((lm - pose.position()).norm() > 0.1);
        let (h_p, h_l) = observation_jacobians(&pose, &lm);
        let hp = |s: &[f64]| {
            let p = Pose2 { x_m: s[0], y_m: s[1], heading_rad: s[2] };
            observation(&p, &lm).as_slice().to_vec()
        };
        assert_close("H_pose", dyn_of(h_p), central_diff(hp, pose.to_vector().as_slice(), &[1]));
        let hl = |s: &[f64]| observation(&pose, &Point2::new(s[0], s[1])).as_slice().to_vec();
        assert_close("H_landmark", dyn_of(h_l), central_diff(hl, &[lx, ly], &[1]));
    }

    #[test]
    fn inverse_observation_model(pose in pose_strategy(), r in 0.05..25.0f64, b in -3.2..3.2f64) {
        let z = Vector2::new(r, b);
        let (g_v, g_z) = inverse_observation_jacobians(&pose, &z);
        let gv = |s: &[f64]| {
            let p = Pose2 { x_m: s[0], y_m: s[1], heading_rad: s[2] };
            inverse_observation(&p, &z).coords.as_slice().to_vec()
        };
        assert_close("G_v", dyn_of(g_v), central_diff(gv, pose.to_vector().as_slice(), &[]));
        let gz = |s: &[f64]| inverse_observation(&pose, &Vector2::new(s[0], s[1])).coords.as_slice().to_vec();
        assert_close("G_z", dyn_of(g_z), central_diff(gz, &[r, b], &[]));
    }

    #[test]
    fn inverse_observation_inverts_observation(pose in pose_strategy(), r in 0.05..25.0f64, b in -3.1..3.1f64) {
        let lm = inverse_observation(&pose, &Vector2::new(r, b));
        let z = observation(&pose, &lm);
        prop_assert!((z[0] - r).abs() < 1e-9 && wrap_angle(z[1] - b).abs() < 1e-9);
    }
}

#[test]
fn pose_vector_round_trip() {
    let p = Pose2::new(1.0, 2.0, 3.0);
    assert_eq!(Pose2::from_vector(&Vector3::new(1.0, 2.0, 3.0)), p);
}
