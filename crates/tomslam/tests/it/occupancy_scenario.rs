//! A scenario with a map end to end: its path planned on the map (through waypoints), a
//! mission, the map figure and MCAP grid, errors naming the field, and a sweep finding the map.

use crate::occupancy_support::{FREE, OCC, write_map};
use nalgebra::Point2;
use std::path::{Path, PathBuf};
use tomslam::control::Script;
use tomslam::mission::{RunOptions, run_mission};
use tomslam::scenario::Scenario;

/// An 8 m × 3 m room bordered by walls, cut by a wall of cells from the bottom up to
/// 0.9 m below the top; writes it (0.1 m cells) and a scenario planning across it.
fn maze(dir: &Path, scenario_fields: &str) -> PathBuf {
    let (w, h) = (80usize, 30usize);
    let mut rows = vec![vec![FREE; w]; h];
    for (j_top, row) in rows.iter_mut().enumerate() {
        let j = h - 1 - j_top;
        for (i, px) in row.iter_mut().enumerate() {
            if i == 0 || i == w - 1 || j == 0 || j == h - 1 || (i == 40 && j < 21) {
                *px = OCC;
            }
        }
    }
    std::fs::create_dir_all(dir.join("maps")).unwrap();
    write_map(
        &dir.join("maps"),
        "maze",
        &rows,
        "resolution: 0.1\norigin: [-1.0, -1.5, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    );
    let toml = format!(
        "name = \"maze\"\n\n[world]\nwalls = []\nbeacons = [[0.5, 1.0], [2.5, -1.0], [4.5, 1.0], [5.5, -1.0]]\nmap = \"maps/maze.yaml\"\n\n[path]\n{scenario_fields}\n"
    );
    let path = dir.join("maze.toml");
    std::fs::write(&path, toml).unwrap();
    path
}

const PLANNED: &str = "start = [0.0, -0.5]\ngoal = [6.0, -0.5]\nrobot_radius_m = 0.2";

#[test]
fn a_scenario_with_a_map_plans_its_path_and_runs_a_mission() {
    let dir = tempfile::tempdir().unwrap();
    let file = maze(dir.path(), PLANNED);
    // Loaded from another folder: the map is found beside the scenario file.
    let s = Scenario::from_file(&file).unwrap();
    let pts = s.path.points();
    assert_eq!(pts[0], Point2::new(0.0, -0.5));
    assert_eq!(*pts.last().unwrap(), Point2::new(6.0, -0.5));
    // Over the wall's end (its top at y = 0.6 m, + 0.2 m clearance): longer than 6 m.
    assert!(pts.iter().any(|p| p.y > 0.6), "{pts:?}");
    assert!(s.d0_m() > 6.5, "{}", s.d0_m());
    let grid = s.world.grid.as_ref().unwrap();
    assert_eq!((grid.width(), grid.height()), (80, 30));
    // The wall of cells hides the beacon behind it from the start.
    assert!(!s.world.visible(pts[0], Point2::new(5.5, -1.0)));
    assert!(s.world.visible(pts[0], Point2::new(0.5, 1.0)));
    let mut c = Script::parse("fwd15*2", &s.actions).unwrap();
    let opts = RunOptions {
        seed: 3,
        ..RunOptions::default()
    };
    let log = run_mission(&s, &mut c, &opts).unwrap();
    assert_eq!(log.summary.steps, 2);
    assert!(log.scans.iter().any(|scan| scan.observed > 0));
    // Same seed, same log.
    let again = run_mission(
        &s,
        &mut Script::parse("fwd15*2", &s.actions).unwrap(),
        &opts,
    )
    .unwrap();
    assert_eq!(
        tomslam::report::mission::steps_csv(&log.steps).unwrap(),
        tomslam::report::mission::steps_csv(&again.steps).unwrap()
    );
    // The map figure draws the blocked cells as runs along rows: their area is the blocked
    // cells' area, in fewer shapes than cells; and the planned path.
    let figure = tomslam::report::mission::map_figure(&s, &log, "maze");
    let blocked = grid.cells().iter().filter(|c| c.blocks()).count();
    let area: f64 = figure
        .blocked
        .iter()
        .map(|q| (q[1].x - q[0].x) * (q[3].y - q[0].y))
        .sum();
    assert!(
        (area - blocked as f64 * 0.01).abs() < 1e-9,
        "{area} {blocked}"
    );
    assert!(
        figure.blocked.len() < blocked / 2,
        "{}",
        figure.blocked.len()
    );
    assert_eq!(figure.planned_path, pts);
    let png = dir.path().join("map.png");
    tomslam::report::plot::save(&figure, &png).unwrap();
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    // The MCAP export carries the occupancy grid as a foxglove.Grid: a byte per cell, rows
    // from the bottom, placed at the map's origin.
    let mut c = Script::parse("fwd15", &s.actions).unwrap();
    let log = run_mission(&s, &mut c, &tomslam::report::mcap::export_options(&s, 3)).unwrap();
    let bytes = tomslam::report::mcap::write_mcap(std::io::Cursor::new(Vec::new()), &s, &log)
        .unwrap()
        .into_inner();
    let grids: Vec<_> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == tomslam::report::mcap::GRID_TOPIC)
        .collect();
    assert_eq!(grids.len(), 1);
    assert_eq!(
        grids[0].channel.schema.as_ref().unwrap().name,
        "foxglove.Grid"
    );
    let g = <foxglove::messages::Grid as prost::Message>::decode(&grids[0].data[..]).unwrap();
    assert_eq!((g.column_count, g.row_stride, g.cell_stride), (80, 80, 1));
    assert_eq!(g.data.len(), 80 * 30);
    let origin = g.pose.unwrap().position.unwrap();
    assert_eq!((origin.x, origin.y), (-1.0, -1.5));
    // Cell (40, 5) is in the wall, (20, 5) free; row 0 is the bottom border.
    assert_eq!(g.data[5 * 80 + 40], 100);
    assert_eq!(g.data[5 * 80 + 20], 0);
    assert!(g.data[..80].iter().all(|&c| c == 100));
}

