//! The time figure: one cycle of the averaged stimulus (SS) and response
//! (BS) in degrees, with the fitted model's periodic steady-state response
//! to the same stimulus: the comparison the VAF (eq. 6) scores.

use super::font::Metrics;
use super::panel::{Anchor, Axis, Canvas, Panel, Scale, Type, BLACK};
use super::ticks::{linear_ticks, Room};
use super::{Figure, FittedModel, PlotError};
use crate::fit::vaf::periodic_response;
use crate::fit::FitReport;
use crate::spectral::CycleAverage;
use crate::units::AngleUnit;

const STIMULUS: &str = "#5A5A5A";
const MEASURED: &str = "#1F77B4";
const FITTED: &str = "#D62728";

/// (low, high) with `margin` of the span on each side; a zero span becomes ±1.
fn padded(values: impl Iterator<Item = f64>, margin: f64) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= 0.0 {
        return (lo - 1.0, hi + 1.0);
    }
    (lo - margin * span, hi + margin * span)
}

fn centred(v: &[f64]) -> Vec<f64> {
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    v.iter().map(|x| x - mean).collect()
}

/// The cycle-averaged stimulus and response with, when `fit` is given, the
/// fitted model's periodic response (means removed, as the VAF compares them).
pub fn timeseries_svg(
    cycle: &CycleAverage,
    fit: Option<&FitReport>,
    title: &str,
    figure: Figure,
) -> Result<String, PlotError> {
    let n = cycle.stimulus_rad.len();
    if n < 2 || cycle.response_rad.len() != n {
        return Err(PlotError::NoSamples {
            samples: n.min(cycle.response_rad.len()),
        });
    }
    let fs = cycle.sample_rate_hz;
    let time: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let deg = AngleUnit::Deg;
    let stimulus = deg.from_radians(&cycle.stimulus_rad);
    let response = centred(&deg.from_radians(&cycle.response_rad));
    let model_response = match fit {
        Some(report) => {
            let model = FittedModel::of(report)?;
            let simulated = periodic_response(&cycle.stimulus_rad, fs, |f| model.h(f))
                .map_err(|e| PlotError::Response(e.to_string()))?;
            Some(centred(&deg.from_radians(&simulated)))
        }
        None => None,
    };
    let t_end = time[n - 1];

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
    let legend_h = line(base) * 1.4;
    let top = pad + line(title_size) + pad * 0.5 + legend_h;
    let bottom = Panel::bottom_room(&metrics, sizes) + pad * 0.5;
    let gap = (metrics.ascent(base) + metrics.descent(base)) * 1.25;
    let height = ((h - top - bottom - gap) / 2.0).max(30.0);

    let vertical = |_: &str| line(base);
    let y_room = Room {
        extent: &vertical,
        gap_px: base * 0.6,
    };
    let (s_lo, s_hi) = padded(stimulus.iter().copied(), 0.08);
    let (r_lo, r_hi) = padded(
        response
            .iter()
            .chain(model_response.iter().flatten())
            .copied(),
        0.08,
    );
    let steps = [1.0, 2.0, 5.0];
    let s_ticks = linear_ticks(s_lo, s_hi, height, &y_room, &steps);
    let r_ticks = linear_ticks(r_lo, r_hi, height, &y_room, &steps);
    let left = Panel::left_room(&metrics, sizes, &s_ticks)
        .max(Panel::left_room(&metrics, sizes, &r_ticks))
        + pad * 0.5;
    let plot_w = (w - left - pad * 1.5).max(40.0);
    let horizontal = |s: &str| metrics.width(s, base);
    let x_room = Room {
        extent: &horizontal,
        gap_px: base * 0.8,
    };
    let x_axis = Axis {
        lo: 0.0,
        hi: t_end,
        scale: Scale::Linear,
        ticks: linear_ticks(0.0, t_end, plot_w, &x_room, &steps),
        title: "Time in cycle (s)".into(),
        short_title: None,
    };
    let panel = |y: f64, lo: f64, hi: f64, ticks, (title, short): (&str, &str)| Panel {
        x: left,
        y,
        w: plot_w,
        h: height,
        x_axis: x_axis.clone(),
        y_axis: Axis {
            lo,
            hi,
            scale: Scale::Linear,
            ticks,
            title: title.into(),
            short_title: Some(short.into()),
        },
        sizes,
    };
    let upper = panel(
        top,
        s_lo,
        s_hi,
        s_ticks,
        ("Support surface SS (deg)", "SS (deg)"),
    );
    let lower = panel(
        top + height + gap,
        r_lo,
        r_hi,
        r_ticks,
        ("Body sway BS (deg)", "BS (deg)"),
    );

    let mut canvas = Canvas::new(w, h);
    let heading = match fit.and_then(|r| r.vaf_pct) {
        Some(vaf) => format!("{title} (VAF {vaf:.1} %)"),
        None => title.to_string(),
    };
    canvas.text(
        left + plot_w / 2.0,
        pad + metrics.ascent(title_size),
        title_size,
        Anchor::Middle,
        false,
        BLACK,
        "title",
        &heading,
    );
    // The legend: one row under the title.
    let mut x = left;
    let legend_y = pad + line(title_size) + pad * 0.5 + metrics.ascent(base);
    let mut entries = vec![
        ("stimulus SS", STIMULUS),
        ("measured BS (cycle average)", MEASURED),
    ];
    if model_response.is_some() {
        entries.push(("fitted model", FITTED));
    }
    for (label, colour) in entries {
        let mid = legend_y - metrics.ascent(base) * 0.35;
        canvas.line((x, mid), (x + base * 1.5, mid), colour, 2.0);
        canvas.text(
            x + base * 2.0,
            legend_y,
            base,
            Anchor::Start,
            false,
            BLACK,
            "side",
            label,
        );
        x += base * 3.5 + metrics.width(label, base);
    }
    upper.draw_axes(&mut canvas, false);
    lower.draw_axes(&mut canvas, true);
    upper.clipped(&mut canvas, |p, c| {
        p.line(
            c,
            time.iter().copied().zip(stimulus.iter().copied()),
            STIMULUS,
            1.2,
            "stimulus",
        );
    });
    lower.clipped(&mut canvas, |p, c| {
        p.line(
            c,
            time.iter().copied().zip(response.iter().copied()),
            MEASURED,
            1.2,
            "measured",
        );
        if let Some(model) = &model_response {
            p.line(
                c,
                time.iter().copied().zip(model.iter().copied()),
                FITTED,
                1.6,
                "fitted",
            );
        }
    });
    Ok(canvas.finish())
}
