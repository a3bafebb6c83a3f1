//! Time-series panels: for example `p_k` and `d_k` over time for two controllers, with the
//! bound `δ` drawn as a horizontal line.

use super::{Figure, de, padded};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One curve.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points `(t, y)`.
    pub points: Vec<(f64, f64)>,
}

/// One panel: curves sharing a y axis, and optional horizontal reference lines.
#[derive(Clone, Debug)]
pub struct Panel {
    /// y-axis label.
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
    /// Horizontal lines `(label, y)`.
    pub hlines: Vec<(String, f64)>,
}

/// Panels stacked vertically over a shared time axis.
#[derive(Clone, Debug)]
pub struct TimeSeriesFigure {
    /// Title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// The panels.
    pub panels: Vec<Panel>,
}

const COLOURS: [RGBColor; 5] = [
    BLUE,
    RED,
    RGBColor(0, 140, 0),
    MAGENTA,
    RGBColor(230, 140, 0),
];

impl Figure for TimeSeriesFigure {
    fn size(&self) -> (u32, u32) {
        (1200, 300 * self.panels.len().max(1) as u32 + 40)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (title_area, body) = root.split_vertically(40);
        title_area
            .titled(&self.title, ("sans-serif", 24))
            .map_err(de)?;
        let areas = body.split_evenly((self.panels.len().max(1), 1));
        let t_hi = self
            .panels
            .iter()
            .flat_map(|p| p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0)))
            .fold(1e-9, f64::max);
        for (k, (panel, area)) in self.panels.iter().zip(&areas).enumerate() {
            let ys = panel
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|q| q.1))
                .chain(panel.hlines.iter().map(|h| h.1));
            let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), y| {
                (l.min(y), h.max(y))
            });
            let last = k + 1 == self.panels.len();
            let mut chart = ChartBuilder::on(area)
                .margin(8)
                .x_label_area_size(if last { 40 } else { 25 })
                .y_label_area_size(80)
                .build_cartesian_2d(0.0..t_hi, padded(lo.min(0.0), hi, 0.05))
                .map_err(de)?;
            let mut mesh = chart.configure_mesh();
            mesh.y_desc(&panel.y_label).label_style(("sans-serif", 14));
            if last {
                mesh.x_desc(&self.x_label);
            }
            mesh.draw().map_err(de)?;
            for (label, y) in &panel.hlines {
                chart
                    .draw_series(LineSeries::new(
                        [(0.0, *y), (t_hi, *y)],
                        BLACK.stroke_width(1),
                    ))
                    .map_err(de)?
                    .label(label.as_str())
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
            }
            for (i, s) in panel.series.iter().enumerate() {
                let c = COLOURS[i % COLOURS.len()];
                chart
                    .draw_series(LineSeries::new(s.points.iter().copied(), c.stroke_width(2)))
                    .map_err(de)?
                    .label(s.label.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
            }
            super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 13)?;
        }
        Ok(())
    }
}
