//! The closed loop (Sections II-C and IV-C): at each decision step a controller picks an
//! action from `p_k`, `d_k` and the heading; the action runs for its duration while the true
//! robot moves, the filter predicts every `dt` and fuses a scan every sensor period (the
//! observations the scenario's viewpoint gate lets through, [`crate::ekf::gate`]; by default
//! all); the loop
//! stops when the destination is reached (`d ≤ 0`) or at the time limit, which is a failure.
//!
//! A mission with waypoints ([`crate::scenario::Leg`]) runs its legs in sequence with one
//! filter: in leg `k`, `d` is the distance left to the leg's stop and the controller is told
//! the leg's `d0`; reaching the stop (`d ≤ 0` at a decision step) ends the leg and the same
//! decision step is the next leg's first, with `d` its length less any overshoot of the
//! last drive. A backward drive cannot back up past the leg's start: its commanded travel
//! stops at the last tick that stays within the leg and the robot stands still for the rest
//! of the action (so the action lasts its duration). Without waypoints a backward drive is
//! not stopped at the path's start, as before.

use crate::action::{Action, Heading, Motion};
use crate::control::{Controller, DecisionContext, LegStart};
use crate::ekf::gate::{FusionGate, GateThreshold};
use crate::ekf::{EkfError, LandmarkEstimate};
use crate::geometry::{Pose2, wrap_angle};
use crate::scenario::{DistanceSource, Leg, Scenario};
use crate::sim::{TrueRobot, scan};
use crate::world::{MotionNoise, Observation, SensorParams};
pub use backend::{BackendError, SlamBackend};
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
    /// Factor on the sensor-noise variance `R` the *filter* assumes (1 = matched to the
    /// truth). With the power checks of the consistency tests, a filter with `R` too small
    /// or too large must be caught.
    pub filter_sensor_noise_scale: f64,
    /// Factor on the variance of the *true* motion and sensor noise (1 = the scenario's noise,
    /// 0 = a noise-free world in which the filter still assumes the scenario's noise). With 0
    /// the estimate follows the truth exactly and the filter's covariance is the one a planner
    /// predicts for the same actions.
    pub truth_noise_scale: f64,
    /// Keep a record of every scan (needed for the pose-error figure; costs memory).
    pub record_scans: bool,
    /// Beacons whose landmark estimates every scan record carries (in
    /// [`ScanRecord::landmarks`]; only with `record_scans`). Default none.
    pub record_beacons: Vec<usize>,
    /// Keep every scan's observations (range and bearing to each beacon seen) in
    /// [`ScanRecord::returns`] (only with `record_scans`; for recordings such as MCAP).
    /// Default off.
    pub record_returns: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            seed: 1,
            filter_noise_scale: 1.0,
            filter_sensor_noise_scale: 1.0,
            truth_noise_scale: 1.0,
            record_scans: true,
            record_beacons: Vec::new(),
            record_returns: false,
        }
    }
}

impl RunOptions {
    /// The options of one simulated run with the noise of `seed`: the defaults or, when the
    /// run is `exported` (as an MCAP recording or a ROS 2 bag), recording everything
    /// ([`Self::recording_everything`]).
    pub fn simulate(scenario: &Scenario, seed: u64, exported: bool) -> Self {
        if exported {
            Self::recording_everything(scenario, seed)
        } else {
            Self {
                seed,
                ..Self::default()
            }
        }
    }

