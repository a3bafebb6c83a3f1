//! The ideal EKF (`jacobians = "ideal"`): every Jacobian at the true state, which the
//! simulation hands in. With a noise-free truth the truth is the estimate, so it is the
//! standard filter; with noise it is not, and the planner's prediction, which has no truth,
//! linearises at its estimate.

use tomslam::control::Script;
use tomslam::mission::{RunOptions, run_mission};
use tomslam::plan::{PlanState, PriorMap, predict_sequence};
use tomslam::scenario::{Jacobians, Scenario};

const SCRIPT: &str = "fwd10*6,rotate,back15*2,rotate,fwd10*6";

fn p_per_step(s: &Scenario, jacobians: Jacobians, truth_noise_scale: f64) -> Vec<f64> {
    let mut s = s.clone();
    s.filter.jacobians = jacobians;
    let mut c = Script::parse(SCRIPT, &s.actions).unwrap();
    let options = RunOptions {
        seed: 4,
        truth_noise_scale,
        record_scans: false,
        ..RunOptions::default()
    };
    run_mission(&s, &mut c, &options)
        .unwrap()
        .steps
        .iter()
        .map(|k| k.p)
        .collect()
}

#[test]
fn with_a_noise_free_truth_the_ideal_filter_is_the_standard_one() {
    let s = Scenario::paper();
    let standard = p_per_step(&s, Jacobians::Standard, 0.0);
    let ideal = p_per_step(&s, Jacobians::Ideal, 0.0);
    assert_eq!(standard.len(), ideal.len());
    for (k, (a, b)) in standard.iter().zip(&ideal).enumerate() {
        assert!((a - b).abs() <= 1e-9 * a.max(1e-12), "step {k}: {a} vs {b}");
    }
}

#[test]
fn with_noise_the_ideal_filter_linearises_elsewhere() {
    let s = Scenario::paper();
    let standard = p_per_step(&s, Jacobians::Standard, 1.0);
    let ideal = p_per_step(&s, Jacobians::Ideal, 1.0);
    let most = standard
        .iter()
        .zip(&ideal)
        .map(|(a, b)| (a - b).abs() / a.max(1e-12))
        .fold(0.0, f64::max);
    assert!(most > 1e-3, "largest relative difference {most}");
}

#[test]
fn the_planner_predicts_an_ideal_filter_at_its_estimate() {
    // The planner's prediction has no truth: for the ideal filter it is the standard one's.
    let mut s = Scenario::paper();
    let actions: Vec<usize> = std::iter::repeat_n(s.action_index("fwd10").unwrap(), 6).collect();
    let standard = predict_sequence(
        &s,
        &PlanState::start(&s).unwrap(),
        &actions,
        PriorMap::Scenario,
    )
    .unwrap();
    s.filter.jacobians = Jacobians::Ideal;
    let ideal = predict_sequence(
        &s,
        &PlanState::start(&s).unwrap(),
        &actions,
        PriorMap::Scenario,
    )
    .unwrap();
    assert_eq!(standard, ideal);
}