#[test]
fn a_map_path_is_planned_through_the_waypoints() {
    let dir = tempfile::tempdir().unwrap();
    let file = maze(dir.path(), PLANNED);
    let text = std::fs::read_to_string(&file).unwrap();
    // Above the wall's end, left of it: the path goes there, then on to the goal.
    std::fs::write(
        &file,
        format!("{text}\n[mission]\nwaypoints = [[1.5, 1.2]]\n"),
    )
    .unwrap();
    let s = Scenario::from_file(&file).unwrap();
    let pts = s.path.points();
    assert!(pts.contains(&Point2::new(1.5, 1.2)), "{pts:?}");
    assert_eq!(pts[0], Point2::new(0.0, -0.5));
    assert_eq!(*pts.last().unwrap(), Point2::new(6.0, -0.5));
    let legs = s.legs();
    assert_eq!(legs.len(), 2);
    let first: f64 = legs[0].d0_m();
    let straight = (1.5f64 - 0.0).hypot(1.2 - -0.5);
    assert!((first - straight).abs() < 1e-9, "{first} {straight}");
    // Every stretch of the joined path keeps the robot's clearance.
    let grid = s.world.grid.as_ref().unwrap();
    for w in pts.windows(2) {
        for k in 0..=50 {
            let q = w[0] + (w[1] - w[0]) * (f64::from(k) / 50.0);
            assert!(!grid.is_blocked(q), "{q:?}");
        }
    }
    // A waypoint inside the wall is an error naming it.
    std::fs::write(
        &file,
        format!("{text}\n[mission]\nwaypoints = [[1.5, 1.2], [3.0, -1.0]]\n"),
    )
    .unwrap();
    let err = Scenario::from_file(&file).unwrap_err().to_string();
    assert!(err.contains("mission.waypoints[1]"), "{err}");
}

