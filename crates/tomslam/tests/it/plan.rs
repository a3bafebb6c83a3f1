//! The covariance planner: prediction against the filter, the search against brute force,
//! the Loewner monotonicity its dominance relies on, the controller, determinism.

use proptest::prelude::*;
use rand::SeedableRng;
use std::sync::Arc;
use tomslam::action::Heading;
use tomslam::control::{Controller, DecisionContext, Script};
use tomslam::ekf::EkfSlam;
use tomslam::geometry::Pose2;
use tomslam::mission::{MissionLog, RunOptions, run_mission};
use tomslam::plan::dominance::loewner_le;
use tomslam::plan::{
    D_REACHED_M, PlanOptions, PlanOutcome, PlanState, Planner, PriorMap, SearchMode, detect, plan,
    predict_sequence, predicted_scan,
};
use tomslam::scenario::Scenario;
use tomslam::sim::scan;

fn noise_free(seed: u64) -> RunOptions {
    RunOptions {
        seed,
        truth_noise_scale: 0.0,
        record_scans: false,
        ..RunOptions::default()
    }
}

fn script_of(s: &Scenario, actions: &[usize]) -> Script {
    let spec: Vec<&str> = actions
        .iter()
        .map(|&a| s.actions[a].name.as_str())
        .collect();
    Script::parse(&spec.join(","), &s.actions).unwrap()
}

fn names(s: &Scenario, spec: &str) -> Vec<usize> {
    let mut out = Vec::new();
    for item in spec.split(',') {
        let (n, c) = item.split_once('*').unwrap_or((item, "1"));
        let i = s.action_index(n).unwrap();
        out.extend(std::iter::repeat_n(i, c.parse().unwrap()));
    }
    out
}

/// (a) With noise-free truth and the prior map, the predicted p at every decision step of a
/// plan is the filter's p when the plan runs as a script; conservatively it is never below.
#[test]
fn predicted_p_equals_filter_p_noise_free() {
    let s = Scenario::corridor();
    let start = PlanState::start(&s).unwrap();
    let options = PlanOptions {
        prior_map: PriorMap::Scenario,
        max_expansions: 50,
        ..PlanOptions::default()
    };
    let report = plan(&s, &start, &options, None).unwrap();
    let planned = report
        .outcome
        .plan()
        .expect("the corridor has a plan")
        .clone();
    // A hand-made script with turn-backs exercises rotations and backward driving too.
    let turns = names(&s, "fwd15*6,rotate,back10*3,rotate,fwd10*4,fwd15*5");
    // Tolerance: 1e-9 absolute for the plan, as promised. The turn-back script ends with a
    // line of sight that grazes a fin end, where rounding of order 1e-15 m decides one
    // detection; it is held to 1e-6 relative.
    for (actions, tol_abs, tol_rel) in [(planned.actions.clone(), 1e-9, 0.0), (turns, 0.0, 1e-6)] {
        let log = run_mission(&s, &mut script_of(&s, &actions), &noise_free(3)).unwrap();
        assert!(log.summary.reached, "{:?}", log.summary);
        let predicted = predict_sequence(&s, &start, &actions, PriorMap::Scenario).unwrap();
        assert_eq!(predicted.len(), log.steps.len());
        for (k, (pp, step)) in predicted.iter().zip(&log.steps).enumerate() {
            assert!(
                (pp - step.p).abs() <= tol_abs + tol_rel * step.p,
                "step {k}: predicted {pp} vs filter {}",
                step.p
            );
        }
        // Conservative: only the beacons mapped at the start are assumed, so the prediction
        // is never below the filter's p, and by the end well above it.
        let conservative = predict_sequence(&s, &start, &actions, PriorMap::Mapped).unwrap();
        for (k, (pc, step)) in conservative.iter().zip(&log.steps).enumerate() {
            assert!(*pc >= step.p - 1e-12, "step {k}: {pc} < {}", step.p);
        }
        assert!(conservative.last().unwrap() > &(2.0 * log.steps.last().unwrap().p));
    }
    // The plan's own records are the same numbers.
    for (a, b) in planned.steps.iter().zip(
        predict_sequence(&s, &start, &planned.actions, PriorMap::Scenario)
            .unwrap()
            .iter(),
    ) {
        assert_eq!(a.p, *b);
    }
}

/// A short corridor (5 m) with a short time limit, so brute force can enumerate everything
/// the search may do.
fn short(delta: f64) -> Scenario {
    Scenario::from_toml_str(&format!(
        "[path]\npoints = [[0.0, 0.0], [5.0, 0.0]]\n[mission]\ndelta = {delta}\ntime_limit_s = 80.0\n"
    ))
    .unwrap()
}

