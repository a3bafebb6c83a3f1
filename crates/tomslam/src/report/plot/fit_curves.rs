//! The model-fit figure (Section III-A): per action, the logged transitions `(p_k, p_{k+1})`
//! as a scatter and the fitted map `f_i`, with the identity `p_{k+1} = p_k` dashed for
//! reference (points above it grow the error, below it shrink it). One panel per action, in a
//! near-square grid (3×3 for the paper's nine actions).

use super::{Figure, de, padded};
use crate::model::fit::FitReport;
use crate::model::{Model, PMap};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Samples of each fitted curve.
const CURVE_SAMPLES: usize = 241;

/// One panel: one action.
#[derive(Clone, Debug, PartialEq)]
pub struct FitPanel {
    /// Panel caption (action name and fitted parameters).
    pub caption: String,
    /// Logged `(p_k, p_{k+1})`.
    pub data: Vec<[f64; 2]>,
    /// The fitted `f_i` sampled on the panel's `p_k` range.
    pub curve: Vec<[f64; 2]>,
}

/// Data of the fit figure.
#[derive(Clone, Debug, PartialEq)]
pub struct FitCurvesFigure {
    /// Figure title.
    pub title: String,
    /// Panels, in model order.
    pub panels: Vec<FitPanel>,
}

/// Builds the fit figure from a fit report and the fitted model (the one [`fit_model`]
/// returned alongside the report). Each panel spans `p_k ∈ [0, max p_k]` of its data, or
/// `[0, δ]` of the model's problem defaults (0.015 if none) for actions without rows.
///
/// [`fit_model`]: crate::model::fit::fit_model
pub fn fit_figure(report: &FitReport, model: &Model, title: &str) -> FitCurvesFigure {
    let default_hi = model.problem.as_ref().map_or(0.015, |p| p.delta);
    let panels = report
        .actions
        .iter()
        .map(|af| {
            let am = model.action_index(&af.action).map(|i| &model.actions[i]);
            let hi = af
                .data
                .iter()
                .map(|d| d[0])
                .fold(f64::NEG_INFINITY, f64::max);
            let hi = if hi.is_finite() && hi > 0.0 {
                hi
            } else {
                default_hi
            };
            let curve = am.map_or_else(Vec::new, |am| {
                (0..CURVE_SAMPLES)
                    .map(|k| {
                        let p = hi * k as f64 / (CURVE_SAMPLES - 1) as f64;
                        [p, am.p_map.eval(p)]
                    })
                    .collect()
            });
            let params = match (&af.fit, am.map(|a| &a.p_map)) {
                (Some(f), _) => format!("α = {:.4}, β = {:.3}", f.alpha, f.beta),
                (None, Some(PMap::Identity)) => "identity".to_owned(),
                (None, Some(PMap::PowerLaw { alpha, beta, .. })) => {
                    format!("kept: α = {alpha:.4}, β = {beta:.3}")
                }
                (None, _) => "map kept".to_owned(),
            };
            FitPanel {
                caption: format!(
                    "{} (n = {}): {params}, w0 = {:.2e}",
                    af.action, af.rows, af.w0
                ),
                data: af.data.clone(),
                curve,
            }
        })
        .collect();
    FitCurvesFigure {
        title: title.to_owned(),
        panels,
    }
}

impl FitCurvesFigure {
    fn grid(&self) -> (usize, usize) {
        let n = self.panels.len().max(1);
        let cols = (n as f64).sqrt().ceil() as usize;
        (n.div_ceil(cols), cols)
    }
}

impl Figure for FitCurvesFigure {
    fn size(&self) -> (u32, u32) {
        let (rows, cols) = self.grid();
        (460 * cols as u32, 50 + 380 * rows as u32)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (rows, cols) = self.grid();
        let body = root.titled(&self.title, ("sans-serif", 28)).map_err(de)?;
        let areas = body.split_evenly((rows, cols));
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            let pts = panel.data.iter().chain(panel.curve.iter());
            let (x_hi, y_lo, y_hi) = pts.filter(|q| q[0].is_finite() && q[1].is_finite()).fold(
                (0.0f64, f64::INFINITY, f64::NEG_INFINITY),
                |(x, l, h), q| (x.max(q[0]), l.min(q[1]).min(q[0]), h.max(q[1]).max(q[0])),
            );
            let xr = padded(0.0, x_hi, 0.03);
            let yr = padded(y_lo.min(0.0), y_hi, 0.05);
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.caption, ("sans-serif", 15))
                .margin(8)
                .x_label_area_size(38)
                .y_label_area_size(58)
                .build_cartesian_2d(xr.clone(), yr)
                .map_err(de)?;
            chart
                .configure_mesh()
                .x_desc("p_k")
                .y_desc("p_k+1")
                .x_labels(5)
                .y_labels(5)
                .label_style(("sans-serif", 12))
                .x_label_formatter(&|v| format!("{v:.3}"))
                .y_label_formatter(&|v| format!("{v:.3}"))
                .draw()
                .map_err(de)?;
            let grey = RGBColor(140, 140, 140);
            chart
                .draw_series(DashedLineSeries::new(
                    [(xr.start, xr.start), (xr.end, xr.end)],
                    6,
                    4,
                    grey.stroke_width(1),
                ))
                .map_err(de)?
                .label("identity")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], grey));
            chart
                .draw_series(LineSeries::new(
                    panel.curve.iter().map(|q| (q[0], q[1])),
                    RED.stroke_width(1),
                ))
                .map_err(de)?
                .label("fitted f_i")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
            chart
                .draw_series(
                    panel
                        .data
                        .iter()
                        .map(|q| Circle::new((q[0], q[1]), 3, BLUE.mix(0.6).filled())),
                )
                .map_err(de)?
                .label("data")
                .legend(|(x, y)| Circle::new((x + 10, y), 3, BLUE.filled()));
            super::draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 12)?;
        }
        Ok(())
    }
}
