//! Frequency binning: which odd harmonics are averaged into one FRF point.
//!
//! The spectra (not the FRF) are averaged within a group before dividing, so
//! a group behaves like one harmonic with more degrees of freedom.
//!
//! * `none`: every excited odd harmonic is its own point.
//! * `peterka`: Peterka's partially overlapping frequency averaging. For the
//!   80-state, 20 s PRTS (odd harmonics 0.05, 0.15, … Hz) the groups, as
//!   1-based positions in the list of odd harmonics, are 1; 2; 3–4; 4–5;
//!   5–7; 6–9; 8–11; 10–13; 12–16; 16–20; 20–25 (after Peterka's lab
//!   code as used in the seed paper; Pasma et al. 2018). Position p of that
//!   list is the frequency (2p − 1)·0.05 Hz, so group a–b is exactly the set
//!   of odd harmonics in the frequency band [(a − 1)·0.1, b·0.1) Hz. Those
//!   bands are what this module stores ([`PETERKA_GROUPS_80`] and
//!   [`peterka_band_hz`]); applied to the 80-state 20 s sequence they give
//!   the table above exactly, and applied to any other period they give the
//!   corresponding grouping at the same frequencies.
//!
//!   242-state sequence (0.25 s states, 60.5 s, Peterka 2002 J Neurophysiol
//!   88:1097): we found no published harmonic grouping for it (searched the
//!   available paper and code corpora; Peterka 2002 reports the averaged
//!   points but not the member lists), so the grouping used is the one the
//!   80-state bands give, chosen so that FRFs from both sequences are
//!   reported at the same eleven frequencies and can be compared point by
//!   point. In positions of the 242-state odd-harmonic list
//!   ((2p − 1)/60.5 Hz) it is 1–3; 4–6; 7–12; 10–15; 13–21; 16–27; 22–33;
//!   28–39; 34–48; 46–60; 58–76 (centres 0.050, 0.149, 0.298, 0.397, 0.545,
//!   0.694, 0.893, 1.091, 1.339, 1.736, 2.198 Hz; the test
//!   `peterka_242_grouping_follows_the_80_state_bands` checks this list).
//!   Harmonics above the last band (2.5 Hz) are not reported, and a band is
//!   only used when all of its harmonics are analysed (below `f_max` and
//!   Nyquist).
//! * `log`: about `points_per_decade` points per decade: harmonic k goes to
//!   bin ⌈points_per_decade · log10 k⌉, so the lowest harmonic is always its
//!   own point and the low harmonics, whose spacing is coarser than a bin,
//!   stay unmerged; groups do not overlap.

use super::SpectralError;

/// Peterka's 80-state groups as inclusive 1-based positions in the list of
/// odd harmonics.
pub const PETERKA_GROUPS_80: [(usize, usize); 11] = [
    (1, 1),
    (2, 2),
    (3, 4),
    (4, 5),
    (5, 7),
    (6, 9),
    (8, 11),
    (10, 13),
    (12, 16),
    (16, 20),
    (20, 25),
];

/// Odd-harmonic spacing of the 80-state 20 s PRTS, in Hz: 2 / 20 s.
const PETERKA_80_SPACING_HZ: f64 = 0.1;

/// Relative slack on band edges, so that a harmonic computed as k·fs/N that
/// lands on an edge up to rounding is assigned as if exact.
const EDGE_TOLERANCE: f64 = 1e-9;

/// The frequency band [low, high) in Hz that Peterka group `(a, b)` of the
/// 80-state table covers.
pub fn peterka_band_hz((a, b): (usize, usize)) -> (f64, f64) {
    (
        (a - 1) as f64 * PETERKA_80_SPACING_HZ,
        b as f64 * PETERKA_80_SPACING_HZ,
    )
}

/// How excited harmonics are grouped into FRF points.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Binning {
    #[default]
    None,
    Peterka,
    Log {
        points_per_decade: f64,
    },
}

/// Points per decade of `log` binning when none is given.
pub const DEFAULT_POINTS_PER_DECADE: f64 = 10.0;

impl Binning {
    /// The name used in JSON and on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            Binning::None => "none",
            Binning::Peterka => "peterka",
            Binning::Log { .. } => "log",
        }
    }

    /// Parses `none`, `peterka` or `log` (with `points_per_decade`, default
    /// [`DEFAULT_POINTS_PER_DECADE`]).
    pub fn parse(name: &str, points_per_decade: Option<f64>) -> Result<Self, SpectralError> {
        let binning = match name.trim().to_ascii_lowercase().as_str() {
            "none" => Binning::None,
            "peterka" => Binning::Peterka,
            "log" => Binning::Log {
                points_per_decade: points_per_decade.unwrap_or(DEFAULT_POINTS_PER_DECADE),
            },
            _ => {
                return Err(SpectralError::UnknownBinning {
                    value: name.to_string(),
                })
            }
        };
        binning.validate()?;
        Ok(binning)
    }

    pub fn validate(&self) -> Result<(), SpectralError> {
        if let Binning::Log { points_per_decade } = *self {
            if !(points_per_decade.is_finite() && (1.0..=1000.0).contains(&points_per_decade)) {
                return Err(SpectralError::PointsPerDecade {
                    value: points_per_decade,
                });
            }
        }
        Ok(())
    }

    /// Groups of harmonic numbers. `odd` are the odd harmonic numbers k
    /// (frequency k · `fundamental_hz`) analysed, ascending and contiguous
    /// from 1; each group lists members ascending. Groups may overlap
    /// (`peterka`).
    pub fn groups(&self, odd: &[usize], fundamental_hz: f64) -> Vec<Vec<usize>> {
        match *self {
            Binning::None => odd.iter().map(|&k| vec![k]).collect(),
            Binning::Peterka => peterka_groups(odd, fundamental_hz),
            Binning::Log { points_per_decade } => log_groups(odd, points_per_decade),
        }
    }
}

