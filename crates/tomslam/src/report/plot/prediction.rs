//! The model against SLAM along a closed-loop run: at each decision step the model's
//! prediction `f_i(p_k)` with its bound `± w_i0` beside the `p_{k+1}` the filter realised, and
//! below it the prediction error `p_{k+1} − f_i(p_k)` against the band `± w_i0`, so the steps
//! the bound does not cover stand out.

use super::{Figure, de, padded};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One decision step of the run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PredictedStep {
    /// Time at the end of the step (s).
    pub time_s: f64,
    /// The model's `f_i(p_k)`.
    pub predicted: f64,
    /// The model's bound `w_i0`.
    pub w0: f64,
    /// The `p_{k+1}` SLAM realised.
    pub realised: f64,
}

/// Data of the figure.
#[derive(Clone, Debug, Default)]
pub struct PredictionFigure {
    /// Title.
    pub title: String,
    /// The steps, in time order.
    pub steps: Vec<PredictedStep>,
    /// The bound `δ`.
    pub delta: f64,
}

impl PredictionFigure {
    /// Share of the steps whose realised `p_{k+1}` lies within `f_i(p_k) ± w_i0`.
    pub fn covered(&self) -> f64 {
        let inside = self
            .steps
            .iter()
            .filter(|s| (s.realised - s.predicted).abs() <= s.w0)
            .count();
        inside as f64 / self.steps.len().max(1) as f64
    }
}

const GREY: RGBColor = RGBColor(110, 110, 110);
const GREEN: RGBColor = RGBColor(0, 140, 0);

type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

impl Figure for PredictionFigure {
    fn size(&self) -> (u32, u32) {
        (1200, 760)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (title_area, body) = root.split_vertically(40);
        title_area
            .titled(&self.title, ("sans-serif", 22))
            .map_err(de)?;
        let (top, bottom) = body.split_vertically(440);
        let t_hi = self.steps.iter().map(|s| s.time_s).fold(1e-9, f64::max);
        self.draw_values(&top, t_hi)?;
        self.draw_errors(&bottom, t_hi)
    }
}

impl PredictionFigure {
    fn draw_values<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        t_hi: f64,
    ) -> Result<(), String> {
        let hi = self
            .steps
            .iter()
            .flat_map(|s| [s.predicted + s.w0, s.realised])
            .chain([self.delta])
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .x_label_area_size(25)
            .y_label_area_size(90)
            .build_cartesian_2d(0.0..t_hi, padded(0.0, hi, 0.05))
            .map_err(de)?;
        chart
            .configure_mesh()
            .y_desc("error bound p_k+1")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(de)?;
        chart
            .draw_series(LineSeries::new(
                [(0.0, self.delta), (t_hi, self.delta)],
                BLACK.stroke_width(1),
            ))
            .map_err(de)?
            .label(format!("δ = {}", self.delta))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
        chart
            .draw_series(LineSeries::new(
                self.steps.iter().map(|s| (s.time_s, s.realised)),
                BLUE.stroke_width(2),
            ))
            .map_err(de)?
            .label("realised by SLAM")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
        draw_whiskers(&mut chart, &self.steps, |s| s.predicted)?;
        chart
            .draw_series(
                self.steps
                    .iter()
                    .map(|s| Circle::new((s.time_s, s.predicted), 3, RED.filled())),
            )
            .map_err(de)?
            .label("model f(p_k) ± w_0")
            .legend(|(x, y)| Circle::new((x + 10, y), 3, RED.filled()));
        super::draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 14)
    }

    fn draw_errors<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        t_hi: f64,
    ) -> Result<(), String> {
        let m = self
            .steps
            .iter()
            .flat_map(|s| [s.w0, (s.realised - s.predicted).abs()])
            .filter(|v| v.is_finite())
            .fold(1e-9, f64::max);
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(90)
            .build_cartesian_2d(0.0..t_hi, padded(-m, m, 0.05))
            .map_err(de)?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("p_k+1 − f(p_k)")
            .y_label_formatter(&|v| format!("{v:.1e}"))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(de)?;
        draw_whiskers(&mut chart, &self.steps, |_| 0.0)?;
        let (inside, outside): (Vec<&PredictedStep>, Vec<&PredictedStep>) = self
            .steps
            .iter()
            .partition(|s| (s.realised - s.predicted).abs() <= s.w0);
        for (points, colour, label) in [
            (inside, GREEN, "inside ± w_0"),
            (outside, RED, "outside ± w_0"),
        ] {
            chart
                .draw_series(
                    points.iter().map(|s| {
                        Circle::new((s.time_s, s.realised - s.predicted), 3, colour.filled())
                    }),
                )
                .map_err(de)?
                .label(format!("{label} ({} steps)", points.len()))
                .legend(move |(x, y)| Circle::new((x + 10, y), 3, colour.filled()));
        }
        super::draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 14)
    }
}

/// A grey vertical segment `centre(s) ± w0` at each step.
fn draw_whiskers<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    steps: &[PredictedStep],
    centre: impl Fn(&PredictedStep) -> f64,
) -> Result<(), String> {
    chart
        .draw_series(steps.iter().map(|s| {
            let c = centre(s);
            PathElement::new(
                vec![(s.time_s, c - s.w0), (s.time_s, c + s.w0)],
                GREY.stroke_width(2),
            )
        }))
        .map_err(de)?;
    Ok(())
}
