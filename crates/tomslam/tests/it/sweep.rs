//! Sweeps: the spec's runs, keys and ids; runs seeded by their keys; merging in any order and
//! from any sharding to the same bytes; incomplete, duplicate and foreign records refused;
//! spec errors naming the field.

use std::path::Path;
use tomslam::progress::Silent;
use tomslam::sweep::{RunKey, RunRecord, Shard, SweepError, SweepSpec, merge, run_many, run_one};

/// 1 scenario × 2 grid values × 2 controllers × 2 seeds; the time limit keeps runs short.
const TINY: &str = r#"
name = "tiny"
scenarios = ["corridor"]
controllers = ["hysteresis", "script:fwd15*4"]
seeds = [3, 7]
[grid]
"robot.sigma_v_per_speed" = [0.10, 0.16]
"mission.time_limit_s" = [120]
"#;

fn tiny() -> SweepSpec {
    SweepSpec::from_toml_str(TINY, Path::new(".")).unwrap()
}

fn err(text: &str) -> String {
    match SweepSpec::from_toml_str(text, Path::new(".")) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn runs_are_the_cartesian_product_in_a_fixed_order_with_stable_ids() {
    let spec = tiny();
    let runs = spec.runs();
    assert_eq!(runs.len(), 8);
    assert_eq!(spec.manifest().len(), 8);
    // Grid axes in field-name order; the first axis varies slowest, seeds fastest.
    assert_eq!(runs[0].params[0].field, "mission.time_limit_s");
    assert_eq!(runs[0].params[1].field, "robot.sigma_v_per_speed");
    assert_eq!(runs[0].params[1].value, "0.1");
    assert_eq!(runs[4].params[1].value, "0.16");
    assert_eq!(
        runs.iter().map(|k| k.seed).collect::<Vec<_>>(),
        [3, 7, 3, 7, 3, 7, 3, 7]
    );
    assert_eq!(runs[0].controller, "hysteresis");
    assert_eq!(runs[2].controller, "script:fwd15*4");
    assert_eq!(
        runs[0].variant(),
        "corridor mission.time_limit_s=120 robot.sigma_v_per_speed=0.1"
    );
    // Ids are a function of the key alone: distinct, and fixed by the recipe (SHA-256 of the
    // key's compact JSON), so they do not change between versions of Rust or machines. The
    // literal is Python's hashlib.sha256(json.dumps(key, separators=(",", ":"))) of the key.
    let mut ids: Vec<String> = runs.iter().map(RunKey::run_id).collect();
    assert_eq!(ids[0], runs[0].clone().run_id());
    assert_eq!(ids[0].len(), 16);
    assert_eq!(ids[0], "7a15d96d3b0ff4d5");
    ids.sort();
    ids.dedup();
    assert_eq!(ids.len(), 8);
    for (i, k) in runs.iter().enumerate() {
        assert_eq!(spec.manifest().index_of(k), Some(i));
    }
    // The fingerprint ignores comments and layout, not content.
    let commented = format!("# a comment\n{TINY}");
    assert_eq!(
        SweepSpec::from_toml_str(&commented, Path::new("."))
            .unwrap()
            .manifest()
            .fingerprint,
        spec.manifest().fingerprint
    );
    let other = TINY.replace("[3, 7]", "[3, 8]");
    assert_ne!(
        SweepSpec::from_toml_str(&other, Path::new("."))
            .unwrap()
            .manifest()
            .fingerprint,
        spec.manifest().fingerprint
    );
}

#[test]
fn the_grid_is_applied_to_the_scenario_and_shards_partition_the_runs() {
    let spec = tiny();
    let runs = spec.runs();
    let low = spec.scenario(&runs[0]).unwrap();
    let high = spec.scenario(&runs[4]).unwrap();
    assert_eq!(low.robot.noise.v_per_speed, 0.10);
    assert_eq!(high.robot.noise.v_per_speed, 0.16);
    assert_eq!(low.task.time_limit_s, 120.0);
    let m = spec.manifest();
    let mut union: Vec<RunKey> = (0..3)
        .flat_map(|i| m.shard(Shard::new(i, 3).unwrap()))
        .collect();
    assert_eq!(union.len(), runs.len());
    union.sort_by_key(|k| m.index_of(k));
    assert_eq!(union, runs);
    assert_eq!(Shard::parse("1/3").unwrap(), Shard::new(1, 3).unwrap());
    for bad in ["3/3", "1", "-1/2", "a/b", "0/0", ""] {
        let e = Shard::parse(bad).unwrap_err().to_string();
        assert!(e.contains("I/N"), "{bad}: {e}");
    }
}

#[test]
fn runs_are_seeded_by_their_key_and_merge_to_the_same_bytes_in_any_order() {
    let spec = tiny();
    let runs = spec.runs();
    let records = run_many(&spec, &runs, &Silent).unwrap();
    // The key's seed is the mission's noise seed, the same for every controller.
    assert_eq!(run_one(&spec, &runs[1]).unwrap(), records[1]);
    assert!(records.iter().all(|r| r.key.seed == 3 || r.key.seed == 7));
    assert_ne!(records[0].time_s, 0.0);
    // The script stops after four steps; hysteresis runs to the time limit or the end.
    assert_eq!(records[2].outcome, "controller_stopped");
    assert_eq!(records[2].steps, 4);
    assert!(records[0].steps > 4, "{:?}", records[0]);
    // Shards merged through their JSON files give the same bytes as the whole run.
    let whole = merge(spec.manifest(), records.clone()).unwrap();
    let m = spec.manifest();
    let mut from_shards: Vec<RunRecord> = Vec::new();
    for i in (0..2).rev() {
        let part = run_many(&spec, &m.shard(Shard::new(i, 2).unwrap()), &Silent).unwrap();
        let json = serde_json::to_string(&part).unwrap();
        from_shards.extend(serde_json::from_str::<Vec<RunRecord>>(&json).unwrap());
    }
    let sharded = merge(m, from_shards).unwrap();
    assert_eq!(sharded, whole);
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    let files = whole.write(a.path()).unwrap();
    sharded.write(b.path()).unwrap();
    assert_eq!(files.len(), tomslam::sweep::MERGED_FILES.len());
    for name in tomslam::sweep::MERGED_FILES {
        let x = std::fs::read(a.path().join(name)).unwrap();
        assert!(!x.is_empty(), "{name}");
        assert_eq!(x, std::fs::read(b.path().join(name)).unwrap(), "{name}");
    }
    // One summary row per variant × controller.
    assert_eq!(whole.summary.len(), 4);
    assert_eq!(whole.summary[1].controller, "script:fwd15*4");
    assert_eq!(whole.summary[1].reached, 0);
    assert_eq!(whole.summary[1].time_mean_s, None);
    let csv = String::from_utf8(whole.runs_csv().unwrap()).unwrap();
    assert_eq!(csv.lines().count(), 9);
    assert!(csv.starts_with(
        "run_id,scenario,mission.time_limit_s,robot.sigma_v_per_speed,controller,seed,"
    ));

    // Incomplete, duplicate, foreign and unknown records are refused, naming the run.
    let e = merge(m, records[1..].to_vec()).unwrap_err();
    assert!(matches!(
        e,
        SweepError::Incomplete {
            count: 1,
            total: 8,
            ..
        }
    ));
    let msg = e.to_string();
    assert!(
        msg.contains(&runs[0].run_id()) && msg.contains("seed 3"),
        "{msg}"
    );
    let mut twice = records.clone();
    twice.push(records[5].clone());
    assert!(matches!(merge(m, twice), Err(SweepError::Duplicate { .. })));
    let mut foreign = records.clone();
    foreign[3].fingerprint = "0".repeat(64);
    let msg = merge(m, foreign).unwrap_err().to_string();
    assert!(msg.contains("another sweep"), "{msg}");
    let mut unknown = records.clone();
    unknown[0].key.seed = 99;
    assert!(matches!(
        merge(m, unknown),
        Err(SweepError::UnknownKey { .. })
    ));
    let mut stray = runs[0].clone();
    stray.controller = "hysteresis:0.1,0.015,0.009".into();
    assert!(matches!(
        run_one(&spec, &stray),
        Err(SweepError::UnknownKey { .. })
    ));
}

#[test]
fn spec_errors_name_the_field_and_the_value() {
    let base = "scenarios = [\"corridor\"]\ncontrollers = [\"hysteresis\"]\nseeds = [1]\n";
    let cases: &[(&str, &[&str])] = &[
        (&format!("{base}controler = 1\n"), &["controler"]),
        (
            &format!("{base}[grid]\n\"sensor.fov_degs\" = [170]\n"),
            &["fov_degs"],
        ),
        (
            &format!("{base}[grid]\n\"sensor.fov_deg\" = [170, 400]\n"),
            &["sensor.fov_deg", "400"],
        ),
        (
            &format!("{base}[grid]\n\"sensor.fov_deg\" = []\n"),
            &["sensor.fov_deg", "at least one"],
        ),
        (
            &format!("{base}[grid]\n\"sensor.fov_deg\" = [170, 170]\n"),
            &["twice"],
        ),
        (
            &format!("{base}[grid]\n\"sensor.fov_deg\" = 170\n"),
            &["sensor.fov_deg", "list"],
        ),
        (&format!("{base}[grid]\n\"name.x\" = [1]\n"), &["name.x"]),
        (&format!("{base}[grid]\nname = [\"a\"]\n"), &["name"]),
        (
            "scenarios = [\"corridor\"]\ncontrollers = [\"script:nope*2\"]\nseeds = [1]\n",
            &["script:nope*2", "nope"],
        ),
        (
            "scenarios = [\"corridor\"]\ncontrollers = [\"hysteresis\", \"hysteresis\"]\nseeds = [1]\n",
            &["controllers", "twice"],
        ),
        (
            "scenarios = [\"corridor\"]\ncontrollers = []\nseeds = [1]\n",
            &["controllers"],
        ),
        (
            "scenarios = [\"atlantis\"]\ncontrollers = [\"hysteresis\"]\nseeds = [1]\n",
            &["atlantis", "corridor"],
        ),
        (
            "scenarios = [\"missing.toml\"]\ncontrollers = [\"hysteresis\"]\nseeds = [1]\n",
            &["scenarios[0]", "missing.toml"],
        ),
        (
            "scenarios = [\"corridor\", \"corridor\"]\ncontrollers = [\"hysteresis\"]\nseeds = [1]\n",
            &["scenarios[1]", "name"],
        ),
        (
            "scenarios = [\"corridor\"]\ncontrollers = [\"hysteresis\"]\nseeds = [1, -2]\n",
            &["seeds[1]", "-2"],
        ),
        (
            "scenarios = [\"corridor\"]\ncontrollers = [\"hysteresis\"]\nseeds = [1, 1]\n",
            &["seeds", "twice"],
        ),
        (
            "scenarios = [\"corridor\"]\ncontrollers = [\"hysteresis\"]\nseeds = { count = 0 }\n",
            &["seeds", "at least one"],
        ),
        (
            "scenarios = [\"corridor\"]\ncontrollers = [\"hysteresis\"]\nseeds = { cout = 3 }\n",
            &["seeds.cout"],
        ),
        (
            "scenarios = [\"corridor\"]\ncontrollers = [\"hysteresis\"]\nseeds = 3\n",
            &["seeds", "count"],
        ),
        (
            "scenarios = [\"corridor\"]\ncontrollers = [\"hysteresis\"]\nseeds = { count = 100000000 }\n",
            &["seeds.count"],
        ),
        (
            "scenarios = [\"corridor\"]\ncontrollers = [\"hysteresis\"]\n",
            &["seeds"],
        ),
    ];
    for (text, needles) in cases {
        let e = err(text);
        for n in *needles {
            assert!(e.contains(n), "expected `{n}` in: {e}\n--- spec:\n{text}");
        }
    }
    // A seed range and a nested grid table are accepted.
    let s = SweepSpec::from_toml_str(
        "scenarios = [\"corridor\"]\ncontrollers = [\"hysteresis\"]\nseeds = { count = 3, first = 10 }\n[grid.sensor]\nfov_deg = [170, 180]\n",
        Path::new("."),
    )
    .unwrap();
    assert_eq!(s.manifest().seeds, [10, 11, 12]);
    assert_eq!(s.manifest().grid[0].field, "sensor.fov_deg");
}

#[test]
fn scenario_and_law_files_are_found_relative_to_the_spec() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("scen");
    std::fs::create_dir(&sub).unwrap();
    std::fs::write(
        sub.join("short.toml"),
        "name = \"short\"\n[path]\npoints = [[0.0, 0.0], [3.0, 0.0]]\n",
    )
    .unwrap();
    let spec_file = dir.path().join("s.toml");
    std::fs::write(
        &spec_file,
        "scenarios = [\"scen/short.toml\", \"corridor\"]\ncontrollers = [\"script:fwd15*2\"]\nseeds = [1]\n",
    )
    .unwrap();
    let spec = SweepSpec::from_file(&spec_file).unwrap();
    assert_eq!(spec.manifest().name, "s");
    assert_eq!(spec.manifest().scenarios, ["short", "corridor"]);
    let runs = spec.runs();
    assert_eq!(spec.scenario(&runs[0]).unwrap().d0_m(), 3.0);
    // Editing the scenario file changes the fingerprint: its shards no longer merge.
    let before = spec.manifest().fingerprint.clone();
    std::fs::write(
        sub.join("short.toml"),
        "name = \"short\"\n[path]\npoints = [[0.0, 0.0], [4.0, 0.0]]\n",
    )
    .unwrap();
    assert_ne!(
        SweepSpec::from_file(&spec_file)
            .unwrap()
            .manifest()
            .fingerprint,
        before
    );
}

