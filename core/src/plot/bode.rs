//! The Bode figure: gain (log-log), phase (degrees) and coherence panels on
//! one frequency axis, for one or several series (a recording's FRF with its
//! 95 % bars, a group's mean with the between-subject spread as a band, a
//! fitted model's curve), with a side column holding the legend, each fit's
//! parameters ± SEM and the results' warnings.

use super::font::Metrics;
use super::panel::{Anchor, Axis, Canvas, Panel, Scale, Type, BLACK, WARNING};
use super::ticks::{linear_ticks, log_ticks, phase_axis, Room, Ticks};
use super::{Figure, FittedModel, PlotError};
use crate::fit::{FitReport, DEFAULT_BAND_HZ};
use crate::group::GroupFrf;
use crate::spectral::FrfPoint;

/// Which frequencies a Bode plot shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrequencyRange {
    /// A fit's band when a fit is shown, else the default fit band.
    Default,
    /// Up to this frequency in Hz.
    UpTo(f64),
    /// Every point (up to Nyquist).
    All,
}

/// How a group's between-subject spread is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpreadKind {
    /// Mean ± 1 sample SD of the members.
    Sd,
    /// Mean ± t(0.975, n − 1)·SD/√n: the 95 % confidence interval of the mean.
    Ci95,
}

impl SpreadKind {
    pub fn parse(text: &str) -> Option<SpreadKind> {
        match text {
            "sd" => Some(SpreadKind::Sd),
            "ci95" => Some(SpreadKind::Ci95),
            _ => None,
        }
    }
}

/// The spread of a group's members about the mean, per point.
#[derive(Debug, Clone, PartialEq)]
pub struct Spread {
    pub kind: SpreadKind,
    pub members: usize,
    pub gain_sd: Vec<Option<f64>>,
    pub phase_sd_deg: Vec<Option<f64>>,
}

impl Spread {
    /// Half-width of the band per unit SD.
    fn multiplier(&self) -> f64 {
        match self.kind {
            SpreadKind::Sd => 1.0,
            SpreadKind::Ci95 => {
                use statrs::distribution::{ContinuousCDF, StudentsT};
                let n = self.members as f64;
                StudentsT::new(0.0, 1.0, (n - 1.0).max(1.0))
                    .map(|t| t.inverse_cdf(0.975) / n.sqrt())
                    .unwrap_or(f64::NAN)
            }
        }
    }

    fn legend(&self) -> String {
        match self.kind {
            SpreadKind::Sd => format!("±1 SD between subjects (n = {})", self.members),
            SpreadKind::Ci95 => format!("95 % CI of the mean (n = {})", self.members),
        }
    }
}

/// One curve set of a Bode plot.
#[derive(Debug, Clone, PartialEq)]
pub struct BodeSeries<'a> {
    pub label: String,
    /// Measured points, ascending in frequency (may be empty for a fit alone).
    pub points: Vec<FrfPoint>,
    pub spread: Option<Spread>,
    pub fit: Option<&'a FitReport>,
    /// What the FRF's or fit's result warns about, shown in the side column.
    pub warnings: Vec<String>,
}

impl<'a> BodeSeries<'a> {
    pub fn frf(label: impl Into<String>, points: Vec<FrfPoint>) -> Self {
        BodeSeries {
            label: label.into(),
            points,
            spread: None,
            fit: None,
            warnings: Vec::new(),
        }
    }

    /// A group's mean FRF with its members' spread drawn as `kind`.
    pub fn group(label: impl Into<String>, group: &GroupFrf, kind: SpreadKind) -> Self {
        let spread = (group.members.len() > 1).then(|| Spread {
            kind,
            members: group.members.len(),
            gain_sd: group.frequencies.iter().map(|p| p.gain_sd).collect(),
            phase_sd_deg: group.frequencies.iter().map(|p| p.phase_sd_deg).collect(),
        });
        BodeSeries {
            spread,
            ..BodeSeries::frf(label, group.mean_points())
        }
    }

    pub fn with_fit(self, fit: &'a FitReport) -> Self {
        BodeSeries {
            fit: Some(fit),
            ..self
        }
    }

