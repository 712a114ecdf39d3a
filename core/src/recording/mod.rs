//! Recordings: the sampled stimulus (support-surface angle, SS) and response
//! (body-sway angle, BS) of one trial, with the cycle definition that says
//! which windows the spectral analysis uses.
//!
//! A [`Recording`] is the canonical JSON shape of a recording (also read from CSV
//! by [`Recording::from_csv_str`]). It keeps the values exactly as given, in
//! the unit given; conversion to radians happens in the analysis through
//! [`AngleUnit`]. [`Recording::cycles`] validates everything and resolves the
//! analysed windows.
//!
//! Cycle definition, in order of precedence:
//! 1. `cycle_starts`: explicit response-window starts (sample indices), each
//!    window `cycle_samples` long; all listed cycles are analysed
//!    (`skip_cycles` does not apply);
//! 2. `start_sample` + `cycle_samples` (or the period of `prts`) +
//!    `skip_cycles`: complete cycles from `start_sample` on, the first
//!    `skip_cycles` discarded as transient.
//!
//! Stimulus window k starts `stimulus_lag_samples` after response window k.

pub mod align;
pub mod array;
pub mod c3d;
pub(crate) mod csv;
pub mod design;
mod error;
mod json_fast;
pub mod markers;
pub mod mat;
pub mod options;
pub mod resample;
mod samples;
pub mod table;
mod valid;

pub use design::{LineDesign, StimulusDesign};
pub use error::{ErrorKind, RecordingError};
pub use options::{InputOptions, RecordingFormat};
pub use samples::{Samples, SharedSamples};
pub use valid::ValidRecording;

pub use crate::anthropometrics::{Body, BodySize, Subject};
use crate::limits;
use crate::recording::markers::MarkerSway;
use crate::units::{AngleUnit, StimulusKind};
use design::NamedDesign;
use prts::PrtsSpec;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// Shortest cycle accepted: the fundamental must lie below Nyquist.
pub const MIN_CYCLE_SAMPLES: usize = 4;

/// One trial: sample rate, stimulus and response series, cycle definition and
/// descriptive data. Field names and meanings are the JSON contract.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Recording {
    /// Samples per second of both series, in Hz.
    pub sample_rate_hz: f64,
    /// Support-surface angle, one value per sample, in `unit`. May be left
    /// out when `prts` (and `stimulus_amplitude_pp`) describe the ideal
    /// signal the platform played.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stimulus: Option<Samples>,
    /// Body-sway angle, one value per sample, in `unit`. May be left out
    /// when `response_from_markers` is given.
    #[serde(default)]
    pub response: Samples,
    /// Hip and shoulder marker series from which the response is computed
    /// (see [`crate::recording::markers`]); read instead of `response`, converted to it
    /// when the recording is parsed ([`Recording::apply_markers`]) and not
    /// written back out.
    #[serde(default, skip_serializing)]
    pub response_from_markers: Option<MarkerSway>,
    /// Angle unit of both series (and of `stimulus_amplitude_pp`); of the
    /// response alone when `stimulus_kind` is `torque`.
    #[serde(default)]
    pub unit: AngleUnit,
    /// `angle` (default: a support-surface or visual-scene tilt, in `unit`)
    /// or `torque` (a torque applied to the joint, in N·m, never converted;
    /// `stimulus_amplitude_pp` in N·m too). The FRF of a torque recording is
    /// angle over torque, rad/(N·m), fitted with the `impedance` family.
    #[serde(default, skip_serializing_if = "StimulusKind::is_angle")]
    pub stimulus_kind: StimulusKind,
    /// Samples per stimulus period. May be left out when `prts` is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cycle_samples: Option<usize>,
    /// Leading cycles discarded as transient (default 1).
    #[serde(default = "default_skip_cycles")]
    pub skip_cycles: usize,
    /// Sample at which the first cycle starts.
    #[serde(default)]
    pub start_sample: usize,
    /// Explicit response-window starts (sample indices); overrides
    /// `start_sample` and `skip_cycles`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cycle_starts: Option<Vec<usize>>,
    /// Stimulus windows start this many samples after the response windows
    /// (negative: before); e.g. the platform's delay behind its command.
    #[serde(default)]
    pub stimulus_lag_samples: i64,
    /// The PRTS the platform played; gives the period, and the ideal stimulus
    /// when none was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prts: Option<PrtsSpec>,
    /// The stimulus design the platform played, by `kind`: `prts` (a PRTS
    /// spec, as `prts` alone), `multisine` (a multisine spec) or `lines`
    /// (`period_s` and the excited `harmonics`). Gives the period, the lines
    /// the FRF is computed on, and (PRTS, multisine) the ideal stimulus when
    /// none was recorded. Not together with `prts`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stimulus_design: Option<StimulusDesign>,
    /// Peak-to-peak amplitude of the ideal position signal (of `prts` or
    /// `stimulus_design`), in `unit`; used only when `stimulus` is left out
    /// (swayid extension).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stimulus_amplitude_pp: Option<f64>,
    /// A second stimulus played in the same trial: the visual-scene angle,
    /// one value per sample, in `unit`, on lines disjoint from the support
    /// stimulus' (its design in `stimulus_visual_design`). Each stimulus
    /// gets its FRF on its own lines.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stimulus_visual: Option<Samples>,
    /// The design of `stimulus_visual` (same shape as `stimulus_design`),
    /// with the same period.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stimulus_visual_design: Option<StimulusDesign>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subject: Option<Subject>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub condition: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// Free-form data kept with the recording and not interpreted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub metadata: Option<serde_json::Map<String, serde_json::Value>>,
    /// What reading the file changed (gaps filled, resampling), kept with
    /// the recording and reported with its FRF.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input: Option<InputReport>,
    /// For simulated recordings: what they were simulated with, so that a
    /// fit can be checked against it. Not used by the analysis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truth: Option<Truth>,
}

