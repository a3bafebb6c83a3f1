//! The excursion rule ([`tomslam::plan::excursion`]) and the sampled continuations of a run
//! ([`tomslam::mission::Continuation`]): specs, the grid of the reproduction's sweep, the rule in
//! the closed loop on `paper`, and sampled futures against the noise-free prediction.

use tomslam::controllers::{ControllerSpec, SpecError};
use tomslam::mission::{Continuation, ResumePoint, RunOptions, run_mission};
use tomslam::pipeline::evaluate::excursion_grid;
use tomslam::plan::{PlanState, PriorMap, predict_sequence};
use tomslam::scenario::Scenario;

/// The resume point of a prediction state.
fn resume(state: &PlanState) -> ResumePoint<'_> {
    ResumePoint {
        filter: &state.filter,
        gate: &state.gate,
        tick: state.tick,
        heading: state.heading,
        d_m: state.d_m,
    }
}

fn actions(s: &Scenario, script: &[(&str, usize)]) -> Vec<usize> {
    script
        .iter()
        .flat_map(|&(n, k)| std::iter::repeat_n(s.action_index(n).unwrap(), k))
        .collect()
}

#[test]
fn excursion_specs_parse_and_bad_ones_name_the_field() {
    let s = Scenario::paper();
    let ok = ControllerSpec::parse("excursion:fwd5,fwd15,back10,0.5", &s, false).unwrap();
    assert_eq!(ok.make().name(), "excursion:fwd5,fwd15,back10,0.5,0.0003");
    let with_margin = ControllerSpec::parse("excursion:fwd5,fwd5,back5,0.7,0.001", &s, false);
    assert_eq!(
        with_margin.unwrap().make().name(),
        "excursion:fwd5,fwd5,back5,0.7,0.001"
    );
    for (spec, needle) in [
        ("excursion:fwd5,fwd15,back10", "four or five fields"),
        ("excursion:fwd5,fwd15,back10,half", "LOWER = `half`"),
        ("excursion:fwd5,fwd15,back10,0.5,x", "MARGIN = `x`"),
        ("excursion:fwd5,fwd15,back10,1.5", "LOWER must be in (0, 1)"),
        (
            "excursion:fwd5,fwd15,back10,0.5,0.02",
            "MARGIN must be finite",
        ),
        ("excursion:fwd6,fwd15,back10,0.5", "fwd6"),
        ("excursion:back5,fwd15,back10,0.5", "not a forward action"),
        ("excursion:fwd5,fwd15,fwd10,0.5", "not a backward action"),
    ] {
        let e = ControllerSpec::parse(spec, &s, false).err().expect(spec);
        assert!(
            matches!(e, SpecError::Syntax { .. } | SpecError::Control { .. }),
            "{spec}: {e}"
        );
        let text = e.to_string();
        assert!(
            text.contains(spec) && text.contains(needle),
            "{spec}: {text}"
        );
    }
}

#[test]
fn the_sweep_grid_follows_the_action_set() {
    let s = Scenario::paper();
    let grid = excursion_grid(&s.actions);
    // 2 new-ground actions × 2 revisit actions × 3 backward actions × 2 lower fractions.
    assert_eq!(grid.len(), 24);
    for g in &grid {
        assert!(["fwd5", "fwd7.5"].contains(&g.new_ground.as_str()), "{g:?}");
        assert!(g.revisit == g.new_ground || g.revisit == "fwd15", "{g:?}");
        assert!(
            ["back5", "back10", "back15"].contains(&g.back.as_str()),
            "{g:?}"
        );
        ControllerSpec::parse(&g.to_string(), &s, false).unwrap();
    }
    let mut no_rotation = s.actions.clone();
    no_rotation.retain(|a| !a.is_rotation());
    assert!(excursion_grid(&no_rotation).is_empty());
}

#[test]
fn the_rule_turns_back_and_keeps_within_delta_on_paper() {
    let s = Scenario::paper();
    let spec = ControllerSpec::parse("excursion:fwd5,fwd15,back10,0.5", &s, false).unwrap();
    for seed in [1, 2, 3] {
        let mut c = spec.make();
        let o = RunOptions {
            seed,
            record_scans: false,
            ..RunOptions::default()
        };
        let log = run_mission(&s, c.as_mut(), &o).unwrap();
        let m = &log.summary;
        assert!(m.reached, "seed {seed}: {:?}", m.outcome);
        assert_eq!(m.steps_over_delta, 0, "seed {seed}");
        // Only forward actions and rotations facing the goal; only backward ones and
        // rotations facing the start (the mission refuses anything else), and fwd15 only
        // behind the furthest point reached.
        let mut frontier = f64::INFINITY;
        for r in &log.steps {
            frontier = frontier.min(r.d_m);
            if r.action == "fwd15" {
                assert!(r.d_m - 2.25 >= frontier - 1e-9, "seed {seed}: {r:?}");
            }
        }
    }
}

