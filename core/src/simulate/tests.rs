//! Tests of the simulator against the frequency-domain steady state, the
//! characteristic roots and the fit.

use super::integrator::integrate;
use super::*;
use crate::cancel::Cancel;
use crate::fit::vaf::{periodic_response, variance_accounted_for};
use crate::model::ic::Ic;
use crate::model::ic_passive::IcPassive;
use crate::model::REFERENCE_BODY;
use realfft::RealFftPlanner;
use std::f64::consts::PI;

const PASMA: [f64; 6] = [0.8, 944.0, 314.0, 0.097, 17.4, 0.0018];

fn stimulus(signal: &prts::Signal) -> Stimulus<'_> {
    Stimulus {
        samples_rad: &signal.position,
        sample_rate_hz: 100.0,
        cycle_samples: Some(signal.cycle_samples),
    }
}

fn prts80(cycles: usize) -> prts::Signal {
    let spec = prts::PrtsSpec::preset("prts-80").unwrap();
    spec.signal(&prts::SignalOptions::new(
        100.0,
        1.0_f64.to_radians(),
        cycles,
    ))
    .unwrap()
}

/// After the transient, each noise-free cycle is the frequency-domain
/// periodic steady state (H applied to the stimulus's DFT).
fn check_steady_state(model: &dyn Model, p: &[f64]) {
    let body = REFERENCE_BODY;
    let signal = prts80(3);
    let params = LoopParameters::from_model(model, p).unwrap();
    let run = simulate(
        &stimulus(&signal),
        &params,
        &body,
        &NoiseOptions::default(),
        &Cancel::never(),
    )
    .unwrap();
    let cycle = signal.cycle_samples;
    assert_eq!((run.cycle_samples, run.cycles), (Some(2000), Some(3)));
    let expected = periodic_response(&signal.position[..cycle], 100.0, |f| {
        model.frequency_response(f, p, &body)
    })
    .unwrap();
    let last = &run.response_rad[2 * cycle..3 * cycle];
    let vaf = variance_accounted_for(last, &expected).unwrap();
    assert!(vaf > 99.99, "{}: VAF {vaf}", model.name());
    eprintln!("{}: steady-state VAF {vaf}", model.name());
}

#[test]
fn a_simulation_beyond_the_step_limit_is_refused_before_any_work() {
    // 4 Hz sampling with τd = 0.097 s needs ceil(0.25 / 0.001) = 250 steps
    // per sample; 100 000 samples (7 h) are 2.5e7 steps > 2e7.
    let samples = vec![0.0; 100_000];
    let stimulus = Stimulus {
        samples_rad: &samples,
        sample_rate_hz: 4.0,
        cycle_samples: None,
    };
    let params = LoopParameters::from_model(&Ic, &PASMA).unwrap();
    match simulate(
        &stimulus,
        &params,
        &REFERENCE_BODY,
        &NoiseOptions::default(),
        &Cancel::never(),
    ) {
        Err(SimulationError::Invalid { field, reason }) => {
            assert_eq!(field, "stimulus");
            assert!(reason.contains("2.500e7 integration steps"), "{reason}");
        }
        other => panic!(
            "expected the step limit, got {:?}",
            other.map(|r| r.substeps)
        ),
    }
}

#[test]
fn noise_free_run_matches_frequency_domain_steady_state() {
    check_steady_state(&Ic, &PASMA);
    check_steady_state(
        &IcPassive,
        &[0.6, 1200.0, 350.0, 0.13, 30.0, 0.001, 250.0, 15.0],
    );
    // The integral term's slow mode, s ≈ −Ki/(Kp − mgh) = −0.5/s here, has
    // died out after the two cycles (40 s) the check skips.
    check_steady_state(
        &crate::model::ic_pid::IcPid,
        &[0.8, 944.0, 314.0, 0.097, 17.4, 0.0018, 170.0],
    );
    check_steady_state(
        &crate::model::ic_activation::IcActivation,
        &[0.8, 944.0, 314.0, 0.06, 17.4, 0.0018, 0.04],
    );
}

