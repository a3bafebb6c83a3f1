//! A path on an occupancy grid that keeps a clearance: the distance transform, the search
//! (A* over jump points) and the shortcut smoothing behind a scenario's `[path] start`, `goal` and `robot_radius_m`.
//!
//! 1. **Clearance.** The obstacles are the occupied and unknown cells and every cell outside
//!    the grid. The clearance of a cell is the Euclidean distance from its centre to the
//!    nearest obstacle cell's centre, `resolution · √d²` with `d²` the exact squared distance
//!    in cells ([`Clearance`]): a column pass (distance to the nearest obstacle in the column)
//!    then a row pass taking the lower envelope of the parabolas `(q − v)² + g(v)²`
//!    (Felzenszwalb & Huttenlocher, "Distance transforms of sampled functions", 2012). A
//!    cell is passable when `resolution · √d² ≥ robot_radius_m`.
//! 2. **Search.** 8-connected over the passable cells, a diagonal step only between two
//!    passable side cells (no corner cutting), each step costing its length (1 or √2 cells).
//!    The search is A* with the octile heuristic `max(|Δi|, |Δj|) + (√2 − 1)·min(|Δi|, |Δj|)`,
//!    the cost of the shortest 8-connected route on an empty grid (admissible and consistent,
//!    so the route is a shortest one), over jump points: jump point search (Harabor &
//!    Grastien, "Online graph pruning for pathfinding on grid maps", AAAI 2011) in its
//!    variant without corner cutting. Of the shortest routes that tie, it follows only those
//!    that take each diagonal step as early as they can. So from a cell entered diagonally
//!    it goes on diagonally or along either straight component, and from a cell entered
//!    straight it goes on straight, turning only where a side cell is passable while the
//!    cell behind that one is blocked (a *forced neighbour*: no route as short reaches it
//!    without this cell), to that side and diagonally ahead towards it. A diagonal move has
//!    no forced neighbours here: both side cells it needs are passable, so every cell behind
//!    it is reached as cheaply without it. The search does not stop at the cells in
//!    between: a straight *jump* scans its row or column up to the goal, a cell with a forced
//!    neighbour or the last passable cell, and a diagonal jump steps on until the goal or a
//!    cell from which one of its two straight scans finds a jump point. Only jump points
//!    enter the open list; where routes to one tie but enter it from different directions,
//!    the directions of each are searched. The route is the straight and diagonal runs
//!    between the jump points, expanded cell by cell. Costs are kept exactly as `a + b·√2`
//!    with whole `a` and `b` ([`OctileCost`]), so ties and comparisons do not depend on
//!    rounding.
//! 3. **Smoothing.** The route runs from the start point through the centres of its cells to
//!    the goal point. From each kept vertex the path jumps to the farthest later vertex (by a
//!    doubling then bisecting search) such that every cell the straight segment passes
//!    through ([`crate::world::occupancy::Traversal`]) is passable. Every point of the
//!    smoothed path thus lies in a cell whose centre has clearance at least
//!    `robot_radius_m`, so it is at least `robot_radius_m − resolution/√2` from every
//!    obstacle cell's centre.

use super::occupancy::{Cell, OccupancyGrid};
use crate::geometry::{Polyline, PolylineError};
use nalgebra::Point2;
use std::cmp::Ordering;

mod jump;

/// Why no path can be planned.
#[derive(Debug, thiserror::Error)]
pub enum PathError {
    /// The robot radius is negative or not finite.
    #[error("robot_radius_m = {0}: must be a finite radius of at least 0 (m)")]
    Radius(f64),
    /// The start or the goal is not a finite point.
    #[error("the {end} ({x}, {y}) is not a finite point")]
    NonFinite {
        /// `"start"` or `"goal"`.
        end: &'static str,
        /// Its x (m).
        x: f64,
        /// Its y (m).
        y: f64,
    },
    /// The start or the goal lies in an obstacle, outside the map or within the clearance.
    #[error("the {end} ({x}, {y}) {why}")]
    Blocked {
        /// `"start"` or `"goal"`.
        end: &'static str,
        /// Its x (m).
        x: f64,
        /// Its y (m).
        y: f64,
        /// Where it lies.
        why: String,
    },
    /// The passable cells do not connect the start with the goal.
    #[error(
        "no free path from the start to the goal keeps robot_radius_m = {radius_m} m from the occupied and unknown cells"
    )]
    NoPath {
        /// The radius asked for (m).
        radius_m: f64,
    },
    /// The start and the goal make no path (the same point).
    #[error("{0}")]
    Polyline(#[from] PolylineError),
}

