//! The sweep spec: parsed, every variant validated and every controller spec checked once;
//! its manifest, which lists the runs and identifies the spec; run keys, run ids and shards.

use super::{MAX_RUNS, MAX_VARIANTS, SweepError};
use crate::controllers::ControllerSpec;
use crate::scenario::{EMBEDDED, Scenario, ScenarioConfig, ScenarioError};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// Version of the fingerprint and run-id recipes; part of every fingerprint.
const FORMAT: &str = "tomslam-sweep/1";

/// One grid axis: a dotted scenario field and the values it takes, as TOML literals.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridAxis {
    /// Dotted scenario field, e.g. `robot.sigma_v_per_speed`.
    pub field: String,
    /// The values in the spec's order, each as a TOML literal (`0.1`, `170`, `"nearest_neighbour"`).
    pub values: Vec<String>,
}

/// One field of a grid assignment.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Param {
    /// Dotted scenario field.
    pub field: String,
    /// Its value, as a TOML literal.
    pub value: String,
}

/// What identifies a run: its inputs and nothing else.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunKey {
    /// The scenario's name (its `name` field).
    pub scenario: String,
    /// The grid assignment, one entry per grid axis in the spec's axis order (empty without a
    /// grid).
    pub params: Vec<Param>,
    /// The controller spec, as written in the sweep spec.
    pub controller: String,
    /// The noise seed of the mission ([`crate::mission::RunOptions::seed`]).
    pub seed: u64,
}

impl RunKey {
    /// The scenario variant: the scenario's name followed by the grid assignment, e.g.
    /// `corridor robot.sigma_v_per_speed=0.1 sensor.fov_deg=170`.
    pub fn variant(&self) -> String {
        variant_label(&self.scenario, &self.params)
    }

    /// A stable id: the first 16 hexadecimal digits of the SHA-256 digest of the key's
    /// compact JSON (`{"scenario":…,"params":[{"field":…,"value":…}],"controller":…,"seed":…}`).
    pub fn run_id(&self) -> String {
        // Serialising strings, a list and an integer cannot fail; the fallback keeps the
        // function total.
        let json = serde_json::to_string(self).unwrap_or_else(|_| format!("{self:?}"));
        hex(&Sha256::digest(json.as_bytes()))[..16].to_owned()
    }
}

impl std::fmt::Display for RunKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "`{}` / `{}` / seed {}",
            self.variant(),
            self.controller,
            self.seed
        )
    }
}

fn variant_label(scenario: &str, params: &[Param]) -> String {
    let mut s = scenario.to_owned();
    for p in params {
        s.push(' ');
        s.push_str(&p.field);
        s.push('=');
        s.push_str(&p.value);
    }
    s
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// One of `count` shards of a sweep: the runs whose position in [`SweepManifest::runs`] is
/// `index` modulo `count` (round robin, so every shard gets a share of every controller and
/// variant).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    /// This shard, from 0.
    pub index: usize,
    /// Number of shards, at least 1.
    pub count: usize,
}

impl Shard {
    /// Shard `index` of `count`.
    ///
    /// # Errors
    /// [`SweepError::BadShard`] unless `count ≥ 1` and `index < count`.
    pub fn new(index: usize, count: usize) -> Result<Self, SweepError> {
        if count == 0 || index >= count {
            return Err(SweepError::BadShard {
                text: format!("{index}/{count}"),
            });
        }
        Ok(Self { index, count })
    }

