//! Options and inputs out of range are refused before any work, with a message naming the
//! option and what would be valid.

use crate::common::tomslam;

/// Runs `tomslam ARGS` in `dir`, expecting a failure; returns stderr.
fn refused(dir: &std::path::Path, args: &[&str]) -> String {
    let o = tomslam().current_dir(dir).args(args).output().unwrap();
    assert!(!o.status.success(), "{args:?} was accepted");
    String::from_utf8(o.stderr).unwrap()
}

fn data(dir: &std::path::Path) {
    std::fs::write(
        dir.join("d.csv"),
        "action,p_k,p_k1\nfwd15,0.001,0.0011\nfwd15,0.002,0.0021\nfwd15,0.003,0.0031\n",
    )
    .unwrap();
}

#[test]
fn a_negative_number_is_a_value_whose_range_names_the_option() {
    let dir = tempfile::tempdir().unwrap();
    data(dir.path());
    let e = refused(
        dir.path(),
        &["fit", "d.csv", "--w0-quantile", "-0.5", "--out", "m.json"],
    );
    assert!(e.contains("--w0-quantile -0.5: give a quantile"), "{e}");
    let e = refused(dir.path(), &["robustness", "--noise", "-0.5", "--out", "r"]);
    assert!(e.contains("--noise -0.5"), "{e}");
}

#[test]
fn fit_names_its_floor() {
    let dir = tempfile::tempdir().unwrap();
    data(dir.path());
    let e = refused(
        dir.path(),
        &["fit", "d.csv", "--p-floor", "1e300", "--out", "m.json"],
    );
    assert!(e.contains("--p-floor 1e300"), "{e}");
    // A floor above an action's data: the message says which option dropped the rows.
    let e = refused(
        dir.path(),
        &["fit", "d.csv", "--p-floor", "0.5", "--out", "m.json"],
    );
    assert!(e.contains("--p-floor") && e.contains("usable rows"), "{e}");
    assert!(!dir.path().join("m.json").exists());
}

#[test]
fn plan_runs_and_budget_are_bounded() {
    let dir = tempfile::tempdir().unwrap();
    for (args, named) in [
        (&["plan", "--runs", "0", "--out", "p"][..], "--runs 0"),
        (
            &["plan", "--runs", "1000000000", "--out", "p"][..],
            "--runs 1000000000",
        ),
        (
            &["plan", "--budget", "1000000000", "--out", "p"][..],
            "--budget 1000000000",
        ),
        (&["plan", "--budget", "0", "--out", "p"][..], "--budget 0"),
        (
            &["plan", "--particles", "0", "--out", "p"][..],
            "--particles 0",
        ),
        (
            &["plan", "--particles", "257", "--out", "p"][..],
            "--particles 257",
        ),
    ] {
        let e = refused(dir.path(), args);
        assert!(e.contains(named) && e.contains("give between 1 and"), "{e}");
    }
    for (margin, shown) in [("-0.5", "-0.5"), ("nan", "NaN"), ("1", "1")] {
        let e = refused(dir.path(), &["plan", "--margin", margin, "--out", "p"]);
        assert!(
            e.contains(&format!("--margin {shown}: give a margin")),
            "{e}"
        );
    }
    assert!(!dir.path().join("p").exists());
}

#[test]
fn solve_and_bench_bound_their_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let e = refused(dir.path(), &["solve", "--delta", "1e300", "--out", "l"]);
    assert!(e.contains("delta = 1e300: must be at most 1e6"), "{e}");
    let e = refused(dir.path(), &["solve", "--d0", "1e9", "--out", "l"]);
    assert!(e.contains("d0 = 1000000000: must be at most"), "{e}");
    for eps in ["nan", "-1", "1e300"] {
        let e = refused(dir.path(), &["solve", "--epsilon", eps, "--out", "l"]);
        assert!(
            e.contains("--epsilon") && e.contains("give a tolerance"),
            "{e}"
        );
    }
    let e = refused(dir.path(), &["bench", "--repeat", "0"]);
    assert!(e.contains("--repeat 0: give between 1 and 1000"), "{e}");
    assert!(!dir.path().join("l").exists());
}