/// The exact squared distance (in cells) from every cell's centre to the nearest obstacle
/// cell's centre: occupied, unknown or outside the grid. See the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct Clearance {
    width: usize,
    height: usize,
    resolution_m: f64,
    squared_cells: Vec<u64>,
}

impl Clearance {
    /// The distance transform of `grid`.
    pub fn new(grid: &OccupancyGrid) -> Self {
        let (w, h) = (grid.width(), grid.height());
        let cells = grid.cells();
        // Column pass: distance to the nearest obstacle in the column, the rows −1 and `h`
        // outside the grid being obstacles; all columns at once, row by row, so that the
        // memory is read in order.
        let mut g = vec![0u64; w * h];
        let mut last = vec![-1i64; w];
        for j in 0..h {
            let row = &cells[j * w..(j + 1) * w];
            let out = &mut g[j * w..(j + 1) * w];
            for i in 0..w {
                if row[i] != Cell::Free {
                    last[i] = j as i64;
                }
                out[i] = (j as i64 - last[i]) as u64;
            }
        }
        let mut next = vec![h as i64; w];
        for j in (0..h).rev() {
            let row = &cells[j * w..(j + 1) * w];
            let out = &mut g[j * w..(j + 1) * w];
            for i in 0..w {
                if row[i] != Cell::Free {
                    next[i] = j as i64;
                }
                out[i] = out[i].min((next[i] - j as i64) as u64);
            }
        }
        // Row pass over the row extended by one obstacle column on each side (`f = 0` at
        // positions 0 and `w + 1`).
        let n = w + 2;
        let mut f = vec![0u64; n];
        let mut v = vec![0usize; n];
        let mut z = vec![0f64; n + 1];
        let mut squared_cells = vec![0u64; w * h];
        for j in 0..h {
            f[0] = 0;
            f[n - 1] = 0;
            for i in 0..w {
                let d = g[j * w + i];
                f[i + 1] = d * d;
            }
            lower_envelope(&f, &mut v, &mut z, &mut squared_cells[j * w..(j + 1) * w]);
        }
        Self {
            width: w,
            height: h,
            resolution_m: grid.resolution_m(),
            squared_cells,
        }
    }

    /// The squared distance in cells of cell `(i, j)` to the nearest obstacle, or `None`
    /// outside the grid (where it is 0).
    pub fn squared_cells(&self, i: i64, j: i64) -> Option<u64> {
        self.index(i, j).map(|k| self.squared_cells[k])
    }

    /// The clearance of cell `(i, j)` (m): `resolution · √d²`; 0 outside the grid.
    pub fn clearance_m(&self, i: i64, j: i64) -> f64 {
        self.squared_cells(i, j)
            .map_or(0.0, |d2| self.resolution_m * (d2 as f64).sqrt())
    }

    /// Whether a robot of radius `radius_m` may stand in cell `(i, j)`: inside the grid and
    /// `clearance_m(i, j) ≥ radius_m`.
    pub fn passable(&self, i: i64, j: i64, radius_m: f64) -> bool {
        self.index(i, j).is_some() && self.clearance_m(i, j) >= radius_m
    }

    /// The passable cells for `radius_m`, row-major from the bottom row.
    pub fn passable_cells(&self, radius_m: f64) -> Vec<bool> {
        self.squared_cells
            .iter()
            .map(|&d2| self.resolution_m * (d2 as f64).sqrt() >= radius_m)
            .collect()
    }

    fn index(&self, i: i64, j: i64) -> Option<usize> {
        let (i, j) = (usize::try_from(i).ok()?, usize::try_from(j).ok()?);
        (i < self.width && j < self.height).then(|| j * self.width + i)
    }
}

/// The one-dimensional squared distance transform of `f` (Felzenszwalb & Huttenlocher),
/// written for the positions `1..f.len() − 1` into `out`. `f` has a 0 at both ends, so
/// every value is finite and exact (whole numbers far below 2⁵³).
fn lower_envelope(f: &[u64], v: &mut [usize], z: &mut [f64], out: &mut [u64]) {
    let n = f.len();
    let sq = |q: usize| (q * q) as f64;
    let mut k = 0usize;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        let fq = f[q] as f64 + sq(q);
        loop {
            let p = v[k];
            let s = (fq - (f[p] as f64 + sq(p))) / (2.0 * (q - p) as f64);
            if s <= z[k] && k > 0 {
                k -= 1;
                continue;
            }
            k += 1;
            v[k] = q;
            z[k] = s;
            z[k + 1] = f64::INFINITY;
            break;
        }
    }
    k = 0;
    for q in 1..n - 1 {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        let d = q.abs_diff(p) as u64;
        out[q - 1] = d * d + f[p];
    }
}

