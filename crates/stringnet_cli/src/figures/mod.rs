//! Figures drawn with plotters into PNG files: 2D line charts ([`line_chart`]) and 3D scenes of
//! nets, paths and spheres seen through an orthographic camera ([`net3d`]).
//!
//! Every drawing function takes plain data and draws into a plotters [`DrawingArea`], so a caller
//! can split one image into panels; [`render_png`] makes the image, fills it white, draws and
//! writes it. Text uses the embedded DejaVu Sans (no system fonts), registered once by
//! [`register_font`].

pub mod fig6_dominance;
pub mod fig7_phases;
pub mod index_page;
pub mod line_chart;
pub mod net3d;
pub mod snapshots;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// The font family every figure uses; it names the embedded DejaVu Sans.
pub const FONT: &str = "sans-serif";

static REGISTER_FONT: Once = Once::new();

/// Registers the embedded DejaVu Sans as [`FONT`] (idempotent; the first call does the work).
pub fn register_font() {
    REGISTER_FONT.call_once(|| {
        // The font is embedded at compile time and known to parse; a failure would only mean
        // missing text, never a wrong figure.
        let _ = plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            include_bytes!("../../assets/DejaVuSans.ttf"),
        );
    });
}

/// A plotters error as an `anyhow` error (plotters' error types are generic over the backend).
pub fn draw_error(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow!("drawing failed: {e}")
}

/// Makes a `width × height` PNG at `path`: registers the font, fills the image white, calls
/// `draw` on the whole area and writes the file.
pub fn render_png(
    path: &Path,
    (width, height): (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<()>,
) -> Result<()> {
    register_font();
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_error)?;
    draw(&root)?;
    root.present().map_err(|e| anyhow!("writing {}: {e}", path.display()))?;
    Ok(())
}
