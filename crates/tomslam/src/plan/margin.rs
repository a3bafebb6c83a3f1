//! The excursion rules' margin from measured prediction errors.
//!
//! The excursion rule ([`super::excursion`]) drives on while the filter's own one-step
//! prediction keeps `p ≤ δ − margin`. The prediction is noise-free; the realised `p` after the
//! step differs from it because the filter's covariance depends on its estimates, which the
//! noise moves. The margin is there to absorb that difference, so it is measured rather than
//! guessed: [`measure_margin`] runs excursion rules with no margin on training seeds, records
//! at every forward step the *excess* `p_realised − p_predicted`, and takes the largest,
//! rounded up to a multiple of [`MARGIN_QUANTUM`].

use super::excursion::{Excursion, ExcursionSetting};
use super::predict::{PlanState, PriorMap};
use crate::action::Motion;
use crate::control::Controller;
use crate::mission::{Continuation, MissionError, RunOptions};
use crate::scenario::Scenario;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::Arc;

/// The measured margin is a multiple of this (`1 / QUANTA_PER_UNIT`).
pub const MARGIN_QUANTUM: f64 = 1e-5;

/// `1 / MARGIN_QUANTUM`: dividing a whole number of quanta by it gives the decimal margin
/// exactly as written (`12 / 1e5` is the double nearest `0.00012`).
const QUANTA_PER_UNIT: f64 = 1e5;

/// Most decision steps of one measured run (a `paper` mission takes 40–160).
const MAX_DECISIONS: usize = 1000;

/// What [`measure_margin`] found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MeasuredMargin {
    /// The margin: `max_excess` rounded up to a multiple of [`MARGIN_QUANTUM`] (0 if no step
    /// exceeded its prediction).
    pub margin: f64,
    /// The largest excess `p_realised − p_predicted` over every forward step measured.
    pub max_excess: f64,
    /// Forward steps measured.
    pub steps: usize,
    /// Runs measured (rules × seeds).
    pub runs: usize,
    /// First seed of the runs (each rule ran on `seeds` consecutive seeds from it).
    pub first_seed: u64,
    /// Seeds per rule.
    pub seeds: usize,
}

/// The excess `p_realised − p_predicted` at every forward step of `rule` in the mission of
/// `seed` (the run [`crate::mission::run_mission`] makes with that seed), the prediction
/// being [`PlanState::after`] from the filter at the decision step (the scenario's beacons as a
/// prior map, as the rule predicts).
///
/// # Errors
/// The mission's, if the filter fails or the rule answers an action it may not take.
pub fn one_step_excess(
    scenario: &Scenario,
    rule: &Excursion,
    seed: u64,
) -> Result<Vec<f64>, MissionError> {
    let options = RunOptions {
        seed,
        record_scans: false,
        ..RunOptions::default()
    };
    let mut run = Continuation::start(scenario, &options)?;
    let mut rule = rule.clone();
    rule.reset();
    let mut out = Vec::new();
    for _ in 0..MAX_DECISIONS {
        if run.d_m() <= super::D_REACHED_M {
            break;
        }
        let Ok(a) = run.decide(&mut rule)? else {
            break;
        };
        let forward = matches!(scenario.actions[a].motion, Motion::Forward { .. });
        let predicted = forward
            .then(|| {
                PlanState::of_continuation(&run)
                    .after(scenario, a, PriorMap::Scenario)
                    .map(|next| next.p(scenario))
            })
            .transpose()
            .map_err(|source| MissionError::Filter {
                time_s: run.time_s(),
                source,
            })?;
        if !run.step(a)? {
            break;
        }
        if let Some(p) = predicted {
            out.push(run.p() - p);
        }
    }
    Ok(out)
}

/// The margin measured with every rule of `rules` (their own margins replaced by 0) on `seeds`
/// consecutive seeds from `first_seed` (see the module doc). Rules that are not the
/// scenario's are left out.
///
/// # Errors
/// The first failing run's, in rule and seed order.
pub fn measure_margin(
    scenario: &Scenario,
    rules: &[ExcursionSetting],
    first_seed: u64,
    seeds: usize,
) -> Result<MeasuredMargin, MissionError> {
    let shared = Arc::new(scenario.clone());
    let rules: Vec<Excursion> = rules
        .iter()
        .filter_map(|r| {
            let setting = ExcursionSetting {
                margin: 0.0,
                ..r.clone()
            };
            Excursion::new(shared.clone(), setting).ok()
        })
        .collect();
    let jobs: Vec<(usize, u64)> = (0..rules.len())
        .flat_map(|i| (0..seeds as u64).map(move |k| (i, first_seed.wrapping_add(k))))
        .collect();
    let excess: Vec<Vec<f64>> = jobs
        .par_iter()
        .map(|&(i, seed)| one_step_excess(scenario, &rules[i], seed))
        .collect::<Result<_, _>>()?;
    let steps = excess.iter().map(Vec::len).sum();
    let max_excess = excess.iter().flatten().copied().fold(0.0, f64::max);
    Ok(MeasuredMargin {
        margin: (max_excess * QUANTA_PER_UNIT).ceil() / QUANTA_PER_UNIT,
        max_excess,
        steps,
        runs: jobs.len(),
        first_seed,
        seeds,
    })
}
