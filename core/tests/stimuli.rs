//! Identification for any periodic stimulus and for two stimuli in one
//! trial, against independent routes: a subject whose response is built in
//! the frequency domain from the closed form of eq. 3 (so the FRF must
//! return H itself), a multisine and a PRTS of the same band through the
//! time-domain simulator (their FRFs must agree within the 95 % bands), and
//! a dual-stimulus subject (each FRF must be its weight times G, and the
//! `ic-dual` fit must return the weights).

use num_complex::Complex64;
use prts::{LineGrid, MultisineSpec, PhaseRule, PrtsSpec, SignalOptions};
use realfft::RealFftPlanner;
use std::f64::consts::PI;
use swayid_core::anthropometrics::{Body, Subject};
use swayid_core::app::analysis::fit_recording;
use swayid_core::app::simulation::SimulationRequest;
use swayid_core::cancel::Cancel;
use swayid_core::fit::FitOptions;
use swayid_core::model::{model_by_name, REFERENCE_BODY};
use swayid_core::recording::{LineDesign, Recording, StimulusDesign};
use swayid_core::spectral::{frequency_response, Binning, Frf, FrfOptions};
use swayid_core::InputError;

const FS: f64 = 100.0;
/// Wp, Kp, Kd, tau_d, tau_f, Kf of Pasma et al., and a visual weight.
const P: [f64; 6] = [0.8, 944.0, 314.0, 0.097, 17.4, 0.0018];
const WV: f64 = 0.15;

/// G of eq. 3 (the loop without its weight), written out here:
/// G = NC·TD·BD / (1 − FF·NC·TD + NC·TD·BD), BD = 1/(J s² − m g h),
/// NC = Kp + Kd s, TD = e^(−s τd), FF = Kf/(τf s + 1).
fn g(f_hz: f64, body: &Body) -> Complex64 {
    let s = Complex64::new(0.0, 2.0 * PI * f_hz);
    let bd = 1.0 / (body.j_kgm2 * s * s - body.m_kg * 9.81 * body.h_m);
    let nc = P[1] + P[2] * s;
    let td = (-s * P[3]).exp();
    let ff = P[5] / (P[4] * s + 1.0);
    nc * td * bd / (1.0 - ff * nc * td + nc * td * bd)
}

/// One input of [`steady_state`]: a period of the stimulus and H(f in Hz).
type Input<'a> = (&'a [f64], &'a dyn Fn(f64) -> Complex64);

/// `cycles` periods of the periodic steady state of inputs `(x, H)`:
/// per harmonic k, Y[k] = Σ H(k/period)·X[k] (exact for a periodic input).
fn steady_state(inputs: &[Input], cycles: usize) -> Vec<f64> {
    let n = inputs[0].0.len();
    let mut planner = RealFftPlanner::<f64>::new();
    let (forward, inverse) = (planner.plan_fft_forward(n), planner.plan_fft_inverse(n));
    let mut y = forward.make_output_vec();
    for (x, h) in inputs {
        let mut input = x.to_vec();
        let mut spectrum = forward.make_output_vec();
        forward.process(&mut input, &mut spectrum).unwrap();
        for (k, (acc, xk)) in y.iter_mut().zip(&spectrum).enumerate().skip(1) {
            *acc += h(k as f64 * FS / n as f64) * xk;
        }
    }
    y[0] = Complex64::new(0.0, 0.0);
    if n % 2 == 0 {
        y[n / 2].im = 0.0;
    }
    let mut period = inverse.make_output_vec();
    inverse.process(&mut y, &mut period).unwrap();
    period.iter_mut().for_each(|v| *v /= n as f64);
    period.repeat(cycles)
}

fn multisine(lines: LineGrid) -> MultisineSpec {
    MultisineSpec {
        period_s: 20.0,
        f_min_hz: 0.0,
        f_max_hz: 2.05,
        lines,
        amplitude_exponent: 0.0,
        phases: PhaseRule::Schroeder,
        seed: 0,
    }
}

fn position(spec: &MultisineSpec) -> Vec<f64> {
    let options = prts::MultisineOptions {
        sample_rate_hz: FS,
        amplitude_pp: 1.0,
        cycles: 1,
    };
    spec.signal(&options).unwrap().0.position
}

fn none_binning() -> FrfOptions {
    FrfOptions {
        binning: Binning::None,
        f_max_hz: Some(2.05),
        ..FrfOptions::default()
    }
}

