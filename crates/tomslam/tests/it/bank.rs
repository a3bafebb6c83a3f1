//! The bank of models (`tomslam::bank`): the transition likelihood against an independent
//! Laplace density, the matcher's choice and hysteresis, the bank file's checks, and a bank in
//! the closed loop that marks every step with its active member.

use proptest::prelude::*;
use rand::SeedableRng;
use rand_distr::Distribution;
use statrs::distribution::Continuous;
use std::sync::{Arc, OnceLock};
use tomslam::bank::{BankController, BankFile, BankMember, Matcher, transition_log_likelihood};
use tomslam::control::LawController;
use tomslam::dp::Problem;
use tomslam::dp::certified::{SolveOptions, solve_certified};
use tomslam::mission::{RunOptions, run_mission};
use tomslam::model::{Model, PMap};
use tomslam::scenario::Scenario;

/// The paper's published model with its forward and backward coefficients scaled by `k`, and
/// a bound of `w` on every drive.
fn scaled_paper(k: f64, w: f64) -> Model {
    let mut m = Model::preset("paper").unwrap();
    for a in &mut m.actions {
        if let PMap::PowerLaw { alpha, .. } = &mut a.p_map {
            *alpha *= k;
            a.w0 = w;
        }
    }
    m
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// The log-likelihood is the log-density of a Laplace distribution centred on the model's
    /// prediction whose median absolute deviation is the model's bound (statrs' density).
    #[test]
    fn the_likelihood_is_a_laplace_density_with_the_bound_as_median(
        p in 0.0005f64..0.03,
        e in -0.01f64..0.01,
        w in 1e-6f64..1e-3,
    ) {
        let m = scaled_paper(1.0, w);
        let a = &m.actions[m.action_index("fwd10").unwrap()];
        let predicted = a.p_map.eval(p);
        let got = transition_log_likelihood(a, p, predicted + e).unwrap();
        let b = w / std::f64::consts::LN_2;
        let laplace = statrs::distribution::Laplace::new(0.0, b).unwrap();
        // statrs takes the logarithm of the density, which loses digits once the density is
        // subnormal (|e|/b past about 708): the reference holds where it is a normal number.
        prop_assume!(laplace.pdf(e) >= f64::MIN_POSITIVE);
        let want = laplace.ln_pdf(e);
        prop_assert!((got - want).abs() <= 1e-9 * want.abs().max(1.0), "{got} vs {want}");
    }

    /// With every member alike no transition moves the choice; a member that explains the
    /// data better takes over only once its lead passes the margin.
    #[test]
    fn the_matcher_switches_only_past_its_margin(
        lls in proptest::collection::vec((-10.0f64..10.0, -10.0f64..10.0), 1..40),
        window in 1usize..10,
        margin in 0.0f64..5.0,
    ) {
        let mut same = Matcher::new(3, window, margin);
        let mut two = Matcher::new(2, window, margin);
        for &(a, b) in &lls {
            same.observe(&[a, a, a]);
            prop_assert_eq!(same.active(), 0);
            let before = two.active();
            let switched = two.observe(&[a, b]);
            let s = two.scores();
            prop_assert_eq!(switched, two.active() != before);
            if switched {
                prop_assert!(s[two.active()] - s[before] > margin);
            } else {
                // Not switching means the active one is not beaten by more than the margin.
                prop_assert!(s[1 - two.active()] - s[two.active()] <= margin);
            }
        }
    }
}

/// Transitions drawn from one member's own model and error distribution make that member
/// active and keep it so, whichever member starts.
#[test]
fn the_matcher_finds_the_model_the_data_comes_from() {
    let members = [
        scaled_paper(1.0, 5e-5),
        scaled_paper(2.0, 5e-5),
        scaled_paper(0.5, 5e-5),
    ];
    let fwd = members[0].action_index("fwd10").unwrap();
    for (truth, model) in members.iter().enumerate() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(truth as u64);
        let noise = rand_distr::Uniform::new(-5e-5, 5e-5).unwrap();
        let mut m = Matcher::new(members.len(), 6, 2.0);
        let mut p = 0.001;
        let mut active = Vec::new();
        for _ in 0..30 {
            let next = (model.actions[fwd].p_map.eval(p) + noise.sample(&mut rng)).max(0.0005);
            let l: Vec<f64> = members
                .iter()
                .map(|mm| transition_log_likelihood(&mm.actions[fwd], p, next).unwrap())
                .collect();
            m.observe(&l);
            active.push(m.active());
            p = if next > 0.012 { 0.001 } else { next };
        }
        assert!(
            active[10..].iter().all(|&a| a == truth),
            "{truth}: {active:?}"
        );
    }
}

