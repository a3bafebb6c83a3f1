//! A* routes on fixed small maps: between every pair of cells against an independent A*, the
//! route's ends and cost on fixed cases, and the errors of `plan_path`.

use crate::occupancy_support::{agrees_with_the_reference, frame, grid};
use nalgebra::Point2;
use tomslam::world::route::{OctileCost, route_cells};
use tomslam::world::{PathError, plan_path};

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
