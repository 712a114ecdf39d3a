//! Automatic alignment to the PRTS (`align = "auto"`): where the first full
//! cycle of the recorded stimulus starts, found by cross-correlating it
//! with the ideal sequence.
//!
//! The recorded stimulus is differenced (so that its correlation is that of
//! the ternary velocity sequence, which peaks sharply at one lag per period
//! and is −1 × the peak half a period later) and folded modulo the period;
//! its circular cross-correlation with the differenced ideal position
//! signal (by FFT) peaks at the phase k of the recorded cycles. The first
//! cycle start k + m·N whose window matches the ideal as well as the best
//! window does (cosine similarity within 2 %) is the first full cycle, past
//! any lead-in. Only `start_sample` is set: a lag between stimulus and
//! response is physiology and is left alone.

use super::{Recording, RecordingError};
use crate::spectral::fft_plans;
use prts::SignalOptions;
use serde::{Deserialize, Serialize};

/// Smallest normalised correlation peak accepted as a clear match.
pub const MIN_PEAK: f64 = 0.5;

/// Largest ratio of the second-highest peak (more than one state away) to
/// the highest one for the peak to count as clear.
pub const MAX_SECOND_PEAK_RATIO: f64 = 0.6;

/// A window counts as a full cycle when its cosine similarity with the
/// ideal cycle is within this share of the best window's.
const FULL_CYCLE_TOLERANCE: f64 = 0.02;

/// What automatic alignment found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Alignment {
    /// The first full cycle's first sample (set as `start_sample`).
    pub start_sample: usize,
    /// Normalised cross-correlation at the peak (1: identical shape).
    pub correlation_peak: f64,
    /// The highest peak more than one PRTS state away, relative to it.
    pub second_peak_ratio: f64,
}

impl Recording {
    /// Finds the first full PRTS cycle of the recorded stimulus and sets
    /// `start_sample` to it; refused when the recording has no stimulus or
    /// PRTS spec, or when the peak is not clear.
    pub fn align_to_prts(&mut self) -> Result<Alignment, RecordingError> {
        let stimulus = self
            .stimulus
            .as_ref()
            .ok_or_else(|| align_error("a recorded stimulus is needed to align to"))?;
        let spec = self
            .prts_spec()
            .ok_or_else(|| align_error("a PRTS spec (preset) is needed to align to"))?;
        let signal = spec.signal(&SignalOptions::new(self.sample_rate_hz, 1.0, 1))?;
        let ideal = signal.position;
        let n = ideal.len();
        if stimulus.len() < n + 1 {
            return Err(align_error("the recording is shorter than one PRTS cycle"));
        }
        let (phase, peak, second) = phase_of(stimulus, &ideal, signal.samples_per_state);
        if !(peak >= MIN_PEAK && second <= MAX_SECOND_PEAK_RATIO) {
            return Err(RecordingError::AlignUnclear {
                peak,
                second_peak_ratio: second,
            });
        }
        let start = first_full_cycle(stimulus, &ideal, phase)
            .ok_or_else(|| align_error("no full PRTS cycle in the recording"))?;
        self.start_sample = start;
        self.cycle_starts = None;
        Ok(Alignment {
            start_sample: start,
            correlation_peak: peak,
            second_peak_ratio: second,
        })
    }
}

fn align_error(message: &str) -> RecordingError {
    RecordingError::Align {
        message: message.to_string(),
    }
}

/// The phase (0 … N−1) at which the recorded cycles start, the normalised
/// peak and the ratio of the second peak to it.
fn phase_of(stimulus: &[f64], ideal: &[f64], samples_per_state: usize) -> (usize, f64, f64) {
    let n = ideal.len();
    // Differences, folded modulo the period (sample i's step is i−1 → i).
    let mut folded = vec![0.0; n];
    for i in 1..stimulus.len() {
        folded[i % n] += stimulus[i] - stimulus[i - 1];
    }
    let ideal_steps: Vec<f64> = (0..n).map(|i| ideal[i] - ideal[(i + n - 1) % n]).collect();
    let correlation = circular_correlation(&folded, &ideal_steps);
    let norm = (folded.iter().map(|v| v * v).sum::<f64>()
        * ideal_steps.iter().map(|v| v * v).sum::<f64>())
    .sqrt();
    let (phase, &best) = correlation
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap_or((0, &0.0));
    let guard = samples_per_state.max(1);
    let second = correlation
        .iter()
        .enumerate()
        .filter(|(k, _)| {
            let d = k.abs_diff(phase);
            d.min(n - d) > guard
        })
        .map(|(_, &c)| c)
        .fold(f64::NEG_INFINITY, f64::max);
    let peak = if norm > 0.0 { best / norm } else { 0.0 };
    let ratio = if best > 0.0 {
        second.max(0.0) / best
    } else {
        1.0
    };
    (phase, peak, ratio)
}

