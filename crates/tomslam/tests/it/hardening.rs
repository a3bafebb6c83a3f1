//! Bad input at the library's edges: the fit refuses empty data, absurd
//! values and a zero floor; a control law is checked against the scenario; a script is never
//! expanded; a diverging filter ends the mission with a typed error.

use tomslam::action::Heading;
use tomslam::control::Script;
use tomslam::dp::law::{ControlLaw, LawMismatch, Lookup};
use tomslam::mission::{MissionError, RunOptions, run_mission};
use tomslam::model::fit::{FitError, FitRow, W0Rule, fit_model};
use tomslam::model::paper_model;
use tomslam::scenario::Scenario;

fn row(p_k: f64, p_next: f64) -> FitRow {
    FitRow {
        action: "fwd15".to_owned(),
        p_k,
        p_next,
    }
}

#[test]
fn fit_refuses_empty_data_absurd_values_and_a_zero_floor() {
    let m = paper_model();
    assert!(matches!(
        fit_model(&m, &[], 0.0005, W0Rule::MaxAbs),
        Err(FitError::NoRows)
    ));
    let rows: Vec<FitRow> = (1..50)
        .map(|k| row(k as f64 * 1e-4, k as f64 * 1.1e-4))
        .collect();
    assert!(matches!(
        fit_model(&m, &rows, 0.0, W0Rule::MaxAbs),
        Err(FitError::BadFloor(_))
    ));
    let mut absurd = rows.clone();
    absurd[10] = row(1e300, 1e300);
    let e = fit_model(&m, &absurd, 0.0005, W0Rule::MaxAbs).unwrap_err();
    assert!(matches!(e, FitError::BadRow { row: 11, .. }), "{e}");
    assert!(fit_model(&m, &rows, 0.0005, W0Rule::MaxAbs).is_ok());
}

/// A 2 × 2 law per heading over the corridor's actions, every cell taking `action`.
fn law(action: u8, delta: f64, d0: f64) -> ControlLaw {
    let s = Scenario::corridor();
    let names = s.actions.iter().map(|a| a.name.clone()).collect();
    ControlLaw::new(
        names,
        [vec![0.0, delta], vec![0.0, delta]],
        vec![0.0, d0],
        Lookup::RoundUp,
        vec![action; 8],
        vec![1.0; 8],
    )
    .unwrap()
}

#[test]
fn a_law_is_checked_against_the_scenario() {
    let s = Scenario::corridor();
    let (delta, d0) = (s.task.delta, s.d0_m());
    let rotate = s.action_index("rotate").unwrap() as u8;
    assert_eq!(
        law(rotate, delta, d0).check_against(&s.actions, delta, d0),
        Ok(())
    );
    let fwd = s.action_index("fwd15").unwrap() as u8;
    let e = law(fwd, delta, d0)
        .check_against(&s.actions, delta, d0)
        .unwrap_err();
    assert!(
        matches!(
            e,
            LawMismatch::NotAllowed {
                heading: Heading::TowardStart,
                ..
            }
        ),
        "{e}"
    );
    let e = law(rotate, 0.02, d0)
        .check_against(&s.actions, delta, d0)
        .unwrap_err();
    assert!(matches!(e, LawMismatch::Problem { what: "δ", .. }), "{e}");
    let e = law(u8::MAX, delta, d0)
        .check_against(&s.actions, delta, d0)
        .unwrap_err();
    assert_eq!(e, LawMismatch::Empty);
}

#[test]
fn law_csv_rejects_nan_and_negative_values_naming_the_line() {
    let head = "heading,p,d,action,value\n";
    for bad in [
        "toward_goal,0,0,fwd15,NaN\n",
        "toward_goal,0,0,fwd15,-1\n",
        "toward_goal,0,0,fwd15,inf\n",
    ] {
        let names = Scenario::corridor()
            .actions
            .iter()
            .map(|a| a.name.clone())
            .collect();
        let e = ControlLaw::read_csv(format!("{head}{bad}").as_bytes(), names, Lookup::RoundUp)
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2") && e.contains("value"), "{bad}: {e}");
    }
}

#[test]
fn a_script_of_a_million_actions_costs_no_memory() {
    let s = Scenario::corridor();
    let script = Script::parse("fwd15*1000000,rotate", &s.actions).unwrap();
    assert_eq!(script.len(), 1_000_001);
    assert!(Script::parse("fwd15*0", &s.actions).is_err());
    assert!(Script::parse(",,", &s.actions).is_err());
}

#[test]
fn the_time_limit_is_checked_inside_an_action() {
    // A rotation of 36 s under a 10 s limit: the run stops at the limit, not after the action.
    let mut s = Scenario::corridor();
    s.task.time_limit_s = 10.0;
    let mut c = Script::parse("rotate", &s.actions).unwrap();
    let log = run_mission(&s, &mut c, &RunOptions::default()).unwrap();
    assert!(!log.summary.reached);
    assert!(
        (log.summary.time_s - 10.0).abs() < 0.2,
        "{}",
        log.summary.time_s
    );
}

#[test]
fn a_diverging_filter_is_a_typed_error_not_nan() {
    // Noise far beyond the scenario's limits, set past validation: the covariance overflows.
    let mut s = Scenario::corridor();
    s.robot.noise.v_floor_m_per_s = 1e300;
    let mut c = Script::parse("fwd15*3", &s.actions).unwrap();
    let e = run_mission(&s, &mut c, &RunOptions::default()).unwrap_err();
    assert!(matches!(e, MissionError::FilterDiverged { .. }), "{e}");
}

#[test]
fn oversized_solves_are_refused_before_any_work() {
    use tomslam::dp::paper::{PaperOptions, solve_paper};
    use tomslam::dp::{DpError, Problem, SolveOptions, solve_certified};
    let problem = Problem::from_model(paper_model(), None, None, None).unwrap();
    let paper = PaperOptions {
        n_p: 1000,
        ..PaperOptions::default()
    };
    assert!(matches!(
        solve_paper(&problem, &paper),
        Err(DpError::PaperTooLarge { .. })
    ));
    let huge = SolveOptions {
        n_p: 10,
        n_d: Some(2_666_668),
    };
    let e = solve_certified(&problem, &huge).unwrap_err();
    assert!(matches!(e, DpError::GridTooLarge { .. }), "{e}");
    assert!(e.to_string().contains("more than the limit"), "{e}");
}

/// A huge value is named in scientific notation, not with its 301 digits.
#[test]
fn an_absurd_noise_level_is_named_briefly() {
    let text = tomslam::scenario::CORRIDOR_TOML.replace(
        "sigma_v_floor_m_per_s = 0.00325",
        "sigma_v_floor_m_per_s = 1e300",
    );
    let err = tomslam::scenario::Scenario::from_toml_str(&text)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("`robot.sigma_v_floor_m_per_s` = 1e300: must be at most 10"),
        "{err}"
    );
}
