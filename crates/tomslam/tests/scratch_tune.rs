//! Qualitative behaviour of the default noise in the default corridor (Section IV-A): the
//! error bound `p = max diag P_rr` grows while driving forward, faster at higher speed, reaches
//! `δ = 0.015` within a few hundred seconds at 15 cm/s, and falls after rotating and driving
//! back over mapped beacons.

use nalgebra::Matrix3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tomslam::ekf::{Association, EkfSlam};
use tomslam::geometry::Pose2;
use tomslam::metric::ErrorMetric;
use tomslam::sim::{MotionNoise, SensorParams, TrueRobot, World, scan};

const DT_S: f64 = 0.1;
const STEPS_PER_SCAN: usize = 3;

struct Drive {
    world: World,
    sensor: SensorParams,
    noise: MotionNoise,
    truth: TrueRobot,
    ekf: EkfSlam,
    rng: ChaCha8Rng,
    step: usize,
}

impl Drive {
    fn new(seed: u64) -> Self {
        let start = Pose2::new(0.0, 0.0, 0.0);
        let mut d = Self {
            world: World::corridor(),
            sensor: env_sensor(),
            noise: env_noise(),
            truth: TrueRobot { pose: start },
            ekf: EkfSlam::new(start, Matrix3::zeros()),
            rng: ChaCha8Rng::seed_from_u64(seed),
            step: 0,
        };
        d.scan();
        d
    }

    fn scan(&mut self) {
        let obs = scan(&self.world, &self.truth.pose, &self.sensor, &mut self.rng);
        self.ekf
            .update(&obs, &self.sensor, Association::KnownIdentity)
            .expect("update");
    }

    /// Drives `(v, ω)` for `duration_s`; returns p at the end.
    fn run(&mut self, v: f64, w: f64, duration_s: f64) -> f64 {
        let steps = (duration_s / DT_S).round() as usize;
        for _ in 0..steps {
            self.truth.step(v, w, DT_S, &self.noise, &mut self.rng);
            self.ekf.predict(v, w, DT_S, &self.noise);
            self.step += 1;
            if self.step % STEPS_PER_SCAN == 0 {
                self.scan();
            }
        }
        self.p()
    }

    fn p(&self) -> f64 {
        let c = self.ekf.pose_covariance();
        eprint!("[{:.4} {:.4} {:.4}] ", c[(0, 0)], c[(1, 1)], c[(2, 2)]);
        ErrorMetric::MaxDiagPoseCov.eval(self.ekf.covariance())
    }
}

/// p after each 15 s action driving forward at `v` until `max_s`.
fn forward_trace(seed: u64, v: f64, max_s: f64) -> Vec<f64> {
    let mut d = Drive::new(seed);
    let n = (max_s / 15.0) as usize;
    (0..n).map(|_| d.run(v, 0.0, 15.0)).collect()
}

#[test]
#[ignore]
fn print_traces() {
    for v in [0.05, 0.075, 0.10, 0.15] {
        let t = forward_trace(1, v, 26.0 / v);
        eprintln!(
            "v={v}: {:?}",
            t.iter().map(|p| format!("{p:.5}")).collect::<Vec<_>>()
        );
    }
}

fn env(k: &str, d: f64) -> f64 {
    std::env::var(k)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(d)
}
fn env_noise() -> MotionNoise {
    let d = MotionNoise::default();
    MotionNoise {
        v_floor_m_per_s: env("VF", d.v_floor_m_per_s),
        v_per_speed: env("VS", d.v_per_speed),
        w_floor_rad_per_s: env("WF", d.w_floor_rad_per_s.to_degrees()).to_radians(),
        w_per_speed_rad_per_m: env("WS", d.w_per_speed_rad_per_m.to_degrees()).to_radians(),
        w_per_rate: env("WR", d.w_per_rate),
    }
}
fn env_sensor() -> SensorParams {
    let d = SensorParams::default();
    SensorParams {
        sigma_range_m: env("SR", d.sigma_range_m),
        sigma_bearing_rad: env("SB", d.sigma_bearing_rad.to_degrees()).to_radians(),
        max_range_m: env("MR", d.max_range_m),
        ..d
    }
}
#[test]
#[ignore]
fn back() {
    let v = 0.15;
    let mut d = Drive::new(1);
    let mut t = 0.0;
    let mut ps = vec![];
    while d.p() < 0.015 && t < 400.0 {
        ps.push(d.run(v, 0.0, 15.0));
        t += 15.0;
    }
    eprintln!("\nforward reached {:.5} at t={t}: {:?}", d.p(), ps);
    let pr = d.run(0.0, 5f64.to_radians(), 36.0);
    eprintln!("\nafter rotate {pr:.5}");
    let back: Vec<f64> = (0..6).map(|_| d.run(v, 0.0, 15.0)).collect();
    eprintln!("\nback {:?}", back);
}
