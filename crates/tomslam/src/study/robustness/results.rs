//! What the sweep found: per point and controller, and the whole sweep.

use super::{Perturbation, RobustnessConfig, TimeRatio};
use crate::mission::monte_carlo::MonteCarloStats;
use serde::Serialize;

/// One controller's closed-loop results at a point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PointStats {
    /// Seeds run.
    pub runs: usize,
    /// Seeds that reached the destination.
    pub reached: usize,
    /// Mean time over the seeds that reached (s; 0 when none did).
    pub time_mean_s: f64,
    /// Its standard deviation (s).
    pub time_std_s: f64,
    /// Decision steps with `p > δ`, over all seeds.
    pub steps_over_delta: usize,
    /// Share of all decision steps with `p > δ`.
    pub share_steps_over_delta: f64,
    /// Largest `p` at a decision step.
    pub max_p: f64,
    /// Time to the destination per seed, in seed order (s; `None` where it did not reach).
    pub times_s: Vec<Option<f64>>,
    /// Backward drives per run, the turn-backs of the paper's premise.
    pub backward_per_run: f64,
    /// Rotations per run.
    pub rotations_per_run: f64,
    /// Rotations per run made on the spot at the start, before the first drive.
    pub rotations_at_start_per_run: f64,
}

impl From<&MonteCarloStats> for PointStats {
    fn from(s: &MonteCarloStats) -> Self {
        Self {
            runs: s.runs,
            reached: s.reached,
            time_mean_s: if s.reached > 0 { s.time_mean_s } else { 0.0 },
            time_std_s: if s.reached > 0 { s.time_std_s } else { 0.0 },
            steps_over_delta: s.summaries.iter().map(|m| m.steps_over_delta).sum(),
            share_steps_over_delta: s.share_steps_over_delta,
            max_p: s.max_p,
            times_s: s
                .summaries
                .iter()
                .map(|m| m.reached.then_some(m.time_s))
                .collect(),
            backward_per_run: s.per_run(|m| m.backward_steps),
            rotations_per_run: s.per_run(|m| m.rotations),
            rotations_at_start_per_run: s.per_run(|m| m.rotations_at_start),
        }
    }
}

/// The result at one point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobustnessPoint {
    /// What was perturbed.
    pub perturbation: Perturbation,
    /// Its label.
    pub label: String,
    /// Whether the DP on the fitted model has a law from the start.
    pub law_from_start: bool,
    /// Its certified bracket on the time from the start, `[lower, upper]` (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub certified_s: Option<[f64; 2]>,
    /// Why there is no law from the start, if there is none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub no_law: Option<String>,
    /// With the fit's floor lowered to [`RobustnessConfig::floor_check`]: whether that
    /// model has a law from the start (`None`: not checked).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub law_with_low_floor: Option<bool>,
    /// The DP law in the closed loop (when it has a law from the start).
    pub dp: Option<PointStats>,
    /// The paper's heuristic in the closed loop, same seeds (when the scenario has its
    /// actions).
    pub heuristic: Option<PointStats>,
    /// Why the heuristic did not run, if it did not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heuristic_skipped: Option<String>,
    /// The DP law's mean time over the heuristic's on the seeds both reached, with its
    /// interval: from the paired bootstrap over seeds ([`paired_time_ratio`]), or with
    /// several collections the crossed one over laws and seeds ([`crossed_time_ratio`]).
    /// `None` when fewer than two seeds have both times.
    ///
    /// [`paired_time_ratio`]: super::paired_time_ratio
    /// [`crossed_time_ratio`]: super::crossed_time_ratio
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_ratio: Option<TimeRatio>,
    /// Whether the point holds: a law from the start, every seed reached, no decision step
    /// over `δ`, and a mean time no longer than the heuristic's (with several collections:
    /// a law from the start at every one, and the DP statistics over all their runs).
    pub holds: bool,
    /// Each collection's own result, when the sweep has more than one per point (empty
    /// otherwise; [`Self::dp`] then pools all of them, collection by collection).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub collections: Vec<CollectionResult>,
    /// The hysteresis sweep at this point, with [`RobustnessConfig::hysteresis_sweep`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub best_hysteresis: Option<SweepBaseline>,
    /// The covariance planner at this point, with [`RobustnessConfig::planner`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planner: Option<PlannerPoint>,
    /// The DP laws after a standing start, with [`RobustnessConfig::standing_start`] > 0 and
    /// a law from the start.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dp_standing_start: Option<StandingStartPoint>,
}

/// The DP laws of a point after a standing start, pooled over the collections as
/// [`RobustnessPoint::dp`] is.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StandingStartPoint {
    /// Rotations on the spot before the law takes over.
    pub rotations: usize,
    /// The closed-loop results.
    pub stats: PointStats,
    /// Its mean time over the heuristic's, as [`RobustnessPoint::time_ratio`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_ratio: Option<TimeRatio>,
    /// Whether it meets the point's target: every seed reached, no decision step over `δ`,
    /// and no slower than the heuristic.
    pub holds: bool,
}

/// The covariance planner at a point of the sweep, on the point's seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlannerPoint {
    /// Its closed-loop results (`None` when it could not run, with the reason in
    /// [`Self::skipped`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stats: Option<PointStats>,
    /// Why it did not run, if it did not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub skipped: Option<String>,
    /// The DP law's mean time over the planner's, as [`RobustnessPoint::time_ratio`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dp_ratio: Option<TimeRatio>,
}

/// The hysteresis sweep at a point: how many settings ran, and the fastest that stayed
/// within `δ`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepBaseline {
    /// Settings of the sweep run at the point.
    pub settings: usize,
    /// Settings that reached on every seed with no decision step over `δ`.
    pub within_delta: usize,
    /// The fastest of those, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub best: Option<BestHysteresis>,
}

/// The fastest setting of a point's hysteresis sweep within `δ` on the sweep's training seeds,
/// run again on the point's seeds for its per-seed times.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BestHysteresis {
    /// Driving speed (m/s).
    pub speed_m_per_s: f64,
    /// Rotate back above this `p`.
    pub upper: f64,
    /// Forward again at this `p`.
    pub lower: f64,
    /// Its closed-loop results.
    pub stats: PointStats,
    /// The DP law's mean time over this setting's, as [`RobustnessPoint::time_ratio`]
    /// (paired over seeds, or crossed over laws and seeds); `None` without a law or with
    /// fewer than two common seeds. The setting was picked on the sweep's training seeds, not
    /// on these.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dp_ratio: Option<TimeRatio>,
}

/// One collection's fit and law at a point of a sweep with several collections per point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CollectionResult {
    /// Base seed of the collection.
    pub seed: u64,
    /// Its certified bracket on the time from the start, `[lower, upper]` (s), when the DP on
    /// its fit has a law from the start.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub certified_s: Option<[f64; 2]>,
    /// Its law in the closed loop.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dp: Option<PointStats>,
    /// Its law's mean time over the heuristic's, on the seeds both reached.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_ratio: Option<f64>,
}

/// The whole sweep, as written to `robustness.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Robustness {
    /// The base scenario's name.
    pub scenario: String,
    /// The settings.
    pub config: RobustnessConfig,
    /// One result per point, nominal first.
    pub points: Vec<RobustnessPoint>,
}

impl Robustness {
    /// Points that hold, out of all.
    pub fn held(&self) -> (usize, usize) {
        let held = self.points.iter().filter(|p| p.holds).count();
        (held, self.points.len())
    }
}
