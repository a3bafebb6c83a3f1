//! Monte Carlo evaluation of a controller: the same mission over many noise seeds, in
//! parallel, with results identical for any number of threads (each run's seed depends only on
//! its index).

use super::{MissionError, MissionSummary, RunOptions, run_mission};
use crate::control::Controller;
use crate::progress::Progress;
use crate::scenario::Scenario;
use rayon::prelude::*;
use serde::Serialize;

/// Statistics of one controller over a set of seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MonteCarloStats {
    /// Controller name.
    pub controller: String,
    /// Runs made.
    pub runs: usize,
    /// Runs that reached the destination.
    pub reached: usize,
    /// Runs that did not (time limit or controller stopped).
    pub failures: usize,
    /// Mean time to the destination over the runs that reached it (s).
    pub time_mean_s: f64,
    /// Sample standard deviation of that time (s).
    pub time_std_s: f64,
    /// Shortest time (s).
    pub time_min_s: f64,
    /// Longest time (s).
    pub time_max_s: f64,
    /// Share of decision steps, over all runs, with `p_k > δ`.
    pub share_steps_over_delta: f64,
    /// Largest `p_k` at any decision step of any run.
    pub max_p: f64,
    /// Largest `p` at any scan of any run.
    pub max_p_scan: f64,
    /// Mean number of rotations per run.
    pub rotations_mean: f64,
    /// Per-run summaries, in seed order.
    pub summaries: Vec<MissionSummary>,
}

impl MonteCarloStats {
    /// The mean per run of a count in the runs' summaries (backward drives, say); 0 with no
    /// runs.
    pub fn per_run(&self, count: impl Fn(&MissionSummary) -> usize) -> f64 {
        if self.summaries.is_empty() {
            return 0.0;
        }
        self.summaries.iter().map(count).sum::<usize>() as f64 / self.summaries.len() as f64
    }
}

/// Seeds used for run `i` of a Monte Carlo evaluation with base seed `base`.
pub fn seed_of(base: u64, i: usize) -> u64 {
    base.wrapping_add(i as u64)
}

/// Runs `make()`'s controller over `runs` seeds `seed_of(base_seed, i)`; `progress` ticks once
/// per finished run.
pub fn monte_carlo<F>(
    scenario: &Scenario,
    make: F,
    runs: usize,
    base_seed: u64,
    progress: &dyn Progress,
) -> Result<MonteCarloStats, MissionError>
where
    F: Fn() -> Box<dyn Controller> + Sync,
{
    let summaries: Vec<Result<MissionSummary, MissionError>> = (0..runs)
        .into_par_iter()
        .map(|i| {
            let mut c = make();
            let log = run_mission(
                scenario,
                c.as_mut(),
                &RunOptions {
                    seed: seed_of(base_seed, i),
                    record_scans: false,
                    ..RunOptions::default()
                },
            )?;
            progress.tick();
            Ok(log.summary)
        })
        .collect();
    let summaries: Vec<MissionSummary> = summaries.into_iter().collect::<Result<_, _>>()?;
    Ok(stats(&summaries))
}

/// Statistics of a set of run summaries.
pub fn stats(summaries: &[MissionSummary]) -> MonteCarloStats {
    let times: Vec<f64> = summaries
        .iter()
        .filter(|s| s.reached)
        .map(|s| s.time_s)
        .collect();
    let n = times.len();
    let mean = if n > 0 {
        times.iter().sum::<f64>() / n as f64
    } else {
        f64::NAN
    };
    let std = if n > 1 {
        (times.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    } else {
        0.0
    };
    let steps: usize = summaries.iter().map(|s| s.steps + 1).sum();
    let over: usize = summaries.iter().map(|s| s.steps_over_delta).sum();
    MonteCarloStats {
        controller: summaries
            .first()
            .map(|s| s.controller.clone())
            .unwrap_or_default(),
        runs: summaries.len(),
        reached: n,
        failures: summaries.len() - n,
        time_mean_s: mean,
        time_std_s: std,
        time_min_s: times.iter().copied().fold(f64::INFINITY, f64::min),
        time_max_s: times.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        share_steps_over_delta: if steps > 0 {
            over as f64 / steps as f64
        } else {
            0.0
        },
        max_p: summaries.iter().map(|s| s.max_p).fold(0.0, f64::max),
        max_p_scan: summaries.iter().map(|s| s.max_p_scan).fold(0.0, f64::max),
        rotations_mean: if summaries.is_empty() {
            0.0
        } else {
            summaries.iter().map(|s| s.rotations as f64).sum::<f64>() / summaries.len() as f64
        },
        summaries: summaries.to_vec(),
    }
}