    /// Parses `I/N`, e.g. `0/4`.
    ///
    /// # Errors
    /// [`SweepError::BadShard`] naming the text and the form expected.
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        let bad = || SweepError::BadShard {
            text: text.to_owned(),
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let i = i.trim().parse::<usize>().map_err(|_| bad())?;
        let n = n.trim().parse::<usize>().map_err(|_| bad())?;
        Self::new(i, n).map_err(|_| bad())
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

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

/// One scenario variant, checked, with its controllers parsed.
pub(crate) struct Variant {
    pub(crate) scenario: Scenario,
    pub(crate) controllers: Vec<ControllerSpec>,
}

/// A sweep spec, parsed and checked: every scenario variant validated, every controller spec
/// parsed against every variant, one variant at a time. It keeps the scenarios' tables and the
/// controller specs, not the variants: a variant is made again from its index
/// ([`SweepManifest::variant`]) when one of its runs is made, so the spec's memory does not
/// grow with the number of variants or runs. Shared by reference between threads.
pub struct SweepSpec {
    manifest: SweepManifest,
    /// The scenarios, in the manifest's order.
    bases: Vec<ScenarioBase>,
    /// The controller specs, in the manifest's order.
    controllers: Vec<ControllerEntry>,
    /// The scenario and law files the spec names.
    inputs: Vec<PathBuf>,
}

/// The file as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecFile {
    /// Optional name; default the file's stem, or `sweep`.
    name: Option<String>,
    scenarios: Vec<String>,
    controllers: Vec<String>,
    seeds: toml::Value,
    #[serde(default)]
    grid: toml::Table,
}

/// What the fingerprint is computed over.
#[derive(Serialize)]
struct FingerprintInput<'a> {
    format: &'a str,
    version: &'a str,
    name: &'a str,
    scenarios: Vec<(String, String)>,
    grid: &'a [GridAxis],
    controllers: Vec<(String, Option<String>)>,
    seeds: &'a [u64],
}

fn invalid(field: impl Into<String>, reason: impl Into<String>) -> SweepError {
    SweepError::Invalid {
        field: field.into(),
        reason: reason.into(),
    }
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

    fn parse(text: &str, base: &Path, stem: Option<String>) -> Result<Self, SweepError> {
        let file: SpecFile =
            toml::from_str(text).map_err(|e| SweepError::Parse(e.to_string().trim().to_owned()))?;
        let name = file.name.clone().or(stem).unwrap_or_else(|| "sweep".into());
        let seeds = seeds(&file.seeds)?;
        let grid = grid_axes(&file.grid)?;
        let controllers = controller_entries(&file.controllers, base)?;
        let bases = scenario_bases(&file.scenarios, base)?;
        let assignment_count: usize = grid.iter().map(|a| a.values.len()).product();
        let variant_count = bases.len().saturating_mul(assignment_count);
        if variant_count > MAX_VARIANTS {
            return Err(invalid(
                "grid",
                format!(
                    "the sweep has {variant_count} scenario variants ({} scenarios × {assignment_count} grid assignments); at most {MAX_VARIANTS} are allowed",
                    bases.len()
                ),
            ));
        }
        let total = variant_count
            .saturating_mul(controllers.len())
            .saturating_mul(seeds.len());
        if total > MAX_RUNS {
            return Err(invalid(
                "grid",
                format!(
                    "the sweep has {total} runs ({variant_count} variants × {} controllers × {} seeds); at most {MAX_RUNS} are allowed: split it into several sweeps",
                    controllers.len(),
                    seeds.len()
                ),
            ));
        }
        let inputs = bases
            .iter()
            .filter_map(|b| b.file.clone())
            .chain(controllers.iter().filter_map(|c| c.law_file.clone()))
            .collect();
        let mut manifest = SweepManifest {
            name,
            fingerprint: String::new(),
            scenarios: bases.iter().map(|b| b.name.clone()).collect(),
            grid,
            controllers: file.controllers.clone(),
            seeds,
        };
        // Every variant is checked here, one at a time, and not kept.
        for b in &bases {
            for i in 0..assignment_count {
                make_variant(b, &manifest.assignment(i), &controllers)?;
            }
        }
        manifest.fingerprint = fingerprint(&manifest, &bases, &controllers);
        Ok(Self {
            manifest,
            bases,
            controllers,
            inputs,
        })
    }
}

