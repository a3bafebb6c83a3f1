//! A reference A* for the grid search of `tomslam::world::route`: the `pathfinding` crate's
//! over the same graph. Used by the tests (`occupancy_support.rs`, for `occupancy_route.rs` and
//! `occupancy_oracle.rs`) and by the `map` benchmark, which times both on one map.

use tomslam::world::route::OctileCost;

/// A cost for the `pathfinding` crate's A*: [`OctileCost`] with the `Zero` it asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Cost(OctileCost);

impl std::ops::Add for Cost {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self(self.0 + o.0)
    }
}

impl pathfinding::num_traits::Zero for Cost {
    fn zero() -> Self {
        Self(OctileCost::default())
    }
    fn is_zero(&self) -> bool {
        self.0 == OctileCost::default()
    }
}

/// The route of the `pathfinding` crate's A* over the same graph (the same successors in the
/// same order, the same heuristic): an independent implementation of the search.
pub fn pathfinding_route(
    passable: &[bool],
    w: usize,
    start: (usize, usize),
    goal: (usize, usize),
) -> Option<(Vec<(usize, usize)>, OctileCost)> {
    let h = passable.len() / w;
    if !passable[start.1 * w + start.0] || !passable[goal.1 * w + goal.0] {
        return None;
    }
    let free = |i: i64, j: i64| {
        i >= 0
            && j >= 0
            && (i as usize) < w
            && (j as usize) < h
            && passable[j as usize * w + i as usize]
    };
    let straight = Cost(OctileCost {
        straight: 1,
        diagonal: 0,
    });
    let diagonal = Cost(OctileCost {
        straight: 0,
        diagonal: 1,
    });
    let successors = |&(i, j): &(i64, i64)| {
        let (l, r, d, u) = (
            free(i - 1, j),
            free(i + 1, j),
            free(i, j - 1),
            free(i, j + 1),
        );
        let mut out = Vec::new();
        for (di, dj, open) in [(-1, 0, l), (1, 0, r), (0, -1, d), (0, 1, u)] {
            if open {
                out.push(((i + di, j + dj), straight));
            }
        }
        for (di, dj, a, b) in [(-1, -1, l, d), (1, -1, r, d), (-1, 1, l, u), (1, 1, r, u)] {
            if a && b && free(i + di, j + dj) {
                out.push(((i + di, j + dj), diagonal));
            }
        }
        out
    };
    let g = (goal.0 as i64, goal.1 as i64);
    let (cells, cost) = pathfinding::directed::astar::astar(
        &(start.0 as i64, start.1 as i64),
        successors,
        |&c| Cost(OctileCost::octile(c, g)),
        |&c| c == g,
    )?;
    Some((
        cells
            .into_iter()
            .map(|(i, j)| (i as usize, j as usize))
            .collect(),
        cost.0,
    ))
}
