//! The planner on scenario variants (robust, not knife-edge): the corridor with its
//! beacon-recess fins 10 % deeper and 10 % shallower, odometry noise ×0.8 and ×1.2 (standard
//! deviations), no fins at all, and a corridor with a 20° bend half way. On each, the
//! hysteresis sweep picks its best setting within `δ` on training seeds of its own, and the
//! receding-horizon planner and that setting run over the same evaluation seeds; the planner
//! should never exceed `δ` at a decision step and be at least as fast as the best fixed-speed
//! hysteresis that keeps `p ≤ δ` on every seed.

use crate::mission::MissionError;
use crate::mission::monte_carlo::MonteCarloStats;
use crate::pipeline::evaluate::{Candidate, ControllerKey, best_of_sweep, evaluate, sweep_stage};
use crate::pipeline::{ReproduceConfig, plan::planner};
use crate::progress::Progress;
use crate::scenario::Scenario;
use crate::scenario::edit::{bend, scale_fins, scale_noise, without_fins};
use serde::Serialize;

/// The variants, named.
pub fn variants(base: &Scenario) -> Vec<(String, Scenario)> {
    vec![
        ("fins 10 % deeper".to_owned(), scale_fins(base, 1.1)),
        ("fins 10 % shallower".to_owned(), scale_fins(base, 0.9)),
        ("odometry noise ×0.8".to_owned(), scale_noise(base, 0.8)),
        ("odometry noise ×1.2".to_owned(), scale_noise(base, 1.2)),
        ("no fins".to_owned(), without_fins(base)),
        (
            "bend of 20° at 13 m".to_owned(),
            bend(base, 13.0, 20f64.to_radians()),
        ),
    ]
}

/// The planner and the best safe hysteresis on one variant.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VariantResult {
    /// The variant.
    pub variant: String,
    /// The planner's statistics.
    pub planner: Option<MonteCarloStats>,
    /// Why the planner did not run, if it did not.
    pub planner_skipped: Option<String>,
    /// The fastest hysteresis setting that reached on every seed within `δ`: description.
    pub best_hysteresis: Option<String>,
    /// Its mean time on the evaluation seeds (s; the sweep picks it on training seeds of its
    /// own, [`ReproduceConfig::sweep_training_seed`]).
    pub best_hysteresis_time_s: Option<f64>,
    /// Its statistics on the evaluation seeds, beside the planner's.
    pub best_hysteresis_evaluated: Option<MonteCarloStats>,
    /// Whether the planner met the bar: every seed reached, no step over `δ`, no slower than
    /// the best safe hysteresis (or there is none).
    pub planner_holds: bool,
}

/// Evaluates the planner against the hysteresis sweep on every variant of `base`.
pub fn evaluate_variants(
    base: &Scenario,
    config: &ReproduceConfig,
    progress: &dyn Progress,
) -> Result<Vec<VariantResult>, MissionError> {
    variants(base)
        .into_iter()
        .map(|(name, s)| evaluate_variant(name, &s, config, progress))
        .collect()
}

fn evaluate_variant(
    variant: String,
    s: &Scenario,
    config: &ReproduceConfig,
    progress: &dyn Progress,
) -> Result<VariantResult, MissionError> {
    let sweep = sweep_stage(s, config, progress)?;
    let best = best_of_sweep(&sweep).cloned();
    let candidate: Candidate = match planner(s, config) {
        Ok(p) => Ok(crate::pipeline::evaluate::ControllerEntry {
            key: ControllerKey::Planner,
            description: "planner".to_owned(),
            recoveries: Some(crate::plan::FALLBACK),
            timing: None,
            make: Box::new(move || Box::new(p.clone())),
        }),
        Err(reason) => Err(crate::pipeline::evaluate::Skipped {
            key: ControllerKey::Planner,
            reason,
        }),
    };
    // The sweep picked its setting on its training seeds; it runs again here on the
    // evaluation seeds, beside the planner.
    let hysteresis: Candidate = match &best {
        Some(b) => crate::pipeline::evaluate::hysteresis_entry(
            ControllerKey::BestHysteresis,
            &s.actions,
            (b.speed_m_per_s, b.upper, b.lower),
            "best of the hysteresis sweep within δ".to_owned(),
        ),
        None => Err(crate::pipeline::evaluate::Skipped {
            key: ControllerKey::BestHysteresis,
            reason: "no setting of the sweep stayed within δ".to_owned(),
        }),
    };
    let evaluation = evaluate(s, &[candidate, hysteresis], config, progress)?;
    let of = |k: ControllerKey| {
        evaluation
            .controllers
            .iter()
            .find(|c| c.key == k)
            .map(|c| c.stats.clone())
    };
    let planner = of(ControllerKey::Planner);
    let hysteresis = of(ControllerKey::BestHysteresis);
    let planner_holds = planner.as_ref().is_some_and(|p| {
        p.failures == 0
            && p.share_steps_over_delta == 0.0
            && hysteresis
                .as_ref()
                .is_none_or(|b| p.time_mean_s <= b.time_mean_s + 1e-9)
    });
    Ok(VariantResult {
        variant,
        planner,
        planner_skipped: evaluation
            .skipped
            .iter()
            .find(|k| k.key == ControllerKey::Planner)
            .map(|k| k.reason.clone()),
        best_hysteresis: best.as_ref().map(|b| {
            format!(
                "{} cm/s, rotate back above {:.4}, forward again at {:.4}",
                b.speed_m_per_s * 100.0,
                b.upper,
                b.lower
            )
        }),
        best_hysteresis_time_s: hysteresis.as_ref().map(|h| h.time_mean_s),
        best_hysteresis_evaluated: hysteresis,
        planner_holds,
    })
}
