//! The clearance and A* on random maps against brute force and Dijkstra, A* against an
//! independent A* on random maps and maps of rooms, and the smoothed path's clearance.

use crate::occupancy_support::{agrees_with_the_reference, frame, random_grid};
use proptest::prelude::*;
use std::collections::BinaryHeap;
use tomslam::world::route::{Clearance, route_cells};
use tomslam::world::{Cell, OccupancyGrid, plan_path};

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
