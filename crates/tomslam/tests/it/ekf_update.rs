//! Structural properties of the filter: prediction touches only the robot block, landmark
//! initialisation equals `A·blkdiag(P, R)·Aᵀ`, the update never lets the map block grow,
//! covariance health over a long run, typed errors, the ±π seam, nearest-neighbour
//! association, and equivariance under a rigid motion of the whole world.

use nalgebra::{DMatrix, Matrix2, Matrix3, Point2, Rotation2, Vector2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use tomslam::ekf::{EkfError, EkfSlam, MIN_RANGE_M};
use tomslam::geometry::{Pose2, Segment, wrap_angle};
use tomslam::sim::{TrueRobot, scan};
use tomslam::world::{
    Association, MotionNoise, Observation, SensorParams, World, inverse_observation_jacobians,
    motion_jacobians,
};

const DT_S: f64 = 0.1;

fn p0() -> Matrix3<f64> {
    Matrix3::from_diagonal(&nalgebra::Vector3::new(1e-4, 1e-4, 1e-5))
}

/// A small simulation in `world`: truth, filter and the random stream.
struct Sim {
    world: World,
    sensor: SensorParams,
    noise: MotionNoise,
    truth: TrueRobot,
    ekf: EkfSlam,
    rng: ChaCha8Rng,
    step: usize,
    association: Association,
}

impl Sim {
    fn new(world: World, start: Pose2, seed: u64) -> Self {
        Self {
            world,
            sensor: SensorParams::default(),
            noise: MotionNoise::default(),
            truth: TrueRobot { pose: start },
            ekf: EkfSlam::new(start, p0()),
            rng: ChaCha8Rng::seed_from_u64(seed),
            step: 0,
            association: Association::KnownIdentity,
        }
    }

    /// One step of `(v, ω)`; returns the scan's observations when a scan happened.
    fn step(&mut self, v: f64, w: f64) -> Option<Vec<Observation>> {
        self.truth.step(v, w, DT_S, &self.noise, &mut self.rng);
        self.ekf.predict(v, w, DT_S, &self.noise);
        self.step += 1;
        self.step
            .is_multiple_of(3)
            .then(|| scan(&self.world, &self.truth.pose, &self.sensor, &mut self.rng))
    }

    fn run(&mut self, v: f64, w: f64, duration_s: f64) {
        for _ in 0..(duration_s / DT_S).round() as usize {
            if let Some(obs) = self.step(v, w) {
                self.ekf
                    .update(&obs, &self.sensor, self.association)
                    .unwrap();
            }
        }
    }
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0, |a, &b| a.max(b.abs()))
}

#[test]
fn predict_touches_only_robot_rows_and_columns() {
    let mut sim = Sim::new(World::corridor(), Pose2::new(0.0, 0.0, 0.0), 1);
    sim.run(0.15, 0.01, 10.0);
    let before = sim.ekf.covariance().clone();
    let pose = sim.ekf.pose();
    let n = before.nrows();
    sim.ekf.predict(0.15, 0.02, DT_S, &MotionNoise::default());
    let after = sim.ekf.covariance();
    let (f, _) = motion_jacobians(&pose, 0.15, 0.02, DT_S);
    let p_rm = before.view((0, 3), (3, n - 3)).into_owned();
    let f_dyn = DMatrix::from_column_slice(3, 3, f.as_slice());
    assert_eq!(
        after.view((3, 3), (n - 3, n - 3)),
        before.view((3, 3), (n - 3, n - 3))
    );
    let expect = &f_dyn * &p_rm;
    assert!(
        max_abs(&(after.view((0, 3), (3, n - 3)) - &expect)) <= 1e-15 * max_abs(&expect).max(1.0)
    );
    assert_eq!(
        after.view((3, 0), (n - 3, 3)),
        after.view((0, 3), (3, n - 3)).transpose()
    );
}

