//! The published form of a designed stimulus (multisine, sum of sines,
//! stepped sine): the design as callers give it, checked against
//! [`crate::limits`] and the platform's velocity and acceleration limits
//! before and after it is sampled, and the one document `swayid stimulus …`
//! prints and `GET /v1/stimuli/{kind}` returns. Its series and CSV columns
//! are those of the PRTS [`super::signal_document::SignalDocument`]
//! (`time_s`, `velocity`, `position`, `excited_frequencies_hz`), so a lab
//! plays either the same way.

use super::signal_document::SignalColumns;
use crate::limits::{
    self, LimitError, MAX_OPTIMISED_CYCLE_SAMPLES, MAX_SIGNAL_SAMPLES, MAX_SINES, MAX_SINE_TERMS,
    MAX_STIMULUS_LINES,
};
use crate::units::AngleUnit;
use prts::{
    LineGrid, MultisineOptions, MultisineSpec, PhaseRule, Step, SteppedSineSpec, Stimulus,
    SumOfSinesSpec,
};
use serde::Serialize;

/// A stimulus design with how it is sampled and scaled. Amplitudes are in
/// the request's angle unit.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum StimulusDesign {
    Multisine {
        #[serde(flatten)]
        spec: MultisineSpec,
        /// Peak-to-peak position over a period.
        amplitude_pp: f64,
        /// Periods played.
        cycles: usize,
    },
    SumOfSines(SumOfSinesSpec),
    SteppedSine {
        #[serde(flatten)]
        spec: SteppedSineSpec,
        /// Peak-to-peak position (twice the sine's amplitude).
        amplitude_pp: f64,
    },
}

impl StimulusDesign {
    /// The kind's name, as in the route and the subcommand.
    pub fn kind(&self) -> &'static str {
        match self {
            StimulusDesign::Multisine { .. } => "multisine",
            StimulusDesign::SumOfSines(_) => "sum-of-sines",
            StimulusDesign::SteppedSine { .. } => "stepped-sine",
        }
    }
}

/// What the platform can do, in the request's unit: limits a design must
/// stay within, each optional.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct PlatformLimits {
    /// Largest |velocity|, in unit/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_velocity: Option<f64>,
    /// Largest |acceleration|, in unit/s².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_acceleration: Option<f64>,
}

/// One stimulus request: the design, the sample rate (Hz), the angle unit
/// and the platform's limits.
#[derive(Debug, Clone, PartialEq)]
pub struct StimulusRequest {
    pub design: StimulusDesign,
    pub sample_rate_hz: f64,
    pub unit: AngleUnit,
    pub platform: PlatformLimits,
}

/// The excited lines of a multisine, as designed: `x(t) = Σ a_i cos(2π k_i
/// t / period_s + φ_i)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinesDocument {
    /// Harmonic numbers k_i of 1/period_s.
    pub harmonics: Vec<u64>,
    /// Zero-to-peak amplitudes a_i, in unit.
    pub amplitudes: Vec<f64>,
    /// Phases φ_i, in rad.
    pub phases_rad: Vec<f64>,
    /// The crest factor with Schroeder's phases, for comparison.
    pub schroeder_crest_factor: f64,
}

/// A designed stimulus with everything needed to play and analyse it. Angles
/// in `unit`, velocity in unit/s, acceleration in unit/s², times in s,
/// frequencies in Hz.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StimulusDocument {
    pub design: StimulusDesign,
    pub unit: &'static str,
    pub sample_rate_hz: f64,
    pub samples: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub period_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fundamental_hz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cycle_samples: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cycles: Option<usize>,
    pub excited_frequencies_hz: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lines: Option<LinesDocument>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steps: Option<Vec<Step>>,
    /// Peak |position| over RMS position (over one period when periodic).
    pub crest_factor: f64,
    /// Largest |velocity| over the samples, in unit/s.
    pub peak_velocity: f64,
    /// Largest |acceleration| over the samples, in unit/s².
    pub peak_acceleration: f64,
    pub platform: PlatformLimits,
    pub time_s: Vec<f64>,
    pub velocity: Vec<f64>,
    pub position: Vec<f64>,
}

impl SignalColumns for StimulusDocument {
    fn csv_columns(&self) -> [&[f64]; 3] {
        [&self.time_s, &self.velocity, &self.position]
    }
}

