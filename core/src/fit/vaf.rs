//! Variance accounted for (eq. 6) and the periodic steady-state response it
//! compares against.
//!
//! VAF = (1 − Σ(BS_exp − BS_est)² / Σ BS_est²) · 100 %, with BS_exp the
//! cycle-averaged measured sway and BS_est the model's periodic steady-state
//! response to the cycle-averaged stimulus, both with their means removed.
//! The denominator is the model's sway, not the measured one: that is the
//! seed paper's choice (eq. 6) and it is kept, although the more common VAF
//! divides by the measured variance; the two differ when the model's sway is
//! smaller or larger than the measured sway.
//!
//! BS_est is computed exactly in the frequency domain: one period of the
//! stimulus is periodic, so its DFT gives every harmonic up to Nyquist; each
//! is multiplied by H at its frequency and transformed back. The DC bin is
//! dropped (means are removed anyway); at Nyquist (even N) only the real part
//! of H·X is kept, since a real sequence has a real Nyquist coefficient.

use num_complex::Complex64;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VafError {
    #[error("{field}: {reason}")]
    Invalid { field: &'static str, reason: String },
}

/// The periodic steady-state response to one period `stimulus` sampled at
/// `sample_rate_hz` of the system with frequency response `response(f_hz)`.
pub fn periodic_response(
    stimulus: &[f64],
    sample_rate_hz: f64,
    response: impl Fn(f64) -> Complex64,
) -> Result<Vec<f64>, VafError> {
    let n = stimulus.len();
    if n < 2 {
        return Err(VafError::Invalid {
            field: "stimulus",
            reason: format!("{n} samples; at least 2 are needed"),
        });
    }
    if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
        return Err(VafError::Invalid {
            field: "sample_rate_hz",
            reason: format!("{sample_rate_hz} is not a positive number of Hz"),
        });
    }
    if let Some(i) = stimulus.iter().position(|v| !v.is_finite()) {
        return Err(VafError::Invalid {
            field: "stimulus",
            reason: format!("sample {i} is not a finite number"),
        });
    }
    let (forward, inverse) = (
        crate::spectral::fft_plans::forward(n),
        crate::spectral::fft_plans::inverse(n),
    );
    let mut input = stimulus.to_vec();
    let mut spectrum = forward.make_output_vec();
    forward
        .process(&mut input, &mut spectrum)
        .map_err(|e| VafError::Invalid {
            field: "stimulus",
            reason: e.to_string(),
        })?;
    let bins = spectrum.len();
    for (k, x) in spectrum.iter_mut().enumerate() {
        *x = if k == 0 {
            Complex64::new(0.0, 0.0)
        } else {
            let y = response(k as f64 * sample_rate_hz / n as f64) * *x;
            if n % 2 == 0 && k == bins - 1 {
                Complex64::new(y.re, 0.0)
            } else {
                y
            }
        };
    }
    let mut output = inverse.make_output_vec();
    inverse
        .process(&mut spectrum, &mut output)
        .map_err(|e| VafError::Invalid {
            field: "stimulus",
            reason: e.to_string(),
        })?;
    for v in &mut output {
        *v /= n as f64;
    }
    Ok(output)
}

fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

/// Eq. 6 in percent, means removed from both series.
pub fn variance_accounted_for(measured: &[f64], estimated: &[f64]) -> Result<f64, VafError> {
    if measured.len() != estimated.len() || measured.is_empty() {
        return Err(VafError::Invalid {
            field: "response",
            reason: format!(
                "{} measured samples against {} model samples; they must be equal and non-zero",
                measured.len(),
                estimated.len()
            ),
        });
    }
    let (measured_mean, estimated_mean) = (mean(measured), mean(estimated));
    let error: f64 = measured
        .iter()
        .zip(estimated)
        .map(|(a, b)| {
            let d = (a - measured_mean) - (b - estimated_mean);
            d * d
        })
        .sum();
    let power: f64 = estimated
        .iter()
        .map(|b| (b - estimated_mean) * (b - estimated_mean))
        .sum();
    if power.is_nan() || power <= 0.0 || !error.is_finite() {
        return Err(VafError::Invalid {
            field: "response",
            reason: "the model's sway has no variance, so eq. 6 is undefined".into(),
        });
    }
    Ok((1.0 - error / power) * 100.0)
}

/// VAF in percent with the measured sway's variance as the denominator,
/// (1 − Σ(BS_exp − BS_est)² / Σ BS_exp²) · 100 %, means removed: the more
/// common definition, beside eq. 6's.
pub fn variance_accounted_for_measured(
    measured: &[f64],
    estimated: &[f64],
) -> Result<f64, VafError> {
    // Eq. 6 with the roles of the denominators swapped: the error is
    // symmetric in the two series.
    variance_accounted_for(estimated, measured).map_err(|_| VafError::Invalid {
        field: "response",
        reason: "the measured sway has no variance, so the measured-variance VAF is undefined"
            .into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn periodic_response_of_a_known_filter_to_a_sinusoid() {
        // x = cos(2π·3t/N·fs…) at harmonic 3 of N = 64 samples; H = 0.5·e^{−iπ/3}
        // at that frequency gives 0.5·cos(θ − π/3) exactly.
        let n = 64;
        let fs = 32.0;
        let x: Vec<f64> = (0..n)
            .map(|i| (TAU * 3.0 * i as f64 / n as f64).cos() + 0.25)
            .collect();
        let f3 = 3.0 * fs / n as f64;
        let y = periodic_response(&x, fs, |f| {
            if (f - f3).abs() < 1e-12 {
                Complex64::from_polar(0.5, -TAU / 6.0)
            } else {
                Complex64::new(7.0, 1.0)
            }
        })
        .unwrap();
        for (i, v) in y.iter().enumerate() {
            let expected = 0.5 * (TAU * 3.0 * i as f64 / n as f64 - TAU / 6.0).cos();
            assert!(
                (v - expected).abs() < 1e-12,
                "sample {i}: {v} vs {expected}"
            );
        }
    }

    #[test]
    fn vaf_exact_and_scaled() {
        let estimated: Vec<f64> = (0..100).map(|i| (i as f64 * 0.3).sin() + 2.0).collect();
        assert!((variance_accounted_for(&estimated, &estimated).unwrap() - 100.0).abs() < 1e-12);
        // Measured = half the model's sway plus an offset: Σ(0.5 s)²/Σ s² = 0.25 → 75 %.
        let half: Vec<f64> = estimated.iter().map(|v| 0.5 * v + 10.0).collect();
        assert!((variance_accounted_for(&half, &estimated).unwrap() - 75.0).abs() < 1e-9);
        // Twice the sway: Σ s²/Σ s² = 1 → 0 %.
        let double: Vec<f64> = estimated.iter().map(|v| 2.0 * v).collect();
        assert!(variance_accounted_for(&double, &estimated).unwrap().abs() < 1e-9);
        assert!(variance_accounted_for(&[1.0], &[1.0, 2.0]).is_err());
        // Measured = half the model's sway: Σ(0.5 s)²/Σ(0.5 s)² = 1 → 0 %;
        // twice: Σ s²/Σ(2 s)² = 0.25 → 75 %.
        assert!(
            variance_accounted_for_measured(&half, &estimated)
                .unwrap()
                .abs()
                < 1e-9
        );
        assert!(
            (variance_accounted_for_measured(&double, &estimated).unwrap() - 75.0).abs() < 1e-9
        );
    }
}