    pub fn with_warnings(mut self, warnings: Vec<String>) -> Self {
        self.warnings.extend(warnings);
        self
    }
}

/// A whole Bode figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Bode<'a> {
    pub title: String,
    pub series: Vec<BodeSeries<'a>>,
    pub range: FrequencyRange,
    pub figure: Figure,
}

impl<'a> Bode<'a> {
    pub fn new(title: impl Into<String>, series: Vec<BodeSeries<'a>>) -> Self {
        Bode {
            title: title.into(),
            series,
            range: FrequencyRange::Default,
            figure: Figure::BODE,
        }
    }
}

/// Colours of series when one is drawn (measured, its bars, the fit) and
/// the palette when several are.
const MEASURED: &str = "#1F77B4";
const BARS: &str = "#8CB4D7";
const FITTED: &str = "#D62728";
const PALETTE: [&str; 6] = [
    "#1F77B4", "#FF7F0E", "#2CA02C", "#9467BD", "#8C564B", "#E377C2",
];
/// Points of a model's curve, log-spaced over the plotted range.
const MODEL_CURVE_POINTS: usize = 240;
/// Margin of the frequency axis beyond the outermost points (a factor).
const X_MARGIN: f64 = 1.2;

struct Colours {
    measured: &'static str,
    bars: &'static str,
    fit: &'static str,
}

fn colours(index: usize, several: bool) -> Colours {
    if several {
        let c = PALETTE[index % PALETTE.len()];
        Colours {
            measured: c,
            bars: c,
            fit: c,
        }
    } else {
        Colours {
            measured: MEASURED,
            bars: BARS,
            fit: FITTED,
        }
    }
}

/// A series prepared for drawing: the points in range (phase moved by whole
/// turns to start within ±180°), its band, the model curve.
struct Prepared<'s> {
    series: &'s BodeSeries<'s>,
    points: Vec<FrfPoint>,
    /// (f, gain lo, gain hi, phase lo, phase hi) of the spread band.
    band: Vec<(f64, f64, f64, f64, f64)>,
    /// (f, |H|, phase in degrees) of the fitted model.
    curve: Vec<(f64, f64, f64)>,
}