/// Why a stimulus could not be designed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StimulusError {
    #[error(transparent)]
    Design(#[from] prts::StimulusError),
    #[error(transparent)]
    Limit(#[from] LimitError),
    #[error("{field}: the design's peak {quantity} is {value} {unit}, above the platform's limit; allowed: at most {allowed} {unit} (lower the amplitude or the highest frequency)")]
    Platform {
        field: &'static str,
        quantity: &'static str,
        value: f64,
        allowed: f64,
        unit: String,
    },
    #[error("{field}: {text:?} is not {expected}")]
    Text {
        field: &'static str,
        text: String,
        expected: &'static str,
    },
}

impl crate::error::InputError for StimulusError {
    fn field(&self) -> std::borrow::Cow<'_, str> {
        match self {
            StimulusError::Design(e) => e.field().into(),
            StimulusError::Limit(e) => e.field(),
            StimulusError::Platform { field, .. } | StimulusError::Text { field, .. } => {
                (*field).into()
            }
        }
    }

    /// A list that does not parse is malformed; anything else parsed.
    fn kind(&self) -> crate::error::ErrorKind {
        match self {
            StimulusError::Text { .. } => crate::error::ErrorKind::Malformed,
            _ => crate::error::ErrorKind::Invalid,
        }
    }
}

/// The document `request` asks for, refused before anything is sampled when
/// it would exceed [`crate::limits`], and after sampling when its peak
/// velocity or acceleration exceeds the platform's limits.
pub fn design_stimulus(request: &StimulusRequest) -> Result<StimulusDocument, StimulusError> {
    let fs = limits::check_sample_rate("sample_rate_hz", request.sample_rate_hz)?;
    let unit = request.unit;
    for (field, value) in [
        ("max_velocity", request.platform.max_velocity),
        ("max_acceleration", request.platform.max_acceleration),
    ] {
        if let Some(value) = value {
            if !(value.is_finite() && value > 0.0) {
                return Err(prts::StimulusError::NotPositive { name: field, value }.into());
            }
        }
    }
    let (stimulus, lines, steps) = match &request.design {
        StimulusDesign::Multisine {
            spec,
            amplitude_pp,
            cycles,
        } => {
            limits::check_angle("amplitude_pp", *amplitude_pp, unit)?;
            if let LineGrid::List(list) = &spec.lines {
                limits::check_count("lines", list.len(), MAX_STIMULUS_LINES)?;
            }
            let cycle = spec.cycle_samples(fs)?;
            limits::check_samples("cycles", *cycles, cycle, 0, MAX_SIGNAL_SAMPLES)?;
            if spec.phases == PhaseRule::Optimised && cycle > MAX_OPTIMISED_CYCLE_SAMPLES {
                return Err(LimitError::TooManySamples {
                    field: "period_s",
                    samples: cycle as u128,
                    what: "one period to optimise".into(),
                    max: MAX_OPTIMISED_CYCLE_SAMPLES,
                }
                .into());
            }
            limits::check_count("lines", spec.harmonics(fs)?.len(), MAX_STIMULUS_LINES)?;
            let (stimulus, lines) = spec.signal(&MultisineOptions {
                sample_rate_hz: fs,
                amplitude_pp: *amplitude_pp,
                cycles: *cycles,
            })?;
            let lines = LinesDocument {
                harmonics: lines.harmonics,
                amplitudes: lines.amplitudes,
                phases_rad: lines.phases_rad,
                schroeder_crest_factor: lines.schroeder_crest_factor,
            };
            (stimulus, Some(lines), None)
        }
        StimulusDesign::SumOfSines(spec) => {
            limits::check_count("frequencies_hz", spec.frequencies_hz.len(), MAX_SINES)?;
            let samples = spec.samples(fs)?;
            limits::check_samples("duration_s", 1, samples, 0, MAX_SIGNAL_SAMPLES)?;
            let terms = samples as u128 * spec.frequencies_hz.len() as u128;
            if terms > MAX_SINE_TERMS {
                return Err(LimitError::TooManySamples {
                    field: "duration_s",
                    samples: terms,
                    what: format!(
                        "{samples} samples × {} frequencies, sine evaluations",
                        spec.frequencies_hz.len()
                    ),
                    max: MAX_SINE_TERMS as usize,
                }
                .into());
            }
            // The peak is at most the sum of the amplitudes: bounding that
            // keeps the position finite.
            limits::check_angle("amplitudes", spec.amplitudes.iter().sum(), unit)?;
            (spec.signal(fs)?, None, None)
        }
        StimulusDesign::SteppedSine { spec, amplitude_pp } => {
            limits::check_angle("amplitude_pp", *amplitude_pp, unit)?;
            limits::check_count("frequencies_hz", spec.frequencies_hz.len(), MAX_SINES)?;
            let samples = spec.samples(fs)?;
            limits::check_samples("periods", 1, samples, 0, MAX_SIGNAL_SAMPLES)?;
            let (stimulus, steps) = spec.signal(fs, *amplitude_pp)?;
            (stimulus, None, Some(steps))
        }
    };
    check_platform(&stimulus, request.platform, unit)?;
    Ok(document(request, stimulus, lines, steps))
}

