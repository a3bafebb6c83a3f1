//! The spec's controller entries (law files resolved and digested) and scenario entries
//! (embedded names or files, read into TOML tables).

use super::checks::{first_duplicate, invalid};
use super::key::hex;
use crate::scenario::{EMBEDDED, ScenarioConfig, ScenarioError};
use crate::sweep::SweepError;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// A controller spec as written, the spec to parse (law paths resolved against the spec's
/// folder) and the SHA-256 of its law file.
pub(super) struct ControllerEntry {
    pub(super) written: String,
    pub(super) resolved: String,
    pub(super) law_digest: Option<String>,
    pub(super) law_file: Option<PathBuf>,
}

pub(super) fn controller_entries(
    specs: &[String],
    base: &Path,
) -> Result<Vec<ControllerEntry>, SweepError> {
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
pub(super) struct ScenarioBase {
    pub(super) name: String,
    pub(super) entry: String,
    pub(super) table: toml::Table,
    /// The parsed config as TOML, for the fingerprint.
    pub(super) canonical: String,
    /// The file it was read from (none for an embedded scenario).
    pub(super) file: Option<PathBuf>,
}

/// Whether a scenario entry names a file rather than an embedded scenario.
fn is_file_entry(entry: &str) -> bool {
    entry.ends_with(".toml") || entry.contains('/') || entry.contains('\\')
}

pub(super) fn scenario_bases(
    entries: &[String],
    base: &Path,
) -> Result<Vec<ScenarioBase>, SweepError> {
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