#[test]
fn augmentation_equals_the_explicit_formula() {
    let mut sim = Sim::new(World::corridor(), Pose2::new(0.0, 0.0, 0.0), 2);
    sim.run(0.15, 0.0, 20.0);
    let p = sim.ekf.covariance().clone();
    let x = sim.ekf.state().clone();
    let n = p.nrows();
    let pose = sim.ekf.pose();
    let z = Vector2::new(7.5, -0.4);
    let sensor = SensorParams::default();
    let r = Matrix2::new(
        sensor.sigma_range_m.powi(2),
        0.0,
        0.0,
        sensor.sigma_bearing_rad.powi(2),
    );
    let obs = [Observation {
        beacon: 999,
        range_m: z[0],
        bearing_rad: z[1],
    }];
    let rep = sim
        .ekf
        .update(&obs, &sensor, Association::KnownIdentity)
        .unwrap();
    assert_eq!((rep.initialised, rep.mean_nis), (1, None));

    let (g_v, g_z) = inverse_observation_jacobians(&pose, &z);
    let mut a = DMatrix::<f64>::zeros(n + 2, n + 2);
    a.view_mut((0, 0), (n, n)).fill_with_identity();
    a.view_mut((n, 0), (2, 3)).copy_from(&g_v);
    a.view_mut((n, n), (2, 2)).copy_from(&g_z);
    let mut blk = DMatrix::<f64>::zeros(n + 2, n + 2);
    blk.view_mut((0, 0), (n, n)).copy_from(&p);
    blk.view_mut((n, n), (2, 2)).copy_from(&r);
    let explicit = &a * blk * a.transpose();
    let got = sim.ekf.covariance();
    let err = max_abs(&(got - &explicit));
    assert!(
        err <= 1e-12 * max_abs(&explicit).max(1.0),
        "augmentation error {err:e}"
    );
    assert_eq!(got.rows(0, n).columns(0, n), p);
    assert_eq!(sim.ekf.state().rows(0, n), x);
    let lm = sim.ekf.landmarks().pop().unwrap();
    assert_eq!(lm.beacon, Some(999));
    let theta = pose.heading_rad + z[1];
    assert!(
        (lm.position - Point2::new(pose.x_m + 7.5 * theta.cos(), pose.y_m + 7.5 * theta.sin()))
            .norm()
            < 1e-12
    );
}

#[test]
fn long_run_covariance_health_and_map_never_grows() {
    // 10^5 predict steps (10^4 s) back and forth along the corridor, steering on the estimate.
    let mut sim = Sim::new(World::corridor(), Pose2::new(0.0, 0.0, 0.0), 3);
    let (mut heading_ref, mut turning_s) = (0.0_f64, 0.0_f64);
    let mut scans = 0usize;
    let mut worst_growth = 0.0_f64;
    for _ in 0..100_000 {
        let est = sim.ekf.pose();
        let (v, w) = if turning_s > 0.0 {
            turning_s -= DT_S;
            (0.0, PI / 36.0)
        } else {
            if (heading_ref == 0.0 && est.x_m > 24.0) || (heading_ref != 0.0 && est.x_m < 2.0) {
                heading_ref = if heading_ref == 0.0 { PI } else { 0.0 };
                turning_s = 36.0;
            }
            let e = wrap_angle(est.heading_rad - heading_ref);
            (
                0.15,
                (-0.5 * e - 0.3 * est.y_m * heading_ref.cos()).clamp(-0.1, 0.1),
            )
        };
        let Some(obs) = sim.step(v, w) else { continue };
        scans += 1;
        let m_before = sim.ekf.landmark_count();
        let check_map = scans.is_multiple_of(20) && m_before > 0;
        let before = check_map.then(|| sim.ekf.covariance().clone());
        sim.ekf
            .update(&obs, &sim.sensor, Association::KnownIdentity)
            .unwrap();
        let p = sim.ekf.covariance();
        let norm = max_abs(p);
        let asym = max_abs(&(p - p.transpose()));
        assert!(asym <= 1e-12 * norm, "scan {scans}: asymmetry {asym:e}");
        assert!(
            p.diagonal().iter().all(|&d| d > 0.0),
            "scan {scans}: non-positive diagonal"
        );
        if let Some(before) = before {
            let k = 2 * m_before;
            let diff = before.view((3, 3), (k, k)) - p.view((3, 3), (k, k));
            let lmin = diff.symmetric_eigenvalues().min();
            let scale = max_abs(&before.view((3, 3), (k, k)).into_owned());
            worst_growth = worst_growth.min(lmin / scale);
            assert!(
                lmin >= -1e-12 * scale,
                "scan {scans}: map block grew, λmin {lmin:e}"
            );
        }
        if scans.is_multiple_of(100) {
            assert!(
                p.clone().cholesky().is_some(),
                "scan {scans}: Cholesky failed"
            );
        }
    }
    assert!(sim.ekf.covariance().clone().cholesky().is_some());
    // Driving between x = 2 and x = 24 m the robot maps every beacon except, with the fins,
    // possibly the last one behind the start (x = −2 m).
    assert!(
        sim.ekf.landmark_count() >= 20,
        "{}",
        sim.ekf.landmark_count()
    );
    eprintln!("{scans} scans; worst relative λmin of the map-block decrease {worst_growth:e}");
}