/// The true values behind a simulated recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Truth {
    /// Model family (`ic`, `ic-passive`).
    pub model: String,
    /// Every model parameter by id, in its SI unit (`Kp` N·m/rad, `tau_d` s, …).
    pub parameters: std::collections::BTreeMap<String, f64>,
    pub subject: Subject,
    /// RMS of the pink torque noise, in N·m.
    pub noise_torque_rms_nm: f64,
    /// RMS of the pink sensor noise, in the recording's `unit`.
    pub noise_sensor_rms: f64,
    /// Seed of the noise generator.
    pub seed: u64,
}

/// What reading a file did to its samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputReport {
    /// Missing samples filled by linear interpolation (`gaps = "interpolate"`).
    #[serde(default)]
    pub gaps_filled: usize,
    /// Set when irregular time stamps were resampled (`resample_hz`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resampled: Option<Resampling>,
    /// Set when the first PRTS cycle was found by `align = "auto"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alignment: Option<align::Alignment>,
}

/// How irregular time stamps were put on a uniform grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Resampling {
    /// `linear`: linear interpolation between the neighbouring stamps.
    pub method: String,
    /// The uniform rate, in Hz (the recording's `sample_rate_hz`).
    pub rate_hz: f64,
    /// Samples in the file before resampling.
    pub original_samples: usize,
    /// Largest step between two time stamps of the file, in s.
    pub largest_original_step_s: f64,
}

fn default_skip_cycles() -> usize {
    1
}

/// The analysed windows of a recording and how they were found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cycles {
    /// Samples per cycle.
    pub cycle_samples: usize,
    /// First sample of each analysed response window.
    pub response_starts: Vec<usize>,
    /// First sample of each analysed stimulus window (response start + lag).
    pub stimulus_starts: Vec<usize>,
    /// Samples in each series.
    pub samples: usize,
    /// Length of the recording, in seconds.
    pub duration_s: f64,
    /// Complete cycles in the recording (analysed + skipped).
    pub cycles_found: usize,
    /// Leading cycles discarded as transient.
    pub cycles_skipped: usize,
    pub cycles_analysed: usize,
    /// Samples after the end of the last complete cycle, not analysed.
    pub ignored_trailing_samples: usize,
}

impl Recording {
    /// A recording with the given series and everything else at its default;
    /// the cycle length still has to be set.
    pub fn new(
        sample_rate_hz: f64,
        stimulus: impl Into<Samples>,
        response: impl Into<Samples>,
    ) -> Self {
        Recording {
            sample_rate_hz,
            stimulus: Some(stimulus.into()),
            response: response.into(),
            response_from_markers: None,
            unit: AngleUnit::Deg,
            stimulus_kind: StimulusKind::Angle,
            cycle_samples: None,
            skip_cycles: default_skip_cycles(),
            start_sample: 0,
            cycle_starts: None,
            stimulus_lag_samples: 0,
            prts: None,
            stimulus_design: None,
            stimulus_amplitude_pp: None,
            stimulus_visual: None,
            stimulus_visual_design: None,
            subject: None,
            condition: None,
            label: None,
            metadata: None,
            input: None,
            truth: None,
        }
    }

