//! Multisines, sums of sines and stepped sines checked against closed forms
//! and an independent FFT (rustfft): where the power lies, the crest factor
//! against Schroeder's phases summed here by hand, the derivatives, the step
//! timing, and the errors.

use prts::{
    LineGrid, MultisineOptions, MultisineSpec, PhaseRule, SteppedSineSpec, StimulusError,
    SumOfSinesSpec,
};
use rustfft::{num_complex::Complex64, FftPlanner};
use std::f64::consts::{PI, SQRT_2, TAU};

fn dft(values: &[f64]) -> Vec<Complex64> {
    let mut buffer: Vec<Complex64> = values.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    FftPlanner::new()
        .plan_fft_forward(buffer.len())
        .process(&mut buffer);
    buffer
}

/// Peak |x| over RMS, written out here rather than taken from the crate.
fn crest(values: &[f64]) -> f64 {
    let peak = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rms = (values.iter().map(|v| v * v).sum::<f64>() / values.len() as f64).sqrt();
    peak / rms
}

fn spec(lines: LineGrid, f_max_hz: f64, phases: PhaseRule) -> MultisineSpec {
    MultisineSpec {
        period_s: 20.0,
        f_min_hz: 0.0,
        f_max_hz,
        lines,
        amplitude_exponent: 0.0,
        phases,
        seed: 0,
    }
}

fn options(sample_rate_hz: f64, cycles: usize) -> MultisineOptions {
    MultisineOptions {
        sample_rate_hz,
        amplitude_pp: 1.0,
        cycles,
    }
}

#[test]
fn flat_31_line_odd_multisine_is_optimised_below_crest_factor_1_5_and_below_schroeder() {
    // Odd harmonics 1, 3, …, 61 of 1/20 s: 31 lines up to 3.05 Hz.
    let (optimised, lines) = spec(LineGrid::Odd, 3.05, PhaseRule::Optimised)
        .signal(&options(100.0, 1))
        .unwrap();
    assert_eq!(
        lines.harmonics,
        (0..31).map(|m| 2 * m + 1).collect::<Vec<u64>>()
    );
    let reached = crest(&optimised.position);
    assert!(reached <= 1.5, "optimised crest factor {reached}");
    assert!((optimised.crest_factor - reached).abs() < 1e-12);
    // The optimised phases leave the power on the 31 lines: one period of
    // 2000 samples, bins 1, 3, …, 61 and their mirrors.
    let spectrum = dft(&optimised.position);
    let total: f64 = spectrum.iter().map(|x| x.norm_sqr()).sum();
    let off: f64 = spectrum
        .iter()
        .enumerate()
        .filter(|&(b, _)| {
            let k = b.min(2000 - b);
            !(k % 2 == 1 && k <= 61)
        })
        .map(|(_, x)| x.norm_sqr())
        .sum();
    assert!(off < 1e-12 * total, "{}", off / total);

    // Schroeder's phases for F = 31 flat lines, −π m(m − 1)/F for line m =
    // 1…F, summed here sample by sample.
    let f = 31.0;
    let schroeder: Vec<f64> = (0..2000)
        .map(|i| {
            let t = i as f64 / 100.0;
            (1..=31)
                .map(|m| {
                    let k = (2 * m - 1) as f64;
                    let m = m as f64;
                    (TAU * k * t / 20.0 - PI * m * (m - 1.0) / f).cos()
                })
                .sum()
        })
        .collect();
    let schroeder_crest = crest(&schroeder);
    assert!(reached <= schroeder_crest, "{reached} vs {schroeder_crest}");
    assert!((lines.schroeder_crest_factor - schroeder_crest).abs() < 1e-9);
    let (plain, _) = spec(LineGrid::Odd, 3.05, PhaseRule::Schroeder)
        .signal(&options(100.0, 1))
        .unwrap();
    assert!((crest(&plain.position) - schroeder_crest).abs() < 1e-9);
    // Same scale: the Schroeder signal scaled to 1 peak to peak is the crate's.
    let (low, high) = schroeder
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), &v| (l.min(v), h.max(v)));
    for (ours, theirs) in plain.position.iter().zip(&schroeder) {
        assert!((ours - theirs / (high - low)).abs() < 1e-12);
    }
}

