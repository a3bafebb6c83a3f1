//! Jump point search over the passable cells, without corner cutting (see the module docs of
//! [`super`]).
//!
//! The passable cells are held twice as bits, by row and by column, each line framed by a
//! blocked bit at both ends and the lines by a blocked line on both sides, so that a straight
//! scan tests 64 cells per word and never leaves the arrays.

use super::{OctileCost, Open};

/// A direction of travel `(di, dj)`; bit `k` of a direction set is `DIRECTIONS[k]`: the four
/// straight directions, then the four diagonals.
const DIRECTIONS: [(i64, i64); 8] = [
    (-1, 0),
    (1, 0),
    (0, -1),
    (0, 1),
    (-1, -1),
    (1, -1),
    (-1, 1),
    (1, 1),
];

/// All eight directions: the successors of the start.
const ALL: u8 = 0xff;

/// The bit of direction `(di, dj)` in a direction set.
fn bit((di, dj): (i64, i64)) -> u8 {
    match (di, dj) {
        (-1, 0) => 1,
        (1, 0) => 1 << 1,
        (0, -1) => 1 << 2,
        (0, 1) => 1 << 3,
        (-1, -1) => 1 << 4,
        (1, -1) => 1 << 5,
        (-1, 1) => 1 << 6,
        _ => 1 << 7,
    }
}

/// Lines of bits, one bit per position (1: passable), each line `words` words long.
struct Lines {
    words: usize,
    bits: Vec<u64>,
}

/// Where a straight scan stopped: the position and whether that cell is passable (a jump
/// point) or blocked (the end of the line of passable cells).
type Stop = (usize, bool);

impl Lines {
    fn new(lines: usize, positions: usize) -> Self {
        let words = positions.div_ceil(64);
        Self {
            words,
            bits: vec![0; lines * words],
        }
    }

    fn line(&self, l: usize) -> &[u64] {
        &self.bits[l * self.words..(l + 1) * self.words]
    }

    fn get(&self, l: usize, p: usize) -> bool {
        self.bits[l * self.words + p / 64] >> (p % 64) & 1 == 1
    }

    fn set(&mut self, l: usize, p: usize) {
        self.bits[l * self.words + p / 64] |= 1 << (p % 64);
    }

    /// The first position `q > p` of line `l` that is blocked, or passable with a passable
    /// neighbour on an adjacent line whose cell at `q − 1` is blocked (a forced neighbour).
    /// Line `l` must have lines on both sides and a blocked position after `p`.
    fn forward(&self, l: usize, p: usize) -> Stop {
        let (below, at, above) = (self.line(l - 1), self.line(l), self.line(l + 1));
        let mut k = (p + 1) / 64;
        let mut mask = !0u64 << ((p + 1) % 64);
        loop {
            // Bit b of `behind(x)` is position 64k + b − 1 of line x.
            let behind = |x: &[u64]| x[k] << 1 | if k > 0 { x[k - 1] >> 63 } else { 0 };
            let stop = (!at[k] | (above[k] & !behind(above)) | (below[k] & !behind(below))) & mask;
            if stop != 0 {
                let q = 64 * k + stop.trailing_zeros() as usize;
                return (q, at[k] >> (q % 64) & 1 == 1);
            }
            k += 1;
            mask = !0;
        }
    }

    /// As [`Self::forward`], towards lower positions: the last `q < p` that is blocked or
    /// has a forced neighbour (a passable neighbour whose cell at `q + 1` is blocked).
    fn backward(&self, l: usize, p: usize) -> Stop {
        let (below, at, above) = (self.line(l - 1), self.line(l), self.line(l + 1));
        let mut k = (p - 1) / 64;
        let mut mask = !0u64 >> (63 - (p - 1) % 64);
        loop {
            // Bit b of `behind(x)` is position 64k + b + 1 of line x.
            let behind = |x: &[u64]| {
                x[k] >> 1
                    | if k + 1 < self.words {
                        x[k + 1] << 63
                    } else {
                        0
                    }
            };
            let stop = (!at[k] | (above[k] & !behind(above)) | (below[k] & !behind(below))) & mask;
            if stop != 0 {
                let q = 64 * k + 63 - stop.leading_zeros() as usize;
                return (q, at[k] >> (q % 64) & 1 == 1);
            }
            k -= 1;
            mask = !0;
        }
    }
}

/// The passable cells of a `width` × `height` grid by row and by column: cell `(i, j)` is
/// position `i + 1` of row line `j + 1` and position `j + 1` of column line `i + 1`.
struct Grid {
    width: usize,
    rows: Lines,
    columns: Lines,
    goal: (usize, usize),
}

