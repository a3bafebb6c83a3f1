//! The open-loop plan executed in SLAM: the same action sequence run as a script in the closed
//! loop over many seeds, and the error bound it realises at each decision step beside the one
//! predicted.

use crate::control::Script;
use crate::mission::monte_carlo::seed_of;
use crate::mission::{MissionError, RunOptions, run_mission};
use crate::progress::Progress;
use crate::scenario::Scenario;
use rayon::prelude::*;
use serde::Serialize;

/// What SLAM realised for a plan over `runs` seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Realisation {
    /// Seeds run.
    pub runs: usize,
    /// Runs that reached the destination.
    pub reached: usize,
    /// Per decision step: mean, min and max of `p` over the runs that got that far (a run that
    /// stops early, at the time limit or when the script ends, contributes its steps so far).
    pub p_mean_min_max: Vec<[f64; 3]>,
    /// Largest `p` at any decision step of any run.
    pub max_p: Option<f64>,
    /// Decision steps (over all runs) with `p > δ`.
    pub steps_over_delta: usize,
}

/// Runs `actions` (scenario action indices) open loop over the seeds `seed_of(seed, i)`,
/// `i < runs`, in parallel (same result for any thread count); `progress` ticks per run.
pub fn realise(
    scenario: &Scenario,
    actions: &[usize],
    runs: usize,
    seed: u64,
    progress: &dyn Progress,
) -> Result<Realisation, MissionError> {
    progress.stage("SLAM runs", runs as u64);
    let script = Script::from_indices("plan (open loop)", actions);
    let logs: Vec<Result<(bool, Vec<f64>), MissionError>> = (0..runs)
        .into_par_iter()
        .map(|i| {
            let mut c = script.clone();
            let options = RunOptions {
                seed: seed_of(seed, i),
                record_scans: false,
                ..RunOptions::default()
            };
            let log = run_mission(scenario, &mut c, &options)?;
            progress.tick();
            Ok((log.summary.reached, log.steps.iter().map(|s| s.p).collect()))
        })
        .collect();
    let mut per_run = Vec::with_capacity(runs);
    let mut reached = 0;
    for l in logs {
        let (ok, p) = l?;
        reached += usize::from(ok);
        per_run.push(p);
    }
    let steps = per_run.iter().map(Vec::len).max().unwrap_or(0);
    let p_mean_min_max = (0..steps)
        .map(|k| {
            let c: Vec<f64> = per_run.iter().filter_map(|r| r.get(k).copied()).collect();
            let mean = c.iter().sum::<f64>() / c.len().max(1) as f64;
            let min = c.iter().copied().fold(f64::INFINITY, f64::min);
            let max = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            [mean, min, max]
        })
        .collect();
    let delta = scenario.task.delta;
    Ok(Realisation {
        runs,
        reached,
        p_mean_min_max,
        max_p: per_run.iter().flatten().copied().reduce(f64::max),
        steps_over_delta: per_run.iter().flatten().filter(|&&p| p > delta).count(),
    })
}
