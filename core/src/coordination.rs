//! Postural coordination in a stepped-sine tracking task: per frequency step,
//! the amplitude and phase of the ankle and hip angles at the step frequency,
//! their relative phase from the Hilbert analytic signal, the mean peak and
//! trough of each joint, and whether the two joints move in phase or in
//! anti-phase.
//!
//! The protocol and the measures are those of the postural-coordination
//! study the closed-loop DIP-model paper reproduces (after Bardy et al.
//! 2002): a target moving sinusoidally from 0.1 to 0.65 Hz in 0.05 Hz steps,
//! 10 periods each; "the mean values of the relative phase (Hilbert
//! transformed) between ankle and hip positions … as a function of the
//! frequency step", error bars the spread "during the 10 oscillations", joint
//! positions "the mean value of the maximum (or minimum) joint position
//! reached during the 10 oscillation periods"; in-phase at low frequencies,
//! anti-phase at high ones, with a transition around 0.4 Hz.
//!
//! The steps are located exactly as [`prts::SteppedSineSpec`] lays them out,
//! so a trial played from `swayid stimulus stepped-sine` is analysed with the
//! same frequencies, periods and ramps. Angles stay in the recording's unit;
//! phases are reported in degrees.

use num_complex::Complex64;
use realfft::RealFftPlanner;
use std::f64::consts::TAU;

/// Where the steps are in the recording and how much of each to analyse.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinationOptions {
    /// The steps as played: frequencies, periods per step, ramps.
    pub steps: prts::SteppedSineSpec,
    /// Leading periods of every step left out as transient.
    pub skip_periods: u32,
    /// When the first step starts in the recording, in s.
    pub start_s: f64,
}

/// One joint at one step: its oscillation at the step frequency (a DFT over
/// the analysed whole periods) and its mean extremes.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct JointAtStep {
    /// Zero-to-peak amplitude at the step frequency, in the recording's unit.
    pub amplitude: f64,
    /// Phase of `amplitude · cos(2π f (t − start_s) + phase)`, in degrees,
    /// with t − start_s from the step's start.
    pub phase_deg: f64,
    /// Mean over the analysed periods of each period's largest value.
    pub mean_max: f64,
    /// Mean over the analysed periods of each period's smallest value.
    pub mean_min: f64,
    /// `mean_max − mean_min`.
    pub peak_to_peak: f64,
}

/// Coordination mode: |relative phase| below 90° is in-phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    InPhase,
    AntiPhase,
}

/// One frequency step.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StepCoordination {
    pub frequency_hz: f64,
    /// Start of the analysed periods, in s.
    pub analysed_from_s: f64,
    pub periods_analysed: u32,
    pub ankle: JointAtStep,
    pub hip: JointAtStep,
    /// Circular mean over the analysed periods of each period's mean ankle −
    /// hip phase of the analytic signals, in degrees in (−180, 180].
    pub relative_phase_deg: f64,
    /// Circular standard deviation of those period means, √(−2 ln R̄), in
    /// degrees.
    pub relative_phase_sd_deg: f64,
    /// Ankle − hip phase of the DFT at the step frequency, in degrees: the
    /// same quantity by the frequency-domain route.
    pub dft_relative_phase_deg: f64,
    pub mode: Mode,
}

/// The analysis of a whole trial.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CoordinationReport {
    pub steps: Vec<StepCoordination>,
    /// The frequency of the first step whose mode differs from the first
    /// step's, in Hz; absent when the mode never changes.
    pub transition_frequency_hz: Option<f64>,
}