#[test]
fn a_noise_free_continuation_is_the_prediction() {
    let s = Scenario::paper();
    let start = PlanState::start(&s).unwrap();
    let script = actions(
        &s,
        &[
            ("fwd5", 6),
            ("rotate", 1),
            ("back10", 3),
            ("rotate", 1),
            ("fwd15", 2),
        ],
    );
    let predicted = predict_sequence(&s, &start, &script, PriorMap::Scenario).unwrap();
    let o = RunOptions {
        truth_noise_scale: 0.0,
        record_scans: false,
        ..RunOptions::default()
    };
    let at = resume(&start);
    let mut c = Continuation::new(&s, &o, &at);
    for (k, &a) in script.iter().enumerate() {
        assert!(c.step(a).unwrap());
        let (p, q) = (c.p(), predicted[k + 1]);
        assert!((p - q).abs() <= 1e-9 * q, "step {k}: {p} vs {q}");
    }
    assert!((c.d_m() - (s.d0_m() - 6.0 * 0.75 + 3.0 * 1.5 - 2.0 * 2.25)).abs() < 1e-9);
}

#[test]
fn a_clone_continues_the_same_noise_and_seeds_differ() {
    let s = Scenario::paper();
    let start = PlanState::start(&s).unwrap();
    let at = resume(&start);
    let fwd = s.action_index("fwd5").unwrap();
    let o = RunOptions {
        seed: 7,
        record_scans: false,
        ..RunOptions::default()
    };
    let mut a = Continuation::new(&s, &o, &at);
    a.step(fwd).unwrap();
    let mut b = a.clone();
    for _ in 0..3 {
        a.step(fwd).unwrap();
        b.step(fwd).unwrap();
    }
    assert_eq!(a.p().to_bits(), b.p().to_bits());
    assert_eq!(a.filter().state(), b.filter().state());
    let o2 = RunOptions {
        seed: 8,
        ..o.clone()
    };
    let mut c = Continuation::new(&s, &o2, &at);
    for _ in 0..4 {
        c.step(fwd).unwrap();
    }
    assert_ne!(a.p().to_bits(), c.p().to_bits());
}

/// Sampled futures see what a turn back earns in SLAM (about 11 % lower `p` at the destination
/// on `paper` with the standard filter), the noise-free prediction only about half of it.
#[test]
fn sampled_futures_see_the_turn_back_gain_that_the_prediction_misses() {
    let s = Scenario::paper();
    let start = PlanState::start(&s).unwrap();
    let straight = actions(&s, &[("fwd5", 35)]);
    let excursion = actions(
        &s,
        &[
            ("fwd5", 20),
            ("rotate", 1),
            ("back15", 5),
            ("rotate", 1),
            ("fwd5", 35),
        ],
    );
    let at = resume(&start);
    let end_p = |script: &[usize], seed: u64| {
        let o = RunOptions {
            seed,
            record_scans: false,
            ..RunOptions::default()
        };
        let mut c = Continuation::new(&s, &o, &at);
        for &a in script {
            if c.d_m() <= 1e-9 {
                break;
            }
            c.step(a).unwrap();
        }
        c.p()
    };
    let n = 8;
    let mean = |script: &[usize]| (1..=n).map(|k| end_p(script, k)).sum::<f64>() / n as f64;
    let sampled_gain = 1.0 - mean(&excursion) / mean(&straight);
    let predicted = |script: &[usize]| {
        let mut x = start.clone();
        for &a in script {
            if x.d_m <= 1e-9 {
                break;
            }
            x = x.after(&s, a, PriorMap::Scenario).unwrap();
        }
        x.p(&s)
    };
    let predicted_gain = 1.0 - predicted(&excursion) / predicted(&straight);
    assert!(predicted_gain < 0.07, "predicted gain {predicted_gain}");
    assert!(sampled_gain > 0.09, "sampled gain {sampled_gain}");
}

