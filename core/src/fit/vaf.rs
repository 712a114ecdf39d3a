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

/// Both VAFs of the model's periodic steady-state response to one period
/// `stimulus` against the `measured` period: eq. 6 and, when the measured
/// sway has variance, the measured-variance VAF. `harmonics(count)` gives H
/// at k·fs/n for k = 1 … count (count = ⌊n/2⌋).
///
/// The same quantities as [`periodic_response`] followed by
/// [`variance_accounted_for`] and [`variance_accounted_for_measured`],
/// evaluated without going back to the time domain: by Parseval, a sum of
/// squares of a mean-free periodic sequence is (1/n) Σ over the DFT bins
/// k ≠ 0 of |Z_k|², the bins 1 … ⌈n/2⌉−1 counted twice (their conjugate
/// twins) and the Nyquist bin once. So with X and M the DFTs of the
/// stimulus and the measured sway and B_k = H_k X_k (real part only at
/// Nyquist, as in [`periodic_response`]), Σ(BS_exp − BS_est)² and Σ BS_est²
/// are weighted sums of |M_k − B_k|² and |B_k|², and the 1/n cancels in
/// the ratio. This replaces the inverse FFT and three passes over the
/// period by one forward FFT of the measured sway; H is still needed on
/// every harmonic, since the measured stimulus has power on all of them
/// (its noise), so no harmonic can be left out exactly.
pub fn periodic_vafs(
    stimulus: &[f64],
    measured: &[f64],
    sample_rate_hz: f64,
    harmonics: impl FnOnce(usize) -> Vec<Complex64>,
) -> Result<(f64, Result<f64, VafError>), VafError> {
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
    if measured.len() != n {
        return Err(VafError::Invalid {
            field: "response",
            reason: format!(
                "{} measured samples against {n} model samples; they must be equal and non-zero",
                measured.len()
            ),
        });
    }
    let forward = crate::spectral::fft_plans::forward(n);
    let spectrum = |series: &[f64]| {
        let mut input = series.to_vec();
        let mut output = forward.make_output_vec();
        forward
            .process(&mut input, &mut output)
            .map(|_| output)
            .map_err(|e| VafError::Invalid {
                field: "stimulus",
                reason: e.to_string(),
            })
    };
    let x = spectrum(stimulus)?;
    let m = spectrum(measured)?;
    let bins = x.len();
    let h = harmonics(bins - 1);
    let (mut error, mut power, mut measured_power) = (0.0, 0.0, 0.0);
    for k in 1..bins {
        let nyquist = n % 2 == 0 && k == bins - 1;
        let mut b = h[k - 1] * x[k];
        if nyquist {
            b.im = 0.0;
        }
        let weight = if nyquist { 1.0 } else { 2.0 };
        error += weight * (m[k] - b).norm_sqr();
        power += weight * b.norm_sqr();
        measured_power += weight * m[k].norm_sqr();
    }
    if power.is_nan() || power <= 0.0 || !error.is_finite() {
        return Err(VafError::Invalid {
            field: "response",
            reason: "the model's sway has no variance, so eq. 6 is undefined".into(),
        });
    }
    let measured_vaf = if measured_power.is_nan() || measured_power <= 0.0 {
        Err(VafError::Invalid {
            field: "response",
            reason: "the measured sway has no variance, so the measured-variance VAF is undefined"
                .into(),
        })
    } else {
        Ok((1.0 - error / measured_power) * 100.0)
    };
    Ok(((1.0 - error / power) * 100.0, measured_vaf))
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
    fn vafs_from_spectra_equal_the_time_domain_ones() {
        // A random-looking stimulus and a measured sway (odd and even n):
        // the frequency-domain VAFs against periodic_response followed by
        // the time-domain eq. 6, for a first-order lag H = 1/(1 + i f/2).
        for n in [64usize, 63] {
            let fs = 16.0;
            let stimulus: Vec<f64> = (0..n).map(|i| ((i * i) % 17) as f64 - 8.0).collect();
            let measured: Vec<f64> = (0..n).map(|i| ((i * 7) % 11) as f64 * 0.3).collect();
            let h = |f: f64| Complex64::new(1.0, f / 2.0).inv();
            let estimated = periodic_response(&stimulus, fs, h).unwrap();
            let eq6 = variance_accounted_for(&measured, &estimated).unwrap();
            let by_measured = variance_accounted_for_measured(&measured, &estimated).unwrap();
            let (vaf, vaf_measured) = periodic_vafs(&stimulus, &measured, fs, |count| {
                (1..=count).map(|k| h(k as f64 * fs / n as f64)).collect()
            })
            .unwrap();
            assert!((vaf - eq6).abs() <= 1e-12 * eq6.abs(), "{vaf} vs {eq6}");
            let vaf_measured = vaf_measured.unwrap();
            assert!(
                (vaf_measured - by_measured).abs() <= 1e-12 * by_measured.abs(),
                "{vaf_measured} vs {by_measured}"
            );
        }
        // A flat measured sway: eq. 6 is defined, the measured one is not.
        let (_, measured) = periodic_vafs(&[1.0, -1.0, 2.0, 0.0], &[3.0; 4], 4.0, |c| {
            vec![Complex64::new(1.0, 0.0); c]
        })
        .unwrap();
        assert!(measured.is_err());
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
