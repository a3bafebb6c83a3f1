//! Running one mission: the closed loop from the first scan to the destination, the time
//! limit or the controller's stop.

use super::{Loop, MissionError, MissionLog, Outcome, RunOptions};
use crate::control::Controller;
use crate::scenario::Scenario;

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
