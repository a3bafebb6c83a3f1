//! The embedded `paper` scenario (calibrated by `tomslam calibrate`): the paper's
//! regime, where driving all the way forward at any fixed speed passes `δ` before the
//! destination, and the pipeline's own collection and fit give increments close to the
//! published model's for every drive action over `p ∈ [0.003, 0.015]`: within 20 %. With the paper's own `w_i0 = 0` (the
//! scenario's `[fit]`, with an admissibility margin proportional to `p` on the forward
//! actions) the fitted
//! model has a law from the start that does not owe its existence to the floor (it remains
//! with the floor at 1e-4).

use tomslam::action::Motion;
use tomslam::control::Script;
use tomslam::mission::{RunOptions, run_mission};
use tomslam::scenario::{EMBEDDED, Scenario};
use tomslam::study::calibrate::{REPORT_RANGE, match_paper};

#[test]
fn the_paper_scenario_is_embedded_by_name_and_valid() {
    let s = Scenario::paper();
    assert_eq!(s.name, "paper");
    assert_eq!(EMBEDDED[0].0, "paper");
    assert_eq!(Scenario::embedded("paper").unwrap(), s);
    assert_eq!(
        Scenario::embedded("corridor").unwrap(),
        Scenario::corridor()
    );
    assert!(Scenario::embedded("nope").is_err());
    assert!((s.d0_m() - 26.0).abs() < 1e-12);
    assert_eq!(s.world.beacons.len(), 21);
    assert_eq!(s.fit.weighting, tomslam::model::fit::Weighting::Relative);
    assert_eq!(s.fit.floor, tomslam::model::FloorRule::Continuous);
    assert_eq!(
        Scenario::corridor().fit.floor,
        tomslam::model::FloorRule::Paper
    );
}

#[test]
fn every_fixed_speed_driven_all_the_way_forward_passes_delta_before_the_destination() {
    let s = Scenario::paper();
    let delta = s.task.delta;
    for a in &s.actions {
        let Motion::Forward { .. } = a.motion else {
            continue;
        };
        let n = (s.d0_m() / a.delta_d_m().abs()).ceil() as usize;
        for seed in 1..=2 {
            let mut c = Script::parse(&format!("{}*{n}", a.name), &s.actions).unwrap();
            let opts = RunOptions {
                seed,
                record_scans: false,
                ..RunOptions::default()
            };
            let log = run_mission(&s, &mut c, &opts).unwrap();
            let before: Vec<_> = log.steps.iter().filter(|r| r.d_m > 1e-9).collect();
            let first = before.iter().find(|r| r.p > delta);
            assert!(
                first.is_some(),
                "{} seed {seed}: p stays ≤ δ all the way ({:?})",
                a.name,
                before.last().map(|r| r.p)
            );
            eprintln!(
                "{} seed {seed}: p > δ at d = {:.2} m; end p = {:.4}",
                a.name,
                first.map_or(0.0, |r| r.d_m),
                log.steps.last().map_or(0.0, |r| r.p)
            );
        }
    }
}

#[test]
fn fitted_increments_are_within_20_percent_of_the_published_ones() {
    // The data `tomslam reproduce --scenario paper` (seed 1) fits: the scenario's collection.
    let s = Scenario::paper();
    let matches = match_paper(&s, 1, 0.002, 12).unwrap().unwrap();
    assert_eq!(matches.len(), 8);
    for m in &matches {
        eprintln!(
            "{}: α = {:?}, β = {:?}, max error over {REPORT_RANGE:?} {:.1} %",
            m.action,
            m.alpha,
            m.beta,
            100.0 * m.max_rel_error
        );
    }
    for m in &matches {
        assert!(
            m.max_rel_error < 0.2,
            "{}: fitted increment {:.1} % off the published one",
            m.action,
            100.0 * m.max_rel_error
        );
    }
}

