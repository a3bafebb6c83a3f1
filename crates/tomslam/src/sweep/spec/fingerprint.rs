//! The sweep's fingerprint: a SHA-256 digest over everything that decides its runs.

use super::entries::{ControllerEntry, ScenarioBase};
use super::grid::GridAxis;
use super::key::hex;
use super::manifest::SweepManifest;
use serde::Serialize;
use sha2::{Digest, Sha256};

/// Version of the fingerprint and run-id recipes; part of every fingerprint.
const FORMAT: &str = "tomslam-sweep/1";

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

pub(super) fn fingerprint(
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
