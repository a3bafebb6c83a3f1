//! `tomslam::study::calibrate`: the options are checked, the knobs change what they say, and a
//! small search improves its objective deterministically.

use tomslam::progress::Silent;
use tomslam::scenario::{ActionConfig, ScenarioConfig};
use tomslam::study::calibrate::*;

/// The corridor cut down to one forward and one backward action, one short collection run:
/// an evaluation costs a fraction of a second.
fn tiny() -> ScenarioConfig {
    let mut c = ScenarioConfig::from_toml_str(tomslam::scenario::CORRIDOR_TOML).unwrap();
    c.actions
        .retain(|a: &ActionConfig| ["fwd15", "back15", "rotate"].contains(&a.name.as_str()));
    c.collect.seeds_per_pair = 1;
    c.collect.steps_per_run = 40;
    c.collect.boost_fractions = vec![0.0];
    c
}

#[test]
fn options_are_checked_naming_the_option() {
    let base = tiny();
    let err = |o: CalibrateOptions| calibrate(&base, &o, &Silent).unwrap_err().to_string();
    let o = CalibrateOptions::new(vec![Knob::MaxRange], "x");
    assert!(
        err(CalibrateOptions {
            max_evals: 1,
            ..o.clone()
        })
        .contains("max_evals")
    );
    assert!(
        err(CalibrateOptions {
            knobs: vec![],
            ..o.clone()
        })
        .contains("knobs")
    );
    let twice = vec![Knob::MaxRange, Knob::MaxRange];
    assert!(
        err(CalibrateOptions {
            knobs: twice,
            ..o.clone()
        })
        .contains("at most once")
    );
    assert!(
        err(CalibrateOptions {
            p_lo: 0.02,
            ..o.clone()
        })
        .contains("p_lo")
    );
    assert!(
        err(CalibrateOptions {
            p_lo: f64::NAN,
            ..o.clone()
        })
        .contains("p_lo")
    );
    assert!(
        err(CalibrateOptions {
            n_grid: 1,
            ..o.clone()
        })
        .contains("n_grid")
    );
    assert!(
        err(CalibrateOptions {
            name: " ".into(),
            ..o.clone()
        })
        .contains("name")
    );
    assert!(
        Knob::parse("max_rang")
            .unwrap_err()
            .to_string()
            .contains("max_range")
    );
    // Fins cannot be scaled where there are none.
    let mut open = base.clone();
    open.world.walls.truncate(2);
    let o = CalibrateOptions::new(vec![Knob::FinDepthScale], "x");
    let e = calibrate(&open, &o, &Silent).unwrap_err().to_string();
    assert!(e.contains("no fins"), "{e}");
    // Nothing to compare without the paper's action names.
    let mut renamed = base.clone();
    for a in &mut renamed.actions {
        a.name = format!("my_{}", a.name);
    }
    let o = CalibrateOptions::new(vec![Knob::MaxRange], "x");
    let e = calibrate(&renamed, &o, &Silent).unwrap_err().to_string();
    assert!(e.contains("named like the paper"), "{e}");
}

#[test]
fn knobs_change_the_fields_they_name() {
    let base = tiny();
    let knobs = [
        Knob::VVarPerSpeed,
        Knob::SpeedNoiseScale,
        Knob::MaxRange,
        Knob::FinDepthScale,
    ];
    let c = candidate(&base, &knobs, &[1e-3, 0.5, 7.0, 0.5], "c").unwrap();
    assert_eq!(c.name, "c");
    assert_eq!(c.robot.sigma_v_var_per_speed_m_per_s, 1e-3);
    assert_eq!(
        c.robot.sigma_v_per_speed,
        0.5 * base.robot.sigma_v_per_speed
    );
    assert_eq!(c.sensor.max_range_m, 7.0);
    // The first fin reached from y = 1.5 to 0.95; half as deep it reaches 1.225.
    assert_eq!(c.world.walls.len(), base.world.walls.len());
    assert!(
        (c.world.walls[2][3] - 1.225).abs() < 1e-12,
        "{:?}",
        c.world.walls[2]
    );
    let none = candidate(&base, &[Knob::FinDepthScale], &[0.0], "c").unwrap();
    assert_eq!(none.world.walls.len(), 2);
}

#[test]
fn a_small_search_improves_deterministically_and_writes_a_loadable_scenario() {
    let base = tiny();
    let mut o = CalibrateOptions::new(vec![Knob::VVarPerSpeed], "tiny-calibrated");
    o.max_evals = 6;
    let (a, config) = calibrate(&base, &o, &Silent).unwrap();
    assert!(
        (2..=6).contains(&a.history.len()),
        "{} evaluations",
        a.history.len()
    );
    if a.history.len() < 6 {
        assert_eq!(a.termination, Termination::Converged);
    }
    assert!(
        a.objective <= a.start_objective,
        "{} > {}",
        a.objective,
        a.start_objective
    );
    let best = a
        .history
        .iter()
        .map(|e| e.objective)
        .fold(f64::INFINITY, f64::min);
    assert!(
        (a.objective - best).abs() < 1e-12,
        "the result is the best evaluation"
    );
    assert_eq!(a.actions.len(), 2);
    assert!(
        a.actions
            .iter()
            .all(|m| m.max_rel_error.is_finite() && m.curve.len() == 60)
    );
    let (b, _) = calibrate(&base, &o, &Silent).unwrap();
    assert_eq!(a, b, "same seed, same calibration");
    let text = calibrated_toml(&a, &config).unwrap();
    let back = tomslam::scenario::Scenario::from_toml_str(&text).unwrap();
    assert_eq!(back.name, "tiny-calibrated");
    assert_eq!(back.robot.noise.v_var_per_speed_m_per_s, a.knobs[0].value);
}