/// Refuses a stimulus whose peaks exceed the platform's limits.
fn check_platform(
    stimulus: &Stimulus,
    platform: PlatformLimits,
    unit: AngleUnit,
) -> Result<(), StimulusError> {
    let checks = [
        (
            "max_velocity",
            "velocity",
            stimulus.peak_velocity,
            platform.max_velocity,
            "/s",
        ),
        (
            "max_acceleration",
            "acceleration",
            stimulus.peak_acceleration,
            platform.max_acceleration,
            "/s²",
        ),
    ];
    for (field, quantity, value, allowed, per) in checks {
        if let Some(allowed) = allowed {
            if value > allowed {
                return Err(StimulusError::Platform {
                    field,
                    quantity,
                    value,
                    allowed,
                    unit: format!("{}{per}", unit.symbol()),
                });
            }
        }
    }
    Ok(())
}

fn document(
    request: &StimulusRequest,
    stimulus: Stimulus,
    lines: Option<LinesDocument>,
    steps: Option<Vec<Step>>,
) -> StimulusDocument {
    let periodic = stimulus.periodic;
    StimulusDocument {
        design: request.design.clone(),
        unit: request.unit.symbol(),
        sample_rate_hz: stimulus.sample_rate_hz,
        samples: stimulus.len(),
        period_s: periodic.map(|p| p.period_s),
        fundamental_hz: periodic.map(|p| p.fundamental_hz),
        cycle_samples: periodic.map(|p| p.cycle_samples),
        cycles: periodic.map(|p| p.cycles),
        time_s: (0..stimulus.len()).map(|i| stimulus.time_s(i)).collect(),
        excited_frequencies_hz: stimulus.excited_frequencies_hz,
        lines,
        steps,
        crest_factor: stimulus.crest_factor,
        peak_velocity: stimulus.peak_velocity,
        peak_acceleration: stimulus.peak_acceleration,
        platform: request.platform,
        velocity: stimulus.velocity,
        position: stimulus.position,
    }
}

/// A list of frequencies in Hz as text: comma-separated values
/// (`0.1,0.2,0.4`) or an inclusive range `start:stop:step` (`0.1:0.65:0.05`,
/// the postural-coordination paper's steps). Range values are computed from
/// their index and rounded to 10⁻¹² Hz, so decimal steps read back as
/// written (0.65, not 0.6500000000000001); at most [`MAX_SINES`] values,
/// counted before any is made.
pub fn parse_frequencies(field: &'static str, text: &str) -> Result<Vec<f64>, StimulusError> {
    let bad = |expected| StimulusError::Text {
        field,
        text: text.to_string(),
        expected,
    };
    let number = |item: &str| item.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    let parts: Vec<&str> = text.split(':').collect();
    match parts.as_slice() {
        [start, stop, step] => {
            const RANGE: &str =
                "a range start:stop:step in Hz with 0 < start ≤ stop and step > 0 (e.g. 0.1:0.65:0.05)";
            let (start, stop, step) = match (number(start), number(stop), number(step)) {
                (Some(a), Some(b), Some(c)) if a > 0.0 && b >= a && c > 0.0 => (a, b, c),
                _ => return Err(bad(RANGE)),
            };
            let count = ((stop - start) / step * (1.0 + 1e-9) + 1e-9).floor() + 1.0;
            if count > MAX_SINES as f64 {
                return Err(LimitError::TooManyItems {
                    field,
                    count: count.min(usize::MAX as f64) as usize,
                    max: MAX_SINES,
                }
                .into());
            }
            Ok((0..count as usize)
                .map(|i| ((start + i as f64 * step) * 1e12).round() / 1e12)
                .collect())
        }
        [list] => {
            let values: Option<Vec<f64>> = list.split(',').map(number).collect();
            let values = values.ok_or_else(|| {
                bad("a comma-separated list of frequencies in Hz (e.g. 0.1,0.2) or a range start:stop:step")
            })?;
            limits::check_count(field, values.len(), MAX_SINES)?;
            Ok(values)
        }
        _ => Err(bad(
            "a comma-separated list of frequencies in Hz or a range start:stop:step",
        )),
    }
}