/// The families without a time-domain counterpart are refused by name, with
/// the reason, before any work.
#[test]
fn families_without_a_time_domain_loop_are_refused_with_the_reason() {
    let dual = [0.6, 944.0, 314.0, 0.097, 17.4, 0.0018, 0.2];
    let e = LoopParameters::from_model(&crate::model::ic_dual::IcDual, &dual).unwrap_err();
    assert_eq!(e.field(), "model");
    assert_eq!(
        e.to_string(),
        "model: ic-dual is driven by two stimuli (support surface and visual scene) and the simulator drives the support surface only; simulate the surface response with model ic and the same Wp, Kp, Kd, tau_d, tau_f, Kf"
    );
    let joint = [0.06, 0.2, 4.0, 0.0];
    let e = LoopParameters::from_model(&crate::model::impedance::Impedance, &joint).unwrap_err();
    assert_eq!(e.field(), "model");
    assert!(e
        .to_string()
        .starts_with("model: impedance is driven by a joint torque"));
}

/// After the transient, the DFT ratio of a noise-free run at the excited
/// harmonics is H·sinc²(f/fs): the sampled stimulus is the PRTS exactly
/// (piecewise linear between samples), whose continuous spectrum is the
/// samples' DFT times sinc²(f/fs) (first-order hold), while H's aliases
/// at f ± fs are negligible. What is left is the integrator's error;
/// before the delayed inputs' kinks were honoured it was a phase lead of
/// 2πf·h/6 (2.1e-3 rad at 2 Hz, h = 1 ms).
#[test]
fn steady_state_frf_is_the_model_times_the_hold_response() {
    let body = REFERENCE_BODY;
    let signal = prts80(6);
    let params = LoopParameters::from_model(&Ic, &PASMA).unwrap();
    let run = simulate(
        &stimulus(&signal),
        &params,
        &body,
        &NoiseOptions::default(),
        &Cancel::never(),
    )
    .unwrap();
    let n = signal.cycle_samples;
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let spectrum = |x: &[f64]| {
        let mut input = x.to_vec();
        let mut output = fft.make_output_vec();
        fft.process(&mut input, &mut output).unwrap();
        output
    };
    let (x, y) = (
        spectrum(&signal.position[5 * n..]),
        spectrum(&run.response_rad[5 * n..]),
    );
    let mut worst: f64 = 0.0;
    for k in (1..=41).step_by(2) {
        let f = k as f64 / signal.period_s;
        let u = PI * f / 100.0;
        let hold = (u.sin() / u).powi(2);
        let expected = Ic.frequency_response(f, &PASMA, &body) * hold;
        worst = worst.max((y[k] / x[k] / expected).ln().norm());
    }
    assert!(worst < 3e-4, "largest log error {worst:e}");
}

#[test]
fn unstable_parameters_are_reported() {
    let body = REFERENCE_BODY;
    let stable = LoopParameters::from_model(&Ic, &PASMA).unwrap();
    assert_eq!(unstable_roots(&stable, &body).unwrap(), 0);
    // Kp below mgh (610.7) and no force feedback: C(0) = Kp − mgh < 0, and
    // gravity wins with one real root s > 0.
    let weak = LoopParameters {
        kp: 400.0,
        kf: 0.0,
        ..stable
    };
    assert_eq!(unstable_roots(&weak, &body).unwrap(), 1);
    // A long delay with little damping: an oscillatory pair.
    let slow = LoopParameters {
        tau_d: 0.35,
        kd: 60.0,
        kp: 1500.0,
        ..stable
    };
    assert_eq!(unstable_roots(&slow, &body).unwrap(), 2);
    let signal = prts80(2);
    for params in [weak, slow] {
        let error = simulate(
            &stimulus(&signal),
            &params,
            &body,
            &NoiseOptions::default(),
            &Cancel::never(),
        )
        .unwrap_err();
        assert!(matches!(error, SimulationError::Unstable(_)), "{error}");
        // Independent route: integrating anyway, the body falls.
        let fall = integrate(
            &signal.position,
            100.0,
            &params,
            &body,
            &NoiseOptions::default(),
            &Cancel::never(),
        )
        .unwrap_err();
        assert!(fall.to_string().contains("left ±1 rad"), "{fall}");
    }
    let neutral = LoopParameters { kf: 0.06, ..stable };
    assert!(unstable_roots(&neutral, &body)
        .unwrap_err()
        .to_string()
        .contains("neutral"));
}

