//! Driving in the closed loop: the path-following turn rate and one action run tick by tick.

use super::{Loop, MissionError};
use crate::action::{Heading, Motion};
use crate::geometry::{Pose2, wrap_angle};
use crate::scenario::Scenario;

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

impl<'a> Loop<'a> {
    /// Runs one action to its end (`Ok(true)`) or until the time limit passes part way through
    /// it (`Ok(false)`): truth and filter move every `dt`, a scan every period.
    pub(super) fn execute(&mut self, index: usize) -> Result<bool, MissionError> {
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
}