/// Largest |H − want|/|want| over the FRF's points.
fn worst(frf: &Frf, want: impl Fn(f64) -> Complex64) -> f64 {
    frf.frequencies
        .iter()
        .map(|p| (p.h() - want(p.f_hz)).norm() / want(p.f_hz).norm())
        .fold(0.0, f64::max)
}

#[test]
fn noise_free_subject_under_a_multisine_gives_h_on_its_lines() {
    let body = REFERENCE_BODY;
    // Every harmonic to 2.05 Hz, even ones included: a PRTS's odd rule
    // would drop half of them.
    let spec = multisine(LineGrid::All);
    let period = position(&spec);
    let h = |f: f64| P[0] * g(f, &body);
    let response = steady_state(&[(&period, &h)], 4);
    let mut recording = Recording::new(FS, period.repeat(4), response);
    recording.stimulus_design = Some(StimulusDesign::Multisine(spec.clone()));
    let frf = frequency_response(&recording, &none_binning()).unwrap();
    let harmonics: Vec<usize> = frf.frequencies.iter().map(|p| p.harmonics[0]).collect();
    assert_eq!(harmonics, (1..=41).collect::<Vec<_>>());
    assert_eq!(frf.cycle_samples, 2000);
    assert!(worst(&frf, h) < 1e-9, "{}", worst(&frf, h));
    assert!(
        frf.nonexcited_power_pct < 1e-9,
        "{}",
        frf.nonexcited_power_pct
    );
    assert!(frf.stimulus_even_harmonic_power_pct < 1e-9);
    assert!(frf.frequencies.iter().all(|p| p.coherence > 1.0 - 1e-9));

    // The ideal multisine of the design when no stimulus was recorded.
    recording.stimulus = None;
    recording.stimulus_amplitude_pp = Some(1.0);
    let ideal = frequency_response(&recording, &none_binning()).unwrap();
    assert!(worst(&ideal, h) < 1e-9);

    // Explicit lines (odd-odd: 1, 5, 9, …) on an odd-odd multisine: the
    // response power on the empty lines is the nonlinear share; a cubic
    // term puts power on 3, 7, … which the FRF leaves out and reports.
    let spec = multisine(LineGrid::OddOdd);
    let period = position(&spec);
    let linear = steady_state(&[(&period, &h)], 3);
    let distorted: Vec<f64> = linear.iter().map(|y| y + 0.3 * y.powi(3)).collect();
    let mut recording = Recording::new(FS, period.repeat(3), distorted.clone());
    recording.stimulus_design = Some(StimulusDesign::Lines(LineDesign {
        period_s: 20.0,
        harmonics: (1..=41).step_by(4).map(|k| k as u64).collect(),
    }));
    let frf = frequency_response(&recording, &none_binning()).unwrap();
    assert_eq!(frf.frequencies.len(), 11);
    // The share by hand: the response's DFT power on harmonics 1..=41 that
    // are not 4m + 1, out of all of them.
    let n = 2000;
    let mut last = distorted[2 * n..].to_vec();
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut spectrum = fft.make_output_vec();
    fft.process(&mut last, &mut spectrum).unwrap();
    let power: Vec<f64> = spectrum.iter().map(|c| c.norm_sqr()).collect();
    let total: f64 = power[1..=41].iter().sum();
    let off: f64 = (1..=41).filter(|k| k % 4 != 1).map(|k| power[k]).sum();
    let want = 100.0 * off / total;
    assert!(want > 0.01, "{want}");
    assert!(
        (frf.nonexcited_power_pct - want).abs() < 1e-9 * want.max(1.0),
        "{} vs {want}",
        frf.nonexcited_power_pct
    );
}

/// The 95 % band's radius around H at a point (Peterka's r).
fn radius(point: &swayid_core::spectral::FrfPoint) -> f64 {
    point.gain_ci95.unwrap()[1] - point.gain
}

