//! The checked sweep spec: reading it, its manifest and runs, and each run's scenario variant.

use super::entries::{ControllerEntry, ScenarioBase};
use super::key::RunKey;
use super::manifest::SweepManifest;
use super::variant::{Variant, make_variant, variant_scenario};
use crate::scenario::Scenario;
use crate::sweep::SweepError;
use std::path::{Path, PathBuf};

/// A sweep spec, parsed and checked: every scenario variant validated, every controller spec
/// parsed against every variant, one variant at a time. It keeps the scenarios' tables and the
/// controller specs, not the variants: a variant is made again from its index
/// ([`SweepManifest::variant`]) when one of its runs is made, so the spec's memory does not
/// grow with the number of variants or runs. Shared by reference between threads.
pub struct SweepSpec {
    pub(super) manifest: SweepManifest,
    /// The scenarios, in the manifest's order.
    pub(super) bases: Vec<ScenarioBase>,
    /// The controller specs, in the manifest's order.
    pub(super) controllers: Vec<ControllerEntry>,
    /// The scenario and law files the spec names.
    pub(super) inputs: Vec<PathBuf>,
}

impl SweepSpec {
    /// Reads and checks a sweep spec; scenario files and law files are found relative to the
    /// spec's folder.
    ///
    /// # Errors
    /// [`SweepError`], naming the field, the scenario and grid value, or the controller.
    pub fn from_file(path: &Path) -> Result<Self, SweepError> {
        let text = crate::input::read_text_bounded(path, crate::input::MAX_DOCUMENT_BYTES)
            .map_err(|e| SweepError::Io {
                path: path.display().to_string(),
                message: e.to_string(),
            })?;
        let base = path.parent().unwrap_or(Path::new(""));
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned());
        Self::parse(&text, base, stem)
    }

    /// Parses and checks a sweep spec; relative scenario and law files are found in
    /// `base_dir`.
    ///
    /// # Errors
    /// As [`SweepSpec::from_file`].
    pub fn from_toml_str(text: &str, base_dir: &Path) -> Result<Self, SweepError> {
        Self::parse(text, base_dir, None)
    }

    /// The scenario and law files the spec names (resolved against its folder), for a caller
    /// that must not write over them.
    pub fn input_files(&self) -> &[PathBuf] {
        &self.inputs
    }

    /// The manifest: name, fingerprint, scenarios, grid, controllers, seeds.
    pub fn manifest(&self) -> &SweepManifest {
        &self.manifest
    }

    /// Every run, in the fixed order (see [`SweepManifest::runs`]).
    pub fn runs(&self) -> Vec<RunKey> {
        self.manifest.runs()
    }

    /// The checked scenario of `key`'s variant, if `key` is a run of this sweep (made from the
    /// scenario's table and the key's assignment).
    pub fn scenario(&self, key: &RunKey) -> Option<Scenario> {
        let v = self.manifest.variant_index(key)?;
        self.variant_scenario(v).ok()
    }

    /// An upper bound of the simulated time of the runs `keys` (s): the sum of the mission
    /// time limits (`mission.time_limit_s`) of their variants, which no run exceeds. Each
    /// variant's scenario is made once.
    ///
    /// # Errors
    /// [`SweepError::UnknownKey`] for a key that is not a run of this sweep.
    pub fn simulated_time_bound_s(&self, keys: &[RunKey]) -> Result<f64, SweepError> {
        let mut limits: std::collections::HashMap<usize, f64> = std::collections::HashMap::new();
        let mut total = 0.0;
        for key in keys {
            let unknown = || SweepError::UnknownKey {
                key: key.to_string(),
            };
            self.manifest.index_of(key).ok_or_else(unknown)?;
            let v = self.manifest.variant_index(key).ok_or_else(unknown)?;
            let limit = match limits.get(&v) {
                Some(&l) => l,
                None => {
                    let l = self.variant_scenario(v)?.task.time_limit_s;
                    limits.insert(v, l);
                    l
                }
            };
            total += limit;
        }
        Ok(total)
    }

    /// The checked scenario of variant `v`.
    fn variant_scenario(&self, v: usize) -> Result<Scenario, SweepError> {
        let assignments = self.manifest.assignment_count().max(1);
        variant_scenario(
            &self.bases[v / assignments],
            &self.manifest.assignment(v % assignments),
        )
    }

    /// Variant `v` with its controllers parsed (`v < variant_count()`).
    pub(crate) fn variant(&self, v: usize) -> Result<Variant, SweepError> {
        let assignments = self.manifest.assignment_count().max(1);
        make_variant(
            &self.bases[v / assignments],
            &self.manifest.assignment(v % assignments),
            &self.controllers,
        )
    }
}