#[test]
fn repeated_robustness_factors_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let e = refused(
        dir.path(),
        &["robustness", "--geometry", "0.9,1.1,0.9", "--out", "r"],
    );
    assert!(
        e.contains("--geometry: the factor 0.9 is given twice"),
        "{e}"
    );
}

#[test]
fn calibrate_names_the_scenario_field_of_a_nan_delta() {
    let dir = tempfile::tempdir().unwrap();
    let s = tomslam()
        .args(["scenario", "show", "corridor"])
        .output()
        .unwrap();
    let text = String::from_utf8(s.stdout).unwrap();
    assert!(text.contains("delta = 0.015"));
    std::fs::write(
        dir.path().join("s.toml"),
        text.replacen("delta = 0.015", "delta = nan", 1),
    )
    .unwrap();
    let e = refused(
        dir.path(),
        &["calibrate", "--scenario", "s.toml", "--out", "c"],
    );
    assert!(e.contains("mission.delta") && !e.contains("p_lo"), "{e}");
}

#[test]
fn outputs_in_a_missing_folder_are_refused_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let e = refused(dir.path(), &["collect", "--out", "no/such/data.csv"]);
    assert!(
        e.contains("--out no/such/data.csv") && e.contains("does not exist"),
        "{e}"
    );
}

#[cfg(unix)]
#[test]
fn sweep_merge_reads_its_shards_through_the_input_guard() {
    let dir = tempfile::tempdir().unwrap();
    let e = refused(dir.path(), &["sweep", "merge", "/dev/zero", "--out", "m"]);
    assert!(e.contains("/dev/zero is not a regular file"), "{e}");
    assert!(!dir.path().join("m").exists());
}

#[test]
fn a_sweep_prints_its_run_count_and_an_estimate_first() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("spec.toml"),
        "scenarios = [\"corridor\"]\ncontrollers = [\"script:fwd15*2\"]\nseeds = [1, 2]\n",
    )
    .unwrap();
    let o = tomslam()
        .current_dir(dir.path())
        .args(["sweep", "spec.toml", "--out", "s"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let e = String::from_utf8(o.stderr).unwrap();
    assert!(
        e.contains("2 runs (1 variants × 1 controllers × 2 seeds)"),
        "{e}"
    );
    assert!(
        e.contains("the first run took") && e.contains("more on"),
        "{e}"
    );
    // Before any run: the a-priori bound, 2 runs × the corridor's 6000 s limit = 3.33 h.
    let bound = e
        .find("simulated time at most 3.33 h (2 runs × their variant's mission time limit")
        .unwrap_or_else(|| panic!("no a-priori bound: {e}"));
    assert!(
        e[bound..].contains("the wall-time estimate follows after the first run"),
        "{e}"
    );
    assert!(bound < e.find("the first run took").unwrap(), "{e}");
}

#[test]
fn a_sweep_bounds_its_simulated_time_by_each_variants_time_limit() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("spec.toml"),
        "scenarios = [\"corridor\"]\ncontrollers = [\"script:fwd15*2\"]\nseeds = [1, 2, 3]\n\
         [grid]\n\"mission.time_limit_s\" = [600, 1200]\n",
    )
    .unwrap();
    let o = tomslam()
        .current_dir(dir.path())
        .args(["sweep", "spec.toml", "--shard", "0/2", "--out", "s"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let e = String::from_utf8(o.stderr).unwrap();
    // Shard 0/2 of 6 runs: runs 0, 2 (600 s) and 4 (1200 s): 2400 s = 0.67 h.
    assert!(
        e.contains("simulated time at most 0.67 h (3 runs × their variant's mission time limit"),
        "{e}"
    );
}

/// `tomslam bench map` runs the fixed mission among the corridor's walls and on the corridor
/// drawn into a 5 cm grid (33 m × 3 m of walls and a 0.5 m margin: 660 × 80 cells).
#[test]
fn bench_map_runs_the_mission_on_walls_and_on_a_grid() {
    let dir = tempfile::tempdir().unwrap();
    let o = tomslam()
        .current_dir(dir.path())
        .args(["bench", "map", "--repeat", "1"])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.contains("among 44 wall segments"), "{out}");
    assert!(out.contains("on a 660 × 80 grid of 5 cm cells"), "{out}");
    assert!(out.contains("grid / walls"), "{out}");
}
