//! Occupancy-grid maps: reading the ROS `map_server` format, the cell conventions, line of
//! sight through the grid against a brute-force check, the clearance and A* against brute
//! force and Dijkstra, the smoothed path's clearance, and a scenario with a map end to end.

use crate::astar_reference::pathfinding_route;
use nalgebra::Point2;
use proptest::prelude::*;
use std::collections::BinaryHeap;
use std::path::{Path, PathBuf};
use tomslam::control::Script;
use tomslam::mission::{RunOptions, run_mission};
use tomslam::scenario::Scenario;
use tomslam::world::route::{Clearance, OctileCost, route_cells};
use tomslam::world::{Cell, MapError, MapFrame, OccupancyGrid, PathError, plan_path};

const FREE: u8 = 254;
const OCC: u8 = 0;
const UNKNOWN: u8 = 205;

/// Writes a binary PGM of `rows` (top row first) and its YAML beside it; returns the YAML.
fn write_map(dir: &Path, name: &str, rows: &[Vec<u8>], yaml_fields: &str) -> PathBuf {
    let (w, h) = (rows[0].len(), rows.len());
    let mut pgm = format!("P5\n{w} {h}\n255\n").into_bytes();
    for r in rows {
        pgm.extend_from_slice(r);
    }
    std::fs::write(dir.join(format!("{name}.pgm")), pgm).unwrap();
    let yaml = dir.join(format!("{name}.yaml"));
    std::fs::write(&yaml, format!("image: {name}.pgm\n{yaml_fields}")).unwrap();
    yaml
}

const STANDARD: &str = "resolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

#[test]
fn a_pgm_map_follows_the_ros_conventions() {
    let dir = tempfile::tempdir().unwrap();
    // 4 × 3 pixels; the black pixel is in the TOP row, column 1; an unknown one bottom right.
    let rows = vec![
        vec![FREE, OCC, FREE, FREE],
        vec![FREE, FREE, FREE, FREE],
        vec![FREE, FREE, FREE, UNKNOWN],
    ];
    let g = OccupancyGrid::load(&write_map(dir.path(), "m", &rows, STANDARD)).unwrap();
    assert_eq!((g.width(), g.height()), (4, 3));
    assert_eq!(g.resolution_m(), 0.5);
    // Row 0 of the image is the top: cell (1, 2).
    assert_eq!(g.cell(1, 2), Some(Cell::Occupied));
    assert_eq!(g.cell(1, 0), Some(Cell::Free));
    assert_eq!(g.cell(3, 0), Some(Cell::Unknown));
    assert_eq!(g.cell(4, 0), None);
    assert_eq!(g.cell(-1, 0), None);
    let occupied = g.cells().iter().filter(|c| **c == Cell::Occupied).count();
    assert_eq!(occupied, 1);
    // The origin is the lower-left corner: cell (1, 2) covers x in [-0.5, 0), y in [3, 3.5).
    assert!(g.is_blocked(Point2::new(-0.25, 3.25)));
    assert!(g.is_blocked(Point2::new(-0.49, 3.01)));
    assert!(!g.is_blocked(Point2::new(-0.51, 3.25)));
    assert!(!g.is_blocked(Point2::new(-0.25, 2.99)));
    assert_eq!(g.cell_center(1, 2), Point2::new(-0.25, 3.25));
    assert_eq!(g.cell_of(Point2::new(-1.0, 2.0)), (0, 0));
    // Unknown blocks; outside blocks.
    assert!(g.is_blocked(Point2::new(0.75, 2.25)));
    assert!(g.is_blocked(Point2::new(-1.01, 2.25)));
    assert!(g.is_blocked(Point2::new(1.01, 2.25)));
    // Negated: white is occupied, black free.
    let negated = STANDARD.replace("negate: 0", "negate: 1");
    let n = OccupancyGrid::load(&write_map(dir.path(), "n", &rows, &negated)).unwrap();
    assert_eq!(n.cell(1, 2), Some(Cell::Free));
    assert_eq!(n.cell(0, 0), Some(Cell::Occupied));
    // p = 205/255 = 0.80 with negate: occupied.
    assert_eq!(n.cell(3, 0), Some(Cell::Occupied));
}

#[test]
fn ascii_pgm_and_png_read_as_the_binary_pgm() {
    let dir = tempfile::tempdir().unwrap();
    let rows = vec![vec![OCC, FREE, UNKNOWN], vec![FREE, FREE, OCC]];
    let binary = OccupancyGrid::load(&write_map(dir.path(), "b", &rows, STANDARD)).unwrap();
    let mut p2 = String::from("P2\n# a comment\n3 2\n255\n");
    for r in &rows {
        let line: Vec<String> = r.iter().map(u8::to_string).collect();
        p2.push_str(&line.join(" "));
        p2.push('\n');
    }
    std::fs::write(dir.path().join("a.pgm"), p2).unwrap();
    let yaml = dir.path().join("a.yaml");
    std::fs::write(&yaml, format!("image: a.pgm\n{STANDARD}")).unwrap();
    let ascii = OccupancyGrid::load(&yaml).unwrap();
    assert_eq!(ascii.cells(), binary.cells());
    let flat: Vec<u8> = rows.concat();
    let png = image::GrayImage::from_raw(3, 2, flat).unwrap();
    png.save(dir.path().join("p.png")).unwrap();
    let yaml = dir.path().join("p.yaml");
    std::fs::write(&yaml, format!("image: p.png\n{STANDARD}")).unwrap();
    let from_png = OccupancyGrid::load(&yaml).unwrap();
    assert_eq!(from_png.cells(), binary.cells());
    assert_eq!(binary.cell(0, 1), Some(Cell::Occupied));
    assert_eq!(binary.cell(2, 0), Some(Cell::Occupied));
    assert_eq!(binary.cell(2, 1), Some(Cell::Unknown));
}