/// Highest frequency shown.
fn upper_limit(bode: &Bode) -> f64 {
    let fit_hi = bode
        .series
        .iter()
        .filter_map(|s| s.fit.map(|f| f.band_hz[1]))
        .fold(f64::NAN, f64::max);
    match bode.range {
        FrequencyRange::Default if fit_hi.is_finite() => fit_hi,
        FrequencyRange::Default => DEFAULT_BAND_HZ.1,
        FrequencyRange::UpTo(f) => f,
        FrequencyRange::All => f64::INFINITY,
    }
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

fn prepare<'s>(series: &'s BodeSeries<'s>, f_hi: f64) -> Prepared<'s> {
    let keep: Vec<usize> = (0..series.points.len())
        .filter(|&i| series.points[i].f_hz <= f_hi * (1.0 + 1e-9))
        .collect();
    let turns = keep.first().map_or(0.0, |&i| {
        (series.points[i].phase_deg / 360.0).round() * 360.0
    });
    let points: Vec<FrfPoint> = keep
        .iter()
        .map(|&i| {
            let mut p = series.points[i].clone();
            p.phase_deg -= turns;
            p.phase_ci95_deg = p.phase_ci95_deg.map(|[a, b]| [a - turns, b - turns]);
            p
        })
        .collect();
    let band = match &series.spread {
        Some(spread) => {
            let k = spread.multiplier();
            keep.iter()
                .zip(&points)
                .filter_map(|(&i, p)| {
                    let g = spread.gain_sd.get(i).copied().flatten()?;
                    let ph = spread.phase_sd_deg.get(i).copied().flatten()?;
                    Some((
                        p.f_hz,
                        p.gain - k * g,
                        p.gain + k * g,
                        p.phase_deg - k * ph,
                        p.phase_deg + k * ph,
                    ))
                })
                .collect()
        }
        None => Vec::new(),
    };
    Prepared {
        series,
        points,
        band,
        curve: Vec::new(),
    }
}

fn model_curve(
    report: &FitReport,
    lo: f64,
    hi: f64,
    reference_deg: f64,
) -> Result<Vec<(f64, f64, f64)>, PlotError> {
    let model = FittedModel::of(report)?;
    let f = log_grid(lo, hi, MODEL_CURVE_POINTS);
    let h: Vec<_> = f.iter().map(|&f| model.h(f)).collect();
    let phase = continuous_phase_deg(&h, reference_deg);
    Ok(f.iter()
        .zip(&h)
        .zip(phase)
        .map(|((&f, h), p)| (f, h.norm(), p))
        .collect())
}

fn extent(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

/// One line of the side column.
struct Line {
    text: String,
    colour: &'static str,
    /// A legend swatch: (colour, a line or a band).
    swatch: Option<(&'static str, bool)>,
    gap_before: bool,
}

impl Line {
    fn plain(text: impl Into<String>) -> Line {
        Line {
            text: text.into(),
            colour: BLACK,
            swatch: None,
            gap_before: false,
        }
    }
    fn warn(text: impl Into<String>) -> Line {
        Line {
            colour: WARNING,
            ..Line::plain(text)
        }
    }
}

/// `value ± sem` with the SEM to 2 significant figures and the value to the
/// same decimal place.
pub fn with_sem(value: f64, sem: f64) -> (String, String) {
    if sem <= 0.0 || !sem.is_finite() || !value.is_finite() {
        return (significant(value, 3), significant(sem, 2));
    }
    let last = sem.log10().floor() as i32 - 1;
    if last >= 0 {
        let unit = 10f64.powi(last);
        let round = |v: f64| format!("{}", ((v / unit).round() * unit) as i64);
        (round(value), round(sem))
    } else {
        let d = (-last) as usize;
        (super::ticks::label(value, d), super::ticks::label(sem, d))
    }
}

/// `value` to `digits` significant figures.
pub fn significant(value: f64, digits: i32) -> String {
    if value == 0.0 || !value.is_finite() {
        return super::ticks::label(value, 0);
    }
    let magnitude = value.abs().log10().floor() as i32;
    if !(-4..6).contains(&magnitude) {
        return format!("{value:.*e}", (digits - 1) as usize);
    }
    let d = (digits - 1 - magnitude).max(0) as usize;
    let unit = 10f64.powi(digits - 1 - magnitude);
    super::ticks::label((value * unit).round() / unit, d)
}

/// The parameter block of one fit: value ± SEM (eq. 7) with unit; fixed and
/// unidentified parameters and those at a bound said so.
fn parameter_lines(report: &FitReport, lines: &mut Vec<Line>) {
    lines.push(Line {
        gap_before: true,
        ..Line::plain(format!("{} model, value ± SEM (eq. 7):", report.model))
    });
    for p in &report.parameters.0 {
        let unit = if p.unit == "1" {
            String::new()
        } else {
            format!(" {}", p.unit)
        };
        let line = match (p.fixed, p.sem) {
            (true, _) => Line::plain(format!(
                "{} = {}{unit} (fixed)",
                p.id,
                significant(p.value, 3)
            )),
            (false, Some(sem)) => {
                let (v, s) = with_sem(p.value, sem);
                let text = format!("{} = {v} ± {s}{unit}", p.id);
                if p.at_bound {
                    Line::warn(format!("{text} ⚠ at bound"))
                } else {
                    Line::plain(text)
                }
            }
            (false, None) => Line::warn(format!(
                "{} = {}{unit}: not identified",
                p.id,
                significant(p.value, 3)
            )),
        };
        lines.push(line);
    }
    lines.push(Line::plain(match report.vaf_pct {
        Some(vaf) => format!("VAF = {vaf:.1} %"),
        None => "VAF: not available".into(),
    }));
    lines.push(Line::plain(format!(
        "fit band {}–{} Hz ({} frequencies)",
        super::ticks::label(report.band_hz[0], 3),
        super::ticks::label(report.band_hz[1], 3),
        report.frequencies_used
    )));
    if let Some(note) = &report.sem_note {
        lines.push(Line::warn(format!("⚠ {note}")));
    }
}

/// Words of `text` in lines at most `width` px wide.
fn wrap(metrics: &Metrics, text: &str, size: f64, width: f64) -> Vec<String> {
    let mut out = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let candidate = if line.is_empty() {
            word.to_string()
        } else {
            format!("{line} {word}")
        };
        if !line.is_empty() && metrics.width(&candidate, size) > width {
            out.push(std::mem::take(&mut line));
            line = word.to_string();
        } else {
            line = candidate;
        }
    }
    if !line.is_empty() {
        out.push(line);
    }
    out
}

/// The side column at (x0, top), wrapped to `width`; set smaller (down to
/// 60 %) when it would not fit `height`.
fn draw_column(
    canvas: &mut Canvas,
    column: &[Line],
    x0: f64,
    top: f64,
    width: f64,
    height: f64,
    size: f64,
) {
    let metrics = Metrics::get();
    let layout = |size: f64| {
        let swatch_w = size * 1.8;
        let step = (metrics.ascent(size) + metrics.descent(size)) * 1.15;
        let mut placed = Vec::new();
        let mut y = top + metrics.ascent(size);
        for line in column {
            if line.gap_before {
                y += step * 0.5;
            }
            let indent = if line.swatch.is_some() { swatch_w } else { 0.0 };
            for (k, part) in wrap(&metrics, &line.text, size, width - indent)
                .into_iter()
                .enumerate()
            {
                if k > 0 {
                    y += step;
                }
                placed.push((line, k == 0, indent, y, part));
            }
            y += step;
        }
        (placed, y - step - top)
    };
    let start = size;
    let mut size = size;
    let mut placed = layout(size);
    while placed.1 > height && size > 0.6 * start {
        size *= 0.92;
        placed = layout(size);
    }
    let swatch_w = size * 1.8;
    for (line, first, indent, y, part) in placed.0 {
        if let (true, Some((colour, area))) = (first, line.swatch) {
            let mid = y - metrics.ascent(size) * 0.35;
            if area {
                canvas.rect(
                    x0,
                    mid - size * 0.4,
                    swatch_w * 0.8,
                    size * 0.8,
                    colour,
                    None,
                    "legend-swatch",
                );
            } else {
                canvas.line((x0, mid), (x0 + swatch_w * 0.8, mid), colour, 2.0);
            }
        }
        canvas.text(
            x0 + indent,
            y,
            size,
            Anchor::Start,
            false,
            line.colour,
            "side",
            &part,
        );
    }
}

/// The Bode figure as SVG text.
pub fn bode_svg(bode: &Bode) -> Result<String, PlotError> {
    if bode
        .series
        .iter()
        .all(|s| s.points.is_empty() && s.fit.is_none())
    {
        return Err(PlotError::NoPoints);
    }
    let several = bode.series.len() > 1;
    let f_hi = upper_limit(bode);
    let mut prepared: Vec<Prepared> = bode.series.iter().map(|s| prepare(s, f_hi)).collect();

    // The frequency axis: the points shown and the fit bands, with a margin.
    let bands: Vec<[f64; 2]> = bode
        .series
        .iter()
        .filter_map(|s| s.fit.map(|f| f.band_hz))
        .collect();
    let (lo, hi) = extent(
        prepared
            .iter()
            .flat_map(|p| p.points.iter().map(|q| q.f_hz))
            .chain(bands.iter().flat_map(|b| b.iter().copied()))
            .filter(|f| *f > 0.0),
    );
    if !lo.is_finite() {
        return Err(PlotError::NoPointsInRange {
            lo_hz: 0.0,
            hi_hz: f_hi,
        });
    }
    let (x_lo, x_hi) = (lo / X_MARGIN, hi * X_MARGIN);
    for p in &mut prepared {
        if let Some(fit) = p.series.fit {
            let reference = p.points.first().map_or(0.0, |q| q.phase_deg);
            p.curve = model_curve(fit, x_lo, x_hi, reference)?;
        }
    }

    // Value ranges.
    let (g_lo, g_hi) = extent(
        prepared
            .iter()
            .flat_map(|p| {
                p.points
                    .iter()
                    .flat_map(|q| {
                        let band = q.gain_ci95.unwrap_or([q.gain, q.gain]);
                        [q.gain, band[0], band[1]]
                    })
                    .chain(p.band.iter().flat_map(|b| [b.1, b.2]))
                    .chain(p.curve.iter().map(|c| c.1))
            })
            .filter(|v| *v > 0.0),
    );
    let (g_lo, g_hi) = if g_lo.is_finite() {
        (g_lo / 1.3, g_hi * 1.3)
    } else {
        (0.1, 10.0)
    };
    let (g_lo, g_hi) = if g_hi / g_lo < 3.0 {
        (g_lo / 2.0, g_hi * 2.0)
    } else {
        (g_lo, g_hi)
    };
    // Phase bands wider than ±90° (phase nearly undetermined) do not set the range.
    let (p_lo, p_hi) = extent(prepared.iter().flat_map(|p| {
        p.points
            .iter()
            .flat_map(|q| {
                let band = q
                    .phase_ci95_deg
                    .filter(|b| b[1] - b[0] < 180.0)
                    .unwrap_or([q.phase_deg, q.phase_deg]);
                [q.phase_deg, band[0], band[1]]
            })
            .chain(p.band.iter().flat_map(|b| [b.3, b.4]))
            .chain(p.curve.iter().map(|c| c.2))
            .collect::<Vec<_>>()
    }));
    let (p_lo, p_hi) = if p_lo.is_finite() {
        (p_lo, p_hi)
    } else {
        (-180.0, 0.0)
    };

    // Layout: title, three stacked panels, the side column.
    let figure = bode.figure;
    let base = figure.font_px();
    let sizes = Type {
        label: base,
        title: base * 1.1,
    };
    let metrics = Metrics::get();
    let (w, h) = (figure.width_px, figure.height_px);
    let pad = base;
    let title_size = base * 1.3;
    let top = pad + metrics.ascent(title_size) + metrics.descent(title_size) + pad * 0.5;
    let bottom = Panel::bottom_room(&metrics, sizes) + pad * 0.5;
    // Labels at the panels' ends reach half a line beyond them.
    let gap = (metrics.ascent(base) + metrics.descent(base)) * 1.25;
    let available = (h - top - bottom - 2.0 * gap).max(30.0);
    let heights = [available * 0.4, available * 0.35, available * 0.25];

    let line_height = |s: f64| metrics.ascent(s) + metrics.descent(s);
    let vertical = |_: &str| line_height(sizes.label);
    let room = Room {
        extent: &vertical,
        gap_px: base * 0.6,
    };
    let gain_ticks = log_ticks(g_lo, g_hi, heights[0], &room);
    let (p_lo, p_hi, phase_ticks) = phase_axis(p_lo, p_hi, heights[1], &room);
    let coherence_ticks = linear_ticks(
        0.0,
        1.0,
        heights[2] * (1.0 / 1.05),
        &room,
        &[1.0, 2.0, 2.5, 5.0],
    );

    let left = [&gain_ticks, &phase_ticks, &coherence_ticks]
        .iter()
        .map(|t| Panel::left_room(&metrics, sizes, t))
        .fold(0.0, f64::max)
        + pad * 0.5;

    // Side column: legend, parameters, warnings.
    let column_size = base * 0.95;
    let mut column: Vec<Line> = Vec::new();
    let has_bars = !several
        && prepared
            .iter()
            .any(|p| p.series.spread.is_none() && p.points.iter().any(|q| q.gain_ci95.is_some()));
    for (i, p) in prepared.iter().enumerate() {
        let c = colours(i, several);
        if !p.points.is_empty() {
            column.push(Line {
                swatch: Some((c.measured, false)),
                gap_before: i > 0,
                ..Line::plain(p.series.label.clone())
            });
        }
        if let Some(spread) = &p.series.spread {
            column.push(Line {
                swatch: Some((c.measured, true)),
                ..Line::plain(spread.legend())
            });
        }
        if has_bars && p.series.spread.is_none() {
            column.push(Line {
                swatch: Some((c.bars, false)),
                ..Line::plain("95 % band (Peterka)")
            });
        }
        if let Some(fit) = p.series.fit {
            let label = if p.points.is_empty() {
                p.series.label.clone()
            } else {
                "fitted model".to_string()
            };
            column.push(Line {
                swatch: Some((c.fit, false)),
                ..Line::plain(format!("{label} ({})", fit.model))
            });
        }
    }
    if !bands.is_empty() {
        column.push(Line {
            swatch: Some((super::panel::SHADE, true)),
            ..Line::plain("fit band")
        });
    }
    for p in &prepared {
        if let Some(fit) = p.series.fit {
            if several {
                column.push(Line {
                    gap_before: true,
                    ..Line::plain(format!("{}:", p.series.label))
                });
            }
            parameter_lines(fit, &mut column);
        }
    }
    let warnings: Vec<&String> = prepared.iter().flat_map(|p| &p.series.warnings).collect();
    if !warnings.is_empty() {
        column.push(Line {
            gap_before: true,
            ..Line::warn("Warnings")
        });
        for warning in warnings {
            column.push(Line::warn(format!("⚠ {warning}")));
        }
    }
    let natural = |size: f64| {
        column
            .iter()
            .map(|l| {
                metrics.width(&l.text, size) + if l.swatch.is_some() { size * 1.8 } else { 0.0 }
            })
            .fold(0.0, f64::max)
    };
    let column_w = natural(column_size).min(w * 0.34);
    let plot_w = (w - left - column_w - 1.5 * pad).max(40.0);
    let x_extent = |s: &str| metrics.width(s, sizes.label);
    let x_room = Room {
        extent: &x_extent,
        gap_px: base * 0.8,
    };
    let x_ticks = log_ticks(x_lo, x_hi, plot_w, &x_room);
    let x_axis = Axis {
        lo: x_lo,
        hi: x_hi,
        scale: Scale::Log,
        ticks: x_ticks,
        title: "Frequency (Hz)".into(),
        short_title: None,
    };
    let mut y = top;
    let mut panel = |lo: f64,
                     hi: f64,
                     scale: Scale,
                     ticks: Ticks,
                     (title, short): (&str, &str),
                     height: f64| {
        let p = Panel {
            x: left,
            y,
            w: plot_w,
            h: height,
            x_axis: x_axis.clone(),
            y_axis: Axis {
                lo,
                hi,
                scale,
                ticks,
                title: title.into(),
                short_title: Some(short.into()),
            },
            sizes,
        };
        y += height + gap;
        p
    };
    let gain = panel(
        g_lo,
        g_hi,
        Scale::Log,
        gain_ticks,
        ("Gain (BS/SS, unitless)", "Gain (BS/SS)"),
        heights[0],
    );
    let phase = panel(
        p_lo,
        p_hi,
        Scale::Linear,
        phase_ticks,
        ("Phase (deg)", "Phase (°)"),
        heights[1],
    );
    let coherence = panel(
        0.0,
        1.05,
        Scale::Linear,
        coherence_ticks,
        ("Coherence γ² (unitless)", "Coherence γ²"),
        heights[2],
    );

    let mut canvas = Canvas::new(w, h);
    canvas.text(
        left + plot_w / 2.0,
        pad + metrics.ascent(title_size),
        title_size,
        Anchor::Middle,
        false,
        BLACK,
        "title",
        &bode.title,
    );
    for (k, panel) in [&gain, &phase, &coherence].into_iter().enumerate() {
        for band in &bands {
            panel.shade_x(&mut canvas, band[0], band[1], "fit-band");
        }
        panel.draw_axes(&mut canvas, k == 2);
    }
    for (i, p) in prepared.iter().enumerate() {
        let c = colours(i, several);
        gain.clipped(&mut canvas, |panel, canvas| {
            if !p.band.is_empty() {
                let data: Vec<_> = p.band.iter().map(|b| (b.0, b.1, b.2)).collect();
                panel.band(canvas, &data, c.measured, "spread");
            } else if has_bars {
                panel.bars(
                    canvas,
                    p.points
                        .iter()
                        .filter_map(|q| q.gain_ci95.map(|b| (q.f_hz, b[0], b[1]))),
                    c.bars,
                    "ci95",
                );
            }
            panel.line(
                canvas,
                p.points.iter().map(|q| (q.f_hz, q.gain)),
                c.measured,
                1.2,
                "measured",
            );
            panel.markers(
                canvas,
                p.points.iter().map(|q| (q.f_hz, q.gain)),
                2.5,
                c.measured,
                "measured",
            );
            panel.line(
                canvas,
                p.curve.iter().map(|q| (q.0, q.1)),
                c.fit,
                2.0,
                "fitted",
            );
        });
        phase.clipped(&mut canvas, |panel, canvas| {
            if !p.band.is_empty() {
                let data: Vec<_> = p.band.iter().map(|b| (b.0, b.3, b.4)).collect();
                panel.band(canvas, &data, c.measured, "spread");
            } else if has_bars {
                panel.bars(
                    canvas,
                    p.points
                        .iter()
                        .filter_map(|q| q.phase_ci95_deg.map(|b| (q.f_hz, b[0], b[1]))),
                    c.bars,
                    "ci95",
                );
            }
            panel.line(
                canvas,
                p.points.iter().map(|q| (q.f_hz, q.phase_deg)),
                c.measured,
                1.2,
                "measured",
            );
            panel.markers(
                canvas,
                p.points.iter().map(|q| (q.f_hz, q.phase_deg)),
                2.5,
                c.measured,
                "measured",
            );
            panel.line(
                canvas,
                p.curve.iter().map(|q| (q.0, q.2)),
                c.fit,
                2.0,
                "fitted",
            );
        });
        coherence.clipped(&mut canvas, |panel, canvas| {
            panel.line(
                canvas,
                p.points.iter().map(|q| (q.f_hz, q.coherence)),
                c.measured,
                1.2,
                "measured",
            );
            panel.markers(
                canvas,
                p.points.iter().map(|q| (q.f_hz, q.coherence)),
                2.5,
                c.measured,
                "measured",
            );
        });
    }

    draw_column(
        &mut canvas,
        &column,
        left + plot_w + pad,
        top,
        column_w,
        h - top,
        column_size,
    );
    Ok(canvas.finish())
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    #[test]
    fn values_follow_the_sem_to_two_significant_figures() {
        // 1030 ± 98.93: the SEM's second figure is the units.
        assert_eq!(with_sem(1030.4, 98.93), ("1030".into(), "99".into()));
        assert_eq!(with_sem(2.14567, 0.01234), ("2.146".into(), "0.012".into()));
        assert_eq!(with_sem(45678.0, 1234.0), ("45700".into(), "1200".into()));
        assert_eq!(with_sem(0.1, 0.25), ("0.1".into(), "0.25".into()));
        assert_eq!(significant(2.1449, 3), "2.14");
        assert_eq!(significant(1234.0, 3), "1230");
    }

    #[test]
    fn model_phase_is_continuous_and_starts_near_the_reference() {
        // Phases −170°, 170°, 150°: continuous as −170, −190, −210; with a
        // reference of 180° the curve starts at −170 + 360 = 190.
        let h: Vec<Complex64> = [-170.0f64, 170.0, 150.0]
            .iter()
            .map(|d| Complex64::from_polar(1.0, d.to_radians()))
            .collect();
        let phase = continuous_phase_deg(&h, 180.0);
        for (got, want) in phase.iter().zip([190.0, 170.0, 150.0]) {
            assert!((got - want).abs() < 1e-9, "{got} vs {want}");
        }
        let phase = continuous_phase_deg(&h, 0.0);
        for (got, want) in phase.iter().zip([-170.0, -190.0, -210.0]) {
            assert!((got - want).abs() < 1e-9, "{got} vs {want}");
        }
    }

    #[test]
    fn ci95_band_uses_students_t() {
        // n = 5: t(0.975, 4) = 2.776445; /√5 = 1.241664.
        let spread = Spread {
            kind: SpreadKind::Ci95,
            members: 5,
            gain_sd: vec![],
            phase_sd_deg: vec![],
        };
        assert!((spread.multiplier() - 1.241664).abs() < 1e-5);
    }
}
