//! Scripted control: a fixed sequence of actions, ignoring the state.

use super::{ControlError, Controller, DecisionContext, find_action};
use crate::action::Action;

/// Largest repeat count of one script item (`fwd15*N`): a script is stored as items and counts,
/// never expanded, so the limit only keeps counts meaningful (1e6 actions of 15 s are 174
/// days).
pub const MAX_SCRIPT_REPEAT: u64 = 1_000_000;

/// A fixed sequence of actions, ignoring the state. Parsed from a spec like
/// `fwd15*8,rotate,back15*4` (name, optionally `*count` with `1 ≤ count ≤`
/// [`MAX_SCRIPT_REPEAT`]); kept as `(action, count)` items, so a long script costs no memory.
#[derive(Clone, Debug)]
pub struct Script {
    spec: String,
    items: Vec<(usize, u64)>,
    /// Next item and how many of its repeats are already taken.
    cursor: (usize, u64),
}

impl Script {
    /// Parses a script spec against an action set.
    pub fn parse(spec: &str, actions: &[Action]) -> Result<Self, ControlError> {
        let bad = |item: &str, reason: &str| ControlError::BadScript {
            item: item.to_owned(),
            reason: reason.to_owned(),
        };
        let mut items = Vec::new();
        for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (name, count) = match item.split_once('*') {
                Some((n, c)) => {
                    let count = c.trim().parse::<u64>().map_err(|_| {
                        bad(
                            item,
                            "the repeat count must be a whole number, e.g. fwd15*8",
                        )
                    })?;
                    if count == 0 || count > MAX_SCRIPT_REPEAT {
                        return Err(bad(
                            item,
                            &format!("the repeat count must be between 1 and {MAX_SCRIPT_REPEAT}"),
                        ));
                    }
                    (n.trim(), count)
                }
                None => (item, 1),
            };
            items.push((find_action(actions, name)?, count));
        }
        if items.is_empty() {
            return Err(bad(
                spec,
                "the script names no action; give e.g. script:fwd15*8,rotate,back15*4",
            ));
        }
        Ok(Self {
            spec: spec.to_owned(),
            items,
            cursor: (0, 0),
        })
    }

    /// A script of the given scenario action indices, one each, named `label`.
    pub fn from_indices(label: &str, indices: &[usize]) -> Self {
        Self {
            spec: label.to_owned(),
            items: indices.iter().map(|&i| (i, 1)).collect(),
            cursor: (0, 0),
        }
    }

    /// Number of actions the script holds.
    pub fn len(&self) -> u64 {
        self.items.iter().map(|&(_, n)| n).sum()
    }

    /// Whether the script holds no action (never true for a parsed script).
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
}

impl Controller for Script {
    fn name(&self) -> String {
        format!("script:{}", self.spec)
    }

    fn choose(&mut self, _ctx: &DecisionContext<'_>) -> Result<usize, ControlError> {
        let (item, taken) = self.cursor;
        let &(index, count) = self
            .items
            .get(item)
            .ok_or(ControlError::ScriptExhausted { steps: self.len() })?;
        self.cursor = if taken + 1 < count {
            (item, taken + 1)
        } else {
            (item + 1, 0)
        };
        Ok(index)
    }

    fn reset(&mut self) {
        self.cursor = (0, 0);
    }
}
