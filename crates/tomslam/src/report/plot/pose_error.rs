//! The estimation-error figure (paper Fig. 3): the error of the estimated robot pose in x, y
//! and φ over time, with the filter's ±2σ (≈ 95 %) bounds.

use super::{Figure, de, padded};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Data of the pose-error figure; all vectors share the time axis.
#[derive(Clone, Debug, Default)]
pub struct PoseErrorFigure {
    /// Title.
    pub title: String,
    /// Time of each sample (s).
    pub time_s: Vec<f64>,
    /// Error (estimate − truth) in x (m), y (m) and φ (rad, wrapped).
    pub error: [Vec<f64>; 3],
    /// Standard deviation from the filter for x, y, φ.
    pub sigma: [Vec<f64>; 3],
}

impl Figure for PoseErrorFigure {
    fn size(&self) -> (u32, u32) {
        (1200, 900)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (title_area, body) = root.split_vertically(40);
        title_area
            .titled(&self.title, ("sans-serif", 24))
            .map_err(de)?;
        let panels = body.split_evenly((3, 1));
        let names = ["x error (m)", "y error (m)", "φ error (rad)"];
        let t_hi = self.time_s.last().copied().unwrap_or(1.0).max(1e-9);
        for (k, panel) in panels.iter().enumerate() {
            let bound = self.sigma[k]
                .iter()
                .map(|s| 2.0 * s)
                .chain(self.error[k].iter().map(|e| e.abs()))
                .fold(0.0, f64::max);
            let mut chart = ChartBuilder::on(panel)
                .margin(8)
                .x_label_area_size(if k == 2 { 40 } else { 25 })
                .y_label_area_size(80)
                .build_cartesian_2d(0.0..t_hi, padded(-bound, bound, 0.05))
                .map_err(de)?;
            let mut mesh = chart.configure_mesh();
            mesh.y_desc(names[k]).label_style(("sans-serif", 14));
            if k == 2 {
                mesh.x_desc("time (s)");
            }
            mesh.draw().map_err(de)?;
            let upper: Vec<(f64, f64)> = self
                .time_s
                .iter()
                .zip(&self.sigma[k])
                .map(|(t, s)| (*t, 2.0 * s))
                .collect();
            let lower: Vec<(f64, f64)> = upper.iter().map(|(t, s)| (*t, -s)).collect();
            chart
                .draw_series(LineSeries::new(upper, RED.stroke_width(1)))
                .map_err(de)?
                .label("±2σ bound")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
            chart
                .draw_series(LineSeries::new(lower, RED.stroke_width(1)))
                .map_err(de)?;
            chart
                .draw_series(LineSeries::new(
                    self.time_s
                        .iter()
                        .copied()
                        .zip(self.error[k].iter().copied()),
                    BLUE.stroke_width(1),
                ))
                .map_err(de)?
                .label("estimate − truth")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
            super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 13)?;
        }
        Ok(())
    }
}
