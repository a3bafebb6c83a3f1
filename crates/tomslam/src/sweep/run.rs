//! Running sweep runs: one at a time ([`run_one`], for an engine that schedules runs) or many
//! in parallel ([`run_many`], for a shard).

use super::spec::Variant;
use super::{RunKey, SweepError, SweepSpec};
use crate::mission::{MissionError, Outcome, RunOptions, run_mission};
use crate::progress::Progress;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::OnceLock;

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
    /// How the run ended: `reached`, `time_limit`, `controller_stopped` or `filter_diverged`
    /// (the EKF failed: its covariance stopped being one, or an innovation covariance was not
    /// positive definite; the run's numbers are unknown, so its steps, rotations and largest
    /// `p` are recorded as 0).
    pub outcome: String,
    /// The controller's reason when it stopped, or the divergence (empty otherwise).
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
/// mission fails because of the controller (an inadmissible action). A failed filter is a
/// result of the run's inputs (noise levels the EKF cannot represent), not a failure of the
/// sweep: it is recorded with the outcome `filter_diverged`.
pub fn run_one(spec: &SweepSpec, key: &RunKey) -> Result<RunRecord, SweepError> {
    let (v, c) = locate(spec, key)?;
    run_in(spec, &spec.variant(v)?, c, key)
}

/// The variant and controller positions of `key` in `spec`.
fn locate(spec: &SweepSpec, key: &RunKey) -> Result<(usize, usize), SweepError> {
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
    Ok((v, c))
}

/// Runs `key` (controller `c` of `variant`, the key's variant).
fn run_in(
    spec: &SweepSpec,
    variant: &Variant,
    c: usize,
    key: &RunKey,
) -> Result<RunRecord, SweepError> {
    let manifest = spec.manifest();
    let mut controller = variant.controllers[c].make();
    let log = match run_mission(
        &variant.scenario,
        controller.as_mut(),
        &RunOptions {
            seed: key.seed,
            record_scans: false,
            ..RunOptions::default()
        },
    ) {
        Ok(log) => log,
        Err(
            e @ (MissionError::FilterDiverged { time_s, .. }
            | MissionError::Filter { time_s, .. }
            | MissionError::Smoother { time_s, .. }),
        ) => {
            return Ok(diverged(
                &manifest.fingerprint,
                key,
                &variant.scenario,
                &e,
                time_s,
            ));
        }
        Err(source) => {
            return Err(SweepError::Run {
                key: key.to_string(),
                source,
            });
        }
    };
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

/// The record of a run whose filter diverged at `time_s`.
fn diverged(
    fingerprint: &str,
    key: &RunKey,
    scenario: &crate::scenario::Scenario,
    e: &MissionError,
    time_s: f64,
) -> RunRecord {
    RunRecord {
        fingerprint: fingerprint.to_owned(),
        run_id: key.run_id(),
        key: key.clone(),
        controller_name: key.controller.clone(),
        outcome: "filter_diverged".to_owned(),
        stop_reason: e.to_string(),
        reached: false,
        time_s,
        steps: 0,
        rotations: 0,
        max_p: 0.0,
        max_p_scan: 0.0,
        steps_over_delta: 0,
        delta: scenario.task.delta,
        final_d_m: scenario.d0_m(),
    }
}

/// Runs `keys` in parallel (rayon), returning the records in the order of `keys`; `progress`
/// ticks once per finished run. The records do not depend on the number of threads. Each
/// variant among the keys is made once, by the first of its runs to start, and shared by the
/// others.
///
/// # Errors
/// The first error of [`run_one`], in key order.
pub fn run_many(
    spec: &SweepSpec,
    keys: &[RunKey],
    progress: &dyn Progress,
) -> Result<Vec<RunRecord>, SweepError> {
    progress.stage("sweep", keys.len() as u64);
    let variants: HashMap<usize, OnceLock<Option<Variant>>> = keys
        .iter()
        .filter_map(|k| spec.manifest().variant_index(k))
        .map(|v| (v, OnceLock::new()))
        .collect();
    keys.par_iter()
        .map(|k| {
            let r = locate(spec, k).and_then(|(v, c)| {
                match variants
                    .get(&v)
                    .and_then(|cell| cell.get_or_init(|| spec.variant(v).ok()).as_ref())
                {
                    Some(variant) => run_in(spec, variant, c, k),
                    // Not made: make it again for its error.
                    None => run_in(spec, &spec.variant(v)?, c, k),
                }
            });
            progress.tick();
            r
        })
        .collect::<Vec<_>>()
        .into_iter()
        .collect()
}
