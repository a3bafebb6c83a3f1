//! Unit tests of `tomslam::model`.

use tomslam::model::*;

#[test]
fn paper_preset_round_trips_through_json() {
    let m = paper_model();
    m.validate().unwrap();
    let back = Model::from_json(&m.to_json()).unwrap();
    assert_eq!(m, back);
}

#[test]
fn sup_inf_match_dense_sampling() {
    let maps = [
        PMap::PowerLaw {
            alpha: -0.03025,
            beta: 0.58,
            p_floor: 0.0005,
            floor: Default::default(),
        },
        PMap::PowerLaw {
            alpha: 0.0061,
            beta: 0.47,
            p_floor: 0.0005,
            floor: Default::default(),
        },
        PMap::PowerLaw {
            alpha: -2.0,
            beta: 1.5,
            p_floor: 0.0,
            floor: Default::default(),
        },
        PMap::PowerLaw {
            alpha: -0.0363,
            beta: 0.61,
            p_floor: 0.0005,
            floor: FloorRule::Continuous,
        },
        PMap::PowerLaw {
            alpha: 0.0097,
            beta: 0.34,
            p_floor: 0.0005,
            floor: FloorRule::Continuous,
        },
        PMap::PowerLaw {
            alpha: -2.0,
            beta: 1.5,
            p_floor: 0.001,
            floor: FloorRule::Continuous,
        },
        // Increments that shrink as p grows (β < 0, a fit on the office floor) and a constant
        // increment (β = 0): convex, so the extremum is inside the cell.
        PMap::PowerLaw {
            alpha: 0.00026,
            beta: -0.253,
            p_floor: 0.0005,
            floor: Default::default(),
        },
        PMap::PowerLaw {
            alpha: 0.0002,
            beta: -0.58,
            p_floor: 0.0005,
            floor: FloorRule::Continuous,
        },
        PMap::PowerLaw {
            alpha: 0.001,
            beta: 0.0,
            p_floor: 0.0005,
            floor: Default::default(),
        },
        PMap::Tabulated {
            points: vec![[0.0, 0.002], [0.004, 0.001], [0.02, 0.03]],
        },
    ];
    for m in &maps {
        for (lo, hi) in [(0.0, 0.0004), (0.0003, 0.002), (0.001, 0.015), (0.2, 0.4)] {
            let n = 20000;
            let xs = (0..=n).map(|k| lo + (hi - lo) * k as f64 / n as f64);
            let (mut s, mut i) = (f64::NEG_INFINITY, f64::INFINITY);
            for x in xs {
                s = s.max(m.eval(x));
                i = i.min(m.eval(x));
            }
            assert!(m.sup_on(lo, hi) >= s - 1e-15, "{m:?} {lo} {hi}");
            assert!(m.sup_on(lo, hi) <= s + 1e-6);
            assert!(m.inf_on(lo, hi) <= i + 1e-15, "{m:?} {lo} {hi}");
            assert!(m.inf_on(lo, hi) >= i - 1e-6);
        }
    }
}

/// The continuous floor: constant below the floor, equal there to the smooth part from the
/// floor (no jump), never below the floor, and nondecreasing where the smooth part is, so a
/// backward drive can no longer land under the floor and make the next drive free.
#[test]
fn continuous_floor_has_no_jump_and_keeps_p_at_or_above_the_floor() {
    let map = |alpha: f64, floor| PMap::PowerLaw {
        alpha,
        beta: 0.6,
        p_floor: 0.0005,
        floor,
    };
    for alpha in [0.0097, -0.0363] {
        let c = map(alpha, FloorRule::Continuous);
        let g = |p: f64| p + alpha * p.powf(0.6);
        let at = c.eval(0.0005);
        assert!((at - g(0.0005).max(0.0005)).abs() < 1e-18);
        for p in [0.0, 1e-5, 0.0002, 0.000_499_999] {
            assert_eq!(c.eval(p), at, "α = {alpha}, p = {p}");
        }
        for k in 0..=300 {
            let p = 0.015 * k as f64 / 300.0;
            assert!(c.eval(p) >= 0.0005);
            assert!(c.eval(p + 1e-6) >= c.eval(p), "α = {alpha}, p = {p}");
        }
        assert!(c.is_nondecreasing_on(0.015));
    }
    // The paper's rule jumps: a forward drive from just under the floor raises p by nothing,
    // from the floor by g(0.0005) − 0.0005; a backward drive from 0.0008 lands below the floor.
    let paper = map(0.0097, FloorRule::Paper);
    assert_eq!(paper.eval(0.000_499), 0.0005);
    assert!(paper.eval(0.0005) > 0.0005 + 9e-5);
    assert!(map(-0.0363, FloorRule::Paper).eval(0.0008) < 0.0005);
    assert_eq!(map(-0.0363, FloorRule::Continuous).eval(0.0008), 0.0005);
    // JSON: the paper's rule is the default and is left out; the continuous one round-trips.
    let m = paper_model();
    assert!(!m.to_json().contains("\"floor\""));
    let mut c = m.clone();
    c.actions[0].p_map = map(0.0097, FloorRule::Continuous);
    assert!(c.to_json().contains("\"floor\": \"continuous\""));
    assert_eq!(Model::from_json(&c.to_json()).unwrap(), c);
}

#[test]
fn monotonicity_detection() {
    let m = paper_model();
    assert!(m.actions[0].p_map.is_nondecreasing_on(0.015));
    // The paper's floor makes the backward maps jump down at p = 0.0005.
    assert!(!m.actions[4].p_map.is_nondecreasing_on(0.015));
    assert!(m.actions[8].p_map.is_nondecreasing_on(0.015));
}