#[test]
fn power_lies_on_the_excited_lines_only_and_the_spectrum_is_as_designed() {
    for (lines, exponent) in [
        (LineGrid::Odd, 0.0),
        (LineGrid::All, 1.0),
        (LineGrid::OddOdd, 0.5),
        (LineGrid::RandomOdd, 0.0),
    ] {
        let mut design = spec(lines.clone(), 2.0, PhaseRule::Optimised);
        design.amplitude_exponent = exponent;
        let (signal, found) = design.signal(&options(50.0, 3)).unwrap();
        let n = 1000;
        assert_eq!(signal.len(), 3 * n);
        // Three periods: the lines sit on every third bin of the 3000-point DFT.
        let spectrum = dft(&signal.position);
        let total: f64 = spectrum.iter().map(|x| x.norm_sqr()).sum();
        let excited: Vec<usize> = found.harmonics.iter().map(|&k| 3 * k as usize).collect();
        let off: f64 = spectrum
            .iter()
            .enumerate()
            .filter(|(b, _)| !excited.contains(b) && !excited.contains(&(3 * n - b)))
            .map(|(_, x)| x.norm_sqr())
            .sum();
        assert!(off < 1e-12 * total, "{lines:?}: {}", off / total);
        // Amplitude ∝ k^−exponent: |X| = N a / 2 with N = 3000.
        let reference = spectrum[excited[0]].norm() * (found.harmonics[0] as f64).powf(exponent);
        for (&bin, &k) in excited.iter().zip(&found.harmonics) {
            let expected = reference * (k as f64).powf(-exponent);
            assert!(
                (spectrum[bin].norm() - expected).abs() < 1e-9 * reference,
                "{lines:?} harmonic {k}"
            );
        }
        // The reported amplitudes are the zero-to-peak ones of the DFT.
        for (&bin, &a) in excited.iter().zip(&found.amplitudes) {
            assert!((spectrum[bin].norm() * 2.0 / 3000.0 - a).abs() < 1e-12);
        }
        let (low, high) = signal.position[..n]
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), &v| (l.min(v), h.max(v)));
        assert!((high - low - 1.0).abs() < 1e-12);
        assert_eq!(
            signal.excited_frequencies_hz,
            found
                .harmonics
                .iter()
                .map(|&k| k as f64 / 20.0)
                .collect::<Vec<_>>()
        );
    }
}

#[test]
fn grids_pick_the_lines_they_name() {
    let harmonics = |grid: LineGrid, f_min: f64, seed: u64| {
        let mut design = spec(grid, 1.0, PhaseRule::Schroeder);
        design.f_min_hz = f_min;
        design.seed = seed;
        design.harmonics(100.0).unwrap()
    };
    // 1/20 s fundamental, up to 1 Hz = harmonic 20.
    assert_eq!(
        harmonics(LineGrid::All, 0.0, 0),
        (1..=20).collect::<Vec<_>>()
    );
    assert_eq!(
        harmonics(LineGrid::All, 0.5, 0),
        (10..=20).collect::<Vec<_>>()
    );
    assert_eq!(harmonics(LineGrid::OddOdd, 0.0, 0), vec![1, 5, 9, 13, 17]);
    assert_eq!(
        harmonics(LineGrid::List(vec![2, 7, 30]), 0.0, 0),
        vec![2, 7, 30]
    );
    // Random odd: odd harmonics 1…19 in groups (1,3,5) (7,9,11) (13,15,17) (19);
    // one of each full group left out, the same for the same seed.
    for seed in 0..20 {
        let lines = harmonics(LineGrid::RandomOdd, 0.0, seed);
        assert_eq!(lines, harmonics(LineGrid::RandomOdd, 0.0, seed));
        assert_eq!(lines.len(), 7);
        for group in [[1, 3, 5], [7, 9, 11], [13, 15, 17]] {
            assert_eq!(group.iter().filter(|k| lines.contains(k)).count(), 2);
        }
        assert!(lines.contains(&19));
    }
    let patterns: std::collections::BTreeSet<Vec<u64>> = (0..20)
        .map(|seed| harmonics(LineGrid::RandomOdd, 0.0, seed))
        .collect();
    assert!(patterns.len() > 5, "seeds give {} patterns", patterns.len());
}