/// A path cost `straight + diagonal·√2` (cells), compared exactly.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct OctileCost {
    /// Number of unit steps.
    pub straight: i64,
    /// Number of diagonal (√2) steps.
    pub diagonal: i64,
}

impl OctileCost {
    /// The cost in cells, `straight + √2·diagonal`.
    pub fn cells(&self) -> f64 {
        self.straight as f64 + std::f64::consts::SQRT_2 * self.diagonal as f64
    }

    /// The octile distance between two cells.
    pub fn octile(a: (i64, i64), b: (i64, i64)) -> Self {
        let dx = a.0.abs_diff(b.0) as i64;
        let dy = a.1.abs_diff(b.1) as i64;
        Self {
            straight: dx.max(dy) - dx.min(dy),
            diagonal: dx.min(dy),
        }
    }
}

impl std::ops::Add for OctileCost {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            straight: self.straight + o.straight,
            diagonal: self.diagonal + o.diagonal,
        }
    }
}

impl Ord for OctileCost {
    fn cmp(&self, o: &Self) -> Ordering {
        let d = i128::from(self.straight) - i128::from(o.straight);
        let e = i128::from(self.diagonal) - i128::from(o.diagonal);
        // Where the difference is far from 0 its floating-point sign is right (the rounding
        // error is below 1e-6 for costs below 2⁵⁰); near 0, decided exactly.
        let approx = d as f64 + std::f64::consts::SQRT_2 * e as f64;
        if approx > 1e-3 {
            return Ordering::Greater;
        }
        if approx < -1e-3 {
            return Ordering::Less;
        }
        // The sign of d + e·√2 with whole d, e: exact, since √2 is irrational.
        match (d.cmp(&0), e.cmp(&0)) {
            (Ordering::Equal, x) | (x, Ordering::Equal) => x,
            (Ordering::Greater, Ordering::Greater) => Ordering::Greater,
            (Ordering::Less, Ordering::Less) => Ordering::Less,
            // d > 0 > e: compare d² with 2e².
            (Ordering::Greater, Ordering::Less) => (d * d).cmp(&(2 * e * e)),
            // d < 0 < e.
            (Ordering::Less, Ordering::Greater) => (2 * e * e).cmp(&(d * d)),
        }
    }
}

