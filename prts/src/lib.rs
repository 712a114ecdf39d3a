//! The support-surface perturbation signals a balance lab plays on its
//! platform: maximal-length pseudorandom ternary sequences (PRTS), and the
//! designed stimuli built from sinusoids (multisines, sums of sines, stepped
//! sines).
//!
//! This crate is standalone: it knows nothing of recordings, spectra or models.
//! It owns four things:
//!
//! * the shift-register sequence over GF(3) ([`sequence`]), in Peterka's
//!   convention so that published sequences are reproduced state for state;
//! * the sampled velocity and position signal a lab plays on its platform
//!   ([`PrtsSpec::signal`]);
//! * the frequencies that signal excites ([`odd_harmonics`]);
//! * multisines with low crest factor ([`MultisineSpec`]), sums of sines
//!   ([`SumOfSinesSpec`]) and stepped sines ([`SteppedSineSpec`]), each
//!   sampled as a [`Stimulus`] with its crest factor and the peak velocity and
//!   acceleration a platform must deliver.
//!
//! Why ternary: a maximal-length ternary sequence is antisymmetric over half its
//! period (`x[k + N/2] = -x[k]`), so all of its power lies on the odd harmonics
//! of the period. The even harmonics stay empty and reveal any nonlinearity in
//! the subject's response (Davies 1970; Pintelon & Schoukens 2001).

use std::fmt;

mod multisine;
mod register;
mod signal;
mod sines;
mod stimulus;

pub use multisine::{
    schroeder_phases, LineGrid, LineGridParseError, MultisineLines, MultisineOptions,
    MultisineSpec, PhaseRule, MAX_AMPLITUDE_EXPONENT,
};
pub use register::{builtin_feedback, default_seed, sequence};
pub use signal::{odd_harmonics, Signal, SignalOptions, MAX_SAMPLES};
pub use sines::{Step, SteppedSineSpec, SumOfSinesSpec};
pub use stimulus::{crest_factor, peak_abs, Periodic, Stimulus, StimulusError};

/// Smallest and largest supported register length (number of stages).
pub const MIN_ORDER: u8 = 2;
pub const MAX_ORDER: u8 = 7;

/// Everything that can be wrong with a PRTS request. Each message names the
/// parameter, what it was, and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PrtsError {
    #[error(
        "order: {0} is out of range; allowed: {MIN_ORDER} to {MAX_ORDER} shift-register stages"
    )]
    OrderOutOfRange(u8),
    #[error("{name}: expected {expected} coefficients (one per stage), got {got}")]
    WrongLength {
        name: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{name}: coefficient {value} at position {index} is not a ternary digit; allowed: -1, 0, 1 (2 is read as -1)")]
    NotTernary {
        name: &'static str,
        index: usize,
        value: i64,
    },
    #[error("seed: all stages are zero, which never leaves the zero state; allowed: any seed with at least one non-zero stage")]
    ZeroSeed,
    #[error("feedback: {feedback:?} gives a sequence of period {period} states, not the maximal 3^{order} - 1 = {maximal}; choose a primitive feedback (the built-in one for order {order} is {builtin:?})")]
    NotMaximal {
        feedback: Vec<i8>,
        order: u8,
        period: usize,
        maximal: usize,
        builtin: Vec<i8>,
    },
    #[error("{name}: {value} is not allowed; it must be a finite number greater than zero")]
    NotPositive { name: &'static str, value: f64 },
    #[error("{name}: {value} s at {sample_rate_hz} Hz is {samples} samples, not a whole number; choose a duration that is a multiple of the sample interval")]
    NotWholeSamples {
        name: &'static str,
        value: f64,
        sample_rate_hz: f64,
        samples: f64,
    },
    #[error(
        "start_state: {value} is out of range; allowed: 0 to {max} (the states of one period)"
    )]
    StartStateOutOfRange { value: usize, max: usize },
    #[error("cycles: must be at least 1")]
    NoCycles,
    #[error("preset: unknown preset {name:?}; allowed: {}", preset_names())]
    UnknownPreset { name: String },
    #[error("signal: {samples} samples requested, more than the {max} this crate will generate in one call")]
    TooLong { samples: u128, max: usize },
}

