//! The drawing primitives of every figure: an SVG [`Canvas`] that writes
//! elements as text, and the [`Panel`] helper, one plot area with its two
//! axes (linear or log), grid at the labelled ticks, tick labels, axis
//! titles and clipped series. Bode and time plots are stacks of panels.

use super::font::{Metrics, FONT_FAMILY};
use super::ticks::Ticks;
use std::fmt::Write;

/// Colours, as SVG writes them.
pub(crate) const BLACK: &str = "#000000";
pub(crate) const GRID: &str = "#DDDDDD";
pub(crate) const SHADE: &str = "#F0F0F0";
pub(crate) const WARNING: &str = "#B35900";

/// Where a text's x position is: its start, middle or end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Anchor {
    Start,
    Middle,
    End,
}

impl Anchor {
    fn svg(self) -> &'static str {
        match self {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        }
    }
}

/// An SVG document being written.
pub(crate) struct Canvas {
    out: String,
    clips: usize,
    pub metrics: Metrics,
}

/// Coordinates with two decimals: enough at any size, and stable bytes.
fn n(v: f64) -> String {
    let text = format!("{v:.2}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".into()
    } else {
        text.to_string()
    }
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

impl Canvas {
    pub(crate) fn new(width: f64, height: f64) -> Canvas {
        let mut out = String::new();
        let _ = write!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="{FONT_FAMILY}">"#,
            w = n(width),
            h = n(height)
        );
        out.push('\n');
        let _ = writeln!(
            out,
            r##"<rect x="0" y="0" width="{}" height="{}" fill="#FFFFFF"/>"##,
            n(width),
            n(height)
        );
        Canvas {
            out,
            clips: 0,
            metrics: Metrics::get(),
        }
    }

    pub(crate) fn finish(mut self) -> String {
        self.out.push_str("</svg>\n");
        self.out
    }

    /// Text whose baseline starts (or is centred, or ends) at (x, y);
    /// `vertical` turns it 90° anticlockwise about that point.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn text(
        &mut self,
        x: f64,
        y: f64,
        size: f64,
        anchor: Anchor,
        vertical: bool,
        fill: &str,
        class: &str,
        text: &str,
    ) {
        let rotate = if vertical {
            format!(r#" transform="rotate(-90 {} {})""#, n(x), n(y))
        } else {
            String::new()
        };
        let _ = writeln!(
            self.out,
            r#"<text class="{class}" x="{}" y="{}" font-size="{}" text-anchor="{}" fill="{fill}"{rotate}>{}</text>"#,
            n(x),
            n(y),
            n(size),
            anchor.svg(),
            escape(text)
        );
    }

    pub(crate) fn line(&mut self, a: (f64, f64), b: (f64, f64), stroke: &str, width: f64) {
        let _ = writeln!(
            self.out,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{stroke}" stroke-width="{}"/>"#,
            n(a.0),
            n(a.1),
            n(b.0),
            n(b.1),
            n(width)
        );
    }

    #[allow(clippy::too_many_arguments)]
    pub(crate) fn rect(
        &mut self,
        x: f64,
        y: f64,
        w: f64,
        h: f64,
        fill: &str,
        stroke: Option<&str>,
        class: &str,
    ) {
        let stroke = stroke.map_or(String::new(), |s| {
            format!(r#" stroke="{s}" stroke-width="1""#)
        });
        let _ = writeln!(
            self.out,
            r#"<rect class="{class}" x="{}" y="{}" width="{}" height="{}" fill="{fill}"{stroke}/>"#,
            n(x),
            n(y),
            n(w.max(0.0)),
            n(h.max(0.0))
        );
    }

    pub(crate) fn polyline(
        &mut self,
        points: &[(f64, f64)],
        stroke: &str,
        width: f64,
        class: &str,
    ) {
        if points.len() < 2 {
            return;
        }
        let _ = writeln!(
            self.out,
            r#"<polyline class="{class}" points="{}" fill="none" stroke="{stroke}" stroke-width="{}" stroke-linejoin="round"/>"#,
            join(points),
            n(width)
        );
    }

    pub(crate) fn polygon(&mut self, points: &[(f64, f64)], fill: &str, opacity: f64, class: &str) {
        if points.len() < 3 {
            return;
        }
        let _ = writeln!(
            self.out,
            r#"<polygon class="{class}" points="{}" fill="{fill}" fill-opacity="{}" stroke="none"/>"#,
            join(points),
            n(opacity)
        );
    }

    pub(crate) fn circle(&mut self, c: (f64, f64), r: f64, fill: &str, class: &str) {
        let _ = writeln!(
            self.out,
            r#"<circle class="{class}" cx="{}" cy="{}" r="{}" fill="{fill}"/>"#,
            n(c.0),
            n(c.1),
            n(r)
        );
    }

    /// Starts a group clipped to the rectangle; close it with [`Canvas::end_group`].
    fn begin_clip(&mut self, x: f64, y: f64, w: f64, h: f64) {
        self.clips += 1;
        let id = self.clips;
        let _ = writeln!(
            self.out,
            r#"<clipPath id="clip{id}"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath><g clip-path="url(#clip{id})">"#,
            n(x),
            n(y),
            n(w),
            n(h)
        );
    }

    fn end_group(&mut self) {
        self.out.push_str("</g>\n");
    }
}

fn join(points: &[(f64, f64)]) -> String {
    points
        .iter()
        .map(|(x, y)| format!("{},{}", n(*x), n(*y)))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Linear or logarithmic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scale {
    Linear,
    Log,
}

/// One axis: its range, scale, ticks and title.
#[derive(Debug, Clone)]
pub(crate) struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub scale: Scale,
    pub ticks: Ticks,
    pub title: String,
    /// Used when `title` is longer than the panel (vertical titles of short panels).
    pub short_title: Option<String>,
}

impl Axis {
    /// Position of `v` from 0 (lo) to 1 (hi); NaN outside a log axis' domain.
    fn fraction(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => (v - self.lo) / (self.hi - self.lo),
            Scale::Log if v > 0.0 => (v.ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln()),
            Scale::Log => f64::NAN,
        }
    }
}