/// The error of loading a map whose YAML, after its `image` line, is `yaml`, as text.
fn load_error(yaml: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let rows = vec![vec![FREE, FREE], vec![FREE, OCC]];
    let yaml = write_map(dir.path(), "bad", &rows, yaml);
    let err = OccupancyGrid::load(&yaml).unwrap_err().to_string();
    assert!(err.contains("bad."), "the error names the file: {err}");
    err
}

#[test]
fn bad_yaml_fields_are_errors_that_name_the_file_and_the_field() {
    let cases: Vec<(&str, String)> = vec![
        (
            "resolution",
            STANDARD.replace("resolution: 0.5", "resolution: 0"),
        ),
        (
            "resolution",
            STANDARD.replace("resolution: 0.5", "resolution: -0.1"),
        ),
        (
            "resolution",
            STANDARD.replace("resolution: 0.5", "resolution: .nan"),
        ),
        (
            "resolution",
            STANDARD.replace("resolution: 0.5", "resolution: fine"),
        ),
        ("resolution", STANDARD.replace("resolution: 0.5\n", "")),
        (
            "occupied_thresh",
            STANDARD.replace("occupied_thresh: 0.65", "occupied_thresh: 1.5"),
        ),
        (
            "free_thresh",
            STANDARD.replace("free_thresh: 0.196", "free_thresh: -0.1"),
        ),
        (
            "free_thresh",
            STANDARD.replace("free_thresh: 0.196", "free_thresh: 0.7"),
        ),
        (
            "free_thresh",
            STANDARD.replace("free_thresh: 0.196", "free_thresh: 0.65"),
        ),
        ("origin", STANDARD.replace("[-1.0, 2.0, 0.0]", "[1.0, 2.0]")),
        (
            "origin",
            STANDARD.replace("[-1.0, 2.0, 0.0]", "[1.0, .inf, 0.0]"),
        ),
        ("negate", STANDARD.replace("negate: 0", "negate: 2")),
        ("mode", format!("{STANDARD}mode: scale\n")),
        ("colour", format!("{STANDARD}colour: red\n")),
    ];
    for (field, edit) in cases {
        let err = load_error(&edit);
        assert!(err.contains(field), "{field}: {err}");
    }
    let dir = tempfile::tempdir().unwrap();
    let seq = dir.path().join("seq.yaml");
    std::fs::write(&seq, "- image\n- 0.5\n").unwrap();
    let err = OccupancyGrid::load(&seq).unwrap_err().to_string();
    assert!(err.contains("mapping") && err.contains("seq.yaml"), "{err}");
    let err = load_error("resolution: [unclosed");
    assert!(err.contains("YAML"), "{err}");
}