/// `seeds = [1, 2, 3]` or `seeds = { count = 10, first = 1 }`.
fn seeds(value: &toml::Value) -> Result<Vec<u64>, SweepError> {
    let whole = |field: String, v: &toml::Value| -> Result<u64, SweepError> {
        v.as_integer()
            .and_then(|i| u64::try_from(i).ok())
            .ok_or_else(|| invalid(field, format!("{v} is not a whole number ≥ 0")))
    };
    let list = match value {
        toml::Value::Array(items) => items
            .iter()
            .enumerate()
            .map(|(i, v)| whole(format!("seeds[{i}]"), v))
            .collect::<Result<Vec<u64>, _>>()?,
        toml::Value::Table(t) => {
            if let Some(k) = t.keys().find(|k| *k != "count" && *k != "first") {
                return Err(invalid(
                    format!("seeds.{k}"),
                    "unknown field; a seed range has `count` and `first` (default 1)",
                ));
            }
            let count = t
                .get("count")
                .ok_or_else(|| invalid("seeds.count", "missing; give the number of seeds"))
                .and_then(|v| whole("seeds.count".into(), v))?;
            let first = t
                .get("first")
                .map_or(Ok(1), |v| whole("seeds.first".into(), v))?;
            if usize::try_from(count).map_or(true, |c| c > MAX_RUNS) {
                return Err(invalid(
                    "seeds.count",
                    format!("{count}: at most {MAX_RUNS} seeds"),
                ));
            }
            if first.checked_add(count).is_none() {
                return Err(invalid(
                    "seeds",
                    format!("first = {first} + count = {count} passes the largest seed"),
                ));
            }
            (first..first + count).collect()
        }
        other => {
            return Err(invalid(
                "seeds",
                format!(
                    "{other}: give a list of seeds, e.g. [1, 2, 3], or a range, e.g. {{ count = 10, first = 1 }}"
                ),
            ));
        }
    };
    if list.is_empty() {
        return Err(invalid("seeds", "give at least one seed"));
    }
    if let Some(d) = first_duplicate(&list) {
        return Err(invalid("seeds", format!("seed {d} is given twice")));
    }
    Ok(list)
}

fn first_duplicate<T: PartialEq + Clone>(items: &[T]) -> Option<T> {
    items
        .iter()
        .enumerate()
        .find(|(i, x)| items[..*i].contains(x))
        .map(|(_, x)| x.clone())
}

/// The grid table flattened to dotted fields: `"robot.sigma_v_per_speed" = [...]`,
/// `robot.sigma_v_per_speed = [...]` and `[grid.robot]` tables all name the same axis.
fn grid_axes(grid: &toml::Table) -> Result<Vec<GridAxis>, SweepError> {
    fn walk(prefix: &str, t: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
        for (k, v) in t {
            let field = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                toml::Value::Table(sub) => walk(&field, sub, out),
                _ => out.push((field, v.clone())),
            }
        }
    }
    let mut flat = Vec::new();
    walk("", grid, &mut flat);
    flat.sort_by(|a, b| a.0.cmp(&b.0));
    if let Some(w) = flat.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(invalid(
            format!("grid.\"{}\"", w[0].0),
            "the field is given twice (as a quoted dotted key and as a table or dotted key); give each field once",
        ));
    }
    let mut axes = Vec::new();
    for (field, v) in flat {
        let shown = format!("grid.\"{field}\"");
        if field == "name" {
            return Err(invalid(
                shown,
                "the scenario name identifies runs and cannot be varied",
            ));
        }
        let toml::Value::Array(items) = v else {
            return Err(invalid(
                shown,
                format!("{v}: give a list of values, e.g. [0.10, 0.13]"),
            ));
        };
        if items.is_empty() {
            return Err(invalid(shown, "give at least one value"));
        }
        let values: Vec<String> = items.iter().map(|x| x.to_string()).collect();
        if let Some(d) = first_duplicate(&values) {
            return Err(invalid(shown, format!("the value {d} is given twice")));
        }
        axes.push(GridAxis { field, values });
    }
    Ok(axes)
}

/// A controller spec as written, the spec to parse (law paths resolved against the spec's
/// folder) and the SHA-256 of its law file.
struct ControllerEntry {
    written: String,
    resolved: String,
    law_digest: Option<String>,
    law_file: Option<PathBuf>,
}

