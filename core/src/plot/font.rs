//! The one font every figure is drawn and measured with: DejaVu Sans
//! (Bitstream Vera licence, `core/assets/fonts/LICENSE-DejaVu.txt`), embedded
//! in the binary so that SVG layout, PNG and PDF look the same on every
//! machine. Layout measures text with this font's advance widths, so labels
//! are placed where they will really be drawn.

/// The font file.
pub const FONT_TTF: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The family name written into the SVG (`font-family`); the PNG and PDF
/// renderers resolve it to [`FONT_TTF`].
pub const FONT_FAMILY: &str = "DejaVu Sans";

/// Horizontal and vertical metrics of the font at 1 px size.
pub(crate) struct Metrics {
    face: Option<ttf_parser::Face<'static>>,
}

impl Metrics {
    pub(crate) fn get() -> Metrics {
        Metrics {
            face: ttf_parser::Face::parse(FONT_TTF, 0).ok(),
        }
    }

    fn per_em(&self) -> f64 {
        self.face
            .as_ref()
            .map_or(2048.0, |f| f64::from(f.units_per_em()))
    }

    /// Width in px of `text` set at `size_px` (sum of advances, no kerning:
    /// SVG renderers add little kerning to digits, and layout keeps a gap).
    pub(crate) fn width(&self, text: &str, size_px: f64) -> f64 {
        let Some(face) = &self.face else {
            // The embedded font always parses; this is a safe overestimate.
            return 0.65 * size_px * text.chars().count() as f64;
        };
        let units: f64 = text
            .chars()
            .map(|c| {
                face.glyph_index(c)
                    .and_then(|g| face.glyph_hor_advance(g))
                    .map_or(0.6 * self.per_em(), f64::from)
            })
            .sum();
        units / self.per_em() * size_px
    }

    /// Height above the baseline of the tallest glyphs, in px at `size_px`.
    pub(crate) fn ascent(&self, size_px: f64) -> f64 {
        self.face.as_ref().map_or(0.76 * size_px, |f| {
            f64::from(f.ascender()) / self.per_em() * size_px
        })
    }

    /// Depth below the baseline, positive, in px at `size_px`.
    pub(crate) fn descent(&self, size_px: f64) -> f64 {
        self.face.as_ref().map_or(0.24 * size_px, |f| {
            -f64::from(f.descender()) / self.per_em() * size_px
        })
    }

    /// Whether the font has a glyph for `c`.
    #[cfg(test)]
    pub(crate) fn has(&self, c: char) -> bool {
        self.face
            .as_ref()
            .is_some_and(|f| f.glyph_index(c).is_some())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_font_has_every_symbol_the_figures_write() {
        let m = Metrics::get();
        for c in ['±', '−', 'γ', '²', '⚠', '–', '·', '°'] {
            assert!(m.has(c), "{c}");
        }
        // DejaVu Sans: digits advance 1303 of 2048 units, so "10" at 20 px
        // is 2·1303/2048·20 = 25.45 px wide.
        assert!(
            (m.width("10", 20.0) - 25.449).abs() < 0.01,
            "{}",
            m.width("10", 20.0)
        );
    }
}
