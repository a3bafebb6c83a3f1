//! Fig. 2 heatmaps: value function and control law over signed `p` and `d`.
//!
//! The signed view is the paper's: `p ≥ 0` faces the destination, `p < 0` the start.

use super::{Figure, PlotError, save};
use crate::action::Heading;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Data of one heatmap: cell centres and values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeatmapData {
    /// Title.
    pub title: String,
    /// Signed p of each column, increasing.
    pub p_signed: Vec<f64>,
    /// d of each row (m), increasing.
    pub d_m: Vec<f64>,
    /// `cells[col * d_m.len() + row]`: value (s) or action index (as f64); NaN/∞ = none.
    pub cells: Vec<f64>,
}

fn edges(c: &[f64]) -> Vec<f64> {
    let n = c.len();
    let mut e = Vec::with_capacity(n + 1);
    e.push(c[0] - (c[1] - c[0]) / 2.0);
    for k in 1..n {
        e.push((c[k - 1] + c[k]) / 2.0);
    }
    e.push(c[n - 1] + (c[n - 1] - c[n - 2]) / 2.0);
    e
}

/// A heatmap with its legend: action names for a control-law map (cells hold action
/// indices), `None` for a value map with a colour bar.
pub struct Heatmap<'a> {
    /// The cells.
    pub data: &'a HeatmapData,
    /// Action names, for a control-law map.
    pub legend: Option<&'a [String]>,
}

impl Figure for Heatmap<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 640)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        draw(root, self.data, self.legend)
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    data: &HeatmapData,
    legend: Option<&[String]>,
) -> Result<(), String> {
    let xe = edges(&data.p_signed);
    let ye = edges(&data.d_m);
    let (plot, side) = root.split_horizontally(720);
    let mut chart = ChartBuilder::on(&plot)
        .caption(&data.title, ("sans-serif", 22))
        .margin(10)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(xe[0]..xe[xe.len() - 1], ye[0]..ye[ye.len() - 1])
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("signed error bound p (p < 0: facing the start)")
        .y_desc("distance to destination d (m)")
        .x_label_formatter(&|x| format!("{x:.4}"))
        .draw()
        .map_err(|e| e.to_string())?;
    let finite: Vec<f64> = data
        .cells
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let (lo, hi) = finite
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    let nd = data.d_m.len();
    let palette = |k: usize| Palette99::pick(k).to_rgba();
    chart
        .draw_series(
            (0..data.p_signed.len())
                .flat_map(|i| {
                    let (xe, ye) = (&xe, &ye);
                    (0..nd).map(move |j| (i, j, xe, ye))
                })
                .map(|(i, j, xe, ye)| {
                    let v = data.cells[i * nd + j];
                    let color: RGBAColor = if !v.is_finite() {
                        RGBColor(200, 200, 200).to_rgba()
                    } else if legend.is_some() {
                        palette(v as usize)
                    } else {
                        let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.0 };
                        ViridisRGB.get_color(t as f32).to_rgba()
                    };
                    Rectangle::new([(xe[i], ye[j]), (xe[i + 1], ye[j + 1])], color.filled())
                }),
        )
        .map_err(|e| e.to_string())?;
    draw_side(&side, legend, lo, hi)
}

/// The side panel: the action legend of a control-law map, or the colour bar of a value map
/// spanning `lo..hi` seconds.
fn draw_side<DB: DrawingBackend>(
    side: &DrawingArea<DB, Shift>,
    legend: Option<&[String]>,
    lo: f64,
    hi: f64,
) -> Result<(), String> {
    let palette = |k: usize| Palette99::pick(k).to_rgba();
    let side = side.margin(40, 40, 10, 10);
    match legend {
        Some(names) => {
            for (k, name) in names.iter().enumerate() {
                let y = 20 + 28 * k as i32;
                side.draw(&Rectangle::new([(0, y), (18, y + 18)], palette(k).filled()))
                    .map_err(|e| e.to_string())?;
                side.draw(&Text::new(name.clone(), (26, y + 2), ("sans-serif", 16)))
                    .map_err(|e| e.to_string())?;
            }
            let y = 20 + 28 * names.len() as i32;
            side.draw(&Rectangle::new(
                [(0, y), (18, y + 18)],
                RGBColor(200, 200, 200).filled(),
            ))
            .map_err(|e| e.to_string())?;
            side.draw(&Text::new("none", (26, y + 2), ("sans-serif", 16)))
                .map_err(|e| e.to_string())?;
        }
        None => {
            let steps = 50;
            for k in 0..steps {
                let t = 1.0 - k as f64 / (steps - 1) as f64;
                let y = 20 + 8 * k;
                side.draw(&Rectangle::new(
                    [(0, y), (24, y + 8)],
                    ViridisRGB.get_color(t as f32).filled(),
                ))
                .map_err(|e| e.to_string())?;
            }
            side.draw(&Text::new(
                format!("{hi:.0} s"),
                (30, 16),
                ("sans-serif", 16),
            ))
            .map_err(|e| e.to_string())?;
            side.draw(&Text::new(
                format!("{lo:.0} s"),
                (30, 20 + 8 * steps - 10),
                ("sans-serif", 16),
            ))
            .map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}

/// Draws the heatmap to `stem.png` and `stem.svg` (see [`Heatmap`]).
pub fn write_heatmap(
    stem: &Path,
    data: &HeatmapData,
    legend: Option<&[String]>,
) -> Result<(), PlotError> {
    save(&Heatmap { data, legend }, stem).map(|_| ())
}

fn every_nth(n: usize, max: usize) -> Vec<usize> {
    if n <= max {
        (0..n).collect()
    } else {
        (0..max).map(|k| k * (n - 1) / (max - 1)).collect()
    }
}

/// The value-function and control-law heatmaps (paper Fig. 2) of a law, over the paper's
/// signed `p` (negative: facing the start) and `d`, subsampled to at most 240 × 160 cells.
pub fn law_heatmaps(law: &crate::dp::law::ControlLaw, title: &str) -> (HeatmapData, HeatmapData) {
    let d = law.d_nodes();
    let js = every_nth(d.len(), 160);
    let mut cols: Vec<(f64, Heading, usize)> = Vec::new();
    let pb = law.p_nodes(Heading::TowardStart);
    for &i in every_nth(pb.len(), 120).iter().rev() {
        cols.push((-pb[i], Heading::TowardStart, i));
    }
    let pg = law.p_nodes(Heading::TowardGoal);
    for i in every_nth(pg.len(), 120) {
        cols.push((pg[i], Heading::TowardGoal, i));
    }
    cols.dedup_by(|a, b| a.0 == b.0);
    let mut value = Vec::new();
    let mut action = Vec::new();
    for &(_, h, i) in &cols {
        for &j in &js {
            value.push(law.node_value(h, i, j));
            action.push(law.node_action(h, i, j).map_or(f64::NAN, |a| a as f64));
        }
    }
    let v = HeatmapData {
        title: format!("Value function V(p, d), {title}"),
        p_signed: cols.iter().map(|c| c.0).collect(),
        d_m: js.iter().map(|&j| d[j]).collect(),
        cells: value,
    };
    let u = HeatmapData {
        title: format!("Control law u*(p, d), {title}"),
        cells: action,
        ..v.clone()
    };
    (v, u)
}
