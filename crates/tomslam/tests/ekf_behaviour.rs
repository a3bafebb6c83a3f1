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
            sensor: SensorParams::default(),
            noise: MotionNoise::default(),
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
            if self.step.is_multiple_of(STEPS_PER_SCAN) {
                self.scan();
            }
        }
        self.p()
    }

    fn p(&self) -> f64 {
        ErrorMetric::MaxDiagPoseCov.eval(self.ekf.covariance())
    }
}

/// p after each 15 s action driving forward at `v`, for `actions` actions.
fn forward_trace(seed: u64, v: f64, actions: usize) -> Vec<f64> {
    let mut d = Drive::new(seed);
    (0..actions).map(|_| d.run(v, 0.0, 15.0)).collect()
}

#[test]
fn p_grows_steadily_and_faster_at_higher_speed() {
    // 10 actions stay inside the corridor at both speeds (22.5 m at 15 cm/s).
    let slow = forward_trace(1, 0.05, 10);
    let fast = forward_trace(1, 0.15, 10);
    eprintln!("p forward at 5 cm/s:  {slow:.5?}");
    eprintln!("p forward at 15 cm/s: {fast:.5?}");
    for trace in [&slow, &fast] {
        // At 5 cm/s p plateaus near 1e-4 for the first ~45 s, while every beacon in view
        // was mapped from the start pose, and wobbles by a few per cent there.
        for w in trace.windows(2) {
            assert!(
                w[1] >= 0.95 * w[0],
                "p fell while driving forward: {trace:?}"
            );
        }
        assert!(trace[9] > 2.0 * trace[0], "p does not grow: {trace:?}");
    }
    for k in 1..10 {
        assert!(
            fast[k] - fast[k - 1] > slow[k] - slow[k - 1],
            "action {k}: growth at 15 cm/s {} not above 5 cm/s {}",
            fast[k] - fast[k - 1],
            slow[k] - slow[k - 1]
        );
    }
}

#[test]
fn p_reaches_delta_then_falls_after_turning_back() {
    const DELTA: f64 = 0.015;
    for seed in 1..=3 {
        let mut d = Drive::new(seed);
        let mut actions = 0;
        while d.p() < DELTA {
            d.run(0.15, 0.0, 15.0);
            actions += 1;
            assert!(
                actions <= 20,
                "seed {seed}: p = {} after 300 s at 15 cm/s",
                d.p()
            );
        }
        let at_delta = d.p();
        let after_turn = d.run(0.0, 5.0_f64.to_radians(), 36.0);
        let back: Vec<f64> = (0..6).map(|_| d.run(0.15, 0.0, 15.0)).collect();
        eprintln!(
            "seed {seed}: p = {at_delta:.5} after {actions} actions ({} s) at 15 cm/s; \
             {after_turn:.5} after rotating 180 deg; driving back: {back:.5?}",
            15 * actions
        );
        assert!(after_turn <= at_delta, "seed {seed}: rotation raised p");
        for w in back.windows(2) {
            assert!(
                w[1] < w[0],
                "seed {seed}: p not falling on the way back: {back:?}"
            );
        }
        assert!(back[5] < 0.5 * at_delta, "seed {seed}: {back:?}");
    }
}