    /// Parses the canonical JSON recording and validates it.
    pub fn from_json_str(text: &str) -> Result<Self, RecordingError> {
        let recording = Self::parse_json_str(text)?;
        recording.validate()?;
        Ok(recording)
    }

    /// Parses the canonical JSON recording, checking its shape only; for
    /// callers that complete it (e.g. command-line overrides) and then call
    /// [`Recording::validate`].
    pub fn parse_json_str(text: &str) -> Result<Self, RecordingError> {
        // serde reads a struct from an array of its fields in order as well;
        // a recording is only ever an object.
        if text.trim_start().starts_with('[') {
            return Err(RecordingError::JsonShape {
                field: "recording".into(),
                message: "a recording is a JSON object, not an array".into(),
            });
        }
        // Tracking the path costs about a third of the parse; it is only
        // needed to name the field of an error, so a document that parses
        // is read without it and only a failing one is read again with it.
        // The number arrays by the standard library's parser when the
        // document is well-formed ([`json_fast`]); otherwise serde's.
        let fast = json_fast::parse(text);
        let mut recording: Recording = match fast.map_or_else(|| serde_json::from_str(text), Ok) {
            Ok(recording) => recording,
            Err(_) => {
                let mut deserializer = serde_json::Deserializer::from_str(text);
                let recording: Recording = serde_path_to_error::deserialize(&mut deserializer)
                    .map_err(|e| RecordingError::from_json(e.path().to_string(), e.inner()))?;
                deserializer
                    .end()
                    .map_err(|e| RecordingError::from_json("recording".into(), &e))?;
                recording
            }
        };
        recording.apply_markers()?;
        Ok(recording)
    }

    /// Replaces `response_from_markers`, if given, by the response it
    /// describes, in the recording's `unit`; the body height comes from the
    /// markers object or else from `subject.height_m`.
    pub fn apply_markers(&mut self) -> Result<(), RecordingError> {
        let Some(markers) = self.response_from_markers.take() else {
            if self.response.is_empty() {
                return Err(RecordingError::MissingResponse);
            }
            return Ok(());
        };
        if !self.response.is_empty() {
            return Err(RecordingError::ResponseTwice);
        }
        let subject_height_m = match &self.subject {
            Some(Subject::Size(size)) => Some(size.height_m),
            _ => None,
        };
        let sway_rad = markers.sway_rad(subject_height_m)?;
        self.response = self.unit.from_radians(&sway_rad).into();
        Ok(())
    }

    /// Checks every field and the cycle definition; the same checks
    /// [`Recording::cycles`] makes.
    pub fn validate(&self) -> Result<(), RecordingError> {
        self.cycles().map(|_| ())
    }

    /// Checks the series and the sample rate only (not the cycles), as a
    /// parser can before the caller has said how long a cycle is.
    pub fn validate_series(&self) -> Result<(), RecordingError> {
        self.validate_samples()?;
        if self.prts.is_some() && self.stimulus_design.is_some() {
            return Err(RecordingError::PrtsAndDesign);
        }
        if self.stimulus.is_none() {
            let design = self
                .support_design()
                .ok_or(RecordingError::MissingStimulus)?;
            if let design::DesignRef::Lines(_) = design.design {
                return Err(RecordingError::LinesWithoutSignal {
                    field: design.field,
                });
            }
            let amplitude = self
                .stimulus_amplitude_pp
                .ok_or(RecordingError::MissingStimulusAmplitude)?;
            positive("stimulus_amplitude_pp", amplitude)?;
            match self.stimulus_kind {
                StimulusKind::Angle => {
                    limits::check_angle("stimulus_amplitude_pp", amplitude, self.unit)?
                }
                StimulusKind::Torque => limits::check_torque("stimulus_amplitude_pp", amplitude)?,
            };
        }
        if let Some(spec) = &self.prts {
            spec.validate()?;
        }
        if let Some(design) = &self.stimulus_design {
            NamedDesign {
                field: "stimulus_design",
                design: design.as_ref(),
            }
            .validate(self.sample_rate_hz)?;
        }
        self.validate_visual()?;
        if let Some(subject) = &self.subject {
            subject.body()?;
        }
        self.validate_descriptions()?;
        Ok(())
    }

