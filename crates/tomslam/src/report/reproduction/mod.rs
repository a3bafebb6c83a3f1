//! The reproduction report: `results.json`, `report.md`, a self-contained `report.html`
//! (figures inlined, no network) and the figures as PNG and SVG.
//!
//! `report.html` inlines each figure as SVG, except those whose SVG is larger than
//! [`INLINE_SVG_MAX_BYTES`] and than their PNG in base64 — the Fig. 2 heatmaps, one
//! rectangle per grid cell — which it inlines as that PNG in a data URI, so the page stays
//! small and opens fast.
//!
//! Both text reports are rendered from one [`Block`] list, so they say the same thing; every
//! number in the prose comes from the results of the run.

mod block;
mod differences;
mod figures;
mod render;
mod sections;
mod tables;

pub use block::Block;
pub use differences::turn_back_item;
pub use figures::{prediction_figure, trajectory_figure};
pub use render::{INLINE_SVG_MAX_BYTES, figure_html, to_html, to_markdown};

use super::{ReportError, write_atomic};
use crate::pipeline::{ReproduceArtefacts, ReproduceResults, Timings};
use crate::scenario::Scenario;
use differences::differences_section;
use figures::write_figures;
use sections::{
    dp_section, figures_section, fit_section, planner_section, results_section, scenario_section,
    sweep_section,
};
use std::path::{Path, PathBuf};

/// The report's content; `timings` are the planner's wall-clock times of this run.
pub fn blocks(scenario: &Scenario, r: &ReproduceResults, timings: &Timings) -> Vec<Block> {
    let mut b = vec![
        Block::Heading(
            1,
            format!(
                "tomslam: time-optimal motion control in SLAM — scenario `{}`",
                r.scenario
            ),
        ),
        Block::Para(format!(
            "Huang, Wang & Dissanayake's method end to end: EKF-SLAM data → per-action error-growth models p_k+1 = p_k + α|p_k|^β → minimal-time dynamic program → the control law u*(p, d) inside SLAM, against the paper's heuristic and stronger baselines, over {} noise seeds (base seed {}){}.",
            r.config.runs,
            r.config.seed,
            if r.config.quick {
                ", quick mode (small data, grid and seed count)"
            } else {
                ""
            }
        )),
    ];
    results_section(&mut b, r);
    planner_section(&mut b, r, timings);
    figures_section(&mut b, r);
    fit_section(&mut b, scenario, r);
    dp_section(&mut b, r);
    sweep_section(&mut b, r);
    scenario_section(&mut b, scenario);
    differences_section(&mut b, scenario, r);
    b
}

/// Writes every figure and report into `dir` (which must exist). Returns the files written.
pub fn write_report(
    scenario: &Scenario,
    results: &ReproduceResults,
    artefacts: &ReproduceArtefacts,
    dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut files = write_data(results, artefacts, dir)?;
    files.extend(write_figures(scenario, results, artefacts, dir)?);
    let blocks = blocks(scenario, results, &artefacts.timings);
    let md_path = dir.join("report.md");
    write_atomic(&md_path, to_markdown(&blocks).as_bytes())?;
    files.push(md_path);
    let html = to_html(
        &blocks,
        &format!("tomslam reproduction — {}", results.scenario),
        &|stem| figure_html(dir, stem),
    );
    let html_path = dir.join("report.html");
    write_atomic(&html_path, html.as_bytes())?;
    files.push(html_path);
    Ok(files)
}

/// `results.json`, `model.json`, `data.csv` and the recorded runs' step logs.
fn write_data(
    results: &ReproduceResults,
    artefacts: &ReproduceArtefacts,
    dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let json =
        serde_json::to_vec_pretty(results).map_err(|e| ReportError::Format(e.to_string()))?;
    let data = crate::collect::transitions_csv(&artefacts.data)
        .map_err(|e| ReportError::Format(e.to_string()))?;
    let mut outputs = vec![
        ("results.json".to_owned(), json),
        (
            "model.json".to_owned(),
            artefacts.fitted.model.to_json().into_bytes(),
        ),
        ("data.csv".to_owned(), data),
        (
            "timings.json".to_owned(),
            serde_json::to_vec_pretty(&artefacts.timings)
                .map_err(|e| ReportError::Format(e.to_string()))?,
        ),
    ];
    for (key, log) in &artefacts.runs {
        let name = key.to_string();
        outputs.push((
            format!("{name}_steps.csv"),
            super::mission::steps_csv(&log.steps)?,
        ));
    }
    let mut files = Vec::with_capacity(outputs.len());
    for (name, bytes) in outputs {
        let path = dir.join(name);
        write_atomic(&path, &bytes)?;
        files.push(path);
    }
    Ok(files)
}
