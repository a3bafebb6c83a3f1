//! The report's figures: map, pose error, trajectory, model prediction, fit, and the DP's
//! value and policy heatmaps.

use crate::mission::MissionLog;
use crate::pipeline::{ControllerKey, ReproduceArtefacts, ReproduceResults};
use crate::report::mission::{map_figure, pose_error_figure};
use crate::report::plot::heatmap::{law_heatmaps, write_heatmap};
use crate::report::plot::timeseries::{Panel, Series, TimeSeriesFigure};
use crate::report::{ReportError, plot};
use crate::scenario::Scenario;
use std::path::{Path, PathBuf};

/// `p_k` and `d_k` over time at the decision steps for each labelled run (same seed).
pub fn trajectory_figure(runs: &[(&str, &MissionLog)], delta: f64) -> TimeSeriesFigure {
    let series = |f: fn(&crate::mission::StepRecord) -> f64| -> Vec<Series> {
        runs.iter()
            .map(|(label, log)| Series {
                label: format!("{label} ({:.0} s)", log.summary.time_s),
                points: log.steps.iter().map(|s| (s.time_s, f(s))).collect(),
            })
            .collect()
    };
    let seed = runs.first().map_or(0, |(_, l)| l.summary.seed);
    TimeSeriesFigure {
        title: format!("Error bound p_k and distance d_k at the decision steps (seed {seed})"),
        x_label: "time (s)".to_owned(),
        panels: vec![
            Panel {
                y_label: "p_k".to_owned(),
                series: series(|s| s.p),
                hlines: vec![(format!("δ = {delta}"), delta)],
            },
            Panel {
                y_label: "d_k (m)".to_owned(),
                series: series(|s| s.d_m),
                hlines: vec![],
            },
        ],
    }
}

/// The model's prediction `f_i(p_k) ± w_i0` against the `p_{k+1}` SLAM realised, at each
/// decision step of a recorded run.
pub fn prediction_figure(
    log: &MissionLog,
    model: &crate::model::Model,
    delta: f64,
) -> plot::prediction::PredictionFigure {
    let steps = log
        .steps
        .windows(2)
        .filter_map(|w| {
            let a = &model.actions[model.action_index(&w[0].action)?];
            Some(plot::prediction::PredictedStep {
                time_s: w[1].time_s,
                predicted: a.p_map.eval(w[0].p),
                w0: a.w0,
                realised: w[1].p,
            })
        })
        .collect();
    plot::prediction::PredictionFigure {
        title: format!(
            "Fitted model against SLAM along the DP law's run (seed {}, {:.0} s)",
            log.summary.seed, log.summary.time_s
        ),
        steps,
        delta,
    }
}

/// The map, pose-error, trajectory, prediction, fit and DP figures.
pub(super) fn write_figures(
    scenario: &Scenario,
    results: &ReproduceResults,
    artefacts: &ReproduceArtefacts,
    dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut files = Vec::new();
    if let Some(dp) = artefacts.run(results.best_dp) {
        let (seed, time) = (dp.summary.seed, dp.summary.time_s);
        let map = map_figure(
            scenario,
            dp,
            &format!("Map under the DP law (seed {seed}, {time:.0} s)"),
        );
        files.extend(plot::save(&map, &dir.join("map"))?);
        let title = format!("Pose error under the DP law with ±2σ bounds (seed {seed})");
        files.extend(plot::save(
            &pose_error_figure(dp, &title),
            &dir.join("pose_error"),
        )?);
        let mut runs = vec![("DP law", dp)];
        runs.extend(
            artefacts
                .run(ControllerKey::Heuristic)
                .map(|h| ("paper heuristic", h)),
        );
        runs.extend(
            artefacts
                .run(ControllerKey::Planner)
                .map(|p| ("planner", p)),
        );
        let trajectory = trajectory_figure(&runs, results.delta);
        files.extend(plot::save(&trajectory, &dir.join("trajectory"))?);
    }
    if let Some(dp) = artefacts.run(ControllerKey::Dp) {
        let fig = prediction_figure(dp, &artefacts.fitted.model, results.delta);
        files.extend(plot::save(&fig, &dir.join("prediction"))?);
    }
    let fit = plot::fit_curves::fit_figure(
        &artefacts.fitted.report,
        &artefacts.fitted.model,
        "Fitted error-growth models",
    );
    files.extend(plot::save(&fit, &dir.join("fit"))?);
    for (key, variant) in &artefacts.laws {
        let (suffix, what) = if *key == ControllerKey::Dp {
            ("", "fitted model")
        } else {
            ("_paper_model", "paper's published model")
        };
        let (v, u) = law_heatmaps(&variant.law, &format!("{what}, certified solver"));
        for (stem, data, legend) in [
            (format!("value{suffix}"), &v, None),
            (
                format!("policy{suffix}"),
                &u,
                Some(variant.law.action_names()),
            ),
        ] {
            write_heatmap(&dir.join(&stem), data, legend)?;
            files.push(dir.join(format!("{stem}.png")));
            files.push(dir.join(format!("{stem}.svg")));
        }
    }
    Ok(files)
}
