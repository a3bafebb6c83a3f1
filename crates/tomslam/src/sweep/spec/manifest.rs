//! The manifest: what a sweep is without its scenarios, listing its runs, variants and shards.

use super::grid::GridAxis;
use super::key::{Param, RunKey, Shard};
use crate::sweep::{MAX_RUNS, MAX_VARIANTS, SweepError};
use serde::{Deserialize, Serialize};

/// What a sweep is, without its scenarios: enough to list its runs and to merge their records.
/// It travels with the records (shard files, the merged `runs.json`), so merging needs no spec
/// file and no scenario file.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepManifest {
    /// The sweep's name.
    pub name: String,
    /// SHA-256 (hex) over the format version, the tomslam version, the scenarios' parsed
    /// contents (comments and layout do not count), the grid, the controller specs (and the
    /// bytes of their law files) and the seeds.
    pub fingerprint: String,
    /// Scenario names, in the spec's order.
    pub scenarios: Vec<String>,
    /// Grid axes in field-name order (empty without a grid).
    pub grid: Vec<GridAxis>,
    /// Controller specs, in the spec's order.
    pub controllers: Vec<String>,
    /// Noise seeds, in the spec's order.
    pub seeds: Vec<u64>,
}

impl SweepManifest {
    /// Number of grid assignments (1 without a grid; saturating at `usize::MAX`).
    pub fn assignment_count(&self) -> usize {
        self.grid
            .iter()
            .fold(1usize, |n, a| n.saturating_mul(a.values.len()))
    }

    /// Number of runs (saturating at `usize::MAX`).
    pub fn len(&self) -> usize {
        self.scenarios
            .len()
            .saturating_mul(self.assignment_count())
            .saturating_mul(self.controllers.len())
            .saturating_mul(self.seeds.len())
    }

    /// Checks that the manifest is one a sweep spec could have made: at least one scenario,
    /// controller and seed, non-empty grid axes, at most [`MAX_VARIANTS`] variants and
    /// [`MAX_RUNS`] runs. A manifest read back from a file is checked before its runs are
    /// listed.
    ///
    /// # Errors
    /// [`SweepError::BadManifest`] naming what is wrong.
    pub fn check(&self) -> Result<(), SweepError> {
        let bad = |m: String| Err(SweepError::BadManifest(m));
        if self.scenarios.is_empty() || self.controllers.is_empty() || self.seeds.is_empty() {
            return bad("it lists no scenario, controller or seed".to_owned());
        }
        if let Some(a) = self.grid.iter().find(|a| a.values.is_empty()) {
            return bad(format!("grid axis `{}` has no values", a.field));
        }
        let variants = self.scenarios.len().saturating_mul(self.assignment_count());
        if variants > MAX_VARIANTS {
            return bad(format!(
                "{variants} variants, more than the limit of {MAX_VARIANTS}"
            ));
        }
        if self.len() > MAX_RUNS {
            return bad(format!(
                "{} runs, more than the limit of {MAX_RUNS}",
                self.len()
            ));
        }
        Ok(())
    }

    /// Run `i` of [`SweepManifest::runs`] (`i < len()`), computed from the index alone, in
    /// mixed radix (variant, controller, seed; the seed varying fastest).
    pub fn run(&self, i: usize) -> RunKey {
        let seeds = self.seeds.len().max(1);
        let controllers = self.controllers.len().max(1);
        let seed = self.seeds[i % seeds];
        let rest = i / seeds;
        let controller = self.controllers[rest % controllers].clone();
        let (scenario, params) = self.variant(rest / controllers);
        RunKey {
            scenario,
            params,
            controller,
            seed,
        }
    }

    /// Whether the sweep has no runs (never, for a manifest made by [`SweepSpec`]).
    ///
    /// [`SweepSpec`]: crate::sweep::SweepSpec
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Grid assignment `i`, the first axis varying slowest.
    pub fn assignment(&self, mut i: usize) -> Vec<Param> {
        let mut params = vec![
            Param {
                field: String::new(),
                value: String::new()
            };
            self.grid.len()
        ];
        for (k, axis) in self.grid.iter().enumerate().rev() {
            let n = axis.values.len();
            params[k] = Param {
                field: axis.field.clone(),
                value: axis.values[i % n].clone(),
            };
            i /= n;
        }
        params
    }

    /// Number of scenario variants: scenarios × grid assignments (saturating).
    pub fn variant_count(&self) -> usize {
        self.scenarios.len().saturating_mul(self.assignment_count())
    }

    /// Variant `v` (`v < variant_count()`): its scenario name and grid assignment, computed
    /// from the index alone (scenario slowest, then the grid axes in mixed radix, the first
    /// axis slowest).
    pub fn variant(&self, v: usize) -> (String, Vec<Param>) {
        let assignments = self.assignment_count().max(1);
        (
            self.scenarios[v / assignments].clone(),
            self.assignment(v % assignments),
        )
    }

    /// The variants (scenario name, assignment) in run order, each made when it is reached:
    /// nothing is listed in advance.
    pub fn variants(&self) -> impl ExactSizeIterator<Item = (String, Vec<Param>)> + '_ {
        (0..self.variant_count()).map(|v| self.variant(v))
    }

    /// Every run's key, in the fixed order (scenario, grid assignment with the first axis
    /// slowest, controller, seed), each made from its index by [`SweepManifest::run`] when it
    /// is reached.
    pub fn run_keys(&self) -> impl ExactSizeIterator<Item = RunKey> + '_ {
        (0..self.len()).map(|i| self.run(i))
    }

    /// Every run, in the fixed order of [`SweepManifest::run_keys`], collected into a list.
    pub fn runs(&self) -> Vec<RunKey> {
        self.run_keys().collect()
    }

    /// The runs of one shard, in run order (computed one by one: the other shards' runs are
    /// not listed).
    pub fn shard(&self, shard: Shard) -> Vec<RunKey> {
        (shard.index..self.len())
            .step_by(shard.count.max(1))
            .map(|i| self.run(i))
            .collect()
    }

    /// Position of the variant of `key` in [`SweepManifest::variants`], if it is one.
    pub(crate) fn variant_index(&self, key: &RunKey) -> Option<usize> {
        let s = self.scenarios.iter().position(|n| *n == key.scenario)?;
        if key.params.len() != self.grid.len() {
            return None;
        }
        let mut a = 0;
        for (axis, p) in self.grid.iter().zip(&key.params) {
            if p.field != axis.field {
                return None;
            }
            a = a * axis.values.len() + axis.values.iter().position(|v| *v == p.value)?;
        }
        Some(s * self.assignment_count() + a)
    }

    /// Position of `key` in [`SweepManifest::runs`], if it is a run of this sweep.
    pub fn index_of(&self, key: &RunKey) -> Option<usize> {
        let v = self.variant_index(key)?;
        let c = self.controllers.iter().position(|c| *c == key.controller)?;
        let s = self.seeds.iter().position(|&s| s == key.seed)?;
        Some((v * self.controllers.len() + c) * self.seeds.len() + s)
    }
}