#[test]
fn the_example_spec_loads_and_sweep_types_cross_threads() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/example.toml");
    let spec = SweepSpec::from_file(&path).unwrap();
    assert_eq!(spec.manifest().name, "example");
    assert_eq!(spec.runs().len(), 80);
    // A Python binding hands these to worker threads and processes.
    fn send_sync<T: Send + Sync>() {}
    send_sync::<SweepSpec>();
    send_sync::<RunKey>();
    send_sync::<RunRecord>();
    send_sync::<tomslam::sweep::Merged>();
    send_sync::<SweepError>();
}

/// Every spec shipped in `sweeps/` (the guide's results pages run them) loads, with at least
/// one run and a name that matches its file.
#[test]
fn every_shipped_spec_loads() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let spec =
            SweepSpec::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(!spec.runs().is_empty(), "{}", path.display());
        let stem = path
            .file_stem()
            .unwrap()
            .to_string_lossy()
            .replace('_', "-");
        assert!(
            spec.manifest().name.starts_with(&stem),
            "{}: name {}",
            path.display(),
            spec.manifest().name
        );
        seen += 1;
    }
    assert!(seen >= 6, "{seen} specs");
}

#[test]
fn a_run_whose_filter_fails_is_recorded_not_fatal() {
    // Valid but extreme values: odometry noise at its limit with a nearly exact sensor make
    // the filter's innovation covariance lose definiteness within seconds.
    let text = r#"
name = "extreme"
scenarios = ["corridor"]
controllers = ["script:fwd15*20"]
seeds = [1]
[grid]
"robot.sigma_v_floor_m_per_s" = [0.0005, 10.0]
"robot.sigma_w_floor_deg_per_s" = [1000.0]
"sensor.sigma_range_m" = [1e-9]
"sensor.sigma_bearing_deg" = [1e-9]
"mission.time_limit_s" = [300]
"#;
    let spec = SweepSpec::from_toml_str(text, Path::new(".")).unwrap();
    let runs = spec.runs();
    let records = run_many(&spec, &runs, &Silent).unwrap();
    assert_eq!(records.len(), 2);
    let failed: Vec<_> = records
        .iter()
        .filter(|r| r.outcome == "filter_diverged")
        .collect();
    assert!(!failed.is_empty(), "{records:?}");
    for r in &failed {
        assert!(!r.reached && r.stop_reason.contains("EKF"), "{r:?}");
        assert_eq!(r.run_id, r.key.run_id());
        assert!(r.time_s > 0.0 && r.time_s < 300.0, "{r:?}");
    }
    // The whole set still merges, with the failed runs counted as not reached.
    let merged = merge(spec.manifest(), records.clone()).unwrap();
    assert_eq!(merged.records, records);
    assert!(merged.summary.iter().map(|s| s.reached).sum::<usize>() < 2);
}

