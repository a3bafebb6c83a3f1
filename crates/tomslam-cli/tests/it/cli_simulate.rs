//! End-to-end tests of `tomslam scenario` and `tomslam simulate`.

use crate::common::{assert_succeeded, tomslam};
use std::path::Path;

#[test]
fn scenario_show_prints_a_valid_editable_file() {
    let out = tomslam().args(["scenario", "show"]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let s = tomslam::scenario::Scenario::from_toml_str(&text).unwrap();
    assert_eq!(s, tomslam::scenario::Scenario::corridor());
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("s.toml");
    std::fs::write(&f, &text).unwrap();
    tomslam()
        .args(["scenario", "check"])
        .arg(&f)
        .assert()
        .success();
}

#[test]
fn embedded_scenarios_are_listed_shown_and_loaded_by_name() {
    let out = tomslam().args(["scenario", "list"]).output().unwrap();
    assert!(out.status.success());
    let listed = String::from_utf8(out.stdout).unwrap();
    for (name, text) in tomslam::scenario::EMBEDDED {
        assert!(listed.contains(name), "{listed}");
        let shown = tomslam().args(["scenario", "show", name]).output().unwrap();
        assert_eq!(
            String::from_utf8(shown.stdout).unwrap().trim_end(),
            text.trim_end()
        );
    }
    let bad = tomslam()
        .args(["scenario", "show", "atlantis"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    let msg = String::from_utf8(bad.stderr).unwrap();
    assert!(
        msg.contains("atlantis") && msg.contains("corridor"),
        "{msg}"
    );
    // `--scenario NAME` loads the embedded scenario when no file has that name.
    let dir = tempfile::tempdir().unwrap();
    tomslam()
        .current_dir(dir.path())
        .args([
            "simulate",
            "--scenario",
            "corridor",
            "--controller",
            "script:fwd15*2",
        ])
        .args(["--out", "run"])
        .assert()
        .success();
}

#[test]
fn simulate_writes_logs_summary_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let done = tomslam()
        .args([
            "simulate",
            "--controller",
            "hysteresis",
            "--seed",
            "3",
            "--out",
        ])
        .arg(dir.path())
        .assert()
        .success();
    insta::assert_snapshot!(crate::common::stable(
        &String::from_utf8_lossy(&done.get_output().stdout),
        dir.path(),
        &[]
    ));
    for f in [
        "steps.csv",
        "scans.csv",
        "summary.json",
        "map.png",
        "map.svg",
        "pose_error.png",
        "pose_error.svg",
    ] {
        let p = dir.path().join(f);
        assert!(
            p.metadata().map(|m| m.len() > 100).unwrap_or(false),
            "{f} missing or empty"
        );
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["reached"], true);
    assert!(summary["time_s"].as_f64().unwrap() > 173.0);
    // The per-scan CSV has the columns needed to recompute NEES.
    let scans = std::fs::read_to_string(dir.path().join("scans.csv")).unwrap();
    let header = scans.lines().next().unwrap();
    for col in [
        "true_x_m",
        "est_heading_rad",
        "P_xx",
        "P_xphi",
        "P_phiphi",
        "mean_nis",
    ] {
        assert!(header.contains(col), "{col} not in {header}");
    }
    // SVG figures contain rendered text.
    let svg = std::fs::read_to_string(dir.path().join("map.svg")).unwrap();
    assert!(svg.contains("true beacons"));
    // No temporary files are left behind.
    for e in std::fs::read_dir(dir.path()).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(!name.contains("tmp"), "left {name}");
    }
}

#[test]
fn same_seed_same_files() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    for d in [a.path(), b.path()] {
        tomslam()
            .args(["simulate", "--seed", "9", "--out"])
            .arg(d)
            .assert()
            .success();
    }
    for f in ["steps.csv", "scans.csv", "summary.json"] {
        assert_eq!(
            std::fs::read(a.path().join(f)).unwrap(),
            std::fs::read(b.path().join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn simulate_runs_the_smoother_back_end_from_a_scenario_file() {
    // A scenario file that selects the smoother: the closed loop runs end to end, the same
    // seed gives the same bytes, and the estimate differs from the EKF's.
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("smoother.toml");
    std::fs::write(
        &f,
        "name = \"corridor-smoother\"\n[filter]\nbackend = \"smoother\"\n",
    )
    .unwrap();
    let run = |out: &Path, scenario: Option<&Path>| {
        let mut cmd = tomslam();
        cmd.args([
            "simulate",
            "--controller",
            "script:fwd15*2,rotate,back15",
            "--seed",
            "4",
        ]);
        if let Some(s) = scenario {
            cmd.arg("--scenario").arg(s);
        }
        cmd.arg("--out").arg(out).assert().success();
    };
    let (a, b, e) = (
        dir.path().join("a"),
        dir.path().join("b"),
        dir.path().join("e"),
    );
    run(&a, Some(&f));
    run(&b, Some(&f));
    run(&e, None);
    for name in ["steps.csv", "scans.csv", "summary.json"] {
        assert_eq!(
            std::fs::read(a.join(name)).unwrap(),
            std::fs::read(b.join(name)).unwrap(),
            "{name}"
        );
    }
    let scans = std::fs::read_to_string(a.join("scans.csv")).unwrap();
    assert!(scans.lines().count() > 200, "{scans}");
    assert_ne!(scans, std::fs::read_to_string(e.join("scans.csv")).unwrap());
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
    assert!(summary["max_p"].as_f64().unwrap() > 0.0, "{summary}");
}

fn assert_rejected(toml: &str, needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("bad.toml");
    std::fs::write(&f, toml).unwrap();
    let out_dir = dir.path().join("out");
    let out = tomslam()
        .args(["simulate", "--scenario"])
        .arg(&f)
        .arg("--out")
        .arg(&out_dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "accepted: {toml}");
    assert!(
        stderr.contains(needle),
        "stderr for {toml:?} lacks {needle:?}: {stderr}"
    );
    assert!(!stderr.contains("panicked at"), "{stderr}");
    assert!(!Path::new(&out_dir).join("summary.json").exists());
}

#[test]
fn bad_scenarios_are_rejected_with_the_field_named() {
    assert_rejected("[sensor]\nsigma_range_m = nan\n", "sensor.sigma_range_m");
    assert_rejected(
        "[robot]\nsigma_v_floor_m_per_s = -0.01\n",
        "robot.sigma_v_floor_m_per_s",
    );
    assert_rejected("[sensor]\nperiod_s = 0.0\n", "sensor.period_s");
    assert_rejected(
        "[filter]\nbackend = \"smoother\"\n[sensor]\nassociation = \"nearest_neighbour\"\n",
        "filter.backend",
    );
    assert_rejected("[robot]\ndt_s = 0\n", "robot.dt_s");
    assert_rejected("[sensor]\nrange_max = 20.0\n", "range_max");
    assert_rejected("actions = []\n", "actions");
    assert_rejected("[sensor]\nfov_deg = 0.0\n", "sensor.fov_deg");
    assert_rejected("[path]\npoints = [[2.0, 0.0], [2.0, 0.0]]\n", "path.points");
    assert_rejected("[path]\npoints = [[2.0, 0.0]]\n", "path.points");
    assert_rejected("[mission]\ndelta = inf\n", "mission.delta");
    assert_rejected("[world]\nbeacons = [[1.0]]\n", "beacons");
    assert_rejected("[robot]\ndt_s = \"0.1\"\n", "dt_s");
    assert_rejected("this is not toml", "TOML");
    assert_rejected(
        "[mission]\nwaypoints = [[20.0, 0.0], [10.0, 0.0]]\n",
        "mission.waypoints[1]",
    );
    assert_rejected(
        "[mission]\nwaypoints = [[10.0, 1.0]]\n",
        "mission.waypoints[0]",
    );
}

#[test]
fn simulate_reports_the_legs_of_a_mission_with_waypoints() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("legs.toml");
    std::fs::write(&f, "[mission]\nwaypoints = [[4.5, 0.0], [13.0, 0.0]]\n").unwrap();
    let out_dir = dir.path().join("out");
    let out = tomslam()
        .args(["simulate", "--controller", "script:fwd15*12", "--scenario"])
        .arg(&f)
        .arg("--out")
        .arg(&out_dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("reached the destination after 180.0 s"),
        "{stdout}"
    );
    // 2.25 m per drive: the 2nd drive reaches 4.5 m at 30 s, the 6th passes 13 m at 90 s.
    assert!(
        stdout.contains("  leg 0: 4.50 m, 0.0 s to 30.0 s (30.0 s)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("  leg 1: 8.50 m, 30.0 s to 90.0 s (60.0 s)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("  leg 2: 13.00 m, 90.0 s to 180.0 s (90.0 s)"),
        "{stdout}"
    );
    let steps = std::fs::read_to_string(out_dir.join("steps.csv")).unwrap();
    assert!(steps.lines().next().unwrap().ends_with(",leg"), "{steps}");
    assert!(steps.lines().last().unwrap().ends_with(",2"), "{steps}");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("summary.json")).unwrap()).unwrap();
    let legs = summary["legs"].as_array().unwrap();
    assert_eq!(legs.len(), 3, "{summary}");
    assert_eq!(legs[1]["end_p"], legs[2]["start_p"]);
    assert_eq!(summary["time_s"].as_f64(), Some(180.0));
}

#[test]
fn bad_controller_and_missing_file_fail_cleanly() {
    for args in [
        vec!["simulate", "--controller", "teleport"],
        vec!["simulate", "--controller", "script:fwd15,fly"],
        vec!["simulate", "--controller", "hysteresis:0.15,0.009,0.015"],
        vec!["simulate", "--scenario", "/nonexistent/s.toml"],
    ] {
        let dir = tempfile::tempdir().unwrap();
        let out = tomslam()
            .args(&args)
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(stderr.starts_with("error:"), "{stderr}");
        assert!(!stderr.contains("panicked at"), "{stderr}");
    }
}

/// `simulate --controller bank:FILE` runs a bank of two laws (the paper's published model and
/// the same with a fourth of its growth), written by `solve`: `steps.csv` names the member
/// that decided each step and `summary.json` counts them; a bad bank file names its field.
#[test]
fn simulate_runs_a_bank_of_models_and_says_which_decided() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut slow = tomslam::model::Model::preset("paper").unwrap();
    for a in &mut slow.actions {
        if let tomslam::model::PMap::PowerLaw { alpha, .. } = &mut a.p_map {
            *alpha *= 0.25;
            a.w0 = 3e-5;
        }
    }
    std::fs::write(d.join("slow.json"), slow.to_json()).unwrap();
    let mut published = tomslam::model::Model::preset("paper").unwrap();
    for a in &mut published.actions {
        if matches!(a.p_map, tomslam::model::PMap::PowerLaw { .. }) {
            a.w0 = 3e-5;
        }
    }
    std::fs::write(d.join("published.json"), published.to_json()).unwrap();
    for m in ["slow", "published"] {
        tomslam()
            .current_dir(d)
            .args([
                "solve",
                "--model",
                &format!("{m}.json"),
                "--np",
                "200",
                "--nd",
                "200",
            ])
            .args(["--out", &format!("{m}-law")])
            .assert()
            .success();
    }
    // Paths are taken from the bank file's folder.
    let relative: String = ["slow", "published"]
        .iter()
        .map(|m| {
            format!(
                "[[member]]\nname = \"{m}\"\nmodel = \"../{m}.json\"\nlaw = \"../{m}-law/control_law.csv\"\n"
            )
        })
        .collect();
    std::fs::create_dir(d.join("banks")).unwrap();
    std::fs::write(d.join("banks/bank.toml"), format!("window = 4\n{relative}")).unwrap();
    let simulate = |bank: &str, out: &str| {
        tomslam()
            .current_dir(d)
            .args(["simulate", "--scenario", "paper", "--seed", "2"])
            .args(["--controller", &format!("bank:banks/{bank}"), "--out", out])
            .output()
            .unwrap()
    };
    let o = simulate("bank.toml", "run");
    assert_succeeded(&o);
    let steps = std::fs::read_to_string(d.join("run/steps.csv")).unwrap();
    let header: Vec<&str> = steps.lines().next().unwrap().split(',').collect();
    assert_eq!(header.last(), Some(&"decided_by"));
    let second = steps.lines().nth(1).unwrap();
    assert!(second.ends_with(",slow"), "{second}");
    assert!(steps.lines().any(|l| l.ends_with(",published")), "{steps}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("run/summary.json")).unwrap())
            .unwrap();
    let counts = summary["decided_by"].as_object().unwrap();
    let total: u64 = counts.values().map(|v| v.as_u64().unwrap()).sum();
    assert_eq!(total, summary["steps"].as_u64().unwrap(), "{counts:?}");
    std::fs::write(d.join("banks/bad.toml"), format!("window = 0\n{relative}")).unwrap();
    let o = simulate("bad.toml", "bad");
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("bank file banks/bad.toml: window = 0"), "{e}");
    assert!(!d.join("bad").exists());
}