/// The scenario's bound: no model error (`w_i0 = 0`, as in the paper), but each forward action
/// admissible only where `f(p) + m_i p ≤ δ`, with `m_i` the 0.95 quantile of its upward errors
/// relative to `p` — so at least 95 % of each forward action's fitted rows end at or under
/// `f(p_k) + m_i p_k` — and no margin on backing up, which lowers `p` in every collected
/// transition from `p ≥ 0.002`, nor on rotating, which changes it by under 1e-4 of itself. With it the fitted model has a law from the start,
/// also with the floor at 1e-4; with the paper's bare `w_i0 = 0` it has one too, and backing
/// up beats driving on at δ.
#[test]
fn the_forward_margin_covers_its_quantile_and_leaves_a_law_from_the_start() {
    use tomslam::action::Motion;
    use tomslam::model::fit::{BoundShape, W0Rule};
    use tomslam::model::reach::progress_ratio;
    use tomslam::pipeline::fit::{BootstrapConfig, fit_stage};
    use tomslam::pipeline::{LOW_FLOOR, ReproduceConfig, has_law_with_floor, solve::solve_law};
    use tomslam::progress::Silent;
    let s = Scenario::paper();
    assert_eq!(s.fit.bound, BoundShape::ForwardMargin);
    assert_eq!(s.fit.w0_quantile, 0.95);
    assert_eq!(Scenario::corridor().fit.bound, BoundShape::Constant);
    assert_eq!(Scenario::corridor().fit.w0_quantile, 0.5);
    let mut config = ReproduceConfig::quick(&s, 1);
    assert_eq!(config.w0_rule, W0Rule::Quantile(0.95));
    let data = tomslam::collect::collect(&s, &s.collect, 1, &Silent).unwrap();
    let boot = BootstrapConfig {
        replicates: 0,
        seed: 1,
    };
    let fitted = fit_stage(&s, &data, config.w0_rule, boot).unwrap();
    for am in &fitted.model.actions {
        assert_eq!((am.w0, am.w1), (0.0, 0.0), "{}", am.action.name);
        let forward = matches!(am.action.motion, Motion::Forward { .. });
        assert_eq!(
            am.margin > 0.0,
            forward,
            "{}: m = {}",
            am.action.name,
            am.margin
        );
        let rows: Vec<_> = data
            .iter()
            .filter(|t| t.action == am.action.name && t.p_k >= 0.0005)
            .collect();
        if forward {
            let under = rows
                .iter()
                .filter(|t| t.p_k1 <= am.p_map.eval(t.p_k) + am.margin * t.p_k + 1e-15)
                .count();
            let share = under as f64 / rows.len() as f64;
            assert!(share >= 0.95, "{}: {share}", am.action.name);
            // The report's coverage of a margin is this one-sided share, over all rows.
            let reported = fitted
                .report
                .actions
                .iter()
                .find(|a| a.action == am.action.name)
                .and_then(|a| a.coverage)
                .unwrap();
            assert!(reported > 0.9, "{}: coverage {reported}", am.action.name);
        } else if matches!(am.action.motion, Motion::Rotate { .. }) {
            // Under the viewpoint gate a turn on the spot fuses only the beacons it brings
            // into view, so its heading noise can raise p, but by little: the pose's largest
            // variance is a position's (measured: at most 3.8e-5 of p from p ≥ 0.002).
            assert!(
                rows.iter()
                    .filter(|t| t.p_k >= 0.002)
                    .all(|t| t.p_k1 <= t.p_k * (1.0 + 1e-4)),
                "{} raised p by more than 1e-4 of it",
                am.action.name
            );
        } else if rows.iter().any(|t| t.p_k >= 0.002) {
            assert!(
                rows.iter()
                    .filter(|t| t.p_k >= 0.002)
                    .all(|t| t.p_k1 <= t.p_k),
                "{} raised p",
                am.action.name
            );
        }
    }
    assert!(solve_law(&fitted.model, &s, &config).is_ok());
    assert!(has_law_with_floor(&s, &data, &config, LOW_FLOOR).unwrap());
    config.w0_rule = W0Rule::Quantile(0.0);
    let bare = fit_stage(&s, &data, config.w0_rule, boot).unwrap();
    assert!(
        bare.model
            .actions
            .iter()
            .all(|a| a.w0 == 0.0 && a.margin == 0.0)
    );
    assert!(progress_ratio(&bare.model, s.task.delta).unwrap() > 1.0);
    assert!(solve_law(&bare.model, &s, &config).is_ok());
}