/// A comma-separated list of numbers (amplitudes, phases), at most
/// [`MAX_SINES`].
pub fn parse_numbers(field: &'static str, text: &str) -> Result<Vec<f64>, StimulusError> {
    let values: Option<Vec<f64>> = text
        .split(',')
        .map(|item| item.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect();
    let values = values.ok_or_else(|| StimulusError::Text {
        field,
        text: text.to_string(),
        expected: "a comma-separated list of finite numbers",
    })?;
    limits::check_count(field, values.len(), MAX_SINES)?;
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::InputError;

    fn multisine(amplitude_pp: f64) -> StimulusRequest {
        StimulusRequest {
            design: StimulusDesign::Multisine {
                spec: MultisineSpec {
                    period_s: 20.0,
                    f_min_hz: 0.0,
                    f_max_hz: 2.0,
                    lines: LineGrid::Odd,
                    amplitude_exponent: 0.0,
                    phases: PhaseRule::Schroeder,
                    seed: 0,
                },
                amplitude_pp,
                cycles: 2,
            },
            sample_rate_hz: 100.0,
            unit: AngleUnit::Deg,
            platform: PlatformLimits::default(),
        }
    }

    #[test]
    fn the_paper_steps_read_back_as_written() {
        let steps = parse_frequencies("frequencies_hz", "0.1:0.65:0.05").unwrap();
        let expected = [
            0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65,
        ];
        assert_eq!(steps, expected);
        assert_eq!(
            parse_frequencies("frequencies_hz", "0.5, 1,2").unwrap(),
            vec![0.5, 1.0, 2.0]
        );
        let error = parse_frequencies("frequencies_hz", "0.1:0.05:0.01").unwrap_err();
        assert_eq!(error.field(), "frequencies_hz");
        assert!(error.to_string().contains("0 < start ≤ stop"), "{error}");
        let error = parse_frequencies("frequencies_hz", "1:1000000:0.001").unwrap_err();
        assert!(
            error.to_string().ends_with("allowed: at most 1000"),
            "{error}"
        );
    }

    #[test]
    fn a_design_over_the_platform_limits_is_refused_naming_the_limit() {
        let free = design_stimulus(&multisine(1.0)).unwrap();
        assert_eq!(free.samples, 4000);
        let peak_velocity = free.peak_velocity;
        // Velocity scales with the amplitude: 2° pp doubles it.
        let mut request = multisine(2.0);
        request.platform.max_velocity = Some(1.5 * peak_velocity);
        let error = design_stimulus(&request).unwrap_err();
        assert_eq!(error.field(), "max_velocity");
        let message = error.to_string();
        assert!(
            message.starts_with(&format!(
                "max_velocity: the design's peak velocity is {} deg/s, above the platform's limit; allowed: at most {} deg/s",
                2.0 * peak_velocity,
                1.5 * peak_velocity
            )),
            "{message}"
        );
        let mut request = multisine(1.0);
        request.platform.max_velocity = Some(1.5 * peak_velocity);
        request.platform.max_acceleration = Some(0.5 * free.peak_acceleration);
        let error = design_stimulus(&request).unwrap_err();
        assert_eq!(error.field(), "max_acceleration");
        assert!(error.to_string().contains(" deg/s²"), "{error}");
        request.platform.max_acceleration = Some(free.peak_acceleration);
        assert!(design_stimulus(&request).is_ok());
    }

    #[test]
    fn bounds_are_checked_before_sampling() {
        let mut request = multisine(1.0);
        if let StimulusDesign::Multisine { cycles, .. } = &mut request.design {
            *cycles = 1001;
        }
        let error = design_stimulus(&request).unwrap_err();
        assert_eq!(
            error.to_string(),
            "cycles: 2002000 samples (1001 cycles of 2000 samples) is too long; allowed: at most 2000000 samples"
        );
        let request = StimulusRequest {
            design: StimulusDesign::SumOfSines(SumOfSinesSpec {
                frequencies_hz: vec![1.0; 200],
                amplitudes: vec![1.0; 200],
                phases_deg: vec![],
                duration_s: 1000.0,
            }),
            sample_rate_hz: 1000.0,
            unit: AngleUnit::Deg,
            platform: PlatformLimits::default(),
        };
        // 10^6 samples × 200 sines = 2·10^8 > 10^8.
        let error = design_stimulus(&request).unwrap_err();
        assert_eq!(error.field(), "duration_s");
        assert!(error
            .to_string()
            .starts_with("duration_s: 200000000 samples"));
    }
}
