//! The first-estimates Jacobian EKF (`ekf` module docs): its motion Jacobians telescope and its
//! linearised observability matrix keeps the three unobservable directions of planar SLAM
//! (the standard Jacobians do not: power check); both variants of `EkfSlam` equal a dense
//! textbook implementation step by step; cloning keeps the variant.

use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Point2, Vector2};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tomslam::ekf::{EkfSlam, Jacobians, first_estimates_motion_jacobian};
use tomslam::geometry::{Pose2, wrap_angle};
use tomslam::world::{
    Association, MotionNoise, Observation, SensorParams, inverse_observation,
    inverse_observation_jacobians, motion_jacobians, observation, observation_jacobians, unicycle,
};

const DT_S: f64 = 0.1;

/// `[[I₂, J·p], [0, 1]]`: how a global translation and a rotation about the origin move a pose
/// at `p` (the robot rows of the unobservable directions `N`).
fn robot_null(p: &Point2<f64>) -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, -p.y, 0.0, 1.0, p.x, 0.0, 0.0, 1.0)
}

/// `[I₂, J·l]`: the landmark rows of `N`.
fn landmark_null(l: &Point2<f64>) -> nalgebra::Matrix2x3<f64> {
    nalgebra::Matrix2x3::new(1.0, 0.0, -l.y, 0.0, 1.0, l.x)
}

/// A drive with noisy "updates": at every step the updated pose differs from the propagated
/// one by a random correction, as after a scan. Returns the propagated poses `x̂_{k|k−1}`
/// (`k = 0` is the initial pose), the updated poses `x̂_{k|k}` and the commands.
fn drive(seed: u64, steps: usize) -> (Vec<Pose2>, Vec<Pose2>, Vec<(f64, f64)>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut propagated = vec![Pose2::new(1.0, -0.5, 0.3)];
    let mut updated = Vec::new();
    let mut commands = Vec::new();
    for _ in 0..steps {
        let prop = propagated[propagated.len() - 1];
        let upd = Pose2::new(
            prop.x_m + 0.05 * (rng.random::<f64>() - 0.5),
            prop.y_m + 0.05 * (rng.random::<f64>() - 0.5),
            prop.heading_rad + 0.02 * (rng.random::<f64>() - 0.5),
        );
        let u = (0.15, 0.2 * (rng.random::<f64>() - 0.5));
        propagated.push(unicycle(&upd, u.0, u.1, DT_S));
        updated.push(upd);
        commands.push(u);
    }
    (propagated, updated, commands)
}

/// Largest entry of `H_k·[Φ(k, 0)·N_r; N_l]` over the steps: zero when the linearised system
/// keeps the unobservable directions of the landmark `l0` (its first estimate) seen from every
/// step. `current_landmark` gives the landmark estimate the observation Jacobian uses at `k`.
fn null_space_residual(
    jacobians: Jacobians,
    seed: u64,
    current_landmark: impl Fn(usize) -> Point2<f64>,
) -> f64 {
    let (propagated, updated, commands) = drive(seed, 40);
    let l0 = current_landmark(0);
    let mut phi = Matrix3::identity();
    let mut worst = 0.0f64;
    for k in 0..updated.len() {
        let (h_pose, lm) = match jacobians {
            Jacobians::Standard | Jacobians::Ideal => (updated[k], current_landmark(k)),
            Jacobians::FirstEstimates => (propagated[k], l0),
        };
        let (h_p, h_l) = observation_jacobians(&h_pose, &lm);
        let block = h_p * phi * robot_null(&propagated[0].position()) + h_l * landmark_null(&l0);
        worst = worst.max(block.abs().max());
        let (v, w) = commands[k];
        let step = match jacobians {
            Jacobians::Standard | Jacobians::Ideal => motion_jacobians(&updated[k], v, w, DT_S).0,
            Jacobians::FirstEstimates => {
                first_estimates_motion_jacobian(&propagated[k], &propagated[k + 1])
            }
        };
        phi = step * phi;
    }
    worst
}

#[test]
fn first_estimates_jacobians_telescope() {
    let (propagated, _, _) = drive(3, 40);
    let mut phi = Matrix3::identity();
    for k in 0..propagated.len() - 1 {
        phi = first_estimates_motion_jacobian(&propagated[k], &propagated[k + 1]) * phi;
        let d = propagated[k + 1].position() - propagated[0].position();
        let expected = Matrix3::new(1.0, 0.0, -d.y, 0.0, 1.0, d.x, 0.0, 0.0, 1.0);
        assert!(
            (phi - expected).abs().max() < 1e-12,
            "step {k}: {phi} vs {expected}"
        );
    }
}

#[test]
fn first_estimates_keep_the_unobservable_directions_and_standard_ones_do_not() {
    // A landmark whose estimate moves a little at every step, as it does when it is updated.
    let moving = |k: usize| Point2::new(4.0 + 0.003 * k as f64, 2.0 - 0.002 * k as f64);
    for seed in 0..5 {
        let fej = null_space_residual(Jacobians::FirstEstimates, seed, moving);
        assert!(fej < 1e-12, "seed {seed}: FEJ residual {fej:e}");
        let std = null_space_residual(Jacobians::Standard, seed, moving);
        assert!(
            std > 1e-3,
            "seed {seed}: standard residual {std:e} — the check has no power"
        );
    }
}

