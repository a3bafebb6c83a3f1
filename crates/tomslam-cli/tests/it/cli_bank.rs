//! `tomslam bank`: a bank built from two environments, its files, and the runs it compares.

use crate::common::{assert_succeeded, tomslam};
use serde_json::Value;

#[test]
fn bank_builds_from_two_environments_and_its_file_runs_in_simulate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The two embedded worlds with a third of their collection runs, each half as long: the
    // same bank, built in a fraction of the time.
    for name in ["corridor", "paper"] {
        let o = tomslam().args(["scenario", "show", name]).output().unwrap();
        assert_succeeded(&o);
        let mut text = String::from_utf8_lossy(&o.stdout).into_owned();
        for (field, small) in [("seeds_per_pair", "1"), ("steps_per_run", "80")] {
            let at = text.find(&format!("\n{field} = ")).unwrap() + 1;
            let end = at + text[at..].find('\n').unwrap();
            text.replace_range(at..end, &format!("{field} = {small}"));
        }
        std::fs::write(d.join(format!("{name}.toml")), text).unwrap();
    }
    let o = tomslam()
        .current_dir(d)
        .args(["bank", "--scenario", "corridor", "--env", "corridor.toml"])
        .args([
            "--env",
            "paper.toml",
            "--quick",
            "--runs",
            "1",
            "--no-planner",
        ])
        .args(["--out", "b"])
        .output()
        .unwrap();
    assert_succeeded(&o);
    let b = d.join("b");
    for f in [
        "corridor/data.csv",
        "corridor/model.json",
        "corridor/matching_model.json",
        "paper/model.json",
        "pooled/data.csv",
        "pooled/model.json",
        "bank.toml",
        "bank.md",
    ] {
        assert!(b.join(f).is_file(), "{f} missing");
    }
    let study: Value =
        serde_json::from_slice(&std::fs::read(b.join("bank.json")).unwrap()).unwrap();
    let members = study["members"].as_array().unwrap();
    let names: Vec<&str> = members
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["corridor", "paper"]);
    // The pooled model is fitted to both environments' transitions.
    let n = |m: &Value| m["transitions"].as_u64().unwrap();
    assert_eq!(n(&study["pooled"]), members.iter().map(n).sum::<u64>());
    let lines = |f: &str| std::fs::read_to_string(b.join(f)).unwrap().lines().count() as u64;
    assert_eq!(lines("pooled/data.csv") - 1, n(&study["pooled"]));
    // A law file exactly where the study found a law from the start, and the bank file lists
    // exactly those members.
    let toml = std::fs::read_to_string(b.join("bank.toml")).unwrap();
    for m in members {
        let name = m["name"].as_str().unwrap();
        let has = !m["dp"].is_null();
        assert_eq!(
            b.join(name).join("control_law.csv").is_file(),
            has,
            "{name}"
        );
        assert_eq!(toml.contains(&format!("name = \"{name}\"")), has, "{name}");
        assert_eq!(
            toml.contains(&format!("model = \"{name}/matching_model.json\"")),
            has,
            "{toml}"
        );
    }
    // Every controller ran the one seed, and the bank's records say which member decided each
    // of its steps.
    let rows = study["controllers"].as_array().unwrap();
    for r in rows {
        assert_eq!(r["runs"], 1, "{r}");
    }
    // Both environments' laws have a value from the start on this seed, so the bank runs.
    assert_eq!(toml.matches("[[member]]").count(), 2, "{toml}");
    let bank = rows.iter().find(|r| r["controller"] == "bank").unwrap();
    let counts = bank["decided_by"].as_object().unwrap();
    let total: u64 = counts.values().map(|v| v.as_u64().unwrap()).sum();
    assert_eq!(total, bank["steps"].as_u64().unwrap());
    assert!(
        counts.keys().all(|k| names
            .iter()
            .any(|n| k.as_str() == *n || k.starts_with(&format!("{n}: ")))),
        "{counts:?}"
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("| controller | reached |"), "{stdout}");
    // The bank file runs as a controller.
    let o = tomslam()
        .current_dir(d)
        .args(["simulate", "--scenario", "corridor", "--seed", "3"])
        .args(["--controller", "bank:b/bank.toml", "--out", "run"])
        .output()
        .unwrap();
    assert_succeeded(&o);
    let steps = std::fs::read_to_string(d.join("run/steps.csv")).unwrap();
    assert!(
        steps.lines().next().unwrap().ends_with(",decided_by"),
        "{steps}"
    );
}

#[test]
fn bank_refuses_one_environment_a_repeated_one_and_other_actions() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let refused = |envs: &[&str]| {
        let mut cmd = tomslam();
        cmd.current_dir(d)
            .args(["bank", "--scenario", "corridor", "--quick", "--out", "b"]);
        for e in envs {
            cmd.args(["--env", e]);
        }
        let o = cmd.output().unwrap();
        assert!(!o.status.success(), "{envs:?} was accepted");
        assert!(!d.join("b").exists(), "{envs:?} left an output folder");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let e = refused(&["corridor"]);
    assert!(e.contains("at least two environments, got 1"), "{e}");
    let e = refused(&["corridor", "corridor"]);
    assert!(e.contains("`corridor` is given twice"), "{e}");
    let o = tomslam()
        .args(["scenario", "show", "corridor"])
        .output()
        .unwrap();
    assert_succeeded(&o);
    let text = String::from_utf8_lossy(&o.stdout)
        .replacen("name = \"corridor\"", "name = \"renamed\"", 1)
        .replacen("name = \"back15\"", "name = \"reverse15\"", 1);
    std::fs::write(d.join("renamed.toml"), text).unwrap();
    let e = refused(&["corridor", "renamed.toml"]);
    assert!(
        e.contains("environment `renamed`: its actions") && e.contains("reverse15"),
        "{e}"
    );
    let e = refused(&["corridor", "missing.toml"]);
    assert!(e.contains("--env missing.toml"), "{e}");
    // The seed count is checked by the library's request, named by its flag here.
    let o = tomslam()
        .current_dir(d)
        .args(["bank", "--scenario", "corridor", "--env", "corridor"])
        .args(["--env", "paper", "--runs", "0", "--out", "b"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(!d.join("b").exists());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("--runs 0: give between 1 and 10000 seeds"),
        "{e}"
    );
}
