//! Occupancy-grid maps: the clearance distance transform, the route search (A* over jump
//! points) and the whole `plan_path` (clearance, search, smoothing) on a 2000 × 2000
//! office-like map (100 m × 100 m at 5 cm), the `pathfinding` crate's plain A* on the same
//! cells for comparison, and line-of-sight tests through
//! it.

#[path = "../tests/it/astar_reference.rs"]
mod astar_reference;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Point2;
use std::hint::black_box;
use tomslam::world::route::{Clearance, route_cells};
use tomslam::world::{Cell, MapFrame, OccupancyGrid, plan_path};

const SIDE: usize = 2000;
const ROOM: usize = 200;
const WALL: usize = 3;
const DOOR: usize = 24;
const RADIUS_M: f64 = 0.25;

/// A deterministic pseudo-random sequence (a 64-bit LCG), so the map is the same every run.
struct Lcg(u64);

impl Lcg {
    fn below(&mut self, n: usize) -> usize {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 33) as usize) % n
    }
}

/// Offices of 10 m × 10 m behind 15 cm walls, each wall between two corners with one door
/// of 1.2 m at a random place, a 2 m unknown patch and a few desks (occupied blocks) in each
/// room, all inside a closed outer wall.
fn office() -> OccupancyGrid {
    let mut cells = vec![Cell::Free; SIDE * SIDE];
    let mut set = |i0: usize, j0: usize, i1: usize, j1: usize, c: Cell| {
        for j in j0..j1.min(SIDE) {
            for i in i0..i1.min(SIDE) {
                cells[j * SIDE + i] = c;
            }
        }
    };
    let mut rng = Lcg(7);
    let rooms = SIDE / ROOM;
    for r in 0..rooms {
        for q in 0..rooms {
            let (x0, y0) = (q * ROOM, r * ROOM);
            // Desks and an unknown patch.
            for _ in 0..3 {
                let (i, j) = (
                    x0 + 20 + rng.below(ROOM - 70),
                    y0 + 20 + rng.below(ROOM - 70),
                );
                set(i, j, i + 30, j + 16, Cell::Occupied);
            }
            let (i, j) = (
                x0 + 20 + rng.below(ROOM - 70),
                y0 + 20 + rng.below(ROOM - 70),
            );
            set(i, j, i + 40, j + 40, Cell::Unknown);
        }
    }
    let mut rng = Lcg(11);
    for k in 0..=rooms {
        let at = (k * ROOM).min(SIDE - WALL);
        // A vertical and a horizontal wall line, with one door per room side inside.
        set(at, 0, at + WALL, SIDE, Cell::Occupied);
        set(0, at, SIDE, at + WALL, Cell::Occupied);
        if k == 0 || k == rooms {
            continue;
        }
        for r in 0..rooms {
            let d = r * ROOM + 30 + rng.below(ROOM - 60 - DOOR);
            set(at, d, at + WALL, d + DOOR, Cell::Free);
            let d = r * ROOM + 30 + rng.below(ROOM - 60 - DOOR);
            set(d, at, d + DOOR, at + WALL, Cell::Free);
        }
    }
    let frame = MapFrame {
        resolution_m: 0.05,
        origin_x_m: 0.0,
        origin_y_m: 0.0,
        yaw_rad: 0.0,
    };
    OccupancyGrid::new(SIDE, SIDE, frame, cells).expect("a valid grid")
}

/// A free cell centre near `(x, y)` (m) with the clearance, searched outward.
fn free_near(g: &OccupancyGrid, c: &Clearance, x: f64, y: f64) -> Point2<f64> {
    let (i0, j0) = g.cell_of(Point2::new(x, y));
    for r in 0..200i64 {
        for di in -r..=r {
            for dj in -r..=r {
                if c.passable(i0 + di, j0 + dj, RADIUS_M) {
                    return g.cell_center(i0 + di, j0 + dj);
                }
            }
        }
    }
    Point2::new(x, y)
}

fn bench(c: &mut Criterion) {
    let g = office();
    let clearance = Clearance::new(&g);
    let start = free_near(&g, &clearance, 1.5, 1.5);
    let goal = free_near(&g, &clearance, 98.5, 98.5);
    let path = plan_path(&g, start, goal, RADIUS_M).expect("a path across the offices");
    eprintln!(
        "office map: path of {:.1} m with {} vertices from {start:?} to {goal:?}",
        path.length(),
        path.points().len()
    );
    let passable = clearance.passable_cells(RADIUS_M);
    let cell = |p: Point2<f64>| {
        let (i, j) = g.cell_of(p);
        (i as usize, j as usize)
    };
    let mut group = c.benchmark_group("map");
    group.sample_size(10);
    group.bench_function("clearance_2000x2000", |b| {
        b.iter(|| Clearance::new(black_box(&g)))
    });
    group.bench_function("astar_2000x2000", |b| {
        b.iter(|| route_cells(black_box(&passable), SIDE, cell(start), cell(goal)))
    });
    // The same search by the `pathfinding` crate (the tests' reference), for the ratio.
    group.bench_function("astar_2000x2000_pathfinding", |b| {
        b.iter(|| {
            astar_reference::pathfinding_route(black_box(&passable), SIDE, cell(start), cell(goal))
        })
    });
    group.bench_function("plan_path_2000x2000", |b| {
        b.iter(|| plan_path(black_box(&g), start, goal, RADIUS_M))
    });
    group.finish();
    // Rays of up to 20 m (400 cells) from random points: the sensor's range.
    let mut rng = Lcg(3);
    let rays: Vec<(Point2<f64>, Point2<f64>)> = (0..1000)
        .map(|_| {
            let p = Point2::new(
                rng.below(9000) as f64 / 100.0 + 5.0,
                rng.below(9000) as f64 / 100.0 + 5.0,
            );
            let a = rng.below(6283) as f64 / 1000.0;
            let len = rng.below(2000) as f64 / 100.0;
            (p, p + nalgebra::Vector2::new(a.cos(), a.sin()) * len)
        })
        .collect();
    let visible = rays.iter().filter(|(a, b)| g.line_of_sight(*a, *b)).count();
    eprintln!("line of sight: {visible} of {} rays clear", rays.len());
    let mut group = c.benchmark_group("map");
    group.bench_function("line_of_sight_1000_rays", |b| {
        b.iter(|| {
            rays.iter()
                .filter(|(a, b)| black_box(&g).line_of_sight(*a, *b))
                .count()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