/// A dense textbook EKF-SLAM with either kind of Jacobian: full `Φ`, `H`, `K`, Joseph form.
struct Reference {
    x: DVector<f64>,
    p: DMatrix<f64>,
    jacobians: Jacobians,
    propagated: Pose2,
    first: Vec<Point2<f64>>,
}

impl Reference {
    fn pose(&self) -> Pose2 {
        Pose2::new(self.x[0], self.x[1], self.x[2])
    }

    fn predict(&mut self, v: f64, w: f64, noise: &MotionNoise) {
        let n = self.x.len();
        let pose = self.pose();
        let (f_x, f_u) = motion_jacobians(&pose, v, w, DT_S);
        let new = unicycle(&pose, v, w, DT_S);
        let f = match self.jacobians {
            Jacobians::Standard | Jacobians::Ideal => f_x,
            Jacobians::FirstEstimates => first_estimates_motion_jacobian(&self.propagated, &new),
        };
        let mut phi = DMatrix::identity(n, n);
        phi.view_mut((0, 0), (3, 3)).copy_from(&f);
        let mut g = DMatrix::zeros(n, 2);
        g.view_mut((0, 0), (3, 2)).copy_from(&f_u);
        let (sv, sw) = noise.sigmas(v, w);
        let sigma = DMatrix::from_diagonal(&DVector::from_vec(vec![sv * sv, sw * sw]));
        self.p = &phi * &self.p * phi.transpose() + &g * sigma * g.transpose();
        self.x.rows_mut(0, 3).copy_from(&new.to_vector());
        self.propagated = new;
    }

    fn augment(&mut self, z: &Vector2<f64>, r: &Matrix2<f64>) {
        let n = self.x.len();
        let pose = self.pose();
        let lm = inverse_observation(&pose, z);
        let (g_v, g_z) = inverse_observation_jacobians(&pose, z);
        let mut a = DMatrix::zeros(n + 2, n + 2);
        a.view_mut((0, 0), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (2, 3)).copy_from(&g_v);
        a.view_mut((n, n), (2, 2)).copy_from(&g_z);
        let mut big = DMatrix::zeros(n + 2, n + 2);
        big.view_mut((0, 0), (n, n)).copy_from(&self.p);
        big.view_mut((n, n), (2, 2)).copy_from(r);
        self.p = &a * big * a.transpose();
        self.x = self.x.clone().insert_rows(n, 2, 0.0);
        self.x[n] = lm.x;
        self.x[n + 1] = lm.y;
        self.first.push(lm);
    }

    fn update(&mut self, j: usize, z: &Vector2<f64>, r: &Matrix2<f64>) {
        let n = self.x.len();
        let l = 3 + 2 * j;
        let pose = self.pose();
        let lm = Point2::new(self.x[l], self.x[l + 1]);
        let zhat = observation(&pose, &lm);
        let nu = DVector::from_vec(vec![z[0] - zhat[0], wrap_angle(z[1] - zhat[1])]);
        let (h_p, h_l) = match self.jacobians {
            Jacobians::Standard | Jacobians::Ideal => observation_jacobians(&pose, &lm),
            Jacobians::FirstEstimates => observation_jacobians(&self.propagated, &self.first[j]),
        };
        let mut h = DMatrix::zeros(2, n);
        h.view_mut((0, 0), (2, 3)).copy_from(&h_p);
        h.view_mut((0, l), (2, 2)).copy_from(&h_l);
        let r = DMatrix::from_column_slice(2, 2, r.as_slice());
        let s = &h * &self.p * h.transpose() + &r;
        let k = &self.p * h.transpose() * s.try_inverse().unwrap();
        self.x += &k * nu;
        self.x[2] = wrap_angle(self.x[2]);
        let i_kh = DMatrix::identity(n, n) - &k * &h;
        self.p = &i_kh * &self.p * i_kh.transpose() + &k * r * k.transpose();
    }
}

/// Observations of beacons `ids` at fixed world points, measured from `pose` with a small
/// deterministic error.
fn scan_of(pose: &Pose2, ids: &[usize], tick: usize) -> Vec<Observation> {
    ids.iter()
        .map(|&b| {
            let world = Point2::new(2.0 + 1.5 * b as f64, if b % 2 == 0 { 1.2 } else { -1.3 });
            let z = observation(pose, &world);
            let wiggle = ((tick * 7 + b * 3) % 5) as f64 - 2.0;
            Observation {
                beacon: b,
                range_m: z[0] + 0.01 * wiggle,
                bearing_rad: wrap_angle(z[1] + 0.002 * wiggle),
            }
        })
        .collect()
}

