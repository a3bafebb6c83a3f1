//! CLI: `tomslam plan` writes the plan, its JSON certificate and the figure; the planner runs
//! as a `simulate` controller; bad inputs of the hardened parsers fail with the field named.

use crate::common::{assert_succeeded, stable, tomslam};

#[test]
fn plan_writes_csv_json_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = tomslam()
        .args(["plan", "--runs", "2", "--margin", "0.0005", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_succeeded(&out);
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("plan.json")).unwrap()).unwrap();
    let outcome = json["outcome"].as_str().unwrap();
    assert!(["optimal", "budget"].contains(&outcome), "{outcome}");
    let time = json["duration_s"].as_f64().unwrap();
    assert!(time >= json["lower_bound_s"].as_f64().unwrap());
    assert_eq!(json["realised_reached"], 2);
    let csv = std::fs::read_to_string(dir.path().join("plan.csv")).unwrap();
    let rows = csv.lines().count() - 1;
    assert_eq!(rows, json["actions"].as_array().unwrap().len() + 1);
    for f in ["plan.png", "plan.svg"] {
        assert!(dir.path().join(f).metadata().unwrap().len() > 1000, "{f}");
    }
    insta::assert_snapshot!(stable(
        &String::from_utf8_lossy(&out.stdout),
        dir.path(),
        &["s, "]
    ));
}

#[test]
fn plan_on_paper_turns_back_with_the_sampled_search() {
    let dir = tempfile::tempdir().unwrap();
    let out = tomslam()
        .args([
            "plan",
            "--scenario",
            "paper",
            "--particles",
            "2",
            "--runs",
            "2",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_succeeded(&out);
    assert!(stdout.starts_with("sampled: "), "{stdout}");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("plan.json")).unwrap()).unwrap();
    assert_eq!(json["outcome"], "sampled");
    let (time, bound) = (
        json["duration_s"].as_f64().unwrap(),
        json["lower_bound_s"].as_f64().unwrap(),
    );
    assert!((json["gap_s"].as_f64().unwrap() - (time - bound)).abs() < 1e-9);
    assert!(
        json["certificate"]
            .as_str()
            .unwrap()
            .contains("on 2 sampled futures")
    );
    assert!(
        json["actions"]
            .as_array()
            .unwrap()
            .contains(&"rotate".into())
    );
}

#[test]
fn planner_controller_keeps_p_within_delta() {
    let dir = tempfile::tempdir().unwrap();
    tomslam()
        .args(["simulate", "--controller", "planner:0.0005", "--out"])
        .arg(dir.path())
        .assert()
        .success();
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["reached"], true);
    assert_eq!(s["steps_over_delta"], 0);
}

fn rejected(args: &[&str], toml: Option<&str>, needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let mut cmd = tomslam();
    cmd.args(args);
    if let Some(t) = toml {
        let f = dir.path().join("s.toml");
        std::fs::write(&f, t).unwrap();
        cmd.arg("--scenario").arg(f);
    }
    let out = cmd.arg("--out").arg(dir.path().join("o")).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(err.contains(needle), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn hardened_inputs_fail_with_the_field_named() {
    rejected(
        &["simulate", "--controller", "script:fwd15*1000000000000"],
        None,
        "between 1 and",
    );
    rejected(
        &["simulate", "--controller", "script:,,"],
        None,
        "names no action",
    );
    rejected(
        &["simulate", "--controller", "hysteresis:"],
        None,
        "hysteresis:SPEED,UPPER,LOWER",
    );
    rejected(
        &["simulate"],
        Some("[world]\nbeacons = [[1.0, 2.0, 3.0]]\n"),
        "expected 2",
    );
    rejected(
        &["simulate"],
        Some("[robot]\ndt_s = 1e-6\n"),
        "mission.time_limit_s",
    );
    rejected(
        &["simulate"],
        Some("[robot]\nsigma_v_floor_m_per_s = 1e300\n"),
        "robot.sigma_v_floor_m_per_s",
    );
    rejected(
        &["simulate"],
        Some(
            "[[actions]]\nname = \"f\"\nkind = \"forward\"\nspeed_m_per_s = 0.1\nduration_s = 15.05\n",
        ),
        "actions[0].duration_s",
    );
}
