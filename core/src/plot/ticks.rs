//! Where an axis gets its labelled ticks and how the numbers read.
//!
//! Log axes label decades with 1-2-5 (0.05, 0.1, 0.2, 0.5, 1, 2), falling
//! back to decades only, then every other decade, when the labels would
//! touch at the axis' length in pixels; the other mantissas get short
//! unlabelled ticks (no grid lines, which drawn a few px apart read as a grey
//! stripe). Linear axes take the smallest 1-2-5 step whose labels keep a gap;
//! phase axes step by 45°, 90°, 180°, … and snap their range to the step.
//! Labels carry as few digits as the value needs: "0.05", "2", "−90".

/// A labelled tick.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tick {
    pub value: f64,
    pub label: String,
}

/// The ticks of one axis: labelled, and short unlabelled ones.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Ticks {
    pub major: Vec<Tick>,
    pub minor: Vec<f64>,
}

/// How much room labels need along the axis: for a horizontal axis their
/// width, for a vertical one their height; and the gap kept between two.
pub(crate) struct Room<'a> {
    pub extent: &'a dyn Fn(&str) -> f64,
    pub gap_px: f64,
}

impl Room<'_> {
    /// Whether labels at these pixel positions keep the gap.
    fn fits(&self, placed: &[(f64, &str)]) -> bool {
        placed.windows(2).all(|w| {
            let need = ((self.extent)(w[0].1) + (self.extent)(w[1].1)) / 2.0 + self.gap_px;
            (w[1].0 - w[0].0).abs() >= need
        })
    }
}

/// A number as a tick label: rounded to `decimals`, trailing zeros and a
/// trailing point dropped, a typographic minus, never "−0".
pub(crate) fn label(value: f64, decimals: usize) -> String {
    let text = format!("{value:.decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        Some(rest) => format!("\u{2212}{rest}"),
        None => text,
    }
}

/// Decimals needed to write multiples of `step` exactly.
fn decimals_for(step: f64) -> usize {
    let mut decimals = 0;
    while decimals < 9
        && ((step * 10f64.powi(decimals as i32)).round() - step * 10f64.powi(decimals as i32)).abs()
            > 1e-6
    {
        decimals += 1;
    }
    decimals
}

/// Log-axis ticks on [lo, hi] (lo > 0) drawn over `length_px`.
pub(crate) fn log_ticks(lo: f64, hi: f64, length_px: f64, room: &Room) -> Ticks {
    let position = |v: f64| (v.ln() - lo.ln()) / (hi.ln() - lo.ln()) * length_px;
    let first = lo.log10().floor() as i32;
    let last = hi.log10().ceil() as i32;
    let in_range = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let with = |mantissas: &[f64], decade_step: i32| -> Vec<Tick> {
        let mut ticks = Vec::new();
        for k in first..=last {
            if k.rem_euclid(decade_step) != 0 {
                continue;
            }
            for &m in mantissas {
                let value = m * 10f64.powi(k);
                if in_range(value) {
                    ticks.push(Tick {
                        value,
                        label: label(value, (-k).max(0) as usize),
                    });
                }
            }
        }
        ticks
    };
    let candidates: [(&[f64], i32); 5] = [
        (&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], 1),
        (&[1.0, 2.0, 5.0], 1),
        (&[1.0], 1),
        (&[1.0], 2),
        (&[1.0], 3),
    ];
    let fits = |ticks: &[Tick]| {
        let placed: Vec<(f64, &str)> = ticks
            .iter()
            .map(|t| (position(t.value), t.label.as_str()))
            .collect();
        room.fits(&placed)
    };
    // All nine mantissas only when 1-2-5 leaves fewer than two labels.
    let one_two_five = with(candidates[1].0, 1);
    let start = if one_two_five.len() < 2 { 0 } else { 1 };
    let mut major = None;
    for (mantissas, step) in &candidates[start..] {
        let ticks = with(mantissas, *step);
        if fits(&ticks) {
            major = Some(ticks);
            break;
        }
    }
    let major = major.unwrap_or_else(|| with(&[1.0], 3).into_iter().take(1).collect());
    if major.len() < 2 {
        // Less than a decade, and even its mantissas do not fit: linear ticks.
        let linear = linear_ticks(lo, hi, length_px, room, &[1.0, 2.0, 5.0]);
        if linear.major.len() >= 2 {
            return linear;
        }
    }
    // Short ticks at the other mantissas, where they are at least 4 px apart.
    let decade_px = length_px / (hi.log10() - lo.log10());
    let minor = if decade_px * (10f64.log10() - 9f64.log10()) >= 4.0 {
        (first..=last)
            .flat_map(|k| (1..10).map(move |m| f64::from(m) * 10f64.powi(k)))
            .filter(|v| in_range(*v) && !major.iter().any(|t| (t.value / v - 1.0).abs() < 1e-9))
            .collect()
    } else {
        Vec::new()
    };
    Ticks { major, minor }
}

/// Linear ticks on [lo, hi]: the smallest step `m·10^k` (m from `mantissas`)
/// whose labels fit.
pub(crate) fn linear_ticks(
    lo: f64,
    hi: f64,
    length_px: f64,
    room: &Room,
    mantissas: &[f64],
) -> Ticks {
    let span = hi - lo;
    if span <= 0.0 || !span.is_finite() {
        return Ticks::default();
    }
    let position = |v: f64| (v - lo) / span * length_px;
    let base = 10f64.powi((span / 50.0).log10().floor() as i32);
    let mut steps: Vec<f64> = (0..6)
        .flat_map(|e| mantissas.iter().map(move |m| m * base * 10f64.powi(e)))
        .collect();
    steps.sort_by(f64::total_cmp);
    let mut last = Ticks::default();
    for step in steps {
        let ticks = ticks_at(lo, hi, step);
        let placed: Vec<(f64, &str)> = ticks
            .major
            .iter()
            .map(|t| (position(t.value), t.label.as_str()))
            .collect();
        if room.fits(&placed) && ticks.major.len() <= 9 {
            return ticks;
        }
        last = ticks;
    }
    last
}

