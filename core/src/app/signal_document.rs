//! The published form of a PRTS signal: one document type that `swayid prts
//! --format json` prints and `GET /v1/prts` returns, and the column layout both
//! use for CSV.

use crate::units::AngleUnit;
use prts::{PrtsSpec, Signal};
use serde::Serialize;

/// CSV header of a signal table, in the order of [`SignalDocument::csv_columns`].
pub const SIGNAL_CSV_HEADERS: [&str; 3] = ["time", "velocity", "position"];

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

    /// The columns under [`SIGNAL_CSV_HEADERS`].
    pub fn csv_columns(&self) -> [&[f64]; 3] {
        [&self.time_s, self.velocity, self.position]
    }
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
