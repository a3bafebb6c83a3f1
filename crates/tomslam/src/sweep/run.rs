//! Running sweep runs: one at a time ([`run_one`], for an engine that schedules runs) or many
//! in parallel ([`run_many`], for a shard).

use super::{RunKey, SweepError, SweepSpec};
use crate::mission::{Outcome, RunOptions, run_mission};
use crate::progress::Progress;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The result of one run: its key and the mission's summary numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRecord {
    /// The sweep's fingerprint ([`super::SweepManifest::fingerprint`]).
    pub fingerprint: String,
    /// [`RunKey::run_id`] of the key.
    pub run_id: String,
    /// The run's inputs.
    pub key: RunKey,
    /// The controller's own name, e.g. `hysteresis 0.15 m/s, 0.015/0.009`.
    pub controller_name: String,
    /// How the run ended: `reached`, `time_limit` or `controller_stopped`.
    pub outcome: String,
    /// The controller's reason when it stopped (empty otherwise).
    pub stop_reason: String,
    /// Whether the destination was reached.
    pub reached: bool,
    /// Time to the destination if reached, else the time the run stopped (s).
    pub time_s: f64,
    /// Decision steps taken.
    pub steps: usize,
    /// Rotations among them.
    pub rotations: usize,
    /// Largest `p_k` at a decision step.
    pub max_p: f64,
    /// Largest `p` at any scan.
    pub max_p_scan: f64,
    /// Decision steps with `p_k > δ`: the run's violations of the bound.
    pub steps_over_delta: usize,
    /// The bound `δ` of the variant.
    pub delta: f64,
    /// Distance left at the end (m).
    pub final_d_m: f64,
}

/// Runs one run of `spec`: the key's controller in the key's variant, with the key's seed as
/// the mission's noise seed. The same key gives the same record on any machine and thread.
///
/// # Errors
/// [`SweepError::UnknownKey`] if `key` is not a run of `spec`; [`SweepError::Run`] if the
/// mission fails (an inadmissible action, a diverged filter).
pub fn run_one(spec: &SweepSpec, key: &RunKey) -> Result<RunRecord, SweepError> {
    let manifest = spec.manifest();
    let unknown = || SweepError::UnknownKey {
        key: key.to_string(),
    };
    let v = manifest.variant_index(key).ok_or_else(unknown)?;
    let c = manifest
        .controllers
        .iter()
        .position(|c| *c == key.controller)
        .ok_or_else(unknown)?;
    if !manifest.seeds.contains(&key.seed) {
        return Err(unknown());
    }
    let variant = &spec.variants[v];
    let mut controller = variant.controllers[c].make();
    let log = run_mission(
        &variant.scenario,
        controller.as_mut(),
        &RunOptions {
            seed: key.seed,
            record_scans: false,
            ..RunOptions::default()
        },
    )
    .map_err(|source| SweepError::Run {
        key: key.to_string(),
        source,
    })?;
    let s = log.summary;
    let (outcome, stop_reason) = match s.outcome {
        Outcome::Reached => ("reached", String::new()),
        Outcome::TimeLimit => ("time_limit", String::new()),
        Outcome::ControllerStopped { reason } => ("controller_stopped", reason),
    };
    Ok(RunRecord {
        fingerprint: manifest.fingerprint.clone(),
        run_id: key.run_id(),
        key: key.clone(),
        controller_name: s.controller,
        outcome: outcome.to_owned(),
        stop_reason,
        reached: s.reached,
        time_s: s.time_s,
        steps: s.steps,
        rotations: s.rotations,
        max_p: s.max_p,
        max_p_scan: s.max_p_scan,
        steps_over_delta: s.steps_over_delta,
        delta: s.delta,
        final_d_m: s.final_d_m,
    })
}

/// Runs `keys` in parallel (rayon), returning the records in the order of `keys`; `progress`
/// ticks once per finished run. The records do not depend on the number of threads.
///
/// # Errors
/// The first error of [`run_one`], in key order.
pub fn run_many(
    spec: &SweepSpec,
    keys: &[RunKey],
    progress: &dyn Progress,
) -> Result<Vec<RunRecord>, SweepError> {
    progress.stage("sweep", keys.len() as u64);
    keys.par_iter()
        .map(|k| {
            let r = run_one(spec, k);
            progress.tick();
            r
        })
        .collect::<Vec<_>>()
        .into_iter()
        .collect()
}
