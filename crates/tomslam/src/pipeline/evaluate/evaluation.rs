//! The evaluation: every runnable controller over the same seeds, its results and the
//! controllers left out.

use super::entries::{Candidate, Skipped};
use super::key::ControllerKey;
use crate::mission::MissionError;
use crate::mission::monte_carlo::{MonteCarloStats, monte_carlo};
use crate::pipeline::ReproduceConfig;
use crate::progress::Progress;
use crate::scenario::Scenario;
use serde::Serialize;

/// One controller's Monte Carlo results.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControllerResult {
    /// Which controller.
    pub key: ControllerKey,
    /// What the controller is.
    pub description: String,
    /// The statistics.
    pub stats: MonteCarloStats,
    /// For the DP laws: decision steps (over all runs) where the law had no admissible action
    /// and recovery acted instead; for the planner, steps where no plan was found and its
    /// fallback acted.
    pub recoveries: Option<usize>,
    /// Mean time minus the open-loop plan's time from the start (s), when both exist.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gap_to_plan_s: Option<f64>,
}

/// What the evaluation produces.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Results in list order.
    pub controllers: Vec<ControllerResult>,
    /// Controllers that could not run.
    pub skipped: Vec<Skipped>,
}

/// Runs every controller of `candidates` over the same `config.runs` seeds; skipped ones are
/// listed with their reasons.
pub fn evaluate(
    scenario: &Scenario,
    candidates: &[Candidate],
    config: &ReproduceConfig,
    progress: &dyn Progress,
) -> Result<Evaluation, MissionError> {
    let runnable = candidates.iter().filter(|c| c.is_ok()).count();
    progress.stage("monte carlo", (runnable * config.runs) as u64);
    let mut out = Evaluation {
        controllers: Vec::new(),
        skipped: Vec::new(),
    };
    for candidate in candidates {
        match candidate {
            Err(s) => out.skipped.push(s.clone()),
            Ok(entry) => {
                let stats = monte_carlo(scenario, &entry.make, config.runs, config.seed, progress)?;
                let recoveries = entry.recoveries.map(|note| count_notes(&stats, note));
                out.controllers.push(ControllerResult {
                    key: entry.key,
                    description: entry.description.clone(),
                    stats,
                    recoveries,
                    gap_to_plan_s: None,
                });
            }
        }
    }
    Ok(out)
}

/// Decision steps over all runs whose note is `note`, or ends in `: note` (a bank member's
/// law's note, [`crate::bank`]).
fn count_notes(stats: &MonteCarloStats, note: &str) -> usize {
    let suffix = format!(": {note}");
    stats
        .summaries
        .iter()
        .flat_map(|m| m.decided_by.iter())
        .filter(|(k, _)| k.as_str() == note || k.ends_with(&suffix))
        .map(|(_, n)| n)
        .sum()
}