#[test]
fn too_small_and_non_finite_ranges_are_errors() {
    let mut ekf = EkfSlam::new(Pose2::new(0.0, 0.0, 0.0), p0());
    let sensor = SensorParams::default();
    let good = Observation {
        beacon: 0,
        range_m: 3.0,
        bearing_rad: 0.1,
    };
    let tiny = Observation {
        beacon: 1,
        range_m: 0.5 * MIN_RANGE_M,
        bearing_rad: 0.0,
    };
    let err = ekf
        .update(&[good, tiny], &sensor, Association::KnownIdentity)
        .unwrap_err();
    assert!(
        matches!(err, EkfError::RangeTooSmall { beacon: 1, .. }),
        "{err:?}"
    );
    assert_eq!(
        ekf.landmark_count(),
        0,
        "a rejected scan must leave the filter untouched"
    );
    let nan = Observation {
        beacon: 2,
        range_m: f64::NAN,
        bearing_rad: 0.0,
    };
    let err = ekf
        .update(&[nan], &sensor, Association::KnownIdentity)
        .unwrap_err();
    assert!(
        matches!(err, EkfError::NonFiniteMeasurement { beacon: 2, .. }),
        "{err:?}"
    );
    let zero = Observation {
        beacon: 3,
        range_m: 0.0,
        bearing_rad: 0.0,
    };
    assert!(
        ekf.update(
            &[zero],
            &sensor,
            Association::NearestNeighbour { gate_chi2: 9.21 }
        )
        .is_err()
    );

    // The robot estimate driven onto a mapped landmark: the predicted range is too small.
    ekf.update(&[good], &sensor, Association::KnownIdentity)
        .unwrap();
    let lm = ekf.landmarks()[0].position;
    ekf.predict(lm.coords.norm() / DT_S, 0.0, DT_S, &MotionNoise::default());
    ekf.predict(0.0, 0.1 / DT_S, DT_S, &MotionNoise::default());
    let err = ekf.update(&[good], &sensor, Association::KnownIdentity);
    assert!(ekf.pose().position().coords.iter().all(|c| c.is_finite()));
    // Moving along the heading reaches the landmark only if it is straight ahead; 0.1 rad off.
    if let Err(e) = err {
        assert!(
            matches!(e, EkfError::PredictedRangeTooSmall { .. }),
            "{e:?}"
        );
    }
    let mut ekf = EkfSlam::new(Pose2::new(0.0, 0.0, 0.0), p0());
    let ahead = Observation {
        beacon: 0,
        range_m: 2.0,
        bearing_rad: 0.0,
    };
    ekf.update(&[ahead], &sensor, Association::KnownIdentity)
        .unwrap();
    let lm = ekf.landmarks()[0].position;
    ekf.predict(lm.x / DT_S, 0.0, DT_S, &MotionNoise::default());
    let err = ekf
        .update(&[ahead], &sensor, Association::KnownIdentity)
        .unwrap_err();
    assert!(
        matches!(
            err,
            EkfError::PredictedRangeTooSmall {
                beacon: 0,
                landmark: 0,
                ..
            }
        ),
        "{err:?}"
    );
    assert!(err.to_string().contains("predicted range"));
}