/// c[k] = Σ_j a[(j + k) mod n] · b[j], by FFT.
fn circular_correlation(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len();
    let forward = fft_plans::forward(n);
    let inverse = fft_plans::inverse(n);
    let (mut a_in, mut b_in) = (a.to_vec(), b.to_vec());
    let mut fa = forward.make_output_vec();
    let mut fb = forward.make_output_vec();
    // Lengths match the plans, so the transforms cannot fail.
    let ok =
        forward.process(&mut a_in, &mut fa).is_ok() && forward.process(&mut b_in, &mut fb).is_ok();
    if !ok {
        return vec![0.0; n];
    }
    let mut product: Vec<_> = fa.iter().zip(&fb).map(|(x, y)| x * y.conj()).collect();
    // The inverse of a real signal's spectrum has real DC and Nyquist bins.
    if let Some(first) = product.first_mut() {
        first.im = 0.0;
    }
    if n % 2 == 0 {
        if let Some(last) = product.last_mut() {
            last.im = 0.0;
        }
    }
    let mut out = inverse.make_output_vec();
    if inverse.process(&mut product, &mut out).is_err() {
        return vec![0.0; n];
    }
    out.iter().map(|v| v / n as f64).collect()
}

/// The first start `phase + m·N` whose window is a full cycle.
fn first_full_cycle(stimulus: &[f64], ideal: &[f64], phase: usize) -> Option<usize> {
    let n = ideal.len();
    let ideal_norm = ideal.iter().map(|v| v * v).sum::<f64>().sqrt();
    let similarity = |start: usize| {
        let window = &stimulus[start..start + n];
        let dot: f64 = window.iter().zip(ideal).map(|(w, i)| w * i).sum();
        let norm = window.iter().map(|v| v * v).sum::<f64>().sqrt() * ideal_norm;
        if norm > 0.0 {
            dot / norm
        } else {
            0.0
        }
    };
    let starts: Vec<usize> = (phase..)
        .step_by(n)
        .take_while(|s| s + n <= stimulus.len())
        .collect();
    let scores: Vec<f64> = starts.iter().map(|&s| similarity(s)).collect();
    let best = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    starts
        .iter()
        .zip(&scores)
        .find(|(_, &score)| score >= best - FULL_CYCLE_TOLERANCE * best.abs())
        .map(|(&s, _)| s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::InputError;
    use prts::PrtsSpec;

    /// The ideal PRTS (prts-80 at 100 Hz: 2000-sample cycles) after a lead-in
    /// of `lead` samples at rest (negative: the recording starts `-lead`
    /// samples into a cycle), for 4 cycles; response half the stimulus.
    fn recording(lead: i64, noise: f64) -> (Recording, usize) {
        let spec = PrtsSpec::preset("prts-80").unwrap();
        let fs = 100.0;
        let ideal = spec
            .signal(&SignalOptions::new(fs, 2.0, 1))
            .unwrap()
            .position;
        let n = ideal.len() as i64;
        let total = (lead.max(0) + 4 * n) as usize;
        let mut state = 12345u64;
        let stimulus: Vec<f64> = (0..total as i64)
            .map(|i| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let r = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                let k = i - lead;
                let clean = if k < 0 {
                    ideal[0]
                } else {
                    ideal[(k % n) as usize]
                };
                clean + noise * r
            })
            .collect();
        let response: Vec<f64> = stimulus.iter().map(|s| 0.5 * s).collect();
        let mut r = Recording::new(fs, stimulus, response);
        r.prts = Some(spec);
        // The first full cycle: at the lead-in, or one cycle in when the
        // recording starts inside a cycle.
        let expected = if lead >= 0 { lead } else { lead + n } as usize;
        (r, expected)
    }

    #[test]
    fn lead_ins_and_lags_are_found_exactly() {
        // Lead-ins 0 to 3.7 s at 100 Hz, each with lags of −10 … +10 samples.
        for lead_s in [0.0, 0.9, 2.2, 3.7] {
            for lag in [-10i64, -3, 0, 4, 10] {
                let lead = (lead_s * 100.0f64).round() as i64 + lag;
                let (mut r, expected) = recording(lead, 0.01);
                let found = r.align_to_prts().unwrap();
                assert_eq!(found.start_sample, expected, "lead {lead_s} s, lag {lag}");
                assert_eq!(r.start_sample, expected);
                assert!(found.correlation_peak > 0.9, "{found:?}");
            }
        }
    }

    #[test]
    fn an_unclear_peak_is_refused_naming_the_option() {
        // A sinusoid is no PRTS: no clear correlation peak.
        let fs = 100.0;
        let s: Vec<f64> = (0..5000)
            .map(|i| (2.0 * std::f64::consts::PI * 0.3 * i as f64 / fs).sin())
            .collect();
        let mut r = Recording::new(fs, s.clone(), s);
        r.prts = Some(PrtsSpec::preset("prts-80").unwrap());
        let e = r.align_to_prts().unwrap_err();
        assert_eq!(e.field(), "align");
        assert!(e.to_string().contains("align"), "{e}");
    }
}