fn controller_entries(specs: &[String], base: &Path) -> Result<Vec<ControllerEntry>, SweepError> {
    if specs.is_empty() {
        return Err(invalid("controllers", "give at least one controller spec"));
    }
    if let Some(d) = first_duplicate(specs) {
        return Err(invalid(
            "controllers",
            format!("`{d}` is given twice; runs are keyed by the spec"),
        ));
    }
    specs
        .iter()
        .enumerate()
        .map(|(i, spec)| {
            // A law inside a standing start is resolved the same way.
            let (prefix, inner) = match crate::controllers::split_standing_start(spec) {
                Some((n, inner)) => (format!("{}{n}:", crate::controllers::STANDING_START), inner),
                None => (String::new(), spec.as_str()),
            };
            let Some(file) = inner.strip_prefix("law:") else {
                return Ok(ControllerEntry {
                    written: spec.clone(),
                    resolved: spec.clone(),
                    law_digest: None,
                    law_file: None,
                });
            };
            let path = base.join(file);
            let cannot = |e: &dyn std::fmt::Display| {
                invalid(format!("controllers[{i}]"), format!("`{spec}`: {e}"))
            };
            let mut bytes = Vec::new();
            std::io::Read::read_to_end(
                &mut crate::input::open_bounded(&path, crate::input::MAX_TABLE_BYTES)
                    .map_err(|e| cannot(&e))?,
                &mut bytes,
            )
            .map_err(|e| cannot(&format!("cannot read {}: {e}", path.display())))?;
            Ok(ControllerEntry {
                written: spec.clone(),
                resolved: format!("{prefix}law:{}", path.display()),
                law_digest: Some(hex(&Sha256::digest(&bytes))),
                law_file: Some(path),
            })
        })
        .collect()
}

/// A scenario entry: its name, the entry as written, its TOML table.
struct ScenarioBase {
    name: String,
    entry: String,
    table: toml::Table,
    /// The parsed config as TOML, for the fingerprint.
    canonical: String,
    /// The file it was read from (none for an embedded scenario).
    file: Option<PathBuf>,
}

/// Whether a scenario entry names a file rather than an embedded scenario.
fn is_file_entry(entry: &str) -> bool {
    entry.ends_with(".toml") || entry.contains('/') || entry.contains('\\')
}

fn scenario_bases(entries: &[String], base: &Path) -> Result<Vec<ScenarioBase>, SweepError> {
    if entries.is_empty() {
        return Err(invalid(
            "scenarios",
            "give at least one scenario: an embedded name (e.g. corridor) or a TOML file",
        ));
    }
    let mut out: Vec<ScenarioBase> = Vec::new();
    for (i, entry) in entries.iter().enumerate() {
        let wrap = |source| SweepError::Scenario {
            scenario: entry.clone(),
            assignment: String::new(),
            source,
        };
        let file = is_file_entry(entry).then(|| base.join(entry));
        let text = if let Some(path) = &file {
            crate::input::read_text_bounded(path, crate::input::MAX_DOCUMENT_BYTES)
                .map_err(|e| invalid(format!("scenarios[{i}]"), e.to_string()))?
        } else {
            match crate::scenario::embedded_toml(entry) {
                Some(t) => t.to_owned(),
                None => {
                    let known: Vec<&str> = EMBEDDED.iter().map(|(n, _)| *n).collect();
                    return Err(wrap(ScenarioError::UnknownEmbedded {
                        name: entry.clone(),
                        known: format!(
                            "{} (an entry ending in .toml or containing / is a file)",
                            known.join(", ")
                        ),
                    }));
                }
            }
        };
        let config = ScenarioConfig::from_toml_str(&text).map_err(wrap)?;
        let mut table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| wrap(ScenarioError::Parse(e.to_string())))?;
        // A relative `world.map` of a scenario file is relative to that file's folder, as
        // `Scenario::from_file` takes it; the variants are rebuilt from the table, so it is
        // resolved there (the canonical text, and with it the fingerprint, keeps it as written).
        if let Some(dir) = file.as_deref().and_then(Path::parent)
            && let Some(map) = config
                .world
                .map
                .as_ref()
                .filter(|m| m.is_relative() && crate::scenario::embedded_map_name(m).is_none())
            && let Some(world) = table.get_mut("world").and_then(toml::Value::as_table_mut)
        {
            world.insert(
                "map".to_owned(),
                toml::Value::String(dir.join(map).to_string_lossy().into_owned()),
            );
        }
        if let Some(prev) = out.iter().find(|b| b.name == config.name) {
            return Err(invalid(
                format!("scenarios[{i}]"),
                format!(
                    "`{entry}` has the name `{}`, as `{}` does; runs are keyed by the scenario name, so give each scenario its own `name`",
                    config.name, prev.entry
                ),
            ));
        }
        out.push(ScenarioBase {
            name: config.name.clone(),
            entry: entry.clone(),
            canonical: config.to_toml_string().map_err(wrap)?,
            table,
            file,
        });
    }
    Ok(out)
}