impl Grid {
    fn new(passable: &[bool], width: usize, height: usize, goal: (usize, usize)) -> Self {
        let mut rows = Lines::new(height + 2, width + 2);
        let mut columns = Lines::new(width + 2, height + 2);
        for (j, row) in passable.chunks_exact(width).enumerate() {
            for (i, _) in row.iter().enumerate().filter(|(_, free)| **free) {
                rows.set(j + 1, i + 1);
                columns.set(i + 1, j + 1);
            }
        }
        Self {
            width,
            rows,
            columns,
            goal,
        }
    }

    /// Whether cell `(i, j)` is passable; `false` one cell outside the grid.
    fn free(&self, i: i64, j: i64) -> bool {
        self.rows.get((j + 1) as usize, (i + 1) as usize)
    }

    /// The first jump point from `(i, j)` straight in direction `d`: the goal, or a cell with
    /// a forced neighbour; `None` where the passable cells end first.
    fn straight(&self, (i, j): (usize, usize), d: (i64, i64)) -> Option<(usize, usize)> {
        let g = self.goal;
        match d {
            (1, 0) => {
                let (q, open) = self.rows.forward(j + 1, i + 1);
                if g.1 == j && g.0 > i && g.0 < q {
                    return Some(g);
                }
                open.then(|| (q - 1, j))
            }
            (-1, 0) => {
                let (q, open) = self.rows.backward(j + 1, i + 1);
                if g.1 == j && g.0 < i && g.0 + 1 >= q {
                    return Some(g);
                }
                open.then(|| (q - 1, j))
            }
            (0, 1) => {
                let (q, open) = self.columns.forward(i + 1, j + 1);
                if g.0 == i && g.1 > j && g.1 < q {
                    return Some(g);
                }
                open.then(|| (i, q - 1))
            }
            _ => {
                let (q, open) = self.columns.backward(i + 1, j + 1);
                if g.0 == i && g.1 < j && g.1 + 1 >= q {
                    return Some(g);
                }
                open.then(|| (i, q - 1))
            }
        }
    }

    /// The first jump point from `(i, j)` diagonally in direction `(di, dj)`: the goal, or a
    /// cell from which a straight scan along `(di, 0)` or `(0, dj)` finds a jump point;
    /// `None` where no legal diagonal step is left.
    fn diagonal(&self, (i, j): (usize, usize), (di, dj): (i64, i64)) -> Option<(usize, usize)> {
        let (mut a, mut b) = (i as i64, j as i64);
        loop {
            if !(self.free(a + di, b) && self.free(a, b + dj) && self.free(a + di, b + dj)) {
                return None;
            }
            (a, b) = (a + di, b + dj);
            let at = (a as usize, b as usize);
            if at == self.goal
                || self.straight(at, (di, 0)).is_some()
                || self.straight(at, (0, dj)).is_some()
            {
                return Some(at);
            }
        }
    }

    /// The directions to search from cell `(i, j)` entered moving in direction `d`: onward,
    /// and after a straight move each side whose cell is passable while the one behind it is
    /// blocked (a forced neighbour), straight and diagonally ahead; after a diagonal move
    /// its two straight components too.
    fn successors(&self, (i, j): (usize, usize), (di, dj): (i64, i64)) -> u8 {
        let (a, b) = (i as i64, j as i64);
        let mut out = bit((di, dj));
        if di != 0 && dj != 0 {
            return out | bit((di, 0)) | bit((0, dj));
        }
        for s in [-1, 1] {
            // The side (s across the move) and the cell behind it.
            let (side, back) = if di != 0 {
                ((0, s), (a - di, b + s))
            } else {
                ((s, 0), (a + s, b - dj))
            };
            if self.free(a + side.0, b + side.1) && !self.free(back.0, back.1) {
                out |= bit(side) | bit((di + side.0, dj + side.1));
            }
        }
        out
    }

    /// The first jump point from `at` in direction `d`.
    fn jump(&self, at: (usize, usize), d: (i64, i64)) -> Option<(usize, usize)> {
        if d.0 != 0 && d.1 != 0 {
            self.diagonal(at, d)
        } else {
            self.straight(at, d)
        }
    }

    fn node(&self, (i, j): (usize, usize)) -> usize {
        j * self.width + i
    }

    fn cell(&self, n: usize) -> (usize, usize) {
        (n % self.width, n / self.width)
    }
}

/// The search state of every cell, in arrays indexed by cell (allocated zeroed, so only the
/// pages of the jump points reached are ever written).
struct State {
    /// The cell's predecessor jump point plus 1; 0 for a cell not reached.
    parent: Vec<u32>,
    straight: Vec<i64>,
    diagonal: Vec<i64>,
    /// The directions to search from the cell (low byte) and those searched (high byte).
    directions: Vec<u16>,
}

