//! The stimulus design a recording names (`stimulus_design`, and
//! `stimulus_visual_design` for a second stimulus): a PRTS, a multisine, or
//! an explicit list of excited lines. A design gives the period (so the
//! cycle length), the harmonics of that period which carry stimulus power
//! (the lines the FRF is computed on, eq. 1, and the ones whose response
//! power is the nonlinear-distortion share) and, for a PRTS or a multisine,
//! the ideal signal when no stimulus was recorded.
//!
//! Lines are harmonic numbers of the period, exact by construction: a
//! multisine is synthesised on the DFT grid of one period (Pintelon &
//! Schoukens 2012, ch. 5), so its power lies on its lines and nowhere else.

use super::RecordingError;
use prts::{LineGrid, MultisineOptions, MultisineSpec, PrtsSpec, SignalOptions, StimulusError};
use serde::{Deserialize, Serialize};

/// Which periodic signal a stimulus is, by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum StimulusDesign {
    /// The PRTS of `prts` (the same spec): its odd harmonics carry the power.
    Prts(PrtsSpec),
    /// A multisine of `swayid stimulus multisine` (the same spec): its lines.
    Multisine(MultisineSpec),
    /// Lines given explicitly: harmonic numbers of a period.
    Lines(LineDesign),
}

/// Excited lines given as harmonic numbers of `period_s`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineDesign {
    /// Period, in s (a whole number of samples).
    pub period_s: f64,
    /// Harmonic numbers (1 = 1/period_s), strictly increasing, below Nyquist.
    pub harmonics: Vec<u64>,
}

impl LineDesign {
    /// The same lines as a multisine spec, whose checks (whole period,
    /// harmonics increasing and below Nyquist) are the ones a list of lines
    /// needs.
    fn as_multisine(&self) -> MultisineSpec {
        MultisineSpec {
            period_s: self.period_s,
            f_min_hz: 0.0,
            f_max_hz: 0.0,
            lines: LineGrid::List(self.harmonics.clone()),
            amplitude_exponent: 0.0,
            phases: prts::PhaseRule::Schroeder,
            seed: 0,
        }
    }
}

/// A design, with the name of the recording field it came from
/// (`prts`, `stimulus_design` or `stimulus_visual_design`) for its errors.
#[derive(Debug, Clone, Copy)]
pub struct NamedDesign<'a> {
    pub field: &'static str,
    pub design: DesignRef<'a>,
}

/// A borrowed design: `prts` alone is a PRTS design too.
#[derive(Debug, Clone, Copy)]
pub enum DesignRef<'a> {
    Prts(&'a PrtsSpec),
    Multisine(&'a MultisineSpec),
    Lines(&'a LineDesign),
}

impl StimulusDesign {
    pub fn as_ref(&self) -> DesignRef<'_> {
        match self {
            StimulusDesign::Prts(spec) => DesignRef::Prts(spec),
            StimulusDesign::Multisine(spec) => DesignRef::Multisine(spec),
            StimulusDesign::Lines(lines) => DesignRef::Lines(lines),
        }
    }
}

impl NamedDesign<'_> {
    fn stimulus_error(&self, error: StimulusError) -> RecordingError {
        RecordingError::Design {
            field: self.field,
            error,
        }
    }

    fn prts_error(&self, error: prts::PrtsError) -> RecordingError {
        match self.field {
            "prts" => RecordingError::Prts(error),
            field => RecordingError::DesignPrts { field, error },
        }
    }

    /// Checks the design at `sample_rate_hz` (its period a whole number of
    /// samples, its lines below Nyquist).
    pub fn validate(&self, sample_rate_hz: f64) -> Result<(), RecordingError> {
        self.cycle_samples(sample_rate_hz)?;
        self.lines(sample_rate_hz).map(|_| ())
    }

    /// Samples in one period of the design at `sample_rate_hz`.
    pub fn cycle_samples(&self, sample_rate_hz: f64) -> Result<usize, RecordingError> {
        match self.design {
            DesignRef::Prts(spec) => spec
                .cycle_samples(sample_rate_hz)
                .map_err(|e| self.prts_error(e)),
            DesignRef::Multisine(spec) => spec
                .cycle_samples(sample_rate_hz)
                .map_err(|e| self.stimulus_error(e)),
            DesignRef::Lines(lines) => lines
                .as_multisine()
                .cycle_samples(sample_rate_hz)
                .map_err(|e| self.stimulus_error(e)),
        }
    }

    /// Whether the design is a PRTS, whose analysis keeps the seed method's
    /// odd-harmonic rule exactly (paper 001: FRF on the odd harmonics).
    pub fn is_prts(&self) -> bool {
        self.prts().is_some()
    }

    /// The PRTS spec, when the design is one.
    pub fn prts(&self) -> Option<&PrtsSpec> {
        match self.design {
            DesignRef::Prts(spec) => Some(spec),
            _ => None,
        }
    }

    /// The harmonic numbers that carry the design's power, increasing,
    /// below Nyquist: a PRTS's odd harmonics (Peterka 2002), a multisine's
    /// or a list's lines.
    pub fn lines(&self, sample_rate_hz: f64) -> Result<Vec<usize>, RecordingError> {
        let to_usize = |lines: Vec<u64>| lines.into_iter().map(|k| k as usize).collect();
        match self.design {
            DesignRef::Prts(_) => {
                let n = self.cycle_samples(sample_rate_hz)?;
                Ok((1..n.div_ceil(2)).step_by(2).collect())
            }
            DesignRef::Multisine(spec) => spec
                .harmonics(sample_rate_hz)
                .map(to_usize)
                .map_err(|e| self.stimulus_error(e)),
            DesignRef::Lines(lines) => lines
                .as_multisine()
                .harmonics(sample_rate_hz)
                .map(to_usize)
                .map_err(|e| self.stimulus_error(e)),
        }
    }

    /// One period of the ideal position signal, `amplitude_pp` peak to peak
    /// (in the recording's unit); refused for a list of lines, which has no
    /// amplitudes or phases.
    pub fn period(
        &self,
        sample_rate_hz: f64,
        amplitude_pp: f64,
    ) -> Result<Vec<f64>, RecordingError> {
        match self.design {
            DesignRef::Prts(spec) => spec
                .signal(&SignalOptions::new(sample_rate_hz, amplitude_pp, 1))
                .map(|signal| signal.position)
                .map_err(|e| self.prts_error(e)),
            DesignRef::Multisine(spec) => spec
                .signal(&MultisineOptions {
                    sample_rate_hz,
                    amplitude_pp,
                    cycles: 1,
                })
                .map(|(stimulus, _)| stimulus.position)
                .map_err(|e| self.stimulus_error(e)),
            DesignRef::Lines(_) => Err(RecordingError::LinesWithoutSignal { field: self.field }),
        }
    }
}

