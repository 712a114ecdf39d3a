//! Pictures a scientist looks at, as SVG text: the Bode plot of an FRF (gain
//! log-log with its 95 % band, phase in degrees with its band, coherence),
//! optionally with a fitted model's curve and a table of its parameters ±
//! SEM and VAF; and the time plot of the cycle-averaged stimulus and
//! response with the fitted model's periodic steady-state response (the VAF
//! comparison of eq. 6).
//!
//! Drawn with plotters' SVG backend, which writes text as SVG `<text>`
//! elements (no font files are read). The functions return the document as a
//! `String`; writing it anywhere is the caller's business. The same input
//! gives the same bytes.

use crate::fit::vaf::periodic_response;
use crate::fit::FitReport;
use crate::model::{model_by_name, Model};
use crate::spectral::{CycleAverage, FrfPoint};
use crate::units::AngleUnit;
use plotters::coord::Shift;
use plotters::prelude::*;

const WIDTH: u32 = 960;
const BODE_HEIGHT: u32 = 900;
const TIME_HEIGHT: u32 = 640;
/// Width of the parameter table to the right of the Bode panels.
const TABLE_WIDTH: u32 = 250;
/// Points of the model's curve, log-spaced over the measured range.
const MODEL_CURVE_POINTS: usize = 240;

/// Font sizes in px of tick labels and axis titles (plotters scales them
/// down somewhat in SVG).
const LABEL_SIZE: u32 = 17;
const AXIS_TITLE_SIZE: u32 = 19;

const LIGHT_GRID: RGBColor = RGBColor(240, 240, 240);
const MEASURED: RGBColor = RGBColor(31, 119, 180);
const BAND: RGBColor = RGBColor(140, 180, 215);
const FITTED: RGBColor = RGBColor(214, 39, 40);
const STIMULUS: RGBColor = RGBColor(90, 90, 90);

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlotError {
    #[error("frf: has no points to plot")]
    NoPoints,
    #[error("cycle_average: has {samples} samples; at least 2 are needed to plot")]
    NoSamples { samples: usize },
    #[error(transparent)]
    Model(#[from] crate::model::UnknownModel),
    #[error("cycle_average: {0}")]
    Response(String),
    #[error("plot: drawing failed: {0}")]
    Drawing(String),
}

fn drawing<E: std::fmt::Debug>(error: E) -> PlotError {
    PlotError::Drawing(format!("{error:?}"))
}

/// The fitted model's frequency response at `f_hz`.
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

/// The lines of the parameter table: value ± SEM with unit, then VAF and cost.
fn parameter_lines(report: &FitReport) -> Vec<String> {
    let mut lines = vec![format!("Model: {}", report.model)];
    for p in &report.parameters.0 {
        // "1" marks a unitless parameter; nothing is printed for it.
        let unit = if p.unit == "1" { "" } else { &p.unit };
        let value = match (p.fixed, p.sem) {
            (true, _) => format!("{} = {} {unit} (fixed)", p.id, significant(p.value)),
            (false, Some(sem)) => format!(
                "{} = {} ± {} {unit}",
                p.id,
                significant(p.value),
                significant(sem)
            ),
            (false, None) => format!("{} = {} {unit}", p.id, significant(p.value)),
        };
        lines.push(value);
    }
    lines.push(match report.vaf_pct {
        Some(vaf) => format!("VAF = {vaf:.1} %"),
        None => "VAF: not available".into(),
    });
    lines.push(format!("cost E = {:.3e}", report.cost));
    lines.push(format!(
        "band {}–{} Hz, {} freqs",
        report.band_hz[0], report.band_hz[1], report.frequencies_used
    ));
    lines
}

/// `value` with 4 significant digits, without exponent for 1e-4 … 1e6.
fn significant(value: f64) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value}");
    }
    let magnitude = value.abs().log10().floor() as i32;
    if !(-4..6).contains(&magnitude) {
        return format!("{value:.3e}");
    }
    format!("{value:.*}", (3 - magnitude).max(0) as usize)
}

/// A frequency tick: as few digits as the value needs (0.05, 0.2, 1, 2).
fn tick(value: f64) -> String {
    let text = format!("{value:.3}");
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Log-spaced frequencies from `lo` to `hi`.
fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (a, b) = (lo.ln(), hi.ln());
    (0..n)
        .map(|i| (a + (b - a) * i as f64 / (n - 1) as f64).exp())
        .collect()
}

