//! The figure flags every plotting subcommand shares (`--size`,
//! `--font-size`, `--dpi`) and writing a figure in the format its file name
//! says (`.svg`, `.png`, `.pdf`).

use super::output::write_file;
use clap::Args;
use std::path::Path;
use swayid_core::plot::{render, Figure, Format, PlotError};

#[derive(Debug, Clone, Args)]
pub struct FigureArgs {
    /// Figure size WIDTHxHEIGHT, in px (1/96 in) unless a unit follows:
    /// 960x720, 180x120mm, 18x12cm, 7x5in; 120 to 8000 px each side.
    /// Default 960x720 (Bode), 960x540 (time plot).
    #[arg(long, value_name = "WxH[px|mm|cm|in]")]
    pub size: Option<String>,
    /// Size of tick labels and legend text in pt (titles are larger); 4 to 40, default 10.
    #[arg(long = "font-size", value_name = "PT")]
    pub font_size: Option<f64>,
    /// Resolution of PNG files in dots per inch (pixels = size in px × dpi/96); 24 to 1200.
    #[arg(long, value_name = "DPI", default_value_t = 96.0)]
    pub dpi: f64,
}

/// A figure error in the CLI's words: the flag, not the JSON field.
pub fn flag_error(error: PlotError, out_flag: &str) -> anyhow::Error {
    match error {
        PlotError::Option {
            field,
            value,
            allowed,
        } => {
            let flag = match field {
                "size" => "--size",
                "font_size" => "--font-size",
                "dpi" => "--dpi",
                _ => out_flag,
            };
            anyhow::anyhow!("{flag}: {value:?} is not allowed; {allowed}")
        }
        other => other.into(),
    }
}

impl FigureArgs {
    /// `base` with the size and font given on the command line.
    pub fn figure(&self, base: Figure) -> anyhow::Result<Figure> {
        let mut figure = base;
        if let Some(size) = &self.size {
            figure = figure
                .with_size(size)
                .map_err(|e| flag_error(e, "--size"))?;
        }
        if let Some(pt) = self.font_size {
            figure = figure
                .with_font_pt(pt)
                .map_err(|e| flag_error(e, "--font-size"))?;
        }
        Ok(figure)
    }

    /// Checks, before any work, that `path` names a figure format and the dpi is allowed.
    pub fn check(&self, path: &Path, flag: &str) -> anyhow::Result<Format> {
        render("", Format::Svg, self.dpi).map_err(|e| flag_error(e, flag))?;
        Format::from_path(path).map_err(|e| flag_error(e, flag))
    }

    /// Writes `svg` to `path` as SVG, PNG or PDF, by its extension.
    pub fn write(&self, path: &Path, svg: &str, flag: &str) -> anyhow::Result<()> {
        let format = self.check(path, flag)?;
        let bytes = render(svg, format, self.dpi).map_err(|e| flag_error(e, flag))?;
        write_file(path, &bytes)
    }
}
