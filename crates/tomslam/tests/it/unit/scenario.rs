//! Unit tests of `tomslam::scenario`.

use tomslam::scenario::*;

#[test]
fn embedded_corridor_equals_the_defaults() {
    // Omitted fields default to the corridor, so the embedded file and an empty file
    // must describe the same scenario (up to degree/radian round-off).
    let parsed =
        serde_json::to_value(ScenarioConfig::from_toml_str(CORRIDOR_TOML).unwrap()).unwrap();
    let defaults = serde_json::to_value(ScenarioConfig::default()).unwrap();
    assert_close(&parsed, &defaults, "");
    let s = Scenario::corridor();
    assert_eq!(s.world.beacons.len(), 21);
    assert!((s.d0_m() - 26.0).abs() < 1e-12);
    assert_eq!(s.actions, tomslam::action::paper_actions());
}

#[test]
fn round_trips_through_toml() {
    let c = ScenarioConfig::default();
    let back = ScenarioConfig::from_toml_str(&c.to_toml_string().unwrap()).unwrap();
    assert_eq!(c, back);
}

fn assert_close(a: &serde_json::Value, b: &serde_json::Value, at: &str) {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-12 * x.abs().max(1.0),
                "{at}: {x} vs {y}"
            );
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}: lengths differ");
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                assert_close(u, v, &format!("{at}[{i}]"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(x.len(), y.len(), "{at}: keys differ");
            for (k, u) in x {
                assert_close(u, &y[k], &format!("{at}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

fn err_of(text: &str) -> String {
    Scenario::from_toml_str(text).unwrap_err().to_string()
}

#[test]
fn bad_values_name_their_field() {
    assert!(err_of("[sensor]\nperiod_s = 0.0").contains("sensor.period_s"));
    assert!(err_of("[fit]\nw0_quantile = 1.5").contains("fit.w0_quantile"));
    assert!(err_of("[fit]\nw0_quantile = nan").contains("fit.w0_quantile"));
    assert!(err_of("[fit]\nw0 = 0.5").contains("w0"));
    assert!(err_of("[sensor]\nperiod_s = nan").contains("sensor.period_s"));
    assert!(err_of("[sensor]\nfov_deg = 0.0").contains("sensor.fov_deg"));
    assert!(err_of("[robot]\nsigma_v_per_speed = -0.1").contains("robot.sigma_v_per_speed"));
    assert!(err_of("[robot]\ndt_s = inf").contains("robot.dt_s"));
    assert!(err_of("actions = []").contains("actions"));
    assert!(err_of("[path]\npoints = [[1.0, 1.0], [1.0, 1.0]]").contains("zero length"));
    assert!(err_of("[mission]\ndelta = -1.0").contains("mission.delta"));
    assert!(err_of("[sensor]\nperiod_s = 0.25").contains("whole multiple"));
    let e = err_of("[[actions]]\nname = \"f\"\nkind = \"forward\"\nspeed_m_per_s = 0.1");
    assert!(e.contains("actions[0].duration_s"), "{e}");
}

#[test]
fn unknown_fields_and_wrong_types_are_rejected() {
    let e = err_of("[sensor]\nmax_rang_m = 20.0");
    assert!(e.contains("max_rang_m"), "{e}");
    let e = err_of("[robot]\ndt_s = \"fast\"");
    assert!(e.contains("dt_s"), "{e}");
    let e = err_of("bogus = 1");
    assert!(e.contains("bogus"), "{e}");
}

#[test]
fn filter_table_selects_the_variant() {
    assert_eq!(Scenario::corridor().filter.jacobians, Jacobians::Standard);
    let s = Scenario::from_toml_str("[filter]\njacobians = \"first_estimates\"").unwrap();
    assert_eq!(s.filter.jacobians, Jacobians::FirstEstimates);
    let s = Scenario::from_toml_str("[filter]").unwrap();
    assert_eq!(s.filter.jacobians, Jacobians::Standard);
    let e = err_of("[filter]\njacobians = \"invariant\"");
    assert!(
        e.contains("invariant") && e.contains("first_estimates"),
        "{e}"
    );
    let e = err_of("[filter]\njacobian = \"standard\"");
    assert!(e.contains("jacobian"), "{e}");
}

#[test]
fn variance_per_speed_noise_terms_are_validated_and_grow_per_metre() {
    for f in [
        "sigma_v_var_per_speed_m_per_s",
        "sigma_w_var_per_speed_deg2_per_s_m",
    ] {
        assert!(err_of(&format!("[robot]\n{f} = -1e-4")).contains(&format!("robot.{f}")));
        assert!(err_of(&format!("[robot]\n{f} = nan")).contains(&format!("robot.{f}")));
        assert!(err_of(&format!("[robot]\n{f} = 1e300")).contains(&format!("robot.{f}")));
    }
    // Default 0: the corridor's noise is the speed-proportional one, unchanged.
    let n = Scenario::corridor().robot.noise;
    assert_eq!(n.v_var_per_speed_m_per_s, 0.0);
    assert_eq!(n.sigmas(0.15, 0.0), {
        let (v, w) = (
            0.00325 + 0.13 * 0.15,
            0.065f64.to_radians() + 3.9f64.to_radians() * 0.15,
        );
        (v, w)
    });
    // With only the variance terms, σ² per unit speed is the same at every speed, so the
    // odometry variance accumulated over a metre (σ²·dt² per step, 1/(v·dt) steps) is too.
    let s = Scenario::from_toml_str(
        "[robot]\nsigma_v_floor_m_per_s = 0.0\nsigma_v_per_speed = 0.0\nsigma_w_floor_deg_per_s = 0.0\nsigma_w_per_speed_deg_per_m = 0.0\nsigma_v_var_per_speed_m_per_s = 2e-4\nsigma_w_var_per_speed_deg2_per_s_m = 3.0",
    )
    .unwrap();
    let n = s.robot.noise;
    let per_metre = |v: f64| {
        let (sv, sw) = n.sigmas(v, 0.0);
        let steps = 1.0 / (v * s.robot.dt_s);
        (sv * sv * 0.01 * steps, sw * sw * 0.01 * steps)
    };
    let (a, b) = (per_metre(0.05), per_metre(0.15));
    assert!(
        (a.0 - b.0).abs() < 1e-15 && (a.0 - 2e-4 * 0.1).abs() < 1e-15,
        "{a:?} {b:?}"
    );
    assert!((a.1 - b.1).abs() < 1e-15, "{a:?} {b:?}");
    assert!((a.1 - 3f64.to_radians().to_radians() * 0.1).abs() < 1e-15);
    // Scaling the variance scales these terms by the factor itself.
    let m = n.scaled_variance(4.0);
    assert!((m.v_var_per_speed_m_per_s - 8e-4).abs() < 1e-18);
    // Omitted when zero, kept otherwise, in the TOML written back.
    let c = ScenarioConfig::default().to_toml_string().unwrap();
    assert!(!c.contains("var_per_speed"), "{c}");
}