    /// The second (visual-scene) stimulus: its series and its design go
    /// together, an angle as long as the response.
    fn validate_visual(&self) -> Result<(), RecordingError> {
        match (&self.stimulus_visual, &self.stimulus_visual_design) {
            (None, None) => return Ok(()),
            (Some(_), None) => return Err(RecordingError::VisualWithoutDesign),
            (None, Some(_)) => return Err(RecordingError::VisualDesignWithoutSeries),
            (Some(visual), Some(design)) => {
                if self.stimulus_kind == StimulusKind::Torque {
                    return Err(RecordingError::VisualTorque);
                }
                if visual.len() != self.response.len() {
                    return Err(RecordingError::VisualLengthMismatch {
                        visual: visual.len(),
                        response: self.response.len(),
                    });
                }
                angles("stimulus_visual", visual, self.unit)?;
                NamedDesign {
                    field: "stimulus_visual_design",
                    design: design.as_ref(),
                }
                .validate(self.sample_rate_hz)?;
            }
        }
        Ok(())
    }

    /// The support stimulus' design: `prts`, or `stimulus_design`.
    pub fn support_design(&self) -> Option<NamedDesign<'_>> {
        match (&self.prts, &self.stimulus_design) {
            (Some(spec), _) => Some(NamedDesign {
                field: "prts",
                design: design::DesignRef::Prts(spec),
            }),
            (None, Some(design)) => Some(NamedDesign {
                field: "stimulus_design",
                design: design.as_ref(),
            }),
            (None, None) => None,
        }
    }

    /// The visual stimulus' design, `stimulus_visual_design`.
    pub fn visual_design(&self) -> Option<NamedDesign<'_>> {
        self.stimulus_visual_design
            .as_ref()
            .map(|design| NamedDesign {
                field: "stimulus_visual_design",
                design: design.as_ref(),
            })
    }

    /// The PRTS the support stimulus is: `prts`, or a `stimulus_design` of
    /// kind `prts`.
    pub fn prts_spec(&self) -> Option<&PrtsSpec> {
        match (&self.prts, &self.stimulus_design) {
            (Some(spec), _) => Some(spec),
            (None, Some(StimulusDesign::Prts(spec))) => Some(spec),
            _ => None,
        }
    }

    /// The harmonics of a cycle of `n` samples the support stimulus
    /// excites: its design's lines, or else (no design) the odd harmonics
    /// of the seed method.
    pub fn support_lines(&self, n: usize) -> Result<Vec<usize>, RecordingError> {
        match self.support_design() {
            Some(design) => design.lines(self.sample_rate_hz),
            None => Ok((1..n.div_ceil(2)).step_by(2).collect()),
        }
    }

    /// The free text kept with the recording, within its
    /// [`crate::limits`] (lists return it for every item).
    fn validate_descriptions(&self) -> Result<(), RecordingError> {
        if let Some(label) = &self.label {
            limits::check_label("label", label)?;
        }
        if let Some(condition) = &self.condition {
            limits::check_label("condition", condition)?;
        }
        if let Some(metadata) = &self.metadata {
            limits::check_metadata(metadata)?;
        }
        Ok(())
    }

    /// The sample rate and the samples that are there: finite, within
    /// [`limits::MAX_ABS_ANGLE_DEG`], equally long.
    pub(crate) fn validate_samples(&self) -> Result<(), RecordingError> {
        sample_rate("sample_rate_hz", self.sample_rate_hz)?;
        if self.response.is_empty() {
            return Err(RecordingError::EmptySeries { series: "response" });
        }
        angles("response", &self.response, self.unit)?;
        if let Some(stimulus) = &self.stimulus {
            if stimulus.len() != self.response.len() {
                return Err(RecordingError::LengthMismatch {
                    stimulus: stimulus.len(),
                    response: self.response.len(),
                });
            }
            match self.stimulus_kind {
                StimulusKind::Angle => angles("stimulus", stimulus, self.unit)?,
                StimulusKind::Torque => torques(stimulus)?,
            }
        }
        Ok(())
    }

    /// Samples per cycle: `cycle_samples`, checked against the PRTS period
    /// when both are given, or the PRTS period alone.
    pub fn resolved_cycle_samples(&self) -> Result<usize, RecordingError> {
        let from_design = match self.support_design() {
            Some(design) => Some((design.field, design.cycle_samples(self.sample_rate_hz)?)),
            None => None,
        };
        let cycle = match (self.cycle_samples, from_design) {
            (Some(given), Some(("prts", prts_cycle))) if given != prts_cycle => {
                return Err(RecordingError::CycleMismatchPrts {
                    cycle_samples: given,
                    prts_cycle_samples: prts_cycle,
                    period_s: prts_cycle as f64 / self.sample_rate_hz,
                    sample_rate_hz: self.sample_rate_hz,
                })
            }
            (Some(given), Some((field, design_cycle))) if given != design_cycle => {
                return Err(RecordingError::CycleMismatchDesign {
                    field,
                    cycle_samples: given,
                    design_cycle_samples: design_cycle,
                    sample_rate_hz: self.sample_rate_hz,
                })
            }
            (Some(given), _) => given,
            (None, Some((_, design_cycle))) => design_cycle,
            (None, None) => return Err(RecordingError::MissingCycleLength),
        };
        if let Some(visual) = self.visual_design() {
            let visual_cycle = visual.cycle_samples(self.sample_rate_hz)?;
            if visual_cycle != cycle {
                return Err(RecordingError::CycleMismatchDesign {
                    field: visual.field,
                    cycle_samples: cycle,
                    design_cycle_samples: visual_cycle,
                    sample_rate_hz: self.sample_rate_hz,
                });
            }
            let support = self.support_lines(cycle)?;
            let shared: Vec<usize> = visual
                .lines(self.sample_rate_hz)?
                .into_iter()
                .filter(|k| support.binary_search(k).is_ok())
                .collect();
            if !shared.is_empty() {
                return Err(RecordingError::LinesOverlap { lines: shared });
            }
        }
        if cycle < MIN_CYCLE_SAMPLES {
            return Err(RecordingError::CycleTooShort {
                value: cycle,
                min: MIN_CYCLE_SAMPLES,
            });
        }
        Ok(cycle)
    }

    /// Validates the recording and resolves the analysed windows.
    pub fn cycles(&self) -> Result<Cycles, RecordingError> {
        self.validate_series()?;
        let n = self.resolved_cycle_samples()?;
        let len = self.response.len();
        let (response_starts, cycles_found, cycles_skipped, end) = match &self.cycle_starts {
            Some(starts) => {
                if starts.is_empty() {
                    return Err(RecordingError::NoCycleStarts);
                }
                strictly_increasing(starts)?;
                for (index, &start) in starts.iter().enumerate() {
                    if start.checked_add(n).is_none_or(|end| end > len) {
                        return Err(RecordingError::CycleStartOutside {
                            index,
                            start,
                            end: start.saturating_add(n),
                            len,
                        });
                    }
                }
                let end = starts.iter().map(|s| s + n).max().unwrap_or(0);
                (starts.clone(), starts.len(), 0, end)
            }
            None => {
                let found = len.saturating_sub(self.start_sample) / n;
                if found <= self.skip_cycles {
                    return Err(RecordingError::TooFewCycles {
                        available: len,
                        needed: self
                            .start_sample
                            .saturating_add(self.skip_cycles.saturating_add(1).saturating_mul(n)),
                        start_sample: self.start_sample,
                        skip_cycles: self.skip_cycles,
                        cycle_samples: n,
                    });
                }
                let starts = (self.skip_cycles..found)
                    .map(|k| self.start_sample + k * n)
                    .collect();
                (
                    starts,
                    found,
                    self.skip_cycles,
                    self.start_sample + found * n,
                )
            }
        };
        let lag = self.stimulus_lag_samples;
        let mut stimulus_starts = Vec::with_capacity(response_starts.len());
        for (cycle, &start) in response_starts.iter().enumerate() {
            let shifted = (start as i64).saturating_add(lag);
            let end = shifted.saturating_add(n as i64);
            if shifted < 0 || end > len as i64 {
                return Err(RecordingError::StimulusWindowOutside {
                    cycle,
                    lag,
                    start: shifted,
                    end,
                    len,
                });
            }
            stimulus_starts.push(shifted as usize);
        }
        Ok(Cycles {
            cycle_samples: n,
            cycles_analysed: response_starts.len(),
            response_starts,
            stimulus_starts,
            samples: len,
            duration_s: len as f64 / self.sample_rate_hz,
            cycles_found,
            cycles_skipped,
            ignored_trailing_samples: len - end,
        })
    }

    /// The stimulus series: the recorded one, or the ideal position signal
    /// of the design (as Peterka's lab code uses the PRTS when only the sway
    /// was recorded),
    /// repeated periodically over the whole recording with a period starting
    /// at the first cycle (`start_sample`, or the first of `cycle_starts`).
    pub fn stimulus_series(&self) -> Result<Cow<'_, [f64]>, RecordingError> {
        if let Some(stimulus) = &self.stimulus {
            return Ok(Cow::Borrowed(stimulus));
        }
        let design = self
            .support_design()
            .ok_or(RecordingError::MissingStimulus)?;
        let amplitude = self
            .stimulus_amplitude_pp
            .ok_or(RecordingError::MissingStimulusAmplitude)?;
        let period = design.period(self.sample_rate_hz, amplitude)?;
        let origin = match &self.cycle_starts {
            Some(starts) => starts.first().copied().unwrap_or(0),
            None => self.start_sample,
        };
        let n = period.len();
        let offset = n - origin % n;
        Ok(Cow::Owned(
            (0..self.response.len())
                .map(|i| period[(i + offset) % n])
                .collect(),
        ))
    }
}

pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, RecordingError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(RecordingError::NotPositive { field, value })
    }
}

/// A sample rate within [`limits::MIN_SAMPLE_RATE_HZ`] to
/// [`limits::MAX_SAMPLE_RATE_HZ`].
pub(crate) fn sample_rate(field: &'static str, value: f64) -> Result<f64, RecordingError> {
    positive(field, value)?;
    Ok(limits::check_sample_rate(field, value)?)
}

/// The index of the first value for which `bad` holds. A series is checked
/// a block at a time without a branch per sample, which the compiler turns
/// into vector code, and only a block that holds a bad value is searched
/// sample by sample: the checks of every upload (finite, within bounds,
/// gaps) cost a fraction of a sample-by-sample `position`.
pub(crate) fn first_where(values: &[f64], bad: impl Fn(f64) -> bool) -> Option<usize> {
    const BLOCK: usize = 64;
    values
        .chunks(BLOCK)
        .enumerate()
        .find(|(_, block)| block.iter().fold(false, |any, &v| any | bad(v)))
        .and_then(|(b, block)| Some(b * BLOCK + block.iter().position(|&v| bad(v))?))
}

/// Every sample finite and no larger in magnitude than the finite `max`:
/// the first that is not, as [`RecordingError::NotFinite`] or as
/// `out_of_range(index, value)`.
// `!(|v| <= max)` on purpose: NaN and ±∞ fail that one comparison too, so
// each sample costs one compare (`is_nan() | (|v| > max)` takes two, and
// 60 % more instructions on a 1 kHz upload).
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn within(
    series: &'static str,
    values: &[f64],
    max: f64,
    out_of_range: impl FnOnce(usize, f64) -> RecordingError,
) -> Result<(), RecordingError> {
    let Some(index) = first_where(values, |v| !(v.abs() <= max)) else {
        return Ok(());
    };
    let value = values[index];
    Err(if value.is_finite() {
        out_of_range(index, value)
    } else {
        RecordingError::NotFinite {
            series,
            index,
            value,
        }
    })
}

