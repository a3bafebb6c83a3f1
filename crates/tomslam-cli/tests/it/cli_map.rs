//! `tomslam simulate` on a scenario with an occupancy-grid map, and the error for a bad map.

use crate::common::{assert_succeeded, tomslam};
use std::path::{Path, PathBuf};

/// A 6 m × 3 m room (0.1 m cells) with walls all round and a wall of cells across its middle
/// up to 0.9 m below the top, in `dir/maps/room.{pgm,yaml}`, and a scenario `dir/room.toml`
/// planning a path across it.
fn room(dir: &Path, resolution: &str) -> PathBuf {
    let (w, h) = (60usize, 30usize);
    let mut pgm = format!("P5\n{w} {h}\n255\n").into_bytes();
    for j_top in 0..h {
        let j = h - 1 - j_top;
        for i in 0..w {
            let wall = i == 0 || i == w - 1 || j == 0 || j == h - 1 || (i == 30 && j < 21);
            pgm.push(if wall { 0 } else { 254 });
        }
    }
    std::fs::create_dir_all(dir.join("maps")).unwrap();
    std::fs::write(dir.join("maps/room.pgm"), pgm).unwrap();
    std::fs::write(
        dir.join("maps/room.yaml"),
        format!(
            "image: room.pgm\nresolution: {resolution}\norigin: [-1.0, -1.5, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
        ),
    )
    .unwrap();
    let scenario = dir.join("room.toml");
    std::fs::write(
        &scenario,
        "name = \"room\"\n\n[world]\nwalls = []\nbeacons = [[0.5, 1.0], [1.5, -1.0], [3.5, 1.0], [4.0, -1.0]]\nmap = \"maps/room.yaml\"\n\n[path]\nstart = [0.0, -0.5]\ngoal = [4.0, -0.5]\nrobot_radius_m = 0.2\n",
    )
    .unwrap();
    scenario
}

#[test]
fn simulate_runs_a_scenario_with_a_map() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = room(dir.path(), "0.1");
    // Run from another folder: the map is found beside the scenario file.
    let work = dir.path().join("work");
    std::fs::create_dir_all(&work).unwrap();
    let out = tomslam()
        .current_dir(&work)
        .args(["simulate", "--scenario"])
        .arg(&scenario)
        .args(["--controller", "script:fwd15*2", "--out", "run"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let files: Vec<String> = std::fs::read_dir(work.join("run"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!files.is_empty());
    let check = tomslam()
        .args(["scenario", "check"])
        .arg(&scenario)
        .output()
        .unwrap();
    assert_succeeded(&check);
}

#[test]
fn a_bad_map_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = room(dir.path(), "-0.1");
    let out = tomslam()
        .current_dir(dir.path())
        .args(["simulate", "--scenario"])
        .arg(&scenario)
        .args(["--controller", "script:fwd15*2", "--out", "run"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    for want in ["world.map", "room.yaml", "resolution"] {
        assert!(stderr.contains(want), "`{want}` not in {stderr}");
    }
    // An image that is not one.
    room(dir.path(), "0.1");
    std::fs::write(dir.path().join("maps/room.pgm"), "not an image").unwrap();
    let out = tomslam()
        .args(["scenario", "check"])
        .arg(&scenario)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("room.pgm") && !stderr.contains("panicked"),
        "{stderr}"
    );
}
