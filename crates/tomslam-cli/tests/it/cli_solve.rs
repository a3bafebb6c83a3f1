//! CLI: bad input exits non-zero without panicking; the paper preset solves.

use crate::common::tomslam;

#[test]
fn bad_inputs_fail_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    for args in [
        vec!["solve", "--delta", "0", "--out", out],
        vec!["solve", "--p0", "0.5", "--out", out],
        vec!["solve", "--np", "1", "--out", out],
        vec![
            "solve",
            "--np",
            "100000000",
            "--nd",
            "100000000",
            "--out",
            out,
        ],
        vec!["solve", "--model", "/nonexistent.json", "--out", out],
        vec!["solve", "--delta", "nan", "--out", out],
    ] {
        let o = tomslam().args(&args).output().unwrap();
        assert!(!o.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked at"), "{args:?}: {err}");
        assert!(err.contains("error"), "{args:?}: {err}");
    }
}

#[test]
fn paper_preset_prints_bracket_and_rollout() {
    let dir = tempfile::tempdir().unwrap();
    let o = tomslam()
        .args([
            "solve",
            "--model",
            "paper",
            "--np",
            "400",
            "--out",
            dir.path().to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("certified bracket") && s.contains("rollout"),
        "{s}"
    );
    for f in [
        "control_law.csv",
        "summary.json",
        "value.png",
        "value.svg",
        "policy.png",
        "policy.svg",
    ] {
        assert!(dir.path().join(f).exists(), "{f}");
    }
    insta::assert_snapshot!(crate::common::stable(&s, dir.path(), &["solve time "]));
}

/// A model with no law from the start: the error says which action is the obstacle (here a
/// rotation whose error bound raises `p` by 0.012 at δ) and what to change.
#[test]
fn no_law_from_the_start_names_the_obstacle() {
    let dir = tempfile::tempdir().unwrap();
    let mut model = tomslam::model::Model::preset("paper").unwrap();
    let rotate = model.action_index("rotate").unwrap();
    model.actions[rotate].w0 = 0.012;
    let file = dir.path().join("model.json");
    std::fs::write(&file, model.to_json()).unwrap();
    let out = dir.path().join("law");
    let run = tomslam()
        .args(["solve", "--np", "300", "--model"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!run.status.success());
    let msg = String::from_utf8(run.stderr).unwrap();
    assert!(
        msg.contains("rotate: worst change at δ +1.20e-2 (raises p even at δ)")
            && msg.contains("fwd15: drives")
            && msg.contains("--w0-quantile"),
        "{msg}"
    );
    assert!(!out.exists());
}

#[test]
fn paper_solver_reports_its_iterations_and_boundary_convention() {
    let dir = tempfile::tempdir().unwrap();
    let o = tomslam()
        .args([
            "solve",
            "--solver",
            "paper",
            "--out",
            dir.path().to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("beyond the start: clamp") && s.contains("converged") && s.contains("14"),
        "{s}"
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["beyond_start"], "clamp");
    assert_eq!(summary["paper_iterations"], 14);
    let bad = tomslam()
        .args([
            "solve",
            "--solver",
            "paper",
            "--beyond-start",
            "wrap",
            "--out",
        ])
        .arg(dir.path().join("x"))
        .output()
        .unwrap();
    assert!(!bad.status.success());
}