    /// The options of a run recorded for export (the MCAP recording and the ROS 2 bag): every
    /// scan, every beacon's estimate and every return, with the noise of `seed`.
    pub fn recording_everything(scenario: &Scenario, seed: u64) -> Self {
        Self {
            seed,
            record_scans: true,
            record_beacons: (0..scenario.world.beacons.len()).collect(),
            record_returns: true,
            ..Self::default()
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
        "step {step}: controller chose `{action}`, which is not allowed while facing {heading}"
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
    /// The filter's covariance stopped being a covariance (non-finite or negative variance).
    #[error(
        "EKF diverged at t = {time_s:.1} s: {what}; likely cause: process or sensor noise, or a speed, far outside what the filter can represent (check robot.sigma_*, sensor.sigma_* and the actions' speeds)"
    )]
    FilterDiverged {
        /// Simulated time (s).
        time_s: f64,
        /// What was found.
        what: String,
    },
    /// The filter failed.
    #[error("EKF failed at t = {time_s:.1} s: {source}")]
    Filter {
        /// Simulated time (s).
        time_s: f64,
        /// The filter's error.
        source: EkfError,
    },
    /// The smoother failed.
    #[error("smoother failed at t = {time_s:.1} s: {source}")]
    Smoother {
        /// Simulated time (s).
        time_s: f64,
        /// The smoother's error.
        source: crate::smoother::SmootherError,
    },
    /// A leg's piece of the path could not be made (a leg of no length).
    #[error("leg {leg}: {source}")]
    Leg {
        /// Index of the leg.
        leg: usize,
        /// Why the piece is no path.
        source: crate::geometry::PolylineError,
    },
    /// The filter's map grew past [`MAX_LANDMARKS`].
    #[error(
        "at t = {time_s:.1} s the filter's map holds {count} landmarks, more than the limit of {limit} (tomslam::mission::MAX_LANDMARKS); with nearest-neighbour association a tight sensor.gate_chi2 starts new landmarks for beacons already mapped"
    )]
    TooManyLandmarks {
        /// Simulated time (s).
        time_s: f64,
        /// Landmarks in the state.
        count: usize,
        /// The limit.
        limit: usize,
    },
}

/// Largest number of landmarks in the filter's state: twice the most beacons a scenario may
/// have ([`crate::scenario::MAX_BEACONS`]); only nearest-neighbour association can map a
/// beacon more than once.
pub const MAX_LANDMARKS: usize = 2 * crate::scenario::MAX_BEACONS;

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
    /// The leg of a mission with waypoints (`None` without), whose stop `d_m` is measured to.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub leg: Option<usize>,
    /// What decided the step's action when the controller says ([`Controller::decided_by`]):
    /// `recovery` for a DP law without an action at `(p, d)`, `fallback` for the planner's
    /// rotation rule, `new ground` for the new-ground law of two regime laws.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub decided_by: Option<String>,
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
    /// The estimates of the mapped landmarks labelled with one of
    /// [`RunOptions::record_beacons`], in state order (empty unless asked for).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub landmarks: Vec<LandmarkEstimate>,
    /// The scan's observations as measured (empty unless [`RunOptions::record_returns`]).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub returns: Vec<Observation>,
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
    /// Rotations before the first drive: turns on the spot at the start.
    pub rotations_at_start: usize,
    /// Backward drives among them (after a rotation, back towards the start): the turn-backs
    /// of the paper's premise.
    pub backward_steps: usize,
    /// Largest `p_k` at a decision step.
    pub max_p: f64,
    /// Largest `p` over all scans (between decision steps).
    pub max_p_scan: f64,
    /// Decision steps with `p_k > δ`.
    pub steps_over_delta: usize,
    /// The bound `δ`.
    pub delta: f64,
    /// Distance left at the end (m): to the last leg's stop reached for, with waypoints.
    pub final_d_m: f64,
    /// Per leg started, for a mission with waypoints (empty without).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub legs: Vec<LegSummary>,
    /// How many decision steps each [`StepRecord::decided_by`] note decided (empty when the
    /// controller gives none).
    #[serde(skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub decided_by: std::collections::BTreeMap<String, usize>,
}

impl MissionSummary {
    /// Decision steps decided by `note` ([`StepRecord::decided_by`]).
    pub fn decided_by(&self, note: &str) -> usize {
        self.decided_by.get(note).copied().unwrap_or(0)
    }
}

/// The times and error bounds of one leg of a mission with waypoints.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LegSummary {
    /// Index of the leg (0 from the path's start).
    pub leg: usize,
    /// Length of the leg, its `d0` (m).
    pub d0_m: f64,
    /// Whether the leg's stop was reached.
    pub reached: bool,
    /// Time the leg started (s).
    pub start_time_s: f64,
    /// Time the stop was reached, or the run stopped (s).
    pub end_time_s: f64,
    /// `end_time_s − start_time_s` (s).
    pub duration_s: f64,
    /// `p` at the leg's start.
    pub start_p: f64,
    /// `p` at the end: at the stop if reached (the next leg's `start_p`).
    pub end_p: f64,
    /// Largest `p` at a decision step of the leg, its end included.
    pub max_p: f64,
    /// Decision steps taken in the leg.
    pub steps: usize,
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

