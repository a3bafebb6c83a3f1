//! The end of a run: its log, with the summary of the run and of each leg started.

use super::{LegSummary, Loop, MissionLog, MissionSummary, Outcome, StepRecord};
use crate::action::{Action, Motion};
use crate::control::Controller;
use crate::scenario::Leg;

impl<'a> Loop<'a> {
    /// The log, once the loop has ended with `outcome` (at least one step recorded).
    pub(super) fn finish(self, controller: &dyn Controller, outcome: Outcome) -> MissionLog {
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