#[test]
fn scenario_map_errors_name_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let check = |fields: &str, want: &[&str]| {
        let file = maze(dir.path(), fields);
        let err = Scenario::from_file(&file).unwrap_err().to_string();
        for w in want {
            assert!(err.contains(w), "{fields}: `{w}` not in {err}");
        }
    };
    check(
        "start = [0.0, -0.5]\ngoal = [3.05, -0.5]\nrobot_radius_m = 0.2",
        &["path.goal", "occupied"],
    );
    check(
        "start = [-0.85, -0.5]\ngoal = [6.0, -0.5]\nrobot_radius_m = 0.2",
        &["path.start", "closer than"],
    );
    check(
        "start = [0.0, -0.5]\ngoal = [6.0, -0.5]\nrobot_radius_m = 1.0",
        &["path.goal", "closer than"],
    );
    check(
        "start = [0.0, -0.5]\ngoal = [6.0, -0.5]\nrobot_radius_m = 0.5",
        &["path.goal", "no free path"],
    );
    check(
        "start = [0.0, -0.5]\ngoal = [6.0, -0.5]",
        &["path.robot_radius_m", "missing"],
    );
    check(
        "start = [0.0, -0.5]\nrobot_radius_m = 0.2",
        &["path.goal", "missing"],
    );
    check(
        "points = [[0.0, -0.5], [3.05, -0.5]]",
        &["path.points[1]", "occupied"],
    );
    check(
        "points = [[0.0, -0.5], [6.0, -0.5]]\nstart = [0.0, -0.5]\ngoal = [6.0, -0.5]\nrobot_radius_m = 0.2",
        &["path.points", "not both"],
    );
    check(
        "points = [[0.0, -0.5], [2.0, -0.5]]\nrobot_radius_m = 0.2",
        &["path.robot_radius_m"],
    );
    // A listed path on the map is kept as written.
    let file = maze(dir.path(), "points = [[0.0, -0.5], [2.0, -0.5]]");
    let s = Scenario::from_file(&file).unwrap();
    assert_eq!(s.d0_m(), 2.0);
    // A broken map names world.map and the map file.
    std::fs::write(
        dir.path().join("maps/maze.yaml"),
        "image: maze.pgm\nresolution: -1\n",
    )
    .unwrap();
    let err = Scenario::from_file(&file).unwrap_err().to_string();
    assert!(
        err.contains("world.map") && err.contains("maze.yaml") && err.contains("resolution"),
        "{err}"
    );
    // A start and goal without a map.
    let err = Scenario::from_toml_str(
        "[path]\nstart = [0.0, 0.0]\ngoal = [5.0, 0.0]\nrobot_radius_m = 0.2\n",
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("world.map"), "{err}");
}

/// A sweep over a scenario file with a relative `world.map` finds the map beside the scenario
/// file, as `Scenario::from_file` does, wherever the spec and the working folder are.
#[test]
fn a_sweep_finds_the_map_beside_its_scenario_file() {
    let dir = tempfile::tempdir().unwrap();
    let scenarios = dir.path().join("scenarios");
    std::fs::create_dir_all(&scenarios).unwrap();
    maze(&scenarios, PLANNED);
    let spec_text = "name = \"maze-sweep\"\nscenarios = [\"scenarios/maze.toml\"]\ncontrollers = [\"script:fwd15*2\"]\nseeds = [1]\n[grid]\n\"mission.delta\" = [0.015, 0.02]\n";
    let spec = tomslam::sweep::SweepSpec::from_toml_str(spec_text, dir.path()).unwrap();
    let runs = spec.runs();
    assert_eq!(runs.len(), 2);
    for key in &runs {
        let s = spec.scenario(key).unwrap();
        let grid = s.world.grid.as_ref().expect("the variant has the map");
        assert_eq!((grid.width(), grid.height()), (80, 30));
    }
    let record = tomslam::sweep::run_one(&spec, &runs[0]).unwrap();
    assert_eq!(record.steps, 2);
}