fn peterka_groups(odd: &[usize], fundamental_hz: f64) -> Vec<Vec<usize>> {
    let Some(&top) = odd.last() else {
        return Vec::new();
    };
    let in_band = |k: usize, (low, high): (f64, f64)| {
        let f = k as f64 * fundamental_hz;
        f >= low * (1.0 - EDGE_TOLERANCE) && f < high * (1.0 - EDGE_TOLERANCE)
    };
    PETERKA_GROUPS_80
        .iter()
        .map(|&group| peterka_band_hz(group))
        // A band is complete only if the next odd harmonic after the last
        // analysed one lies beyond it.
        .filter(|&(_, high)| (top + 2) as f64 * fundamental_hz >= high * (1.0 - EDGE_TOLERANCE))
        .map(|band| {
            odd.iter()
                .copied()
                .filter(|&k| in_band(k, band))
                .collect::<Vec<_>>()
        })
        .filter(|members| !members.is_empty())
        .collect()
}

fn log_groups(odd: &[usize], points_per_decade: f64) -> Vec<Vec<usize>> {
    let bin = |k: usize| (points_per_decade * (k as f64).log10() - EDGE_TOLERANCE).ceil() as i64;
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut current_bin = None;
    for &k in odd {
        let b = bin(k);
        match groups.last_mut() {
            Some(group) if current_bin == Some(b) => group.push(k),
            _ => {
                groups.push(vec![k]);
                current_bin = Some(b);
            }
        }
    }
    groups
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::InputError;

    fn odd_up_to(k_max: usize) -> Vec<usize> {
        (1..=k_max).step_by(2).collect()
    }

    /// 1-based position in the odd-harmonic list of harmonic number k.
    fn positions(group: &[usize]) -> (usize, usize) {
        (group[0].div_ceil(2), group[group.len() - 1].div_ceil(2))
    }

    #[test]
    fn peterka_80_state_groups_and_centres_match_the_published_table() {
        // 20 s period: fundamental 0.05 Hz; all odd harmonics to 5 Hz.
        let groups = Binning::Peterka.groups(&odd_up_to(99), 0.05);
        let table: Vec<(usize, usize)> = groups.iter().map(|g| positions(g)).collect();
        assert_eq!(table, PETERKA_GROUPS_80.to_vec());
        // Centres as printed in the issue.
        let expected = [
            0.05, 0.15, 0.30, 0.40, 0.55, 0.70, 0.90, 1.10, 1.35, 1.75, 2.20,
        ];
        for (group, want) in groups.iter().zip(expected) {
            let centre = group.iter().map(|&k| k as f64 * 0.05).sum::<f64>() / group.len() as f64;
            assert!((centre - want).abs() < 1e-12, "{centre} vs {want}");
        }
        // Each group is contiguous in the odd harmonics.
        for group in &groups {
            for pair in group.windows(2) {
                assert_eq!(pair[1], pair[0] + 2);
            }
        }
    }

    #[test]
    fn peterka_242_grouping_follows_the_80_state_bands() {
        let fundamental = 1.0 / 60.5;
        let groups = Binning::Peterka.groups(&odd_up_to(301), fundamental);
        let table: Vec<(usize, usize)> = groups.iter().map(|g| positions(g)).collect();
        // Worked by hand: position p is (2p − 1)/60.5 Hz; band a–b is
        // [(a−1)/10, b/10) Hz, i.e. 121(a−1) ≤ 20(2p − 1) < 121 b.
        assert_eq!(
            table,
            vec![
                (1, 3),
                (4, 6),
                (7, 12),
                (10, 15),
                (13, 21),
                (16, 27),
                (22, 33),
                (28, 39),
                (34, 48),
                (46, 60),
                (58, 76)
            ]
        );
    }

    #[test]
    fn peterka_drops_bands_that_are_not_fully_analysed() {
        // Odd harmonics up to 1.05 Hz (k = 21): the 10–13 band
        // [0.9, 1.3) Hz is incomplete, the 8–11 band [0.7, 1.1) Hz complete.
        let groups = Binning::Peterka.groups(&odd_up_to(21), 0.05);
        let table: Vec<(usize, usize)> = groups.iter().map(|g| positions(g)).collect();
        assert_eq!(table, PETERKA_GROUPS_80[..7].to_vec());
    }

    #[test]
    fn log_binning_keeps_the_lowest_harmonics_single_and_merges_above() {
        // 10 per decade: bin of k is ceil(10 log10 k). k=1→0, 3→5, 5→7, 7→9,
        // 9→10, 11→11, 13→12, 15→12, 17→13, 19→13, 21→14, 23→14, 25→14.
        let groups = Binning::Log {
            points_per_decade: 10.0,
        }
        .groups(&odd_up_to(25), 0.05);
        assert_eq!(
            groups,
            vec![
                vec![1],
                vec![3],
                vec![5],
                vec![7],
                vec![9],
                vec![11],
                vec![13, 15],
                vec![17, 19],
                vec![21, 23, 25]
            ]
        );
    }

    #[test]
    fn binning_names_parse_and_bad_values_are_rejected() {
        assert_eq!(Binning::parse("Peterka", None), Ok(Binning::Peterka));
        assert_eq!(
            Binning::parse("log", Some(5.0)),
            Ok(Binning::Log {
                points_per_decade: 5.0
            })
        );
        let e = Binning::parse("octave", None).unwrap_err();
        assert_eq!(e.field(), "binning");
        let e = Binning::parse("log", Some(0.0)).unwrap_err();
        assert_eq!(e.field(), "points_per_decade");
    }
}
