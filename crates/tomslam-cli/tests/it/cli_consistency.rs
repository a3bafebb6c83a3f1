//! End-to-end tests of `tomslam consistency`.

use crate::common::tomslam;

fn consistency(dir: &std::path::Path) -> assert_cmd::assert::Assert {
    tomslam()
        .args([
            "consistency",
            "--controller",
            "script:fwd15*2,rotate,back15",
            "--runs",
            "4",
            "--seed",
            "5",
            "--out",
        ])
        .arg(dir)
        .assert()
}

#[test]
fn consistency_writes_table_summary_and_figure_reproducibly() {
    let dir = tempfile::tempdir().unwrap();
    let out = consistency(dir.path())
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    assert!(
        text.contains("standard") && text.contains("first_estimates"),
        "{text}"
    );
    for f in ["nees.csv", "nees.json", "nees.png", "nees.svg"] {
        let p = dir.path().join(f);
        assert!(
            p.metadata().map(|m| m.len() > 100).unwrap_or(false),
            "{f} missing or empty"
        );
    }
    let mut csv = csv::Reader::from_path(dir.path().join("nees.csv")).unwrap();
    let header: Vec<String> = csv.headers().unwrap().iter().map(str::to_owned).collect();
    for col in [
        "time_s",
        "pose_standard",
        "pose_first_estimates",
        "pose_standard_band_low",
        "pose_standard_band_high",
        "position_first_estimates_runs",
        "heading_standard",
        "pose_ideal",
        "pose_smoother",
    ] {
        assert!(
            header.iter().any(|h| h == col),
            "no column {col}: {header:?}"
        );
    }
    // 81 s of mission, one scan every 0.3 s, and the scan at t = 0: the EKFs have no NEES
    // there (P = 0), the smoother has (its prior's zero covariance is floored at 1e-10).
    let rows = csv.records().count();
    assert_eq!(rows, 271, "epochs");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("nees.json")).unwrap()).unwrap();
    let estimators = json["estimators"].as_array().unwrap();
    assert_eq!(estimators.len(), 4);
    assert_eq!(estimators[0]["estimator"], "standard");
    assert_eq!(estimators[1]["estimator"], "first_estimates");
    assert_eq!(estimators[2]["estimator"], "ideal");
    assert_eq!(estimators[3]["estimator"], "smoother");
    let pose = &estimators[0]["quantities"][0];
    assert_eq!(pose["quantity"], "pose");
    assert!(pose["share_in_band"].as_f64().unwrap() > 0.5);
    assert_eq!(json["options"]["runs"], 4);

    let again = tempfile::tempdir().unwrap();
    consistency(again.path()).success();
    for f in ["nees.csv", "nees.json"] {
        assert_eq!(
            std::fs::read(dir.path().join(f)).unwrap(),
            std::fs::read(again.path().join(f)).unwrap(),
            "{f} differs between two runs with the same seed"
        );
    }
}

#[test]
fn consistency_rejects_bad_input_without_panicking() {
    let dir = tempfile::tempdir().unwrap();
    let bad_scenario = dir.path().join("bad.toml");
    std::fs::write(&bad_scenario, "[filter]\njacobians = \"invariant\"\n").unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["--runs".into(), "0".into()], "--runs"),
        (
            vec!["--controller".into(), "bogus".into()],
            "unknown controller",
        ),
        (
            vec!["--scenario".into(), bad_scenario.display().to_string()],
            "invariant",
        ),
    ];
    for (args, needle) in cases {
        let out = tomslam()
            .arg("consistency")
            .args(&args)
            .arg("--out")
            .arg(dir.path().join("out"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
    let out = tomslam().arg("consistency").output().unwrap();
    assert!(!out.status.success(), "--out is required");
}