#[test]
fn missing_unreadable_and_wrong_images_are_errors_naming_the_image() {
    let dir = tempfile::tempdir().unwrap();
    let yaml = dir.path().join("m.yaml");
    std::fs::write(&yaml, format!("image: nowhere.pgm\n{STANDARD}")).unwrap();
    let err = OccupancyGrid::load(&yaml).unwrap_err();
    assert!(matches!(err, MapError::Io(_)), "{err}");
    assert!(err.to_string().contains("nowhere.pgm"), "{err}");
    // Text is no image.
    std::fs::write(dir.path().join("text.pgm"), "hello, map").unwrap();
    std::fs::write(&yaml, format!("image: text.pgm\n{STANDARD}")).unwrap();
    let err = OccupancyGrid::load(&yaml).unwrap_err();
    assert!(matches!(err, MapError::Image { .. }), "{err}");
    assert!(err.to_string().contains("text.pgm"), "{err}");
    // A PGM header promising more pixels than there are.
    std::fs::write(dir.path().join("short.pgm"), b"P5\n10 10\n255\n\x00\x00").unwrap();
    std::fs::write(&yaml, format!("image: short.pgm\n{STANDARD}")).unwrap();
    let err = OccupancyGrid::load(&yaml).unwrap_err();
    assert!(err.to_string().contains("short.pgm"), "{err}");
    // A JPEG-like header is the wrong format.
    std::fs::write(dir.path().join("j.pgm"), b"\xff\xd8\xff\xe0rest").unwrap();
    std::fs::write(&yaml, format!("image: j.pgm\n{STANDARD}")).unwrap();
    let err = OccupancyGrid::load(&yaml).unwrap_err();
    assert!(err.to_string().contains("j.pgm"), "{err}");
    // The YAML itself missing.
    let err = OccupancyGrid::load(&dir.path().join("none.yaml")).unwrap_err();
    assert!(err.to_string().contains("none.yaml"), "{err}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Random bytes as the image (some behind a valid PGM header) and random YAML values give
    /// a map or an error, never a panic.
    #[test]
    fn random_images_and_yaml_values_never_panic(
        bytes in proptest::collection::vec(any::<u8>(), 0..300),
        header in 0usize..4,
        w in 0u32..20,
        h in 0u32..20,
        resolution in prop_oneof![Just("0.1".to_owned()), Just("-1".to_owned()), Just(".nan".to_owned()), Just("x".to_owned()), any::<f64>().prop_map(|x| x.to_string())],
        occ in any::<f64>(),
        free in any::<f64>(),
        negate in prop_oneof![Just("0"), Just("1"), Just("true"), Just("7"), Just("[]")],
        origin in prop_oneof![Just("[0, 0, 0]".to_owned()), Just("[]".to_owned()), Just("{a: 1}".to_owned()), (any::<f64>(), any::<f64>(), any::<f64>()).prop_map(|(a, b, c)| format!("[{a}, {b}, {c}]"))],
    ) {
        let dir = tempfile::tempdir().unwrap();
        let mut image = match header {
            0 => Vec::new(),
            1 => format!("P5\n{w} {h}\n255\n").into_bytes(),
            2 => format!("P2\n{w} {h}\n255\n").into_bytes(),
            _ => b"\x89PNG\r\n\x1a\n".to_vec(),
        };
        image.extend_from_slice(&bytes);
        std::fs::write(dir.path().join("r.pgm"), &image).unwrap();
        let yaml = format!(
            "image: r.pgm\nresolution: {resolution}\norigin: {origin}\nnegate: {negate}\noccupied_thresh: {occ}\nfree_thresh: {free}\n"
        );
        let path = dir.path().join("r.yaml");
        std::fs::write(&path, yaml).unwrap();
        if let Ok(g) = OccupancyGrid::load(&path) {
            prop_assert_eq!(g.cells().len(), g.width() * g.height());
            prop_assert!(g.resolution_m() > 0.0);
        }
    }
}

fn frame(resolution_m: f64, x: f64, y: f64) -> MapFrame {
    MapFrame {
        resolution_m,
        origin_x_m: x,
        origin_y_m: y,
        yaw_rad: 0.0,
    }
}

/// A grid from rows written top first, `#` occupied, `?` unknown, anything else free.
fn grid(rows: &[&str], f: MapFrame) -> OccupancyGrid {
    let h = rows.len();
    let w = rows[0].len();
    let mut cells = Vec::new();
    for r in rows.iter().rev() {
        for c in r.chars() {
            cells.push(match c {
                '#' => Cell::Occupied,
                '?' => Cell::Unknown,
                _ => Cell::Free,
            });
        }
    }
    OccupancyGrid::new(w, h, f, cells).unwrap()
}

#[test]
fn a_wall_of_cells_blocks_the_line_of_sight_and_free_space_does_not() {
    let g = grid(
        &[
            "..........",
            ".....#....",
            ".....#....",
            ".....#....",
            "..........",
        ],
        frame(1.0, 0.0, 0.0),
    );
    let p = |x, y| Point2::new(x, y);
    // Across the wall.
    assert!(!g.line_of_sight(p(1.5, 2.5), p(8.5, 2.5)));
    assert!(!g.line_of_sight(p(8.5, 1.2), p(1.5, 3.7)));
    // Below and above it.
    assert!(g.line_of_sight(p(1.5, 0.5), p(8.5, 0.5)));
    assert!(g.line_of_sight(p(1.5, 4.5), p(8.5, 4.2)));
    // Along it, on one side.
    assert!(g.line_of_sight(p(4.5, 0.5), p(4.5, 4.5)));
    // A target inside the wall cell itself is visible (its own cell does not count), one
    // behind it is not.
    assert!(g.line_of_sight(p(1.5, 2.5), p(5.5, 2.5)));
    assert!(!g.line_of_sight(p(1.5, 2.5), p(6.5, 2.5)));
    // Leaving the grid blocks.
    assert!(!g.line_of_sight(p(1.5, 2.5), p(1.5, 12.0)));
    assert!(!g.line_of_sight(p(f64::NAN, 2.5), p(1.5, 1.0)));
    // The world adds the grid to its walls.
    let mut world = tomslam::world::World::corridor();
    world.walls.clear();
    world.grid = Some(std::sync::Arc::new(g));
    assert!(!world.visible(p(1.5, 2.5), p(8.5, 2.5)));
    assert!(world.visible(p(1.5, 0.5), p(8.5, 0.5)));
}

/// Whether the segment `a`–`b` (grid units) meets the box of cell `(i, j)` inflated by
/// `margin` on every side, and for how long (in the segment's parameter).
fn overlap(a: (f64, f64), b: (f64, f64), i: i64, j: i64, margin: f64) -> f64 {
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (p, d, lo, hi) in [
        (a.0, b.0 - a.0, i as f64 - margin, i as f64 + 1.0 + margin),
        (a.1, b.1 - a.1, j as f64 - margin, j as f64 + 1.0 + margin),
    ] {
        if d == 0.0 {
            if p < lo || p > hi {
                return -1.0;
            }
        } else {
            let (ta, tb) = ((lo - p) / d, (hi - p) / d);
            t0 = t0.max(ta.min(tb));
            t1 = t1.min(ta.max(tb));
        }
    }
    t1 - t0
}

fn random_grid(w: usize, h: usize, seeds: &[u8], f: MapFrame) -> OccupancyGrid {
    let cells = (0..w * h)
        .map(|k| match seeds[k % seeds.len()] % 10 {
            0..=1 => Cell::Occupied,
            2 => Cell::Unknown,
            _ => Cell::Free,
        })
        .collect();
    OccupancyGrid::new(w, h, f, cells).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The traversal visits exactly the cells the segment passes through: every cell a dense
    /// sampling finds and every cell the segment crosses over a positive length, and no cell
    /// it misses; the line of sight is blocked exactly when one of them (not an end cell)
    /// blocks.
    #[test]
    fn line_of_sight_agrees_with_brute_force(
        seeds in proptest::collection::vec(any::<u8>(), 97),
        res in 0.05f64..2.0,
        ox in -5.0f64..5.0,
        oy in -5.0f64..5.0,
        yaw in prop_oneof![Just(0.0), -3.0f64..3.0],
        ends in (-0.2f64..1.2, -0.2f64..1.2, -0.2f64..1.2, -0.2f64..1.2),
    ) {
        let (w, h) = (13usize, 9usize);
        let f = MapFrame { resolution_m: res, origin_x_m: ox, origin_y_m: oy, yaw_rad: yaw };
        let g = random_grid(w, h, &seeds, f);
        let at = |u: f64, v: f64| g.to_world(u * w as f64, v * h as f64);
        let (a, b) = (at(ends.0, ends.1), at(ends.2, ends.3));
        let (ga, gb) = (g.to_grid(a), g.to_grid(b));
        let cells: Vec<(i64, i64)> = g.traverse(a, b).collect();
        prop_assert_eq!(cells[0], g.cell_of(a));
        prop_assert_eq!(*cells.last().unwrap(), g.cell_of(b));
        // Neighbours, each cell once.
        for pair in cells.windows(2) {
            let d = (pair[1].0 - pair[0].0).abs() + (pair[1].1 - pair[0].1).abs();
            prop_assert_eq!(d, 1);
        }
        let mut sorted = cells.clone();
        sorted.sort_unstable();
        sorted.dedup();
        prop_assert_eq!(sorted.len(), cells.len());
        // Every visited cell meets the segment.
        for &(i, j) in &cells {
            prop_assert!(overlap(ga, gb, i, j, 1e-9) >= 0.0, "cell ({}, {}) missed", i, j);
        }
        // Every cell met over a positive length is visited.
        let (lo_i, hi_i) = (ga.0.min(gb.0).floor() as i64 - 1, ga.0.max(gb.0).floor() as i64 + 1);
        let (lo_j, hi_j) = (ga.1.min(gb.1).floor() as i64 - 1, ga.1.max(gb.1).floor() as i64 + 1);
        for i in lo_i..=hi_i {
            for j in lo_j..=hi_j {
                if overlap(ga, gb, i, j, -1e-7) > 1e-9 {
                    prop_assert!(cells.contains(&(i, j)), "cell ({}, {}) not visited", i, j);
                }
            }
        }
        // Dense samples fall in visited cells.
        let n = 4000;
        for k in 0..=n {
            let t = k as f64 / n as f64;
            let p = a + (b - a) * t;
            let c = g.cell_of(p);
            // A sample on a cell boundary may round into either cell.
            let (u, v) = g.to_grid(p);
            let near_edge = (u - u.round()).abs() < 1e-9 || (v - v.round()).abs() < 1e-9;
            prop_assert!(near_edge || cells.contains(&c), "sample {} in cell {:?}", k, c);
        }
        // The verdict against the sampled cells: a blocking cell (not an end cell) that a
        // sample falls in strictly inside hides the segment.
        let ends_cells = [g.cell_of(a), g.cell_of(b)];
        let blocks = |c: (i64, i64)| g.cell(c.0, c.1).is_none_or(Cell::blocks);
        let sampled_block = (1..n).any(|k| {
            let p = a + (b - a) * (k as f64 / n as f64);
            let c = g.cell_of(p);
            !ends_cells.contains(&c) && blocks(c)
        });
        let visible = g.line_of_sight(a, b);
        if sampled_block {
            prop_assert!(!visible);
        }
        let crossed_block = cells.iter().any(|&c| !ends_cells.contains(&c) && blocks(c));
        prop_assert_eq!(visible, !crossed_block);
    }
}

/// Squared distance (cells) from each cell's centre to the nearest obstacle centre, the
/// cells outside the grid being obstacles: brute force.
fn brute_clearance(g: &OccupancyGrid) -> Vec<u64> {
    let (w, h) = (g.width() as i64, g.height() as i64);
    let mut obstacles = Vec::new();
    for j in -1..=h {
        for i in -1..=w {
            if g.cell(i, j).is_none_or(Cell::blocks) {
                obstacles.push((i, j));
            }
        }
    }
    let mut out = Vec::new();
    for j in 0..h {
        for i in 0..w {
            let d = obstacles
                .iter()
                .map(|&(a, b)| ((a - i) * (a - i) + (b - j) * (b - j)) as u64)
                .min()
                .unwrap();
            out.push(d);
        }
    }
    out
}

/// Shortest 8-connected route cost (cells) by Dijkstra over the brute-force passable cells,
/// with the same no-corner-cutting rule.
fn dijkstra(
    passable: &[bool],
    w: usize,
    start: (usize, usize),
    goal: (usize, usize),
) -> Option<f64> {
    #[derive(PartialEq)]
    struct Item(f64, usize);
    impl Eq for Item {}
    impl PartialOrd for Item {
        fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
            Some(self.cmp(o))
        }
    }
    impl Ord for Item {
        fn cmp(&self, o: &Self) -> std::cmp::Ordering {
            o.0.total_cmp(&self.0)
        }
    }
    let h = passable.len() / w;
    let ok = |i: i64, j: i64| {
        i >= 0
            && j >= 0
            && (i as usize) < w
            && (j as usize) < h
            && passable[j as usize * w + i as usize]
    };
    let mut dist = vec![f64::INFINITY; passable.len()];
    let s = start.1 * w + start.0;
    if !passable[s] {
        return None;
    }
    dist[s] = 0.0;
    let mut heap = BinaryHeap::from([Item(0.0, s)]);
    while let Some(Item(d, k)) = heap.pop() {
        if d > dist[k] {
            continue;
        }
        let (i, j) = ((k % w) as i64, (k / w) as i64);
        for di in -1i64..=1 {
            for dj in -1i64..=1 {
                if (di, dj) == (0, 0) || !ok(i + di, j + dj) {
                    continue;
                }
                if di != 0 && dj != 0 && !(ok(i + di, j) && ok(i, j + dj)) {
                    continue;
                }
                let c = if di != 0 && dj != 0 {
                    std::f64::consts::SQRT_2
                } else {
                    1.0
                };
                let n = (j + dj) as usize * w + (i + di) as usize;
                if d + c < dist[n] {
                    dist[n] = d + c;
                    heap.push(Item(d + c, n));
                }
            }
        }
    }
    let g = dist[goal.1 * w + goal.0];
    g.is_finite().then_some(g)
}