/// Sets the dotted `field` of `table` to `value`, creating tables on the way.
fn set_dotted(table: &mut toml::Table, field: &str, value: toml::Value) -> Result<(), String> {
    let mut parts: Vec<&str> = field.split('.').collect();
    let last = parts.pop().unwrap_or_default();
    let mut t = table;
    let mut path = String::new();
    for part in parts {
        if !path.is_empty() {
            path.push('.');
        }
        path.push_str(part);
        let entry = t
            .entry(part.to_owned())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry
            .as_table_mut()
            .ok_or_else(|| format!("`{path}` is not a table of the scenario"))?;
    }
    t.insert(last.to_owned(), value);
    Ok(())
}

/// The text of an assignment for messages: ` with a = 1, b = 2` (empty without a grid).
fn assignment_text(params: &[Param]) -> String {
    if params.is_empty() {
        String::new()
    } else {
        let parts: Vec<String> = params
            .iter()
            .map(|p| format!("{} = {}", p.field, p.value))
            .collect();
        format!(" with {}", parts.join(", "))
    }
}

/// The scenario of `base` with the grid assignment `params` applied, validated.
fn variant_scenario(base: &ScenarioBase, params: &[Param]) -> Result<Scenario, SweepError> {
    let wrap = |source| SweepError::Scenario {
        scenario: base.entry.clone(),
        assignment: assignment_text(params),
        source,
    };
    let mut table = base.table.clone();
    for p in params {
        // The value text came from a TOML value; parsing it back as `v = TEXT` gives the value.
        let value = format!("v = {}", p.value)
            .parse::<toml::Table>()
            .ok()
            .and_then(|mut t| t.remove("v"))
            .ok_or_else(|| invalid(format!("grid.\"{}\"", p.field), "unreadable value"))?;
        set_dotted(&mut table, &p.field, value)
            .map_err(|reason| invalid(format!("grid.\"{}\"", p.field), reason))?;
    }
    let text = toml::to_string(&table).map_err(|e| wrap(ScenarioError::Parse(e.to_string())))?;
    Scenario::from_toml_str(&text).map_err(wrap)
}

/// The variant of `base` with the grid assignment `params`: its scenario, and every
/// controller spec parsed against it.
fn make_variant(
    base: &ScenarioBase,
    params: &[Param],
    controllers: &[ControllerEntry],
) -> Result<Variant, SweepError> {
    let scenario = variant_scenario(base, params)?;
    let variant = variant_label(&base.name, params);
    let controllers = controllers
        .iter()
        .map(|c| {
            ControllerSpec::parse(&c.resolved, &scenario, false).map_err(|source| {
                SweepError::Controller {
                    variant: variant.clone(),
                    source: Box::new(source),
                }
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Variant {
        scenario,
        controllers,
    })
}

fn fingerprint(
    manifest: &SweepManifest,
    bases: &[ScenarioBase],
    controllers: &[ControllerEntry],
) -> String {
    let input = FingerprintInput {
        format: FORMAT,
        version: env!("CARGO_PKG_VERSION"),
        name: &manifest.name,
        scenarios: bases
            .iter()
            .map(|b| (b.name.clone(), b.canonical.clone()))
            .collect(),
        grid: &manifest.grid,
        controllers: controllers
            .iter()
            .map(|c| (c.written.clone(), c.law_digest.clone()))
            .collect(),
        seeds: &manifest.seeds,
    };
    let json = serde_json::to_string(&input).unwrap_or_default();
    hex(&Sha256::digest(json.as_bytes()))
}
