//! The sampled perturbation: ternary states held for a state duration are the
//! platform's angular velocity; their running integral is its angle.

use crate::{positive, whole_samples, PrtsError, PrtsSpec};

/// Upper limit on samples per call (about 1.5 GB of output series), so that a
/// typo in a rate or cycle count is an error instead of an allocation failure.
pub const MAX_SAMPLES: usize = 64_000_000;

/// How to sample and scale a [`PrtsSpec`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SignalOptions {
    /// Sample rate in Hz; `state_duration_s × sample_rate_hz` must be whole.
    pub sample_rate_hz: f64,
    /// Peak-to-peak amplitude of the position signal, in the caller's angle
    /// unit (the velocity is then in that unit per second).
    pub amplitude_pp: f64,
    /// Number of complete periods.
    pub cycles: usize,
    /// Zeros before the first period, in seconds (a whole number of samples).
    pub lead_in_s: f64,
    /// Zeros after the last period, in seconds (a whole number of samples).
    pub lead_out_s: f64,
}

impl SignalOptions {
    pub fn new(sample_rate_hz: f64, amplitude_pp: f64, cycles: usize) -> Self {
        SignalOptions {
            sample_rate_hz,
            amplitude_pp,
            cycles,
            lead_in_s: 0.0,
            lead_out_s: 0.0,
        }
    }
}

/// A generated perturbation with the facts an analysis needs about it.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Signal {
    pub sample_rate_hz: f64,
    /// Velocity in (amplitude unit)/s, one value per sample.
    pub velocity: Vec<f64>,
    /// Position in the amplitude unit; starts at 0 and returns to 0 after
    /// every period.
    pub position: Vec<f64>,
    pub states_in_period: usize,
    pub samples_per_state: usize,
    pub cycle_samples: usize,
    pub lead_in_samples: usize,
    pub lead_out_samples: usize,
    pub period_s: f64,
    pub fundamental_hz: f64,
    /// Odd harmonics of 1/period strictly below the Nyquist frequency, in Hz.
    pub excited_frequencies_hz: Vec<f64>,
}

impl Signal {
    /// Time of sample `i` in seconds, from the first sample (lead-in included).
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

impl PrtsSpec {
    /// The perturbation sampled as `options` ask.
    ///
    /// The position is the running sum of the held velocity over preceding
    /// samples, `p[i] = Σ_{j<i} v[j] / fs`, so it starts at exactly 0. Because a
    /// maximal-length sequence sums to zero over a period, every period also
    /// ends where it began and the lead-out holds the start position.
    pub fn signal(&self, options: &SignalOptions) -> Result<Signal, PrtsError> {
        self.validate()?;
        let fs = positive("sample_rate_hz", options.sample_rate_hz)?;
        let amplitude = positive("amplitude_pp", options.amplitude_pp)?;
        if options.cycles == 0 {
            return Err(PrtsError::NoCycles);
        }
        let per_state = self.samples_per_state(fs)?;
        if per_state == 0 {
            return Err(PrtsError::NotPositive {
                name: "state_duration_s",
                value: self.state_duration_s,
            });
        }
        let lead_in = whole_samples("lead_in_s", options.lead_in_s, fs)?;
        let lead_out = whole_samples("lead_out_s", options.lead_out_s, fs)?;
        let states = self.sequence()?;
        let cycle = (states.len() as u128) * (per_state as u128);
        let total = cycle * (options.cycles as u128) + lead_in as u128 + lead_out as u128;
        if total > MAX_SAMPLES as u128 {
            return Err(PrtsError::TooLong {
                samples: total,
                max: MAX_SAMPLES,
            });
        }
        let total = total as usize;
        // total ≤ MAX_SAMPLES, so one cycle fits in usize too.
        let cycle = cycle as usize;

        // Peak-to-peak of the unscaled integral (in state·samples), from one
        // period; scaling afterwards keeps one multiply per sample.
        let (mut low, mut high, mut sum) = (0i64, 0i64, 0i64);
        for &s in &states {
            sum += i64::from(s) * per_state as i64;
            low = low.min(sum);
            high = high.max(sum);
        }
        let raw_pp = (high - low) as f64;
        // The velocity that makes the position span `amplitude` peak to peak.
        let velocity_scale = amplitude * fs / raw_pp;

        let mut velocity = Vec::with_capacity(total);
        let mut position = Vec::with_capacity(total);
        velocity.resize(lead_in, 0.0);
        position.resize(lead_in, 0.0);
        // Position is accumulated in integer state·samples and scaled per
        // sample, so it returns to exactly 0 at every period boundary.
        let position_scale = amplitude / raw_pp;
        let mut integral = 0i64;
        for &s in &states {
            let v = f64::from(s) * velocity_scale;
            for _ in 0..per_state {
                velocity.push(v);
                position.push(integral as f64 * position_scale);
                integral += i64::from(s);
            }
        }
        // Later cycles are exact copies of the first.
        for _ in 1..options.cycles {
            velocity.extend_from_within(lead_in..lead_in + cycle);
            position.extend_from_within(lead_in..lead_in + cycle);
        }
        velocity.resize(total, 0.0);
        position.resize(total, 0.0);

        let period_s = self.period_s()?;
        Ok(Signal {
            sample_rate_hz: fs,
            velocity,
            position,
            states_in_period: states.len(),
            samples_per_state: per_state,
            cycle_samples: cycle,
            lead_in_samples: lead_in,
            lead_out_samples: lead_out,
            period_s,
            fundamental_hz: 1.0 / period_s,
            excited_frequencies_hz: below_nyquist(odd_harmonics(period_s, fs / 2.0), fs),
        })
    }
}

fn below_nyquist(mut frequencies: Vec<f64>, fs: f64) -> Vec<f64> {
    frequencies.retain(|&f| f < fs / 2.0);
    frequencies
}

/// Odd harmonics (2k + 1)/period for k = 0, 1, … up to and including
/// `f_max_hz`. Each is computed from its index, not by accumulation, so the
/// values are exact to one rounding.
pub fn odd_harmonics(period_s: f64, f_max_hz: f64) -> Vec<f64> {
    if !(period_s > 0.0 && period_s.is_finite() && f_max_hz.is_finite()) {
        return Vec::new();
    }
    (0..)
        .map(|k: u64| (2 * k + 1) as f64 / period_s)
        .take_while(|&f| f <= f_max_hz * (1.0 + 1e-12))
        .collect()
}
