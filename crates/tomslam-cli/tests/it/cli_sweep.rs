//! End-to-end tests of `tomslam sweep` and `tomslam sweep merge`: a sweep run whole and the
//! same sweep run in two shards and merged give the same bytes; bad shards, incomplete merges
//! and shards of different specs fail with a message naming what is wrong.

use crate::common::tomslam;
use std::path::Path;

const SPEC: &str = r#"
name = "tiny"
scenarios = ["corridor"]
controllers = ["hysteresis", "script:fwd15*4"]
seeds = [1, 2]
[grid]
"robot.sigma_v_per_speed" = [0.10, 0.16]
"mission.time_limit_s" = [120]
"#;

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

fn fails_with(dir: &Path, args: &[&str], needles: &[&str]) {
    let out = tomslam().current_dir(dir).args(args).output().unwrap();
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(!msg.contains("panicked"), "{msg}");
    for n in needles {
        assert!(msg.contains(n), "expected `{n}` in: {msg}");
    }
}

#[test]
fn sharded_and_merged_sweeps_have_the_bytes_of_the_whole_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("spec.toml"), SPEC).unwrap();
    let run = |args: &[&str]| {
        tomslam().current_dir(d).args(args).assert().success();
    };
    run(&["sweep", "spec.toml", "--out", "whole"]);
    run(&["sweep", "spec.toml", "--shard", "1/2", "--out", "s1"]);
    run(&["sweep", "spec.toml", "--shard", "0/2", "--out", "s0"]);
    run(&["sweep", "merge", "s1", "s0", "--out", "merged"]);
    let whole = files(&d.join("whole"));
    let names: Vec<&str> = whole.iter().map(|(n, _)| n.as_str()).collect();
    for f in tomslam::sweep::MERGED_FILES {
        assert!(names.contains(&f), "{names:?}");
    }
    assert_eq!(whole, files(&d.join("merged")));
    let csv = String::from_utf8(std::fs::read(d.join("whole/runs.csv")).unwrap()).unwrap();
    assert_eq!(csv.lines().count(), 1 + 8);
    let md = String::from_utf8(std::fs::read(d.join("whole/summary.md")).unwrap()).unwrap();
    assert!(md.contains("| `script:fwd15*4` | 0/2 |"), "{md}");

    // A missing shard: the merge names the missing runs.
    fails_with(
        d,
        &["sweep", "merge", "s0", "--out", "m2"],
        &["4 of 8 runs are missing", "seed 2", "run id"],
    );
    // A shard given twice.
    fails_with(
        d,
        &["sweep", "merge", "s0", "s0", "s1", "--out", "m2"],
        &["more than once"],
    );
    // A shard of another spec.
    std::fs::write(d.join("other.toml"), SPEC.replace("[1, 2]", "[1, 3]")).unwrap();
    run(&["sweep", "other.toml", "--shard", "1/2", "--out", "o1"]);
    fails_with(
        d,
        &["sweep", "merge", "s0", "o1", "--out", "m2"],
        &["different specs", "o1"],
    );
    assert!(!d.join("m2").exists());
    // Bad shards and specs.
    for bad in ["2/2", "1", "x/2", "0/0"] {
        fails_with(
            d,
            &["sweep", "spec.toml", "--shard", bad, "--out", "b"],
            &["--shard", bad, "I/N"],
        );
    }
    std::fs::write(
        d.join("bad.toml"),
        SPEC.replace("robot.sigma_v_per_speed", "robot.sigma_v_per_sped"),
    )
    .unwrap();
    fails_with(
        d,
        &["sweep", "bad.toml", "--out", "b"],
        &["bad.toml", "sigma_v_per_sped"],
    );
    fails_with(
        d,
        &["sweep", "merge", "nowhere", "--out", "b"],
        &["nowhere"],
    );
}
