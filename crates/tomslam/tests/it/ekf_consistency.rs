//! Statistical consistency of the filter (EKF-SLAM): pose NEES over seeded Monte
//! Carlo runs with a power check, NIS over one run, and a characterisation of the standard
//! EKF's over-confidence on long runs.

use nalgebra::{Matrix3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use statrs::distribution::{ChiSquared, ContinuousCDF};
use tomslam::ekf::EkfSlam;
use tomslam::geometry::{Pose2, wrap_angle};
use tomslam::sim::{TrueRobot, scan};
use tomslam::world::{Association, MotionNoise, SensorParams, World};

const DT_S: f64 = 0.1;
const STEPS_PER_SCAN: usize = 3;
const RUNS: usize = 50;

/// One leg of the drive.
#[derive(Clone, Copy)]
enum Leg {
    /// Drive at `v` (m/s) along the line `y = 0` in the direction `heading_rad`, steering on
    /// the estimate (as a closed-loop runner would; open loop the true robot drifts into the
    /// beacons on long runs), for `duration_s`.
    Drive {
        v: f64,
        heading_rad: f64,
        duration_s: f64,
    },
    /// Turn in place at `w` (rad/s) for `duration_s`.
    Rotate { w: f64, duration_s: f64 },
}

use std::f64::consts::PI;
const TURN: Leg = Leg::Rotate {
    w: PI / 36.0,
    duration_s: 36.0,
};

fn drive(heading_rad: f64, duration_s: f64) -> Leg {
    Leg::Drive {
        v: 0.15,
        heading_rad,
        duration_s,
    }
}

/// Forward 30 s at 15 cm/s, rotate 180° at 5°/s, back 30 s: 960 steps, 320 scans.
fn short_mission() -> Vec<Leg> {
    vec![drive(0.0, 30.0), TURN, drive(PI, 30.0)]
}

/// Commands for one step of a leg, from the current estimate.
fn commands(leg: Leg, est: &Pose2) -> (f64, f64) {
    match leg {
        Leg::Rotate { w, .. } => (0.0, w),
        Leg::Drive { v, heading_rad, .. } => {
            let e = wrap_angle(est.heading_rad - heading_rad);
            let w = -0.5 * e - 0.3 * est.y_m * heading_rad.cos();
            (v, w.clamp(-0.1, 0.1))
        }
    }
}

/// NEES of one epoch for the pose (3 dof), position (2) and heading (1).
#[derive(Clone, Copy, Default)]
struct Nees {
    pose: f64,
    position: f64,
    heading: f64,
}

/// The world, sensor and true motion noise of a consistency experiment.
struct Setting {
    world: World,
    sensor: SensorParams,
    noise: MotionNoise,
}

thread_local! {
    /// The setting `run` uses: the defaults unless a test replaces it.
    static SETTING: std::cell::RefCell<Setting> = std::cell::RefCell::new(Setting {
        world: World::corridor(),
        sensor: SensorParams::default(),
        noise: MotionNoise::default(),
    });
}

/// Runs one seeded mission in the current [`SETTING`]; the filter uses `filter_noise`, the
/// truth the setting's noise. Returns the NEES after every scan, and the NIS of every update
/// of a mapped landmark.
fn run(seed: u64, legs: &[Leg], filter_noise: &MotionNoise) -> (Vec<Nees>, Vec<f64>) {
    let (world, sensor, noise) = SETTING.with(|s| {
        let s = s.borrow();
        (s.world.clone(), s.sensor, s.noise)
    });
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // The initial pose is uncertain (so that P_rr is non-singular from the start); the true
    // start is drawn from the filter's prior.
    let sd = Vector3::new(0.01, 0.01, 0.2_f64.to_radians());
    let p0 = Matrix3::from_diagonal(&sd.component_mul(&sd));
    let start = Pose2::new(0.0, 0.0, 0.0);
    let mut truth = TrueRobot {
        pose: Pose2::new(
            sd[0] * rng.sample::<f64, _>(StandardNormal),
            sd[1] * rng.sample::<f64, _>(StandardNormal),
            sd[2] * rng.sample::<f64, _>(StandardNormal),
        ),
    };
    let mut ekf = EkfSlam::new(start, p0);
    let mut nees = Vec::new();
    let mut nis = Vec::new();
    let mut step = 0usize;
    let mut do_scan = |ekf: &mut EkfSlam, truth: &TrueRobot, rng: &mut ChaCha8Rng| {
        let obs = scan(&world, &truth.pose, &sensor, rng);
        let rep = ekf
            .update(&obs, &sensor, Association::KnownIdentity)
            .unwrap();
        if let Some(m) = rep.mean_nis {
            let k = rep.observed - rep.initialised - rep.rejected;
            // Individual NIS values are not reported; a scan's mean stands for its k updates.
            nis.extend(std::iter::repeat_n(m, k));
        }
        let est = ekf.pose();
        let e = Vector3::new(
            est.x_m - truth.pose.x_m,
            est.y_m - truth.pose.y_m,
            wrap_angle(est.heading_rad - truth.pose.heading_rad),
        );
        let p = ekf.pose_covariance();
        let pose = e.dot(&(p.try_inverse().unwrap() * e));
        let pp = p.fixed_view::<2, 2>(0, 0).into_owned();
        let ep = e.fixed_rows::<2>(0).into_owned();
        let position = ep.dot(&(pp.try_inverse().unwrap() * ep));
        let heading = e[2] * e[2] / p[(2, 2)];
        nees.push(Nees {
            pose,
            position,
            heading,
        });
    };
    do_scan(&mut ekf, &truth, &mut rng);
    for &leg in legs {
        let (Leg::Drive { duration_s, .. } | Leg::Rotate { duration_s, .. }) = leg;
        for _ in 0..(duration_s / DT_S).round() as usize {
            let (v, w) = commands(leg, &ekf.pose());
            truth.step(v, w, DT_S, &noise, &mut rng);
            ekf.predict(v, w, DT_S, filter_noise);
            step += 1;
            if step.is_multiple_of(STEPS_PER_SCAN) {
                do_scan(&mut ekf, &truth, &mut rng);
            }
        }
    }
    (nees, nis)
}

/// The two-sided 95 % band for the mean of `n` χ²_d variables.
fn band(n: usize, d: usize) -> (f64, f64) {
    let chi = ChiSquared::new((n * d) as f64).unwrap();
    (
        chi.inverse_cdf(0.025) / n as f64,
        chi.inverse_cdf(0.975) / n as f64,
    )
}

/// Outcome of the NEES test for one quantity.
#[derive(Debug)]
struct Verdict {
    time_mean: f64,
    fraction_in_band: f64,
    band: (f64, f64),
}

impl Verdict {
    fn passes(&self) -> bool {
        (self.band.0..=self.band.1).contains(&self.time_mean) && self.fraction_in_band >= 0.9
    }
}

/// Runs `RUNS` missions and judges the run-averaged NEES per epoch.
fn monte_carlo(legs: &[Leg], filter_noise: &MotionNoise) -> [Verdict; 3] {
    let runs: Vec<Vec<Nees>> = (0..RUNS as u64)
        .map(|s| run(1000 + s, legs, filter_noise).0)
        .collect();
    let epochs = runs[0].len();
    let pick: [fn(&Nees) -> f64; 3] = [|n| n.pose, |n| n.position, |n| n.heading];
    let mut out = Vec::new();
    for (dof, f) in [3, 2, 1].into_iter().zip(pick) {
        let b = band(RUNS, dof);
        let avg: Vec<f64> = (0..epochs)
            .map(|k| runs.iter().map(|r| f(&r[k])).sum::<f64>() / RUNS as f64)
            .collect();
        let inside = avg.iter().filter(|a| (b.0..=b.1).contains(a)).count();
        out.push(Verdict {
            time_mean: avg.iter().sum::<f64>() / epochs as f64,
            fraction_in_band: inside as f64 / epochs as f64,
            band: b,
        });
    }
    out.try_into().unwrap()
}

#[test]
fn bands_match_the_chi2_quantiles() {
    let (lo, hi) = band(50, 3);
    assert!(
        (lo - 2.360).abs() < 1e-3 && (hi - 3.716).abs() < 1e-3,
        "{lo} {hi}"
    );
    let (lo, hi) = band(50, 2);
    assert!(
        (lo - 1.484).abs() < 1e-3 && (hi - 2.591).abs() < 1e-3,
        "{lo} {hi}"
    );
}

#[test]
fn pose_nees_is_consistent_and_the_test_has_power() {
    let good = monte_carlo(&short_mission(), &MotionNoise::default());
    eprintln!("consistent filter (pose, position, heading): {good:#?}");
    let bad = monte_carlo(
        &short_mission(),
        &MotionNoise::default().scaled_variance(0.25),
    );
    eprintln!("filter with Q x 0.25: {bad:#?}");
    for (name, v) in ["pose", "position", "heading"].iter().zip(&good) {
        assert!(v.passes(), "{name} NEES not consistent: {v:?}");
    }
    for (name, v) in ["pose", "position", "heading"].iter().zip(&bad) {
        assert!(
            !v.passes(),
            "power check: {name} NEES passed with Q x 0.25: {v:?}"
        );
    }
}

/// Mean NIS over the `K` updates of one run against the χ²(2K)/K band.
fn nis_verdict(seed: u64, legs: &[Leg], filter_noise: &MotionNoise) -> (f64, (f64, f64), usize) {
    let (_, nis) = run(seed, legs, filter_noise);
    let k = nis.len();
    (nis.iter().sum::<f64>() / k as f64, band(k, 2), k)
}

#[test]
fn nis_time_average_is_consistent() {
    let (mean, b, k) = nis_verdict(7, &short_mission(), &MotionNoise::default());
    eprintln!("NIS: mean {mean:.4} over K = {k} updates, band {b:.4?}");
    assert!(k >= 200);
    assert!(
        (b.0..=b.1).contains(&mean),
        "mean NIS {mean} outside {b:?} (K = {k})"
    );
}

/// A long mission in the style of the paper's baseline: to δ and back, twice.
fn long_mission() -> Vec<Leg> {
    vec![
        drive(0.0, 165.0),
        TURN,
        drive(PI, 60.0),
        TURN,
        drive(0.0, 60.0),
        TURN,
        drive(PI, 60.0),
    ]
}

/// Over a ten-minute mission (to δ and back, three turns) with the default noise the filter
/// stays consistent: measured with seeds 1000..1049, pose NEES time-mean 3.06 with 99.5 % of
/// epochs inside the 95 % band, position 2.04 / 100 %, heading 1.05 / 98.7 %.
#[test]
fn long_run_is_consistent_with_the_default_noise() {
    let v = monte_carlo(&long_mission(), &MotionNoise::default());
    eprintln!("long mission: {v:#?}");
    for verdict in &v {
        assert!(
            (verdict.band.0..=verdict.band.1).contains(&verdict.time_mean)
                && verdict.fraction_in_band >= 0.9,
            "long-run NEES inconsistent: {verdict:?}"
        );
    }
}

/// Characterisation, not a pass/fail consistency test: with large heading uncertainty — an
/// open corridor where every beacon is first seen up to 20 m away, 2° bearing noise and
/// 5°/s per m/s of heading-rate noise — the standard EKF drifts towards over-confidence over
/// the same mission, as expected from the linearisation at the estimate (Bailey et al. 2006;
/// Huang & Dissanayake 2007). Measured with seeds 1000..1049: pose NEES time-mean 3.35
/// (nominal 3), only 88.6 % of epochs inside the 95 % band; heading 1.23 / 84.8 %. The NIS
/// stays inside its band, because it is dominated by the sensor noise. If a change to the
/// filter moves these numbers, update this comment and the bounds.
#[test]
fn long_run_characterisation() {
    let mut world = World::corridor();
    world.walls.truncate(2);
    let sensor = SensorParams {
        sigma_range_m: 0.1,
        sigma_bearing_rad: 2f64.to_radians(),
        ..SensorParams::default()
    };
    let noise = MotionNoise {
        v_floor_m_per_s: 0.005,
        v_per_speed: 0.1,
        w_floor_rad_per_s: 0.1f64.to_radians(),
        w_per_speed_rad_per_m: 5f64.to_radians(),
        w_per_rate: 0.05,
        ..MotionNoise::default()
    };
    SETTING.with(|s| {
        *s.borrow_mut() = Setting {
            world,
            sensor,
            noise,
        }
    });
    let v = monte_carlo(&long_mission(), &noise);
    eprintln!("long mission: {v:#?}");
    let pose = &v[0];
    assert!(
        (3.0..4.0).contains(&pose.time_mean),
        "long-run pose NEES moved: {pose:?}"
    );
    assert!(
        (0.7..0.95).contains(&pose.fraction_in_band),
        "long-run pose NEES moved: {pose:?}"
    );
    assert!(
        v[2].time_mean > 1.0,
        "heading NEES no longer over-confident: {:?}",
        v[2]
    );
    let (mean, b, k) = nis_verdict(7, &long_mission(), &noise);
    eprintln!("long mission NIS: mean {mean:.4} over K = {k}, band {b:.4?}");
    assert!(
        (b.0..=b.1).contains(&mean),
        "long-run NIS {mean} outside {b:?}"
    );
}
