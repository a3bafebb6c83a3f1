//! The smoother back end: its factors' Jacobians against finite differences, its estimate and
//! marginal covariance against a dense batch Gauss–Newton solve, one scan against the EKF's
//! Kalman update, and determinism.

use nalgebra::{DMatrix, DVector, Matrix3, Point2, Vector2, Vector3};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tomslam::ekf::EkfSlam;
use tomslam::geometry::{Pose2, wrap_angle};
use tomslam::sim::{TrueRobot, scan};
use tomslam::smoother::factors::{Odometry, prior, range_bearing};
use tomslam::smoother::{Smoother, SmootherConfig};
use tomslam::world::{Association, MotionNoise, Observation, SensorParams, World, observation};

const DT_S: f64 = 0.1;

/// Central differences of `f` at `x` (columns: the partial derivatives).
fn numeric<const R: usize>(
    f: impl Fn(&DVector<f64>) -> nalgebra::SVector<f64, R>,
    x: &DVector<f64>,
) -> DMatrix<f64> {
    let h = 1e-6;
    DMatrix::from_fn(R, x.len(), |r, c| {
        let mut a = x.clone();
        let mut b = x.clone();
        a[c] += h;
        b[c] -= h;
        (f(&a)[r] - f(&b)[r]) / (2.0 * h)
    })
}

fn odometry_of(steps: &[(f64, f64)]) -> Odometry {
    let mut o = Odometry::default();
    for &(v, w) in steps {
        o.step(v, w, DT_S, &MotionNoise::default());
    }
    o
}