/// Every sample finite and no larger in magnitude than
/// [`limits::MAX_ABS_ANGLE_DEG`] (in `unit`).
fn angles(series: &'static str, values: &[f64], unit: AngleUnit) -> Result<(), RecordingError> {
    let max = limits::max_abs_angle(unit);
    within(series, values, max, |index, value| {
        RecordingError::AngleOutOfRange {
            series,
            index,
            value,
            max,
            unit: unit.symbol(),
        }
    })
}

/// Every torque sample finite and no larger in magnitude than
/// [`limits::MAX_ABS_TORQUE_NM`] (N·m).
fn torques(values: &[f64]) -> Result<(), RecordingError> {
    let max = limits::MAX_ABS_TORQUE_NM;
    within("stimulus", values, max, |index, value| {
        RecordingError::TorqueOutOfRange { index, value, max }
    })
}

/// Explicit cycle starts strictly increasing: a repeated start would analyse
/// the same window again (50 000 copies of one start cost seconds per FRF).
fn strictly_increasing(starts: &[usize]) -> Result<(), RecordingError> {
    match starts.windows(2).position(|pair| pair[1] <= pair[0]) {
        Some(k) => Err(RecordingError::CycleStartsNotIncreasing {
            index: k + 1,
            start: starts[k + 1],
            previous: starts[k],
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests;
