//! The calibration figure: per drive action, the increment `|f_i(p) − p|` of the model fitted
//! to the calibrated scenario's SLAM data beside the paper's published one (Section IV-A),
//! with the ±20 % band around the published increment shaded.

use super::{Figure, de, padded};
use crate::study::calibrate::Calibration;
use plotters::coord::Shift;
use plotters::prelude::*;

/// One panel: one action.
#[derive(Clone, Debug, PartialEq)]
pub struct CalibrationPanel {
    /// Panel caption.
    pub caption: String,
    /// `[p, fitted increment, published increment]`.
    pub curve: Vec<[f64; 3]>,
}

/// Data of the calibration figure.
#[derive(Clone, Debug, PartialEq)]
pub struct CalibrationFigure {
    /// Figure title.
    pub title: String,
    /// Panels, in action order.
    pub panels: Vec<CalibrationPanel>,
}

/// The figure of a calibration.
pub fn calibration_figure(c: &Calibration) -> CalibrationFigure {
    CalibrationFigure {
        title: format!(
            "Scenario `{}`: fitted vs published increments |f_i(p) − p| (RMS log error {:.3})",
            c.scenario, c.rms_log_error
        ),
        panels: c
            .actions
            .iter()
            .map(|a| CalibrationPanel {
                caption: format!(
                    "{}: α = {}, β = {} (paper {:.4}, {:.2}); max error {:.0} %",
                    a.action,
                    a.alpha.map_or("—".to_owned(), |x| format!("{x:.4}")),
                    a.beta.map_or("—".to_owned(), |x| format!("{x:.2}")),
                    a.paper_alpha,
                    a.paper_beta,
                    100.0 * a.max_rel_error
                ),
                curve: a.curve.clone(),
            })
            .collect(),
    }
}

impl CalibrationFigure {
    fn grid(&self) -> (usize, usize) {
        let n = self.panels.len().max(1);
        let cols = n.min(4);
        (n.div_ceil(cols), cols)
    }
}

impl Figure for CalibrationFigure {
    fn size(&self) -> (u32, u32) {
        let (rows, cols) = self.grid();
        (440 * cols as u32, 50 + 360 * rows as u32)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (rows, cols) = self.grid();
        let body = root.titled(&self.title, ("sans-serif", 24)).map_err(de)?;
        let areas = body.split_evenly((rows, cols));
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            let finite = |q: &&[f64; 3]| q.iter().all(|v| v.is_finite());
            let (x_lo, x_hi, y_hi) = panel
                .curve
                .iter()
                .filter(finite)
                .fold((f64::INFINITY, 0.0f64, 0.0f64), |(l, h, y), q| {
                    (l.min(q[0]), h.max(q[0]), y.max(q[1]).max(1.2 * q[2]))
                });
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.caption, ("sans-serif", 13))
                .margin(8)
                .x_label_area_size(38)
                .y_label_area_size(62)
                .build_cartesian_2d(padded(x_lo, x_hi, 0.02), padded(0.0, y_hi, 0.04))
                .map_err(de)?;
            chart
                .configure_mesh()
                .x_desc("p")
                .y_desc("|f_i(p) − p|")
                .x_labels(5)
                .y_labels(5)
                .label_style(("sans-serif", 12))
                .x_label_formatter(&|v| format!("{v:.3}"))
                .y_label_formatter(&|v| format!("{v:.4}"))
                .draw()
                .map_err(de)?;
            let band: Vec<(f64, f64)> = panel
                .curve
                .iter()
                .map(|q| (q[0], 1.2 * q[2]))
                .chain(panel.curve.iter().rev().map(|q| (q[0], 0.8 * q[2])))
                .collect();
            let grey = RGBColor(200, 200, 200);
            chart
                .draw_series(std::iter::once(Polygon::new(band, grey.mix(0.6).filled())))
                .map_err(de)?
                .label("published ±20 %")
                .legend(move |(x, y)| Rectangle::new([(x, y - 4), (x + 20, y + 4)], grey.filled()));
            chart
                .draw_series(LineSeries::new(
                    panel.curve.iter().map(|q| (q[0], q[2])),
                    BLACK.stroke_width(2),
                ))
                .map_err(de)?
                .label("published")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2))
                });
            chart
                .draw_series(LineSeries::new(
                    panel.curve.iter().map(|q| (q[0], q[1])),
                    RED.stroke_width(2),
                ))
                .map_err(de)?
                .label("fitted")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
            super::draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 12)?;
        }
        Ok(())
    }
}
