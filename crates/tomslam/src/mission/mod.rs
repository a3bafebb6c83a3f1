//! The closed loop (Sections II-C and IV-C): at each decision step a controller picks an
//! action from `p_k`, `d_k` and the heading; the action runs for its duration while the true
//! robot moves, the filter predicts every `dt` and fuses a scan every sensor period; the loop
//! stops when the destination is reached (`d ≤ 0`) or at the time limit, which is a failure.

use crate::action::Heading;
use crate::control::{Controller, DecisionContext};
use crate::ekf::{EkfError, EkfSlam, LandmarkEstimate};
use crate::geometry::{Pose2, wrap_angle};
use crate::scenario::{DistanceSource, Scenario};
use crate::sim::{TrueRobot, scan};
use crate::world::MotionNoise;
use nalgebra::Matrix3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Options of one closed-loop run beyond the scenario.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunOptions {
    /// Seed of the motion and sensor noise.
    pub seed: u64,
    /// Factor on the process-noise variance the *filter* assumes (1 = matched to the truth).
    pub filter_noise_scale: f64,
    /// Factor on the variance of the *true* motion and sensor noise (1 = the scenario's noise,
    /// 0 = a noise-free world in which the filter still assumes the scenario's noise). With 0
    /// the estimate follows the truth exactly and the filter's covariance is the one a planner
    /// predicts for the same actions.
    pub truth_noise_scale: f64,
    /// Keep a record of every scan (needed for the pose-error figure; costs memory).
    pub record_scans: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            seed: 1,
            filter_noise_scale: 1.0,
            truth_noise_scale: 1.0,
            record_scans: true,
        }
    }
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Outcome {
    /// `d ≤ 0`: the destination was reached.
    Reached,
    /// The time limit passed first.
    TimeLimit,
    /// The controller had no action to give.
    ControllerStopped {
        /// The controller's reason.
        reason: String,
    },
}

/// An error that aborts a run.
#[derive(Debug, thiserror::Error)]
pub enum MissionError {
    /// The controller chose an action the heading does not allow.
    #[error(
        "step {step}: controller chose `{action}`, which is not allowed while facing {heading:?}"
    )]
    InadmissibleAction {
        /// Decision step.
        step: usize,
        /// Action name.
        action: String,
        /// Heading at the time.
        heading: Heading,
    },
    /// The controller chose an index outside the action set.
    #[error("step {step}: controller chose action index {index}, but there are {count} actions")]
    NoSuchAction {
        /// Decision step.
        step: usize,
        /// Index given.
        index: usize,
        /// Size of the action set.
        count: usize,
    },
    /// The filter failed.
    #[error("EKF failed at t = {time_s:.1} s: {source}")]
    Filter {
        /// Simulated time (s).
        time_s: f64,
        /// The filter's error.
        source: EkfError,
    },
}

/// The six distinct entries of the symmetric `P_rr`: `[xx, xy, xφ, yy, yφ, φφ]`.
pub fn pose_cov_entries(p: &Matrix3<f64>) -> [f64; 6] {
    [
        p[(0, 0)],
        p[(0, 1)],
        p[(0, 2)],
        p[(1, 1)],
        p[(1, 2)],
        p[(2, 2)],
    ]
}

/// The state at one decision step and the action chosen there.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepRecord {
    /// Decision-step index `k`.
    pub step: usize,
    /// Time at the start of the step (s).
    pub time_s: f64,
    /// Name of the action chosen (empty on the final record).
    pub action: String,
    /// Distance `d_k` used by the controller (m).
    pub d_m: f64,
    /// Error bound `p_k`.
    pub p: f64,
    /// Heading.
    pub heading: Heading,
    /// True pose.
    pub truth: Pose2,
    /// Estimated pose.
    pub estimate: Pose2,
    /// `P_rr` entries `[xx, xy, xφ, yy, yφ, φφ]`.
    pub pose_cov: [f64; 6],
}

/// The state after one scan update.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScanRecord {
    /// Time of the scan (s).
    pub time_s: f64,
    /// True pose.
    pub truth: Pose2,
    /// Estimated pose after the update.
    pub estimate: Pose2,
    /// `P_rr` entries `[xx, xy, xφ, yy, yφ, φφ]` after the update.
    pub pose_cov: [f64; 6],
    /// Beacons observed in the scan.
    pub observed: usize,
    /// Mean normalised innovation squared over the scan's updates of mapped landmarks.
    pub mean_nis: Option<f64>,
}

