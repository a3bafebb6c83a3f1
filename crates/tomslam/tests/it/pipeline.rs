//! The reproduction on the embedded corridor: what holds for the paper's DP law, the paper's
//! heuristic, the local rules and the covariance planner, with the model-error bounds honest
//! about their coverage.

use tomslam::mission::{MissionSummary, Outcome};
use tomslam::pipeline::evaluate::ControllerResult;
use tomslam::pipeline::{ControllerKey, ReproduceConfig, reproduce};
use tomslam::progress::Silent;
use tomslam::report::reproduction::turn_back_item;
use tomslam::scenario::Scenario;

#[test]
fn reproduction_on_the_default_corridor() {
    let s = Scenario::corridor();
    let mut config = ReproduceConfig::full(&s, 1);
    config.bootstrap = 4;
    // Four seeds, not twenty: the DP law's slow seeds and the local rules run for up to the
    // time limit, which dominates the test's time (a third of the whole suite's at ten).
    config.runs = 4;
    // The corridor's fastest hysteresis within δ drives forward only: thresholds under δ
    // add sweep time and change nothing asserted here.
    config.sweep_upper_fractions = vec![1.0];
    // Nothing here is asserted of the standing start's row.
    config.standing_start = 0;
    let (r, _) = reproduce(&s, &config, &Silent).unwrap();
    let get = |k| &r.controller(k).unwrap().stats;
    let (dp, heuristic) = (get(ControllerKey::Dp), get(ControllerKey::Heuristic));
    eprintln!(
        "DP {:.0} s ({}/{}), heuristic {:.0} s ({}/{}), ratio {:.3}",
        dp.time_mean_s,
        dp.reached,
        dp.runs,
        heuristic.time_mean_s,
        heuristic.reached,
        heuristic.runs,
        r.ratio_dp_to_heuristic.unwrap_or(f64::NAN)
    );
    assert_eq!(heuristic.failures, 0);
    // Each median bound covers about half of its action's transitions, the rotation's too.
    for f in &r.fit {
        let c = f.coverage.unwrap();
        assert!((0.4..=0.6).contains(&c), "{}: coverage {c}", f.action);
    }
    // The DP law reaches on most seeds and respects the bound far better than the heuristic,
    // which turns back only after passing it.
    assert!(2 * dp.reached > dp.runs);
    assert!(dp.share_steps_over_delta < 0.1);
    assert!(heuristic.share_steps_over_delta > dp.share_steps_over_delta);
    assert!(dp.max_p < 1.1 * r.delta);
    // The report's differences from the paper name the bound rule and the progress ratios.
    let paper_ratio = r.paper_progress_ratio.unwrap();
    assert!((paper_ratio - 1.125).abs() < 1e-3, "{paper_ratio}");
    assert!(r.progress_ratio.is_some());
    let md = tomslam::report::reproduction::to_markdown(&tomslam::report::reproduction::blocks(
        &s,
        &r,
        &tomslam::pipeline::Timings::default(),
    ));
    assert!(
        md.contains("Model-error bounds: w_i0 = the 0.5 quantile"),
        "{md}"
    );
    assert!(
        md.contains("differ from the published ones by up to"),
        "{md}"
    );
    // The differences say whether the fastest controller within δ turned back: here the
    // planner, which drives forward only.
    let planner_result = r.controller(ControllerKey::Planner).unwrap();
    let summaries = &planner_result.stats.summaries;
    assert!(summaries.iter().all(|m| m.backward_steps == 0));
    assert!(summaries.iter().all(|m| m.rotations_at_start == 0));
    assert!(
        md.contains(&format!(
            "The fastest of them — {} — took",
            planner_result.description
        )),
        "{md}"
    );
    assert!(
        md.contains(
            "never drove backward: in this scenario the fastest way within δ does not turn back"
        ),
        "{md}"
    );
    // The local rules fail, as the paper's introduction argues.
    assert_eq!(get(ControllerKey::LookaheadMinError).reached, 0);

    // The covariance planner: every seed, never over δ, within 2 % of its open-loop plan,
    // and faster than every other controller that kept p ≤ δ at every decision step.
    let planner = get(ControllerKey::Planner);
    assert_eq!(planner.reached, planner.runs);
    assert_eq!(planner.share_steps_over_delta, 0.0);
    let plan_s = r.open_loop.as_ref().and_then(|p| p.time_s).unwrap();
    assert!(
        (planner.time_mean_s - plan_s).abs() <= 0.02 * plan_s,
        "planner {} s vs plan {plan_s} s",
        planner.time_mean_s
    );
    for c in &r.controllers {
        let s = &c.stats;
        if c.key != ControllerKey::Planner && s.failures == 0 && s.share_steps_over_delta == 0.0 {
            assert!(
                planner.time_mean_s < s.time_mean_s,
                "{} is faster",
                c.description
            );
        }
    }
}

