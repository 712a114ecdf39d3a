//! Figures a scientist can publish: the Bode plot of one or several FRFs
//! (gain log-log, phase in degrees on 45°/90° steps, coherence), with group
//! spreads as bands, fitted models' curves over the shaded fit band and a
//! panel of their parameters ± SEM; and the time plot of the cycle-averaged
//! stimulus and response with the fitted model's periodic steady-state
//! response (the VAF comparison of eq. 6).
//!
//! The figures are SVG text written here ([`panel`] draws, [`ticks`] places
//! labels using the embedded font's metrics, [`font`]); [`render`] turns the
//! SVG into PNG or PDF in pure Rust with the same font, so a figure looks the
//! same everywhere. Nothing here writes files; the same input gives the same
//! bytes.

mod bode;
mod coordination;
pub mod font;
mod panel;
mod render;
mod ticks;
mod timeseries;

pub use bode::{
    bode_svg, significant, with_sem, Bode, BodeSeries, FrequencyRange, Spread, SpreadKind,
};
pub use coordination::coordination_svg;
pub use render::{render, Format};
pub use timeseries::timeseries_svg;

use crate::fit::FitReport;
use crate::model::{model_by_name, Model};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlotError {
    #[error("frf: has no points to plot")]
    NoPoints,
    #[error("frf: has no points between {lo_hz} and {hi_hz} Hz, the plotted range; widen it with f_max (\"all\" plots every point)")]
    NoPointsInRange { lo_hz: f64, hi_hz: f64 },
    #[error("cycle_average: has {samples} samples; at least 2 are needed to plot")]
    NoSamples { samples: usize },
    #[error(transparent)]
    Model(#[from] crate::model::UnknownModel),
    #[error("cycle_average: {0}")]
    Response(String),
    #[error("{field}: {value:?} is not allowed; {allowed}")]
    Option {
        field: &'static str,
        value: String,
        allowed: &'static str,
    },
    #[error("plot: rendering failed: {0}")]
    Render(String),
}

impl PlotError {
    /// The input field (or option) the error is about.
    pub fn field(&self) -> &'static str {
        match self {
            PlotError::NoPoints | PlotError::NoPointsInRange { .. } => "f_max_hz",
            PlotError::NoSamples { .. } | PlotError::Response(_) => "cycle_average",
            PlotError::Model(_) => "model",
            PlotError::Option { field, .. } => field,
            PlotError::Render(_) => "plot",
        }
    }

    /// Whether the caller's input caused it (else it is an internal failure).
    pub fn is_input(&self) -> bool {
        !matches!(self, PlotError::Render(_) | PlotError::Response(_))
    }
}

/// Bounds of the figure options: checked before anything is drawn.
pub const SIZE_PX: std::ops::RangeInclusive<f64> = 120.0..=8000.0;
pub const FONT_PT: std::ops::RangeInclusive<f64> = 4.0..=40.0;
pub const DPI: std::ops::RangeInclusive<f64> = 24.0..=1200.0;
/// Most pixels a PNG may have (at its dpi), so a request cannot ask for gigabytes.
pub const MAX_PNG_PIXELS: f64 = 64e6;

/// CSS px per inch: SVG user units are px at 96 per inch.
const PX_PER_INCH: f64 = 96.0;

/// Size and type of a figure. Sizes are CSS px (1/96 in); the font in pt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figure {
    pub width_px: f64,
    pub height_px: f64,
    pub font_pt: f64,
}

impl Figure {
    pub const BODE: Figure = Figure {
        width_px: 960.0,
        height_px: 720.0,
        font_pt: 10.0,
    };
    pub const TIMESERIES: Figure = Figure {
        width_px: 960.0,
        height_px: 540.0,
        font_pt: 10.0,
    };