/// Why a trial could not be analysed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CoordinationError {
    /// The steps as played are not a valid stepped sine; the step list is
    /// this analysis' `steps`, not a design's `frequencies_hz`.
    #[error("{}", as_steps(.0))]
    Steps(#[from] prts::StimulusError),
    #[error(
        "hip: {hip} samples, but the ankle has {ankle}; allowed: two series of the same length"
    )]
    Lengths { ankle: usize, hip: usize },
    #[error("skip_periods: {skip} of {periods} periods per step leaves none to analyse; allowed: 0 to {}", periods - 1)]
    SkipAll { skip: u32, periods: u32 },
    #[error("start_s: {0} is not allowed; it must be a finite number of seconds, 0 or more")]
    Start(f64),
    #[error("steps: step {index} ({frequency_hz} Hz) ends at {end_s} s, after the recording's last sample at {last_s} s; allowed: steps that fit in the recording (check steps, periods, ramp_periods and start_s)")]
    Beyond {
        index: usize,
        frequency_hz: f64,
        end_s: f64,
        last_s: f64,
    },
    #[error("steps: step {index} ({frequency_hz} Hz) spans fewer than 4 samples a period at {sample_rate_hz} Hz; allowed: periods of at least 4 samples")]
    TooFewSamples {
        index: usize,
        frequency_hz: f64,
        sample_rate_hz: f64,
    },
}

impl crate::error::InputError for CoordinationError {
    fn field(&self) -> std::borrow::Cow<'_, str> {
        match self {
            CoordinationError::Steps(e) => match e.field() {
                "frequencies_hz" => "steps".into(),
                field => field.into(),
            },
            CoordinationError::Lengths { .. } => "hip".into(),
            CoordinationError::SkipAll { .. } => "skip_periods".into(),
            CoordinationError::Start(_) => "start_s".into(),
            CoordinationError::Beyond { .. } | CoordinationError::TooFewSamples { .. } => {
                "steps".into()
            }
        }
    }
}

/// A step-design message with the step list named `steps`.
fn as_steps(error: &prts::StimulusError) -> String {
    let message = error.to_string();
    match message.strip_prefix("frequencies_hz") {
        Some(rest) => format!("steps{rest}"),
        None => message,
    }
}