impl State {
    fn new(cells: usize) -> Self {
        Self {
            parent: vec![0; cells],
            straight: vec![0; cells],
            diagonal: vec![0; cells],
            directions: vec![0; cells],
        }
    }

    fn best(&self, n: usize) -> OctileCost {
        OctileCost {
            straight: self.straight[n],
            diagonal: self.diagonal[n],
        }
    }

    /// Records that `n` is reached from `from` at `cost` with `directions` to search, and
    /// says whether `n` must be (again) on the open list: a cheaper cost, or the same cost
    /// with directions not yet asked for (routes that tie may prune differently).
    fn reach(&mut self, n: usize, from: usize, cost: OctileCost, directions: u8) -> bool {
        let seen = self.parent[n] != 0;
        let best = self.best(n);
        if seen && cost > best {
            return false;
        }
        if !seen || cost < best {
            self.parent[n] = from as u32 + 1;
            self.straight[n] = cost.straight;
            self.diagonal[n] = cost.diagonal;
            self.directions[n] = u16::from(directions);
            return true;
        }
        let asked = self.directions[n] as u8;
        if directions & !asked == 0 {
            return false;
        }
        self.directions[n] |= u16::from(directions);
        true
    }

    /// The directions of `n` not yet searched, now marked searched.
    fn take(&mut self, n: usize) -> u8 {
        let d = self.directions[n];
        let todo = d as u8 & !((d >> 8) as u8);
        self.directions[n] = d | u16::from(todo) << 8;
        todo
    }
}

/// The cells of the route through the jump points `points` (goal first), start first.
fn expand(points: &[(usize, usize)]) -> Vec<(usize, usize)> {
    let mut cells = Vec::new();
    for pair in points.windows(2).rev() {
        let ((i1, j1), (i0, j0)) = (pair[0], pair[1]);
        let (di, dj) = (
            (i1 as i64 - i0 as i64).signum(),
            (j1 as i64 - j0 as i64).signum(),
        );
        let steps = i1.abs_diff(i0).max(j1.abs_diff(j0)) as i64;
        for k in 0..steps {
            cells.push(((i0 as i64 + k * di) as usize, (j0 as i64 + k * dj) as usize));
        }
    }
    cells.extend(points.first());
    cells
}

/// A shortest route from `start` to `goal` (both passable cells of the `width` × `height`
/// grid, fewer than `u32::MAX` cells) and its cost, by jump point search; `None` if none.
pub(super) fn search(
    passable: &[bool],
    width: usize,
    height: usize,
    start: (usize, usize),
    goal: (usize, usize),
) -> Option<(Vec<(usize, usize)>, OctileCost)> {
    let grid = Grid::new(passable, width, height, goal);
    let mut state = State::new(passable.len());
    let heuristic = |(i, j): (usize, usize)| {
        OctileCost::octile((i as i64, j as i64), (goal.0 as i64, goal.1 as i64))
    };
    let (start_node, goal_node) = (grid.node(start), grid.node(goal));
    state.reach(start_node, start_node, OctileCost::default(), ALL);
    let mut open = std::collections::BinaryHeap::from([Open {
        estimate: heuristic(start),
        cost: OctileCost::default(),
        node: start_node as u32,
    }]);
    while let Some(Open { cost, node, .. }) = open.pop() {
        let n = node as usize;
        if n == goal_node {
            let mut points = vec![goal];
            let mut at = n;
            while at != start_node {
                at = state.parent[at] as usize - 1;
                points.push(grid.cell(at));
            }
            return Some((expand(&points), cost));
        }
        if cost > state.best(n) {
            continue;
        }
        let here = grid.cell(n);
        let todo = state.take(n);
        for (k, &d) in DIRECTIONS.iter().enumerate() {
            if todo >> k & 1 == 0 {
                continue;
            }
            let Some(next) = grid.jump(here, d) else {
                continue;
            };
            let steps = here.0.abs_diff(next.0).max(here.1.abs_diff(next.1)) as i64;
            let step = if k < 4 {
                OctileCost {
                    straight: steps,
                    diagonal: 0,
                }
            } else {
                OctileCost {
                    straight: 0,
                    diagonal: steps,
                }
            };
            let reached = cost + step;
            let m = grid.node(next);
            if state.reach(m, n, reached, grid.successors(next, d)) {
                open.push(Open {
                    estimate: reached + heuristic(next),
                    cost: reached,
                    node: m as u32,
                });
            }
        }
    }
    None
}
