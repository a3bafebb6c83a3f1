//! The excursion-rule sweep on the training seeds, with its measured margin, and its pick.

use super::sweep::on_training_seeds;
use crate::mission::MissionError;
use crate::pipeline::ReproduceConfig;
use crate::plan::excursion::{Excursion, ExcursionSetting, grid as excursion_grid};
use crate::plan::margin::{MeasuredMargin, measure_margin};
use crate::progress::Progress;
use crate::scenario::Scenario;
use serde::Serialize;
use std::sync::Arc;

/// One setting of the excursion-rule sweep and what it measured on the training seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExcursionEntry {
    /// The rule.
    pub setting: ExcursionSetting,
    /// Mean time over the runs that reached (s).
    pub time_mean_s: f64,
    /// Runs that did not reach.
    pub failures: usize,
    /// Share of decision steps with `p > δ`.
    pub share_steps_over_delta: f64,
}

/// The excursion-rule sweep over [`excursion_grid`], `config.runs` seeds each from the
/// training seeds [`ReproduceConfig::sweep_training_seed`], like the hysteresis sweep, with
/// the margin [`ReproduceConfig::excursion_margin`] or, by default, the margin measured on the
/// same training seeds ([`measure_margin`], returned with the sweep).
pub fn excursion_sweep_stage(
    scenario: &Scenario,
    config: &ReproduceConfig,
    progress: &dyn Progress,
) -> Result<(Option<MeasuredMargin>, Vec<ExcursionEntry>), MissionError> {
    let shared = Arc::new(scenario.clone());
    let grid = excursion_grid(&scenario.actions);
    let measured = match config.excursion_margin {
        None if !grid.is_empty() => Some(measure_margin(
            scenario,
            &grid,
            config.sweep_training_seed(),
            config.runs,
        )?),
        _ => None,
    };
    let margin = config
        .excursion_margin
        .or(measured.as_ref().map(|m| m.margin))
        .unwrap_or(crate::plan::DEFAULT_MARGIN);
    let rules: Vec<Excursion> = grid
        .into_iter()
        .filter_map(|s| Excursion::new(shared.clone(), ExcursionSetting { margin, ..s }).ok())
        .collect();
    progress.stage("excursion sweep", (rules.len() * config.runs) as u64);
    let mut out = Vec::with_capacity(rules.len());
    for rule in rules {
        let stats = on_training_seeds(scenario, config, &rule, progress)?;
        out.push(ExcursionEntry {
            setting: rule.setting().clone(),
            time_mean_s: stats.time_mean_s,
            failures: stats.failures,
            share_steps_over_delta: stats.share_steps_over_delta,
        });
    }
    Ok((measured, out))
}

/// The fastest excursion rule that reached on every training seed with no decision step over
/// `δ`.
pub fn best_of_excursions(sweep: &[ExcursionEntry]) -> Option<&ExcursionEntry> {
    sweep
        .iter()
        .filter(|e| e.failures == 0 && e.share_steps_over_delta == 0.0)
        .min_by(|a, b| a.time_mean_s.total_cmp(&b.time_mean_s))
}
