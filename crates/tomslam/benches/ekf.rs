//! EKF-SLAM cost: one prediction and one scan update (5 observations of mapped landmarks)
//! with 21 and 500 landmarks; one scan period (3 predictions and an update) of each filter
//! variant; and the default corridor mission end to end.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::Matrix3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use tomslam::ekf::{EkfSlam, Jacobians};
use tomslam::geometry::Pose2;
use tomslam::sim::{TrueRobot, scan};
use tomslam::world::{Association, MotionNoise, Observation, SensorParams, World, observation};

/// A filter with `m` mapped, correlated landmarks on a ring around the robot.
fn filter_with(m: usize) -> EkfSlam {
    filter_of(m, Jacobians::Standard)
}

/// As [`filter_with`], for either variant.
fn filter_of(m: usize, jacobians: Jacobians) -> EkfSlam {
    let sensor = SensorParams::default();
    let mut ekf = EkfSlam::with_jacobians(
        Pose2::new(0.0, 0.0, 0.0),
        Matrix3::identity() * 1e-4,
        jacobians,
    );
    let obs: Vec<Observation> = (0..m)
        .map(|k| Observation {
            beacon: k,
            range_m: 3.0 + (k % 17) as f64,
            bearing_rad: -3.0 + 6.0 * k as f64 / m as f64,
        })
        .collect();
    ekf.update(&obs, &sensor, Association::KnownIdentity)
        .unwrap();
    for _ in 0..3 {
        ekf.predict(0.15, 0.01, 0.1, &MotionNoise::default());
        ekf.update(&scan_of(&ekf, 5), &sensor, Association::KnownIdentity)
            .unwrap();
    }
    ekf
}

/// Noise-free observations of the first `k` mapped landmarks, from the estimate.
fn scan_of(ekf: &EkfSlam, k: usize) -> Vec<Observation> {
    ekf.landmarks()
        .iter()
        .take(k)
        .map(|l| {
            let z = observation(&ekf.pose(), &l.position);
            Observation {
                beacon: l.beacon.unwrap(),
                range_m: z[0],
                bearing_rad: z[1],
            }
        })
        .collect()
}

fn predict_update(c: &mut Criterion) {
    let sensor = SensorParams::default();
    let noise = MotionNoise::default();
    let mut g = c.benchmark_group("ekf");
    for m in [21, 500] {
        let base = filter_with(m);
        let mut ekf = base.clone();
        g.bench_with_input(BenchmarkId::new("predict", m), &m, |b, _| {
            b.iter(|| ekf.predict(black_box(0.15), black_box(0.0), 0.1, &noise))
        });
        let mut ekf = base.clone();
        let obs = scan_of(&ekf, 5);
        g.bench_with_input(BenchmarkId::new("update_5_obs", m), &m, |b, _| {
            b.iter(|| {
                ekf.update(black_box(&obs), &sensor, Association::KnownIdentity)
                    .unwrap()
            })
        });
    }
    g.finish();
}

/// One scan period of the closed loop, 3 predictions and an update with 5 observations of
/// mapped landmarks, for each variant: the first-estimates filter must cost at most 1.5×
/// the standard one.
fn scan_period(c: &mut Criterion) {
    let sensor = SensorParams::default();
    let noise = MotionNoise::default();
    let mut g = c.benchmark_group("ekf_scan_period");
    for m in [21, 500] {
        for jacobians in Jacobians::ALL {
            let mut ekf = filter_of(m, jacobians);
            let obs = scan_of(&ekf, 5);
            g.bench_with_input(BenchmarkId::new(jacobians.name(), m), &m, |b, _| {
                b.iter(|| {
                    for _ in 0..3 {
                        ekf.predict(black_box(0.15), black_box(0.01), 0.1, &noise);
                    }
                    ekf.update(black_box(&obs), &sensor, Association::KnownIdentity)
                        .unwrap()
                })
            });
        }
    }
    g.finish();
}

/// The default corridor, 1400 s at dt 0.1 s with a scan every 0.3 s: forward at 15 cm/s,
/// turning 180° whenever the estimate passes x = 24 m or x = 2 m.
fn mission(c: &mut Criterion) {
    let world = World::corridor();
    let sensor = SensorParams::default();
    let noise = MotionNoise::default();
    c.bench_function("mission_1400s_corridor", |b| {
        b.iter(|| {
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            let start = Pose2::new(0.0, 0.0, 0.0);
            let mut truth = TrueRobot { pose: start };
            let mut ekf = EkfSlam::new(start, Matrix3::zeros());
            let (mut forward, mut turning) = (true, 0usize);
            for step in 1..=14_000 {
                let est = ekf.pose();
                let (v, w) = if turning > 0 {
                    turning -= 1;
                    (0.0, std::f64::consts::PI / 36.0)
                } else {
                    if (forward && est.x_m > 24.0) || (!forward && est.x_m < 2.0) {
                        forward = !forward;
                        turning = 360;
                    }
                    let target = if forward { 0.0 } else { std::f64::consts::PI };
                    let e = tomslam::geometry::wrap_angle(est.heading_rad - target);
                    (
                        0.15,
                        (-0.5 * e - 0.3 * est.y_m * target.cos()).clamp(-0.1, 0.1),
                    )
                };
                truth.step(v, w, 0.1, &noise, &mut rng);
                ekf.predict(v, w, 0.1, &noise);
                if step % 3 == 0 {
                    let obs = scan(&world, &truth.pose, &sensor, &mut rng);
                    ekf.update(&obs, &sensor, Association::KnownIdentity)
                        .unwrap();
                }
            }
            black_box(ekf.pose())
        })
    });
}

criterion_group!(benches, predict_update, scan_period, mission);
criterion_main!(benches);