/// Summary numbers of a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MissionSummary {
    /// Controller name.
    pub controller: String,
    /// Noise seed.
    pub seed: u64,
    /// How the run ended.
    pub outcome: Outcome,
    /// Whether the destination was reached.
    pub reached: bool,
    /// Time to the destination if reached, else the time at which the run stopped (s).
    pub time_s: f64,
    /// Decision steps taken.
    pub steps: usize,
    /// Rotations among them.
    pub rotations: usize,
    /// Largest `p_k` at a decision step.
    pub max_p: f64,
    /// Largest `p` over all scans (between decision steps).
    pub max_p_scan: f64,
    /// Decision steps with `p_k > δ`.
    pub steps_over_delta: usize,
    /// The bound `δ`.
    pub delta: f64,
    /// Distance left at the end (m).
    pub final_d_m: f64,
}

/// Everything a run produced.
#[derive(Clone, Debug, Serialize)]
pub struct MissionLog {
    /// Per decision step, plus a final record without action.
    pub steps: Vec<StepRecord>,
    /// Per scan (empty unless [`RunOptions::record_scans`]).
    pub scans: Vec<ScanRecord>,
    /// The final map.
    pub landmarks: Vec<LandmarkEstimate>,
    /// Summary.
    pub summary: MissionSummary,
}

/// The path-following turn rate for a drive along the path while facing `heading`, computed
/// from the estimated pose (see [`crate::scenario::Steering`]).
pub fn steer(scenario: &Scenario, estimate: &Pose2, heading: Heading) -> f64 {
    let st = &scenario.robot.steering;
    let (s, offset) = scenario.path.locate(estimate.position());
    let (dir, sign) = match heading {
        Heading::TowardGoal => (scenario.path.heading_at(s), 1.0),
        Heading::TowardStart => (scenario.path.heading_at(s) + std::f64::consts::PI, -1.0),
    };
    let desired = dir - (sign * offset / st.lookahead_m).atan();
    (st.gain_per_s * wrap_angle(desired - estimate.heading_rad))
        .clamp(-st.max_rate_rad_per_s, st.max_rate_rad_per_s)
}