#[test]
fn multisine_and_prts_of_one_band_agree_within_their_bands() {
    // Both 20 s periods at 100 Hz with lines to 2.05 Hz: prts-80 (odd
    // harmonics) and an odd multisine, each through the time-domain
    // simulator with seeded pink torque noise. Two independent estimates
    // of one H each lie within their band radius r with 95 %
    // probability; their difference within sqrt(r₁² + r₂²) about as often
    // (the bands are circles about H whose radius scales with the noise).
    let subject = Subject::Body(REFERENCE_BODY);
    let mut within = 0;
    let mut shared = 0;
    for seed in 1..=3 {
        let run = |design: Option<StimulusDesign>, seed: u64| {
            let mut request = SimulationRequest::new(subject);
            request.stimulus_design = design;
            request.noise_torque_rms_nm = 4.0;
            request.seed = seed;
            let recording = request.run(&Cancel::never()).unwrap().recording;
            frequency_response(&recording, &none_binning()).unwrap()
        };
        let prts = run(None, seed);
        let ms = run(
            Some(StimulusDesign::Multisine(multisine(LineGrid::Odd))),
            seed + 100,
        );
        for a in &ms.frequencies {
            let Some(b) = prts.frequencies.iter().find(|b| b.harmonics == a.harmonics) else {
                continue;
            };
            shared += 1;
            let r = (radius(a).powi(2) + radius(b).powi(2)).sqrt();
            if (a.h() - b.h()).norm() <= r {
                within += 1;
            }
        }
    }
    // prts-80 has power on all 21 odd harmonics to 2.05 Hz (its first
    // empty odd line is at the 4 Hz state rate).
    assert_eq!(shared, 3 * 21);
    assert!(
        within as f64 >= 0.9 * shared as f64,
        "{within} of {shared} within"
    );
}

/// A PRTS on the odd lines (support) and a multisine on the even ones
/// (visual), one 20 s period.
fn dual_stimuli() -> (PrtsSpec, MultisineSpec, Vec<f64>, Vec<f64>) {
    let prts = PrtsSpec::preset("prts-80").unwrap();
    let support = prts
        .signal(&SignalOptions::new(FS, 1.0, 1))
        .unwrap()
        .position;
    let even = multisine(LineGrid::List((2..=40).step_by(2).collect()));
    let visual = position(&even);
    (prts, even, support, visual)
}

#[test]
fn two_stimuli_give_each_its_weight_times_g_and_the_dual_fit_returns_the_weights() {
    let body = REFERENCE_BODY;
    let (prts, even, support, visual) = dual_stimuli();
    let hs = |f: f64| P[0] * g(f, &body);
    let hv = |f: f64| WV * g(f, &body);
    let response = steady_state(&[(&support, &hs), (&visual, &hv)], 4);
    let mut recording = Recording::new(FS, support.repeat(4), response);
    recording.prts = Some(prts);
    recording.stimulus_visual = Some(visual.repeat(4).into());
    recording.stimulus_visual_design = Some(StimulusDesign::Multisine(even));
    recording.subject = Some(Subject::Body(body));
    let frf = frequency_response(&recording, &none_binning()).unwrap();
    let frfs = frf.frfs.as_ref().expect("two FRFs");
    assert!(frfs
        .support
        .frequencies
        .iter()
        .all(|p| p.harmonics[0] % 2 == 1));
    assert_eq!(frfs.visual.frequencies.len(), 20);
    assert!(
        worst(&frfs.support, hs) < 1e-9,
        "{}",
        worst(&frfs.support, hs)
    );
    assert!(
        worst(&frfs.visual, hv) < 1e-9,
        "{}",
        worst(&frfs.visual, hv)
    );
    // Each stimulus' response on the other's lines is not distortion.
    assert!(frfs.support.nonexcited_power_pct < 1e-9);
    assert!(frfs.visual.nonexcited_power_pct < 1e-9);
    assert_eq!(frf.frequencies, frfs.support.frequencies);

    let model = model_by_name("ic-dual").unwrap();
    let fit = fit_recording(
        &recording,
        &none_binning(),
        model,
        None,
        &FitOptions::default(),
        &Cancel::never(),
    )
    .unwrap()
    .fit;
    let value = |id: &str| fit.parameter(id).unwrap().value;
    assert!((value("Wp") - P[0]).abs() < 1e-6, "Wp {}", value("Wp"));
    assert!((value("Wv") - WV).abs() < 1e-6, "Wv {}", value("Wv"));
    assert!((value("Kp") - P[1]).abs() < 1e-6 * P[1]);
    let outputs = fit.outputs.as_ref().unwrap();
    assert_eq!(outputs.len(), 2);
    assert_eq!(outputs[1].id, "visual");
    assert_eq!(outputs[1].frequencies_used, 20);
}