impl PartialOrd for OctileCost {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// An entry of A*'s open list: a cell (a jump point), its cost from the start and that cost plus the
/// heuristic. `BinaryHeap` pops the smallest estimate first and, among equal estimates, the
/// largest cost so far (the cell nearest the goal by the heuristic); the cell itself is never
/// compared, so the order of pops depends only on the costs and the order of pushes.
#[derive(Clone, Copy, Debug)]
struct Open {
    estimate: OctileCost,
    cost: OctileCost,
    node: u32,
}

impl PartialEq for Open {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, o: &Self) -> Ordering {
        o.estimate
            .cmp(&self.estimate)
            .then_with(|| self.cost.cmp(&o.cost))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// A shortest 8-connected route of passable cells from `start` to `goal` (cells `(i, j)`,
/// both passable) and its exact cost, by A* over jump points with the octile heuristic (see
/// the module docs), or `None` if there is none. `passable` is
/// [`Clearance::passable_cells`] of a `width`-column grid. The route lists every cell, start
/// first and goal last, each step to an 8-neighbour and a diagonal one only between two
/// passable side cells; its steps add up to the cost.
///
/// The search keeps its state in arrays indexed by cell (the best cost found, the parent
/// jump point and the directions to search of each jump point reached), and its open list in
/// a binary heap with lazy deletion: a cell is pushed again when a cheaper way to it is
/// found, and a popped entry dearer than the cell's best cost is skipped. With a consistent
/// heuristic every jump point is expanded at most once per direction.
pub fn route_cells(
    passable: &[bool],
    width: usize,
    start: (usize, usize),
    goal: (usize, usize),
) -> Option<(Vec<(usize, usize)>, OctileCost)> {
    let height = passable.len().checked_div(width)?;
    if start.0 >= width || goal.0 >= width || start.1 >= height || goal.1 >= height {
        return None;
    }
    // Cells are numbered in a u32 (maps have at most MAX_MAP_CELLS cells).
    u32::try_from(passable.len()).ok()?;
    if !passable[start.1 * width + start.0] || !passable[goal.1 * width + goal.0] {
        return None;
    }
    jump::search(passable, width, height, start, goal)
}

/// Whether every cell the segment `a`–`b` passes through is passable.
fn clear(grid: &OccupancyGrid, passable: &[bool], a: Point2<f64>, b: Point2<f64>) -> bool {
    grid.traverse(a, b)
        .all(|(i, j)| grid.index(i, j).is_some_and(|k| passable[k]))
}

/// A path from `start` to `goal` (m, world frame) on `grid` that keeps `radius_m` of
/// clearance: the A* route over the passable cells, smoothed by line-of-sight shortcuts (see
/// the module docs for the method and what it guarantees). The polyline starts at `start`
/// and ends at `goal`; its length is the distance `d` of the mission.
///
/// # Errors
/// [`PathError::Radius`] for a negative or non-finite radius; [`PathError::NonFinite`] for a
/// start or goal that is not finite; [`PathError::Blocked`] for a start or goal outside the
/// map, in an occupied or unknown cell, or closer than `radius_m` to one;
/// [`PathError::NoPath`] when no route connects them; [`PathError::Polyline`] when the start
/// is the goal.
pub fn plan_path(
    grid: &OccupancyGrid,
    start: Point2<f64>,
    goal: Point2<f64>,
    radius_m: f64,
) -> Result<Polyline, PathError> {
    if !(radius_m.is_finite() && radius_m >= 0.0) {
        return Err(PathError::Radius(radius_m));
    }
    let clearance = Clearance::new(grid);
    let mut ends = [(0usize, 0usize); 2];
    for (k, (end, p)) in [("start", start), ("goal", goal)].into_iter().enumerate() {
        if !(p.x.is_finite() && p.y.is_finite()) {
            return Err(PathError::NonFinite {
                end,
                x: p.x,
                y: p.y,
            });
        }
        let (i, j) = grid.cell_of(p);
        let blocked = |why: String| PathError::Blocked {
            end,
            x: p.x,
            y: p.y,
            why,
        };
        let Some(cell) = grid.cell(i, j) else {
            return Err(blocked("lies outside the map".to_owned()));
        };
        if cell.blocks() {
            return Err(blocked(format!(
                "lies in {} cell ({i}, {j}) of the map",
                if cell == Cell::Occupied {
                    "an occupied"
                } else {
                    "an unknown"
                }
            )));
        }
        let c = clearance.clearance_m(i, j);
        if c < radius_m {
            return Err(blocked(format!(
                "lies in cell ({i}, {j}), {c} m from the nearest occupied or unknown cell: \
                 closer than robot_radius_m = {radius_m} m"
            )));
        }
        ends[k] = (i as usize, j as usize);
    }
    let passable = clearance.passable_cells(radius_m);
    let (cells, _) = route_cells(&passable, grid.width(), ends[0], ends[1])
        .ok_or(PathError::NoPath { radius_m })?;
    let mut points = Vec::with_capacity(cells.len() + 2);
    points.push(start);
    for &(i, j) in &cells {
        let c = grid.cell_center(i as i64, j as i64);
        if points.last() != Some(&c) {
            points.push(c);
        }
    }
    if points.last() != Some(&goal) {
        points.push(goal);
    }
    // Start and goal in one cell: the straight segment stays in it.
    if cells.len() == 1 {
        return Ok(Polyline::new(vec![start, goal])?);
    }
    Ok(Polyline::new(shortcut(grid, &passable, &points))?)
}

/// The vertices of `points` kept by the line-of-sight shortcuts. Consecutive points must be
/// clear of each other (so the search always moves on).
fn shortcut(grid: &OccupancyGrid, passable: &[bool], points: &[Point2<f64>]) -> Vec<Point2<f64>> {
    let n = points.len();
    let mut out = vec![points[0]];
    let mut anchor = 0;
    while anchor + 1 < n {
        let sees = |k: usize| clear(grid, passable, points[anchor], points[k]);
        // Doubling the offset: the last clear one and the first blocked one.
        let last = n - 1 - anchor;
        let mut good = 1;
        let mut bad = None;
        let mut step = 2;
        while step <= last {
            if sees(anchor + step) {
                good = step;
                step *= 2;
            } else {
                bad = Some(step);
                break;
            }
        }
        if bad.is_none() && good < last {
            if sees(n - 1) {
                good = last;
            } else {
                bad = Some(last);
            }
        }
        // Bisecting between them.
        if let Some(mut bad) = bad {
            while bad - good > 1 {
                let mid = good + (bad - good) / 2;
                if sees(anchor + mid) {
                    good = mid;
                } else {
                    bad = mid;
                }
            }
        }
        anchor += good;
        out.push(points[anchor]);
    }
    out
}
