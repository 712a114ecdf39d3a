//! The coordination figure: the ankle–hip relative phase against the step
//! frequency, each step's mean with error bars of ± its circular standard
//! deviation over the periods (as the postural-coordination paper's Fig. 4a
//! plots it), and the ±90° lines that divide in-phase from anti-phase.

use super::font::Metrics;
use super::panel::{Anchor, Axis, Canvas, Panel, Scale, Type, BLACK, GRID};
use super::ticks::{linear_ticks, phase_axis, Room};
use super::{Figure, PlotError};
use crate::coordination::StepCoordination;

const MEAN: &str = "#1F77B4";

/// The relative phase of `steps` against frequency, titled `title`.
pub fn coordination_svg(
    steps: &[StepCoordination],
    title: &str,
    figure: Figure,
) -> Result<String, PlotError> {
    if steps.is_empty() {
        return Err(PlotError::NoPoints);
    }
    let base = figure.font_px();
    let sizes = Type {
        label: base,
        title: base * 1.1,
    };
    let metrics = Metrics::get();
    let (w, h) = (figure.width_px, figure.height_px);
    let pad = base;
    let title_size = base * 1.3;
    let line = |s: f64| metrics.ascent(s) + metrics.descent(s);
    let top = pad + line(title_size) + pad;
    let bottom = Panel::bottom_room(&metrics, sizes) + pad * 0.5;
    let height = (h - top - bottom).max(30.0);
    let vertical = |_: &str| line(base);
    let y_room = Room {
        extent: &vertical,
        gap_px: base * 0.6,
    };
    let (y_lo, y_hi, y_ticks) = phase_axis(-180.0, 180.0, height, &y_room);
    let left = Panel::left_room(&metrics, sizes, &y_ticks) + pad * 0.5;
    let plot_w = (w - left - pad * 1.5).max(40.0);
    let (f_lo, f_hi) = steps.iter().fold((f64::MAX, f64::MIN), |(lo, hi), s| {
        (lo.min(s.frequency_hz), hi.max(s.frequency_hz))
    });
    let margin = ((f_hi - f_lo) * 0.05).max(f_lo * 0.05).max(1e-3);
    let (x_lo, x_hi) = ((f_lo - margin).max(0.0), f_hi + margin);
    let horizontal = |s: &str| metrics.width(s, base);
    let x_room = Room {
        extent: &horizontal,
        gap_px: base * 0.8,
    };
    let panel = Panel {
        x: left,
        y: top,
        w: plot_w,
        h: height,
        x_axis: Axis {
            lo: x_lo,
            hi: x_hi,
            scale: Scale::Linear,
            ticks: linear_ticks(x_lo, x_hi, plot_w, &x_room, &[1.0, 2.0, 5.0]),
            title: "Step frequency (Hz)".into(),
            short_title: None,
        },
        y_axis: Axis {
            lo: y_lo,
            hi: y_hi,
            scale: Scale::Linear,
            ticks: y_ticks,
            title: "Ankle − hip relative phase (deg)".into(),
            short_title: Some("Relative phase (deg)".into()),
        },
        sizes,
    };
    let mut canvas = Canvas::new(w, h);
    canvas.text(
        left + plot_w / 2.0,
        pad + metrics.ascent(title_size),
        title_size,
        Anchor::Middle,
        false,
        BLACK,
        "title",
        title,
    );
    panel.draw_axes(&mut canvas, true);
    panel.clipped(&mut canvas, |p, c| {
        for boundary in [-90.0, 90.0] {
            p.line(
                c,
                [(x_lo, boundary), (x_hi, boundary)].into_iter(),
                GRID,
                2.0,
                "mode-boundary",
            );
        }
        p.bars(
            c,
            steps.iter().map(|s| {
                (
                    s.frequency_hz,
                    s.relative_phase_deg - s.relative_phase_sd_deg,
                    s.relative_phase_deg + s.relative_phase_sd_deg,
                )
            }),
            MEAN,
            "sd",
        );
        p.line(
            c,
            steps.iter().map(|s| (s.frequency_hz, s.relative_phase_deg)),
            MEAN,
            1.2,
            "mean-line",
        );
        p.markers(
            c,
            steps.iter().map(|s| (s.frequency_hz, s.relative_phase_deg)),
            base * 0.35,
            MEAN,
            "mean",
        );
    });
    Ok(canvas.finish())
}
