//! Generates the map of the embedded `office` scenario: an office floor 30 m × 20 m at 0.1 m
//! per cell, as a ROS `map_server` map (`office.yaml` and the binary PGM `office.pgm`), and
//! prints the scenario's beacons, placed by the rule below, as a TOML array.
//!
//! `cargo run -p tomslam --example office_map -- DIR` writes the two files into `DIR`
//! (the committed copies are `crates/tomslam/scenarios/maps/`; `tests/it/office.rs` checks
//! that they are this program's output, byte for byte, and that `office.toml` lists these
//! beacons).
//!
//! **The floor** (metres, origin at the lower-left corner, walls 0.2 m thick centred on the
//! lines named here, the outer wall inside the border):
//! - a corridor loop 2 m wide, the ring between the rectangles `[4, 26] × [4, 16]` and
//!   `[6, 24] × [6, 14]`;
//! - five offices south of it (`y ∈ [0, 4]`, split at `x = 6, 12, 18, 24`) and five north
//!   (`y ∈ [16, 20]`), each with a 1 m door onto the corridor at `x = 5, 9, 15, 21, 25`;
//! - two rooms in each wing (`x ∈ [0, 4]` and `[26, 30]`, split at `y = 10`), doors at
//!   `y = 7` and `y = 13`;
//! - three meeting rooms in the core (split at `x = 12, 18`), each with a door onto the
//!   south corridor and one onto the north corridor, at `x = 9, 15, 21`.
//!
//! Free cells are 254, walls 0; there are no unknown cells inside the image.
//!
//! **The beacons**: along the corridor loop's centre line (the rectangle `[5, 25] × [5, 15]`,
//! 60 m round, counter-clockwise from its south-west corner), one every 3 m from 1.5 m on,
//! alternately on the outer and the inner wall, mounted on the wall: in the wall's cell at
//! its face, 0.05 m behind it (the corridor scenario's rule of beacons on alternate sides;
//! on the wall rather than 0.3 m inside it, because the planned path keeps only the robot's
//! radius from the walls and would drive over a beacon standing in the corridor). A beacon
//! in a wall's face cell is seen from the corridor, as line of sight does not count the cell
//! of a ray's end, and not through the wall. A place within 1 m of a door is left out: the
//! robot passes doors close to their frames, and a range below the filter's minimum stops a
//! mission. And one in every room, 0.5 m from the faces of the two walls of its north-east
//! corner, out of the way of any path.

use std::fmt::Write as _;

/// Cells across (0.1 m each): 30 m.
pub const WIDTH: usize = 300;
/// Cells up: 20 m.
pub const HEIGHT: usize = 200;
/// Side of a cell (m).
pub const RESOLUTION_M: f64 = 0.1;
/// Pixel value of a free cell.
const FREE: u8 = 254;
/// Pixel value of a wall cell.
const WALL: u8 = 0;

/// A rectangle of cells `[x0, x1) × [y0, y1)`, in cells (decimetres) from the lower-left
/// corner.
type Cells = (usize, usize, usize, usize);

/// A wall of thickness 0.2 m along `y = y` (dm) from `x0` to `x1` (dm).
fn horizontal(y: usize, x0: usize, x1: usize) -> Cells {
    (x0, x1, y - 1, y + 1)
}

/// A wall of thickness 0.2 m along `x = x` (dm) from `y0` to `y1` (dm).
fn vertical(x: usize, y0: usize, y1: usize) -> Cells {
    (x - 1, x + 1, y0, y1)
}

/// The walls, in cells.
fn walls() -> Vec<Cells> {
    let mut w = vec![
        // The outer wall, inside the border.
        (0, WIDTH, 0, 2),
        (0, WIDTH, HEIGHT - 2, HEIGHT),
        (0, 2, 0, HEIGHT),
        (WIDTH - 2, WIDTH, 0, HEIGHT),
        // The corridor loop's outer side: the offices' walls and the wings'.
        horizontal(40, 0, WIDTH),
        horizontal(160, 0, WIDTH),
        vertical(40, 40, 160),
        vertical(260, 40, 160),
        // The wings' rooms.
        horizontal(100, 0, 40),
        horizontal(100, 260, WIDTH),
        // The core: its outline and the meeting rooms' walls.
        horizontal(60, 59, 241),
        horizontal(140, 59, 241),
        vertical(60, 59, 141),
        vertical(240, 59, 141),
        vertical(120, 60, 140),
        vertical(180, 60, 140),
    ];
    for x in [60, 120, 180, 240] {
        w.push(vertical(x, 0, 40));
        w.push(vertical(x, 160, HEIGHT));
    }
    w
}

/// The doors, 1 m wide, cut through the walls after they are drawn.
fn doors() -> Vec<Cells> {
    let mut d = Vec::new();
    for x in [50, 90, 150, 210, 250] {
        d.push((x - 5, x + 5, 39, 41));
        d.push((x - 5, x + 5, 159, 161));
    }
    for y in [70, 130] {
        d.push((39, 41, y - 5, y + 5));
        d.push((259, 261, y - 5, y + 5));
    }
    for x in [90, 150, 210] {
        d.push((x - 5, x + 5, 59, 61));
        d.push((x - 5, x + 5, 139, 141));
    }
    d
}

/// The grid's pixels, row-major from the bottom row.
fn pixels() -> Vec<u8> {
    let mut px = vec![FREE; WIDTH * HEIGHT];
    let mut fill = |(x0, x1, y0, y1): Cells, value: u8| {
        for y in y0..y1 {
            px[y * WIDTH + x0..y * WIDTH + x1].fill(value);
        }
    };
    walls().into_iter().for_each(|c| fill(c, WALL));
    doors().into_iter().for_each(|c| fill(c, FREE));
    px
}