/// Runs the filter and the reference side by side and returns the largest relative
/// difference in state and covariance.
fn compare_with_reference(jacobians: Jacobians) -> f64 {
    let p0 = Matrix3::from_diagonal(&nalgebra::Vector3::new(1e-4, 2e-4, 1e-5));
    let start = Pose2::new(0.0, 0.0, 0.05);
    let mut ekf = EkfSlam::with_jacobians(start, p0, jacobians);
    let mut reference = Reference {
        x: DVector::from_column_slice(start.to_vector().as_slice()),
        p: DMatrix::from_column_slice(3, 3, p0.as_slice()),
        jacobians,
        propagated: start,
        first: Vec::new(),
    };
    let sensor = SensorParams::default();
    let r = Matrix2::new(
        sensor.sigma_range_m.powi(2),
        0.0,
        0.0,
        sensor.sigma_bearing_rad.powi(2),
    );
    let noise = MotionNoise::default();
    let mut mapped: Vec<usize> = Vec::new();
    let mut worst = 0.0f64;
    for tick in 0..60 {
        let w = 0.1 * ((tick as f64) * 0.3).sin();
        ekf.predict(0.15, w, DT_S, &noise);
        reference.predict(0.15, w, &noise);
        if tick % 3 != 2 {
            continue;
        }
        let ids: Vec<usize> = (0..4).filter(|b| (tick / 3 + b) % 3 != 0).collect();
        let obs = scan_of(&ekf.pose(), &ids, tick);
        ekf.update(&obs, &sensor, Association::KnownIdentity)
            .unwrap();
        for o in &obs {
            let z = Vector2::new(o.range_m, o.bearing_rad);
            match mapped.iter().position(|&b| b == o.beacon) {
                Some(j) => reference.update(j, &z, &r),
                None => {
                    reference.augment(&z, &r);
                    mapped.push(o.beacon);
                }
            }
        }
        let dx = (ekf.state() - &reference.x).abs().max() / reference.x.abs().max();
        let dp = (ekf.covariance() - &reference.p).abs().max() / reference.p.abs().max();
        worst = worst.max(dx).max(dp);
    }
    assert_eq!(ekf.landmark_count(), 4);
    worst
}

#[test]
fn both_variants_equal_a_dense_textbook_filter() {
    for jacobians in Jacobians::ALL {
        let err = compare_with_reference(jacobians);
        assert!(err < 1e-10, "{jacobians}: relative difference {err:e}");
    }
}

#[test]
fn the_variants_differ_only_after_an_update_and_cloning_keeps_the_variant() {
    let p0 = Matrix3::identity() * 1e-4;
    let start = Pose2::new(0.0, 0.0, 0.0);
    let mut std = EkfSlam::new(start, p0);
    let mut fej = EkfSlam::with_jacobians(start, p0, Jacobians::FirstEstimates);
    let noise = MotionNoise::default();
    for _ in 0..10 {
        std.predict(0.15, 0.05, DT_S, &noise);
        fej.predict(0.15, 0.05, DT_S, &noise);
    }
    let same = (std.covariance() - fej.covariance()).abs().max();
    assert!(
        same < 1e-15,
        "without updates the variants differ by {same:e}"
    );
    let sensor = SensorParams::default();
    for tick in 0..3 {
        let obs = scan_of(&std.pose(), &[0, 1], tick);
        for ekf in [&mut std, &mut fej] {
            ekf.update(&obs, &sensor, Association::KnownIdentity)
                .unwrap();
            ekf.predict(0.15, 0.05, DT_S, &noise);
        }
    }
    let differ = (std.covariance() - fej.covariance()).abs().max();
    assert!(differ > 1e-12, "after updates the variants still agree");
    let clone = fej.clone();
    assert_eq!(clone.jacobians(), Jacobians::FirstEstimates);
    assert_eq!(std.jacobians(), Jacobians::Standard);
}

/// On `paper`, the standard EKF's covariance along a turn-back script shrinks as the truth's
/// noise grows, although the filter's noise model stays the same: it linearises at noisy
/// estimates and gains information the data do not hold (the known inconsistency of EKF-SLAM).
/// The first-estimates filter barely moves. Measured: the mean largest p of seeds 1–3 is 0.87
/// of the noise-free run's with the standard Jacobians and 0.995 with first estimates.
#[test]
fn the_standard_filter_gains_from_noisy_linearisation_and_first_estimates_do_not() {
    use tomslam::control::Script;
    use tomslam::mission::{RunOptions, run_mission};
    use tomslam::scenario::Scenario;
    let ratio = |jacobians: Jacobians| {
        let mut s = Scenario::paper();
        s.filter.jacobians = jacobians;
        let max_p = |seed: u64, truth_noise_scale: f64| {
            let mut c =
                Script::parse("fwd15*8,rotate,back15*3,rotate,fwd15*5", &s.actions).unwrap();
            let options = RunOptions {
                seed,
                truth_noise_scale,
                ..RunOptions::default()
            };
            run_mission(&s, &mut c, &options).unwrap().summary.max_p
        };
        let noise_free = max_p(1, 0.0);
        (1..=3).map(|seed| max_p(seed, 1.0)).sum::<f64>() / 3.0 / noise_free
    };
    let (standard, first) = (ratio(Jacobians::Standard), ratio(Jacobians::FirstEstimates));
    assert!(standard < 0.93, "standard: {standard}");
    assert!(first > 0.97, "first estimates: {first}");
}