#[test]
fn multisine_velocity_and_peaks_are_the_exact_derivatives_of_its_lines() {
    let (signal, lines) = spec(LineGrid::Odd, 1.0, PhaseRule::Optimised)
        .signal(&options(100.0, 1))
        .unwrap();
    let mut peak_acceleration = 0.0f64;
    for i in 0..2000 {
        let t = i as f64 / 100.0;
        let (mut x, mut v, mut a) = (0.0, 0.0, 0.0);
        for ((&k, &amplitude), &phase) in lines
            .harmonics
            .iter()
            .zip(&lines.amplitudes)
            .zip(&lines.phases_rad)
        {
            let w = TAU * k as f64 / 20.0;
            x += amplitude * (w * t + phase).cos();
            v -= amplitude * w * (w * t + phase).sin();
            a -= amplitude * w * w * (w * t + phase).cos();
        }
        assert!((signal.position[i] - x).abs() < 1e-12, "sample {i}");
        assert!((signal.velocity[i] - v).abs() < 1e-11, "sample {i}");
        peak_acceleration = peak_acceleration.max(a.abs());
    }
    let peak_velocity = signal.velocity.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert_eq!(signal.peak_velocity, peak_velocity);
    assert!((signal.peak_acceleration - peak_acceleration).abs() < 1e-10);
}

#[test]
fn sum_of_sines_is_the_closed_form_with_its_peaks() {
    // One sine of 2 (unit) at 1 Hz sampled at 100 Hz hits its peaks: crest
    // factor √2, peak velocity 2·2π, peak acceleration 2·(2π)².
    let one = SumOfSinesSpec {
        frequencies_hz: vec![1.0],
        amplitudes: vec![2.0],
        phases_deg: vec![],
        duration_s: 4.0,
    }
    .signal(100.0)
    .unwrap();
    assert_eq!(one.len(), 400);
    assert!((one.crest_factor - SQRT_2).abs() < 1e-12);
    assert!((one.peak_velocity - 2.0 * TAU).abs() < 1e-9);
    assert!((one.peak_acceleration - 2.0 * TAU * TAU).abs() < 1e-9);

    let design = SumOfSinesSpec {
        frequencies_hz: vec![0.3, 0.1],
        amplitudes: vec![0.5, 1.0],
        phases_deg: vec![90.0, 0.0],
        duration_s: 10.0,
    };
    let signal = design.signal(20.0).unwrap();
    assert_eq!(signal.excited_frequencies_hz, vec![0.1, 0.3]);
    for i in 0..200 {
        let t = i as f64 / 20.0;
        // sin(x + 90°) = cos x.
        let x = 0.5 * (TAU * 0.3 * t).cos() + (TAU * 0.1 * t).sin();
        let v = -0.5 * TAU * 0.3 * (TAU * 0.3 * t).sin() + TAU * 0.1 * (TAU * 0.1 * t).cos();
        assert!((signal.position[i] - x).abs() < 1e-12);
        assert!((signal.velocity[i] - v).abs() < 1e-12);
    }
}