#[test]
fn pink_noise_has_a_one_over_f_spectrum_and_is_seeded() {
    let n = 4096;
    let noise = pink_noise(n, 5, 1);
    assert_eq!(noise, pink_noise(n, 5, 1));
    assert_ne!(noise, pink_noise(n, 5, 2));
    let rms = (noise.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    assert!((rms - 1.0).abs() < 1e-12);
    // Power in octave bands is constant for 1/f noise: compare two octaves.
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(n);
    let mut input = noise.clone();
    let mut spectrum = fft.make_output_vec();
    fft.process(&mut input, &mut spectrum).unwrap();
    let band = |lo: usize, hi: usize| spectrum[lo..hi].iter().map(|x| x.norm_sqr()).sum::<f64>();
    let ratio = band(64, 128) / band(512, 1024);
    assert!((ratio - 1.0).abs() < 0.2, "octave power ratio {ratio}");
}

#[test]
fn noisy_run_is_deterministic_and_differs_from_clean() {
    let body = REFERENCE_BODY;
    let signal = prts80(1);
    let params = LoopParameters::from_model(&Ic, &PASMA).unwrap();
    let noise = NoiseOptions {
        torque_rms_nm: 0.5,
        sensor_rms_rad: 1e-4,
        seed: 1,
    };
    let a = simulate(&stimulus(&signal), &params, &body, &noise, &Cancel::never()).unwrap();
    let b = simulate(&stimulus(&signal), &params, &body, &noise, &Cancel::never()).unwrap();
    let bits = |s: &Simulation| {
        s.response_rad
            .iter()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a), bits(&b));
    let clean = simulate(
        &stimulus(&signal),
        &params,
        &body,
        &NoiseOptions::default(),
        &Cancel::never(),
    )
    .unwrap();
    assert_ne!(bits(&a), bits(&clean));
    assert_eq!(a.substeps, 10);
}

/// Simulated noise-free run → ratio of the last cycle's DFTs at the
/// excited harmonics → fit: the simulation's parameters come back.
#[test]
fn simulated_frf_fits_back_to_its_parameters() {
    use crate::fit::{fit, FitOptions, FrfData, FrfSample};
    let body = REFERENCE_BODY;
    let signal = prts80(2);
    let params = LoopParameters::from_model(&Ic, &PASMA).unwrap();
    let run = simulate(
        &stimulus(&signal),
        &params,
        &body,
        &NoiseOptions::default(),
        &Cancel::never(),
    )
    .unwrap();
    let n = signal.cycle_samples;
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(n);
    let mut spectra = [&signal.position[n..2 * n], &run.response_rad[n..2 * n]].map(|x| {
        let mut input = x.to_vec();
        let mut output = fft.make_output_vec();
        fft.process(&mut input, &mut output).unwrap();
        output
    });
    let [stimulus_spectrum, response_spectrum] = &mut spectra;
    let points = signal
        .excited_frequencies_hz
        .iter()
        .filter(|&&f| f <= 2.05 + 1e-9)
        .map(|&f| {
            let k = (f * signal.period_s).round() as usize;
            FrfSample {
                f_hz: f,
                h: response_spectrum[k] / stimulus_spectrum[k],
                coherence: 1.0,
            }
        })
        .collect();
    let report = fit(
        &Ic,
        &body,
        &FrfData { points },
        &FitOptions::default(),
        &Cancel::never(),
    )
    .unwrap();
    // Not exact: sampled series of a continuous loop alias (the PL input's
    // spectrum falls as 1/f², so ~(2 Hz/100 Hz)² ≈ 4e-4 at the band's top),
    // which moves the estimates by 1e-4–2e-3 relative.
    for (estimate, truth) in report.parameters.0.iter().zip(PASMA) {
        let relative = (estimate.value - truth).abs() / truth;
        assert!(
            relative < 1e-2,
            "{}: {} vs {truth}",
            estimate.id,
            estimate.value
        );
    }
}

