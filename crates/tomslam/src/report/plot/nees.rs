//! The consistency figure: the run-averaged NEES over time for each estimator, with its
//! 95 % χ² band, one panel per quantity (pose, position, heading, landmarks).

use super::{Figure, de, padded};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One estimator's curve in a panel.
#[derive(Clone, Debug)]
pub struct NeesCurve {
    /// `(t, mean NEES)`.
    pub points: Vec<(f64, f64)>,
    /// `(t, band low, band high)` at the same epochs.
    pub band: Vec<(f64, f64, f64)>,
}

/// One panel: the curves of one quantity.
#[derive(Clone, Debug)]
pub struct NeesPanel {
    /// Caption above the panel (the quantity and each estimator's verdict).
    pub caption: String,
    /// y-axis label.
    pub y_label: String,
    /// Degrees of freedom (the expected NEES, drawn as a dashed line).
    pub dof: usize,
    /// One curve per estimator, in the order of [`NeesFigure::estimators`].
    pub curves: Vec<NeesCurve>,
}

/// Panels stacked over a shared time axis, under one legend row.
#[derive(Clone, Debug)]
pub struct NeesFigure {
    /// Title.
    pub title: String,
    /// Estimator names, in the legend and curve order.
    pub estimators: Vec<String>,
    /// The panels.
    pub panels: Vec<NeesPanel>,
}

const COLOURS: [RGBColor; 3] = [BLUE, RED, RGBColor(0, 140, 0)];
const BAND: RGBColor = RGBColor(150, 150, 150);

impl Figure for NeesFigure {
    fn size(&self) -> (u32, u32) {
        (1200, 300 * self.panels.len().max(1) as u32 + 70)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (title_area, rest) = root.split_vertically(40);
        title_area
            .titled(&self.title, ("sans-serif", 22))
            .map_err(de)?;
        let (legend_area, body) = rest.split_vertically(30);
        self.draw_legend_row(&legend_area)?;
        let areas = body.split_evenly((self.panels.len().max(1), 1));
        let t_hi = self
            .panels
            .iter()
            .flat_map(|p| p.curves.iter().flat_map(|c| c.points.iter().map(|q| q.0)))
            .fold(1e-9, f64::max);
        for (k, (panel, area)) in self.panels.iter().zip(&areas).enumerate() {
            draw_panel(panel, area, t_hi, k + 1 == self.panels.len())?;
        }
        Ok(())
    }
}

impl NeesFigure {
    /// The legend, once for all panels: a line per estimator, the band and `E[NEES] = d`.
    fn draw_legend_row<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), String> {
        let font = ("sans-serif", 15).into_font();
        let y = 15;
        let mut x = 90;
        for (i, name) in self.estimators.iter().enumerate() {
            let c = COLOURS[i % COLOURS.len()];
            area.draw(&PathElement::new(
                vec![(x, y), (x + 30, y)],
                c.stroke_width(3),
            ))
            .map_err(de)?;
            area.draw(&Text::new(name.clone(), (x + 38, y - 8), font.clone()))
                .map_err(de)?;
            x += 60 + 9 * name.len() as i32;
        }
        area.draw(&Rectangle::new(
            [(x, y - 7), (x + 30, y + 7)],
            BAND.mix(0.6).filled(),
        ))
        .map_err(de)?;
        area.draw(&Text::new(
            "95 % χ² band for the runs averaged",
            (x + 38, y - 8),
            font.clone(),
        ))
        .map_err(de)?;
        x += 320;
        area.draw(&PathElement::new(
            vec![(x, y), (x + 30, y)],
            BLACK.stroke_width(1),
        ))
        .map_err(de)?;
        area.draw(&Text::new("E[NEES] = d (dashed)", (x + 38, y - 8), font))
            .map_err(de)?;
        Ok(())
    }
}

/// Draws one panel on `area`; `last` puts the time axis label under it.
fn draw_panel<DB: DrawingBackend>(
    panel: &NeesPanel,
    area: &DrawingArea<DB, Shift>,
    t_hi: f64,
    last: bool,
) -> Result<(), String> {
    let dof = panel.dof as f64;
    let values = || {
        panel
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|q| q.1))
    };
    let bands = || panel.curves.iter().flat_map(|c| c.band.iter());
    // Early epochs can spike far above the band; past 3·d the scale would hide the band.
    let y_hi = values()
        .chain(bands().map(|b| b.2))
        .fold(dof, f64::max)
        .min(3.0 * dof);
    let y_lo = values()
        .chain(bands().map(|b| b.1))
        .fold(dof, f64::min)
        .max(0.0);
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .caption(&panel.caption, ("sans-serif", 15))
        .x_label_area_size(if last { 40 } else { 25 })
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t_hi, padded(y_lo, y_hi, 0.04))
        .map_err(de)?;
    let mut mesh = chart.configure_mesh();
    mesh.y_desc(&panel.y_label).label_style(("sans-serif", 14));
    if last {
        mesh.x_desc("time (s)");
    }
    mesh.draw().map_err(de)?;
    // One band per estimator: they coincide unless the estimators' runs end at different times.
    for c in &panel.curves {
        let outline: Vec<(f64, f64)> = c
            .band
            .iter()
            .map(|b| (b.0, b.2))
            .chain(c.band.iter().rev().map(|b| (b.0, b.1)))
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(outline, BAND.mix(0.3))))
            .map_err(de)?;
    }
    chart
        .draw_series(DashedLineSeries::new(
            [(0.0, dof), (t_hi, dof)],
            4,
            4,
            BLACK.stroke_width(1),
        ))
        .map_err(de)?;
    // Drawn last to first, so that the first estimator (the reference) lies on top.
    for (i, c) in panel.curves.iter().enumerate().rev() {
        let colour = COLOURS[i % COLOURS.len()];
        chart
            .draw_series(LineSeries::new(
                c.points.iter().copied(),
                colour.stroke_width(1),
            ))
            .map_err(de)?;
    }
    Ok(())
}
