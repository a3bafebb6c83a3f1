//! The covariance planner's search: against brute force on short instances (with and without
//! a motion gate), the beam labelled heuristic, determinism for any thread count, bad options,
//! and no plan from a conservative start.

use crate::plan_support::{names, short};
use tomslam::action::Heading;
use tomslam::plan::{
    D_REACHED_M, PlanOptions, PlanOutcome, PlanState, PriorMap, SearchMode, plan, predict_sequence,
};
use tomslam::scenario::Scenario;

/// The largest predicted p of the flat-out plan (three actions at 15 cm/s) on a short
/// corridor.
fn flat_out(s: &Scenario) -> f64 {
    let start = PlanState::start(s).unwrap();
    let fwd15 = s.action_index("fwd15").unwrap();
    predict_sequence(s, &start, &[fwd15; 3], PriorMap::Scenario)
        .unwrap()
        .into_iter()
        .fold(0.0, f64::max)
}

/// Minimum time (ticks) over every action sequence the search is allowed: heading-allowed,
/// never past the start, `p ≤ limit` at each decision step, non-destination nodes before the
/// time limit.
fn brute_force(s: &Scenario, state: &PlanState, limit: f64, ticks: u64) -> Option<u64> {
    let limit_ticks = (s.task.time_limit_s / s.robot.dt_s).ceil() as u64;
    let mut best: Option<u64> = None;
    for (i, a) in s.actions.iter().enumerate() {
        if !a.allowed(state.heading) || state.d_m + a.delta_d_m() > s.d0_m() + 1e-9 {
            continue;
        }
        let t = ticks + tomslam::plan::action_ticks(s, i);
        let next = state.after(s, i, PriorMap::Scenario).unwrap();
        if next.p(s) > limit {
            continue;
        }
        let found = if next.d_m <= D_REACHED_M {
            Some(t)
        } else if t >= limit_ticks {
            None
        } else {
            brute_force(s, &next, limit, t)
        };
        if let Some(f) = found {
            best = Some(best.map_or(f, |b| b.min(f)));
        }
    }
    best
}

/// Asserts that the exact search (with `rollouts` incumbent rollouts) finds the brute-force
/// optimum `brute` (s), or proves infeasibility where brute force found nothing; returns
/// whether the instance was infeasible.
fn search_matches(s: &Scenario, start: &PlanState, brute: Option<f64>, rollouts: usize) -> bool {
    let delta = s.task.delta;
    let options = PlanOptions {
        prior_map: PriorMap::Scenario,
        max_expansions: 1_000_000,
        incumbent_rollouts: rollouts,
        ..PlanOptions::default()
    };
    let report = plan(s, start, &options, None).unwrap();
    match (&report.outcome, brute) {
        (PlanOutcome::Optimal { plan }, Some(b)) => {
            assert!(
                (plan.duration_s - b).abs() < 1e-9,
                "δ {delta}: {plan:?} vs {b}"
            );
            assert!(plan.steps.iter().all(|st| st.p <= delta));
            assert_eq!(report.lower_bound_s, plan.duration_s);
            false
        }
        (PlanOutcome::Infeasible, None) => true,
        (o, b) => panic!("δ {delta}: search {o:?}, brute force {b:?}"),
    }
}

/// (b) The pruned search finds the brute-force optimum, or proves infeasibility, on short
/// instances; for some δ the constraint binds (the optimum is slower than flat out).
#[test]
fn search_matches_brute_force_on_short_instances() {
    let mut bound_binds = false;
    let mut infeasible_seen = false;
    // δ relative to the largest p of the flat-out plan (three actions at 15 cm/s).
    let flat_out = flat_out(&short(1.0));
    let fractions = [1e3, 0.5, 0.35, 0.3, 0.25, 0.2, 0.15, 0.1, 1e-4];
    for delta in fractions.map(|f| f * flat_out) {
        let s = short(delta);
        let start = PlanState::start(&s).unwrap();
        let brute = brute_force(&s, &start, delta, 0).map(|t| t as f64 * s.robot.dt_s);
        for rollouts in [0, 48] {
            infeasible_seen |= search_matches(&s, &start, brute, rollouts);
        }
        eprintln!("δ = {delta:.3e}: brute-force optimum {brute:?} s");
        if let Some(b) = brute {
            bound_binds |= b > 45.0 + 1e-9; // 45 s: three actions at 15 cm/s
        }
        // The beam is a heuristic: labelled so, feasible, never better than the optimum.
        let beam = plan(
            &s,
            &start,
            &PlanOptions {
                prior_map: PriorMap::Scenario,
                mode: SearchMode::Beam { width: 2 },
                incumbent_rollouts: 0,
                ..PlanOptions::default()
            },
            None,
        )
        .unwrap();
        let PlanOutcome::Heuristic { plan, .. } = &beam.outcome else {
            panic!("beam must be labelled heuristic: {:?}", beam.outcome);
        };
        if let (Some(p), Some(b)) = (plan, brute) {
            assert!(p.duration_s >= b - 1e-9);
        }
    }
    assert!(
        bound_binds,
        "no δ made the constraint bind: the test has no power"
    );
    assert!(infeasible_seen, "no infeasible instance was checked");
}