#[test]
fn turn_back_specs_parse_and_bad_ones_say_why() {
    let s = Scenario::paper();
    let ok = ControllerSpec::parse("turn-back:4:excursion:fwd5,fwd15,back10,0.5", &s, false);
    assert_eq!(
        ok.unwrap().make().name(),
        "turn-back:4:excursion:fwd5,fwd15,back10,0.5,0.0003"
    );
    for (spec, needle) in [
        ("turn-back:4", "no base rule"),
        (
            "turn-back:x:excursion:fwd5,fwd15,back10,0.5",
            "PARTICLES = `x`",
        ),
        (
            "turn-back:0:excursion:fwd5,fwd15,back10,0.5",
            "give 1 to 256",
        ),
        ("turn-back:4:hysteresis", "not an excursion rule"),
        (
            "turn-back:4:excursion:fwd5,fwd15,back10,2",
            "LOWER must be in (0, 1)",
        ),
    ] {
        let e = ControllerSpec::parse(spec, &s, false).err().expect(spec);
        let text = e.to_string();
        assert!(text.contains(needle), "{spec}: {text}");
    }
}

/// The planner follows its base rule up to the first turn back, keeps within δ, and gives the
/// same run twice (its sampled futures are seeded by the decision step).
#[test]
fn the_turn_back_planner_follows_its_base_until_a_turn_back_and_is_deterministic() {
    let s = Scenario::paper();
    let base = ControllerSpec::parse("excursion:fwd5,fwd15,back10,0.5", &s, false).unwrap();
    let planner =
        ControllerSpec::parse("turn-back:2:excursion:fwd5,fwd15,back10,0.5", &s, false).unwrap();
    let o = RunOptions {
        seed: 2,
        record_scans: false,
        ..RunOptions::default()
    };
    let run = |spec: &ControllerSpec| run_mission(&s, spec.make().as_mut(), &o).unwrap();
    let (b, p) = (run(&base), run(&planner));
    let first_turn = b.steps.iter().position(|r| r.action == "rotate").unwrap();
    for k in 0..=first_turn {
        assert_eq!(b.steps[k].action, p.steps[k].action, "step {k}");
    }
    assert!(p.summary.reached, "{:?}", p.summary.outcome);
    assert_eq!(p.summary.steps_over_delta, 0);
    let again = run(&planner);
    assert_eq!(
        serde_json::to_string(&again.summary).unwrap(),
        serde_json::to_string(&p.summary).unwrap()
    );
}

/// The margin measured from one-step prediction errors: the runs are the missions of their
/// seeds (as many forward steps as the mission log has), the excess is real on `paper`, and the
/// margin is the largest excess rounded up to a whole number of quanta.
#[test]
fn the_measured_margin_is_the_largest_one_step_excess_rounded_up() {
    use tomslam::plan::excursion::{Excursion, ExcursionSetting};
    use tomslam::plan::margin::{MARGIN_QUANTUM, measure_margin, one_step_excess};
    let s = Scenario::paper();
    let setting = ExcursionSetting {
        new_ground: "fwd5".to_owned(),
        revisit: "fwd15".to_owned(),
        back: "back10".to_owned(),
        lower: 0.5,
        margin: 0.0,
    };
    let rule = Excursion::new(std::sync::Arc::new(s.clone()), setting.clone()).unwrap();
    let seed = 7;
    let excess = one_step_excess(&s, &rule, seed).unwrap();
    let mut again = rule.clone();
    let log = run_mission(
        &s,
        &mut again,
        &RunOptions {
            seed,
            record_scans: false,
            ..RunOptions::default()
        },
    )
    .unwrap();
    let forward = log
        .steps
        .iter()
        .filter(|st| st.action.starts_with("fwd"))
        .count();
    assert_eq!(excess.len(), forward);
    let max = excess.iter().copied().fold(f64::MIN, f64::max);
    assert!(
        max > 0.0,
        "the realised p never exceeded its prediction: {max}"
    );

    let m = measure_margin(&s, &[setting], seed, 2).unwrap();
    assert_eq!(m.runs, 2);
    assert!(m.steps > excess.len());
    assert!(m.max_excess >= max);
    assert!(m.margin >= m.max_excess && m.margin - m.max_excess < MARGIN_QUANTUM);
    let quanta = m.margin / MARGIN_QUANTUM;
    assert!((quanta - quanta.round()).abs() < 1e-6, "{}", m.margin);
}
