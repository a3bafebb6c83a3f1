//! The smoother back end in the closed loop: its NEES over seeded runs against the χ² band,
//! with a power check (the same test fails a smoother told a quarter of the true process
//! noise), and determinism (the same seed gives the same bytes).

use tomslam::control::{Controller, Script};
use tomslam::mission::{RunOptions, run_mission};
use tomslam::progress::Silent;
use tomslam::scenario::{Backend, Scenario};
use tomslam::study::consistency::{Estimator, NeesOptions, Quantity, nees_monte_carlo};

/// Forward and back twice before going on: 399 s.
const TURN_BACKS: &str = "fwd15*5,rotate,back15*2,rotate,fwd15*4,rotate,back15*2,rotate,fwd15*4";
const RUNS: usize = 50;

fn pose_verdict(filter_noise_scale: f64) -> tomslam::study::consistency::NeesVerdict {
    let scenario = Scenario::corridor();
    let make = || -> Box<dyn Controller> {
        Box::new(Script::parse(TURN_BACKS, &scenario.actions).unwrap())
    };
    let options = NeesOptions {
        runs: RUNS,
        base_seed: 1,
        filter_noise_scale,
        ..NeesOptions::default()
    };
    let v = nees_monte_carlo(&scenario, make, Estimator::Smoother, &options, &Silent).unwrap();
    assert_eq!(v.estimator, Estimator::Smoother);
    let verdict = v.series_of(Quantity::Pose).unwrap().verdict();
    eprintln!(
        "smoother, Q x{filter_noise_scale}: pose mean {:.3}, {:.1} % in band (above {:.1} %, below {:.1} %)",
        verdict.time_mean,
        100.0 * verdict.share_in_band,
        100.0 * verdict.share_above,
        100.0 * verdict.share_below
    );
    verdict
}

#[test]
fn smoother_nees_is_in_band_on_the_turn_backs_and_fails_when_over_confident() {
    let matched = pose_verdict(1.0);
    assert!(
        matched.consistent,
        "matched smoother inconsistent: {matched:?}"
    );
    let over_confident = pose_verdict(0.25);
    assert!(
        !over_confident.consistent && over_confident.share_above > 0.5,
        "a smoother with a quarter of the process noise passed: {over_confident:?}"
    );
}

#[test]
fn smoother_mission_is_deterministic() {
    let mut scenario = Scenario::corridor();
    scenario.filter.backend = Backend::Smoother;
    let run = || {
        let mut c = Script::parse("fwd15*3,rotate,back15*2", &scenario.actions).unwrap();
        let log = run_mission(&scenario, &mut c, &RunOptions::default()).unwrap();
        serde_json::to_vec(&log).unwrap()
    };
    assert_eq!(run(), run());
}
