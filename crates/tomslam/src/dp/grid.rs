//! Grids over `p ∈ [0, δ]` and `d ∈ [0, d0]`, and the rounding rules that keep bounds valid.
//!
//! Rounding up (to the first node `≥ x`) gives upper bounds because the computed upper value is
//! nondecreasing in `p` and `d`; rounding down gives lower bounds for the same reason (see
//! [`super::certified`]). `d` values within `1e-9` of the node spacing above a node count as on
//! the node: this absorbs floating-point rounding of the exact additions `d + Δd`.

use super::DpError;
use serde::{Deserialize, Serialize};

/// A rectangular grid of nodes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// `p` nodes, increasing, from 0 to `δ`.
    pub p_nodes: Vec<f64>,
    /// `d` nodes, increasing, from 0 to `d0` (m).
    pub d_nodes: Vec<f64>,
}

/// Uniform nodes `lo..=hi`, with the end points exact.
pub fn uniform(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| {
            if k + 1 == n {
                hi
            } else {
                lo + (hi - lo) * k as f64 / (n - 1) as f64
            }
        })
        .collect()
}

/// Relative tolerance (of the d spacing) for "on a d node".
pub const D_TOL_REL: f64 = 1e-9;

impl Grid {
    /// A uniform grid, checking sizes.
    pub fn new(delta: f64, d0_m: f64, n_p: usize, n_d: usize) -> Result<Self, DpError> {
        Self::with_breakpoints(delta, d0_m, n_p, n_d, &[])
    }

    /// A uniform grid plus extra p nodes at `breaks` inside `(0, δ)` — the discontinuities of
    /// the maps (the floor), so that no cell straddles one and the lower bound stays tight.
    pub fn with_breakpoints(
        delta: f64,
        d0_m: f64,
        n_p: usize,
        n_d: usize,
        breaks: &[f64],
    ) -> Result<Self, DpError> {
        check_size(n_p, n_d)?;
        let mut p_nodes = uniform(0.0, delta, n_p);
        // A node at the break and one just below it: the node below covers the values that
        // the floor lifts, the node at it those that the smooth part moves.
        for &b in breaks.iter().filter(|b| **b > 0.0 && **b < delta) {
            p_nodes.push(b);
            p_nodes.push(b.next_down());
        }
        p_nodes.sort_by(f64::total_cmp);
        p_nodes.dedup();
        Ok(Self {
            p_nodes,
            d_nodes: uniform(0.0, d0_m, n_d),
        })
    }

    /// Number of p nodes.
    pub fn n_p(&self) -> usize {
        self.p_nodes.len()
    }
    /// Number of d nodes.
    pub fn n_d(&self) -> usize {
        self.d_nodes.len()
    }
    /// Absolute tolerance on d (m).
    pub fn d_tol(&self) -> f64 {
        D_TOL_REL * (self.d_nodes[1] - self.d_nodes[0])
    }

    /// First p node `≥ p`; `None` above `δ`.
    pub fn p_up(&self, p: f64) -> Option<usize> {
        let i = self.p_nodes.partition_point(|&n| n < p);
        (i < self.p_nodes.len()).then_some(i)
    }
    /// Last p node `≤ p` (0 for `p < 0`); `None` above `δ`.
    pub fn p_down(&self, p: f64) -> Option<usize> {
        if p > self.p_nodes[self.p_nodes.len() - 1] {
            return None;
        }
        Some(self.p_nodes.partition_point(|&n| n <= p).saturating_sub(1))
    }
    /// First d node `≥ d` (up to the tolerance); 0 (the destination) for `d ≤ 0`; `None`
    /// above `d0`.
    pub fn d_up(&self, d: f64) -> Option<usize> {
        let tol = self.d_tol();
        let j = self.d_nodes.partition_point(|&n| n < d - tol);
        (j < self.d_nodes.len()).then_some(j)
    }
    /// Last d node `≤ d` (up to the tolerance); `None` above `d0`.
    pub fn d_down(&self, d: f64) -> Option<usize> {
        let tol = self.d_tol();
        if d > self.d_nodes[self.d_nodes.len() - 1] + tol {
            return None;
        }
        Some(
            self.d_nodes
                .partition_point(|&n| n <= d + tol)
                .saturating_sub(1),
        )
    }
}

/// Rejects grids below 2 nodes per axis or above [`super::MAX_NODES`].
pub fn check_size(n_p: usize, n_d: usize) -> Result<(), DpError> {
    if n_p < 2 {
        return Err(DpError::GridTooSmall {
            field: "n_p",
            value: n_p,
        });
    }
    if n_d < 2 {
        return Err(DpError::GridTooSmall {
            field: "n_d",
            value: n_d,
        });
    }
    let nodes = 2u128 * n_p as u128 * n_d as u128;
    if nodes > super::MAX_NODES as u128 {
        return Err(DpError::GridTooLarge {
            n_p,
            n_d,
            nodes,
            max: super::MAX_NODES,
        });
    }
    Ok(())
}

/// The smallest `n_d ≥ min` (up to `max`) whose uniform spacing `d0/(n_d − 1)` divides every
/// step `|Δd|`, so that every `d` reachable from `d0` lies on a node and `d` is handled
/// exactly. `None` if there is none (incommensurate steps).
pub fn exact_n_d(d0_m: f64, steps_m: &[f64], min: usize, max: usize) -> Option<usize> {
    let steps: Vec<f64> = steps_m
        .iter()
        .map(|s| s.abs())
        .filter(|s| *s > 0.0)
        .collect();
    (min.max(2)..=max).find(|&n| {
        let h = d0_m / (n - 1) as f64;
        steps.iter().all(|s| {
            let r = s / h;
            (r - r.round()).abs() <= 1e-9 * r.max(1.0) && r.round() >= 1.0
        })
    })
}