/// Parameters far outside a human loop are refused by name before any
/// work; a loop next to the neutral-type limit (Kf·Kd/τF = 1 − 1e-9) ends
/// the stability sweep at its step bound instead of sweeping for ever.
#[test]
fn parameters_outside_the_bounds_and_near_neutral_loops_are_bounded() {
    let body = REFERENCE_BODY;
    let mut p = [0.6, 1200.0, 350.0, 0.13, 30.0, 0.001, 250.0, 15.0];
    p[6] = 1e300;
    match LoopParameters::for_simulation(&IcPassive, &p, &body) {
        Err(SimulationError::Invalid { field, reason }) => {
            assert_eq!(field, "Kpas");
            assert!(
                reason.contains("outside the ic-passive model's bounds"),
                "{reason}"
            );
        }
        other => panic!("{other:?}"),
    }
    let (kd, tau_f) = (300.0, 20.0);
    let near = [0.8, 944.0, kd, 0.097, tau_f, tau_f / kd * (1.0 - 1e-9)];
    let e = LoopParameters::for_simulation(&Ic, &near, &body).unwrap_err();
    assert!(
        matches!(&e, SimulationError::Invalid { field, .. } if field == "Kf"),
        "{e}"
    );
    let params = LoopParameters::from_model(&Ic, &near).unwrap();
    let e = unstable_roots(&params, &body).unwrap_err();
    assert!(e.to_string().contains("200000 steps"), "{e}");
    let huge = LoopParameters::from_model(&IcPassive, &p).unwrap();
    assert!(unstable_roots(&huge, &body).is_err());
}

#[test]
fn a_cancelled_simulation_says_so() {
    let signal = prts80(1);
    let params = LoopParameters::from_model(&Ic, &PASMA).unwrap();
    let cancel = Cancel::new();
    cancel.cancel();
    let e = simulate(
        &stimulus(&signal),
        &params,
        &REFERENCE_BODY,
        &NoiseOptions::default(),
        &cancel,
    )
    .unwrap_err();
    assert!(e.is_cancelled(), "{e}");
}

/// The stability check against roots found independently: with Kf = 0, no
/// passive terms and a 1 ms delay the loop is, to first order in τd, the
/// pendulum J s² + Kd s + (Kp − mgh) (times the stable τf s + 1), whose
/// roots the quadratic formula gives; the cases sit far from the boundary.
#[test]
fn unstable_root_count_matches_the_quadratic_of_the_delay_free_loop() {
    let body = REFERENCE_BODY;
    let (j, mgh) = (body.j_kgm2, body.gravity_stiffness());
    let right_half_plane_roots = |kp: f64, kd: f64| -> usize {
        let (a, b, c) = (j, kd, kp - mgh);
        let discriminant = b * b - 4.0 * a * c;
        if discriminant >= 0.0 {
            let root = discriminant.sqrt();
            [(-b + root) / (2.0 * a), (-b - root) / (2.0 * a)]
                .iter()
                .filter(|&&s| s > 0.0)
                .count()
        } else if -b / (2.0 * a) > 0.0 {
            2
        } else {
            0
        }
    };
    for (kp, kd, expected) in [
        (900.0, 200.0, 0),
        (400.0, 200.0, 1),
        (900.0, -60.0, 2),
        (2000.0, 50.0, 0),
        (100.0, -40.0, 1),
    ] {
        assert_eq!(right_half_plane_roots(kp, kd), expected, "{kp} {kd}");
        let params = LoopParameters {
            wp: 0.8,
            kp,
            kd,
            tau_d: 1e-3,
            tau_f: 10.0,
            kf: 0.0,
            ki: 0.0,
            tau_a: 0.0,
            kpas: 0.0,
            bpas: 0.0,
        };
        assert_eq!(
            unstable_roots(&params, &body).unwrap(),
            expected,
            "Kp {kp}, Kd {kd}"
        );
        assert_eq!(check_stable(&params, &body).is_ok(), expected == 0);
    }
}

