//! The output folder of a solve: the control law as `control_law.csv`, its summary as
//! `summary.json`, and the value function and policy as `value.{png,svg}` and
//! `policy.{png,svg}`.

use super::plot::heatmap::{law_heatmaps, write_heatmap};
use super::{ReportError, write_atomic};
use crate::dp::ControlLaw;
use crate::dp::summary::SolveSummary;
use std::path::{Path, PathBuf};

/// Writes the folder of a solve into `dir`; returns the files written.
///
/// # Errors
/// [`ReportError`] naming the file that could not be formatted or written.
pub fn write_solve(
    law: &ControlLaw,
    summary: &SolveSummary,
    dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let csv = dir.join("control_law.csv");
    let mut bytes = Vec::new();
    law.write_csv(&mut bytes)
        .map_err(|e| ReportError::Format(format!("control_law.csv: {e}")))?;
    write_atomic(&csv, &bytes)?;
    let json = dir.join("summary.json");
    let text = serde_json::to_string_pretty(summary)
        .map_err(|e| ReportError::Format(format!("summary.json: {e}")))?;
    write_atomic(&json, text.as_bytes())?;
    let (value, policy) = law_heatmaps(law, &format!("{} solver", summary.solver));
    write_heatmap(&dir.join("value"), &value, None)?;
    write_heatmap(&dir.join("policy"), &policy, Some(law.action_names()))?;
    let mut files = vec![csv, json];
    for stem in ["value", "policy"] {
        files.push(dir.join(format!("{stem}.png")));
        files.push(dir.join(format!("{stem}.svg")));
    }
    Ok(files)
}
