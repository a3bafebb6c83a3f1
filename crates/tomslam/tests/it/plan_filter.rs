//! The covariance planner's prediction against the filter: the predicted p is the filter's
//! with noise-free truth (and the scenario's filter variant), conservative with the mapped
//! prior, the detections are the sensor's, and predicted actions keep the Loewner order its
//! dominance relies on.

use crate::plan_support::names;
use proptest::prelude::*;
use rand::SeedableRng;
use tomslam::control::Script;
use tomslam::ekf::EkfSlam;
use tomslam::geometry::Pose2;
use tomslam::mission::{RunOptions, run_mission};
use tomslam::plan::dominance::loewner_le;
use tomslam::plan::{
    PlanOptions, PlanState, PriorMap, detect, plan, predict_sequence, predicted_scan,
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
