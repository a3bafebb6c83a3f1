//! The state of one closed-loop run between decision steps, its set-up and its clock.

use super::{RunOptions, ScanRecord, SlamBackend, StepRecord};
use crate::action::Heading;
use crate::ekf::gate::{FusionGate, GateThreshold};
use crate::geometry::Pose2;
use crate::scenario::{Leg, Scenario};
use crate::sim::TrueRobot;
use crate::world::{MotionNoise, SensorParams};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The state of one closed-loop run between decision steps.
#[derive(Clone)]
pub(super) struct Loop<'a> {
    pub(super) scenario: &'a Scenario,
    pub(super) options: &'a RunOptions,
    pub(super) truth_noise: MotionNoise,
    pub(super) truth_sensor: SensorParams,
    pub(super) filter_noise: MotionNoise,
    pub(super) filter_sensor: SensorParams,
    pub(super) motion_rng: ChaCha8Rng,
    pub(super) sensor_rng: ChaCha8Rng,
    pub(super) robot: TrueRobot,
    pub(super) slam: SlamBackend,
    /// Integration steps of `dt` since the start.
    pub(super) tick: u64,
    pub(super) scan_every: u64,
    /// Which observations the filter fuses ([`crate::ekf::gate`]).
    pub(super) gate_threshold: GateThreshold,
    pub(super) gate: FusionGate,
    pub(super) heading: Heading,
    /// Commanded distance to the current leg's stop (m).
    pub(super) d_commanded: f64,
    /// The mission's legs (one without waypoints) and the current one.
    pub(super) legs: Vec<Leg>,
    pub(super) leg: usize,
    pub(super) steps: Vec<StepRecord>,
    pub(super) scans: Vec<ScanRecord>,
    pub(super) max_p_scan: f64,
}

impl<'a> Loop<'a> {
    pub(super) fn new(scenario: &'a Scenario, options: &'a RunOptions) -> Self {
        let dt = scenario.robot.dt_s;
        let noise = scenario.robot.noise;
        let (truth_noise, truth_sensor) = if options.truth_noise_scale == 1.0 {
            (noise, scenario.sensor)
        } else {
            let scale = options.truth_noise_scale.max(0.0);
            let mut sensor = scenario.sensor;
            sensor.sigma_range_m *= scale.sqrt();
            sensor.sigma_bearing_rad *= scale.sqrt();
            (noise.scaled_variance(scale), sensor)
        };
        let filter_noise = if options.filter_noise_scale == 1.0 {
            noise
        } else {
            noise.scaled_variance(options.filter_noise_scale)
        };
        let mut filter_sensor = scenario.sensor;
        if options.filter_sensor_noise_scale != 1.0 {
            let s = options.filter_sensor_noise_scale.max(0.0).sqrt();
            filter_sensor.sigma_range_m *= s;
            filter_sensor.sigma_bearing_rad *= s;
        }
        let mut motion_rng = ChaCha8Rng::seed_from_u64(options.seed);
        motion_rng.set_stream(1);
        let mut sensor_rng = ChaCha8Rng::seed_from_u64(options.seed);
        sensor_rng.set_stream(2);
        let start = scenario.path.point_at(0.0);
        let start_pose = Pose2::new(start.x, start.y, scenario.path.heading_at(0.0));
        let legs = scenario.legs();
        Self {
            scenario,
            options,
            truth_noise,
            truth_sensor,
            filter_noise,
            filter_sensor,
            motion_rng,
            sensor_rng,
            robot: TrueRobot { pose: start_pose },
            slam: SlamBackend::for_scenario(scenario, start_pose),
            tick: 0,
            scan_every: (scenario.sensor.period_s / dt).round().max(1.0) as u64,
            gate_threshold: GateThreshold::of(&scenario.filter),
            gate: FusionGate::default(),
            heading: Heading::TowardGoal,
            d_commanded: legs.first().map_or(scenario.d0_m(), Leg::d0_m),
            legs,
            leg: 0,
            steps: Vec::new(),
            scans: Vec::new(),
            max_p_scan: 0.0,
        }
    }

    pub(super) fn time_s(&self) -> f64 {
        self.tick as f64 * self.scenario.robot.dt_s
    }
}