#[test]
fn landmark_behind_across_the_seam_is_matched() {
    let sensor = SensorParams::default();
    let nn = Association::NearestNeighbour { gate_chi2: 9.21 };
    for (heading, nn) in [0.0, 0.7, -PI + 1e-3, PI - 1e-3]
        .into_iter()
        .flat_map(|h| [(h, nn), (h, Association::KnownIdentity)])
    {
        let mut ekf = EkfSlam::new(Pose2::new(1.0, -2.0, heading), p0());
        let first = Observation {
            beacon: 5,
            range_m: 5.0,
            bearing_rad: wrap_angle(PI - 1e-3),
        };
        let rep = ekf.update(&[first], &sensor, nn).unwrap();
        assert_eq!(rep.initialised, 1);
        let across = Observation {
            beacon: 5,
            range_m: 5.01,
            bearing_rad: -PI + 1e-3,
        };
        let rep = ekf.update(&[across], &sensor, nn).unwrap();
        assert_eq!(
            (rep.initialised, rep.rejected, ekf.landmark_count()),
            (0, 0, 1),
            "heading {heading}"
        );
        let nis = rep.mean_nis.unwrap();
        assert!(nis < 0.1, "heading {heading}: NIS {nis} across the seam");
        assert!(ekf.pose().heading_rad.is_finite() && (-PI..PI).contains(&ekf.pose().heading_rad));
    }
}

#[test]
fn nearest_neighbour_maps_each_beacon_once() {
    let mut sim = Sim::new(World::corridor(), Pose2::new(0.0, 0.0, 0.0), 4);
    sim.association = Association::NearestNeighbour { gate_chi2: 9.21 };
    sim.run(0.15, 0.0, 30.0);
    sim.run(0.0, PI / 36.0, 36.0);
    let world = World::corridor();
    let lms = sim.ekf.landmarks();
    let mut labels: Vec<usize> = lms.iter().map(|l| l.beacon.unwrap()).collect();
    labels.sort_unstable();
    labels.dedup();
    assert_eq!(labels.len(), lms.len(), "a beacon was mapped twice");
    for l in &lms {
        let truth = world.beacons[l.beacon.unwrap()];
        assert!((l.position - truth).norm() < 0.5, "{l:?} vs {truth}");
    }
    // A duplicate observation of one landmark in one scan is rejected.
    let obs = scan(&world, &sim.truth.pose, &sim.sensor, &mut sim.rng);
    let dup = [obs[0], obs[0]];
    let rep = sim.ekf.update(&dup, &sim.sensor, sim.association).unwrap();
    assert_eq!((rep.observed, rep.rejected), (2, 1));
}

#[test]
fn estimate_is_equivariant_under_a_rigid_motion_of_the_world() {
    let rot = Rotation2::new(2.3);
    let t = Vector2::new(-7.0, 4.5);
    let move_pt = |p: Point2<f64>| Point2::from(rot * p.coords + t);
    let world = World::corridor();
    let moved = World {
        walls: world
            .walls
            .iter()
            .map(|w| Segment::new(move_pt(w.a), move_pt(w.b)))
            .collect(),
        beacons: world.beacons.iter().map(|&b| move_pt(b)).collect(),
        grid: None,
    };
    let start = Pose2::new(0.0, 0.0, 0.0);
    let moved_start = Pose2::new(t.x, t.y, rot.angle());
    let mut a = Sim::new(world, start, 5);
    let mut b = Sim::new(moved, moved_start, 5);
    for sim in [&mut a, &mut b] {
        sim.run(0.15, 0.0, 20.0);
        sim.run(0.0, PI / 36.0, 18.0);
        sim.run(0.1, 0.02, 10.0);
    }
    let (pa, pb) = (a.ekf.pose(), b.ekf.pose());
    assert!((move_pt(pa.position()) - pb.position()).norm() < 1e-9);
    assert!(wrap_angle(pa.heading_rad + rot.angle() - pb.heading_rad).abs() < 1e-9);
    let n = a.ekf.state().len();
    assert_eq!(n, b.ekf.state().len());
    let mut j = DMatrix::<f64>::zeros(n, n);
    j.view_mut((0, 0), (2, 2)).copy_from(rot.matrix());
    j[(2, 2)] = 1.0;
    for (la, lb) in a.ekf.landmarks().iter().zip(b.ekf.landmarks()) {
        assert_eq!(la.beacon, lb.beacon);
        assert!((move_pt(la.position) - lb.position).norm() < 1e-9);
    }
    for k in 0..a.ekf.landmark_count() {
        j.view_mut((3 + 2 * k, 3 + 2 * k), (2, 2))
            .copy_from(rot.matrix());
    }
    let expect = &j * a.ekf.covariance() * j.transpose();
    let err = max_abs(&(b.ekf.covariance() - &expect));
    assert!(err < 1e-9, "covariance not equivariant: {err:e}");
}
