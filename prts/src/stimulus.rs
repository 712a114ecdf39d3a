//! What every designed stimulus (multisine, sum of sines, stepped sine) is
//! once sampled: position and velocity series, the frequencies that carry its
//! power, its crest factor and the peak velocity and acceleration a platform
//! must deliver; and the one error type of their designs.
//!
//! The stimuli here are sums of sinusoids, so velocity and acceleration are
//! their exact time derivatives, sampled, not finite differences: a platform
//! limit is checked against what the platform would really be asked to do.

/// Everything that can be wrong with a stimulus design. Each message names
/// the parameter, what it was, and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StimulusError {
    #[error("{name}: {value} is not allowed; it must be a finite number greater than zero")]
    NotPositive { name: &'static str, value: f64 },
    #[error("{name}: {value} is out of range; allowed: {min} to {max}")]
    OutOfRange {
        name: &'static str,
        value: f64,
        min: f64,
        max: f64,
    },
    #[error("{name}: {value} s at {sample_rate_hz} Hz is {samples} samples, not a whole number; choose a duration that is a multiple of the sample interval")]
    NotWholeSamples {
        name: &'static str,
        value: f64,
        sample_rate_hz: f64,
        samples: f64,
    },
    #[error("{name}: {frequency_hz} Hz is not below the Nyquist frequency {nyquist_hz} Hz (half of sample_rate_hz); lower it or raise the sample rate")]
    AboveNyquist {
        name: &'static str,
        frequency_hz: f64,
        nyquist_hz: f64,
    },
    #[error("lines: no harmonic of 1/period_s = {fundamental_hz} Hz between f_min_hz = {f_min_hz} Hz and f_max_hz = {f_max_hz} Hz is on the {grid} grid; allowed: a band holding at least one line")]
    NoLines {
        grid: &'static str,
        fundamental_hz: f64,
        f_min_hz: f64,
        f_max_hz: f64,
    },
    #[error("lines[{index}]: harmonic {harmonic} is {problem}; allowed: harmonic numbers from 1, strictly increasing, below the Nyquist harmonic {nyquist_harmonic}")]
    BadLine {
        index: usize,
        harmonic: u64,
        problem: &'static str,
        nyquist_harmonic: u64,
    },
    #[error("{name}: {count} values given for {expected} frequencies; give one per frequency")]
    WrongLength {
        name: &'static str,
        count: usize,
        expected: usize,
    },
    #[error("{name}: empty; allowed: at least one frequency")]
    Empty { name: &'static str },
    #[error("{name}[{index}]: {value} is not allowed; {allowed}")]
    BadItem {
        name: &'static str,
        index: usize,
        value: f64,
        allowed: &'static str,
    },
    #[error("cycles: must be at least 1")]
    NoCycles,
    #[error("{name}: {samples} samples requested, more than the {max} this crate will generate in one call")]
    TooLong {
        name: &'static str,
        samples: u128,
        max: usize,
    },
}

impl StimulusError {
    /// The parameter at fault, by its name in the design and options
    /// (`period_s`, `f_max_hz`, `lines`, `frequencies_hz`, …).
    pub fn field(&self) -> &'static str {
        match self {
            StimulusError::NotPositive { name, .. }
            | StimulusError::OutOfRange { name, .. }
            | StimulusError::NotWholeSamples { name, .. }
            | StimulusError::AboveNyquist { name, .. }
            | StimulusError::WrongLength { name, .. }
            | StimulusError::Empty { name }
            | StimulusError::BadItem { name, .. }
            | StimulusError::TooLong { name, .. } => name,
            StimulusError::NoLines { .. } | StimulusError::BadLine { .. } => "lines",
            StimulusError::NoCycles => "cycles",
        }
    }
}

/// The timing of a periodic stimulus: the same `cycle_samples` repeated
/// `cycles` times.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Periodic {
    pub period_s: f64,
    pub fundamental_hz: f64,
    pub cycle_samples: usize,
    pub cycles: usize,
}

/// A sampled stimulus with the facts a lab and an analysis need about it.
#[derive(Debug, Clone, PartialEq)]
pub struct Stimulus {
    pub sample_rate_hz: f64,
    /// Position in the amplitude unit, one value per sample.
    pub position: Vec<f64>,
    /// Velocity in (amplitude unit)/s: the exact derivative, sampled.
    pub velocity: Vec<f64>,
    /// The frequencies that carry the stimulus' power, in Hz, increasing.
    pub excited_frequencies_hz: Vec<f64>,
    /// Peak |position| over RMS position (one period when periodic, else the
    /// whole signal); √2 for one sine.
    pub crest_factor: f64,
    /// Largest |velocity| over the samples, in unit/s.
    pub peak_velocity: f64,
    /// Largest |acceleration| over the samples, in unit/s².
    pub peak_acceleration: f64,
    /// Present when the stimulus repeats a period.
    pub periodic: Option<Periodic>,
}

impl Stimulus {
    /// Time of sample `i` in seconds.
    pub fn time_s(&self, i: usize) -> f64 {
        i as f64 / self.sample_rate_hz
    }

    pub fn len(&self) -> usize {
        self.position.len()
    }

    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }
}

/// Peak magnitude over RMS; 0 for a silent signal.
pub fn crest_factor(values: &[f64]) -> f64 {
    let sum_squares = values.iter().map(|v| v * v).sum::<f64>();
    crest_of(peak_abs(values), sum_squares, values.len())
}

/// [`crest_factor`] of `n` values from their peak magnitude and Σ x².
pub(crate) fn crest_of(peak: f64, sum_squares: f64, n: usize) -> f64 {
    let rms = (sum_squares / n.max(1) as f64).sqrt();
    if rms > 0.0 {
        peak / rms
    } else {
        0.0
    }
}

/// Largest magnitude of `values`, 0 when empty.
pub fn peak_abs(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |m, v| m.max(v.abs()))
}

pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, StimulusError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(StimulusError::NotPositive { name, value })
    }
}

pub(crate) fn in_range(
    name: &'static str,
    value: f64,
    min: f64,
    max: f64,
) -> Result<f64, StimulusError> {
    if value.is_finite() && (min..=max).contains(&value) {
        Ok(value)
    } else {
        Err(StimulusError::OutOfRange {
            name,
            value,
            min,
            max,
        })
    }
}

/// Checks a total sample count against [`crate::MAX_SAMPLES`] before
/// anything is allocated.
pub(crate) fn check_total(name: &'static str, samples: u128) -> Result<usize, StimulusError> {
    if samples > crate::MAX_SAMPLES as u128 {
        Err(StimulusError::TooLong {
            name,
            samples,
            max: crate::MAX_SAMPLES,
        })
    } else {
        Ok(samples as usize)
    }
}