/// A wall of a map of rooms: vertical or not, its line, where it begins and ends along the
/// line, where its door is and how wide.
type Wall = (bool, u16, u16, u16, u16, usize);

/// The passable cells of a `w` × `h` map cut by `walls`, each with its door left open.
fn rooms(w: usize, h: usize, walls: &[Wall]) -> Vec<bool> {
    let mut passable = vec![true; w * h];
    for &(vertical, line, from, to, door, door_width) in walls {
        let (across, along) = if vertical { (w, h) } else { (h, w) };
        let line = line as usize % across;
        let (a, b) = (from as usize % along, to as usize % along);
        let door = door as usize % along;
        for k in a.min(b)..=a.max(b) {
            if (door..door + door_width).contains(&k) {
                continue;
            }
            let (i, j) = if vertical { (line, k) } else { (k, line) };
            passable[j * w + i] = false;
        }
    }
    passable
}

/// Checks that `route_cells` finds a route exactly when the `pathfinding` crate's A* does,
/// of the same exact cost, that the route runs from `start` to `goal` by legal moves (to an
/// 8-neighbour, every cell passable, a diagonal only between two passable side cells), and
/// that its steps add up to the cost it returns.
fn agrees_with_the_reference(
    passable: &[bool],
    w: usize,
    start: (usize, usize),
    goal: (usize, usize),
) -> Result<(), String> {
    let found = route_cells(passable, w, start, goal);
    let reference = pathfinding_route(passable, w, start, goal);
    let (cells, cost) = match (found, reference) {
        (None, None) => return Ok(()),
        (Some((cells, cost)), Some((_, best))) if cost == best => (cells, cost),
        (f, r) => {
            return Err(format!(
                "{start:?} to {goal:?}: route_cells {:?}, reference {:?}",
                f.map(|x| x.1),
                r.map(|x| x.1)
            ));
        }
    };
    if cells.first() != Some(&start) || cells.last() != Some(&goal) {
        return Err(format!(
            "{start:?} to {goal:?}: the route {cells:?} misses an end"
        ));
    }
    let free = |(i, j): (usize, usize)| passable[j * w + i];
    let mut sum = OctileCost::default();
    if !free(start) {
        return Err(format!("{start:?} is not passable"));
    }
    for pair in cells.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let (di, dj) = (b.0 as i64 - a.0 as i64, b.1 as i64 - a.1 as i64);
        let diagonal = di != 0 && dj != 0;
        let legal = di.abs() <= 1
            && dj.abs() <= 1
            && (di, dj) != (0, 0)
            && free(b)
            && (!diagonal || (free((b.0, a.1)) && free((a.0, b.1))));
        if !legal {
            return Err(format!(
                "{start:?} to {goal:?}: illegal step {a:?} to {b:?} in {cells:?}"
            ));
        }
        sum = sum
            + OctileCost {
                straight: i64::from(!diagonal),
                diagonal: i64::from(diagonal),
            };
    }
    if sum != cost {
        return Err(format!(
            "{start:?} to {goal:?}: steps add up to {sum:?}, not {cost:?}"
        ));
    }
    Ok(())
}