#[test]
fn stepped_sine_holds_whole_periods_at_each_step_from_phase_zero() {
    // 0.1, 0.2, 0.25 Hz, 3 periods each: 30 s, 15 s, 12 s; with 1-period
    // ramps of 2/(0.1+0.2) = 6.667 s and 2/(0.2+0.25) = 4.444 s.
    let design = SteppedSineSpec {
        frequencies_hz: vec![0.1, 0.2, 0.25],
        periods: 3,
        ramp_periods: 0.0,
    };
    let (signal, steps) = design.signal(20.0, 2.0).unwrap();
    let starts: Vec<f64> = steps.iter().map(|s| s.start_s).collect();
    assert_eq!(starts, vec![0.0, 30.0, 45.0]);
    assert_eq!(signal.len(), 57 * 20);
    assert!((signal.crest_factor - SQRT_2).abs() < 1e-9);
    // Each step: a sine of amplitude 1 at its frequency from phase 0, found
    // by a DFT over its whole periods.
    for step in &steps {
        let first = (step.start_s * 20.0).round() as usize;
        let len = (step.duration_s * 20.0).round() as usize;
        let window = &signal.position[first..first + len];
        let spectrum = dft(window);
        let bin = step.periods as usize;
        // sin: X = −j N/2 at the step's bin.
        assert!((spectrum[bin] - Complex64::new(0.0, -(len as f64) / 2.0)).norm() < 1e-9);
        assert!(signal.position[first].abs() < 1e-12);
    }
    // Peak velocity at the fastest step: 1 · 2π · 0.25.
    assert!((signal.peak_velocity - TAU * 0.25).abs() < 1e-9);

    let ramped = SteppedSineSpec {
        ramp_periods: 1.0,
        ..design
    };
    let (signal, steps) = ramped.signal(20.0, 2.0).unwrap();
    let ramp1 = 2.0 / 0.3;
    let ramp2 = 2.0 / 0.45;
    assert!((steps[1].start_s - (30.0 + ramp1)).abs() < 1e-12);
    assert!((steps[2].start_s - (45.0 + ramp1 + ramp2)).abs() < 1e-12);
    // Phase is continuous: no sample-to-sample jump larger than the fastest
    // step's, A ω / fs.
    let largest_step = signal
        .position
        .windows(2)
        .fold(0.0f64, |m, w| m.max((w[1] - w[0]).abs()));
    assert!(largest_step <= TAU * 0.25 / 20.0 + 1e-12);
    // The ramp's sweep (0.2 → 0.25 Hz over 4.44 s) adds A·2π·Δf/T to the
    // acceleration, below A(2π·0.25)² + that.
    let bound = (TAU * 0.25).powi(2) + TAU * 0.05 / ramp2;
    assert!(signal.peak_acceleration <= bound);
    assert!(signal.peak_acceleration > 0.9 * (TAU * 0.25).powi(2));
}

#[test]
fn bad_designs_are_named_with_what_is_allowed() {
    let cases: Vec<(Result<(), StimulusError>, &str)> = vec![
        (
            spec(LineGrid::Odd, 60.0, PhaseRule::Schroeder)
                .harmonics(100.0)
                .map(|_| ()),
            "f_max_hz: 60 Hz is not below the Nyquist frequency 50 Hz",
        ),
        (
            spec(LineGrid::Odd, 0.01, PhaseRule::Schroeder)
                .harmonics(100.0)
                .map(|_| ()),
            "lines: no harmonic of 1/period_s = 0.05 Hz",
        ),
        (
            spec(LineGrid::List(vec![3, 3]), 1.0, PhaseRule::Schroeder)
                .harmonics(100.0)
                .map(|_| ()),
            "lines[1]: harmonic 3 is not above the one before it",
        ),
        (
            spec(LineGrid::List(vec![1000]), 1.0, PhaseRule::Schroeder)
                .harmonics(100.0)
                .map(|_| ()),
            "lines[0]: harmonic 1000 is not below the Nyquist frequency",
        ),
        (
            MultisineSpec {
                period_s: 20.005,
                ..spec(LineGrid::Odd, 1.0, PhaseRule::Schroeder)
            }
            .harmonics(100.0)
            .map(|_| ()),
            "period_s: 20.005 s at 100 Hz is 2000.5 samples",
        ),
        (
            SumOfSinesSpec {
                frequencies_hz: vec![1.0, 2.0],
                amplitudes: vec![1.0],
                phases_deg: vec![],
                duration_s: 1.0,
            }
            .samples(100.0)
            .map(|_| ()),
            "amplitudes: 1 values given for 2 frequencies",
        ),
        (
            SteppedSineSpec {
                frequencies_hz: vec![0.1, -0.2],
                periods: 10,
                ramp_periods: 0.0,
            }
            .steps(100.0)
            .map(|_| ()),
            "frequencies_hz[1]: -0.2 is not allowed",
        ),
    ];
    for (result, start) in cases {
        let message = result.unwrap_err().to_string();
        assert!(message.starts_with(start), "{message}");
    }
    assert_eq!(
        "1,x".parse::<LineGrid>().unwrap_err().to_string(),
        "lines: \"1,x\" is neither a grid nor a list of harmonic numbers; allowed: all, odd, odd-odd, random-odd, or comma-separated whole harmonic numbers such as 1,3,7"
    );
    assert_eq!("odd-odd".parse::<LineGrid>().unwrap(), LineGrid::OddOdd);
}
