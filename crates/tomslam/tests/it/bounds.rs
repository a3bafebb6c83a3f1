//! Honest model-error bounds: the coverage of each `w_i0`, the rotation's bound from its
//! observed changes, and the bootstrap over collection runs (deterministic for any number of
//! threads).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use tomslam::action::Heading;
use tomslam::collect::Transition;
use tomslam::model::fit::{FitRow, W0Rule, fit_model};
use tomslam::model::{PMap, paper_model};
use tomslam::pipeline::fit::{BootstrapConfig, bootstrap_runs, fit_stage};
use tomslam::scenario::Scenario;

fn row(action: &str, p_k: f64, p_next: f64) -> FitRow {
    FitRow {
        action: action.into(),
        p_k,
        p_next,
    }
}

/// Noisy power-law rows for fwd5: the median bound covers about half of them, the largest
/// residual all of the fitted ones.
#[test]
fn coverage_matches_the_quantile_rule() {
    let noise = Normal::new(0.0, 2e-5).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let rows: Vec<FitRow> = (0..201)
        .map(|k| {
            let p = 0.0005 + 0.0145 * k as f64 / 200.0;
            row(
                "fwd5",
                p,
                p + 0.0061 * p.powf(0.47) + noise.sample(&mut rng),
            )
        })
        .collect();
    let base = paper_model();
    let i = base.action_index("fwd5").unwrap();
    for (rule, lo, hi) in [
        (W0Rule::Quantile(0.5), 0.48, 0.53),
        (W0Rule::Quantile(0.9), 0.88, 0.92),
        (W0Rule::MaxAbs, 1.0, 1.0),
    ] {
        let (model, report) = fit_model(&base, &rows, 0.0005, rule).unwrap();
        let c = report.actions[i].coverage.unwrap();
        assert!((lo..=hi).contains(&c), "{rule:?}: coverage {c}");
        assert_eq!(model.actions[i].w0, report.actions[i].w0);
    }
    // An action without rows has no coverage.
    let (_, report) = fit_model(&base, &rows, 0.0005, W0Rule::MaxAbs).unwrap();
    assert_eq!(
        report.actions[0].coverage.is_some(),
        report.actions[0].rows > 0
    );
}

/// A rotation is the identity with `w_i0` from its observed changes by the same rule: one
/// large drop among small changes sets the largest-change bound, not the median one.
#[test]
fn rotation_bound_comes_from_its_observed_changes() {
    let changes = [1e-5, -1.2e-3, 2e-6, 3e-6, -4e-6, 5e-6, -6e-6];
    let rows: Vec<FitRow> = changes
        .iter()
        .enumerate()
        .map(|(k, c)| {
            row(
                "rotate",
                0.005 + 0.001 * k as f64,
                0.005 + 0.001 * k as f64 + c,
            )
        })
        .collect();
    let base = paper_model();
    let i = base.action_index("rotate").unwrap();
    let (model, report) = fit_model(&base, &rows, 0.0005, W0Rule::Quantile(0.5)).unwrap();
    assert_eq!(model.actions[i].p_map, PMap::Identity);
    assert!(report.actions[i].fit.is_none());
    // |changes| sorted: 2, 3, 4, 5, 6, 10, 1200 (×1e-6); the median is the 4th.
    assert!(
        (model.actions[i].w0 - 5e-6).abs() < 1e-18,
        "{}",
        model.actions[i].w0
    );
    let c = report.actions[i].coverage.unwrap();
    assert!((c - 4.0 / 7.0).abs() < 1e-12, "{c}");
    let (model, _) = fit_model(&base, &rows, 0.0005, W0Rule::MaxAbs).unwrap();
    assert!((model.actions[i].w0 - 1.2e-3).abs() < 1e-15);
}

