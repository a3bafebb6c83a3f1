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
