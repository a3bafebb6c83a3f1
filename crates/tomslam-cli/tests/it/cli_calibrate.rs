//! End-to-end tests of `tomslam calibrate` and of scenarios named on the command line.

use crate::common::tomslam;

#[test]
fn embedded_scenarios_are_shown_and_loaded_by_name() {
    let out = tomslam()
        .args(["scenario", "show", "paper"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let s = tomslam::scenario::Scenario::from_toml_str(&String::from_utf8(out.stdout).unwrap())
        .unwrap();
    assert_eq!(s, tomslam::scenario::Scenario::paper());
    let out = tomslam()
        .args(["scenario", "show", "nope"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("paper") && err.contains("corridor"), "{err}");
    let out = tomslam()
        .args([
            "collect",
            "--scenario",
            "nope",
            "--out",
            "/nonexistent/x.csv",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no embedded scenario") && err.contains("./nope.toml"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn calibrate_writes_a_loadable_scenario_its_results_and_a_figure() {
    // A scenario cut down to fwd15/back15 and one short collection run: seconds, not minutes.
    let mut c = tomslam::scenario::ScenarioConfig::default();
    c.actions
        .retain(|a| ["fwd15", "back15", "rotate"].contains(&a.name.as_str()));
    c.collect.seeds_per_pair = 1;
    c.collect.steps_per_run = 30;
    c.collect.boost_fractions = vec![0.0];
    let dir = tempfile::tempdir().unwrap();
    let base = dir.path().join("base.toml");
    std::fs::write(&base, c.to_toml_string().unwrap()).unwrap();
    let out = dir.path().join("cal");
    tomslam()
        .args([
            "calibrate",
            "--knobs",
            "max_range",
            "--max-evals",
            "3",
            "--name",
            "tiny",
        ])
        .arg("--scenario")
        .arg(&base)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    for f in [
        "scenario.toml",
        "calibration.json",
        "calibration.png",
        "calibration.svg",
    ] {
        assert!(out.join(f).metadata().unwrap().len() > 100, "{f}");
    }
    let s = tomslam::scenario::Scenario::from_file(&out.join("scenario.toml")).unwrap();
    assert_eq!(s.name, "tiny");
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("calibration.json")).unwrap()).unwrap();
    assert!(j["history"].as_array().unwrap().len() <= 3);
    assert_eq!(
        j["knobs"][0]["value"].as_f64().unwrap(),
        s.sensor.max_range_m
    );
    // Bad options fail before any work, naming the option.
    for (args, needle) in [
        (vec!["--knobs", "bogus"], "unknown knob"),
        (
            vec!["--knobs", "max_range", "--max-evals", "1"],
            "max_evals",
        ),
    ] {
        let o = tomslam()
            .arg("calibrate")
            .args(&args)
            .arg("--scenario")
            .arg(&base)
            .arg("--out")
            .arg(dir.path().join("bad"))
            .output()
            .unwrap();
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle) && !err.contains("panicked"), "{err}");
        assert!(
            !dir.path().join("bad").exists(),
            "nothing written on an error"
        );
    }
}