/// Phase in degrees made continuous along the curve and moved by whole turns
/// to start within ±180° of `reference_deg` (the measured phase there).
fn continuous_phase_deg(h: &[num_complex::Complex64], reference_deg: f64) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(h.len());
    for value in h {
        let raw = value.arg().to_degrees();
        let target = out.last().copied().unwrap_or(reference_deg);
        out.push(raw + 360.0 * ((target - raw) / 360.0).round());
    }
    out
}

/// (low, high) with a margin of `margin` of the span on each side; a span of
/// zero is widened to ±1.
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

/// The Bode plot of `points` (an FRF, ascending in frequency), with the
/// fitted model's curve and parameter table when `fit` is given.
pub fn bode_svg(
    points: &[FrfPoint],
    fit: Option<&FitReport>,
    title: &str,
) -> Result<String, PlotError> {
    if points.is_empty() {
        return Err(PlotError::NoPoints);
    }
    let fitted = fit.map(FittedModel::of).transpose()?;
    let f_lo = points[0].f_hz;
    let f_hi = points[points.len() - 1].f_hz;
    let (x_lo, x_hi) = (f_lo / 1.25, f_hi * 1.25);
    let curve = fitted.as_ref().map(|m| {
        let f = log_grid(f_lo, f_hi, MODEL_CURVE_POINTS);
        let h: Vec<_> = f.iter().map(|&f| m.h(f)).collect();
        let phase = continuous_phase_deg(&h, points[0].phase_deg);
        (f, h, phase)
    });

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, BODE_HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(drawing)?;
        let root = root.titled(title, ("sans-serif", 22)).map_err(drawing)?;
        let (plots, table) = if fitted.is_some() {
            let (left, right) = root.split_horizontally(WIDTH - TABLE_WIDTH);
            (left, Some(right))
        } else {
            (root.clone(), None)
        };
        let panels = plots.split_evenly((3, 1));

        // Gain, log-log; the band's lower end may be 0 and is clipped.
        let positive = points
            .iter()
            .flat_map(|p| {
                let band = p.gain_ci95.unwrap_or([p.gain, p.gain]);
                [p.gain, band[0], band[1]]
            })
            .chain(
                curve
                    .iter()
                    .flat_map(|(_, h, _)| h.iter().map(|h| h.norm())),
            )
            .filter(|v| v.is_finite() && *v > 0.0);
        let (g_lo, g_hi) = positive.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        let (g_lo, g_hi) = if g_lo.is_finite() {
            (g_lo / 1.5, g_hi * 1.5)
        } else {
            (0.1, 10.0)
        };
        let mut gain = ChartBuilder::on(&panels[0])
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((x_lo..x_hi).log_scale(), (g_lo..g_hi).log_scale())
            .map_err(drawing)?;
        gain.configure_mesh()
            .x_desc("Frequency (Hz)")
            .x_label_formatter(&|v| tick(*v))
            .light_line_style(LIGHT_GRID)
            .y_desc("Gain (BS/SS, unitless)")
            .label_style(("sans-serif", LABEL_SIZE))
            .axis_desc_style(("sans-serif", AXIS_TITLE_SIZE))
            .draw()
            .map_err(drawing)?;
        gain.draw_series(points.iter().filter_map(|p| {
            p.gain_ci95.map(|b| {
                PathElement::new(
                    vec![(p.f_hz, b[0].max(g_lo)), (p.f_hz, b[1])],
                    BAND.stroke_width(3),
                )
            })
        }))
        .map_err(drawing)?
        .label("95 % band")
        .legend(|(x, y)| PathElement::new(vec![(x, y - 6), (x, y + 6)], BAND.stroke_width(3)));
        gain.draw_series(LineSeries::new(
            points.iter().map(|p| (p.f_hz, p.gain)),
            MEASURED,
        ))
        .map_err(drawing)?
        .label("measured")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], MEASURED));
        gain.draw_series(
            points
                .iter()
                .map(|p| Circle::new((p.f_hz, p.gain), 3, MEASURED.filled())),
        )
        .map_err(drawing)?;
        if let Some((f, h, _)) = &curve {
            gain.draw_series(LineSeries::new(
                f.iter().zip(h).map(|(&f, h)| (f, h.norm())),
                FITTED.stroke_width(2),
            ))
            .map_err(drawing)?
            .label("fitted model")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], FITTED.stroke_width(2)));
        }
        gain.configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", LABEL_SIZE))
            .draw()
            .map_err(drawing)?;

        // Phase; a band wider than ±90° (phase nearly undetermined) does not
        // set the axis range and is clipped to it.
        let (p_lo, p_hi) = padded(
            points
                .iter()
                .flat_map(|p| {
                    let band = p
                        .phase_ci95_deg
                        .filter(|b| b[1] - b[0] < 180.0)
                        .unwrap_or([p.phase_deg, p.phase_deg]);
                    [p.phase_deg, band[0], band[1]]
                })
                .chain(curve.iter().flat_map(|(_, _, phase)| phase.iter().copied())),
            0.08,
        );
        let mut phase = ChartBuilder::on(&panels[1])
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((x_lo..x_hi).log_scale(), p_lo..p_hi)
            .map_err(drawing)?;
        phase
            .configure_mesh()
            .x_desc("Frequency (Hz)")
            .x_label_formatter(&|v| tick(*v))
            .light_line_style(LIGHT_GRID)
            .y_desc("Phase (deg)")
            .label_style(("sans-serif", LABEL_SIZE))
            .axis_desc_style(("sans-serif", AXIS_TITLE_SIZE))
            .draw()
            .map_err(drawing)?;
        phase
            .draw_series(points.iter().filter_map(|p| {
                p.phase_ci95_deg.map(|b| {
                    PathElement::new(
                        vec![(p.f_hz, b[0].max(p_lo)), (p.f_hz, b[1].min(p_hi))],
                        BAND.stroke_width(3),
                    )
                })
            }))
            .map_err(drawing)?;
        phase
            .draw_series(LineSeries::new(
                points.iter().map(|p| (p.f_hz, p.phase_deg)),
                MEASURED,
            ))
            .map_err(drawing)?;
        phase
            .draw_series(
                points
                    .iter()
                    .map(|p| Circle::new((p.f_hz, p.phase_deg), 3, MEASURED.filled())),
            )
            .map_err(drawing)?;
        if let Some((f, _, phase_deg)) = &curve {
            phase
                .draw_series(LineSeries::new(
                    f.iter().copied().zip(phase_deg.iter().copied()),
                    FITTED.stroke_width(2),
                ))
                .map_err(drawing)?;
        }

        // Coherence.
        let mut coherence = ChartBuilder::on(&panels[2])
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((x_lo..x_hi).log_scale(), 0.0..1.05)
            .map_err(drawing)?;
        coherence
            .configure_mesh()
            .x_desc("Frequency (Hz)")
            .x_label_formatter(&|v| tick(*v))
            .light_line_style(LIGHT_GRID)
            .y_desc("Coherence γ² (unitless)")
            .label_style(("sans-serif", LABEL_SIZE))
            .axis_desc_style(("sans-serif", AXIS_TITLE_SIZE))
            .draw()
            .map_err(drawing)?;
        coherence
            .draw_series(LineSeries::new(
                points.iter().map(|p| (p.f_hz, p.coherence)),
                MEASURED,
            ))
            .map_err(drawing)?;
        coherence
            .draw_series(
                points
                    .iter()
                    .map(|p| Circle::new((p.f_hz, p.coherence), 3, MEASURED.filled())),
            )
            .map_err(drawing)?;

        if let (Some(area), Some(report)) = (table, fit) {
            draw_table(&area, &parameter_lines(report))?;
        }
        root.present().map_err(drawing)?;
    }
    Ok(svg)
}

