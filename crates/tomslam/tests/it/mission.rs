//! Closed-loop runner: outcomes, admissibility, determinism.

use tomslam::action::Heading;
use tomslam::control::{
    ControlError, Controller, DecisionContext, Hysteresis, Script, StandingStart,
};
use tomslam::mission::{MissionError, Outcome, RunOptions, run_mission};
use tomslam::report::mission::steps_csv;
use tomslam::scenario::Scenario;

fn opts(seed: u64) -> RunOptions {
    RunOptions {
        seed,
        ..RunOptions::default()
    }
}

#[test]
fn paper_heuristic_reaches_the_destination() {
    let s = Scenario::corridor();
    for seed in 1..=3 {
        let mut c = Hysteresis::paper(&s.actions).unwrap();
        let log = run_mission(&s, &mut c, &opts(seed)).unwrap();
        assert!(log.summary.reached, "seed {seed}: {:?}", log.summary);
        assert_eq!(log.summary.outcome, Outcome::Reached);
        assert!(log.summary.final_d_m <= 0.0);
        assert!(log.summary.time_s < s.task.time_limit_s);
        // The log is consistent: times increase, d follows eq. (11).
        for w in log.steps.windows(2) {
            assert!(w[1].time_s > w[0].time_s);
            let a = &s.actions[s.action_index(&w[0].action).unwrap()];
            assert!((w[1].d_m - (w[0].d_m + a.delta_d_m())).abs() < 1e-9);
            assert_eq!(w[1].heading, a.heading_after(w[0].heading));
        }
        assert!(log.scans.len() as f64 >= log.summary.time_s / s.sensor.period_s - 1.0);
    }
}

#[test]
fn same_seed_same_bytes_other_seed_other_bytes() {
    let s = Scenario::corridor();
    let run = |seed| {
        let mut c = Hysteresis::paper(&s.actions).unwrap();
        steps_csv(&run_mission(&s, &mut c, &opts(seed)).unwrap().steps).unwrap()
    };
    assert_eq!(run(5), run(5));
    assert_ne!(run(5), run(6));
}

#[test]
fn exhausted_script_is_a_failure_not_a_success() {
    let s = Scenario::corridor();
    let mut c = Script::parse("fwd15*2,rotate", &s.actions).unwrap();
    let log = run_mission(&s, &mut c, &opts(1)).unwrap();
    assert!(!log.summary.reached);
    assert!(matches!(
        log.summary.outcome,
        Outcome::ControllerStopped { .. }
    ));
    assert_eq!(log.summary.steps, 3);
    assert_eq!(log.summary.rotations, 1);
    assert_eq!(log.steps.last().unwrap().heading, Heading::TowardStart);
}

#[test]
fn the_summary_counts_turns_on_the_spot_at_the_start_and_backward_drives() {
    let s = Scenario::corridor();
    let spec = "rotate,rotate,fwd15*2,rotate,back15*3,rotate,fwd15";
    let mut c = Script::parse(spec, &s.actions).unwrap();
    let m = run_mission(&s, &mut c, &opts(1)).unwrap().summary;
    assert_eq!(m.steps, 10);
    assert_eq!(m.rotations, 4);
    assert_eq!(m.rotations_at_start, 2);
    assert_eq!(m.backward_steps, 3);
    // Only turns: every rotation is at the start. Only drives: none is.
    let mut turns = Script::parse("rotate*3", &s.actions).unwrap();
    let m = run_mission(&s, &mut turns, &opts(1)).unwrap().summary;
    assert_eq!(
        (m.rotations, m.rotations_at_start, m.backward_steps),
        (3, 3, 0)
    );
    let mut drives = Script::parse("fwd15*2,rotate,back15", &s.actions).unwrap();
    let m = run_mission(&s, &mut drives, &opts(1)).unwrap().summary;
    assert_eq!(
        (m.rotations, m.rotations_at_start, m.backward_steps),
        (1, 0, 1)
    );
}

