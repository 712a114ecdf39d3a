//! What can be wrong with a request for a recording's FRF once the recording
//! itself is sound: the frequency limit, the binning, and a stimulus that does
//! not excite the harmonics the seed method needs (paper 001, eqs. 1–3).

use crate::error::{ErrorKind, InputError};
use crate::recording::RecordingError;
use std::borrow::Cow;

/// The message the seed method's odd-harmonic check gives, word for word.
pub const NOT_ODD_HARMONIC_MESSAGE: &str = "stimulus is not an odd-harmonic periodic signal with this cycle length; check cycle_samples/start_sample";

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpectralError {
    /// The recording's own fields (cycles, stimulus) are wrong; its message
    /// is the whole message.
    #[error(transparent)]
    Recording(#[from] RecordingError),
    #[error("f_max_hz: {value} is not allowed; it must be a finite number greater than zero")]
    FMaxNotPositive { value: f64 },
    /// The odd-harmonic check of the seed method: more than `limit_pct` of
    /// the stimulus power lies on even harmonics of the cycle, looking at the
    /// harmonics up to `top_hz` (the analysis band): the even ones and the
    /// odd ones where the ideal PRTS has power.
    #[error("{NOT_ODD_HARMONIC_MESSAGE}: {even_power_pct:.3} % of the stimulus power on the harmonics up to {top_hz} Hz lies on even harmonics (limit {limit_pct} %); check cycle_samples or prts (the period), start_sample or cycle_starts (where cycles begin), stimulus_lag_samples, or f_max_hz (the band checked)")]
    NotOddHarmonic {
        even_power_pct: f64,
        limit_pct: f64,
        top_hz: f64,
    },
    /// The same check for a designed stimulus: more than `limit_pct` of the
    /// stimulus power up to `top_hz` lies off the design's lines.
    #[error("stimulus: {off_design_power_pct:.3} % of the stimulus power on the harmonics up to {top_hz} Hz lies off the lines of its design (limit {limit_pct} %); check stimulus_design (the period and lines), start_sample or cycle_starts (where cycles begin), stimulus_lag_samples, or f_max_hz (the band checked)")]
    OffDesignLines {
        off_design_power_pct: f64,
        limit_pct: f64,
        top_hz: f64,
    },
    #[error("stimulus: has no power on the harmonics of the cycle (it is constant over each analysed window); a periodic perturbation is needed")]
    StimulusWithoutPower,
    #[error("f_max_hz: {f_max_hz} Hz is below the lowest excited harmonic {lowest_hz} Hz; allowed: at least {lowest_hz} Hz (Nyquist is {nyquist_hz} Hz)")]
    NoFrequencies {
        f_max_hz: f64,
        lowest_hz: f64,
        nyquist_hz: f64,
    },
    #[error(
        "points_per_decade: {value} is not allowed; it must be a finite number from 1 to 1000"
    )]
    PointsPerDecade { value: f64 },
    #[error("binning: {value:?} is not a binning; allowed: none, peterka, log")]
    UnknownBinning { value: String },
    #[error("binning: peterka binning left no frequency point below f_max {f_max_hz} Hz (its lowest band ends at 0.1 Hz and needs all its harmonics); use none or log")]
    PeterkaEmpty { f_max_hz: f64 },
}

impl InputError for SpectralError {
    fn field(&self) -> Cow<'_, str> {
        use SpectralError::*;
        match self {
            Recording(e) => e.field(),
            FMaxNotPositive { .. } | NoFrequencies { .. } => "f_max_hz".into(),
            NotOddHarmonic { .. } | OffDesignLines { .. } | StimulusWithoutPower => {
                "stimulus".into()
            }
            PointsPerDecade { .. } => "points_per_decade".into(),
            UnknownBinning { .. } | PeterkaEmpty { .. } => "binning".into(),
        }
    }

    fn kind(&self) -> ErrorKind {
        match self {
            SpectralError::Recording(e) => e.kind(),
            _ => ErrorKind::Invalid,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spectral_errors_name_their_field() {
        let cases: [(SpectralError, &str); 7] = [
            (SpectralError::FMaxNotPositive { value: -1.0 }, "f_max_hz"),
            (
                SpectralError::NoFrequencies {
                    f_max_hz: 0.01,
                    lowest_hz: 0.05,
                    nyquist_hz: 50.0,
                },
                "f_max_hz",
            ),
            (
                SpectralError::NotOddHarmonic {
                    even_power_pct: 3.0,
                    limit_pct: 1.0,
                    top_hz: 2.05,
                },
                "stimulus",
            ),
            (SpectralError::StimulusWithoutPower, "stimulus"),
            (
                SpectralError::PointsPerDecade { value: 0.0 },
                "points_per_decade",
            ),
            (
                SpectralError::UnknownBinning { value: "x".into() },
                "binning",
            ),
            (
                SpectralError::Recording(RecordingError::NoSampleRate),
                "sample_rate_hz",
            ),
        ];
        for (error, field) in cases {
            assert_eq!(error.field(), field, "{error}");
            assert_eq!(error.kind(), ErrorKind::Invalid, "{error}");
            assert!(error.to_string().starts_with(field), "{error}");
        }
        let syntax = SpectralError::Recording(RecordingError::CsvSyntax {
            line: 3,
            message: "x".into(),
        });
        assert_eq!(
            (syntax.field(), syntax.kind()),
            ("csv".into(), ErrorKind::Malformed)
        );
    }
}