#[test]
fn variants_and_keys_are_made_from_their_index_and_bound_the_simulated_time() {
    // 2 scenarios × 3 × 2 grid values: 12 variants, each made from its index alone, in the
    // order of the runs (scenario slowest, then the grid axes, the first axis slowest).
    let spec = SweepSpec::from_toml_str(
        "scenarios = [\"corridor\", \"paper\"]\ncontrollers = [\"script:fwd15*2\"]\nseeds = [1, 2]\n\
         [grid]\n\"mission.time_limit_s\" = [100, 200, 300]\n\"robot.sigma_v_per_speed\" = [0.1, 0.12]\n",
        Path::new("."),
    )
    .unwrap();
    let m = spec.manifest();
    assert_eq!(m.variant_count(), 12);
    assert_eq!(m.variants().len(), 12);
    let runs = spec.runs();
    assert_eq!(m.run_keys().len(), runs.len());
    assert!(m.run_keys().eq(runs.iter().cloned()));
    for (v, (scenario, params)) in m.variants().enumerate() {
        assert_eq!((scenario.clone(), params.clone()), m.variant(v));
        // Two runs (seeds) per variant, its keys carrying the variant.
        for k in &runs[2 * v..2 * v + 2] {
            assert_eq!((&k.scenario, &k.params), (&scenario, &params));
        }
    }
    assert_eq!(m.variant(7).0, "paper");
    assert_eq!(m.variant(7).1[0].value, "100");
    assert_eq!(m.variant(7).1[1].value, "0.12");
    // Each run's simulated time is at most its variant's time limit: 2 scenarios × 2 seeds ×
    // 2 values × (100 + 200 + 300) s.
    assert_eq!(spec.simulated_time_bound_s(&runs).unwrap(), 4800.0);
    assert_eq!(spec.simulated_time_bound_s(&runs[..3]).unwrap(), 300.0);
    assert_eq!(spec.scenario(&runs[5]).unwrap().task.time_limit_s, 200.0);
    let mut foreign = runs[0].clone();
    foreign.seed = 99;
    assert!(spec.simulated_time_bound_s(&[foreign]).is_err());
}