proptest! {
    #[test]
    fn odometry_jacobians_match_finite_differences(
        xa in -5.0..5.0f64, ya in -5.0..5.0f64, pa in -3.0..3.0f64,
        xb in -5.0..5.0f64, yb in -5.0..5.0f64, pb in -3.0..3.0f64,
        v in -0.3..0.3f64, w in -0.5..0.5f64,
    ) {
        let o = odometry_of(&[(v, w), (v, -w), (v, w)]);
        let x = DVector::from_vec(vec![xa, ya, pa, xb, yb, pb]);
        let f = |x: &DVector<f64>| {
            o.residual(&Vector3::new(x[0], x[1], x[2]), &Vector3::new(x[3], x[4], x[5])).0
        };
        let num = numeric(f, &x);
        let (_, ja, jb) = o.residual(&Vector3::new(xa, ya, pa), &Vector3::new(xb, yb, pb));
        for r in 0..3 {
            for c in 0..3 {
                prop_assert!((num[(r, c)] - ja[(r, c)]).abs() < 1e-6);
                prop_assert!((num[(r, c + 3)] - jb[(r, c)]).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn range_bearing_jacobians_match_finite_differences(
        x in -5.0..5.0f64, y in -5.0..5.0f64, p in -3.0..3.0f64,
        lx in -5.0..5.0f64, ly in -5.0..5.0f64,
    ) {
        prop_assume!((lx - x).hypot(ly - y) > 0.5);
        // The measurement the point predicts: the residual is zero there, far from the bearing's
        // wrap at ±π, across which a finite difference is meaningless (the Jacobians do not
        // depend on z).
        let z = observation(&Pose2::new(x, y, p), &Point2::new(lx, ly));
        let xs = DVector::from_vec(vec![x, y, p, lx, ly]);
        let f = |s: &DVector<f64>| {
            range_bearing(&Vector3::new(s[0], s[1], s[2]), &Point2::new(s[3], s[4]), &z).0
        };
        let num = numeric(f, &xs);
        let (_, hp, hl) = range_bearing(&Vector3::new(x, y, p), &Point2::new(lx, ly), &z);
        for r in 0..2 {
            for c in 0..3 {
                prop_assert!((num[(r, c)] - hp[(r, c)]).abs() < 1e-5);
            }
            for c in 0..2 {
                prop_assert!((num[(r, c + 3)] - hl[(r, c)]).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn prior_jacobian_matches_finite_differences(
        x in -5.0..5.0f64, y in -5.0..5.0f64, p in -3.0..3.0f64,
    ) {
        let mean = Vector3::new(0.5, -0.2, 3.0);
        let xs = DVector::from_vec(vec![x, y, p]);
        let num = numeric(|s: &DVector<f64>| prior(&Vector3::new(s[0], s[1], s[2]), &mean).0, &xs);
        let (_, j) = prior(&Vector3::new(x, y, p), &mean);
        prop_assert!((num - DMatrix::from_column_slice(3, 3, j.as_slice())).amax() < 1e-6);
    }
}

#[test]
fn odometry_composes_the_ekf_prediction() {
    // From a known pose, the EKF's predicted mean and covariance after the steps are the
    // odometry's applied to that pose.
    let steps = [(0.15, 0.1), (0.15, -0.2), (0.05, 0.3), (0.0, 0.4)];
    let start = Pose2::new(1.0, -2.0, 2.5);
    let mut ekf = EkfSlam::new(start, Matrix3::zeros());
    for &(v, w) in &steps {
        ekf.predict(v, w, DT_S, &MotionNoise::default());
    }
    let o = odometry_of(&steps);
    let (cov, _) = o.propagate(&start.to_vector(), &Matrix3::zeros());
    let mean = o.apply(&start.to_vector());
    assert!((ekf.pose().to_vector() - mean).amax() < 1e-12);
    assert!((ekf.pose_covariance() - cov).amax() < 1e-12);
}

/// The commands `(v, ω)` since the previous scan and the scan's observations.
type Scan = (Vec<(f64, f64)>, Vec<Observation>);

/// A recorded run: per scan, the commands since the previous scan and the observations.
struct Recorded {
    start: Pose2,
    scans: Vec<Scan>,
}

/// Drives down the corridor and back (with a turn), scanning every three steps.
fn record(seed: u64, scans: usize) -> Recorded {
    let world = World::corridor();
    let sensor = SensorParams::default();
    let noise = MotionNoise::default();
    let start = Pose2::new(0.0, 0.0, 0.0);
    let mut truth = TrueRobot { pose: start };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    for k in 0..scans {
        let w = if (scans / 2..scans / 2 + 10).contains(&k) {
            std::f64::consts::PI / 3.0
        } else {
            -0.2 * truth.pose.y_m
        };
        let v = if (scans / 2..scans / 2 + 10).contains(&k) {
            0.0
        } else {
            0.15
        };
        let cmds = vec![(v, w); 3];
        for &(v, w) in &cmds {
            truth.step(v, w, DT_S, &noise, &mut rng);
        }
        let obs = scan(&world, &truth.pose, &sensor, &mut rng);
        out.push((cmds, obs));
    }
    Recorded { start, scans: out }
}

fn run_smoother(rec: &Recorded, config: SmootherConfig) -> Smoother {
    let mut s = Smoother::with_config(rec.start, p0(), config).unwrap();
    for (cmds, obs) in &rec.scans {
        for &(v, w) in cmds {
            s.predict(v, w, DT_S, &MotionNoise::default());
        }
        s.update(obs, &SensorParams::default(), Association::KnownIdentity)
            .unwrap();
    }
    s
}

fn p0() -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(1e-4, 1e-4, 1e-5))
}

/// The dense batch problem of a recorded run, written independently of the smoother: poses
/// at every scan with observations, landmarks in order of first observation, residuals of the
/// odometry (in the frame of the earlier pose, the covariance from the EKF's own prediction),
/// the observations and the prior; Jacobians by finite differences; Gauss–Newton on the
/// normal equations with a dense inverse.
struct Batch {
    /// Per keyframe: the odometry from the previous one (mean in its frame, covariance).
    odometry: Vec<(Vector3<f64>, Matrix3<f64>)>,
    /// (keyframe, landmark, z)
    obs: Vec<(usize, usize, Vector2<f64>)>,
    landmarks: usize,
    x: DVector<f64>,
}

fn batch(rec: &Recorded) -> Batch {
    let mut odometry = Vec::new();
    let mut obs = Vec::new();
    let mut labels: Vec<usize> = Vec::new();
    let mut poses = vec![rec.start.to_vector()];
    let mut lms: Vec<Point2<f64>> = Vec::new();
    let mut local = EkfSlam::new(Pose2::new(0.0, 0.0, 0.0), Matrix3::zeros());
    let mut pending = 0;
    for (cmds, scan) in &rec.scans {
        for &(v, w) in cmds {
            local.predict(v, w, DT_S, &MotionNoise::default());
            pending += 1;
        }
        if scan.is_empty() {
            continue;
        }
        if pending > 0 {
            let d = local.pose();
            // The unwrapped turn: sum of ω·dt.
            let last = poses[poses.len() - 1];
            let mean = Vector3::new(d.x_m, d.y_m, d.heading_rad);
            let (s, c) = last[2].sin_cos();
            poses.push(Vector3::new(
                last[0] + c * d.x_m - s * d.y_m,
                last[1] + s * d.x_m + c * d.y_m,
                wrap_angle(last[2] + d.heading_rad),
            ));
            odometry.push((mean, local.pose_covariance()));
            local = EkfSlam::new(Pose2::new(0.0, 0.0, 0.0), Matrix3::zeros());
            pending = 0;
        }
        let k = poses.len() - 1;
        let mut seen = Vec::new();
        for o in scan {
            if seen.contains(&o.beacon) {
                continue;
            }
            seen.push(o.beacon);
            let z = Vector2::new(o.range_m, o.bearing_rad);
            let j = match labels.iter().position(|&b| b == o.beacon) {
                Some(j) => j,
                None => {
                    let p = Pose2::from_vector(&poses[k]);
                    labels.push(o.beacon);
                    lms.push(tomslam::world::inverse_observation(&p, &z));
                    labels.len() - 1
                }
            };
            obs.push((k, j, z));
        }
    }
    let mut x = DVector::zeros(3 * poses.len() + 2 * lms.len());
    for (k, p) in poses.iter().enumerate() {
        x.fixed_rows_mut::<3>(3 * k).copy_from(p);
    }
    let base = 3 * poses.len();
    for (j, l) in lms.iter().enumerate() {
        x[base + 2 * j] = l.x;
        x[base + 2 * j + 1] = l.y;
    }
    Batch {
        odometry,
        obs,
        landmarks: lms.len(),
        x,
    }
}

impl Batch {
    fn poses(&self) -> usize {
        self.odometry.len() + 1
    }

    /// The whitened residual vector at `x`.
    fn residual(&self, x: &DVector<f64>, start: &Pose2) -> DVector<f64> {
        let floor = 1e-10;
        let whiten = |c: &Matrix3<f64>| {
            (c + Matrix3::identity() * floor)
                .cholesky()
                .unwrap()
                .l()
                .try_inverse()
                .unwrap()
        };
        let sensor = SensorParams::default();
        let mut r = Vec::new();
        let p = |k: usize| Vector3::new(x[3 * k], x[3 * k + 1], x[3 * k + 2]);
        let base = 3 * self.poses();
        let e0 = p(0) - start.to_vector();
        let e0 = Vector3::new(e0[0], e0[1], wrap_angle(e0[2]));
        r.extend((whiten(&p0()) * e0).iter());
        for (k, (mean, cov)) in self.odometry.iter().enumerate() {
            let (a, b) = (p(k), p(k + 1));
            let (s, c) = a[2].sin_cos();
            let d = b.xy() - a.xy();
            let e = Vector3::new(
                c * d.x + s * d.y - mean[0],
                -s * d.x + c * d.y - mean[1],
                wrap_angle(b[2] - a[2] - mean[2]),
            );
            r.extend((whiten(cov) * e).iter());
        }
        for &(k, j, z) in &self.obs {
            let l = Point2::new(x[base + 2 * j], x[base + 2 * j + 1]);
            let zh = observation(&Pose2::from_vector(&p(k)), &l);
            r.push((zh[0] - z[0]) / sensor.sigma_range_m);
            r.push(wrap_angle(zh[1] - z[1]) / sensor.sigma_bearing_rad);
        }
        DVector::from_vec(r)
    }

    /// Gauss–Newton to convergence; returns the estimate and the covariance `(JᵀJ)⁻¹`.
    fn solve(&mut self, start: &Pose2) -> DMatrix<f64> {
        let mut cov = DMatrix::zeros(0, 0);
        for _ in 0..20 {
            let x0 = self.x.clone();
            let r0 = self.residual(&x0, start);
            let h = 1e-7;
            let j = DMatrix::from_fn(r0.len(), x0.len(), |_, _| 0.0);
            let mut j = j;
            for c in 0..x0.len() {
                let mut a = x0.clone();
                a[c] += h;
                let mut b = x0.clone();
                b[c] -= h;
                let d = (self.residual(&a, start) - self.residual(&b, start)) / (2.0 * h);
                j.set_column(c, &d);
            }
            let info = j.transpose() * &j;
            cov = info.clone().try_inverse().unwrap();
            let step = -&cov * (j.transpose() * r0);
            self.x += &step;
            if step.amax() < 1e-10 {
                break;
            }
        }
        cov
    }
}

#[test]
fn smoother_equals_a_dense_batch_gauss_newton_solve() {
    let rec = record(7, 80);
    let config = SmootherConfig {
        position_threshold_m: 1e-9,
        heading_threshold_rad: 1e-9,
        ..SmootherConfig::default()
    };
    let mut s = run_smoother(&rec, config);
    s.relinearise_all().unwrap();
    let mut b = batch(&rec);
    let cov = b.solve(&rec.start);
    let poses = s.keyframe_poses().unwrap();
    assert_eq!(poses.len(), b.poses());
    assert_eq!(s.landmark_count(), b.landmarks);
    for (k, p) in poses.iter().enumerate() {
        let d = p.to_vector() - b.x.fixed_rows::<3>(3 * k);
        assert!(
            d.xy().norm() < 1e-6 && wrap_angle(d[2]).abs() < 1e-6,
            "keyframe {k}: {p:?}"
        );
    }
    let base = 3 * b.poses();
    let state = s.state();
    for j in 0..b.landmarks {
        let d = Vector2::new(
            state[3 + 2 * j] - b.x[base + 2 * j],
            state[4 + 2 * j] - b.x[base + 2 * j + 1],
        );
        assert!(d.norm() < 1e-6, "landmark {j}: {d}");
    }
    // The marginal covariance of the newest pose and of the landmarks.
    let tip = 3 * (b.poses() - 1);
    let pc = s.pose_covariance();
    for r in 0..3 {
        for c in 0..3 {
            let want = cov[(tip + r, tip + c)];
            assert!(
                (pc[(r, c)] - want).abs() <= 1e-6 * want.abs().max(1e-8),
                "P_rr[{r},{c}] = {} against {want}",
                pc[(r, c)]
            );
        }
    }
    let joint = s.covariance();
    for j in 0..b.landmarks {
        let want = cov[(base + 2 * j, tip)];
        let got = joint[(3 + 2 * j, 0)];
        assert!((got - want).abs() <= 1e-6 * want.abs().max(1e-8));
    }
}

#[test]
fn incremental_smoother_follows_the_batch_solve() {
    // With the default relinearisation rule the estimate stays close to the batch optimum
    // (the thresholds bound how far a linearisation point may lag its estimate).
    let rec = record(11, 120);
    let s = run_smoother(&rec, SmootherConfig::default());
    let mut b = batch(&rec);
    b.solve(&rec.start);
    let tip = 3 * (b.poses() - 1);
    let d = s.pose().to_vector() - b.x.fixed_rows::<3>(tip);
    assert!(d.xy().norm() < 2e-3, "{d}");
    assert!(wrap_angle(d[2]).abs() < 2e-3, "{d}");
}

#[test]
fn one_scan_equals_the_kalman_update() {
    // A landmark initialised at the first pose, one prediction, one observation of it: the
    // smoother's estimate and covariance are the EKF's (no relinearisation has happened: the
    // factors are linearised where the EKF linearises them).
    let start = Pose2::new(0.0, 0.0, 0.3);
    let sensor = SensorParams::default();
    let noise = MotionNoise::default();
    let mut ekf = EkfSlam::new(start, p0());
    let mut s = Smoother::new(start, p0()).unwrap();
    let first = [Observation {
        beacon: 4,
        range_m: 2.0,
        bearing_rad: 0.4,
    }];
    ekf.update(&first, &sensor, Association::KnownIdentity)
        .unwrap();
    s.update(&first, &sensor, Association::KnownIdentity)
        .unwrap();
    for _ in 0..3 {
        ekf.predict(0.15, 0.05, DT_S, &noise);
        s.predict(0.15, 0.05, DT_S, &noise);
    }
    // Equal but for the floor of 1e-10 on the prior's variances.
    let scale = ekf.pose_covariance().amax();
    assert!((ekf.pose_covariance() - s.pose_covariance()).amax() < 1e-5 * scale);
    let second = [Observation {
        beacon: 4,
        range_m: 1.97,
        bearing_rad: 0.38,
    }];
    ekf.update(&second, &sensor, Association::KnownIdentity)
        .unwrap();
    s.update(&second, &sensor, Association::KnownIdentity)
        .unwrap();
    assert!(
        (ekf.state() - s.state()).amax() < 1e-8,
        "{} against {}",
        ekf.state(),
        s.state()
    );
    let scale = ekf.covariance().amax();
    assert!((ekf.covariance() - s.covariance()).amax() < 1e-5 * scale);
}

#[test]
fn smoother_is_deterministic_and_hands_its_estimate_to_an_ekf() {
    let rec = record(3, 60);
    let a = run_smoother(&rec, SmootherConfig::default());
    let b = run_smoother(&rec, SmootherConfig::default());
    assert_eq!(a.state(), b.state());
    assert_eq!(a.covariance(), b.covariance());
    let ekf = a.to_ekf(tomslam::ekf::Jacobians::Standard).unwrap();
    assert_eq!(ekf.state(), &a.state());
    assert_eq!(ekf.landmark_count(), a.landmark_count());
    assert_eq!(ekf.pose_covariance(), a.pose_covariance());
}
