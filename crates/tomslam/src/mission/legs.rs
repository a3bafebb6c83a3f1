//! The legs of a mission with waypoints in the closed loop: the current leg, the next one,
//! and telling the controller that a leg starts.

use super::{Loop, MissionError};
use crate::control::{Controller, LegStart};
use crate::scenario::Leg;

impl<'a> Loop<'a> {
    /// The current leg.
    pub(super) fn current_leg(&self) -> Leg {
        self.legs.get(self.leg).copied().unwrap_or(Leg {
            index: 0,
            start_s_m: 0.0,
            end_s_m: self.scenario.d0_m(),
        })
    }

    /// Whether a leg follows the current one.
    pub(super) fn leg_follows(&self) -> bool {
        self.leg + 1 < self.legs.len()
    }

    /// Starts the next leg: the commanded distance is its length less the overshoot of the
    /// drive that reached the current leg's stop.
    pub(super) fn next_leg(&mut self) {
        self.leg += 1;
        let d0 = self.current_leg().d0_m();
        self.d_commanded = d0 + self.d_commanded.min(0.0);
    }

    /// Tells `controller` that the current leg starts (a mission with waypoints only).
    pub(super) fn start_leg(&self, controller: &mut dyn Controller) -> Result<(), MissionError> {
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
}
