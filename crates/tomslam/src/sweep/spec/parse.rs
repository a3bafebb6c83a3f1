//! The spec file as written and its parsing: seeds, limits, and the checks of every variant.

use super::checks::{first_duplicate, invalid};
use super::entries::{controller_entries, scenario_bases};
use super::fingerprint::fingerprint;
use super::grid::grid_axes;
use super::manifest::SweepManifest;
use super::sweep_spec::SweepSpec;
use super::variant::make_variant;
use crate::sweep::{MAX_RUNS, MAX_VARIANTS, SweepError};
use serde::Deserialize;
use std::path::Path;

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

impl SweepSpec {
    pub(super) fn parse(text: &str, base: &Path, stem: Option<String>) -> Result<Self, SweepError> {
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
