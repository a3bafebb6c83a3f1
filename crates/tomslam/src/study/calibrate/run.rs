//! The calibration run: the options checked, the Nelder–Mead search over the knobs, and the
//! result with every evaluation.

use super::knobs::{Knob, candidate};
use super::objective::forward_passes;
use super::objective::{
    collect_and_fit, forward_penalty, law_penalty, match_model, objective_of, paper_maps,
};
use super::search::{Search, search};
use super::{CalibrateError, CalibrateOptions, Calibration, KnobValue, Termination};
use crate::progress::Progress;
use crate::scenario::ScenarioConfig;
use crate::scenario::edit::has_fin_walls;

fn check_options(base: &ScenarioConfig, o: &CalibrateOptions) -> Result<(), CalibrateError> {
    let bad = |field, value: String, reason: &str| CalibrateError::Option {
        field,
        value,
        reason: reason.to_owned(),
    };
    if o.knobs.is_empty() {
        return Err(bad("knobs", "[]".to_owned(), "give at least one knob"));
    }
    for (i, k) in o.knobs.iter().enumerate() {
        if o.knobs[..i].contains(k) {
            return Err(bad("knobs", k.name().to_owned(), "each knob at most once"));
        }
        if *k == Knob::FinDepthScale && !has_fin_walls(&base.world.walls) {
            return Err(bad(
                "knobs",
                k.name().to_owned(),
                "the base scenario has no fins (walls shorter than 1 m) to scale",
            ));
        }
    }
    if o.max_evals < o.knobs.len() + 1 || o.max_evals > 100_000 {
        return Err(bad(
            "max_evals",
            o.max_evals.to_string(),
            &format!(
                "must be between {} (the first simplex of {} knobs) and 100000",
                o.knobs.len() + 1,
                o.knobs.len()
            ),
        ));
    }
    // The base scenario first, so that a bad δ is named as its field, not as `p_lo`'s bound.
    base.validate()?;
    let delta = base.mission.delta;
    if !(o.p_lo.is_finite() && o.p_lo > 0.0 && o.p_lo < delta) {
        return Err(bad(
            "p_lo",
            o.p_lo.to_string(),
            &format!("must be in (0, δ = {delta})"),
        ));
    }
    if !(2..=1000).contains(&o.n_grid) {
        return Err(bad(
            "n_grid",
            o.n_grid.to_string(),
            "must be between 2 and 1000",
        ));
    }
    if !(o.sd_tolerance.is_finite() && o.sd_tolerance > 0.0) {
        return Err(bad(
            "sd_tolerance",
            o.sd_tolerance.to_string(),
            "must be a positive number",
        ));
    }
    if !(o.forward_margin.is_finite() && (0.0..=10.0).contains(&o.forward_margin)) {
        return Err(bad(
            "forward_margin",
            o.forward_margin.to_string(),
            "must be in [0, 10] (0: no forward-pass term)",
        ));
    }
    if !(o.law_margin.is_finite() && (0.0..=10.0).contains(&o.law_margin)) {
        return Err(bad(
            "law_margin",
            o.law_margin.to_string(),
            "must be in [0, 10] (0: no progress-ratio term)",
        ));
    }
    if o.name.trim().is_empty() {
        return Err(bad("name", "\"\"".to_owned(), "give the scenario a name"));
    }
    Ok(())
}

/// Calibrates `base` (see the module docs); returns the result and the calibrated config.
/// `progress` ticks once per evaluation (at most `max_evals`).
pub fn calibrate(
    base: &ScenarioConfig,
    options: &CalibrateOptions,
    progress: &dyn Progress,
) -> Result<(Calibration, ScenarioConfig), CalibrateError> {
    check_options(base, options)?;
    if paper_maps(&base.validate()?).is_empty() {
        return Err(CalibrateError::NoPaperActions);
    }
    let Search {
        start,
        best,
        converged,
        history,
    } = search(base, options, progress)?;
    let config = candidate(base, &options.knobs, &best, &options.name)?;
    let checked = config.validate()?;
    let model =
        collect_and_fit(&checked, options.seed)?.map_err(CalibrateError::NoFeasibleCandidate)?;
    let (actions, ratio) = match_model(&checked, &model, options.p_lo, options.n_grid);
    let forward = forward_passes(&checked, options.seed)?;
    let fit_j = objective_of(&actions);
    let j = fit_j
        + if options.forward_margin > 0.0 {
            forward_penalty(&forward, checked.task.delta, options.forward_margin)
        } else {
            0.0
        }
        + if options.law_margin > 0.0 {
            law_penalty(ratio, options.law_margin)
        } else {
            0.0
        };
    let calibration = Calibration {
        scenario: options.name.clone(),
        base: base.name.clone(),
        options: options.clone(),
        knobs: options
            .knobs
            .iter()
            .zip(start.iter().zip(&best))
            .map(|(k, (&s, &v))| KnobValue {
                knob: *k,
                meaning: k.meaning().to_owned(),
                start: s,
                value: v,
                bounds: k.bounds(),
            })
            .collect(),
        start_objective: history.first().map_or(f64::NAN, |e| e.objective),
        objective: j,
        rms_log_error: fit_j.sqrt(),
        termination: if converged {
            Termination::Converged
        } else {
            Termination::MaxEvaluations
        },
        actions,
        progress_ratio: ratio,
        forward,
        history,
    };
    Ok((calibration, config))
}