/// Ten runs of synthetic transitions on two of the corridor's actions, each run's model errors
/// serially correlated along the run (AR(1), ρ = 0.95), as in SLAM, where consecutive
/// transitions share their map: the runs, not the rows, are independent.
fn synthetic_runs() -> Vec<Transition> {
    let s = Scenario::corridor();
    let innovation = Normal::new(0.0, 1e-5).unwrap();
    let mut out = Vec::new();
    for run in 0..10 {
        let mut rng = ChaCha8Rng::seed_from_u64(run as u64);
        for (name, a, b, sign) in [("fwd10", 0.013, 0.47, 1.0), ("back10", 0.0187, 0.56, -1.0)] {
            assert!(s.action_index(name).is_some());
            let mut e = 0.0;
            for step in 0..30 {
                let p = 0.001 + 0.0004 * step as f64;
                e = 0.95 * e + innovation.sample(&mut rng);
                out.push(Transition {
                    action: name.into(),
                    p_k: p,
                    p_k1: p + sign * a * p.powf(b) + e,
                    d_k: 10.0,
                    heading: if sign > 0.0 {
                        Heading::TowardGoal
                    } else {
                        Heading::TowardStart
                    },
                    run,
                    seed: run as u64,
                    step,
                    d_min_m: None,
                });
            }
        }
    }
    out
}

#[test]
fn bootstrap_is_deterministic_for_any_thread_count_and_wider_than_lm() {
    let s = Scenario::corridor();
    let data = synthetic_runs();
    let config = BootstrapConfig {
        replicates: 40,
        seed: 3,
    };
    let run_with = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| bootstrap_runs(&s, &data, W0Rule::Quantile(0.5), config))
    };
    let one = run_with(1);
    assert_eq!(one, run_with(3));
    let fitted = fit_stage(&s, &data, W0Rule::Quantile(0.5), config).unwrap();
    let i = s.action_index("fwd10").unwrap();
    let boot = fitted.table[i].bootstrap.clone().unwrap();
    assert_eq!(Some(&boot), one[i].as_ref());
    assert_eq!(boot.replicates, 40);
    let lm = fitted.table[i].alpha_ci95.unwrap();
    let alpha = fitted.table[i].alpha.unwrap();
    assert!(boot.alpha_ci95[0] <= alpha && alpha <= boot.alpha_ci95[1]);
    eprintln!("bootstrap {:?} LM {lm:?}", boot.alpha_ci95);
    // Serially correlated errors make runs the unit of independence: the LM interval, which assumes
    // independent rows, is narrower.
    assert!(
        boot.alpha_ci95[1] - boot.alpha_ci95[0] > lm[1] - lm[0],
        "bootstrap {:?} vs LM {lm:?}",
        boot.alpha_ci95
    );
    // Actions without data, and B = 0, have no interval.
    assert!(
        fitted.table[s.action_index("fwd5").unwrap()]
            .bootstrap
            .is_none()
    );
    let none = bootstrap_runs(
        &s,
        &data,
        W0Rule::Quantile(0.5),
        BootstrapConfig {
            replicates: 0,
            seed: 3,
        },
    );
    assert!(none.iter().all(Option::is_none));
}

/// The progress ratio by hand on the published model: the best backward action per metre at
/// δ is back7.5 (0.0175·0.015^0.6 / 1.125 m), the cheapest forward one fwd7.5
/// (0.0098·0.015^0.49 / 1.125 m); w0 on either side moves it the way it should.
#[test]
fn progress_ratio_of_the_published_model_by_hand() {
    use tomslam::model::reach::progress_ratio;
    let m = paper_model();
    let d: f64 = 0.015;
    let shrink = 0.0175 * d.powf(0.6) / 1.125;
    let growth = 0.0098 * d.powf(0.49) / 1.125;
    let r = progress_ratio(&m, d).unwrap();
    assert!((r - shrink / growth).abs() < 1e-12, "{r}");
    assert!((1.12..1.13).contains(&r), "{r}");
    // A model error on the backward actions eats the shrinking: the ratio falls below 1.
    let mut noisy = m.clone();
    for a in &mut noisy.actions {
        if a.action.name.starts_with("back") {
            a.w0 = 4e-4;
        }
    }
    assert!(progress_ratio(&noisy, d).unwrap() < 1.0);
    // Without backward actions there is no ratio.
    let mut forward_only = m;
    forward_only
        .actions
        .retain(|a| !a.action.name.starts_with("back"));
    assert_eq!(progress_ratio(&forward_only, d), None);
}