#[test]
fn a_standing_start_turns_on_the_spot_then_hands_over_and_starts_again_on_reset() {
    let s = Scenario::corridor();
    let inner = Script::parse("fwd15*2", &s.actions).unwrap();
    let mut c = StandingStart::new(Box::new(inner), &s.actions, 2).unwrap();
    assert!(
        c.name().ends_with(", after 2 rotations at the start"),
        "{}",
        c.name()
    );
    let log = run_mission(&s, &mut c, &opts(1)).unwrap();
    let actions: Vec<&str> = log.steps.iter().map(|r| r.action.as_str()).collect();
    assert_eq!(&actions[..4], ["rotate", "rotate", "fwd15", "fwd15"]);
    assert_eq!(log.summary.rotations_at_start, 2);
    // The inner script has run out: the run stops there, as the script alone would.
    assert!(matches!(
        log.summary.outcome,
        Outcome::ControllerStopped { .. }
    ));
    c.reset();
    let again = run_mission(&s, &mut c, &opts(1)).unwrap();
    assert_eq!(
        steps_csv(&again.steps).unwrap(),
        steps_csv(&log.steps).unwrap()
    );
    // Without a rotation in the action set there is no standing start.
    let drives: Vec<_> = s
        .actions
        .iter()
        .filter(|a| !a.is_rotation())
        .cloned()
        .collect();
    let inner = Script::parse("fwd15", &drives).unwrap();
    assert!(matches!(
        StandingStart::new(Box::new(inner), &drives, 2),
        Err(ControlError::UnknownAction { .. })
    ));
}

#[test]
fn time_limit_is_reported_as_failure() {
    let mut s = Scenario::corridor();
    s.task.time_limit_s = 100.0;
    let mut c = Hysteresis::paper(&s.actions).unwrap();
    let log = run_mission(&s, &mut c, &opts(1)).unwrap();
    assert_eq!(log.summary.outcome, Outcome::TimeLimit);
    assert!(!log.summary.reached);
}

struct Stubborn;
impl Controller for Stubborn {
    fn name(&self) -> String {
        "always back15".into()
    }
    fn choose(&mut self, ctx: &DecisionContext<'_>) -> Result<usize, ControlError> {
        Ok(ctx.actions.iter().position(|a| a.name == "back15").unwrap())
    }
}

#[test]
fn inadmissible_action_is_an_error() {
    let s = Scenario::corridor();
    let err = run_mission(&s, &mut Stubborn, &opts(1)).unwrap_err();
    assert!(
        matches!(err, MissionError::InadmissibleAction { step: 0, .. }),
        "{err}"
    );
}

#[test]
fn script_rejects_unknown_names() {
    let s = Scenario::corridor();
    let e = Script::parse("fwd15,jump", &s.actions).unwrap_err();
    assert!(e.to_string().contains("jump"));
    assert!(Script::parse("fwd15*x", &s.actions).is_err());
}

#[test]
fn estimated_distance_option_tracks_the_filter() {
    let mut s = Scenario::corridor();
    s.task.distance = tomslam::scenario::DistanceSource::Estimated;
    let mut c = Hysteresis::paper(&s.actions).unwrap();
    let log = run_mission(&s, &mut c, &opts(2)).unwrap();
    assert!(log.summary.reached);
    for r in &log.steps {
        let d_est = s.d0_m() - s.path.project(r.estimate.position());
        assert!((r.d_m - d_est).abs() < 1e-9);
    }
}

/// Progress counts simulated seconds against the time limit, and reporting it changes nothing.
#[test]
fn progress_counts_simulated_seconds_and_changes_nothing() {
    use std::sync::Mutex;
    #[derive(Default)]
    struct Count(Mutex<(u64, u64)>);
    impl tomslam::progress::Progress for Count {
        fn stage(&self, _: &str, total: u64) {
            self.0.lock().unwrap().0 = total;
        }
        fn advance(&self, units: u64) {
            self.0.lock().unwrap().1 += units;
        }
    }
    let s = Scenario::corridor();
    let script = Script::parse("fwd15*3,rotate,back15", &s.actions).unwrap();
    let count = Count::default();
    let with =
        tomslam::mission::run_mission_with_progress(&s, &mut script.clone(), &opts(4), &count)
            .unwrap();
    let without = run_mission(&s, &mut script.clone(), &opts(4)).unwrap();
    assert_eq!(
        steps_csv(&with.steps).unwrap(),
        steps_csv(&without.steps).unwrap()
    );
    let (total, done) = *count.0.lock().unwrap();
    assert_eq!(total, s.task.time_limit_s.ceil() as u64);
    assert_eq!(
        done,
        with.summary.time_s.floor() as u64,
        "{:?}",
        with.summary
    );
}
