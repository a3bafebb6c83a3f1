//! What a turn back is worth on `paper` and on `corridor`, predicted and in SLAM. The planner's
//! prediction runs the filter's own recursion with zero innovations along the nominal path:
//! on `paper` a revisit of the beacons behind lowers the predicted `p` ahead by a few per cent,
//! on `corridor` by a third. In SLAM the first-estimates filter realises the predicted numbers;
//! the standard filter and the ideal EKF (Jacobians at the true, noisy trajectory, consistent)
//! gain about twice as much: on a noise-free trajectory all three are the prediction, and the
//! realised trajectory's noise is what makes the loop pay.

use tomslam::control::Script;
use tomslam::mission::{RunOptions, run_mission};
use tomslam::plan::{PlanState, PriorMap};
use tomslam::scenario::{Jacobians, Scenario};

/// Predicted `p` at the destination for `fwd5` all the way, and for `fwd5` with one
/// excursion after `turn_after` actions: rotate, `back15` five times, rotate.
fn destination_p(s: &Scenario, turn_after: usize) -> (f64, f64) {
    let [fwd, back, rotate] = ["fwd5", "back15", "rotate"].map(|n| s.action_index(n).unwrap());
    let step = |st: &PlanState, a: usize| st.after(s, a, PriorMap::Scenario).unwrap();
    let mut straight = PlanState::start(s).unwrap();
    let mut turn_point = None;
    for k in 0.. {
        if k == turn_after {
            turn_point = Some(straight.clone());
        }
        if straight.d_m <= 1e-9 {
            break;
        }
        straight = step(&straight, fwd);
    }
    let mut x = step(
        &turn_point.expect("the turn lies before the destination"),
        rotate,
    );
    for _ in 0..5 {
        x = step(&x, back);
    }
    x = step(&x, rotate);
    while x.d_m > 1e-9 {
        x = step(&x, fwd);
    }
    (straight.p(s), x.p(s))
}

#[test]
fn a_turn_back_earns_little_in_the_prediction_on_paper_and_much_on_the_corridor() {
    let paper = Scenario::paper();
    let delta = paper.task.delta;
    // Turn back after 15 m (20 actions of 0.75 m).
    let (straight, excursion) = destination_p(&paper, 20);
    let gain = 1.0 - excursion / straight;
    // Measured: 0.01750 straight, 0.01654 after the excursion (5.5 % lower).
    assert!(straight > 1.1 * delta, "fwd5 all the way: p = {straight}");
    assert!(excursion > delta, "after one excursion: p = {excursion}");
    assert!(
        gain > 0.0 && gain < 0.10,
        "paper: a turn back lowers p by {gain}"
    );

    let corridor = Scenario::corridor();
    let (straight, excursion) = destination_p(&corridor, 20);
    let gain_corridor = 1.0 - excursion / straight;
    // Measured: 0.00817 straight, 0.00505 after the excursion (38 % lower).
    assert!(
        gain_corridor > 0.25,
        "corridor: a turn back lowers p by {gain_corridor}"
    );
}

/// Mean over seeds 1–8 of the largest `p` at a decision step of SLAM running `script`.
fn realised_max_p(s: &Scenario, script: &str) -> f64 {
    let seeds = 1..=8u64;
    let n = seeds.clone().count() as f64;
    seeds
        .map(|seed| {
            let mut c = Script::parse(script, &s.actions).unwrap();
            let options = RunOptions {
                seed,
                record_scans: false,
                ..RunOptions::default()
            };
            let log = run_mission(s, &mut c, &options).unwrap();
            assert!(log.summary.reached, "{script}, seed {seed}");
            log.steps.iter().map(|k| k.p).fold(0.0, f64::max)
        })
        .sum::<f64>()
        / n
}

#[test]
fn in_slam_the_standard_and_the_ideal_filter_gain_twice_what_first_estimates_and_the_prediction_do()
{
    // fwd5 all the way, and with the excursion of `destination_p` after 15 m; p grows on the
    // way, so the largest p at a decision step is the one at the destination.
    let straight = "fwd5*35";
    let excursion = "fwd5*20,rotate,back15*5,rotate,fwd5*35";
    let paper = Scenario::paper();
    let (predicted_straight, predicted_excursion) = destination_p(&paper, 20);
    let with = |jacobians| {
        let mut s = paper.clone();
        s.filter.jacobians = jacobians;
        (realised_max_p(&s, straight), realised_max_p(&s, excursion))
    };
    let (a, b) = with(Jacobians::FirstEstimates);
    // Measured (seeds 1–8): 0.01760 and 0.01651, against the prediction's 0.01750 and 0.01654.
    assert!(
        (a / predicted_straight - 1.0).abs() < 0.02,
        "{a} vs {predicted_straight}"
    );
    assert!(
        (b / predicted_excursion - 1.0).abs() < 0.02,
        "{b} vs {predicted_excursion}"
    );
    let fej_gain = 1.0 - b / a;
    // Measured: standard 0.01677 and 0.01446 (13.8 %), ideal 0.01701 and 0.01464 (13.9 %),
    // against first estimates' 6.2 %.
    for jacobians in [Jacobians::Standard, Jacobians::Ideal] {
        let (a, b) = with(jacobians);
        assert!(
            a < 0.985 * predicted_straight,
            "{jacobians}: {a} vs {predicted_straight}"
        );
        let gain = 1.0 - b / a;
        assert!(
            gain > 1.5 * fej_gain,
            "{jacobians} {gain} vs first estimates {fej_gain}"
        );
    }
}
