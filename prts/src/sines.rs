//! Sums of sines at given frequencies, amplitudes and phases, and stepped
//! sines: one sinusoid held for a whole number of periods at each of a list
//! of frequencies, as in the postural-coordination tracking task (a target
//! moving sinusoidally from 0.1 to 0.65 Hz in 0.05 Hz steps, 10 periods each;
//! Bardy et al. 2002, and the closed-loop postural-coordination model paper
//! that reproduces it).
//!
//! Both are evaluated in closed form at every sample time, position and its
//! exact derivatives, so nothing depends on the sample rate dividing a
//! period.

use crate::stimulus::{
    check_total, crest_factor, in_range, peak_abs, positive, Stimulus, StimulusError,
};
use std::f64::consts::TAU;

/// `x(t) = Σ a_i sin(2π f_i t + φ_i)` for `duration_s`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SumOfSinesSpec {
    /// Frequencies f_i, in Hz, each above 0 and below Nyquist.
    pub frequencies_hz: Vec<f64>,
    /// Zero-to-peak amplitudes a_i, in the caller's angle unit, one per
    /// frequency.
    pub amplitudes: Vec<f64>,
    /// Phases φ_i, in degrees, one per frequency; empty: all 0.
    #[cfg_attr(feature = "serde", serde(default))]
    pub phases_deg: Vec<f64>,
    /// Length of the signal, in s (a whole number of samples).
    pub duration_s: f64,
}

/// One sinusoid of amplitude `amplitude_pp / 2` held for `periods` periods at
/// each frequency in turn, with optional linear frequency ramps between
/// steps. The phase is continuous and every step starts at phase 0 (position
/// 0, moving positive): the ramp of `ramp_periods` periods sweeps the
/// frequency linearly from one step's to the next's over exactly that many
/// cycles, `2 r / (f_i + f_{i+1})` seconds.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SteppedSineSpec {
    /// The step frequencies in playing order, in Hz.
    pub frequencies_hz: Vec<f64>,
    /// Whole periods held at each step.
    pub periods: u32,
    /// Periods of the frequency ramp between consecutive steps (0: none).
    #[cfg_attr(feature = "serde", serde(default))]
    pub ramp_periods: f64,
}

/// One step of a stepped sine, where it lies in the signal.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Step {
    pub frequency_hz: f64,
    /// When the step's first period starts, in s.
    pub start_s: f64,
    /// `periods / frequency_hz`, in s.
    pub duration_s: f64,
    pub periods: u32,
}

impl SumOfSinesSpec {
    /// Checks every list and value and returns the sample count at
    /// `sample_rate_hz`, before anything is generated.
    pub fn samples(&self, sample_rate_hz: f64) -> Result<usize, StimulusError> {
        let fs = positive("sample_rate_hz", sample_rate_hz)?;
        if self.frequencies_hz.is_empty() {
            return Err(StimulusError::Empty {
                name: "frequencies_hz",
            });
        }
        check_frequencies("frequencies_hz", &self.frequencies_hz, fs)?;
        let expected = self.frequencies_hz.len();
        for (name, values) in [
            ("amplitudes", &self.amplitudes),
            ("phases_deg", &self.phases_deg),
        ] {
            if values.len() != expected && !(name == "phases_deg" && values.is_empty()) {
                return Err(StimulusError::WrongLength {
                    name,
                    count: values.len(),
                    expected,
                });
            }
        }
        for (index, &value) in self.amplitudes.iter().enumerate() {
            if !(value.is_finite() && value > 0.0) {
                return Err(StimulusError::BadItem {
                    name: "amplitudes",
                    index,
                    value,
                    allowed: "each amplitude must be a finite number greater than zero",
                });
            }
        }
        for (index, &value) in self.phases_deg.iter().enumerate() {
            if !value.is_finite() {
                return Err(StimulusError::BadItem {
                    name: "phases_deg",
                    index,
                    value,
                    allowed: "each phase must be a finite number of degrees",
                });
            }
        }
        whole_samples("duration_s", self.duration_s, fs)
    }

    /// The signal sampled at `sample_rate_hz`.
    pub fn signal(&self, sample_rate_hz: f64) -> Result<Stimulus, StimulusError> {
        let n = self.samples(sample_rate_hz)?;
        let fs = sample_rate_hz;
        let lines: Vec<(f64, f64, f64)> = (0..self.frequencies_hz.len())
            .map(|i| {
                let phase = self.phases_deg.get(i).copied().unwrap_or(0.0).to_radians();
                (TAU * self.frequencies_hz[i], self.amplitudes[i], phase)
            })
            .collect();
        let mut position = vec![0.0; n];
        let mut velocity = vec![0.0; n];
        let mut peak_acceleration = 0.0f64;
        for i in 0..n {
            let t = i as f64 / fs;
            let (mut x, mut v, mut a) = (0.0, 0.0, 0.0);
            for &(omega, amplitude, phase) in &lines {
                // ω t reduced per line: f t can reach 10^9 cycles.
                let (s, c) = (omega * t + phase).sin_cos();
                x += amplitude * s;
                v += amplitude * omega * c;
                a -= amplitude * omega * omega * s;
            }
            position[i] = x;
            velocity[i] = v;
            peak_acceleration = peak_acceleration.max(a.abs());
        }
        let mut excited = self.frequencies_hz.clone();
        excited.sort_by(f64::total_cmp);
        excited.dedup();
        Ok(Stimulus {
            sample_rate_hz: fs,
            crest_factor: crest_factor(&position),
            peak_velocity: peak_abs(&velocity),
            peak_acceleration,
            position,
            velocity,
            excited_frequencies_hz: excited,
            periodic: None,
        })
    }
}

