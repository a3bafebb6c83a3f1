//! A decision step of the closed loop: its record and the controller's checked choice.

use super::{Loop, MissionError, StepRecord, backend_error, pose_cov_entries};
use crate::control::{Controller, DecisionContext};
use crate::scenario::DistanceSource;

impl<'a> Loop<'a> {
    /// The record of the current decision step (no action yet).
    pub(super) fn record(&self) -> StepRecord {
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

    /// Asks the controller for an action and checks it; `Ok(Err(reason))` if it stopped.
    pub(super) fn decide(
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
}
