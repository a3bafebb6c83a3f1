//! The embedded `office` scenario and its embedded map: the committed map is its generator's
//! output, the scenario validates, its path passes through the waypoints with clearance, maps
//! read from bytes match maps read from files, and the exported files give the same scenario.

#[allow(dead_code, clippy::all)] // the generator alone; its `main` writes the files
#[path = "../../examples/office_map.rs"]
mod office_map;

use nalgebra::Point2;
use tomslam::scenario::{
    EMBEDDED_MAPS, OFFICE_TOML, Scenario, ScenarioConfig, embedded_map, export_files,
};
use tomslam::world::{Cell, Clearance, MapError, OccupancyGrid};

#[test]
fn the_committed_office_map_and_beacons_are_the_generators_output() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/maps");
    let pgm = std::fs::read(dir.join("office.pgm")).unwrap();
    let yaml = std::fs::read_to_string(dir.join("office.yaml")).unwrap();
    // A mismatch: rebuild with `cargo run -p tomslam --example office_map -- scenarios/maps`.
    assert!(
        pgm == office_map::office_pgm(),
        "office.pgm is not the generator's"
    );
    assert_eq!(yaml, office_map::office_yaml());
    assert!(pgm.len() < 200_000, "{}", pgm.len());
    let m = embedded_map("office").unwrap();
    assert!(m.image == pgm.as_slice());
    assert_eq!(m.yaml, yaml);
    assert!(yaml.contains(&format!("image: {}\n", m.image_file)));
    let c = ScenarioConfig::from_toml_str(OFFICE_TOML).unwrap();
    assert_eq!(c.world.beacons, office_map::office_beacons());
    assert!(OFFICE_TOML.contains(&office_map::office_beacons_toml()));
    // Read back, the grid is the generator's: 30 m × 20 m of 0.1 m cells, a wall all round.
    let grid = m.grid().unwrap();
    assert_eq!((grid.width(), grid.height()), (300, 200));
    assert_eq!(grid.resolution_m(), 0.1);
    assert!(grid.is_blocked(Point2::new(0.05, 10.0)));
    assert!(
        grid.is_blocked(Point2::new(13.0, 4.0)),
        "the loop's south wall"
    );
    assert!(!grid.is_blocked(Point2::new(9.0, 4.0)), "an office's door");
    assert!(!grid.is_blocked(Point2::new(15.0, 5.0)), "the corridor");
}