impl PrtsError {
    /// The parameter at fault, by its name in [`PrtsSpec`] and
    /// [`SignalOptions`] (`order`, `seed`, `sample_rate_hz`, `preset`, …).
    pub fn field(&self) -> &'static str {
        match self {
            PrtsError::OrderOutOfRange(_) => "order",
            PrtsError::WrongLength { name, .. }
            | PrtsError::NotTernary { name, .. }
            | PrtsError::NotPositive { name, .. }
            | PrtsError::NotWholeSamples { name, .. } => name,
            PrtsError::ZeroSeed => "seed",
            PrtsError::NotMaximal { .. } => "feedback",
            PrtsError::StartStateOutOfRange { .. } => "start_state",
            PrtsError::NoCycles | PrtsError::TooLong { .. } => "cycles",
            PrtsError::UnknownPreset { .. } => "preset",
        }
    }
}

/// A named, published perturbation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Preset {
    pub name: &'static str,
    pub order: u8,
    pub state_duration_s: f64,
    pub description: &'static str,
}

/// The presets labs ask for by name.
pub const PRESETS: [Preset; 2] = [
    Preset {
        name: "prts-80",
        order: 4,
        state_duration_s: 0.25,
        description: "80 states of 0.25 s, 20 s period (Pasma et al. 2018, seed paper)",
    },
    Preset {
        name: "prts-242",
        order: 5,
        state_duration_s: 0.25,
        description: "242 states of 0.25 s, 60.5 s period (Peterka 2002)",
    },
];

/// The complete description of one PRTS perturbation: which sequence, how long
/// each state lasts, where it starts and which way it goes.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct PrtsSpec {
    /// Number of shift-register stages n; the sequence has 3^n − 1 states.
    pub order: u8,
    /// How long each ternary state is held, in seconds.
    pub state_duration_s: f64,
    /// Feedback coefficients, one per stage, in {−1, 0, 1}. `None` takes the
    /// built-in primitive feedback for the order.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub feedback: Option<Vec<i8>>,
    /// Initial register contents, one per stage. `None` takes [0, …, 0, 1].
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub seed: Option<Vec<i8>>,
    /// Rotate the sequence so that it starts at this state (0-based).
    #[cfg_attr(feature = "serde", serde(default))]
    pub start_state: usize,
    /// Play the signal with its sign inverted.
    #[cfg_attr(feature = "serde", serde(default))]
    pub invert: bool,
}

impl PrtsSpec {
    /// A spec with the built-in feedback and seed.
    pub fn new(order: u8, state_duration_s: f64) -> Self {
        PrtsSpec {
            order,
            state_duration_s,
            feedback: None,
            seed: None,
            start_state: 0,
            invert: false,
        }
    }

    /// A named preset (`prts-80`, `prts-242`).
    pub fn preset(name: &str) -> Result<Self, PrtsError> {
        PRESETS
            .iter()
            .find(|p| p.name.eq_ignore_ascii_case(name))
            .map(|p| PrtsSpec::new(p.order, p.state_duration_s))
            .ok_or_else(|| PrtsError::UnknownPreset {
                name: name.to_string(),
            })
    }

    /// Checks every field without generating anything.
    pub fn validate(&self) -> Result<(), PrtsError> {
        self.states_in_period()?;
        positive("state_duration_s", self.state_duration_s)?;
        let n = self.states_in_period()?;
        if self.start_state >= n {
            return Err(PrtsError::StartStateOutOfRange {
                value: self.start_state,
                max: n - 1,
            });
        }
        self.sequence().map(|_| ())
    }

    /// 3^n − 1, the number of states in one period.
    pub fn states_in_period(&self) -> Result<usize, PrtsError> {
        check_order(self.order)?;
        Ok(3usize.pow(u32::from(self.order)) - 1)
    }