#[test]
fn a_simulated_dual_trial_is_fitted_back_to_its_weights() {
    // The time-domain simulator drives ic-dual by Wp·SS + Wv·VS; the FRFs
    // of its trial are fitted with ic-dual.
    let (_, even, _, _) = dual_stimuli();
    let mut request = SimulationRequest::new(Subject::Body(REFERENCE_BODY));
    request.model = "ic-dual".into();
    for (id, value) in ["Wp", "Kp", "Kd", "tau_d", "tau_f", "Kf"].iter().zip(P) {
        request.parameters.insert((*id).into(), value);
    }
    request.parameters.insert("Wv".into(), WV);
    request.visual_design = Some(StimulusDesign::Multisine(even));
    // A visual scene tilted 4° peak to peak against the platform's 1°: the
    // visual weight is small, so its lines need the larger stimulus.
    request.noise_torque_rms_nm = 1.0;
    request.visual_amplitude_pp = Some(4.0);
    let recording = request.run(&Cancel::never()).unwrap().recording;
    let model = model_by_name("ic-dual").unwrap();
    let fit = fit_recording(
        &recording,
        &FrfOptions::default(),
        model,
        None,
        &FitOptions::default(),
        &Cancel::never(),
    )
    .unwrap()
    .fit;
    let value = |id: &str| fit.parameter(id).unwrap().value;
    assert!((value("Wp") - P[0]).abs() < 0.03, "Wp {}", value("Wp"));
    assert!((value("Wv") - WV).abs() < 0.01, "Wv {}", value("Wv"));
}

#[test]
fn designs_are_refused_by_field() {
    let (prts, even, support, visual) = dual_stimuli();
    let mut recording = Recording::new(FS, support.repeat(2), vec![0.0; 4000]);
    recording.prts = Some(prts.clone());
    recording.stimulus_design = Some(StimulusDesign::Prts(prts.clone()));
    let e = recording.validate().unwrap_err();
    assert_eq!(e.field(), "stimulus_design");
    assert!(e.to_string().contains("together with prts"), "{e}");

    // Overlapping lines are named.
    recording.stimulus_design = None;
    recording.stimulus_visual = Some(visual.repeat(2).into());
    recording.stimulus_visual_design = Some(StimulusDesign::Lines(LineDesign {
        period_s: 20.0,
        harmonics: vec![2, 3, 4, 5],
    }));
    let e = recording.validate().unwrap_err();
    assert_eq!(e.field(), "stimulus_visual_design");
    assert!(
        e.to_string().contains("harmonics 3, 5 are excited by both"),
        "{e}"
    );

    // A period that is not the support's.
    let mut other = even.clone();
    other.period_s = 10.0;
    recording.stimulus_visual_design = Some(StimulusDesign::Multisine(other));
    let e = recording.validate().unwrap_err();
    assert_eq!(e.field(), "cycle_samples");

    // A visual series without its design, and a list without a signal.
    recording.stimulus_visual_design = None;
    assert_eq!(
        recording.validate().unwrap_err().field(),
        "stimulus_visual_design"
    );
    let mut lines_only = Recording::new(FS, Vec::new(), vec![0.0; 4000]);
    lines_only.stimulus = None;
    lines_only.stimulus_amplitude_pp = Some(1.0);
    lines_only.stimulus_design = Some(StimulusDesign::Lines(LineDesign {
        period_s: 20.0,
        harmonics: vec![1, 3],
    }));
    assert_eq!(
        lines_only.validate().unwrap_err().field(),
        "stimulus_design"
    );

    // A design's own fields, under its name.
    let mut bad = multisine(LineGrid::Odd);
    bad.f_max_hz = 60.0;
    let mut recording = Recording::new(FS, support.repeat(2), vec![0.0; 4000]);
    recording.stimulus_design = Some(StimulusDesign::Multisine(bad));
    let e = recording.validate().unwrap_err();
    assert_eq!(e.field(), "stimulus_design.f_max_hz");
    assert!(
        e.to_string().starts_with("stimulus_design.f_max_hz: 60 Hz"),
        "{e}"
    );

    // A recorded stimulus off its design's lines (a PRTS, odd, declared as
    // a multisine on the even lines) is refused.
    recording.stimulus_design = Some(StimulusDesign::Multisine(even));
    recording.response = support.repeat(2).into();
    let e = frequency_response(&recording, &none_binning()).unwrap_err();
    assert_eq!(e.field(), "stimulus");
    assert!(e.to_string().contains("off the lines of its design"), "{e}");
}