#[test]
fn a_scenario_without_the_heuristics_speed_skips_it_with_a_reason() {
    // The paper's heuristic drives at 15 cm/s; without such actions it is skipped, not a panic.
    let mut config = tomslam::scenario::ScenarioConfig::default();
    for a in &mut config.actions {
        if a.speed_m_per_s == Some(0.15) {
            a.speed_m_per_s = Some(0.12);
        }
    }
    let mut s = config.validate().unwrap();
    // The sweep's settings reach in under 1000 s; the runs that never reach (the look-ahead
    // rules, the DP's slow seeds) stop at this limit instead of 6000 s.
    s.task.time_limit_s = 1500.0;
    let mut rc = ReproduceConfig::quick(&s, 1);
    rc.runs = 1;
    rc.collect.seeds_per_pair = 1;
    // Only what the assertions need: no bootstrap, no Section V option, no standing start, a
    // one-point sweep.
    rc.bootstrap = 0;
    rc.two_models = false;
    rc.sweep_upper_fractions = vec![1.0];
    rc.sweep_lower_fractions = vec![0.6];
    rc.standing_start = 0;
    let (r, _) = reproduce(&s, &rc, &Silent).unwrap();
    assert!(r.controller(ControllerKey::Heuristic).is_none());
    let skipped = r
        .skipped
        .iter()
        .find(|k| k.key == ControllerKey::Heuristic)
        .unwrap();
    assert!(skipped.reason.contains("0.15"), "{}", skipped.reason);
    assert!(r.ratio_dp_to_heuristic.is_none());
    assert!(
        r.controller(ControllerKey::BestHysteresis).is_some()
            || r.controller(ControllerKey::FastestHysteresis).is_some()
    );
}

/// Without a plan from the start the planner's closed loop is skipped, and the reason names
/// the search's outcome and bound; with one (a sampled one included) it runs.
#[test]
fn the_planner_is_skipped_only_without_a_plan_from_the_start() {
    use tomslam::pipeline::{OpenLoopPlan, planner_skip_reason};
    let mut plan = OpenLoopPlan {
        outcome: "budget".to_owned(),
        time_s: None,
        lower_bound_s: 195.0,
        gap_s: None,
        actions: String::new(),
        max_p: None,
        margin: 0.0005,
        prior_map: true,
        expanded: 1500,
        generated: 7500,
    };
    let reason = planner_skip_reason(&plan).unwrap();
    assert!(
        reason
            .contains("no plan from the start (budget, 1500 expansions, proved lower bound 195 s)"),
        "{reason}"
    );
    plan.time_s = Some(210.0);
    plan.gap_s = Some(15.0);
    assert_eq!(planner_skip_reason(&plan), None);
    // A sampled plan (turning back necessary): the planner runs in its turn-back regime,
    // and is left out only where the sampled search found no rule either.
    plan.outcome = "sampled".to_owned();
    plan.time_s = Some(1533.0);
    assert_eq!(planner_skip_reason(&plan), None);
    plan.time_s = None;
    let reason = planner_skip_reason(&plan).unwrap();
    assert!(
        reason.contains("turning back is necessary") && reason.contains("no excursion rule"),
        "{reason}"
    );
}

/// One run's summary: reached in `time_s` with these rotations (`at_start` of them before
/// the first drive), backward drives and steps over δ.
fn run(
    time_s: f64,
    (rotations, at_start): (usize, usize),
    backward: usize,
    over: usize,
) -> MissionSummary {
    MissionSummary {
        controller: String::new(),
        seed: 1,
        outcome: Outcome::Reached,
        reached: true,
        time_s,
        steps: 20,
        rotations,
        rotations_at_start: at_start,
        backward_steps: backward,
        max_p: 0.014,
        max_p_scan: 0.014,
        steps_over_delta: over,
        delta: 0.015,
        final_d_m: 0.0,
        legs: Vec::new(),
        decided_by: Default::default(),
    }
}

fn result(key: ControllerKey, description: &str, runs: &[MissionSummary]) -> ControllerResult {
    ControllerResult {
        key,
        description: description.to_owned(),
        stats: tomslam::mission::monte_carlo::stats(runs),
        recoveries: None,
        gap_to_plan_s: None,
    }
}

#[test]
fn the_differences_say_whether_the_fastest_controller_within_delta_turned_back() {
    let s = Scenario::paper();
    let standing = result(
        ControllerKey::Planner,
        "the planner",
        &[run(252.0, (2, 2), 0, 0), run(252.0, (2, 2), 0, 0)],
    );
    let dp = result(
        ControllerKey::Dp,
        "the DP law",
        &[run(900.0, (8, 0), 3, 0), run(1000.0, (8, 0), 5, 0)],
    );
    // Fast, but over δ: not a candidate.
    let heuristic = result(
        ControllerKey::Heuristic,
        "the heuristic",
        &[run(200.0, (0, 0), 0, 4), run(200.0, (0, 0), 0, 0)],
    );
    let text = turn_back_item(&s, &[standing.clone(), dp.clone(), heuristic.clone()]).unwrap();
    assert!(text.contains("Of the 2 controllers"), "{text}");
    assert!(text.contains("1 drove backward"), "{text}");
    assert!(text.contains("— the planner — took 252 s"), "{text}");
    // Two rotations of 36 s, a scan every 0.3 s.
    assert!(
        text.contains("2.0 of its 2.0 rotations per run were on the spot at the start"),
        "{text}"
    );
    assert!(text.contains("about 240 scans"), "{text}");
    assert!(
        text.contains("The DP law on it turns back instead (4.0 backward drives per run)"),
        "{text}"
    );
    // Without the planner the fastest within δ is the DP law, which turns back.
    let text = turn_back_item(&s, &[dp.clone(), heuristic.clone()]).unwrap();
    assert!(
        text.contains(
            "— the DP law — took 950 s and turned back too (4.0 backward drives per run)"
        ),
        "{text}"
    );
    // A controller that only drives forward.
    let forward = result(
        ControllerKey::Planner,
        "the planner",
        &[run(180.0, (0, 0), 0, 0)],
    );
    let text = turn_back_item(&s, &[forward, dp]).unwrap();
    assert!(text.contains("does not turn back"), "{text}");
    // Nothing within δ: nothing to say.
    assert!(turn_back_item(&s, &[heuristic]).is_none());
}
