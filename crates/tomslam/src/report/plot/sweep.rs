//! The sweep figure: for each controller across the scenario variants, the mean time to the
//! destination (± one standard deviation, over the runs that reached it) and the mean number
//! of decision steps with `p > δ` per run.

use super::{Figure, de, padded};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One controller's values, one entry per variant.
#[derive(Clone, Debug)]
pub struct SweepSeries {
    /// Legend label.
    pub label: String,
    /// `(mean, sd)` of the time (s) over the runs that reached the destination; `None` where
    /// none did.
    pub time_s: Vec<Option<(f64, f64)>>,
    /// Mean decision steps with `p > δ` per run; NaN where the controller did not run.
    pub steps_over_delta: Vec<f64>,
}

/// Two panels over the variants: time, and violations of the bound.
#[derive(Clone, Debug)]
pub struct SweepFigure {
    /// Title.
    pub title: String,
    /// Variant labels, left to right.
    pub variants: Vec<String>,
    /// One series per controller.
    pub series: Vec<SweepSeries>,
}

/// Empty room right of the last variant, in variants, where the legend stands clear of the
/// markers (it covered the last variant's with five series).
const LEGEND_SLOTS: f64 = 0.8;

/// A panel's value of a series at a variant: `(mean, half-width of the error bar)`.
type PanelValue = dyn Fn(&SweepSeries, usize) -> Option<(f64, f64)>;

const COLOURS: [RGBColor; 6] = [
    BLUE,
    RED,
    RGBColor(0, 140, 0),
    MAGENTA,
    RGBColor(230, 140, 0),
    RGBColor(0, 150, 160),
];

impl SweepFigure {
    /// x position of controller `c`'s marker at variant `v`: side by side within the variant.
    fn x(&self, v: usize, c: usize) -> f64 {
        let n = self.series.len().max(1) as f64;
        v as f64 + 0.5 * ((c as f64 + 0.5) / n - 0.5)
    }

    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        y_label: &str,
        value: &PanelValue,
        with_x_labels: bool,
    ) -> Result<(), String> {
        let nv = self.variants.len().max(1);
        let (lo, hi) = self
            .series
            .iter()
            .flat_map(|s| (0..nv).filter_map(move |v| value(s, v)))
            .fold((0.0_f64, f64::NEG_INFINITY), |(l, h), (m, sd)| {
                (l.min(m - sd), h.max(m + sd))
            });
        // Tick labels with as many decimals as the axis span needs.
        let span = hi - lo;
        let digits = if span >= 20.0 {
            0
        } else if span >= 2.0 {
            1
        } else {
            3
        };
        let y_fmt = move |y: &f64| format!("{y:.digits$}");
        let labels = &self.variants;
        let fmt = move |x: &f64| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                labels[i as usize].clone()
            } else {
                String::new()
            }
        };
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .x_label_area_size(if with_x_labels { 40 } else { 10 })
            .y_label_area_size(80)
            .build_cartesian_2d(
                -0.5..(nv as f64 - 0.5 + LEGEND_SLOTS),
                padded(lo, hi.max(lo), 0.08),
            )
            .map_err(de)?;
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(y_label)
            .label_style(("sans-serif", 13))
            .disable_x_mesh()
            .light_line_style(WHITE)
            .y_label_formatter(&y_fmt)
            .x_labels(if with_x_labels { nv + 1 } else { 0 })
            .x_label_formatter(&fmt);
        mesh.draw().map_err(de)?;
        for (c, s) in self.series.iter().enumerate() {
            let colour = COLOURS[c % COLOURS.len()];
            let points: Vec<(f64, f64, f64)> = (0..nv)
                .filter_map(|v| value(s, v).map(|(m, sd)| (self.x(v, c), m, sd)))
                .collect();
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|&(x, m, _)| Circle::new((x, m), 5, colour.filled())),
                )
                .map_err(de)?
                .label(s.label.as_str())
                .legend(move |(x, y)| Circle::new((x + 10, y), 5, colour.filled()));
            chart
                .draw_series(points.iter().filter(|p| p.2 > 0.0).map(|&(x, m, sd)| {
                    PathElement::new(vec![(x, m - sd), (x, m + sd)], colour.stroke_width(2))
                }))
                .map_err(de)?;
        }
        super::draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 13)
    }
}

impl Figure for SweepFigure {
    fn size(&self) -> (u32, u32) {
        let w = (300 * self.variants.len() as u32 + 400).clamp(900, 3240);
        (w, 700)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (title_area, body) = root.split_vertically(40);
        title_area
            .titled(&self.title, ("sans-serif", 22))
            .map_err(de)?;
        let (top, bottom) = body.split_vertically(310);
        self.panel(
            &top,
            "time to destination (s), mean ± sd",
            &|s, v| s.time_s.get(v).copied().flatten(),
            false,
        )?;
        self.panel(
            &bottom,
            "steps with p > δ, mean per run",
            &|s, v| {
                s.steps_over_delta
                    .get(v)
                    .filter(|m| m.is_finite())
                    .map(|&m| (m, 0.0))
            },
            true,
        )
    }
}
