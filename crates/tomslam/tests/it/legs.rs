//! Missions with waypoints: legs run in sequence with one filter, `d` measured to each leg's
//! stop and never beyond the leg's `d0`, `p` carried over, per-leg times in the summary, and
//! waypoints validated with the field and index named.

use std::sync::Arc;
use tomslam::control::{Controller, Hysteresis, Script};
use tomslam::controllers::ControllerSpec;
use tomslam::dp::Problem;
use tomslam::dp::certified::{SolveOptions, solve_certified};
use tomslam::mission::{MissionLog, RunOptions, run_mission};
use tomslam::model::Model;
use tomslam::report::mission::steps_csv;
use tomslam::scenario::{Scenario, ScenarioConfig, ScenarioError};

/// The corridor with `waypoints` in its `[mission]` table.
fn corridor_with(waypoints: &[[f64; 2]]) -> Result<Scenario, ScenarioError> {
    let mut c = ScenarioConfig::default();
    c.mission.waypoints = waypoints.to_vec();
    c.validate()
}

fn run(s: &Scenario, c: &mut dyn Controller, seed: u64) -> MissionLog {
    let options = RunOptions {
        seed,
        record_scans: false,
        ..RunOptions::default()
    };
    run_mission(s, c, &options).unwrap()
}

/// Every step's `d` lies within its leg, legs follow one another without a gap in time or in
/// `p`, and their durations add up to the mission's time.
fn assert_legs_consistent(s: &Scenario, log: &MissionLog) {
    let legs = s.legs();
    for r in &log.steps {
        let k = r.leg.expect("a mission with waypoints records the leg");
        assert!(
            r.d_m <= legs[k].d0_m() + 1e-9,
            "step {}: d = {} beyond leg {k}'s d0 = {}",
            r.step,
            r.d_m,
            legs[k].d0_m()
        );
    }
    let summary = &log.summary.legs;
    assert!(!summary.is_empty());
    for (k, w) in summary.windows(2).enumerate() {
        assert_eq!(w[0].leg, k);
        assert!(w[0].reached);
        assert_eq!(w[0].end_p, w[1].start_p, "p carries over from leg {k}");
        assert_eq!(w[0].end_time_s, w[1].start_time_s);
        assert!(w[0].max_p >= w[0].start_p.max(w[0].end_p));
    }
    let total: f64 = summary.iter().map(|l| l.duration_s).sum();
    assert!(
        (total - log.summary.time_s).abs() < 1e-6,
        "{total} vs {}",
        log.summary.time_s
    );
    let steps: usize = summary.iter().map(|l| l.steps).sum();
    assert_eq!(steps, log.summary.steps);
    assert_eq!(summary[0].start_time_s, 0.0);
}

/// A forward-only script drives the same trajectory with a waypoint in the middle as without:
/// the legs split at the first decision step at or past the waypoint, `d` in the first leg is
/// the distance left less the second leg's length, and the total time is the same.
#[test]
fn a_waypoint_splits_a_forward_drive_without_changing_it() {
    let plain = Scenario::corridor();
    let split = corridor_with(&[[13.0, 0.0]]).unwrap();
    let legs = split.legs();
    assert_eq!(legs.len(), 2);
    assert!((legs[0].d0_m() - 13.0).abs() < 1e-12 && (legs[1].d0_m() - 13.0).abs() < 1e-12);
    let script = Script::parse("fwd10*1000", &plain.actions).unwrap();
    let a = run(&plain, &mut script.clone(), 3);
    let b = run(&split, &mut script.clone(), 3);
    assert!(a.summary.reached && b.summary.reached);
    assert_eq!(a.summary.time_s, b.summary.time_s);
    assert_eq!(a.steps.len(), b.steps.len());
    let mut first_of_leg_1 = None;
    for (x, y) in a.steps.iter().zip(&b.steps) {
        assert_eq!((x.time_s, &x.action, x.p), (y.time_s, &y.action, y.p));
        assert_eq!((x.truth, x.estimate), (y.truth, y.estimate));
        match y.leg {
            Some(0) => assert!((y.d_m - (x.d_m - 13.0)).abs() < 1e-9, "{} {}", x.d_m, y.d_m),
            Some(1) => {
                first_of_leg_1.get_or_insert(x.time_s);
                assert!((y.d_m - x.d_m).abs() < 1e-9);
            }
            other => panic!("leg {other:?}"),
        }
    }
    // 1.5 m per drive: the 9th drive ends at 13.5 m, past the waypoint.
    let arrival = a
        .steps
        .iter()
        .find(|r| r.d_m <= 13.0 + 1e-9)
        .unwrap()
        .time_s;
    assert_eq!(first_of_leg_1, Some(arrival));
    assert_eq!(arrival, 9.0 * 15.0);
    let l = &b.summary.legs;
    assert_eq!(l.len(), 2);
    assert_eq!((l[0].start_time_s, l[0].end_time_s), (0.0, arrival));
    assert_eq!(
        (l[1].start_time_s, l[1].end_time_s),
        (arrival, a.summary.time_s)
    );
    assert!(l[1].reached);
    assert_legs_consistent(&split, &b);
    // Without waypoints the summary has no legs and the steps no leg.
    assert!(a.summary.legs.is_empty() && a.steps.iter().all(|r| r.leg.is_none()));
}

