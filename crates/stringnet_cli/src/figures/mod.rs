//! Figures drawn with plotters into PNG files: 2D line charts ([`line_chart`]) and 3D scenes of
//! nets, paths and spheres seen through an orthographic camera ([`net3d`]).
//!
//! Every drawing function takes plain data and draws into a plotters [`DrawingArea`], so a caller
//! can split one image into panels; [`render_png`] makes a white image, draws and writes it. Text uses the embedded DejaVu Sans (no system fonts), registered once by
//! [`register_font`].

pub mod fig6_dominance;
pub mod fig7_phases;
pub mod index_page;
pub mod line_chart;
pub mod net3d;
pub mod snapshots;

use anyhow::{Context, Result, anyhow};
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

/// Makes a `width × height` PNG at `path`: registers the font, starts from a white image, calls
/// `draw` on the whole area and writes the file with [`encode_png`].
pub fn render_png(
    path: &Path,
    (width, height): (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<()>,
) -> Result<()> {
    register_font();
    // All bytes 0xFF is the white fill, without a pass of plotters' fill over the image.
    let mut rgb = vec![u8::MAX; 3 * width as usize * height as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        draw(&root)?;
        root.present().map_err(draw_error)?;
    }
    let png = encode_png(&rgb, (width, height))?;
    std::fs::write(path, png).with_context(|| format!("writing {}", path.display()))
}

/// An 8-bit RGB image as PNG bytes: fdeflate's fast compression of rows under one fixed filter
/// (`Sub`). Trying all five filters on every row (the adaptive choice) spent more instructions
/// than drawing the run's `snapshots.png` and made the file only 5 % smaller.
pub fn encode_png(rgb: &[u8], (width, height): (u32, u32)) -> Result<Vec<u8>> {
    let mut png = Vec::with_capacity(rgb.len() / 4);
    let mut encoder = png::Encoder::new(&mut png, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::FilterType::Sub);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::NonAdaptive);
    let mut writer = encoder.write_header().context("encoding the PNG")?;
    writer.write_image_data(rgb).context("encoding the PNG")?;
    writer.finish().context("encoding the PNG")?;
    Ok(png)
}