/// The map image: a binary PGM (`P5`), row 0 the top of the map.
pub fn office_pgm() -> Vec<u8> {
    let px = pixels();
    let mut out = format!("P5\n{WIDTH} {HEIGHT}\n255\n").into_bytes();
    for row in px.chunks_exact(WIDTH).rev() {
        out.extend_from_slice(row);
    }
    out
}

/// The map's YAML file.
pub fn office_yaml() -> String {
    format!(
        "# The office floor of the embedded `office` scenario, 30 m x 20 m at {RESOLUTION_M} m per cell.\n\
         # Generated by `cargo run -p tomslam --example office_map -- DIR`.\n\
         image: office.pgm\n\
         resolution: {RESOLUTION_M}\n\
         origin: [0.0, 0.0, 0.0]\n\
         negate: 0\n\
         occupied_thresh: 0.65\n\
         free_thresh: 0.196\n\
         mode: trinary\n"
    )
}

/// The rooms, as their walls' centre lines `[x0, x1] × [y0, y1]` (dm).
fn rooms() -> Vec<Cells> {
    let mut r = Vec::new();
    for (x0, x1) in [(0, 60), (60, 120), (120, 180), (180, 240), (240, 300)] {
        r.push((x0, x1, 0, 40));
        r.push((x0, x1, 160, 200));
    }
    for (y0, y1) in [(40, 100), (100, 160)] {
        r.push((0, 40, y0, y1));
        r.push((260, 300, y0, y1));
    }
    for (x0, x1) in [(60, 120), (120, 180), (180, 240)] {
        r.push((x0, x1, 60, 140));
    }
    r
}

/// The distance (m) from `p` to the cells `c`.
fn distance_m(p: [f64; 2], (x0, x1, y0, y1): Cells) -> f64 {
    let gap = |v: f64, lo: usize, hi: usize| {
        let (lo, hi) = (lo as f64 / 10.0, hi as f64 / 10.0);
        (lo - v).max(v - hi).max(0.0)
    };
    gap(p[0], x0, x1).hypot(gap(p[1], y0, y1))
}

/// The beacons `[x, y]` (m), by the rule of the module docs: the corridor loop's first, then
/// the rooms'.
pub fn office_beacons() -> Vec<[f64; 2]> {
    let mut b = Vec::new();
    // The loop's centre line, counter-clockwise from (5, 5): (start, direction, length) of
    // each side, and the unit normal pointing to the outer wall.
    type Side = ([f64; 2], [f64; 2], f64, [f64; 2]);
    let sides: [Side; 4] = [
        ([5.0, 5.0], [1.0, 0.0], 20.0, [0.0, -1.0]),
        ([25.0, 5.0], [0.0, 1.0], 10.0, [1.0, 0.0]),
        ([25.0, 15.0], [-1.0, 0.0], 20.0, [0.0, 1.0]),
        ([5.0, 15.0], [0.0, -1.0], 10.0, [-1.0, 0.0]),
    ];
    // The wall faces are 0.9 m from the centre line; a beacon 0.05 m behind one is 0.95 m off it.
    let offset_m = 0.95;
    for k in 0..20 {
        let mut s = 1.5 + 3.0 * f64::from(k);
        for (start, dir, len, outward) in sides {
            if s < len {
                let side = if k % 2 == 0 { 1.0 } else { -1.0 };
                let p = [
                    start[0] + dir[0] * s + outward[0] * offset_m * side,
                    start[1] + dir[1] * s + outward[1] * offset_m * side,
                ];
                if doors().into_iter().all(|d| distance_m(p, d) >= 1.0) {
                    b.push(p);
                }
                break;
            }
            s -= len;
        }
    }
    // A room's north-east corner: its walls' faces are 0.1 m inside the centre lines, except
    // the outer wall's, 0.2 m inside the border.
    for (_, x1, _, y1) in rooms() {
        let face = |c: usize, border: usize| {
            if c == border {
                c as f64 / 10.0 - 0.2
            } else {
                c as f64 / 10.0 - 0.1
            }
        };
        b.push([face(x1, WIDTH) - 0.5, face(y1, HEIGHT) - 0.5]);
    }
    // Printed with two decimals, as the TOML lists them.
    b.iter()
        .map(|p| p.map(|v| (v * 100.0).round() / 100.0))
        .collect()
}

/// The beacons as the TOML array `office.toml` lists.
pub fn office_beacons_toml() -> String {
    let mut out = String::from("beacons = [\n");
    for row in office_beacons().chunks(5) {
        out.push(' ');
        for p in row {
            let _ = write!(out, " [{:.2}, {:.2}],", p[0], p[1]);
        }
        out.push('\n');
    }
    out.push(']');
    out
}

#[allow(dead_code)] // the tests include this file for its generator alone
fn main() {
    let Some(dir) = std::env::args().nth(1) else {
        eprintln!("usage: office_map DIR");
        std::process::exit(2);
    };
    let dir = std::path::Path::new(&dir);
    std::fs::create_dir_all(dir).expect("create the folder");
    std::fs::write(dir.join("office.pgm"), office_pgm()).expect("write office.pgm");
    std::fs::write(dir.join("office.yaml"), office_yaml()).expect("write office.yaml");
    println!("{}", office_beacons_toml());
}