/// The passable cells of rows written top first (`#` blocked) and the map's width.
fn cells_of(rows: &[&str]) -> (Vec<bool>, usize) {
    let passable = rows
        .iter()
        .rev()
        .flat_map(|r| r.chars().map(|c| c != '#'))
        .collect();
    (passable, rows[0].len())
}

/// Small maps that make the search turn: a one-cell corridor, narrow doors, corners to go
/// round, a diagonal squeeze between two blocked cells (no corner cutting), closed rooms,
/// maps one cell wide or high. Every pair of cells (passable or not, so start = goal,
/// blocked ends and unreachable goals too) agrees with the reference A*.
#[test]
fn astar_agrees_with_an_independent_astar_between_all_cells_of_small_maps() {
    let maps: [&[&str]; 10] = [
        &["..#.....", "#.#.###.", "#...#..#", "####..#.", "....#..."],
        &[
            ".....#.....",
            ".....#.....",
            "...........",
            ".....#.....",
            "######.####",
            "...........",
        ],
        &[".#..", "#...", "..#.", "...#"],
        &[
            "..........",
            "..######..",
            "..#....#..",
            "..#.##.#..",
            "..#.#..#..",
            "....######",
        ],
        &["...#...", "...#...", "###.###", "...#...", "...#..."],
        &["...#...", ".#.#.#.", ".#...#.", ".#####.", "......."],
        &["....#....", "....#...."],
        &["..#..", ".....", "#...#", "....."],
        &["."],
        &[".#."],
    ];
    let mut routes = 0;
    for rows in maps {
        let (passable, w) = cells_of(rows);
        let h = passable.len() / w;
        for s in 0..w * h {
            for g in 0..w * h {
                let (start, goal) = ((s % w, s / w), (g % w, g / w));
                if let Err(e) = agrees_with_the_reference(&passable, w, start, goal) {
                    panic!("{rows:?}: {e}");
                }
                routes += usize::from(route_cells(&passable, w, start, goal).is_some());
            }
        }
    }
    // Maps one cell wide or high, a long corridor and a blocked one.
    for (w, h, blocked) in [
        (1, 30, None),
        (30, 1, None),
        (1, 20, Some(7)),
        (25, 1, Some(12)),
    ] {
        let mut passable = vec![true; w * h];
        if let Some(k) = blocked {
            passable[k] = false;
        }
        for s in 0..w * h {
            for g in 0..w * h {
                let (start, goal) = ((s % w, s / w), (g % w, g / w));
                if let Err(e) = agrees_with_the_reference(&passable, w, start, goal) {
                    panic!("{w} × {h}: {e}");
                }
            }
        }
    }
    assert!(routes > 1000, "only {routes} routes found");
}

