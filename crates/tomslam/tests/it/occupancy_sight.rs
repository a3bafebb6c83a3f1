//! Line of sight through an occupancy grid: a wall of cells blocks it, and the cell traversal
//! and its verdict agree with a brute-force check on random grids and segments.

use crate::occupancy_support::{frame, grid, random_grid};
use nalgebra::Point2;
use proptest::prelude::*;
use tomslam::world::{Cell, MapFrame};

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
