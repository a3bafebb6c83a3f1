//! The hysteresis sweep over speed and thresholds on the training seeds, and its picks.

use crate::action::{Action, Motion};
use crate::control::{Controller, Hysteresis};
use crate::mission::MissionError;
use crate::mission::monte_carlo::{MonteCarloStats, monte_carlo};
use crate::pipeline::ReproduceConfig;
use crate::progress::Progress;
use crate::scenario::Scenario;
use serde::Serialize;

/// One configuration of the hysteresis sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepEntry {
    /// Driving speed (m/s).
    pub speed_m_per_s: f64,
    /// Turn back above this `p`.
    pub upper: f64,
    /// Turn forward again at this `p`.
    pub lower: f64,
    /// Mean time over the runs that reached (s).
    pub time_mean_s: f64,
    /// Runs that did not reach.
    pub failures: usize,
    /// Share of decision steps with `p > δ`.
    pub share_steps_over_delta: f64,
}

/// Speeds with both a forward and a backward action, in increasing order.
pub fn sweep_speeds(actions: &[Action]) -> Vec<f64> {
    let mut v: Vec<f64> = actions
        .iter()
        .filter_map(|a| match a.motion {
            Motion::Forward { speed_m_per_s } => Some(speed_m_per_s),
            _ => None,
        })
        .filter(|s| {
            actions.iter().any(|b| {
                matches!(b.motion, Motion::Backward { speed_m_per_s } if (speed_m_per_s - s).abs() < 1e-9)
            })
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// `controller`'s Monte Carlo on the sweeps' training seeds
/// ([`ReproduceConfig::sweep_training_seed`], `config.runs` of them).
pub(super) fn on_training_seeds<C: Controller + Clone + Sync + 'static>(
    scenario: &Scenario,
    config: &ReproduceConfig,
    controller: &C,
    progress: &dyn Progress,
) -> Result<MonteCarloStats, MissionError> {
    let make = || -> Box<dyn Controller> { Box::new(controller.clone()) };
    monte_carlo(
        scenario,
        make,
        config.runs,
        config.sweep_training_seed(),
        progress,
    )
}

/// The hysteresis sweep over speed × upper threshold × lower threshold (each lower one under
/// its upper one), `config.runs` seeds each from [`ReproduceConfig::sweep_training_seed`]
/// (training seeds, apart from the evaluation seeds); empty when the scenario has no
/// forward/backward pair of equal speed or no rotation.
pub fn sweep_stage(
    scenario: &Scenario,
    config: &ReproduceConfig,
    progress: &dyn Progress,
) -> Result<Vec<SweepEntry>, MissionError> {
    let delta = scenario.task.delta;
    // To 1e-9, so that 0.9 δ prints as 0.0135, not 0.013499999999999998.
    let at = |fraction: f64| (fraction * delta * 1e9).round() / 1e9;
    let thresholds: Vec<(f64, f64)> = config
        .sweep_upper_fractions
        .iter()
        .flat_map(|&u| {
            config
                .sweep_lower_fractions
                .iter()
                .filter(move |&&l| l < u)
                .map(move |&l| (at(u), at(l)))
        })
        .collect();
    let settings: Vec<Hysteresis> = sweep_speeds(&scenario.actions)
        .into_iter()
        .flat_map(|v| {
            thresholds
                .iter()
                .map(move |&(upper, lower)| (v, upper, lower))
        })
        .filter_map(|(v, upper, lower)| Hysteresis::new(&scenario.actions, v, upper, lower).ok())
        .collect();
    progress.stage("sweep", (settings.len() * config.runs) as u64);
    let mut sweep = Vec::with_capacity(settings.len());
    for h in settings {
        let stats = on_training_seeds(scenario, config, &h, progress)?;
        sweep.push(SweepEntry {
            speed_m_per_s: h.speed_m_per_s,
            upper: h.upper,
            lower: h.lower,
            time_mean_s: stats.time_mean_s,
            failures: stats.failures,
            share_steps_over_delta: stats.share_steps_over_delta,
        });
    }
    Ok(sweep)
}

/// The fastest sweep setting that reached on every seed with no decision step over `δ`.
pub fn best_of_sweep(sweep: &[SweepEntry]) -> Option<&SweepEntry> {
    sweep
        .iter()
        .filter(|e| e.failures == 0 && e.share_steps_over_delta == 0.0)
        .min_by(|a, b| a.time_mean_s.total_cmp(&b.time_mean_s))
}

/// The fastest sweep setting regardless of `δ`, fewest failures first.
pub fn fastest_of_sweep(sweep: &[SweepEntry]) -> Option<&SweepEntry> {
    sweep.iter().min_by(|a, b| {
        a.failures
            .cmp(&b.failures)
            .then(a.time_mean_s.total_cmp(&b.time_mean_s))
    })
}
