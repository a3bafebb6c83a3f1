//! Bad inputs give clear errors.

use tomslam::dp::{DpError, Problem, SolveOptions, solve_certified};
use tomslam::model::{Model, ModelError, PMap, paper_model};

#[test]
fn bad_problem_parameters() {
    let m = paper_model();
    assert!(matches!(
        Problem::new(m.clone(), 0.0, 26.0, 0.0),
        Err(DpError::BadParameter { field: "delta", .. })
    ));
    assert!(matches!(
        Problem::new(m.clone(), f64::NAN, 26.0, 0.0),
        Err(DpError::BadParameter { field: "delta", .. })
    ));
    let e = Problem::new(m.clone(), 0.015, 26.0, 0.02).unwrap_err();
    assert!(
        e.to_string().contains("p0") && e.to_string().contains("0.015"),
        "{e}"
    );
    let mut empty = m.clone();
    empty.actions.clear();
    assert!(matches!(
        Problem::new(empty, 0.015, 26.0, 0.0),
        Err(DpError::Model(ModelError::EmptyActionSet))
    ));
    let mut nan = m.clone();
    nan.actions[2].p_map = PMap::PowerLaw {
        alpha: f64::INFINITY,
        beta: 0.5,
        p_floor: 0.0005,
        floor: Default::default(),
    };
    let e = Problem::new(nan, 0.015, 26.0, 0.0).unwrap_err();
    assert!(
        e.to_string().contains("fwd10") && e.to_string().contains("alpha"),
        "{e}"
    );
    // β ≤ 0 is a power law only away from p = 0: accepted with a floor, refused without.
    for (beta, p_floor, ok) in [
        (-0.25, 0.0005, true),
        (0.0, 0.0005, true),
        (-0.25, 0.0, false),
        (0.0, 0.0, false),
    ] {
        let mut m2 = m.clone();
        m2.actions[0].p_map = PMap::PowerLaw {
            alpha: 0.0003,
            beta,
            p_floor,
            floor: Default::default(),
        };
        match Problem::new(m2, 0.015, 26.0, 0.0) {
            Ok(_) => assert!(ok, "β = {beta}, floor {p_floor} accepted"),
            Err(e) => {
                assert!(!ok, "β = {beta}, floor {p_floor}: {e}");
                let e = e.to_string();
                assert!(
                    e.contains("fwd5") && e.contains("beta") && e.contains("p_floor"),
                    "{e}"
                );
            }
        }
    }
    for (field, set) in [
        (
            "w1",
            (|a: &mut tomslam::model::ActionModel| a.w1 = -0.1) as fn(&mut _),
        ),
        ("margin", |a| a.margin = f64::NAN),
    ] {
        let mut bad = m.clone();
        set(&mut bad.actions[3]);
        let e = Problem::new(bad, 0.015, 26.0, 0.0).unwrap_err();
        assert!(
            e.to_string().contains("fwd15") && e.to_string().contains(field),
            "{e}"
        );
    }
    let pb = Problem::new(m, 0.015, 26.0, 0.0).unwrap();
    assert!(matches!(
        solve_certified(&pb, &SolveOptions { n_p: 1, n_d: None }),
        Err(DpError::GridTooSmall { field: "n_p", .. })
    ));
    assert!(matches!(
        solve_certified(
            &pb,
            &SolveOptions {
                n_p: 100,
                n_d: Some(1)
            }
        ),
        Err(DpError::GridTooSmall { field: "n_d", .. })
    ));
    assert!(matches!(
        solve_certified(
            &pb,
            &SolveOptions {
                n_p: 1 << 20,
                n_d: Some(1 << 20)
            }
        ),
        Err(DpError::GridTooLarge { .. })
    ));
}

#[test]
fn unreachable_start_names_state_and_delta() {
    // Only forward actions: the error grows without bound, 26 m cannot be covered.
    let mut m = paper_model();
    m.actions.truncate(1);
    let pb = Problem::new(m, 0.015, 26.0, 0.0).unwrap();
    let sol = solve_certified(
        &pb,
        &SolveOptions {
            n_p: 200,
            n_d: None,
        },
    )
    .unwrap();
    let e = tomslam::dp::certified::check_start(&pb, &sol).unwrap_err();
    let s = e.to_string();
    assert!(s.contains("p0 = 0") && s.contains("δ = 0.015"), "{s}");
}

#[test]
fn json_rejects_unknown_fields_and_bad_tables() {
    let mut j: serde_json::Value = serde_json::from_str(&paper_model().to_json()).unwrap();
    j["actions"][0]["p_map"]["alpah"] = 1.0.into();
    assert!(Model::from_json(&j.to_string()).is_err());
    let mut m = paper_model();
    m.actions[0].p_map = PMap::Tabulated {
        points: vec![[0.0, 0.001], [0.0, 0.002]],
    };
    assert!(matches!(m.validate(), Err(ModelError::BadTable { .. })));
}
