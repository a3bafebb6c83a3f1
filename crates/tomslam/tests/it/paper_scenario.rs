//! The embedded `paper` scenario (calibrated by `tomslam calibrate`, issue 12): the paper's
//! regime, where driving all the way forward at any fixed speed passes `δ` before the
//! destination, and the pipeline's own collection and fit give increments close to the
//! published model's for every drive action over `p ∈ [0.003, 0.015]`. The target is
//! 20 %; the embedded calibration reaches 20–38 % (its header), so the test holds it to 40 %
//! and fails if a change makes it worse.

use tomslam::action::Motion;
use tomslam::calibrate::{REPORT_RANGE, match_paper};
use tomslam::control::Script;
use tomslam::mission::{RunOptions, run_mission};
use tomslam::scenario::{EMBEDDED, Scenario};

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
fn fitted_increments_are_within_40_percent_of_the_published_ones() {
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
            m.max_rel_error < 0.4,
            "{}: fitted increment {:.1} % off the published one",
            m.action,
            100.0 * m.max_rel_error
        );
    }
}