fn draw_table(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    lines: &[String],
) -> Result<(), PlotError> {
    let style = ("sans-serif", 15).into_font().color(&BLACK);
    area.draw(&Text::new(
        "Fitted parameters",
        (10, 40),
        ("sans-serif", 17).into_font().color(&BLACK),
    ))
    .map_err(drawing)?;
    for (i, line) in lines.iter().enumerate() {
        area.draw(&Text::new(
            line.as_str(),
            (10, 70 + 22 * i as i32),
            style.clone(),
        ))
        .map_err(drawing)?;
    }
    Ok(())
}

/// The cycle-averaged stimulus and response (in degrees over one cycle) with,
/// when `fit` is given, the fitted model's periodic steady-state response to
/// the same stimulus: the comparison the VAF (eq. 6) scores.
pub fn timeseries_svg(
    cycle: &CycleAverage,
    fit: Option<&FitReport>,
    title: &str,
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
    // Means removed, as the VAF compares them.
    let centred = |v: &[f64]| -> Vec<f64> {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        v.iter().map(|x| x - mean).collect()
    };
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

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, TIME_HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(drawing)?;
        let heading = match fit.and_then(|r| r.vaf_pct) {
            Some(vaf) => format!("{title} (VAF {vaf:.1} %)"),
            None => title.to_string(),
        };
        let root = root.titled(&heading, ("sans-serif", 22)).map_err(drawing)?;
        let panels = root.split_evenly((2, 1));

        let (s_lo, s_hi) = padded(stimulus.iter().copied(), 0.08);
        let mut top = ChartBuilder::on(&panels[0])
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t_end, s_lo..s_hi)
            .map_err(drawing)?;
        top.configure_mesh()
            .x_desc("Time in cycle (s)")
            .y_desc("Support surface SS (deg)")
            .label_style(("sans-serif", LABEL_SIZE))
            .axis_desc_style(("sans-serif", AXIS_TITLE_SIZE))
            .draw()
            .map_err(drawing)?;
        top.draw_series(LineSeries::new(
            time.iter().copied().zip(stimulus.iter().copied()),
            STIMULUS,
        ))
        .map_err(drawing)?;

        let (r_lo, r_hi) = padded(
            response
                .iter()
                .chain(model_response.iter().flatten())
                .copied(),
            0.08,
        );
        let mut bottom = ChartBuilder::on(&panels[1])
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t_end, r_lo..r_hi)
            .map_err(drawing)?;
        bottom
            .configure_mesh()
            .x_desc("Time in cycle (s)")
            .y_desc("Body sway BS (deg)")
            .label_style(("sans-serif", LABEL_SIZE))
            .axis_desc_style(("sans-serif", AXIS_TITLE_SIZE))
            .draw()
            .map_err(drawing)?;
        bottom
            .draw_series(LineSeries::new(
                time.iter().copied().zip(response.iter().copied()),
                MEASURED,
            ))
            .map_err(drawing)?
            .label("measured (cycle average)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], MEASURED));
        if let Some(model) = &model_response {
            bottom
                .draw_series(LineSeries::new(
                    time.iter().copied().zip(model.iter().copied()),
                    FITTED.stroke_width(2),
                ))
                .map_err(drawing)?
                .label("fitted model")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], FITTED.stroke_width(2))
                });
        }
        bottom
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", LABEL_SIZE))
            .draw()
            .map_err(drawing)?;
        root.present().map_err(drawing)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    #[test]
    fn model_phase_is_continuous_and_starts_near_the_reference() {
        // Phases −170°, 170°, 150°: continuous as −170, −190, −210; with a
        // reference of 180° the curve starts at −170 + 360 = 190.
        let h: Vec<Complex64> = [-170.0f64, 170.0, 150.0]
            .iter()
            .map(|d| Complex64::from_polar(1.0, d.to_radians()))
            .collect();
        let phase = continuous_phase_deg(&h, 180.0);
        let want = [190.0, 170.0, 150.0];
        for (got, want) in phase.iter().zip(want) {
            assert!((got - want).abs() < 1e-9, "{got} vs {want}");
        }
        let phase = continuous_phase_deg(&h, 0.0);
        let want = [-170.0, -190.0, -210.0];
        for (got, want) in phase.iter().zip(want) {
            assert!((got - want).abs() < 1e-9, "{got} vs {want}");
        }
    }

    #[test]
    fn log_grid_spans_the_range_geometrically() {
        let grid = log_grid(0.1, 10.0, 3);
        assert!((grid[0] - 0.1).abs() < 1e-12);
        assert!((grid[1] - 1.0).abs() < 1e-12);
        assert!((grid[2] - 10.0).abs() < 1e-12);
    }
}