#[test]
fn the_office_validates_with_its_stops_in_free_cells_and_its_path_through_the_waypoints() {
    let s = Scenario::embedded("office").unwrap();
    let c = ScenarioConfig::from_toml_str(OFFICE_TOML).unwrap();
    assert_eq!(s.name, "office");
    assert_eq!(s.world.beacons.len(), 29);
    assert!(s.world.walls.is_empty());
    let grid = s.world.grid.as_deref().unwrap();
    let radius = c.path.robot_radius_m.unwrap();
    let clearance = Clearance::new(grid);
    let stops: Vec<Point2<f64>> = std::iter::once(c.path.start.unwrap())
        .chain(c.mission.waypoints.iter().copied())
        .chain(std::iter::once(c.path.goal.unwrap()))
        .map(|p| Point2::new(p[0], p[1]))
        .collect();
    assert_eq!(stops.len(), 4);
    for p in &stops {
        let (i, j) = grid.cell_of(*p);
        assert!(!grid.is_blocked(*p), "{p}");
        assert!(clearance.clearance_m(i, j) >= radius, "{p}");
    }
    // The rooms' beacons stand in free cells; the loop's are mounted on the walls, in a cell
    // at a wall's face (or a door's edge), so each has a free cell beside it.
    for (k, b) in s.world.beacons.iter().enumerate() {
        let (i, j) = grid.cell_of(*b);
        let free = |di: i64, dj: i64| grid.cell(i + di, j + dj) == Some(Cell::Free);
        if k >= 12 {
            assert!(free(0, 0), "{b}");
        } else {
            assert!(
                free(0, 0) || free(1, 0) || free(-1, 0) || free(0, 1) || free(0, -1),
                "{b}"
            );
        }
    }
    // The path starts and ends at the stops, and every waypoint is a vertex of it, so the
    // legs end there.
    let pts = s.path.points();
    assert_eq!(pts[0], stops[0]);
    assert_eq!(*pts.last().unwrap(), stops[3]);
    for w in &stops[1..3] {
        assert!(pts.contains(w), "{w} {pts:?}");
    }
    let legs = s.legs();
    assert_eq!(legs.len(), 3);
    for (leg, stop) in legs.iter().zip(&stops[1..]) {
        let end = s.path.point_at(leg.end_s_m);
        assert!((end - stop).norm() < 1e-9, "{end} {stop}");
    }
    // Round the loop: east along its south side, west along its north side, back along the
    // south side; about 52 m, and the path never turns back on itself (no turn over 135°).
    assert!((45.0..60.0).contains(&s.d0_m()), "{}", s.d0_m());
    for w in pts.windows(3) {
        let (a, b) = (w[1] - w[0], w[2] - w[1]);
        let cos = a.dot(&b) / (a.norm() * b.norm());
        assert!(cos > (135f64).to_radians().cos(), "{w:?}");
    }
    assert!(
        pts.iter().any(|p| (14.1..15.9).contains(&p.y)),
        "the north corridor: {pts:?}"
    );
    // No beacon stands on the path: a robot driving over one would measure a range of 0.
    let nearest = s
        .world
        .beacons
        .iter()
        .map(|b| {
            pts.windows(2)
                .map(|w| {
                    let (a, d) = (w[0], w[1] - w[0]);
                    let t = ((b - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
                    (b - (a + d * t)).norm()
                })
                .fold(f64::INFINITY, f64::min)
        })
        .fold(f64::INFINITY, f64::min);
    assert!(nearest > 0.2, "{nearest}");
    // Each vertex of the path lies in a cell with the robot's clearance.
    for p in pts {
        let (i, j) = grid.cell_of(*p);
        assert!(clearance.clearance_m(i, j) >= radius, "{p}");
    }
}

#[test]
fn a_map_from_bytes_is_the_map_from_its_files_and_errors_name_it() {
    let dir = tempfile::tempdir().unwrap();
    // A small map made here: 12 × 6 cells of 0.25 m, a wall column at i = 5 and one unknown
    // cell, written as an ASCII PGM (P2).
    let (w, h) = (12, 6);
    let mut px = vec![254u8; w * h];
    for row in 0..h - 1 {
        px[row * w + 5] = 0;
    }
    px[w + 9] = 205;
    let mut pgm = format!("P2\n{w} {h}\n255\n");
    for row in px.chunks(w) {
        let line: Vec<String> = row.iter().map(u8::to_string).collect();
        pgm.push_str(&line.join(" "));
        pgm.push('\n');
    }
    let yaml = "image: small.pgm\nresolution: 0.25\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n\
                occupied_thresh: 0.65\nfree_thresh: 0.196\n";
    std::fs::write(dir.path().join("small.pgm"), &pgm).unwrap();
    std::fs::write(dir.path().join("small.yaml"), yaml).unwrap();
    let from_files = OccupancyGrid::load(&dir.path().join("small.yaml")).unwrap();
    let from_bytes = OccupancyGrid::from_bytes(yaml, pgm.as_bytes(), "small").unwrap();
    assert_eq!(from_bytes.cells(), from_files.cells());
    assert_eq!(from_bytes.frame(), from_files.frame());
    assert_eq!((from_bytes.width(), from_bytes.height()), (12, 6));
    assert_eq!(from_bytes.source(), None);
    // Row 0 of the image is the top: the unknown pixel (column 9, row 1) is cell (9, 4).
    assert_eq!(from_bytes.cell(9, 4), Some(Cell::Unknown));
    assert_eq!(from_bytes.cell(5, 5), Some(Cell::Occupied));
    assert_eq!(from_bytes.cell(5, 0), Some(Cell::Free));
    // The same checks as a file: a bad field names the map and the field; bad image bytes
    // name the map and the image.
    let bad = yaml.replace("resolution: 0.25", "resolution: -1");
    let e = OccupancyGrid::from_bytes(&bad, pgm.as_bytes(), "small").unwrap_err();
    assert!(
        matches!(&e, MapError::InvalidField { path, field: "resolution", .. } if path == "small"),
        "{e}"
    );
    let e = OccupancyGrid::from_bytes(yaml, b"P5\n12 6\n255\nshort", "small").unwrap_err();
    assert!(matches!(e, MapError::Image { .. }), "{e}");
    assert!(e.to_string().contains("small: small.pgm"), "{e}");
}

#[test]
fn an_unknown_embedded_map_is_an_error_naming_world_map() {
    let text = OFFICE_TOML.replace("\"embedded:office\"", "\"embedded:atlantis\"");
    let e = Scenario::from_toml_str(&text).unwrap_err().to_string();
    assert!(
        e.contains("world.map") && e.contains("atlantis") && e.contains("office"),
        "{e}"
    );
    assert_eq!(EMBEDDED_MAPS.len(), 1);
}

#[test]
fn the_exported_files_give_the_embedded_scenario() {
    let files = export_files("office").unwrap();
    let names: Vec<String> = files.iter().map(|(p, _)| p.display().to_string()).collect();
    assert_eq!(names, ["office.toml", "office.yaml", "office.pgm"]);
    let dir = tempfile::tempdir().unwrap();
    for (file, bytes) in &files {
        std::fs::write(dir.path().join(file), bytes).unwrap();
    }
    let text = std::str::from_utf8(&files[0].1).unwrap();
    assert!(text.contains("map = \"office.yaml\"") && !text.contains("\"embedded:"));
    let from_files = Scenario::from_file(&dir.path().join("office.toml")).unwrap();
    let embedded = Scenario::embedded("office").unwrap();
    // Equal but for where the grid came from.
    assert_eq!(
        serde_json::to_value(&from_files).unwrap(),
        serde_json::to_value(&embedded).unwrap()
    );
    let (a, b) = (
        from_files.world.grid.as_deref().unwrap(),
        embedded.world.grid.as_deref().unwrap(),
    );
    assert_eq!(a.cells(), b.cells());
    assert_eq!(a.frame(), b.frame());
    assert_eq!(a.source(), Some(dir.path().join("office.yaml").as_path()));
    // A scenario without an embedded map exports its TOML alone, unchanged.
    let corridor = export_files("corridor").unwrap();
    assert_eq!(corridor.len(), 1);
    assert_eq!(corridor[0].1, tomslam::scenario::CORRIDOR_TOML.as_bytes());
    assert!(export_files("atlantis").is_err());
}
