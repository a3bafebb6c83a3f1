//! The calibrated scenario as a TOML file.

use super::{CalibrateError, Calibration};
use crate::scenario::ScenarioConfig;

/// The calibrated scenario as a TOML file with a header saying how it was made.
pub fn calibrated_toml(
    calibration: &Calibration,
    config: &ScenarioConfig,
) -> Result<String, CalibrateError> {
    let mut head = format!(
        "# tomslam scenario `{}`, calibrated by `tomslam calibrate` from `{}`: simulator\n\
         # parameters chosen so that the per-action increments fitted from this scenario's SLAM\n\
         # data (its [collect] protocol, seed {}) match the paper's published f_i (Section IV-A)\n\
         # over p in [{}, {}]. Objective J = mean squared log error = {:.5} (RMS {:.3}), from {:.5}\n\
         # at the start, after {} evaluations ({:?}). Calibrated values:\n",
        calibration.scenario,
        calibration.base,
        calibration.options.seed,
        calibration.options.p_lo,
        config.mission.delta,
        calibration.objective,
        calibration.rms_log_error,
        calibration.start_objective,
        calibration.history.len(),
        calibration.termination,
    );
    for k in &calibration.knobs {
        head.push_str(&format!(
            "#   {} = {:.6e}  ({})\n",
            k.knob.name(),
            k.value,
            k.meaning
        ));
    }
    head.push_str("# Largest relative error of the fitted increment over p in [0.003, 0.015]:\n");
    for a in &calibration.actions {
        head.push_str(&format!(
            "#   {}: {:.1} %\n",
            a.action,
            100.0 * a.max_rel_error
        ));
    }
    head.push_str("# Each forward action driven all the way from the start, largest p before the destination:\n");
    for f in &calibration.forward {
        head.push_str(&format!("#   {}: {:.4}\n", f.action, f.max_p));
    }
    head.push_str("# Fields are those of `tomslam scenario show` (documented there).\n\n");
    Ok(head + &config.to_toml_string()?)
}