/// The paper's heuristic drives every leg with `d` within the leg and `p` carried over.
#[test]
fn the_heuristic_drives_every_leg() {
    let s = corridor_with(&[[4.0, 0.0], [6.0, 0.0], [15.0, 0.0]]).unwrap();
    for seed in 1..=2 {
        let mut c = Hysteresis::paper(&s.actions).unwrap();
        let log = run(&s, &mut c, seed);
        assert!(log.summary.reached, "seed {seed}: {:?}", log.summary);
        assert_eq!(log.summary.legs.len(), 4);
        assert!(log.summary.legs[3].reached);
        assert_legs_consistent(&s, &log);
    }
}

/// A backward drive that would pass the leg's start stops there and stands still for the
/// rest of the action; one that starts there only stands still.
#[test]
fn backing_up_stops_at_the_legs_start() {
    let s = corridor_with(&[[3.0, 0.0]]).unwrap();
    // 2.25 m per drive: the second drive overshoots the waypoint by 1.5 m.
    let mut c = Script::parse("fwd15*2,rotate,back15*2,rotate,fwd15*100", &s.actions).unwrap();
    let log = run(&s, &mut c, 2);
    assert!(log.summary.reached);
    assert_legs_consistent(&s, &log);
    let d: Vec<f64> = log.steps.iter().map(|r| r.d_m).collect();
    let legs: Vec<Option<usize>> = log.steps.iter().map(|r| r.leg).collect();
    assert_eq!(&legs[..3], &[Some(0), Some(0), Some(1)]);
    assert!(
        (d[1] - 0.75).abs() < 1e-9 && (d[2] - 21.5).abs() < 1e-9,
        "{d:?}"
    );
    // After the rotation, the first backward drive stops after 1.5 m, at the leg's start.
    assert!((d[4] - 23.0).abs() < 1e-9, "{d:?}");
    assert!((d[5] - 23.0).abs() < 1e-9, "{d:?}");
    // Both last their 15 s.
    assert_eq!(log.steps[5].time_s - log.steps[3].time_s, 30.0);
    let moved = |a: usize, b: usize| {
        let (p, q) = (log.steps[a].truth, log.steps[b].truth);
        (p.x_m - q.x_m).hypot(p.y_m - q.y_m)
    };
    assert!((moved(3, 4) - 1.5).abs() < 0.2, "{}", moved(3, 4));
    assert!(moved(4, 5) < 0.05, "{}", moved(4, 5));
}

