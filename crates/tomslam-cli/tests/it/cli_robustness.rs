//! `tomslam robustness`: bad settings are refused before anything runs, naming the option, and
//! leave no output folder; a tiny sweep writes its four files.

use crate::common::tomslam;

#[test]
fn bad_settings_name_the_option_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rob");
    for (args, needle) in [
        (vec!["--noise", "0"], "--noise"),
        (vec!["--geometry", "nan"], "--geometry"),
        (vec!["--stretch", "0.01"], "--stretch"),
        (vec!["--runs", "0"], "--runs"),
        (vec!["--collections", "0"], "--collections"),
        (vec!["--w0-quantile", "2"], "--w0-quantile"),
        (vec!["--floor-check", "0.5"], "--floor-check"),
        (vec!["--scenario", "nope"], "nope"),
    ] {
        let o = tomslam()
            .arg("robustness")
            .args(&args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(!o.status.success(), "{args:?}");
        let msg = String::from_utf8_lossy(&o.stderr);
        assert!(msg.contains(needle), "{args:?}: {msg}");
        assert!(!out.exists(), "{args:?} left {}", out.display());
    }
}

#[test]
fn a_tiny_sweep_writes_its_table_json_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rob");
    let o = tomslam()
        .args([
            "robustness",
            "--runs",
            "1",
            "--noise",
            "1.2",
            "--geometry",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "robustness.json",
        "robustness.md",
        "robustness.png",
        "robustness.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let md = std::fs::read_to_string(out.join("robustness.md")).unwrap();
    assert!(
        md.contains("| nominal |") && md.contains("| odometry noise ×1.2 |"),
        "{md}"
    );
    insta::assert_snapshot!("tiny_robustness_md", md);
    insta::assert_snapshot!(
        "tiny_robustness_stdout",
        crate::common::stable(&String::from_utf8_lossy(&o.stdout), &out, &[])
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("robustness.json")).unwrap()).unwrap();
    assert_eq!(json["points"].as_array().map(Vec::len), Some(2));
    assert_eq!(json["scenario"], "paper");
}