/// The coordination of `ankle` and `hip` (same unit, sampled at
/// `sample_rate_hz`) over the steps `options` locate.
pub fn coordination(
    ankle: &[f64],
    hip: &[f64],
    sample_rate_hz: f64,
    options: &CoordinationOptions,
) -> Result<CoordinationReport, CoordinationError> {
    if ankle.len() != hip.len() {
        return Err(CoordinationError::Lengths {
            ankle: ankle.len(),
            hip: hip.len(),
        });
    }
    if !(options.start_s.is_finite() && options.start_s >= 0.0) {
        return Err(CoordinationError::Start(options.start_s));
    }
    let (layout, _) = options.steps.steps(sample_rate_hz)?;
    let periods = options.steps.periods;
    if options.skip_periods >= periods {
        return Err(CoordinationError::SkipAll {
            skip: options.skip_periods,
            periods,
        });
    }
    let fs = sample_rate_hz;
    let last_s = ankle.len().saturating_sub(1) as f64 / fs;
    // Check every step fits before analysing any.
    for (index, step) in layout.iter().enumerate() {
        let end_s = options.start_s + step.start_s + step.duration_s;
        if (end_s * fs).round() as usize > ankle.len() {
            return Err(CoordinationError::Beyond {
                index,
                frequency_hz: step.frequency_hz,
                end_s,
                last_s,
            });
        }
        if fs / step.frequency_hz < 4.0 {
            return Err(CoordinationError::TooFewSamples {
                index,
                frequency_hz: step.frequency_hz,
                sample_rate_hz: fs,
            });
        }
    }
    let mut steps = Vec::with_capacity(layout.len());
    for step in &layout {
        let f = step.frequency_hz;
        let step_start = options.start_s + step.start_s;
        let from_s = step_start + f64::from(options.skip_periods) / f;
        let first = (from_s * fs).round() as usize;
        let analysed = periods - options.skip_periods;
        let len = ((f64::from(analysed) / f) * fs).round() as usize;
        // Rounding the window's ends may reach one sample past a step that
        // ends on the last sample: refused, never sliced past the end.
        if first + len > ankle.len() {
            return Err(CoordinationError::Beyond {
                index: steps.len(),
                frequency_hz: f,
                end_s: (first + len) as f64 / fs,
                last_s,
            });
        }
        let window = first..first + len;
        // Period p of the window: samples [bounds[p], bounds[p + 1]).
        let bounds: Vec<usize> = (0..=analysed)
            .map(|p| ((f64::from(p) / f) * fs).round() as usize)
            .collect();
        let a = &ankle[window.clone()];
        let h = &hip[window];
        let joint = |x: &[f64]| joint_at_step(x, f, fs, first as f64 / fs - step_start, &bounds);
        let ankle_at = joint(a);
        let hip_at = joint(h);
        let za = analytic_signal(a);
        let zh = analytic_signal(h);
        let period_means: Vec<f64> = bounds
            .windows(2)
            .map(|w| {
                let sum: Complex64 = (w[0]..w[1]).map(|i| za[i] * zh[i].conj()).map(unit).sum();
                sum.arg()
            })
            .collect();
        let (mean, sd) = circular_mean_sd(&period_means);
        let relative_phase_deg = wrap_deg(mean.to_degrees());
        steps.push(StepCoordination {
            frequency_hz: f,
            analysed_from_s: from_s,
            periods_analysed: analysed,
            relative_phase_deg,
            relative_phase_sd_deg: sd.to_degrees(),
            dft_relative_phase_deg: wrap_deg(ankle_at.phase_deg - hip_at.phase_deg),
            mode: if relative_phase_deg.abs() < 90.0 {
                Mode::InPhase
            } else {
                Mode::AntiPhase
            },
            ankle: ankle_at,
            hip: hip_at,
        });
    }
    let transition_frequency_hz = steps
        .first()
        .and_then(|first| steps.iter().find(|s| s.mode != first.mode))
        .map(|s| s.frequency_hz);
    Ok(CoordinationReport {
        steps,
        transition_frequency_hz,
    })
}

/// `x` at the step frequency `f` by a DFT over the window (whole periods),
/// the phase referred to the step's start `offset_s` before the window, and
/// the mean extremes of its periods.
fn joint_at_step(x: &[f64], f: f64, fs: f64, offset_s: f64, bounds: &[usize]) -> JointAtStep {
    let n = x.len() as f64;
    let sum: Complex64 = x
        .iter()
        .enumerate()
        .map(|(i, &v)| v * Complex64::from_polar(1.0, -TAU * f * (i as f64 / fs + offset_s)))
        .sum();
    let coefficient = sum * (2.0 / n);
    let periods = (bounds.len() - 1) as f64;
    let (mut max_sum, mut min_sum) = (0.0, 0.0);
    for w in bounds.windows(2) {
        let period = &x[w[0]..w[1].min(x.len())];
        max_sum += period.iter().copied().fold(f64::MIN, f64::max);
        min_sum += period.iter().copied().fold(f64::MAX, f64::min);
    }
    let (mean_max, mean_min) = (max_sum / periods, min_sum / periods);
    JointAtStep {
        amplitude: coefficient.norm(),
        phase_deg: coefficient.arg().to_degrees(),
        mean_max,
        mean_min,
        peak_to_peak: mean_max - mean_min,
    }
}

fn unit(z: Complex64) -> Complex64 {
    let r = z.norm();
    if r > 0.0 {
        z / r
    } else {
        Complex64::new(0.0, 0.0)
    }
}