/// Refused runs come back as variants carrying the values at fault, with
/// the field they name and the message written out here by hand.
#[test]
fn refused_runs_carry_their_values() {
    let signal = prts80(1);
    let params = LoopParameters::from_model(&Ic, &PASMA).unwrap();
    let run = |stimulus: &Stimulus<'_>, params: &LoopParameters, noise: &NoiseOptions| {
        let e = simulate(stimulus, params, &REFERENCE_BODY, noise, &Cancel::never()).unwrap_err();
        (e.field().into_owned(), e.to_string(), e)
    };
    let quiet = NoiseOptions::default();

    let at_zero_hz = Stimulus {
        sample_rate_hz: 0.0,
        ..stimulus(&signal)
    };
    let (field, message, e) = run(&at_zero_hz, &params, &quiet);
    assert_eq!(field, "sample_rate_hz");
    assert_eq!(message, "sample_rate_hz: 0 is not a positive number of Hz");
    assert_eq!(
        e,
        SimulationError::SampleRate {
            sample_rate_hz: 0.0
        }
    );

    let mut samples = signal.position.clone();
    samples[7] = f64::NAN;
    let with_nan = Stimulus {
        samples_rad: &samples,
        ..stimulus(&signal)
    };
    let (field, message, e) = run(&with_nan, &params, &quiet);
    assert_eq!(field, "stimulus");
    assert_eq!(message, "stimulus: sample 7 is not a finite number");
    assert_eq!(e, SimulationError::StimulusNotFinite { index: 7 });

    let negative = NoiseOptions {
        sensor_rms_rad: -0.5,
        ..quiet
    };
    let (field, message, e) = run(&stimulus(&signal), &params, &negative);
    assert_eq!(field, "noise.sensor_rms_rad");
    assert_eq!(
        message,
        "noise.sensor_rms_rad: -0.5 must be a non-negative number"
    );
    assert_eq!(
        e,
        SimulationError::NoiseNegative {
            field: "noise.sensor_rms_rad",
            value: -0.5
        }
    );

    let no_period = Stimulus {
        cycle_samples: Some(0),
        ..stimulus(&signal)
    };
    let (field, message, e) = run(&no_period, &params, &quiet);
    assert_eq!(field, "cycle_samples");
    assert_eq!(
        message,
        "cycle_samples: 0; a period has at least one sample"
    );
    assert_eq!(e, SimulationError::NoCycleSamples);

    // Kp = 400 N·m/rad below mgh = 610.7 with Kf = 0: one real root s > 0
    // (see `unstable_parameters_are_reported`).
    let weak = LoopParameters {
        kp: 400.0,
        kf: 0.0,
        ..params
    };
    let (field, message, e) = run(&stimulus(&signal), &weak, &quiet);
    assert_eq!(field, "parameters");
    assert_eq!(
        message,
        "unstable closed loop: the characteristic equation has 1 root(s) with positive real part"
    );
    assert_eq!(
        e,
        SimulationError::Unstable(stability::Instability::RightHalfPlaneRoots { roots: 1 })
    );
    // Kf·Kd/τF = 0.1 × 300 / 20 = 1.5 ≥ 1: neutral type.
    let neutral = LoopParameters {
        kf: 0.1,
        kd: 300.0,
        tau_f: 20.0,
        ..params
    };
    let e = unstable_roots(&neutral, &REFERENCE_BODY).unwrap_err();
    assert_eq!(
        e.to_string(),
        "unstable closed loop: Kf·Kd/tau_f = 1.500 ≥ 1: the delayed torque feedback dominates at high frequencies (neutral-type instability)"
    );
    assert!(
        matches!(e, SimulationError::Unstable(stability::Instability::NeutralType { ratio })
            if (ratio - 1.5).abs() < 1e-12),
        "{e:?}"
    );
}

