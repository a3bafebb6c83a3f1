//! The per-action lattice facts and the admissible lower bound `h` on the remaining time.

use super::D_QUANTUM_M;
use crate::action::Heading;
use crate::plan::settings::D_REACHED_M;
use std::collections::BTreeMap;

/// Per-action facts the search needs.
pub(super) struct ActionInfo {
    pub(super) ticks: u64,
    pub(super) doff: i64,
    pub(super) forward: bool,
    pub(super) rotation: bool,
}

/// The admissible, consistent lower bound `h` on the remaining time (in ticks): the exact
/// minimum time to cover the remaining distance with forward actions alone, ignoring `p`
/// (a small dynamic program over the distance lattice, memoised), plus the shortest
/// rotation when facing the start. It is at least `d / v_max` and tighter on the lattice.
pub(super) struct LowerBound {
    root_d_m: f64,
    forward: Vec<(u64, i64)>,
    min_rotation: Option<u64>,
    memo: BTreeMap<i64, u64>,
}

pub(super) const UNREACHABLE: u64 = u64::MAX / 4;

impl LowerBound {
    pub(super) fn new(root_d_m: f64, actions: &[ActionInfo]) -> Self {
        Self {
            root_d_m,
            forward: actions
                .iter()
                .filter(|a| a.forward && a.doff < 0)
                .map(|a| (a.ticks, a.doff))
                .collect(),
            min_rotation: actions.iter().filter(|a| a.rotation).map(|a| a.ticks).min(),
            memo: BTreeMap::new(),
        }
    }

    fn d_of(&self, off: i64) -> f64 {
        self.root_d_m + off as f64 * D_QUANTUM_M
    }

    fn goal_ticks(&mut self, off: i64) -> u64 {
        if let Some(&v) = self.memo.get(&off) {
            return v;
        }
        if self.forward.is_empty() {
            return UNREACHABLE;
        }
        let mut stack = vec![off];
        while let Some(&o) = stack.last() {
            if self.memo.contains_key(&o) {
                stack.pop();
                continue;
            }
            if self.d_of(o) <= D_REACHED_M {
                self.memo.insert(o, 0);
                stack.pop();
                continue;
            }
            let mut best = UNREACHABLE;
            let mut missing = false;
            for &(ticks, doff) in &self.forward {
                match self.memo.get(&(o + doff)) {
                    Some(&v) => best = best.min(ticks.saturating_add(v)),
                    None => {
                        stack.push(o + doff);
                        missing = true;
                    }
                }
            }
            if !missing {
                self.memo.insert(o, best);
                stack.pop();
            }
        }
        self.memo[&off]
    }

    pub(super) fn h(&mut self, off: i64, heading: Heading) -> u64 {
        let g = self.goal_ticks(off);
        match heading {
            Heading::TowardGoal => g,
            Heading::TowardStart => match self.min_rotation {
                Some(r) => g.saturating_add(r),
                None => UNREACHABLE,
            },
        }
    }
}