/// A DP law solved for the longest leg drives every leg; a law of another `d0` does not fit
/// the scenario.
#[test]
fn a_law_solved_for_the_longest_leg_drives_every_leg() {
    let s = corridor_with(&[[10.0, 0.0]]).unwrap();
    assert!((s.longest_leg_m() - 16.0).abs() < 1e-12);
    let solve = |d0: f64| {
        let problem =
            Problem::from_model(Model::preset("paper").unwrap(), None, Some(d0), None).unwrap();
        let sol = solve_certified(
            &problem,
            &SolveOptions {
                n_p: 200,
                n_d: None,
            },
        )
        .unwrap();
        Arc::new(sol.control_law(&problem))
    };
    assert!(ControllerSpec::of_law(solve(26.0), &s, false, "whole path").is_err());
    let spec = ControllerSpec::of_law(solve(s.longest_leg_m()), &s, false, "longest leg").unwrap();
    let log = run(&s, spec.make().as_mut(), 1);
    assert!(log.summary.reached, "{:?}", log.summary);
    assert_eq!(log.summary.legs.len(), 2);
    assert_legs_consistent(&s, &log);
}

/// A leg's scenario is the leg's piece of the path, without waypoints.
#[test]
fn a_legs_scenario_is_its_piece_of_the_path() {
    let mut c = ScenarioConfig::default();
    c.path.points = vec![[0.0, 0.0], [10.0, 0.0], [10.0, 8.0]];
    c.mission.waypoints = vec![[10.0, 3.0]];
    let s = c.validate().unwrap();
    let legs = s.legs();
    assert_eq!(legs.len(), 2);
    assert!((legs[0].d0_m() - 13.0).abs() < 1e-12);
    let first = s.leg_scenario(&legs[0]).unwrap();
    assert!((first.d0_m() - 13.0).abs() < 1e-12);
    assert_eq!(first.path.points().len(), 3);
    assert!(!first.has_waypoints());
    let second = s.leg_scenario(&legs[1]).unwrap();
    assert!((second.d0_m() - 5.0).abs() < 1e-12);
    let start = second.path.point_at(0.0);
    assert!((start.x - 10.0).abs() < 1e-12 && (start.y - 3.0).abs() < 1e-12);
    assert_eq!(s.longest_leg_m(), legs[0].d0_m());
}

/// The leg column is written only for a mission with waypoints.
#[test]
fn steps_csv_has_a_leg_column_only_with_waypoints() {
    let script = "fwd15*3";
    let header = |s: &Scenario| {
        let mut c = Script::parse(script, &s.actions).unwrap();
        let csv = String::from_utf8(steps_csv(&run(s, &mut c, 1).steps).unwrap()).unwrap();
        csv.lines().next().unwrap().to_owned()
    };
    assert!(!header(&Scenario::corridor()).contains("leg"));
    assert!(header(&corridor_with(&[[3.0, 0.0]]).unwrap()).ends_with(",leg"));
}

fn rejected(waypoints: &[[f64; 2]]) -> String {
    match corridor_with(waypoints) {
        Err(ScenarioError::Invalid { field, reason, .. }) => format!("{field}: {reason}"),
        other => panic!("{waypoints:?} accepted or another error: {other:?}"),
    }
}

#[test]
fn bad_waypoints_are_rejected_with_field_and_index() {
    let off = rejected(&[[5.0, 0.0], [8.0, 0.5]]);
    assert!(
        off.starts_with("mission.waypoints[1]: lies 0.500 m from the path"),
        "{off}"
    );
    let order = rejected(&[[5.0, 0.0], [12.0, 0.0], [9.0, 0.0]]);
    assert!(
        order.starts_with(
            "mission.waypoints[2]: lies at arc length 9.000 m, not past mission.waypoints[1]"
        ),
        "{order}"
    );
    let same = rejected(&[[5.0, 0.0], [5.01, 0.0]]);
    assert!(same.starts_with("mission.waypoints[1]:"), "{same}");
    let start = rejected(&[[0.0, 0.0]]);
    assert!(
        start.starts_with("mission.waypoints[0]: lies at the path's start"),
        "{start}"
    );
    let end = rejected(&[[5.0, 0.0], [26.0, 0.0]]);
    assert!(
        end.starts_with("mission.waypoints[1]: lies at the path's end"),
        "{end}"
    );
    let nan = rejected(&[[f64::NAN, 0.0]]);
    assert!(
        nan.starts_with("mission.waypoints[0]: coordinates must be finite"),
        "{nan}"
    );
    let short = ScenarioConfig::from_toml_str("[mission]\nwaypoints = [[1.0, 0.0, 2.0]]\n");
    assert!(matches!(short, Err(ScenarioError::Parse(_))), "{short:?}");
    // On the path within the tolerance is accepted.
    assert!(corridor_with(&[[5.0, 0.04]]).is_ok());
}