/// A stimulus design given as JSON text in option `field` (a query
/// parameter, a flag, a study setting).
pub fn parse_design(field: &'static str, text: &str) -> Result<StimulusDesign, RecordingError> {
    serde_json::from_str(text).map_err(|e| RecordingError::JsonShape {
        field: field.into(),
        message: format!("{e}; allowed: a JSON object such as {{\"kind\": \"multisine\", \"period_s\": 20, \"f_max_hz\": 2, \"lines\": \"odd\"}}, {{\"kind\": \"prts\", \"order\": 5, \"state_duration_s\": 0.25}} or {{\"kind\": \"lines\", \"period_s\": 20, \"harmonics\": [1, 3]}}"),
    })
}

/// `mask[k]` for k = 0 … n/2: whether harmonic k is one of `lines`.
pub(crate) fn line_mask(lines: &[usize], n: usize) -> Vec<bool> {
    let mut mask = vec![false; n / 2 + 1];
    for &k in lines {
        if let Some(slot) = mask.get_mut(k) {
            *slot = true;
        }
    }
    mask
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn designs_read_by_kind_with_their_lines_and_period() {
        let fs = 100.0;
        let multisine: StimulusDesign = serde_json::from_str(
            r#"{"kind":"multisine","period_s":20,"f_max_hz":0.5,"lines":"odd-odd"}"#,
        )
        .unwrap();
        let named = NamedDesign {
            field: "stimulus_design",
            design: multisine.as_ref(),
        };
        assert_eq!(named.cycle_samples(fs).unwrap(), 2000);
        // 0.5 Hz × 20 s = harmonic 10; 4m + 1 up to it.
        assert_eq!(named.lines(fs).unwrap(), vec![1, 5, 9]);

        let lines: StimulusDesign =
            serde_json::from_str(r#"{"kind":"lines","period_s":2,"harmonics":[2,3]}"#).unwrap();
        let named = NamedDesign {
            field: "stimulus_design",
            design: lines.as_ref(),
        };
        assert_eq!(named.cycle_samples(fs).unwrap(), 200);
        assert_eq!(named.lines(fs).unwrap(), vec![2, 3]);
        assert_eq!(line_mask(&[2, 3], 8), vec![false, false, true, true, false]);
        let e = named.period(fs, 1.0).unwrap_err();
        assert!(e.to_string().starts_with("stimulus_design: "), "{e}");

        // PRTS: the odd harmonics below Nyquist (8 samples: 1 and 3).
        let prts: StimulusDesign =
            serde_json::from_str(r#"{"kind":"prts","order":2,"state_duration_s":0.01}"#).unwrap();
        let named = NamedDesign {
            field: "stimulus_design",
            design: prts.as_ref(),
        };
        assert_eq!(named.cycle_samples(100.0).unwrap(), 8);
        assert_eq!(named.lines(100.0).unwrap(), vec![1, 3]);

        // Unknown members of the inner spec are refused, naming them.
        let e = serde_json::from_str::<StimulusDesign>(
            r#"{"kind":"lines","period_s":2,"harmonics":[1],"extra":1}"#,
        )
        .unwrap_err();
        assert!(e.to_string().contains("extra"), "{e}");
        let e = serde_json::from_str::<StimulusDesign>(r#"{"kind":"sine"}"#).unwrap_err();
        assert!(e.to_string().contains("prts"), "{e}");
    }
}