    /// The figure with a size `WxH` (px), `WxHpx`, `WxHmm`, `WxHcm` or `WxHin`.
    pub fn with_size(self, text: &str) -> Result<Figure, PlotError> {
        let bad = || {
            PlotError::Option {
            field: "size",
            value: text.to_string(),
            allowed: "write WIDTHxHEIGHT with a unit of px (default), mm, cm or in, e.g. 960x720 or 180x120mm; 120 to 8000 px each",
        }
        };
        let trimmed = text.trim();
        let (numbers, per_unit) = [
            ("mm", PX_PER_INCH / 25.4),
            ("cm", PX_PER_INCH / 2.54),
            ("in", PX_PER_INCH),
            ("px", 1.0),
        ]
        .iter()
        .find_map(|(unit, scale)| trimmed.strip_suffix(unit).map(|rest| (rest, *scale)))
        .unwrap_or((trimmed, 1.0));
        let (w, h) = numbers.split_once(['x', 'X', '×']).ok_or_else(bad)?;
        let parse = |s: &str| {
            s.trim()
                .parse::<f64>()
                .ok()
                .map(|v| v * per_unit)
                .filter(|v| SIZE_PX.contains(v))
        };
        Ok(Figure {
            width_px: parse(w).ok_or_else(bad)?,
            height_px: parse(h).ok_or_else(bad)?,
            ..self
        })
    }

    /// The figure with text at `pt` points.
    pub fn with_font_pt(self, pt: f64) -> Result<Figure, PlotError> {
        if !FONT_PT.contains(&pt) {
            return Err(PlotError::Option {
                field: "font_size",
                value: pt.to_string(),
                allowed: "a font size in pt from 4 to 40",
            });
        }
        Ok(Figure {
            font_pt: pt,
            ..self
        })
    }

    /// Base text size in px (tick labels are this, titles larger).
    fn font_px(&self) -> f64 {
        self.font_pt * PX_PER_INCH / 72.0
    }
}

/// The fitted model's frequency response.
struct FittedModel<'a> {
    model: &'static dyn Model,
    report: &'a FitReport,
    values: Vec<f64>,
}

impl<'a> FittedModel<'a> {
    fn of(report: &'a FitReport) -> Result<Self, PlotError> {
        Ok(FittedModel {
            model: model_by_name(&report.model)?,
            values: report.values(),
            report,
        })
    }

    fn h(&self, f_hz: f64) -> num_complex::Complex64 {
        self.model
            .frequency_response(f_hz, &self.values, &self.report.subject)
    }
}

/// The `warnings` a result carries in its JSON form (strings, or objects
/// with a `message`), so figures show what the result itself warns about.
pub fn warnings_of(document: &serde_json::Value) -> Vec<String> {
    let Some(list) = document.get("warnings").and_then(|w| w.as_array()) else {
        return Vec::new();
    };
    list.iter()
        .map(|w| match w {
            serde_json::Value::String(s) => s.clone(),
            other => other
                .get("message")
                .and_then(|m| m.as_str())
                .map_or_else(|| other.to_string(), str::to_string),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_in_px_and_mm() {
        let f = Figure::BODE.with_size("180x120mm").unwrap();
        // 180 mm = 180/25.4 in = 680.3 px at 96 px/in.
        assert!((f.width_px - 680.315).abs() < 1e-3, "{}", f.width_px);
        assert!((f.height_px - 453.543).abs() < 1e-3);
        let f = Figure::BODE.with_size("640x480").unwrap();
        assert_eq!((f.width_px, f.height_px), (640.0, 480.0));
        for bad in ["640", "10x480", "axb", "640x480km"] {
            let e = Figure::BODE.with_size(bad).unwrap_err();
            assert_eq!(e.field(), "size", "{bad}");
        }
        assert_eq!(
            Figure::BODE.with_font_pt(100.0).unwrap_err().field(),
            "font_size"
        );
    }

    #[test]
    fn warnings_are_read_as_strings_or_messages() {
        let doc = serde_json::json!({"warnings": ["low coherence", {"code": "x", "message": "at bound"}]});
        assert_eq!(warnings_of(&doc), ["low coherence", "at bound"]);
        assert!(warnings_of(&serde_json::json!({})).is_empty());
    }
}
