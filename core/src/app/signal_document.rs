//! The published form of a PRTS signal: one document type that `swayid prts
//! --format json` prints and `GET /v1/prts` returns, and the column layout
//! every stimulus document (this one and [`super::stimulus`]'s) uses for CSV.

use crate::limits::{self, LimitError, MAX_SIGNAL_SAMPLES};
use crate::units::AngleUnit;
use prts::{PrtsError, PrtsSpec, Signal, SignalOptions};
use serde::Serialize;

/// CSV header of a signal table, in the order of [`SignalColumns::csv_columns`].
pub const SIGNAL_CSV_HEADERS: [&str; 3] = ["time", "velocity", "position"];

/// A stimulus document as a table: the columns under
/// [`SIGNAL_CSV_HEADERS`], the same for a PRTS and a designed stimulus, so
/// the shells write every stimulus through one path.
pub trait SignalColumns {
    /// Time (s), velocity (unit/s) and position (unit), one row per sample.
    fn csv_columns(&self) -> [&[f64]; 3];
}

/// A generated signal with everything needed to use it: the spec that made
/// it, its timing and the excited frequencies. Angles are in `unit`, velocity
/// in `unit`/s, times in s, frequencies in Hz.
#[derive(Debug, Serialize)]
pub struct SignalDocument<'a> {
    pub spec: &'a PrtsSpec,
    pub unit: &'static str,
    pub sample_rate_hz: f64,
    pub samples: usize,
    pub states_in_period: usize,
    pub samples_per_state: usize,
    pub cycle_samples: usize,
    pub cycles: usize,
    pub lead_in_samples: usize,
    pub lead_out_samples: usize,
    pub period_s: f64,
    pub fundamental_hz: f64,
    pub excited_frequencies_hz: &'a [f64],
    pub time_s: Vec<f64>,
    pub velocity: &'a [f64],
    pub position: &'a [f64],
}

impl<'a> SignalDocument<'a> {
    /// The document for `signal`, generated from `spec` with `cycles` periods
    /// and its amplitude given in `unit`.
    pub fn new(spec: &'a PrtsSpec, signal: &'a Signal, unit: AngleUnit, cycles: usize) -> Self {
        SignalDocument {
            spec,
            unit: unit.symbol(),
            sample_rate_hz: signal.sample_rate_hz,
            samples: signal.len(),
            states_in_period: signal.states_in_period,
            samples_per_state: signal.samples_per_state,
            cycle_samples: signal.cycle_samples,
            cycles,
            lead_in_samples: signal.lead_in_samples,
            lead_out_samples: signal.lead_out_samples,
            period_s: signal.period_s,
            fundamental_hz: signal.fundamental_hz,
            excited_frequencies_hz: &signal.excited_frequencies_hz,
            time_s: (0..signal.len()).map(|i| signal.time_s(i)).collect(),
            velocity: &signal.velocity,
            position: &signal.position,
        }
    }
}

impl SignalColumns for SignalDocument<'_> {
    fn csv_columns(&self) -> [&[f64]; 3] {
        [&self.time_s, self.velocity, self.position]
    }
}

/// Why a signal document could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalError {
    #[error(transparent)]
    Prts(#[from] PrtsError),
    #[error(transparent)]
    Limit(#[from] LimitError),
}

impl crate::error::InputError for SignalError {
    fn field(&self) -> std::borrow::Cow<'_, str> {
        match self {
            SignalError::Prts(e) => crate::error::InputError::field(e),
            SignalError::Limit(e) => e.field(),
        }
    }
}

/// The signal `options` ask of `spec` (amplitude in `unit`), refused before
/// anything is generated when it would hold more than [`MAX_SIGNAL_SAMPLES`]
/// samples (cycles × cycle length + lead-in + lead-out), or when the rate or
/// amplitude lie outside [`crate::limits`] (the velocity, amplitude × rate,
/// then stays finite).
pub fn published_signal(
    spec: &PrtsSpec,
    options: &SignalOptions,
    unit: AngleUnit,
) -> Result<Signal, SignalError> {
    limits::check_sample_rate("sample_rate_hz", options.sample_rate_hz)?;
    limits::check_angle("amplitude_pp", options.amplitude_pp, unit)?;
    let cycle = spec.cycle_samples(options.sample_rate_hz)?;
    let lead_in = prts::whole_samples("lead_in_s", options.lead_in_s, options.sample_rate_hz)?;
    let lead_out = prts::whole_samples("lead_out_s", options.lead_out_s, options.sample_rate_hz)?;
    limits::check_samples(
        "cycles",
        options.cycles,
        cycle,
        lead_in as u128 + lead_out as u128,
        MAX_SIGNAL_SAMPLES,
    )?;
    Ok(spec.signal(options)?)
}

/// The spec a caller chose: a named preset (whose state duration may be
/// overridden) or an order with a state duration. `None` if neither was
/// given; each shell words that message with its own parameter names.
pub fn choose_spec(
    preset: Option<&str>,
    order: Option<u8>,
    state_duration_s: Option<f64>,
) -> Result<Option<PrtsSpec>, prts::PrtsError> {
    Ok(match (preset, order, state_duration_s) {
        (Some(name), _, duration) => {
            let mut spec = PrtsSpec::preset(name)?;
            if let Some(d) = duration {
                spec.state_duration_s = d;
            }
            Some(spec)
        }
        (None, Some(order), Some(d)) => Some(PrtsSpec::new(order, d)),
        _ => None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signal_length_refused_before_generation() {
        let spec = PrtsSpec::preset("prts-80").unwrap();
        // prts-80 at 100 Hz: 80 states × 25 samples = 2000 samples a cycle;
        // 1000 cycles + 1 s lead-in = 2 000 100 samples > 2 000 000.
        let mut options = SignalOptions::new(100.0, 1.0, 1000);
        options.lead_in_s = 1.0;
        let error = published_signal(&spec, &options, AngleUnit::Deg).unwrap_err();
        assert_eq!(
            error.to_string(),
            "cycles: 2000100 samples (1000 cycles of 2000 samples plus 100 lead-in/out) is too long; allowed: at most 2000000 samples"
        );
        options.lead_in_s = 0.0;
        assert_eq!(
            published_signal(&spec, &options, AngleUnit::Deg)
                .unwrap()
                .len(),
            2_000_000
        );
        // A state of 10^15 s at 10^6 Hz: 10^21 samples a state, more than usize holds.
        let huge = PrtsSpec::new(7, 1e15);
        let options = SignalOptions::new(1e6, 1.0, 1);
        assert!(matches!(
            published_signal(&huge, &options, AngleUnit::Deg),
            Err(SignalError::Prts(_))
        ));
        // 1.85e306 deg peak to peak at 100 Hz made velocities of ±inf.
        let options = SignalOptions::new(100.0, 1.85e306, 1);
        let error = published_signal(&spec, &options, AngleUnit::Deg).unwrap_err();
        assert!(error.to_string().starts_with("amplitude_pp: "), "{error}");
        assert!(
            error.to_string().ends_with("allowed: 0 to 1000000 deg"),
            "{error}"
        );
        let options = SignalOptions::new(1e300, 1.0, 1);
        let error = published_signal(&PrtsSpec::new(2, 1e-300), &options, AngleUnit::Rad);
        assert!(error
            .unwrap_err()
            .to_string()
            .starts_with("sample_rate_hz: "));
    }
}
