//! What a run produces: how it ended, the records of decision steps and scans, the
//! summaries of the run and of its legs, and the log that holds them.

use crate::action::Heading;
use crate::ekf::LandmarkEstimate;
use crate::geometry::Pose2;
use crate::world::Observation;
use nalgebra::Matrix3;
use serde::Serialize;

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
    ///
    /// [`Controller::decided_by`]: crate::control::Controller::decided_by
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
    ///
    /// [`RunOptions::record_beacons`]: crate::mission::RunOptions::record_beacons
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub landmarks: Vec<LandmarkEstimate>,
    /// The scan's observations as measured (empty unless [`RunOptions::record_returns`]).
    ///
    /// [`RunOptions::record_returns`]: crate::mission::RunOptions::record_returns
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
    ///
    /// [`RunOptions::record_scans`]: crate::mission::RunOptions::record_scans
    pub scans: Vec<ScanRecord>,
    /// The final map.
    pub landmarks: Vec<LandmarkEstimate>,
    /// Summary.
    pub summary: MissionSummary,
}