/// Records what the closed loop tells it: each leg start and each decision's leg and `d0`.
struct Recorder {
    inner: Script,
    starts: Vec<(usize, usize, f64)>,
    decisions: Vec<(usize, f64, f64)>,
}

impl Controller for Recorder {
    fn name(&self) -> String {
        "recorder".to_owned()
    }

    fn choose(
        &mut self,
        ctx: &tomslam::control::DecisionContext<'_>,
    ) -> Result<usize, tomslam::control::ControlError> {
        self.decisions.push((ctx.leg, ctx.d_m, ctx.d0_m));
        self.inner.choose(ctx)
    }

    fn start_leg(&mut self, leg: &tomslam::control::LegStart) {
        self.starts
            .push((leg.leg.index, leg.legs, leg.scenario.d0_m()));
    }
}

/// The controller is told each leg's start (with the leg's scenario) before the leg's first
/// decision, and every decision's leg and `d0`; without waypoints it is never told of a leg.
#[test]
fn the_controller_is_told_each_leg() {
    let s = corridor_with(&[[6.0, 0.0], [20.0, 0.0]]).unwrap();
    let mut c = Recorder {
        inner: Script::parse("fwd15*12", &s.actions).unwrap(),
        starts: Vec::new(),
        decisions: Vec::new(),
    };
    let log = run(&s, &mut c, 1);
    assert!(log.summary.reached);
    let d0 = [6.0, 14.0, 6.0];
    assert_eq!(c.starts.len(), 3);
    for (k, &(index, legs, scenario_d0)) in c.starts.iter().enumerate() {
        assert_eq!((index, legs), (k, 3));
        assert!((scenario_d0 - d0[k]).abs() < 1e-9);
    }
    assert_eq!(c.decisions.len(), 12);
    for &(leg, d, leg_d0) in &c.decisions {
        assert!((leg_d0 - d0[leg]).abs() < 1e-9 && d <= leg_d0 + 1e-9);
    }
    let plain = Scenario::corridor();
    let mut c = Recorder {
        inner: Script::parse("fwd15*12", &plain.actions).unwrap(),
        starts: Vec::new(),
        decisions: Vec::new(),
    };
    run(&plain, &mut c, 1);
    assert!(c.starts.is_empty());
    assert!(
        c.decisions
            .iter()
            .all(|&(leg, _, d0)| leg == 0 && d0 == plain.d0_m())
    );
}

/// The covariance planner plans each leg to its waypoint and reaches every stop.
#[test]
fn the_planner_drives_every_leg() {
    let mut c = ScenarioConfig::default();
    c.path.points = vec![[0.0, 0.0], [9.0, 0.0]];
    c.mission.waypoints = vec![[4.5, 0.0]];
    let s = c.validate().unwrap();
    let spec = ControllerSpec::parse("planner", &s, false).unwrap();
    let log = run(&s, spec.make().as_mut(), 1);
    assert!(log.summary.reached, "{:?}", log.summary);
    assert_eq!(log.summary.legs.len(), 2);
    assert_legs_consistent(&s, &log);
    assert!(log.summary.max_p <= s.task.delta, "{:?}", log.summary);
}

/// A drive that passes two waypoints ends both legs at once: the leg between them takes no
/// time and no step.
#[test]
fn a_drive_past_two_waypoints_ends_both_legs() {
    let s = corridor_with(&[[1.0, 0.0], [2.0, 0.0]]).unwrap();
    let mut c = Script::parse("fwd15*12", &s.actions).unwrap();
    let log = run(&s, &mut c, 1);
    assert!(log.summary.reached);
    let legs = &log.summary.legs;
    assert_eq!(legs.len(), 3);
    assert_eq!(
        (legs[0].start_time_s, legs[0].end_time_s, legs[0].steps),
        (0.0, 15.0, 1)
    );
    assert_eq!(
        (legs[1].start_time_s, legs[1].end_time_s, legs[1].steps),
        (15.0, 15.0, 0)
    );
    // 2.25 m driven: 0.25 m past the second waypoint.
    assert!(
        (log.steps[1].d_m - 23.75).abs() < 1e-9,
        "{}",
        log.steps[1].d_m
    );
    assert_eq!(log.steps[1].leg, Some(2));
    assert_legs_consistent(&s, &log);
}