#[test]
fn bank_files_are_checked_field_by_field() {
    let member = |name: &str| {
        format!("[[member]]\nname = \"{name}\"\nmodel = \"m.json\"\nlaw = \"l.csv\"\n")
    };
    let ok = BankFile::parse(&format!("window = 4\n{}{}", member("a"), member("b"))).unwrap();
    assert_eq!((ok.window, ok.member.len()), (4, 2));
    assert_eq!(ok.switch_margin, tomslam::bank::DEFAULT_SWITCH_MARGIN);
    for (text, says) in [
        (String::new(), "member: 0 members"),
        (format!("window = 0\n{}", member("a")), "window = 0"),
        (
            format!("switch_margin = -1.0\n{}", member("a")),
            "switch_margin = -1",
        ),
        (
            format!("{}{}", member("a"), member("a")),
            "member[1].name = \"a\"",
        ),
        (member(" "), "member[0].name"),
        (
            format!("windows = 3\n{}", member("a")),
            "unknown field `windows`",
        ),
    ] {
        let e = BankFile::parse(&text).unwrap_err();
        assert!(e.contains(says), "{text:?}: {e}");
    }
}

/// The law of `model` on `paper`'s problem, and its controller named `name`.
fn member(name: &str, model: Model, scenario: &Scenario) -> BankMember {
    let problem = Problem::from_model(
        model.clone(),
        Some(scenario.task.delta),
        Some(scenario.d0_m()),
        None,
    )
    .unwrap();
    let law = solve_certified(
        &problem,
        &SolveOptions {
            n_p: 300,
            n_d: None,
        },
    )
    .unwrap()
    .control_law(&problem);
    let speeds: Vec<f64> = scenario.actions.iter().map(|a| a.delta_d_m()).collect();
    let law = LawController::new(
        Arc::new(law),
        &scenario.actions,
        Arc::new(move |i, _| -speeds[i]),
        name,
    )
    .unwrap();
    BankMember {
        name: name.to_owned(),
        model: Arc::new(model),
        law,
    }
}

fn bank() -> BankController {
    static BANK: OnceLock<BankController> = OnceLock::new();
    BANK.get_or_init(|| {
        let s = Scenario::paper();
        let members = vec![
            member("slow growth", scaled_paper(0.25, 3e-5), &s),
            member("published", scaled_paper(1.0, 3e-5), &s),
        ];
        BankController::new(members, &s.actions, 4, 2.0).unwrap()
    })
    .clone()
}

/// In the closed loop every step names the member that decided it, the summary counts them,
/// and a bank whose first member under-predicts `paper`'s growth fourfold hands over to the
/// published model; the same seed gives the same steps.
#[test]
fn a_bank_in_the_closed_loop_marks_each_step_with_its_member() {
    let s = Scenario::paper();
    let run = |seed| {
        let mut c = bank();
        run_mission(
            &s,
            &mut c,
            &RunOptions {
                seed,
                ..RunOptions::default()
            },
        )
        .unwrap()
    };
    let log = run(3);
    let decided = &log.steps[..log.steps.len() - 1];
    assert!(decided.iter().all(|r| {
        r.decided_by
            .as_deref()
            .is_some_and(|n| n.starts_with("slow growth") || n.starts_with("published"))
    }));
    let first = decided[0].decided_by.as_deref().unwrap();
    assert_eq!(first, "slow growth");
    let counted: usize = log.summary.decided_by.values().sum();
    assert_eq!(counted, decided.len());
    let published =
        log.summary.decided_by("published") + log.summary.decided_by("published: recovery");
    assert!(
        published * 2 > decided.len(),
        "{:?}",
        log.summary.decided_by
    );
    let again = run(3);
    assert_eq!(format!("{:?}", log.steps), format!("{:?}", again.steps));
}

