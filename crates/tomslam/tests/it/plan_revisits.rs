//! What a turn back is worth to the planner's prediction: on `paper` a revisit of the beacons
//! behind lowers the predicted `p` ahead by a few per cent, on `corridor` by a third. The
//! prediction runs the filter's own recursion with zero innovations at the nominal mean, so
//! its Jacobians never move with the estimate: what a loop earns there is what a consistent
//! linearisation earns.

use tomslam::plan::{PlanState, PriorMap};
use tomslam::scenario::Scenario;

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