    /// Duration of one period in seconds.
    pub fn period_s(&self) -> Result<f64, PrtsError> {
        positive("state_duration_s", self.state_duration_s)?;
        Ok(self.states_in_period()? as f64 * self.state_duration_s)
    }

    /// The fundamental frequency 1/period, in Hz.
    pub fn fundamental_hz(&self) -> Result<f64, PrtsError> {
        Ok(1.0 / self.period_s()?)
    }

    /// Samples each state is held at `sample_rate_hz`; an error unless whole.
    pub fn samples_per_state(&self, sample_rate_hz: f64) -> Result<usize, PrtsError> {
        whole_samples("state_duration_s", self.state_duration_s, sample_rate_hz)
    }

    /// Samples in one period at `sample_rate_hz`.
    pub fn cycle_samples(&self, sample_rate_hz: f64) -> Result<usize, PrtsError> {
        let per_state = self.samples_per_state(sample_rate_hz)?;
        let states = self.states_in_period()?;
        // A long state at a high rate may not fit in usize: an error, not a wrap.
        per_state.checked_mul(states).ok_or(PrtsError::TooLong {
            samples: per_state as u128 * states as u128,
            max: usize::MAX,
        })
    }

    /// The ternary states of one period in {−1, 0, 1}, after rotation to
    /// `start_state` and inversion.
    pub fn sequence(&self) -> Result<Vec<i8>, PrtsError> {
        let builtin = builtin_feedback(self.order)?;
        let feedback = self.feedback.as_deref().unwrap_or(builtin);
        let seed_default = default_seed(self.order)?;
        let seed = self.seed.as_deref().unwrap_or(&seed_default);
        let mut states = sequence(feedback, seed)?;
        if self.start_state >= states.len() {
            return Err(PrtsError::StartStateOutOfRange {
                value: self.start_state,
                max: states.len() - 1,
            });
        }
        states.rotate_left(self.start_state);
        if self.invert {
            states.iter_mut().for_each(|s| *s = -*s);
        }
        Ok(states)
    }

    /// Odd harmonics of the period up to and including `f_max_hz`.
    pub fn excited_frequencies(&self, f_max_hz: f64) -> Result<Vec<f64>, PrtsError> {
        Ok(odd_harmonics(self.period_s()?, f_max_hz))
    }
}

impl fmt::Display for PrtsSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "PRTS order {} ({} states of {} s)",
            self.order,
            3usize
                .saturating_pow(u32::from(self.order))
                .saturating_sub(1),
            self.state_duration_s
        )
    }
}

fn preset_names() -> String {
    PRESETS
        .iter()
        .map(|p| p.name)
        .collect::<Vec<_>>()
        .join(", ")
}

pub(crate) fn check_order(order: u8) -> Result<(), PrtsError> {
    if (MIN_ORDER..=MAX_ORDER).contains(&order) {
        Ok(())
    } else {
        Err(PrtsError::OrderOutOfRange(order))
    }
}

pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, PrtsError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(PrtsError::NotPositive { name, value })
    }
}

/// `duration_s × sample_rate_hz` as a whole number of samples. A relative
/// tolerance of 1e-9 absorbs the rounding of decimal durations such as 0.01 s.
pub fn whole_samples(
    name: &'static str,
    duration_s: f64,
    sample_rate_hz: f64,
) -> Result<usize, PrtsError> {
    positive("sample_rate_hz", sample_rate_hz)?;
    if !(duration_s.is_finite() && duration_s >= 0.0) {
        return Err(PrtsError::NotPositive {
            name,
            value: duration_s,
        });
    }
    let samples = duration_s * sample_rate_hz;
    let rounded = samples.round();
    if (samples - rounded).abs() > 1e-9 * samples.max(1.0) || rounded > usize::MAX as f64 {
        return Err(PrtsError::NotWholeSamples {
            name,
            value: duration_s,
            sample_rate_hz,
            samples,
        });
    }
    Ok(rounded as usize)
}
