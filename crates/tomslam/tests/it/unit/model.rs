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
        },
        PMap::PowerLaw {
            alpha: 0.0061,
            beta: 0.47,
            p_floor: 0.0005,
        },
        PMap::PowerLaw {
            alpha: -2.0,
            beta: 1.5,
            p_floor: 0.0,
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

#[test]
fn monotonicity_detection() {
    let m = paper_model();
    assert!(m.actions[0].p_map.is_nondecreasing_on(0.015));
    // The paper's floor makes the backward maps jump down at p = 0.0005.
    assert!(!m.actions[4].p_map.is_nondecreasing_on(0.015));
    assert!(m.actions[8].p_map.is_nondecreasing_on(0.015));
}
