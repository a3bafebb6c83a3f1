//! Figures, drawn with plotters to PNG and SVG from report data.
//!
//! Text is rendered with the DejaVu Sans font embedded in the binary, so figures render on a
//! headless machine without system fonts.

pub mod heatmap;

use std::sync::Once;

/// Registers the embedded font under the family name `sans-serif`. Idempotent; every figure
/// function calls it before drawing.
pub fn ensure_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        use plotters::style::FontStyle;
        // Registration only fails if the font bytes are malformed, which the embedded font
        // is not; the failure would surface as a text-drawing error from plotters.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

pub mod calibration;
pub mod fit_curves;
pub mod map;
pub mod nees;
pub mod plan;
pub mod pose_error;
pub mod prediction;
pub mod sweep;
pub mod timeseries;

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// A figure could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw figure {file}: {message}")]
pub struct PlotError {
    /// The file being written.
    pub file: String,
    /// What went wrong.
    pub message: String,
}

/// A figure that can be drawn on any plotters backend.
pub trait Figure {
    /// Size in pixels (width, height).
    fn size(&self) -> (u32, u32);
    /// Draws the figure on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// Writes `fig` as `<stem>.png` and `<stem>.svg`, each first to a new staging file beside it
/// ([`crate::output::StagedFile`]) that is renamed into place only once complete, so no
/// half-drawn figure is left behind and no other file is overwritten; a target that exists and
/// is not a regular file is refused.
pub fn save(fig: &impl Figure, stem: &Path) -> Result<[PathBuf; 2], PlotError> {
    ensure_fonts();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let fail = |file: &Path, message: String| PlotError {
        file: file.display().to_string(),
        message,
    };
    for target in [&png, &svg] {
        crate::output::check_regular_or_absent("figure", target)
            .map_err(|e| fail(target, e.to_string()))?;
    }
    {
        let (staged, _) =
            crate::output::StagedFile::new(&png).map_err(|e| fail(&png, e.to_string()))?;
        let root = BitMapBackend::new(staged.path(), fig.size()).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&png, e.to_string()))?;
        fig.draw(&root).map_err(|e| fail(&png, e))?;
        root.present().map_err(|e| fail(&png, e.to_string()))?;
        drop(root);
        staged.commit().map_err(|e| fail(&png, e.to_string()))?;
    }
    {
        let (staged, _) =
            crate::output::StagedFile::new(&svg).map_err(|e| fail(&svg, e.to_string()))?;
        let root = SVGBackend::new(staged.path(), fig.size()).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&svg, e.to_string()))?;
        fig.draw(&root).map_err(|e| fail(&svg, e))?;
        root.present().map_err(|e| fail(&svg, e.to_string()))?;
        drop(root);
        staged.commit().map_err(|e| fail(&svg, e.to_string()))?;
    }
    Ok([png, svg])
}

/// Converts any displayable drawing error into the string [`Figure::draw`] returns.
pub(crate) fn de<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Pads a data range by a fraction of its width so curves do not sit on the frame; a
/// degenerate range gets a unit width.
pub(crate) fn padded(lo: f64, hi: f64, frac: f64) -> std::ops::Range<f64> {
    let (lo, hi) = if lo.is_finite() && hi.is_finite() && hi > lo {
        (lo, hi)
    } else if lo.is_finite() {
        (lo - 0.5, lo + 0.5)
    } else {
        (0.0, 1.0)
    };
    let pad = (hi - lo) * frac;
    (lo - pad)..(hi + pad)
}

/// Draws the series legend of a chart in the house style: a white, framed box at `position`
/// with `font_px` text.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    position: SeriesLabelPosition,
    font_px: u32,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font(("sans-serif", font_px))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(de)
}