/// A parameter vector's length, finiteness, delay and force-feedback time
/// constant are checked by name before any work, and the request layer
/// prefixes parameter ids with `parameters`.
#[test]
fn delays_and_time_constants_are_refused_by_name() {
    use crate::app::simulation::SimulationRequestError;
    use crate::error::InputError;
    let mut p = PASMA;
    p[3] = 0.0005;
    let e = LoopParameters::from_model(&Ic, &p).unwrap_err();
    assert_eq!(e.field(), "tau_d");
    assert_eq!(
        e.to_string(),
        "tau_d: 0.0005 s; the simulator needs a delay of at least 0.001 s"
    );
    assert_eq!(
        e,
        SimulationError::DelayTooShort {
            tau_d: 0.0005,
            min_s: 0.001
        }
    );
    assert_eq!(
        SimulationRequestError::Simulation(e).field(),
        "parameters.tau_d"
    );
    let mut p = PASMA;
    p[4] = -1.0;
    let e = LoopParameters::from_model(&Ic, &p).unwrap_err();
    assert_eq!(
        e.to_string(),
        "tau_f: -1 s; the force-feedback time constant must be positive"
    );
    assert_eq!(e, SimulationError::TimeConstantNotPositive { tau_f: -1.0 });
    assert_eq!(
        SimulationRequestError::Simulation(e).field(),
        "parameters.tau_f"
    );
    let mut p = PASMA;
    p[1] = f64::INFINITY;
    let e = LoopParameters::from_model(&Ic, &p).unwrap_err();
    assert_eq!(e.to_string(), "Kp: inf is not a finite number");
    assert_eq!(
        SimulationRequestError::Simulation(e).field(),
        "parameters.Kp"
    );
    let e = LoopParameters::from_model(&Ic, &PASMA[..5]).unwrap_err();
    assert_eq!(e.field(), "parameters");
    assert_eq!(
        e.to_string(),
        "parameters: 5 values for the 6 parameters of ic"
    );
}

/// The generic root count on polynomials whose roots are known by
/// construction: (s + 1)(s − 2)(s² + 0.2 s + 9)(s − 0.5 ± 3i) has 3 roots
/// with Re s > 0; the delay-free second-order impedance I s² + B s + K has
/// none for B > 0 and two for B < 0.
#[test]
fn root_count_of_any_degree_matches_polynomials_built_from_their_roots() {
    use crate::model::{Characteristic, Model};
    let product = |p: &[f64], q: &[f64]| -> Vec<f64> {
        let mut r = vec![0.0; p.len() + q.len() - 1];
        for (i, a) in p.iter().enumerate() {
            for (j, b) in q.iter().enumerate() {
                r[i + j] += a * b;
            }
        }
        r
    };
    // (s − 0.5)² + 9 = s² − s + 9.25
    let a = product(
        &product(&product(&[1.0, 1.0], &[-2.0, 1.0]), &[9.0, 0.2, 1.0]),
        &[9.25, -1.0, 1.0],
    );
    let c = Characteristic {
        a,
        b: Vec::new(),
        tau_s: 0.0,
    };
    assert_eq!(stability::characteristic_unstable_roots(&c).unwrap(), 3);
    let joint = crate::model::impedance::Impedance;
    let stable = joint.characteristic(&[0.06, 0.2, 4.0, 0.01], &REFERENCE_BODY);
    assert_eq!(
        stability::characteristic_unstable_roots(&stable).unwrap(),
        0
    );
    let negative = joint.characteristic(&[0.06, -0.2, 4.0, 0.01], &REFERENCE_BODY);
    assert_eq!(
        stability::characteristic_unstable_roots(&negative).unwrap(),
        2
    );
}
