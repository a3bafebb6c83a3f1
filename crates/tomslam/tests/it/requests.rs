//! The front ends' options are checked once, in `tomslam::request`: each refusal names the
//! option's field and shows its value in the front end's own spelling; valid values become
//! the configurations the commands ran before.

use tomslam::dp::ControlLaw;
use tomslam::dp::law::Lookup;
use tomslam::pipeline::ReproduceConfig;
use tomslam::request::{PlanRequest, PlanRequestError, ReproduceRequest, RobustnessRequest};
use tomslam::scenario::{Scenario, ScenarioSource};

#[test]
fn an_invalid_option_names_its_field_in_each_spelling() {
    let s = Scenario::paper();
    let e = RobustnessRequest {
        floor_check: Some(0.02),
        ..RobustnessRequest::default()
    }
    .config(&s)
    .unwrap_err();
    assert_eq!(e.field, "floor_check");
    assert_eq!(
        e.render("--floor-check", " "),
        "--floor-check 0.02: give a floor p between 0 and δ = 0.015"
    );
    assert_eq!(
        e.to_string(),
        "floor_check = 0.02: give a floor p between 0 and δ = 0.015"
    );
    // The bound is the scenario's δ, not a constant.
    let mut wide = s.clone();
    wide.task.delta = 0.03;
    assert!(
        RobustnessRequest {
            floor_check: Some(0.02),
            ..RobustnessRequest::default()
        }
        .config(&wide)
        .is_ok()
    );
    let twice = RobustnessRequest {
        noise: Some(vec![0.9, 0.9]),
        ..RobustnessRequest::default()
    }
    .config(&s)
    .unwrap_err();
    assert_eq!(
        twice.render("--noise", " "),
        "--noise: the factor 0.9 is given twice; give each once"
    );
}

#[test]
fn every_out_of_range_option_is_refused_by_field() {
    let s = Scenario::corridor();
    let reproduce = |r: ReproduceRequest| r.config(&s).map(|_| ()).map_err(|e| e.field);
    assert_eq!(
        reproduce(ReproduceRequest {
            runs: Some(0),
            ..ReproduceRequest::new(true, 1)
        }),
        Err("runs")
    );
    assert_eq!(
        reproduce(ReproduceRequest {
            w0_quantile: Some(f64::NAN),
            ..ReproduceRequest::new(true, 1)
        }),
        Err("w0_quantile")
    );
    assert_eq!(
        reproduce(ReproduceRequest {
            bootstrap: Some(100_001),
            ..ReproduceRequest::new(true, 1)
        }),
        Err("bootstrap")
    );
    let plan = |r: PlanRequest| match r.options(&s) {
        Err(PlanRequestError::Option(e)) => Some(e.field),
        _ => None,
    };
    for (field, request) in [
        (
            "runs",
            PlanRequest {
                runs: 0,
                ..PlanRequest::default()
            },
        ),
        (
            "budget",
            PlanRequest {
                budget: 100_001,
                ..PlanRequest::default()
            },
        ),
        (
            "margin",
            PlanRequest {
                margin: s.task.delta,
                ..PlanRequest::default()
            },
        ),
        (
            "particles",
            PlanRequest {
                particles: 0,
                ..PlanRequest::default()
            },
        ),
    ] {
        assert_eq!(plan(request), Some(field));
    }
}

#[test]
fn a_valid_request_is_the_configuration_the_commands_ran() {
    let s = Scenario::paper();
    let mut want = ReproduceConfig::quick(&s, 5);
    want.runs = 2;
    let got = ReproduceRequest {
        runs: Some(2),
        ..ReproduceRequest::new(true, 5)
    }
    .config(&s)
    .unwrap();
    assert_eq!(got, want);
    let r = RobustnessRequest::default().config(&s).unwrap();
    assert_eq!(r.noise_factors, [0.8, 0.9, 1.1, 1.2]);
    assert_eq!(r.reproduce.bootstrap, 0);
    assert!(!r.reproduce.two_models);
}

#[test]
fn a_bare_name_is_embedded_and_anything_else_a_file() {
    assert_eq!(
        ScenarioSource::of("paper".as_ref()),
        ScenarioSource::Embedded("paper")
    );
    for file in ["./paper", "paper.toml", "runs/paper"] {
        assert_eq!(
            ScenarioSource::of(file.as_ref()),
            ScenarioSource::File(file.as_ref()),
            "{file}"
        );
    }
    let e = ScenarioSource::of("atlantis".as_ref()).load().unwrap_err();
    assert!(
        e.to_string().contains("corridor") && e.to_string().contains("./atlantis.toml"),
        "{e}"
    );
    assert!(
        ScenarioSource::of("atlantis".as_ref())
            .input_file()
            .is_none()
    );
}

#[test]
fn a_law_from_parts_that_do_not_fit_is_an_error() {
    let names = vec!["a".to_owned(), "b".to_owned()];
    let law = |d: Vec<f64>, table: Vec<u8>| {
        ControlLaw::new(
            names.clone(),
            [vec![0.0, 1.0], vec![0.0]],
            d,
            Lookup::RoundUp,
            table,
            vec![1.0; 6],
        )
    };
    assert!(law(vec![0.0, 2.0], vec![0, 1, u8::MAX, 0, 1, 0]).is_ok());
    for (d, table) in [
        (vec![0.0], vec![0, 1, 0]),
        (vec![2.0, 0.0], vec![0; 6]),
        (vec![0.0, f64::NAN], vec![0; 6]),
        (vec![0.0, 2.0], vec![0; 5]),
        (vec![0.0, 2.0], vec![0, 1, 2, 0, 1, 0]),
    ] {
        assert!(law(d.clone(), table.clone()).is_err(), "{d:?} {table:?}");
    }
}