/// Sizes every panel uses, in px.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Type {
    /// Tick labels and legend.
    pub label: f64,
    /// Axis titles.
    pub title: f64,
}

/// A plot area at (x, y) of w × h px with its axes; the labels and titles
/// are drawn outside it (left and below).
pub(crate) struct Panel {
    pub x: f64,
    pub y: f64,
    pub w: f64,
    pub h: f64,
    pub x_axis: Axis,
    pub y_axis: Axis,
    pub sizes: Type,
}

/// Gap between a tick label and the axis, and tick length, in px.
pub(crate) const TICK_PX: f64 = 5.0;

impl Panel {
    pub(crate) fn px(&self, v: f64) -> f64 {
        self.x + self.x_axis.fraction(v) * self.w
    }

    pub(crate) fn py(&self, v: f64) -> f64 {
        self.y + self.h - self.y_axis.fraction(v) * self.h
    }

    fn point(&self, (x, y): (f64, f64)) -> Option<(f64, f64)> {
        let p = (self.px(x), self.py(y));
        (p.0.is_finite() && p.1.is_finite()).then_some(p)
    }

    /// Grid at labelled ticks, the frame, ticks, labels and titles. The x
    /// labels and title only when `x_labels` (stacked panels share them).
    pub(crate) fn draw_axes(&self, canvas: &mut Canvas, x_labels: bool) {
        let bottom = self.y + self.h;
        for t in &self.x_axis.ticks.major {
            let x = self.px(t.value);
            canvas.line((x, self.y), (x, bottom), GRID, 1.0);
        }
        for t in &self.y_axis.ticks.major {
            let y = self.py(t.value);
            canvas.line((self.x, y), (self.x + self.w, y), GRID, 1.0);
        }
        canvas.rect(self.x, self.y, self.w, self.h, "none", Some(BLACK), "frame");
        let size = self.sizes.label;
        let ascent = canvas.metrics.ascent(size);
        for t in &self.x_axis.ticks.major {
            let x = self.px(t.value);
            canvas.line((x, bottom), (x, bottom + TICK_PX), BLACK, 1.0);
            if x_labels {
                canvas.text(
                    x,
                    bottom + TICK_PX + 2.0 + ascent,
                    size,
                    Anchor::Middle,
                    false,
                    BLACK,
                    "tick x",
                    &t.label,
                );
            }
        }
        for &v in &self.x_axis.ticks.minor {
            let x = self.px(v);
            canvas.line((x, bottom), (x, bottom + TICK_PX / 2.0), BLACK, 0.8);
        }
        for t in &self.y_axis.ticks.major {
            let y = self.py(t.value);
            canvas.line((self.x - TICK_PX, y), (self.x, y), BLACK, 1.0);
            // Centred on the tick: the digits' height is about 0.73 em.
            canvas.text(
                self.x - TICK_PX - 3.0,
                y + 0.36 * size,
                size,
                Anchor::End,
                false,
                BLACK,
                "tick y",
                &t.label,
            );
        }
        for &v in &self.y_axis.ticks.minor {
            let y = self.py(v);
            canvas.line((self.x - TICK_PX / 2.0, y), (self.x, y), BLACK, 0.8);
        }
        let title = self.sizes.title;
        if x_labels {
            let y = bottom
                + TICK_PX
                + 2.0
                + ascent
                + canvas.metrics.descent(size)
                + 4.0
                + canvas.metrics.ascent(title);
            canvas.text(
                self.x + self.w / 2.0,
                y,
                title,
                Anchor::Middle,
                false,
                BLACK,
                "axis-title x",
                &self.x_axis.title,
            );
        }
        let widest = self
            .y_axis
            .ticks
            .major
            .iter()
            .map(|t| canvas.metrics.width(&t.label, size))
            .fold(0.0, f64::max);
        let x = self.x - TICK_PX - 3.0 - widest - 6.0 - canvas.metrics.descent(title);
        let (text, size) = self.y_title(&canvas.metrics);
        canvas.text(
            x,
            self.y + self.h / 2.0,
            size,
            Anchor::Middle,
            true,
            BLACK,
            "axis-title y",
            &text,
        );
    }