/// Runs one mission of `controller` in `scenario`.
pub fn run_mission(
    scenario: &Scenario,
    controller: &mut dyn Controller,
    options: &RunOptions,
) -> Result<MissionLog, MissionError> {
    controller.reset();
    let dt = scenario.robot.dt_s;
    let scan_every = (scenario.sensor.period_s / dt).round().max(1.0) as u64;
    let (truth_noise, truth_sensor) = if options.truth_noise_scale == 1.0 {
        (scenario.robot.noise, scenario.sensor)
    } else {
        let s = options.truth_noise_scale.max(0.0).sqrt();
        let mut sensor = scenario.sensor;
        sensor.sigma_range_m *= s;
        sensor.sigma_bearing_rad *= s;
        (
            scenario
                .robot
                .noise
                .scaled_variance(options.truth_noise_scale.max(0.0)),
            sensor,
        )
    };
    let filter_noise: MotionNoise = if options.filter_noise_scale == 1.0 {
        scenario.robot.noise
    } else {
        scenario
            .robot
            .noise
            .scaled_variance(options.filter_noise_scale)
    };
    let mut motion_rng = ChaCha8Rng::seed_from_u64(options.seed);
    motion_rng.set_stream(1);
    let mut sensor_rng = ChaCha8Rng::seed_from_u64(options.seed);
    sensor_rng.set_stream(2);

    let start = scenario.path.point_at(0.0);
    let start_pose = Pose2::new(start.x, start.y, scenario.path.heading_at(0.0));
    let mut robot = TrueRobot { pose: start_pose };
    let mut ekf = EkfSlam::new(start_pose, Matrix3::zeros());
    let metric = scenario.task.metric;
    let delta = scenario.task.delta;
    let d0 = scenario.d0_m();

    let mut steps = Vec::new();
    let mut scans = Vec::new();
    let mut tick: u64 = 0;
    let mut max_p_scan: f64 = 0.0;

    let mut do_scan = |ekf: &mut EkfSlam,
                       robot: &TrueRobot,
                       tick: u64,
                       scans: &mut Vec<ScanRecord>,
                       max_p_scan: &mut f64|
     -> Result<(), MissionError> {
        let time_s = tick as f64 * dt;
        let obs = scan(&scenario.world, &robot.pose, &truth_sensor, &mut sensor_rng);
        let report = ekf
            .update(&obs, &scenario.sensor, scenario.association)
            .map_err(|source| MissionError::Filter { time_s, source })?;
        *max_p_scan = max_p_scan.max(metric.eval(ekf.covariance()));
        if options.record_scans {
            scans.push(ScanRecord {
                time_s,
                truth: robot.pose,
                estimate: ekf.pose(),
                pose_cov: pose_cov_entries(&ekf.pose_covariance()),
                observed: report.observed,
                mean_nis: report.mean_nis,
            });
        }
        Ok(())
    };
    do_scan(&mut ekf, &robot, tick, &mut scans, &mut max_p_scan)?;

    let mut heading = Heading::TowardGoal;
    let mut d_commanded = d0;
    let outcome = loop {
        let time_s = tick as f64 * dt;
        let p = metric.eval(ekf.covariance());
        let d_m = match scenario.task.distance {
            DistanceSource::Commanded => d_commanded,
            DistanceSource::Estimated => d0 - scenario.path.project(ekf.pose().position()),
        };
        let mut record = StepRecord {
            step: steps.len(),
            time_s,
            action: String::new(),
            d_m,
            p,
            heading,
            truth: robot.pose,
            estimate: ekf.pose(),
            pose_cov: pose_cov_entries(&ekf.pose_covariance()),
        };
        if d_m <= 1e-9 {
            steps.push(record);
            break Outcome::Reached;
        }
        if time_s >= scenario.task.time_limit_s {
            steps.push(record);
            break Outcome::TimeLimit;
        }
        let ctx = DecisionContext {
            step: record.step,
            time_s,
            p,
            d_m,
            heading,
            delta,
            actions: &scenario.actions,
            filter: &ekf,
        };
        let index = match controller.choose(&ctx) {
            Ok(i) => i,
            Err(e) => {
                steps.push(record);
                break Outcome::ControllerStopped {
                    reason: e.to_string(),
                };
            }
        };
        let action = scenario
            .actions
            .get(index)
            .ok_or(MissionError::NoSuchAction {
                step: record.step,
                index,
                count: scenario.actions.len(),
            })?;
        if !action.allowed(heading) {
            return Err(MissionError::InadmissibleAction {
                step: record.step,
                action: action.name.clone(),
                heading,
            });
        }
        record.action = action.name.clone();
        steps.push(record);

        let (v, w_nominal) = action.velocity();
        let n_ticks = (action.duration_s / dt).round().max(1.0) as u64;
        for _ in 0..n_ticks {
            let w = if action.is_rotation() {
                w_nominal
            } else {
                steer(scenario, &ekf.pose(), heading)
            };
            robot.step(v, w, dt, &truth_noise, &mut motion_rng);
            ekf.predict(v, w, dt, &filter_noise);
            tick += 1;
            if tick.is_multiple_of(scan_every) {
                do_scan(&mut ekf, &robot, tick, &mut scans, &mut max_p_scan)?;
            }
        }
        d_commanded += action.delta_d_m();
        heading = action.heading_after(heading);
    };

    let last = steps.last().expect("a run has at least one record");
    let decided = &steps[..steps.len() - 1];
    let summary = MissionSummary {
        controller: controller.name(),
        seed: options.seed,
        reached: outcome == Outcome::Reached,
        outcome,
        time_s: last.time_s,
        steps: decided.len(),
        rotations: decided
            .iter()
            .filter(|s| {
                scenario
                    .action_index(&s.action)
                    .is_some_and(|i| scenario.actions[i].is_rotation())
            })
            .count(),
        max_p: steps.iter().map(|s| s.p).fold(0.0, f64::max),
        max_p_scan,
        steps_over_delta: steps.iter().filter(|s| s.p > delta).count(),
        delta,
        final_d_m: last.d_m,
    };
    Ok(MissionLog {
        steps,
        scans,
        landmarks: ekf.landmarks(),
        summary,
    })
}

pub mod monte_carlo;