impl SteppedSineSpec {
    /// The steps with their start times and the total duration in s, after
    /// checking every value against `sample_rate_hz`.
    pub fn steps(&self, sample_rate_hz: f64) -> Result<(Vec<Step>, f64), StimulusError> {
        let fs = positive("sample_rate_hz", sample_rate_hz)?;
        if self.frequencies_hz.is_empty() {
            return Err(StimulusError::Empty {
                name: "frequencies_hz",
            });
        }
        check_frequencies("frequencies_hz", &self.frequencies_hz, fs)?;
        if self.periods == 0 {
            return Err(StimulusError::NotPositive {
                name: "periods",
                value: 0.0,
            });
        }
        in_range("ramp_periods", self.ramp_periods, 0.0, 1e6)?;
        let mut steps = Vec::with_capacity(self.frequencies_hz.len());
        let mut t = 0.0;
        for (i, &f) in self.frequencies_hz.iter().enumerate() {
            let duration_s = f64::from(self.periods) / f;
            steps.push(Step {
                frequency_hz: f,
                start_s: t,
                duration_s,
                periods: self.periods,
            });
            t += duration_s;
            if let Some(&next) = self.frequencies_hz.get(i + 1) {
                t += self.ramp_duration_s(f, next);
            }
        }
        Ok((steps, t))
    }

    fn ramp_duration_s(&self, from_hz: f64, to_hz: f64) -> f64 {
        2.0 * self.ramp_periods / (from_hz + to_hz)
    }

    /// Samples of the whole signal at `sample_rate_hz`: every sample time
    /// before the end of the last step.
    pub fn samples(&self, sample_rate_hz: f64) -> Result<usize, StimulusError> {
        let (_, duration) = self.steps(sample_rate_hz)?;
        let samples = duration * sample_rate_hz;
        let rounded = samples.round();
        let n = if (samples - rounded).abs() <= 1e-9 * samples.max(1.0) {
            rounded
        } else {
            samples.ceil()
        };
        check_total("frequencies_hz", n as u128)
    }

    /// The signal sampled at `sample_rate_hz`, position of amplitude
    /// `amplitude_pp` peak to peak, with its steps.
    pub fn signal(
        &self,
        sample_rate_hz: f64,
        amplitude_pp: f64,
    ) -> Result<(Stimulus, Vec<Step>), StimulusError> {
        let amplitude = positive("amplitude_pp", amplitude_pp)? / 2.0;
        let n = self.samples(sample_rate_hz)?;
        let (steps, _) = self.steps(sample_rate_hz)?;
        let fs = sample_rate_hz;
        let mut position = Vec::with_capacity(n);
        let mut velocity = Vec::with_capacity(n);
        let mut peak_acceleration = 0.0f64;
        let mut step = 0;
        for i in 0..n {
            let t = i as f64 / fs;
            while step + 1 < steps.len() && t >= steps[step + 1].start_s {
                step += 1;
            }
            let current = steps[step];
            let into = t - current.start_s;
            // Phase θ (from 0 at the step's start), θ' and θ''.
            let (theta, rate, curvature) = if into < current.duration_s || step + 1 == steps.len() {
                (
                    TAU * current.frequency_hz * into,
                    TAU * current.frequency_hz,
                    0.0,
                )
            } else {
                let (fa, fb) = (current.frequency_hz, steps[step + 1].frequency_hz);
                let tau = into - current.duration_s;
                let length = self.ramp_duration_s(fa, fb);
                let sweep = (fb - fa) / length;
                (
                    TAU * (fa * tau + sweep * tau * tau / 2.0),
                    TAU * (fa + sweep * tau),
                    TAU * sweep,
                )
            };
            let (s, c) = theta.sin_cos();
            position.push(amplitude * s);
            velocity.push(amplitude * rate * c);
            peak_acceleration =
                peak_acceleration.max((amplitude * (curvature * c - rate * rate * s)).abs());
        }
        let mut excited = self.frequencies_hz.clone();
        excited.sort_by(f64::total_cmp);
        excited.dedup();
        Ok((
            Stimulus {
                sample_rate_hz: fs,
                crest_factor: crest_factor(&position),
                peak_velocity: peak_abs(&velocity),
                peak_acceleration,
                position,
                velocity,
                excited_frequencies_hz: excited,
                periodic: None,
            },
            steps,
        ))
    }
}

fn check_frequencies(name: &'static str, values: &[f64], fs: f64) -> Result<(), StimulusError> {
    for (index, &value) in values.iter().enumerate() {
        if !(value.is_finite() && value > 0.0) {
            return Err(StimulusError::BadItem {
                name,
                index,
                value,
                allowed: "each frequency must be a finite number of Hz greater than zero",
            });
        }
        if value >= fs / 2.0 {
            return Err(StimulusError::AboveNyquist {
                name,
                frequency_hz: value,
                nyquist_hz: fs / 2.0,
            });
        }
    }
    Ok(())
}

/// `duration_s × fs` as a whole number of samples (at least 1), bounded by
/// [`crate::MAX_SAMPLES`].
fn whole_samples(name: &'static str, duration_s: f64, fs: f64) -> Result<usize, StimulusError> {
    let duration = positive(name, duration_s)?;
    let samples = duration * fs;
    let rounded = samples.round();
    if (samples - rounded).abs() > 1e-9 * samples.max(1.0) || rounded < 1.0 {
        return Err(StimulusError::NotWholeSamples {
            name,
            value: duration,
            sample_rate_hz: fs,
            samples,
        });
    }
    check_total(name, rounded as u128)
}
