//! The embedded `office` scenario from the command line: shown, exported as files, and run
//! from the exported files with the same results as embedded.

use crate::common::{assert_succeeded, tomslam};
use std::path::Path;

/// A short mission (three forward drives, 6.75 m of the first leg) into `out`.
fn simulate(scenario: &Path, out: &Path) {
    let run = tomslam()
        .args(["simulate", "--scenario"])
        .arg(scenario)
        .args(["--controller", "script:fwd15*3", "--seed", "4", "--out"])
        .arg(out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
}

#[test]
fn the_exported_office_runs_as_the_embedded_one() {
    let dir = tempfile::tempdir().unwrap();
    let export = dir.path().join("office");
    let out = tomslam()
        .args(["scenario", "export", "office"])
        .arg(&export)
        .output()
        .unwrap();
    assert_succeeded(&out);
    let said = String::from_utf8(out.stdout).unwrap();
    for f in ["office.toml", "office.yaml", "office.pgm"] {
        assert!(export.join(f).is_file(), "{f}");
        assert!(said.contains(f), "{said}");
    }
    // The TOML is the embedded one but for the map's name; the map's bytes are the embedded.
    let text = std::fs::read_to_string(export.join("office.toml")).unwrap();
    assert_eq!(
        text.replace("\"office.yaml\"", "\"embedded:office\""),
        tomslam::scenario::OFFICE_TOML
    );
    let map = tomslam::scenario::embedded_map("office").unwrap();
    assert!(std::fs::read(export.join("office.pgm")).unwrap() == map.image);
    tomslam()
        .args(["scenario", "check"])
        .arg(export.join("office.toml"))
        .assert()
        .success();

    // The same mission, embedded and from the files: the same bytes.
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    simulate(Path::new("office"), &a);
    simulate(&export.join("office.toml"), &b);
    for f in ["steps.csv", "scans.csv", "summary.json"] {
        assert!(
            std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
            "{f} differs"
        );
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steps"], 3, "{summary}");
    assert!(a.join("map.svg").is_file());

    // Outputs never replace inputs: not the exported folder, which holds the scenario and
    // its map, nor the map's folder from a scenario elsewhere.
    let refused = tomslam()
        .args(["simulate", "--scenario"])
        .arg(export.join("office.toml"))
        .args(["--controller", "script:fwd15", "--out"])
        .arg(&export)
        .output()
        .unwrap();
    assert!(!refused.status.success());
    let elsewhere = dir.path().join("mine.toml");
    std::fs::write(
        &elsewhere,
        text.replace("\"office.yaml\"", "\"office/office.yaml\""),
    )
    .unwrap();
    let refused = tomslam()
        .args(["simulate", "--scenario"])
        .arg(&elsewhere)
        .args(["--controller", "script:fwd15", "--out"])
        .arg(&export)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success(), "{stderr}");
    assert!(stderr.contains("office.yaml"), "{stderr}");
    assert!(export.join("office.yaml").is_file());

    // Exporting again replaces tomslam's own export; a folder holding other files is refused.
    tomslam()
        .args(["scenario", "export", "office"])
        .arg(&export)
        .assert()
        .success();
    let other = dir.path().join("other");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join("notes.txt"), "mine").unwrap();
    tomslam()
        .args(["scenario", "export", "office"])
        .arg(&other)
        .assert()
        .failure();
    assert_eq!(
        std::fs::read_to_string(other.join("notes.txt")).unwrap(),
        "mine"
    );
    tomslam()
        .args(["scenario", "export", "atlantis"])
        .arg(dir.path().join("x"))
        .assert()
        .failure();
}
