//! End-to-end tests of `tomslam reproduce --quick`.

use crate::common::tomslam;
use std::path::Path;

fn reproduce(dir: &Path, threads: &str) {
    tomslam()
        .env("RAYON_NUM_THREADS", threads)
        .args([
            "reproduce",
            "--quick",
            // One closed-loop seed per controller: the collection, the fits and the solves,
            // which no option shortens, are the rest of the work, and the test checks the
            // files and their consistency, not the statistics.
            "--runs",
            "1",
            "--scenario",
            "corridor",
            "--seed",
            "3",
            "--out",
        ])
        .arg(dir)
        .assert()
        .success();
}

#[test]
fn quick_pipeline_writes_a_consistent_deterministic_report() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    // The two runs at once: the test takes as long as the slower of them.
    std::thread::scope(|scope| {
        scope.spawn(|| reproduce(a.path(), "2"));
        scope.spawn(|| reproduce(b.path(), "1"));
    });

    // Same seed, any thread count: byte-identical results.
    let ra = std::fs::read(a.path().join("results.json")).unwrap();
    let rb = std::fs::read(b.path().join("results.json")).unwrap();
    assert_eq!(
        ra, rb,
        "results.json differs between 2 threads and 1 thread"
    );

    for f in [
        "report.md",
        "report.html",
        "results.json",
        "model.json",
        "data.csv",
        "dp_steps.csv",
        "heuristic_steps.csv",
        "map.png",
        "map.svg",
        "value.png",
        "policy.svg",
        "pose_error.png",
        "trajectory.svg",
        "fit.png",
        "prediction.png",
        "prediction.svg",
    ] {
        let p = a.path().join(f);
        assert!(
            p.metadata().map(|m| m.len() > 100).unwrap_or(false),
            "{f} missing or empty"
        );
    }

    insta::assert_snapshot!("quick_corridor_results_json", String::from_utf8_lossy(&ra));

    // The report's numbers are those of results.json.
    let r: serde_json::Value = serde_json::from_slice(&ra).unwrap();
    let md = std::fs::read_to_string(a.path().join("report.md")).unwrap();
    let html = std::fs::read_to_string(a.path().join("report.html")).unwrap();
    // The page opens fast: the heatmaps (one rectangle per grid cell as SVG) are inlined as
    // PNG, every other figure as SVG, and none is missing.
    assert!(
        html.len() < 2_000_000,
        "report.html is {} bytes, over 2 MB",
        html.len()
    );
    assert!(!html.contains("missing)"), "report.html lacks a figure");
    assert!(html.contains("<svg"), "report.html inlines no SVG figure");
    let controllers = r["controllers"].as_array().unwrap();
    assert!(controllers.len() >= 5);
    for c in controllers {
        let s = &c["stats"];
        let reached = s["reached"].as_u64().unwrap();
        let runs = s["runs"].as_u64().unwrap();
        let desc = c["description"].as_str().unwrap();
        assert!(md.contains(desc), "report.md lacks {desc}");
        assert!(
            md.contains(&format!("| {reached}/{runs} |")),
            "{desc}: reached count"
        );
        if reached > 0 {
            let cell = format!(
                "{:.0} ± {:.0}",
                s["time_mean_s"].as_f64().unwrap(),
                s["time_std_s"].as_f64().unwrap()
            );
            assert!(md.contains(&cell), "report.md lacks {cell} for {desc}");
            assert!(html.contains(&cell), "report.html lacks {cell} for {desc}");
        }
    }
    let ratio = r["ratio_dp_to_heuristic"].as_f64();
    if let Some(x) = ratio {
        assert!(
            md.contains(&format!("**{x:.3}**")),
            "ratio {x:.3} not in report.md"
        );
    }
    assert!(md.contains("1220") && md.contains("1409"));
    for f in r["findings"].as_array().unwrap() {
        assert!(md.contains(f.as_str().unwrap()));
    }

    // The DP law picked only admissible actions: the runner rejects anything else, and the
    // recorded run's actions are allowed for the heading they were taken in.
    let steps = std::fs::read_to_string(a.path().join("dp_steps.csv")).unwrap();
    let mut rd = csv::Reader::from_reader(steps.as_bytes());
    for rec in rd.records() {
        let rec = rec.unwrap();
        let (action, heading) = (&rec[2], &rec[5]);
        if action.starts_with("fwd") {
            assert_eq!(heading, "toward_goal");
        }
        if action.starts_with("back") {
            assert_eq!(heading, "toward_start");
        }
    }

    // Self-contained HTML: every figure inlined, nothing fetched.
    let inlined =
        html.matches("<svg").count() + html.matches("src=\"data:image/png;base64,").count();
    assert!(inlined >= 6, "figures not inlined");
    assert_eq!(
        html.matches("src=\"").count(),
        html.matches("src=\"data:image/png;base64,").count(),
        "an image is not a data URI"
    );
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http"));
    assert!(
        !html.contains("(figure"),
        "a figure is missing from the HTML"
    );

    // If the DP law is slower than the heuristic or fails, the report says why.
    let mean = |key: &str| {
        controllers.iter().find(|c| c["key"] == key).map(|c| {
            (
                c["stats"]["time_mean_s"].as_f64(),
                c["stats"]["failures"].as_u64().unwrap(),
            )
        })
    };
    if let (Some((dp, dp_fail)), Some((h, _))) = (mean("dp"), mean("heuristic")) {
        let slower = dp_fail > 0 || dp.zip(h).is_none_or(|(d, h)| d > h);
        if slower {
            assert!(md.contains("Why the DP law does worse than the heuristic here"));
        }
    }
}

#[test]
fn bad_reproduce_options_fail_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        vec!["reproduce", "--runs", "0"],
        vec!["reproduce", "--scenario", "/nonexistent.toml"],
        vec!["reproduce", "--w0-quantile", "1.5"],
        vec!["reproduce", "--w0-quantile", "nan"],
        vec!["reproduce", "--bootstrap", "1000000"],
    ] {
        let out = tomslam()
            .args(&args)
            .arg("--out")
            .arg(dir.path().join("o"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success());
        assert!(stderr.starts_with("error:"), "{stderr}");
        assert!(!stderr.contains("panicked at"));
        assert!(!dir.path().join("o").join("results.json").exists());
    }
}
