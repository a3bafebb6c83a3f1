//! The output folder of a plan: the per-step prediction against the realised p as
//! `plan.csv`, the summary as `plan.json` and, when there is a plan, its figure as
//! `plan.{png,svg}`.

use super::plot::plan::PlanFigure;
use super::{ReportError, write_atomic};
use crate::scenario::Scenario;
use crate::study::plan::PlanStudy;
use std::path::{Path, PathBuf};

/// Writes the folder of a plan on `scenario` into `dir`; returns the files written.
///
/// # Errors
/// [`ReportError`] naming the file that could not be formatted or written.
pub fn write_plan(
    study: &PlanStudy,
    scenario: &Scenario,
    dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let csv = dir.join("plan.csv");
    let bytes = study
        .csv()
        .map_err(|e| ReportError::Format(format!("plan.csv: {e}")))?;
    write_atomic(&csv, &bytes)?;
    let json = dir.join("plan.json");
    let text = serde_json::to_string_pretty(&study.summary(scenario))
        .map_err(|e| ReportError::Format(format!("plan.json: {e}")))?;
    write_atomic(&json, text.as_bytes())?;
    let mut files = vec![csv, json];
    if let Some(fig) = PlanFigure::of_study(study, scenario) {
        files.extend(super::plot::save(&fig, &dir.join("plan"))?);
    }
    Ok(files)
}