/// The state of one closed-loop run between decision steps.
#[derive(Clone)]
struct Loop<'a> {
    scenario: &'a Scenario,
    options: &'a RunOptions,
    truth_noise: MotionNoise,
    truth_sensor: SensorParams,
    filter_noise: MotionNoise,
    filter_sensor: SensorParams,
    motion_rng: ChaCha8Rng,
    sensor_rng: ChaCha8Rng,
    robot: TrueRobot,
    slam: SlamBackend,
    /// Integration steps of `dt` since the start.
    tick: u64,
    scan_every: u64,
    /// Which observations the filter fuses ([`crate::ekf::gate`]).
    gate_threshold: GateThreshold,
    gate: FusionGate,
    heading: Heading,
    /// Commanded distance to the current leg's stop (m).
    d_commanded: f64,
    /// The mission's legs (one without waypoints) and the current one.
    legs: Vec<Leg>,
    leg: usize,
    steps: Vec<StepRecord>,
    scans: Vec<ScanRecord>,
    max_p_scan: f64,
}

impl<'a> Loop<'a> {
    fn new(scenario: &'a Scenario, options: &'a RunOptions) -> Self {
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

    fn time_s(&self) -> f64 {
        self.tick as f64 * self.scenario.robot.dt_s
    }

    /// One scan of the true world, fused by the filter (the observations the gate admits).
    fn scan(&mut self) -> Result<(), MissionError> {
        let s = self.scenario;
        let time_s = self.time_s();
        let obs = scan(
            &s.world,
            &self.robot.pose,
            &self.truth_sensor,
            &mut self.sensor_rng,
        );
        let fused = self.gate.select(&self.gate_threshold, &obs);
        // For the ideal EKF (a simulation-only reference): the true pose at the scan.
        if self.slam.wants_truth() {
            self.slam.set_true_pose(self.robot.pose);
        }
        let report = self
            .slam
            .update(&fused, &self.filter_sensor, s.association)
            .map_err(|e| backend_error(time_s, e))?;
        if self.slam.landmark_count() > MAX_LANDMARKS {
            return Err(MissionError::TooManyLandmarks {
                time_s,
                count: self.slam.landmark_count(),
                limit: MAX_LANDMARKS,
            });
        }
        self.check_health()?;
        self.max_p_scan = self.max_p_scan.max(self.slam.error_bound(s.task.metric));
        if self.options.record_scans {
            self.scans.push(ScanRecord {
                time_s,
                truth: self.robot.pose,
                estimate: self.slam.pose(),
                pose_cov: pose_cov_entries(&self.slam.pose_covariance()),
                observed: report.observed,
                mean_nis: report.mean_nis,
                landmarks: self.recorded_landmarks(),
                returns: if self.options.record_returns {
                    obs
                } else {
                    Vec::new()
                },
            });
        }
        Ok(())
    }

    /// Fails if the covariance has a non-finite entry on its diagonal or in `P_rr`, or a negative
    /// variance: from then on nothing the filter reports would mean anything.
    fn check_health(&self) -> Result<(), MissionError> {
        let p = self.slam.variances();
        let bad = |what: String| MissionError::FilterDiverged {
            time_s: self.time_s(),
            what,
        };
        if let Some((i, v)) = p
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
        {
            return Err(bad(format!("variance P[{i},{i}] = {v}")));
        }
        if self.slam.pose_covariance().iter().any(|x| !x.is_finite()) {
            return Err(bad(
                "the pose covariance P_rr has a non-finite entry".to_owned()
            ));
        }
        if !self.slam.pose().to_vector().iter().all(|x| x.is_finite()) {
            return Err(bad("the pose estimate is not finite".to_owned()));
        }
        Ok(())
    }

    /// The landmarks [`RunOptions::record_beacons`] asks for.
    fn recorded_landmarks(&self) -> Vec<LandmarkEstimate> {
        let wanted = &self.options.record_beacons;
        if wanted.is_empty() {
            return Vec::new();
        }
        self.slam
            .landmarks()
            .into_iter()
            .filter(|l| l.beacon.is_some_and(|b| wanted.contains(&b)))
            .collect()
    }

    /// The record of the current decision step (no action yet).
    fn record(&self) -> StepRecord {
        let s = self.scenario;
        let d_m = match s.task.distance {
            DistanceSource::Commanded => self.d_commanded,
            DistanceSource::Estimated if s.has_waypoints() => {
                let leg = self.current_leg();
                (leg.end_s_m - s.path.project(self.slam.pose().position())).min(leg.d0_m())
            }
            DistanceSource::Estimated => s.d0_m() - s.path.project(self.slam.pose().position()),
        };
        StepRecord {
            step: self.steps.len(),
            time_s: self.time_s(),
            action: String::new(),
            d_m,
            p: self.slam.error_bound(s.task.metric),
            heading: self.heading,
            truth: self.robot.pose,
            estimate: self.slam.pose(),
            pose_cov: pose_cov_entries(&self.slam.pose_covariance()),
            leg: s.has_waypoints().then_some(self.leg),
            decided_by: None,
        }
    }

    /// The current leg.
    fn current_leg(&self) -> Leg {
        self.legs.get(self.leg).copied().unwrap_or(Leg {
            index: 0,
            start_s_m: 0.0,
            end_s_m: self.scenario.d0_m(),
        })
    }

    /// Whether a leg follows the current one.
    fn leg_follows(&self) -> bool {
        self.leg + 1 < self.legs.len()
    }

    /// Starts the next leg: the commanded distance is its length less the overshoot of the
    /// drive that reached the current leg's stop.
    fn next_leg(&mut self) {
        self.leg += 1;
        let d0 = self.current_leg().d0_m();
        self.d_commanded = d0 + self.d_commanded.min(0.0);
    }

    /// Tells `controller` that the current leg starts (a mission with waypoints only).
    fn start_leg(&self, controller: &mut dyn Controller) -> Result<(), MissionError> {
        let leg = self.current_leg();
        let scenario = self
            .scenario
            .leg_scenario(&leg)
            .map_err(|source| MissionError::Leg {
                leg: leg.index,
                source,
            })?;
        controller.start_leg(&LegStart {
            leg,
            legs: self.legs.len(),
            scenario: std::sync::Arc::new(scenario),
        });
        Ok(())
    }

    /// Asks the controller for an action and checks it; `Ok(Err(reason))` if it stopped.
    fn decide(
        &self,
        controller: &mut dyn Controller,
        record: &StepRecord,
    ) -> Result<Result<usize, String>, MissionError> {
        let s = self.scenario;
        let filter = self
            .slam
            .filter(s.filter.jacobians)
            .map_err(|e| backend_error(record.time_s, e))?;
        let ctx = DecisionContext {
            step: record.step,
            time_s: record.time_s,
            p: record.p,
            d_m: record.d_m,
            d0_m: self.current_leg().d0_m(),
            leg: self.leg,
            heading: self.heading,
            delta: s.task.delta,
            actions: &s.actions,
            filter: &filter,
            gate: &self.gate,
        };
        let index = match controller.choose(&ctx) {
            Ok(i) => i,
            Err(e) => return Ok(Err(e.to_string())),
        };
        let action = s.actions.get(index).ok_or(MissionError::NoSuchAction {
            step: record.step,
            index,
            count: s.actions.len(),
        })?;
        if !action.allowed(self.heading) {
            return Err(MissionError::InadmissibleAction {
                step: record.step,
                action: action.name.clone(),
                heading: self.heading,
            });
        }
        Ok(Ok(index))
    }

    /// Runs one action to its end (`Ok(true)`) or until the time limit passes part way through
    /// it (`Ok(false)`): truth and filter move every `dt`, a scan every period.
    fn execute(&mut self, index: usize) -> Result<bool, MissionError> {
        let s = self.scenario;
        let dt = s.robot.dt_s;
        let action = &s.actions[index];
        let (v, w_nominal) = action.velocity();
        let n_ticks = (action.duration_s / dt).round().max(1.0) as u64;
        // With waypoints, the ticks a backward drive makes before it would pass the leg's
        // start; it stands still for the rest (see the module doc).
        let room = if s.has_waypoints() && matches!(action.motion, Motion::Backward { .. }) {
            let per_tick = action.delta_d_m() / n_ticks as f64;
            let d0 = self.current_leg().d0_m();
            (0..=n_ticks)
                .take_while(|&k| self.d_commanded + per_tick * k as f64 <= d0 + 1e-9)
                .last()
                .unwrap_or(0)
        } else {
            n_ticks
        };
        for done in 0..n_ticks {
            if self.time_s() >= s.task.time_limit_s {
                // Stopped part way: the commanded distance covers the part driven.
                self.d_commanded += action.delta_d_m() * done.min(room) as f64 / n_ticks as f64;
                return Ok(false);
            }
            let stopped = done >= room;
            let (v, w) = if stopped {
                (0.0, 0.0)
            } else if action.is_rotation() {
                (v, w_nominal)
            } else {
                (v, steer(s, &self.slam.pose(), self.heading))
            };
            let before = self.robot.pose;
            self.robot
                .step(v, w, dt, &self.truth_noise, &mut self.motion_rng);
            // For the ideal EKF: the true pose the step started from.
            if self.slam.wants_truth() {
                self.slam.set_true_pose(before);
            }
            self.slam.predict(v, w, dt, &self.filter_noise);
            self.gate.advance(&self.gate_threshold, v, w, dt);
            self.tick += 1;
            if self.tick.is_multiple_of(self.scan_every) {
                self.scan()?;
            }
        }
        self.check_health()?;
        if room < n_ticks {
            self.d_commanded += action.delta_d_m() * room as f64 / n_ticks as f64;
        } else {
            self.d_commanded += action.delta_d_m();
        }
        self.heading = action.heading_after(self.heading);
        Ok(true)
    }

    /// The log, once the loop has ended with `outcome` (at least one step recorded).
    fn finish(self, controller: &dyn Controller, outcome: Outcome) -> MissionLog {
        let s = self.scenario;
        let delta = s.task.delta;
        let (final_time_s, final_d_m) = self
            .steps
            .last()
            .map_or((0.0, s.d0_m()), |l| (l.time_s, l.d_m));
        let decided = &self.steps[..self.steps.len().saturating_sub(1)];
        let motion = |name: &str| s.action_index(name).map(|i| &s.actions[i]);
        let count = |records: &[StepRecord], kind: fn(&Action) -> bool| {
            records
                .iter()
                .filter(|r| motion(&r.action).is_some_and(kind))
                .count()
        };
        let reached = outcome == Outcome::Reached;
        let legs = if s.has_waypoints() {
            leg_summaries(&self.steps, &self.legs, reached)
        } else {
            Vec::new()
        };
        let summary = MissionSummary {
            controller: controller.name(),
            seed: self.options.seed,
            reached: outcome == Outcome::Reached,
            outcome,
            time_s: final_time_s,
            steps: decided.len(),
            rotations: count(decided, Action::is_rotation),
            rotations_at_start: count(
                decided
                    .iter()
                    .position(|r| motion(&r.action).is_some_and(|a| !a.is_rotation()))
                    .map_or(decided, |first| &decided[..first]),
                Action::is_rotation,
            ),
            backward_steps: count(decided, |a| matches!(a.motion, Motion::Backward { .. })),
            max_p: self.steps.iter().map(|r| r.p).fold(0.0, f64::max),
            max_p_scan: self.max_p_scan,
            steps_over_delta: self.steps.iter().filter(|r| r.p > delta).count(),
            delta,
            final_d_m,
            legs,
            decided_by: decided.iter().filter_map(|r| r.decided_by.clone()).fold(
                Default::default(),
                |mut m, note| {
                    *m.entry(note).or_default() += 1;
                    m
                },
            ),
        };
        MissionLog {
            landmarks: self.slam.landmarks(),
            steps: self.steps,
            scans: self.scans,
            summary,
        }
    }
}

/// The summaries of the legs started, from the step records (each with its leg): a leg ends
/// at the first record of the next one, the last leg started at the final record.
fn leg_summaries(steps: &[StepRecord], legs: &[Leg], reached: bool) -> Vec<LegSummary> {
    let mut out: Vec<LegSummary> = Vec::new();
    for (i, r) in steps.iter().enumerate() {
        let Some(k) = r.leg else { continue };
        // A leg starts here; legs a drive passed whole start and end here too.
        let first = out.last().map_or(0, |l| l.leg + 1);
        for leg in first..=k {
            out.push(LegSummary {
                leg,
                d0_m: legs.get(leg).map_or(0.0, Leg::d0_m),
                reached: false,
                start_time_s: r.time_s,
                end_time_s: r.time_s,
                duration_s: 0.0,
                start_p: r.p,
                end_p: r.p,
                max_p: r.p,
                steps: 0,
            });
        }
        if let Some(l) = out.last_mut() {
            l.end_time_s = r.time_s;
            l.end_p = r.p;
            l.max_p = l.max_p.max(r.p);
            // The final record has no action.
            if i + 1 < steps.len() {
                l.steps += 1;
            }
        }
    }
    // Each leg before the last ends where the next starts.
    for k in 1..out.len() {
        let (time_s, p) = (out[k].start_time_s, out[k].start_p);
        let l = &mut out[k - 1];
        l.reached = true;
        l.end_time_s = time_s;
        l.end_p = p;
        l.max_p = l.max_p.max(p);
    }
    if let Some(l) = out.last_mut() {
        l.reached = reached;
    }
    for l in &mut out {
        l.duration_s = l.end_time_s - l.start_time_s;
    }
    out
}

/// The mission's error for a back end's error at `time_s`.
fn backend_error(time_s: f64, e: BackendError) -> MissionError {
    match e {
        BackendError::Ekf(source) => MissionError::Filter { time_s, source },
        BackendError::Smoother(source) => MissionError::Smoother { time_s, source },
    }
}

/// Runs one mission of `controller` in `scenario`.
pub fn run_mission(
    scenario: &Scenario,
    controller: &mut dyn Controller,
    options: &RunOptions,
) -> Result<MissionLog, MissionError> {
    run_mission_with_progress(scenario, controller, options, &crate::progress::Silent)
}

/// [`run_mission`], reporting simulated seconds (of the time limit) to `progress` after every
/// decision step.
pub fn run_mission_with_progress(
    scenario: &Scenario,
    controller: &mut dyn Controller,
    options: &RunOptions,
    progress: &dyn crate::progress::Progress,
) -> Result<MissionLog, MissionError> {
    controller.reset();
    let mut run = Loop::new(scenario, options);
    run.scan()?;
    if scenario.has_waypoints() {
        run.start_leg(controller)?;
    }
    // Whole simulated seconds reported so far.
    progress.stage("simulated s", scenario.task.time_limit_s.ceil() as u64);
    let mut reported = 0_u64;
    let outcome = loop {
        let now = run.time_s().floor() as u64;
        progress.advance(now.saturating_sub(reported));
        reported = reported.max(now);
        let mut record = run.record();
        // A stop reached ends its leg: this decision step is the next leg's first.
        while record.d_m <= 1e-9 && run.leg_follows() {
            run.next_leg();
            run.start_leg(controller)?;
            record = run.record();
        }
        if record.d_m <= 1e-9 {
            run.steps.push(record);
            break Outcome::Reached;
        }
        if record.time_s >= scenario.task.time_limit_s {
            run.steps.push(record);
            break Outcome::TimeLimit;
        }
        let index = match run.decide(controller, &record)? {
            Ok(i) => i,
            Err(reason) => {
                run.steps.push(record);
                break Outcome::ControllerStopped { reason };
            }
        };
        record.action = scenario.actions[index].name.clone();
        record.decided_by = controller.decided_by().map(str::to_owned);
        run.steps.push(record);
        if !run.execute(index)? {
            run.steps.push(run.record());
            break Outcome::TimeLimit;
        }
    };
    Ok(run.finish(controller, outcome))
}

mod backend;
pub mod consistency;
pub mod continuation;
pub use continuation::{Continuation, ResumePoint};
pub mod monte_carlo;