#[test]
fn astar_route_ends_and_cost_on_fixed_cases() {
    // Start = goal: the one cell, cost 0.
    let (passable, w) = cells_of(&["...", "...", "..."]);
    assert_eq!(
        route_cells(&passable, w, (1, 1), (1, 1)),
        Some((vec![(1, 1)], OctileCost::default()))
    );
    // No corner cutting: the two cells touch only diagonally.
    let (passable, w) = cells_of(&["#.", ".#"]);
    assert_eq!(route_cells(&passable, w, (0, 0), (1, 1)), None);
    // A goal in a closed room, a blocked start, ends outside the map.
    let (passable, w) = cells_of(&[".....", "..###", "..#.#", "..###"]);
    assert_eq!(route_cells(&passable, w, (0, 0), (3, 1)), None);
    assert_eq!(route_cells(&passable, w, (2, 0), (0, 0)), None);
    assert_eq!(route_cells(&passable, w, (0, 0), (5, 0)), None);
    assert_eq!(route_cells(&passable, w, (0, 4), (0, 0)), None);
    // The one-cell corridor: every cell of it, in order.
    let (passable, w) = cells_of(&["#...", "#.#.", "..#."]);
    let (cells, cost) = route_cells(&passable, w, (0, 0), (3, 0)).unwrap();
    assert_eq!(
        cells,
        [
            (0, 0),
            (1, 0),
            (1, 1),
            (1, 2),
            (2, 2),
            (3, 2),
            (3, 1),
            (3, 0)
        ]
    );
    assert_eq!(
        cost,
        OctileCost {
            straight: 7,
            diagonal: 0
        }
    );
    // Through a door one cell wide, entered and left straight (no corner cutting), and round
    // the corner of the block above it: 4 + 1 + 1 straight, 2 diagonals, 1 straight.
    let (passable, w) = cells_of(&[
        ".......", ".......", "...#...", ".......", "###.###", ".......",
    ]);
    let (_, cost) = route_cells(&passable, w, (0, 0), (6, 5)).unwrap();
    assert_eq!(
        cost,
        OctileCost {
            straight: 7,
            diagonal: 2
        }
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// The distance transform equals brute force exactly; A* finds a valid route of the
    /// optimal cost (Dijkstra's) or none when Dijkstra finds none.
    #[test]
    fn clearance_and_astar_agree_with_brute_force(
        seeds in proptest::collection::vec(any::<u8>(), 1..60),
        w in 2usize..16,
        h in 2usize..14,
        radius_cells in prop_oneof![Just(0.0), Just(1.0), 0.0f64..2.5],
        s in (any::<u16>(), any::<u16>(), any::<u16>(), any::<u16>()),
    ) {
        let g = random_grid(w, h, &seeds, frame(0.25, 1.0, -2.0));
        let clearance = Clearance::new(&g);
        let brute = brute_clearance(&g);
        for j in 0..h {
            for i in 0..w {
                prop_assert_eq!(clearance.squared_cells(i as i64, j as i64), Some(brute[j * w + i]));
            }
        }
        let radius_m = radius_cells * 0.25;
        let passable: Vec<bool> = brute.iter().map(|&d2| 0.25 * (d2 as f64).sqrt() >= radius_m).collect();
        prop_assert_eq!(&clearance.passable_cells(radius_m), &passable);
        let start = (s.0 as usize % w, s.1 as usize % h);
        let goal = (s.2 as usize % w, s.3 as usize % h);
        let oracle = dijkstra(&passable, w, start, goal);
        let found = route_cells(&passable, w, start, goal);
        match (oracle, found) {
            (None, None) => {}
            (Some(best), Some((cells, cost))) => {
                prop_assert!((cost.cells() - best).abs() < 1e-9, "A* {} vs Dijkstra {}", cost.cells(), best);
                prop_assert_eq!(cells[0], start);
                prop_assert_eq!(*cells.last().unwrap(), goal);
                let mut sum = 0.0;
                for pair in cells.windows(2) {
                    let (a, b) = (pair[0], pair[1]);
                    let (di, dj) = (b.0 as i64 - a.0 as i64, b.1 as i64 - a.1 as i64);
                    prop_assert!(di.abs() <= 1 && dj.abs() <= 1 && (di, dj) != (0, 0));
                    prop_assert!(passable[b.1 * w + b.0]);
                    if di != 0 && dj != 0 {
                        prop_assert!(passable[a.1 * w + b.0] && passable[b.1 * w + a.0]);
                        sum += std::f64::consts::SQRT_2;
                    } else {
                        sum += 1.0;
                    }
                }
                prop_assert!((sum - best).abs() < 1e-9);
            }
            (o, f) => prop_assert!(false, "Dijkstra {:?}, A* {:?}", o, f.map(|x| x.1)),
        }
    }

    /// The search of `route_cells` agrees with the `pathfinding` crate's A* (a route or
    /// none, and the same exact cost) and returns a legal route of that cost, on random maps
    /// with few obstacles, where many routes tie.
    #[test]
    fn astar_agrees_with_an_independent_astar_on_the_cost(
        seeds in proptest::collection::vec(any::<u8>(), 5..80),
        w in 1usize..40,
        h in 1usize..30,
        sparsity in 3u8..20,
        s in (any::<u16>(), any::<u16>(), any::<u16>(), any::<u16>()),
    ) {
        let passable: Vec<bool> = (0..w * h).map(|k| seeds[k % seeds.len()] % sparsity != 0).collect();
        let start = (s.0 as usize % w, s.1 as usize % h);
        let goal = (s.2 as usize % w, s.3 as usize % h);
        if let Err(e) = agrees_with_the_reference(&passable, w, start, goal) {
            prop_assert!(false, "{}", e);
        }
    }

    /// The same on maps of rooms: walls one cell thick with doors one or two cells wide,
    /// where the search turns at corners and squeezes through doors (its forced neighbours).
    #[test]
    fn astar_agrees_with_an_independent_astar_through_doors(
        walls in proptest::collection::vec((any::<bool>(), any::<u16>(), any::<u16>(), any::<u16>(), any::<u16>(), 1usize..3), 0..12),
        w in 1usize..48,
        h in 1usize..36,
        s in (any::<u16>(), any::<u16>(), any::<u16>(), any::<u16>()),
    ) {
        let passable = rooms(w, h, &walls);
        let start = (s.0 as usize % w, s.1 as usize % h);
        let goal = (s.2 as usize % w, s.3 as usize % h);
        if let Err(e) = agrees_with_the_reference(&passable, w, start, goal) {
            prop_assert!(false, "{}", e);
        }
    }

    /// The smoothed path starts and ends where asked, is no longer than the route through
    /// the cell centres, and keeps the clearance: every dense sample is at least
    /// `radius − resolution/√2` from every obstacle cell's centre.
    #[test]
    fn the_smoothed_path_keeps_the_clearance(
        seeds in proptest::collection::vec(any::<u8>(), 5..80),
        radius_cells in 0.5f64..2.0,
        s in (0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0),
    ) {
        let (w, h, res) = (24usize, 18usize, 0.2);
        // Sparser obstacles than random_grid, so that most pairs connect.
        let cells = (0..w * h)
            .map(|k| if seeds[k % seeds.len()] % 13 == 0 { Cell::Occupied } else { Cell::Free })
            .collect();
        let g = OccupancyGrid::new(w, h, frame(res, -1.0, 0.5), cells).unwrap();
        let radius = radius_cells * res;
        let at = |u: f64, v: f64| g.to_world(u * w as f64, v * h as f64);
        let (a, b) = (at(s.0, s.1), at(s.2, s.3));
        let Ok(path) = plan_path(&g, a, b, radius) else { return Ok(()); };
        let pts = path.points();
        prop_assert_eq!(pts[0], a);
        prop_assert_eq!(*pts.last().unwrap(), b);
        let mut obstacles = Vec::new();
        for j in -1..=h as i64 {
            for i in -1..=w as i64 {
                if g.cell(i, j).is_none_or(Cell::blocks) {
                    obstacles.push(g.cell_center(i, j));
                }
            }
        }
        let min_allowed = radius - res / std::f64::consts::SQRT_2 - 1e-9;
        for seg in pts.windows(2) {
            for k in 0..=200 {
                let p = seg[0] + (seg[1] - seg[0]) * (k as f64 / 200.0);
                let d = obstacles.iter().map(|o| (o - p).norm()).fold(f64::INFINITY, f64::min);
                prop_assert!(d >= min_allowed, "sample {:?} is {} m from an obstacle", p, d);
            }
        }
        // No longer than the raw route through the cell centres.
        let clearance = Clearance::new(&g);
        let passable = clearance.passable_cells(radius);
        let (ca, cb) = (g.cell_of(a), g.cell_of(b));
        let (route, cost) = route_cells(&passable, w, (ca.0 as usize, ca.1 as usize), (cb.0 as usize, cb.1 as usize)).unwrap();
        let first = g.cell_center(route[0].0 as i64, route[0].1 as i64);
        let last = g.cell_center(route.last().unwrap().0 as i64, route.last().unwrap().1 as i64);
        let raw = (first - a).norm() + cost.cells() * res + (b - last).norm();
        prop_assert!(path.length() <= raw + 1e-9, "{} > {}", path.length(), raw);
    }
}

#[test]
fn plan_path_errors_say_what_is_wrong() {
    let g = grid(
        &[
            "############",
            "#....#.....#",
            "#....#..?..#",
            "#....#.....#",
            "############",
        ],
        frame(1.0, 0.0, 0.0),
    );
    let p = |x, y| Point2::new(x, y);
    let e = plan_path(&g, p(0.5, 0.5), p(2.5, 2.5), 0.5).unwrap_err();
    assert!(matches!(e, PathError::Blocked { end: "start", .. }), "{e}");
    assert!(e.to_string().contains("occupied"), "{e}");
    let e = plan_path(&g, p(2.5, 2.5), p(20.0, 2.5), 0.5).unwrap_err();
    assert!(e.to_string().contains("outside"), "{e}");
    let e = plan_path(&g, p(2.5, 2.5), p(8.5, 2.5), 0.5).unwrap_err();
    assert!(e.to_string().contains("unknown"), "{e}");
    // (1.5, 2.5) is one cell from the border: clearance 1 m < 1.5 m.
    let e = plan_path(&g, p(1.5, 2.5), p(2.5, 2.5), 1.5).unwrap_err();
    assert!(e.to_string().contains("closer than robot_radius_m"), "{e}");
    // The wall column 5 separates the rooms.
    let e = plan_path(&g, p(2.5, 2.5), p(10.5, 1.5), 0.5).unwrap_err();
    assert!(matches!(e, PathError::NoPath { .. }), "{e}");
    assert!(matches!(
        plan_path(&g, p(2.5, 2.5), p(2.5, 2.5), 0.5),
        Err(PathError::Polyline(_))
    ));
    assert!(matches!(
        plan_path(&g, p(2.5, 2.5), p(3.5, 2.5), -1.0),
        Err(PathError::Radius(_))
    ));
    assert!(matches!(
        plan_path(&g, p(f64::NAN, 2.5), p(3.5, 2.5), 0.5),
        Err(PathError::NonFinite { .. })
    ));
    let ok = plan_path(&g, p(1.5, 1.5), p(4.5, 3.5), 0.5).unwrap();
    assert_eq!(ok.points().len(), 2, "{:?}", ok.points());
}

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