/// With the distance estimated from the filter, `d` is measured to each leg's stop along the
/// path and clamped to the leg's `d0`.
#[test]
fn estimated_distance_is_measured_per_leg() {
    let mut c = ScenarioConfig::default();
    c.mission.distance = tomslam::scenario::DistanceSource::Estimated;
    c.mission.waypoints = vec![[10.0, 0.0]];
    let s = c.validate().unwrap();
    let mut script = Script::parse("fwd15*20", &s.actions).unwrap();
    let log = run(&s, &mut script, 1);
    assert!(log.summary.reached, "{:?}", log.summary);
    assert_eq!(log.summary.legs.len(), 2);
    assert_legs_consistent(&s, &log);
    for r in &log.steps {
        let along = s.path.project(r.estimate.position());
        let stop = if r.leg == Some(0) { 10.0 } else { 26.0 };
        assert!((r.d_m - (stop - along).min(s.legs()[r.leg.unwrap()].d0_m())).abs() < 1e-9);
    }
}

/// A mission stopped by the time limit part way through a leg reports that leg unreached.
#[test]
fn a_leg_cut_by_the_time_limit_is_not_reached() {
    let mut c = ScenarioConfig::default();
    c.mission.waypoints = vec![[4.5, 0.0]];
    c.mission.time_limit_s = 60.0;
    let s = c.validate().unwrap();
    let mut script = Script::parse("fwd15*20", &s.actions).unwrap();
    let log = run(&s, &mut script, 1);
    assert!(!log.summary.reached);
    let legs = &log.summary.legs;
    assert_eq!(legs.len(), 2);
    assert!(legs[0].reached && !legs[1].reached);
    assert_eq!((legs[1].start_time_s, legs[1].end_time_s), (30.0, 60.0));
    assert_legs_consistent(&s, &log);
}

/// The sampled search plans every leg of a mission with waypoints, each on the leg's own piece
/// of the path: replayed on its particles' seeds, the plan reaches every stop, and its `d` is
/// measured to each leg's stop in turn (two resets, one per waypoint).
#[test]
fn the_sampled_plan_covers_every_leg() {
    use tomslam::plan::sampled::particle_seed;
    use tomslam::plan::{PlanOptions, PlanState, PriorMap, SearchMode, plan};
    let s = corridor_with(&[[8.0, 0.0], [16.0, 0.0]]).unwrap();
    let options = PlanOptions {
        mode: SearchMode::Sampled { particles: 2 },
        prior_map: PriorMap::Scenario,
        margin: tomslam::plan::DEFAULT_MARGIN,
        ..PlanOptions::default()
    };
    let report = plan(&s, &PlanState::start(&s).unwrap(), &options, None).unwrap();
    let p = report
        .outcome
        .plan()
        .expect("a sampled plan on the corridor");
    let resets = p
        .steps
        .windows(2)
        .filter(|w| w[1].d_m > w[0].d_m + 1e-9 && w[1].heading == w[0].heading)
        .count();
    assert_eq!(resets, 2, "{:?}", p.steps);
    assert!(
        p.steps.iter().all(|st| st.d_m <= 10.0 + 1e-9),
        "{:?}",
        p.steps
    );
    let script: Vec<String> = p
        .actions
        .iter()
        .map(|&a| s.actions[a].name.clone())
        .collect();
    for k in 0..2 {
        let mut c = Script::parse(&script.join(","), &s.actions).unwrap();
        let log = run(&s, &mut c, particle_seed(k));
        assert!(
            log.summary.reached,
            "particle {k}: {:?}",
            log.summary.outcome
        );
        assert_eq!(log.summary.legs.len(), 3);
        assert!(log.summary.legs.iter().all(|l| l.reached));
        assert_legs_consistent(&s, &log);
    }
}