/// A study's member with or without a law from the start.
fn member_fit(name: &str, law: bool) -> tomslam::pipeline::bank::MemberFit {
    tomslam::pipeline::bank::MemberFit {
        name: name.to_owned(),
        collection_runs: 1,
        transitions: 1,
        dp: law.then(|| tomslam::pipeline::solve::DpSummary {
            n_p: 10,
            n_d: 10,
            v_upper_s: 2.0,
            v_lower_s: 1.0,
            rollout_time_s: 1.0,
            rollout_worst_case_s: 2.0,
            rollout_actions: "fwd5".to_owned(),
        }),
        dp_infeasible: (!law).then(|| "none".to_owned()),
    }
}

#[test]
fn a_studys_bank_file_parses_and_lists_exactly_the_members_with_a_law() {
    use tomslam::pipeline::bank::{BankStudy, POOLED, bank_toml, member_dir};
    let study = BankStudy {
        target: "paper".to_owned(),
        runs: 1,
        seed: 1,
        window: 5,
        switch_margin: 1.5,
        members: vec![
            member_fit("my \"env\"", true),
            member_fit("no law", false),
            member_fit("corridor", true),
        ],
        pooled: member_fit(POOLED, true),
        controllers: Vec::new(),
        skipped: Vec::new(),
    };
    let file = BankFile::parse(&bank_toml(&study)).unwrap();
    assert_eq!((file.window, file.switch_margin), (5, 1.5));
    let names: Vec<&str> = file.member.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["my \"env\"", "corridor"]);
    assert_eq!(
        file.member[0].law,
        std::path::PathBuf::from("my__env_/control_law.csv")
    );
    assert_eq!(member_dir(".hidden/x"), "_.hidden_x");
    assert_eq!(member_dir(""), "_");
}

/// Transitions of every drive of `scenario` from a known power law, with alternating errors
/// of ±`e` and a ±`e` step on every rotation.
fn synthetic_transitions(scenario: &Scenario, e: f64) -> Vec<tomslam::collect::Transition> {
    let mut out = Vec::new();
    for a in &scenario.actions {
        for k in 0..60 {
            let p = 0.001 + 0.013 * k as f64 / 59.0;
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            let forward = a.name.starts_with("fwd");
            let next = match (a.name.as_str(), forward) {
                ("rotate", _) => p + sign * e,
                (_, true) => p + 0.004 * p.powf(0.5) + sign * e * (1.0 + k as f64 / 60.0),
                (_, false) => p - 0.01 * p.powf(0.7) + sign * e * (1.0 + k as f64 / 60.0),
            };
            out.push(tomslam::collect::Transition {
                action: a.name.clone(),
                p_k: p,
                p_k1: next.max(0.0),
                d_k: 10.0,
                heading: tomslam::action::Heading::TowardGoal,
                run: k % 4,
                seed: 1,
                step: k,
                d_min_m: None,
            });
        }
    }
    out
}

/// The model the bank matches on is the law's fit with median bounds: the same α and β, and a
/// bound above 0 on every drive, also where the scenario's own rule (`paper`'s forward
/// margins) leaves its law's model with none.
#[test]
fn the_matching_model_is_the_same_fit_with_median_bounds() {
    use tomslam::model::fit::W0Rule;
    use tomslam::pipeline::fit::{BootstrapConfig, fit_matching_model, fit_stage};
    let e = 2e-5;
    for name in ["paper", "corridor"] {
        let scenario = Scenario::embedded(name).unwrap();
        let data = synthetic_transitions(&scenario, e);
        let rule = W0Rule::Quantile(scenario.fit.w0_quantile);
        let none = BootstrapConfig {
            replicates: 0,
            seed: 1,
        };
        let own = fit_stage(&scenario, &data, rule, none).unwrap().model;
        let matching = fit_matching_model(&scenario, &data).unwrap();
        let mut bounded = 0;
        for (a, b) in own.actions.iter().zip(&matching.actions) {
            assert_eq!(a.p_map, b.p_map, "{name} {}", a.action.name);
            if let PMap::PowerLaw { .. } = a.p_map {
                // Half the errors are below the median: the bound lies within their range.
                assert!(
                    b.w0 > 0.5 * e && b.w0 < 2.1 * e,
                    "{name} {}: {}",
                    a.action.name,
                    b.w0
                );
                assert_eq!((b.w1, b.margin), (0.0, 0.0));
                bounded += 1;
            }
        }
        assert_eq!(bounded, 8, "{name}");
        if name == "paper" {
            // Its own rule leaves no bound on its law's model: nothing to match on.
            assert!(own.actions.iter().all(|a| a.w0 == 0.0), "{own:?}");
        }
    }
}