/// The corridor's first 12 m, with its δ.
fn first_12_m() -> Scenario {
    Scenario::from_toml_str("[path]\npoints = [[0.0, 0.0], [12.0, 0.0]]\n").unwrap()
}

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

/// A state with its covariance lowered by zero-innovation observations (`a`) and one with it
/// raised by process noise while standing still (`b`): same mean, `P_a ⪯ P_b`.
fn ordered_pair(s: &Scenario, prefix: &[usize], idle_dt: &[f64]) -> (PlanState, PlanState) {
    let mut base = PlanState::start(s).unwrap();
    for &a in prefix {
        base = base.after(s, a, PriorMap::Scenario).unwrap();
    }
    let mut a = base.clone();
    let obs = predicted_scan(s, &a.filter, PriorMap::Mapped);
    a.filter.update(&obs, &s.sensor, s.association).unwrap();
    let mut b = base;
    for &dt in idle_dt {
        b.filter.predict(0.0, 0.0, dt, &s.robot.noise);
    }
    assert_eq!(a.filter.state(), b.filter.state(), "the means must agree");
    (a, b)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// (c) The dominance test is sound: if `P_a ⪯ P_b`, the same predicted action keeps
    /// `P_a' ⪯ P_b'` and `p_a' ≤ p_b'`.
    #[test]
    fn loewner_order_is_kept_by_predicted_actions(
        prefix in proptest::collection::vec(0usize..4, 0..6),
        idle in proptest::collection::vec(0.05f64..2.0, 1..4),
        action in 0usize..9,
    ) {
        let s = Scenario::corridor();
        let (a, b) = ordered_pair(&s, &prefix, &idle);
        prop_assert!(loewner_le(a.filter.covariance(), b.filter.covariance()));
        // The order is strict here (idle noise is positive), so the test can say no.
        prop_assert!(!loewner_le(b.filter.covariance(), a.filter.covariance()));
        let action = if s.actions[action].allowed(a.heading) { action } else { 8 };
        let a2 = a.after(&s, action, PriorMap::Scenario).unwrap();
        let b2 = b.after(&s, action, PriorMap::Scenario).unwrap();
        prop_assert!(loewner_le(a2.filter.covariance(), b2.filter.covariance()));
        prop_assert!(a2.p(&s) <= b2.p(&s) * (1.0 + 1e-12));
    }

    /// The planner's detection predicate is the sensor's: the same beacons, in the same order,
    /// as a noise-free scan.
    #[test]
    fn predicted_detections_match_the_sensor(
        x in -1.0f64..27.0, y in -1.0f64..1.0, heading in -3.2f64..3.2,
    ) {
        let s = Scenario::corridor();
        let pose = Pose2::new(x, y, heading);
        let mut sensor = s.sensor;
        sensor.sigma_range_m = 0.0;
        sensor.sigma_bearing_rad = 0.0;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let seen: Vec<usize> = scan(&s.world, &pose, &sensor, &mut rng).iter().map(|o| o.beacon).collect();
        let predicted: Vec<usize> = (0..s.world.beacons.len())
            .filter(|&b| detect(&s.world, &s.sensor, &pose, s.world.beacons[b]).is_some())
            .collect();
        prop_assert_eq!(&seen, &predicted);
        let filter = EkfSlam::new(pose, nalgebra::Matrix3::zeros());
        let obs: Vec<usize> = predicted_scan(&s, &filter, PriorMap::Scenario).iter().map(|o| o.beacon).collect();
        prop_assert_eq!(&seen, &obs);
    }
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

/// The plan's filter is the scenario's variant: with `[filter] jacobians = "first_estimates"`
/// the predicted p at every decision step is the FEJ filter's p when the sequence runs as a
/// script with noise-free truth.
#[test]
fn the_plan_predicts_with_the_scenarios_filter_variant() {
    use tomslam::scenario::Jacobians;
    let mut s = Scenario::corridor();
    s.filter.jacobians = Jacobians::FirstEstimates;
    let start = PlanState::start(&s).unwrap();
    assert_eq!(start.filter.jacobians(), Jacobians::FirstEstimates);
    let actions = names(&s, "fwd15*5,rotate,back10*2,rotate,fwd15*8");
    let log = run_mission(&s, &mut script_of(&s, &actions), &noise_free(5)).unwrap();
    let predicted = predict_sequence(&s, &start, &actions, PriorMap::Scenario).unwrap();
    assert_eq!(predicted.len(), log.steps.len());
    for (k, (pp, step)) in predicted.iter().zip(&log.steps).enumerate() {
        assert!(
            (pp - step.p).abs() <= 1e-6 * step.p.max(1e-12),
            "step {k}: predicted {pp} vs FEJ filter {}",
            step.p
        );
    }
}
