//! The plan figure: the error bound `p` the planner predicts at each decision step of an
//! open-loop plan, against the `p` that EKF-SLAM realises when the plan is executed as a
//! script over several noise seeds (mean and min–max band), with `δ` and `δ − margin`.

use super::{Figure, de, padded};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Data of the plan figure; every vector is indexed by decision step.
#[derive(Clone, Debug, Default)]
pub struct PlanFigure {
    /// Title.
    pub title: String,
    /// Predicted `p` per decision step.
    pub predicted: Vec<f64>,
    /// Mean realised `p` per decision step over the runs.
    pub realised_mean: Vec<f64>,
    /// Smallest realised `p` per decision step.
    pub realised_min: Vec<f64>,
    /// Largest realised `p` per decision step.
    pub realised_max: Vec<f64>,
    /// Number of runs behind the realised curves.
    pub runs: usize,
    /// The bound `δ`.
    pub delta: f64,
    /// The planning limit `δ − margin` (drawn when below `δ`).
    pub limit: f64,
}

impl PlanFigure {
    /// The figure of a plan study, if it found a plan.
    pub fn of_study(
        study: &crate::study::plan::PlanStudy,
        scenario: &crate::scenario::Scenario,
    ) -> Option<Self> {
        let p = study.found.as_ref()?;
        let delta = scenario.task.delta;
        Some(Self {
            title: format!(
                "{}: open-loop plan, {:.0} s ({}{}), predicted vs realised p",
                scenario.name,
                p.duration_s,
                study.report.outcome.kind(),
                if study.options.prior_map == crate::plan::PriorMap::Scenario {
                    ", prior map"
                } else {
                    ""
                }
            ),
            predicted: p.steps.iter().map(|s| s.p).collect(),
            realised_mean: study.stats.iter().map(|s| s[0]).collect(),
            realised_min: study.stats.iter().map(|s| s[1]).collect(),
            realised_max: study.stats.iter().map(|s| s[2]).collect(),
            runs: study.runs(),
            delta,
            limit: delta - study.options.margin,
        })
    }
}

impl Figure for PlanFigure {
    fn size(&self) -> (u32, u32) {
        (1200, 600)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (title_area, body) = root.split_vertically(40);
        title_area
            .titled(&self.title, ("sans-serif", 24))
            .map_err(de)?;
        let n = self.predicted.len().max(self.realised_mean.len()).max(2);
        let x_hi = (n - 1) as f64;
        let hi = self
            .predicted
            .iter()
            .chain(&self.realised_max)
            .copied()
            .chain([self.delta])
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let mut chart = ChartBuilder::on(&body)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(90)
            .build_cartesian_2d(0.0..x_hi, padded(0.0, hi, 0.05))
            .map_err(de)?;
        chart
            .configure_mesh()
            .x_desc("decision step k")
            .y_desc("error bound p_k")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(de)?;
        let steps = |v: &[f64]| -> Vec<(f64, f64)> {
            v.iter().enumerate().map(|(k, &p)| (k as f64, p)).collect()
        };
        if !self.realised_max.is_empty() {
            self.draw_realised(&mut chart)?;
        }
        chart
            .draw_series(LineSeries::new(steps(&self.predicted), RED.stroke_width(2)))
            .map_err(de)?
            .label("predicted (planner)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
        chart
            .draw_series(
                steps(&self.predicted)
                    .into_iter()
                    .map(|q| Circle::new(q, 3, RED.filled())),
            )
            .map_err(de)?;
        chart
            .draw_series(LineSeries::new(
                [(0.0, self.delta), (x_hi, self.delta)],
                BLACK.stroke_width(1),
            ))
            .map_err(de)?
            .label(format!("δ = {}", self.delta))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
        if self.limit < self.delta {
            let grey = RGBColor(110, 110, 110);
            chart
                .draw_series(DashedLineSeries::new(
                    [(0.0, self.limit), (x_hi, self.limit)],
                    6,
                    4,
                    grey.stroke_width(1),
                ))
                .map_err(de)?
                .label(format!("δ − margin = {:.4}", self.limit))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], grey));
        }
        super::draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 14)?;
        Ok(())
    }
}

impl PlanFigure {
    /// The SLAM band (min–max) and mean over the seeds.
    fn draw_realised<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut ChartContext<
            'a,
            DB,
            Cartesian2d<
                plotters::coord::types::RangedCoordf64,
                plotters::coord::types::RangedCoordf64,
            >,
        >,
    ) -> Result<(), String> {
        let steps = |v: &[f64]| -> Vec<(f64, f64)> {
            v.iter().enumerate().map(|(k, &p)| (k as f64, p)).collect()
        };
        let band_colour = RGBColor(120, 160, 230);
        let mut band = steps(&self.realised_max);
        band.extend(steps(&self.realised_min).into_iter().rev());
        chart
            .draw_series(std::iter::once(Polygon::new(
                band,
                band_colour.mix(0.35).filled(),
            )))
            .map_err(de)?
            .label(format!("SLAM min–max over {} seeds", self.runs))
            .legend(move |(x, y)| {
                Rectangle::new(
                    [(x, y - 5), (x + 20, y + 5)],
                    band_colour.mix(0.35).filled(),
                )
            });
        chart
            .draw_series(LineSeries::new(
                steps(&self.realised_mean),
                BLUE.stroke_width(2),
            ))
            .map_err(de)?
            .label(format!("SLAM mean over {} seeds", self.runs))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
        Ok(())
    }
}
