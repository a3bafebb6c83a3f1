//! Output folders are whole: a rerun replaces an earlier output entirely (no stale files), a
//! folder holding other files is refused, and an interrupted command leaves nothing behind.

use crate::common::tomslam;

fn simulate(out: &std::path::Path) -> std::process::Output {
    tomslam()
        .args(["simulate", "--controller", "script:fwd15*2", "--out"])
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn a_rerun_replaces_its_own_files_and_keeps_a_users_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    assert!(simulate(&out).status.success());
    let manifest = std::fs::read_to_string(out.join(".tomslam-manifest")).unwrap();
    assert!(manifest.lines().any(|l| l == "summary.json"), "{manifest}");
    // A rerun into its own output replaces it.
    assert!(simulate(&out).status.success());
    assert!(out.join("summary.json").exists());
    // A file the user put there is never deleted: the run is refused.
    std::fs::write(out.join("notes.csv"), "mine").unwrap();
    let o = simulate(&out);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--out") && err.contains("notes.csv"), "{err}");
    assert_eq!(
        std::fs::read_to_string(out.join("notes.csv")).unwrap(),
        "mine"
    );
    assert!(out.join("summary.json").exists());
    // Nothing but the output folder is left beside it.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("run")]);
}

/// A folder from an older tomslam (a marker but no list of its files) is not emptied.
#[test]
fn a_folder_without_a_manifest_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(".tomslam-output"), "written by tomslam\n").unwrap();
    std::fs::write(dir.path().join("summary.json"), "{}").unwrap();
    let o = simulate(dir.path());
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("older tomslam"), "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.path().join("summary.json")).unwrap(),
        "{}"
    );
}

#[test]
fn a_folder_with_other_files_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("notes.txt"), "mine").unwrap();
    let o = simulate(dir.path());
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("holds files tomslam did not write"), "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.path().join("notes.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn an_interrupted_solve_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("law");
    let bin = assert_cmd::cargo::cargo_bin("tomslam");
    let mut child = std::process::Command::new(bin)
        .args(["solve", "--np", "20000", "--out"])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(700));
    // SIGINT, as Ctrl-C would send it.
    let _ = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let status = child.wait().unwrap();
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    if status.success() {
        // The solve finished before the signal: then the whole output is there.
        assert!(out.join("control_law.csv").exists());
    } else {
        assert!(left.is_empty(), "left behind: {left:?}");
    }
}

/// A device, a directory or a pipe given as an input file is refused by name before anything
/// is read (reading `/dev/zero` would fill memory).
#[cfg(unix)]
#[test]
fn inputs_that_are_not_regular_files_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let cases: [&[&str]; 4] = [
        &["scenario", "check", "/dev/zero"],
        &["simulate", "--scenario", "/dev/zero", "--out"],
        &["simulate", "--controller", "law:/dev/zero", "--out"],
        &["fit", "/dev/zero", "--out"],
    ];
    for args in cases {
        let mut cmd = tomslam();
        cmd.args(args);
        if args.last() == Some(&"--out") {
            cmd.arg(if args[0] == "fit" {
                out.join("m.json")
            } else {
                out.clone()
            });
        }
        let run = cmd.output().unwrap();
        let msg = String::from_utf8(run.stderr).unwrap();
        assert!(!run.status.success(), "{args:?}");
        assert!(
            msg.contains("/dev/zero is not a regular file"),
            "{args:?}: {msg}"
        );
        assert!(!out.exists(), "{args:?} wrote output");
    }
}