/// The analytic signal x̃ + j H[x̃] of the mean-removed `x`, with the Hilbert
/// transform taken on the DFT grid (−j on positive, +j on negative
/// frequencies, 0 at DC and Nyquist): exact for whole periods of a sinusoid.
pub fn analytic_signal(x: &[f64]) -> Vec<Complex64> {
    let n = x.len();
    if n < 2 {
        return x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let mut centred: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let mut planner = RealFftPlanner::<f64>::new();
    let forward = planner.plan_fft_forward(n);
    let inverse = planner.plan_fft_inverse(n);
    let mut spectrum = forward.make_output_vec();
    let mut input = centred.clone();
    // Lengths match the plans, so the transforms cannot fail.
    let _ = forward.process(&mut input, &mut spectrum);
    let last = spectrum.len() - 1;
    for (k, s) in spectrum.iter_mut().enumerate() {
        *s = if k == 0 || (k == last && n % 2 == 0) {
            Complex64::new(0.0, 0.0)
        } else {
            // −j X, and the inverse's 1/n.
            Complex64::new(s.im, -s.re) / n as f64
        };
    }
    let mut hilbert = inverse.make_output_vec();
    let _ = inverse.process(&mut spectrum, &mut hilbert);
    centred
        .drain(..)
        .zip(hilbert)
        .map(|(re, im)| Complex64::new(re, im))
        .collect()
}

/// Circular mean (rad, in (−π, π]) and circular standard deviation
/// √(−2 ln R̄) (rad) of `angles` in rad, R̄ the mean resultant length
/// (Mardia & Jupp 2000, *Directional Statistics*, §2.3.4). Zero spread gives
/// 0; an empty list gives (0, 0).
pub fn circular_mean_sd(angles: &[f64]) -> (f64, f64) {
    if angles.is_empty() {
        return (0.0, 0.0);
    }
    let sum: Complex64 = angles.iter().map(|&a| Complex64::from_polar(1.0, a)).sum();
    let resultant = (sum.norm() / angles.len() as f64).min(1.0);
    // R̄ rounds to 1 for identical angles: a spread of exactly +0.
    let variance = -2.0 * resultant.ln();
    let sd = if resultant == 0.0 {
        f64::INFINITY
    } else if variance > 0.0 {
        variance.sqrt()
    } else {
        0.0
    };
    (sum.arg(), sd)
}

/// An angle in degrees wrapped into (−180, 180].
fn wrap_deg(angle: f64) -> f64 {
    let wrapped = (angle + 180.0).rem_euclid(360.0) - 180.0;
    if wrapped == -180.0 {
        180.0
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circular_statistics_match_hand_computed_values() {
        // 10°, 20°, 30°: mean 20°; R̄ = (1 + 2 cos 10°)/3 = 0.989 871 835,
        // ln R̄ = −0.010 179 78, √(0.020 359 56) = 0.142 687 rad = 8.1754°.
        let (mean, sd) =
            circular_mean_sd(&[10f64.to_radians(), 20f64.to_radians(), 30f64.to_radians()]);
        assert!((mean.to_degrees() - 20.0).abs() < 1e-12);
        assert!((sd - 0.142_687).abs() < 1e-6, "{sd}");
        // 350° and 10° straddle 0: mean 0°, not 180°; R̄ = cos 10° =
        // 0.984 807 75, ln R̄ = −0.015 308 83, √(0.030 617 66) = 0.174 979 rad.
        let (mean, sd) = circular_mean_sd(&[350f64.to_radians(), 10f64.to_radians()]);
        assert!(mean.to_degrees().abs() < 1e-12);
        assert!((sd - 0.174_979).abs() < 1e-6, "{sd}");
        let (_, sd) = circular_mean_sd(&[1.0, 1.0, 1.0]);
        assert!(sd == 0.0 && sd.is_sign_positive());
        assert_eq!(wrap_deg(190.0), -170.0);
        assert_eq!(wrap_deg(-180.0), 180.0);
    }

    #[test]
    fn known_phases_are_recovered_at_every_step_within_a_degree() {
        // The paper's protocol at 50 Hz: 0.1 … 0.65 Hz, 10 periods, no ramp.
        // Ankle 2 sin(ωt + 15°) against hip 3 sin(ωt − 5°) below 0.4 Hz
        // (relative phase 20°), ankle 0.5 sin(ωt + 100°) against hip 4
        // sin(ωt − 60°) from 0.4 Hz (160°).
        let spec = prts::SteppedSineSpec {
            frequencies_hz: (0..12)
                .map(|i| ((0.1 + 0.05 * i as f64) * 1e12).round() / 1e12)
                .collect(),
            periods: 10,
            ramp_periods: 0.0,
        };
        let fs = 50.0;
        let (layout, duration) = spec.steps(fs).unwrap();
        let n = (duration * fs).ceil() as usize + 10;
        let (mut ankle, mut hip) = (vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            let t = i as f64 / fs;
            let step = layout.iter().rev().find(|s| t >= s.start_s).unwrap();
            let f = step.frequency_hz;
            let w = TAU * f * (t - step.start_s);
            let (aa, pa, ah, ph) = if f < 0.4 - 1e-9 {
                (2.0, 15.0, 3.0, -5.0)
            } else {
                (0.5, 100.0, 4.0, -60.0)
            };
            ankle[i] = aa * (w + f64::to_radians(pa)).sin();
            hip[i] = ah * (w + f64::to_radians(ph)).sin();
        }
        let options = CoordinationOptions {
            steps: spec,
            skip_periods: 1,
            start_s: 0.0,
        };
        let report = coordination(&ankle, &hip, fs, &options).unwrap();
        assert_eq!(report.steps.len(), 12);
        for step in &report.steps {
            let low = step.frequency_hz < 0.4 - 1e-9;
            let (expected, aa, ah) = if low {
                (20.0, 2.0, 3.0)
            } else {
                (160.0, 0.5, 4.0)
            };
            // Steps whose period is not a whole number of samples (0.15 Hz:
            // 333.3 samples) get a window off by a fraction of a sample:
            // within a degree, as asked of the method.
            assert!((step.relative_phase_deg - expected).abs() < 1.0, "{step:?}");
            assert!(
                (step.dft_relative_phase_deg - expected).abs() < 1.0,
                "{step:?}"
            );
            assert!(step.relative_phase_sd_deg < 1.0, "{step:?}");
            assert!((step.ankle.amplitude - aa).abs() < 0.02 * aa, "{step:?}");
            assert!((step.hip.amplitude - ah).abs() < 0.02 * ah, "{step:?}");
            // Mean extremes of a sampled sine: within the sampling of its peak.
            assert!(
                (step.hip.peak_to_peak - 2.0 * ah).abs() < 0.01 * ah,
                "{step:?}"
            );
            assert_eq!(step.mode, if low { Mode::InPhase } else { Mode::AntiPhase });
            assert_eq!(step.periods_analysed, 9);
        }
        // 0.2 Hz: 250 samples a period, exact: sin(ωt + 15°) = cos(ωt − 75°).
        let exact = &report.steps[2];
        assert!((exact.relative_phase_deg - 20.0).abs() < 1e-9, "{exact:?}");
        assert!((exact.ankle.phase_deg + 75.0).abs() < 1e-9, "{exact:?}");
        assert!((exact.ankle.amplitude - 2.0).abs() < 1e-12);
        assert_eq!(report.transition_frequency_hz, Some(0.4));

        let mut above = options.clone();
        above.steps.frequencies_hz[3] = 30.0;
        let error = coordination(&ankle, &hip, fs, &above).unwrap_err();
        use crate::error::InputError;
        assert_eq!(error.field(), "steps");
        assert_eq!(
            error.to_string(),
            "steps: 30 Hz is not below the Nyquist frequency 25 Hz (half of sample_rate_hz); lower it or raise the sample rate"
        );

        let short = coordination(&ankle[..1000], &hip[..1000], fs, &options).unwrap_err();
        assert!(
            short
                .to_string()
                .starts_with("steps: step 0 (0.1 Hz) ends at 100 s"),
            "{short}"
        );
    }
}
