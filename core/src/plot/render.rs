//! SVG → PNG (resvg on tiny-skia) and SVG → PDF (svg2pdf), pure Rust, with
//! the embedded font as the only font the renderers know, so the output does
//! not depend on the fonts of the machine.

use super::font::FONT_TTF;
use super::{PlotError, DPI, MAX_PNG_PIXELS, PX_PER_INCH};
use std::path::Path;
use std::sync::Arc;

/// A figure's file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Svg,
    Png,
    Pdf,
}

impl Format {
    pub const ALL: [Format; 3] = [Format::Svg, Format::Png, Format::Pdf];

    /// The format a file name's extension names (`.svg`, `.png`, `.pdf`).
    pub fn from_path(path: &Path) -> Result<Format, PlotError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        Format::from_extension(&ext).ok_or_else(|| PlotError::Option {
            field: "out",
            value: path.display().to_string(),
            allowed: "a file name ending in .svg, .png or .pdf",
        })
    }

    pub fn from_extension(ext: &str) -> Option<Format> {
        Format::ALL.into_iter().find(|f| f.extension() == ext)
    }

    pub fn extension(self) -> &'static str {
        match self {
            Format::Svg => "svg",
            Format::Png => "png",
            Format::Pdf => "pdf",
        }
    }

    pub fn media_type(self) -> &'static str {
        match self {
            Format::Svg => "image/svg+xml",
            Format::Png => "image/png",
            Format::Pdf => "application/pdf",
        }
    }
}

fn failed(error: impl std::fmt::Display) -> PlotError {
    PlotError::Render(error.to_string())
}

fn tree(svg: &str) -> Result<usvg::Tree, PlotError> {
    let mut options = usvg::Options::default();
    let mut fonts = usvg::fontdb::Database::new();
    fonts.load_font_data(FONT_TTF.to_vec());
    fonts.set_sans_serif_family(super::font::FONT_FAMILY);
    options.fontdb = Arc::new(fonts);
    usvg::Tree::from_str(svg, &options).map_err(failed)
}

/// The pixel size a PNG of `svg` gets at `dpi`.
fn png_size(tree: &usvg::Tree, dpi: f64) -> Result<(u32, u32, f32), PlotError> {
    let scale = dpi / PX_PER_INCH;
    let size = tree.size();
    let (w, h) = (
        f64::from(size.width()) * scale,
        f64::from(size.height()) * scale,
    );
    if w * h > MAX_PNG_PIXELS {
        return Err(PlotError::Option {
            field: "dpi",
            value: dpi.to_string(),
            allowed: "at most 64 million pixels: lower the dpi or the size",
        });
    }
    Ok((
        w.round().max(1.0) as u32,
        h.round().max(1.0) as u32,
        scale as f32,
    ))
}

/// The figure in `format`: SVG as is, PNG at `dpi` (pixels = px · dpi/96),
/// PDF at its size (px at 96 per inch).
pub fn render(svg: &str, format: Format, dpi: f64) -> Result<Vec<u8>, PlotError> {
    if !DPI.contains(&dpi) {
        return Err(PlotError::Option {
            field: "dpi",
            value: dpi.to_string(),
            allowed: "a resolution from 24 to 1200 dots per inch",
        });
    }
    match format {
        Format::Svg => Ok(svg.as_bytes().to_vec()),
        Format::Png => {
            let tree = tree(svg)?;
            let (w, h, scale) = png_size(&tree, dpi)?;
            let mut pixmap = tiny_skia::Pixmap::new(w, h).ok_or_else(|| failed("empty image"))?;
            pixmap.fill(tiny_skia::Color::WHITE);
            resvg::render(
                &tree,
                tiny_skia::Transform::from_scale(scale, scale),
                &mut pixmap.as_mut(),
            );
            pixmap.encode_png().map_err(failed)
        }
        Format::Pdf => {
            let tree = tree(svg)?;
            let page = svg2pdf::PageOptions {
                dpi: PX_PER_INCH as f32,
            };
            svg2pdf::to_pdf(&tree, svg2pdf::ConversionOptions::default(), page).map_err(failed)
        }
    }
}