    /// The vertical title that fits the panel's height: the full one, the
    /// short one, or the short one set smaller.
    fn y_title(&self, metrics: &Metrics) -> (String, f64) {
        let size = self.sizes.title;
        let room = self.h - 4.0;
        let full = &self.y_axis.title;
        if metrics.width(full, size) <= room {
            return (full.clone(), size);
        }
        let short = self.y_axis.short_title.as_ref().unwrap_or(full);
        let width = metrics.width(short, size);
        (
            short.clone(),
            if width <= room {
                size
            } else {
                size * room / width
            },
        )
    }

    /// Room the left side needs for labels and title, in px.
    pub(crate) fn left_room(metrics: &Metrics, sizes: Type, ticks: &Ticks) -> f64 {
        let widest = ticks
            .major
            .iter()
            .map(|t| metrics.width(&t.label, sizes.label))
            .fold(0.0, f64::max);
        TICK_PX
            + 3.0
            + widest
            + 6.0
            + metrics.ascent(sizes.title)
            + metrics.descent(sizes.title)
            + 4.0
    }

    /// Room below for x labels and title, in px.
    pub(crate) fn bottom_room(metrics: &Metrics, sizes: Type) -> f64 {
        TICK_PX
            + 2.0
            + metrics.ascent(sizes.label)
            + metrics.descent(sizes.label)
            + 4.0
            + metrics.ascent(sizes.title)
            + metrics.descent(sizes.title)
            + 4.0
    }

    /// A vertical stripe from x = a to b (the fitted band), behind the series.
    pub(crate) fn shade_x(&self, canvas: &mut Canvas, a: f64, b: f64, class: &str) {
        let (x0, x1) = (self.px(a).max(self.x), self.px(b).min(self.x + self.w));
        if x1 > x0 {
            canvas.rect(x0, self.y, x1 - x0, self.h, SHADE, None, class);
        }
    }

    /// Runs `draw` with everything clipped to the plot area.
    pub(crate) fn clipped(&self, canvas: &mut Canvas, draw: impl FnOnce(&Panel, &mut Canvas)) {
        canvas.begin_clip(self.x, self.y, self.w, self.h);
        draw(self, canvas);
        canvas.end_group();
    }

    pub(crate) fn line(
        &self,
        canvas: &mut Canvas,
        data: impl Iterator<Item = (f64, f64)>,
        stroke: &str,
        width: f64,
        class: &str,
    ) {
        let points: Vec<_> = data.filter_map(|p| self.point(p)).collect();
        canvas.polyline(&points, stroke, width, class);
    }

    pub(crate) fn markers(
        &self,
        canvas: &mut Canvas,
        data: impl Iterator<Item = (f64, f64)>,
        r: f64,
        fill: &str,
        class: &str,
    ) {
        for p in data.filter_map(|p| self.point(p)) {
            canvas.circle(p, r, fill, class);
        }
    }

    /// Vertical bars from lo to hi at x (a per-point confidence interval).
    pub(crate) fn bars(
        &self,
        canvas: &mut Canvas,
        data: impl Iterator<Item = (f64, f64, f64)>,
        stroke: &str,
        class: &str,
    ) {
        for (x, lo, hi) in data {
            let lo = if self.y_axis.scale == Scale::Log {
                lo.max(self.y_axis.lo * 1e-3)
            } else {
                lo
            };
            if let (Some(a), Some(b)) = (self.point((x, lo)), self.point((x, hi))) {
                canvas.polyline(&[a, b], stroke, 3.0, class);
            }
        }
    }

    /// A band between lower and upper curves over the same x.
    pub(crate) fn band(
        &self,
        canvas: &mut Canvas,
        data: &[(f64, f64, f64)],
        fill: &str,
        class: &str,
    ) {
        let floor = if self.y_axis.scale == Scale::Log {
            self.y_axis.lo * 1e-3
        } else {
            f64::NEG_INFINITY
        };
        let upper = data.iter().filter_map(|&(x, _, hi)| self.point((x, hi)));
        let lower = data
            .iter()
            .rev()
            .filter_map(|&(x, lo, _)| self.point((x, lo.max(floor))));
        let outline: Vec<_> = upper.chain(lower).collect();
        canvas.polygon(&outline, fill, 0.25, class);
    }
}