/// (b') With the motion gate on (fuse a scan only after 0.1 m of travel), the gate's count is
/// part of the dominance key: the search still finds the brute-force optimum, and the gate
/// changes the answer (standing still earns nothing, so some δ that the open gate can meet
/// by rotating on the spot become infeasible or slower).
#[test]
fn search_matches_brute_force_with_a_motion_gate() {
    // With and without the turn rule: its per-beacon turn must be part of the dominance key.
    for turn_deg in [0.0, 30.0] {
        search_matches_brute_force_with_a_gate(turn_deg);
    }
}

fn search_matches_brute_force_with_a_gate(turn_deg: f64) {
    let gated = |delta: f64| {
        let mut s = short(delta);
        s.filter.fuse_min_travel_m = 0.1;
        s.filter.fuse_min_turn_deg = turn_deg;
        s
    };
    let flat_out = flat_out(&gated(1.0));
    let mut differs = false;
    for delta in [0.5, 0.3, 0.2, 0.1].map(|f| f * flat_out) {
        let s = gated(delta);
        let start = PlanState::start(&s).unwrap();
        let brute = brute_force(&s, &start, delta, 0).map(|t| t as f64 * s.robot.dt_s);
        let open = {
            let s = short(delta);
            let start = PlanState::start(&s).unwrap();
            brute_force(&s, &start, delta, 0).map(|t| t as f64 * s.robot.dt_s)
        };
        differs |= brute != open;
        search_matches(&s, &start, brute, 48);
    }
    assert!(
        differs,
        "the gate (turn {turn_deg} deg) changed no optimum: the test has no power"
    );
}

/// (e) Same inputs, same report, for one and two rayon threads.
#[test]
fn plans_are_identical_for_any_thread_count() {
    let s = Scenario::corridor();
    let start = PlanState::start(&s).unwrap();
    let options = PlanOptions {
        prior_map: PriorMap::Scenario,
        max_expansions: 80,
        ..PlanOptions::default()
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| plan(&s, &start, &options, None).unwrap())
    };
    let one = run(1);
    let two = run(2);
    assert_eq!(one, two);
    assert!(one.counters.generated > 0);
    // Also from a state facing the start, with the warm start in play.
    let back = start
        .after(&s, s.action_index("fwd15").unwrap(), PriorMap::Scenario)
        .unwrap()
        .after(&s, s.action_index("rotate").unwrap(), PriorMap::Scenario)
        .unwrap();
    assert_eq!(back.heading, Heading::TowardStart);
    let warm = names(&s, "rotate,fwd15*12");
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| plan(&s, &back, &options, Some(&warm)).unwrap())
    };
    assert_eq!(run(1), run(2));
}

/// Bad options are rejected with the field named.
#[test]
fn bad_options_name_their_field() {
    let s = Scenario::corridor();
    let start = PlanState::start(&s).unwrap();
    for (opts, field) in [
        (
            PlanOptions {
                margin: f64::NAN,
                ..PlanOptions::default()
            },
            "margin",
        ),
        (
            PlanOptions {
                margin: 0.02,
                ..PlanOptions::default()
            },
            "margin",
        ),
        (
            PlanOptions {
                max_expansions: 0,
                ..PlanOptions::default()
            },
            "max_expansions",
        ),
    ] {
        let e = plan(&s, &start, &opts, None).unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
}

/// Conservative planning from the corridor start: the filter has mapped only the beacons
/// visible at t = 0, so no plan can be predicted to stay within δ; the budget runs out (or
/// the search proves it) without a plan.
#[test]
fn conservative_start_has_no_plan() {
    let s = Scenario::corridor();
    let start = PlanState::start(&s).unwrap();
    let report = plan(
        &s,
        &start,
        &PlanOptions {
            max_expansions: 300,
            ..PlanOptions::default()
        },
        None,
    )
    .unwrap();
    assert!(report.outcome.plan().is_none(), "{:?}", report.outcome);
}
