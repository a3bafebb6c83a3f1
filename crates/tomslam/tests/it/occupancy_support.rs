//! Helpers shared by the occupancy-grid tests (`occupancy_map.rs`, `occupancy_sight.rs`,
//! `occupancy_oracle.rs`, `occupancy_route.rs`, `occupancy_scenario.rs`): the map pixel values
//! and a map written as files, grids from text and at random, and the check of a route against
//! the reference A*.

use crate::astar_reference::pathfinding_route;
use std::path::{Path, PathBuf};
use tomslam::world::route::{OctileCost, route_cells};
use tomslam::world::{Cell, MapFrame, OccupancyGrid};

pub const FREE: u8 = 254;
pub const OCC: u8 = 0;
pub const UNKNOWN: u8 = 205;

/// Writes a binary PGM of `rows` (top row first) and its YAML beside it; returns the YAML.
pub fn write_map(dir: &Path, name: &str, rows: &[Vec<u8>], yaml_fields: &str) -> PathBuf {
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

pub fn frame(resolution_m: f64, x: f64, y: f64) -> MapFrame {
    MapFrame {
        resolution_m,
        origin_x_m: x,
        origin_y_m: y,
        yaw_rad: 0.0,
    }
}

/// A grid from rows written top first, `#` occupied, `?` unknown, anything else free.
pub fn grid(rows: &[&str], f: MapFrame) -> OccupancyGrid {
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

pub fn random_grid(w: usize, h: usize, seeds: &[u8], f: MapFrame) -> OccupancyGrid {
    let cells = (0..w * h)
        .map(|k| match seeds[k % seeds.len()] % 10 {
            0..=1 => Cell::Occupied,
            2 => Cell::Unknown,
            _ => Cell::Free,
        })
        .collect();
    OccupancyGrid::new(w, h, f, cells).unwrap()
}

/// Checks that `route_cells` finds a route exactly when the `pathfinding` crate's A* does,
/// of the same exact cost, that the route runs from `start` to `goal` by legal moves (to an
/// 8-neighbour, every cell passable, a diagonal only between two passable side cells), and
/// that its steps add up to the cost it returns.
pub fn agrees_with_the_reference(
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
