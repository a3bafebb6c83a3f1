//! The covariance planner as a controller: only allowed actions, the closed loop, and giving up
//! after its fallback streak or rather than rotate on the spot past its limit.

use crate::plan_support::short;
use proptest::prelude::*;
use std::sync::Arc;
use tomslam::control::{Controller, DecisionContext};
use tomslam::mission::{MissionLog, RunOptions, run_mission};
use tomslam::plan::{PlanOptions, PlanState, Planner, PriorMap};
use tomslam::scenario::Scenario;

/// The corridor's first 12 m, with its δ.
fn first_12_m() -> Scenario {
    Scenario::from_toml_str("[path]\npoints = [[0.0, 0.0], [12.0, 0.0]]\n").unwrap()
}

fn ctx_of<'a>(s: &'a Scenario, st: &'a PlanState, step: usize) -> DecisionContext<'a> {
    DecisionContext {
        step,
        time_s: st.time_s(s),
        p: st.p(s),
        d_m: st.d_m,
        d0_m: s.d0_m(),
        leg: 0,
        heading: st.heading,
        delta: s.task.delta,
        actions: &s.actions,
        filter: &st.filter,
        gate: &st.gate,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    /// (d) The controller only ever answers actions the heading allows — from plans, from the
    /// warm start and from the fallback (a small δ forces the fallback).
    #[test]
    fn planner_answers_only_allowed_actions(
        prefix in proptest::collection::vec(0usize..9, 0..5),
        tight in any::<bool>(),
    ) {
        // The corridor's first 12 m: room for the longest prefix (4 × 2.25 m), and rollouts
        // half as long as on the whole corridor.
        let s = Arc::new(if tight { short(1e-6) } else { first_12_m() });
        let mut planner = Planner::new(s.clone(), PlanOptions {
            prior_map: PriorMap::Scenario,
            max_expansions: 10,
            incumbent_rollouts: 4,
            ..PlanOptions::default()
        }).unwrap();
        let mut st = PlanState::start(&s).unwrap();
        for (k, &a) in prefix.iter().enumerate() {
            let chosen = planner.choose(&ctx_of(&s, &st, k)).unwrap();
            prop_assert!(s.actions[chosen].allowed(st.heading));
            // Drive on with the proposed (allowed) prefix action, or a rotation, so that the
            // planner's warm start is sometimes stale.
            let a = if s.actions[a].allowed(st.heading) { a } else { 8 };
            if st.d_m + s.actions[a].delta_d_m() <= s.d0_m() && st.d_m > 0.0 {
                st = st.after(&s, a, PriorMap::Scenario).unwrap();
            }
        }
        let chosen = planner.choose(&ctx_of(&s, &st, prefix.len())).unwrap();
        prop_assert!(s.actions[chosen].allowed(st.heading));
        if tight {
            prop_assert!(planner.stats().fallbacks > 0);
        }
    }
}

/// The closed loop with the planner reaches the destination without passing δ on a few
/// seeds, and its statistics add up.
#[test]
fn planner_closes_the_loop() {
    let s = Arc::new(Scenario::corridor());
    let planner = Planner::new(
        s.clone(),
        PlanOptions {
            prior_map: PriorMap::Scenario,
            margin: 0.0005,
            max_expansions: 100,
            ..PlanOptions::default()
        },
    )
    .unwrap();
    for seed in 1..=2 {
        let mut c = planner.clone();
        let log = run_mission(
            &s,
            &mut c,
            &RunOptions {
                seed,
                record_scans: false,
                ..RunOptions::default()
            },
        )
        .unwrap();
        assert!(log.summary.reached, "{:?}", log.summary);
        assert_eq!(log.summary.steps_over_delta, 0, "{:?}", log.summary);
        assert!(log.summary.time_s < 270.0, "{:?}", log.summary);
    }
    let stats = planner.stats();
    assert!(stats.decisions >= 2 * 13, "{stats:?}");
    assert!(stats.expanded_max <= 100);
    assert_eq!(
        stats.optimal + stats.budget + stats.infeasible + stats.heuristic,
        stats.decisions
    );
    assert!(planner.name().contains("prior map"));
}

/// A 5 m path with δ = 1e-6: no plan exists anywhere, so the planner answers every decision
/// with its fallback (the allowed action with the smallest predicted next p, a rotation).
fn unplannable() -> Arc<Scenario> {
    Arc::new(
        Scenario::from_toml_str(
            "[path]\npoints = [[0.0, 0.0], [5.0, 0.0]]\n[mission]\ndelta = 1e-6\ntime_limit_s = 400.0\n",
        )
        .unwrap(),
    )
}

/// One seed-1 mission on [`unplannable`] with a planner of tiny budget and these limits;
/// the log and the planner (for its counters).
fn run_stuck_planner(fallback_streak: usize, rotation_streak: usize) -> (MissionLog, Planner) {
    let s = unplannable();
    let mut planner = Planner::new(
        s.clone(),
        PlanOptions {
            prior_map: PriorMap::Scenario,
            max_expansions: 10,
            max_fallback_streak: fallback_streak,
            max_rotation_streak: rotation_streak,
            ..PlanOptions::default()
        },
    )
    .unwrap();
    let opts = RunOptions {
        seed: 1,
        record_scans: false,
        ..RunOptions::default()
    };
    let log = run_mission(&s, &mut planner, &opts).unwrap();
    (log, planner)
}

/// Where the search finds nothing (δ far below any reachable p), the planner takes its
/// fallback at `max_fallback_streak − 1` decisions in a row and then gives up, ending the run
/// with its reason; with no limit the same run goes on to the time limit.
#[test]
fn the_planner_gives_up_after_its_fallback_streak() {
    let spin = PlanOptions::default().max_rotation_streak;
    let (log, planner) = run_stuck_planner(3, spin);
    match &log.summary.outcome {
        tomslam::mission::Outcome::ControllerStopped { reason } => {
            assert!(reason.contains("3 decisions in a row"), "{reason}");
        }
        other => panic!("expected the planner to give up, got {other:?}"),
    }
    assert!(!log.summary.reached);
    assert_eq!(log.summary.decided_by(tomslam::plan::FALLBACK), 2);
    let fallback_steps = log
        .steps
        .iter()
        .filter(|r| r.decided_by.as_deref() == Some("fallback"));
    assert_eq!(fallback_steps.count(), 2);
    let stats = planner.stats();
    assert_eq!((stats.decisions, stats.fallbacks), (3, 2));
    let (log, planner) = run_stuck_planner(0, spin);
    assert_eq!(log.summary.outcome, tomslam::mission::Outcome::TimeLimit);
    let fallbacks = log.summary.decided_by(tomslam::plan::FALLBACK);
    assert!(fallbacks >= 10, "{fallbacks}");
    assert_eq!(planner.stats().fallbacks, fallbacks);
    assert!(log.summary.time_s >= unplannable().task.time_limit_s);
}

/// The planner stops the run rather than rotate on the spot more than
/// `max_rotation_streak` times in a row. With the fallback streak unlimited, only the
/// rotation rule ends the run on [`unplannable`], after exactly that many rotations, with
/// the robot still at the start; the fallback it did not take is not counted. With the rule
/// off the same run turns until the time limit.
#[test]
fn the_planner_stops_rather_than_rotate_on_the_spot_past_its_limit() {
    let (log, planner) = run_stuck_planner(0, 3);
    match &log.summary.outcome {
        tomslam::mission::Outcome::ControllerStopped { reason } => {
            assert!(reason.contains("3 rotations in a row"), "{reason}");
        }
        other => panic!("expected the planner to stop, got {other:?}"),
    }
    assert!(!log.summary.reached);
    assert_eq!(log.summary.rotations, 3);
    assert_eq!(log.summary.steps, 3);
    assert_eq!(log.summary.final_d_m, unplannable().d0_m());
    assert_eq!(log.summary.decided_by(tomslam::plan::FALLBACK), 3);
    let stats = planner.stats();
    assert_eq!((stats.decisions, stats.fallbacks), (4, 3));
    let (log, _) = run_stuck_planner(0, 0);
    assert_eq!(log.summary.outcome, tomslam::mission::Outcome::TimeLimit);
    assert!(log.summary.rotations > 3, "{}", log.summary.rotations);
    assert_eq!(log.summary.rotations, log.summary.steps);
}