/// Multiples of `step` within [lo, hi].
fn ticks_at(lo: f64, hi: f64, step: f64) -> Ticks {
    let decimals = decimals_for(step);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    Ticks {
        major: (first..=last)
            .map(|i| {
                let value = i as f64 * step;
                Tick {
                    value,
                    label: label(value, decimals),
                }
            })
            .collect(),
        minor: Vec::new(),
    }
}

/// A phase axis: the range widened to multiples of the step, the step the
/// smallest of 45°, 90°, 180°, 360°, … whose labels fit and number at most
/// seven.
pub(crate) fn phase_axis(lo: f64, hi: f64, length_px: f64, room: &Room) -> (f64, f64, Ticks) {
    let mut step = 45.0;
    loop {
        let (a, b) = ((lo / step).floor() * step, (hi / step).ceil() * step);
        let (a, b) = if b - a < step { (a, a + step) } else { (a, b) };
        let ticks = ticks_at(a, b, step);
        let position = |v: f64| (v - a) / (b - a) * length_px;
        let placed: Vec<(f64, &str)> = ticks
            .major
            .iter()
            .map(|t| (position(t.value), t.label.as_str()))
            .collect();
        if (room.fits(&placed) && ticks.major.len() <= 7) || step > 1e6 {
            return (a, b, ticks);
        }
        step *= 2.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(ticks: &Ticks) -> Vec<&str> {
        ticks.major.iter().map(|t| t.label.as_str()).collect()
    }

    /// Labels 8 px wide per character, 4 px apart.
    fn chars_room() -> impl Fn(&str) -> f64 {
        |s: &str| 8.0 * s.chars().count() as f64
    }

    #[test]
    fn numbers_read_without_trailing_zeros() {
        assert_eq!(label(20.0, 1), "20");
        assert_eq!(label(-50.0, 1), "\u{2212}50");
        assert_eq!(label(0.05, 2), "0.05");
        assert_eq!(label(-0.0, 1), "0");
        assert_eq!(label(0.25, 2), "0.25");
    }

    #[test]
    fn log_axis_labels_one_two_five_when_there_is_room() {
        let extent = chars_room();
        let room = Room {
            extent: &extent,
            gap_px: 4.0,
        };
        // 0.04 … 2.5 Hz over 600 px: 1.8 decades, 330 px each; "0.05" is
        // 32 px wide, the narrowest gap (1→2) is 0.301·330 = 100 px.
        let ticks = log_ticks(0.04, 2.5, 600.0, &room);
        assert_eq!(labels(&ticks), ["0.05", "0.1", "0.2", "0.5", "1", "2"]);
        // Unlabelled ticks at the other mantissas (0.3, 0.4, …), none at a label.
        assert!(ticks.minor.iter().any(|v| (v - 0.3).abs() < 1e-12));
        assert!(!ticks.minor.iter().any(|v| (v - 0.5).abs() < 1e-12));
    }

    #[test]
    fn log_axis_falls_back_to_decades_when_small() {
        let extent = chars_room();
        let room = Room {
            extent: &extent,
            gap_px: 4.0,
        };
        // 0.01 … 100 over 120 px: 30 px a decade; "0.02" and "0.05" (32 px
        // each) would need 36 px but are 0.398·30 = 12 px apart; decades
        // "0.01" and "0.1" need 32 px and are 30 px apart: every other decade.
        let ticks = log_ticks(0.01, 100.0, 120.0, &room);
        assert_eq!(labels(&ticks), ["0.01", "1", "100"]);
    }

    #[test]
    fn phase_steps_by_45_or_more_and_snaps_the_range() {
        let extent = |_: &str| 14.0;
        let room = Room {
            extent: &extent,
            gap_px: 14.0,
        };
        // −200 … 10 over 300 px: 45° gives 7 labels 300/6 = 50 px apart (fits).
        let (lo, hi, ticks) = phase_axis(-200.0, 10.0, 300.0, &room);
        assert_eq!((lo, hi), (-225.0, 45.0));
        assert_eq!(
            labels(&ticks),
            [
                "\u{2212}225",
                "\u{2212}180",
                "\u{2212}135",
                "\u{2212}90",
                "\u{2212}45",
                "0",
                "45"
            ]
        );
        // Over 130 px, 45° puts labels 21.7 px apart (28 needed), 90° 32.5 px.
        let (lo, hi, ticks) = phase_axis(-200.0, 10.0, 130.0, &room);
        assert_eq!((lo, hi), (-270.0, 90.0));
        assert_eq!(
            labels(&ticks),
            ["\u{2212}270", "\u{2212}180", "\u{2212}90", "0", "90"]
        );
    }

    #[test]
    fn linear_axis_takes_the_smallest_step_that_fits() {
        let extent = chars_room();
        let room = Room {
            extent: &extent,
            gap_px: 4.0,
        };
        // 0 … 20 s over 400 px: step 2 puts "10" and "12" 40 px apart (need 20),
        // but step 1 gives 21 labels, more than 9; step 5 is the first with ≤ 9.
        let ticks = linear_ticks(0.0, 20.0, 400.0, &room, &[1.0, 2.0, 5.0]);
        assert_eq!(labels(&ticks), ["0", "5", "10", "15", "20"]);
    }
}
