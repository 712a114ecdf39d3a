//! Time-domain simulation of the independent-channel closed loop (with
//! optional passive ankle impedance), as in the seed paper's computer
//! simulations: the same loop as eq. 3, driven sample by sample.
//!
//! Signals (all angles in rad, torques in N·m):
//! - sensed orientation error e = θ − Wp·SS + n_s (θ = BS; Wp·(θ − SS) + (1 − Wp)·θ),
//! - controller input u = e − y, with y the force-feedback signal,
//!   τf·ẏ = Kf·T − y (low-pass positive feedback of the total ankle torque),
//! - active torque T_a(t) = −(Kp·u + Kd·u̇)(t − τd) (PD, then the lumped delay),
//! - passive torque T_p = −(Kpas·(θ − SS) + Bpas·(θ̇ − SṠ)),
//! - T = T_a + T_p + n_T, and the pendulum J·θ̈ = m·g·h·θ + T.
//!
//! Integration: classical Runge–Kutta 4 with a fixed step h that divides the
//! sample interval and is at most 1 ms and at most τd. The stimulus and the
//! noise are taken as piecewise linear between samples (exact for a PRTS
//! position, whose velocity is constant within each sample when the state
//! duration is a whole number of samples). The delay is exact in time: the
//! stimulus part of the delayed controller output is evaluated at t − τd from
//! the piecewise-linear input itself, and only the state part is interpolated
//! (linearly) in a buffer holding it at every step.
//!
//! Instability is reported, never a diverging series: before integrating, the
//! characteristic quasi-polynomial of the loop is checked for roots in the
//! right half-plane (argument principle on the imaginary axis), and during
//! integration any |θ| > 1 rad stops the run.
//!
//! Pink noise: white Gaussian samples from a seeded ChaCha8 generator (one
//! stream per noise source), shaped in the frequency domain by 1/sqrt(f) (a
//! 1/f power spectrum) with the DC bin removed, then scaled to the requested
//! RMS over the whole series.

use crate::anthropometrics::Body;
use crate::model::Model;
use num_complex::Complex64;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use realfft::RealFftPlanner;
use std::f64::consts::PI;

/// Largest integration step, s.
pub const MAX_STEP_S: f64 = 1e-3;
/// Upper limit on RK4 steps in one simulation (the delay history holds one
/// value per step: 20 M steps are 160 MB), so that a request cannot ask for
/// unbounded work or memory.
pub const MAX_INTEGRATION_STEPS: usize = 20_000_000;
/// Smallest time delay the simulator accepts, s.
pub const MIN_DELAY_S: f64 = 1e-3;
/// A body angle beyond this (rad) counts as a fall.
pub const FALL_ANGLE_RAD: f64 = 1.0;
/// Times closer than this many samples count as equal when locating the
/// kinks of the delayed inputs (absorbs rounding in t − τd).
const KINK_TOLERANCE: f64 = 1e-9;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    #[error("{field}: {reason}")]
    Invalid { field: String, reason: String },
    #[error("unstable closed loop: {0}")]
    Unstable(String),
}

fn invalid(field: impl Into<String>, reason: impl Into<String>) -> SimulationError {
    SimulationError::Invalid {
        field: field.into(),
        reason: reason.into(),
    }
}

/// The loop's parameters in SI units (identifiers as in the models).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopParameters {
    pub wp: f64,
    /// N·m/rad
    pub kp: f64,
    /// N·m·s/rad
    pub kd: f64,
    /// s
    pub tau_d: f64,
    /// s
    pub tau_f: f64,
    /// rad/(N·m)
    pub kf: f64,
    /// N·m/rad (0 for `ic`)
    pub kpas: f64,
    /// N·m·s/rad (0 for `ic`)
    pub bpas: f64,
}

impl LoopParameters {
    /// Reads a parameter vector of an IC-family model by identifier; Kpas and
    /// Bpas default to 0 when the family has none.
    pub fn from_model(model: &dyn Model, p: &[f64]) -> Result<Self, SimulationError> {
        let specs = model.parameters();
        if p.len() != specs.len() {
            return Err(invalid(
                "parameters",
                format!(
                    "{} values for the {} parameters of {}",
                    p.len(),
                    specs.len(),
                    model.name()
                ),
            ));
        }
        let get = |id: &str, default: Option<f64>| -> Result<f64, SimulationError> {
            match model.parameter_index(id) {
                Some(i) => Ok(p[i]),
                None => default.ok_or_else(|| {
                    invalid(
                        "model",
                        format!(
                            "{} has no parameter {id}; the simulator needs an IC-family model",
                            model.name()
                        ),
                    )
                }),
            }
        };
        let params = LoopParameters {
            wp: get("Wp", None)?,
            kp: get("Kp", None)?,
            kd: get("Kd", None)?,
            tau_d: get("tau_d", None)?,
            tau_f: get("tau_f", None)?,
            kf: get("Kf", None)?,
            kpas: get("Kpas", Some(0.0))?,
            bpas: get("Bpas", Some(0.0))?,
        };
        for (id, v) in [
            ("Wp", params.wp),
            ("Kp", params.kp),
            ("Kd", params.kd),
            ("Kf", params.kf),
            ("Kpas", params.kpas),
            ("Bpas", params.bpas),
        ] {
            if !v.is_finite() {
                return Err(invalid(id, format!("{v} is not a finite number")));
            }
        }
        if !(params.tau_d.is_finite() && params.tau_d >= MIN_DELAY_S) {
            return Err(invalid(
                "tau_d",
                format!(
                    "{} s; the simulator needs a delay of at least {MIN_DELAY_S} s",
                    params.tau_d
                ),
            ));
        }
        if !(params.tau_f.is_finite() && params.tau_f > 0.0) {
            return Err(invalid(
                "tau_f",
                format!(
                    "{} s; the force-feedback time constant must be positive",
                    params.tau_f
                ),
            ));
        }
        Ok(params)
    }
}

/// Pink-noise sources; an RMS of 0 switches a source off.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoiseOptions {
    /// RMS of the pink noise added to the ankle torque, N·m.
    pub torque_rms_nm: f64,
    /// RMS of the pink noise added to the sensed body angle, rad.
    pub sensor_rms_rad: f64,
    pub seed: u64,
}

/// A simulated run: series sampled like the stimulus.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    pub sample_rate_hz: f64,
    pub time_s: Vec<f64>,
    /// Support-surface angle SS, rad.
    pub stimulus_rad: Vec<f64>,
    /// Body sway angle BS, rad.
    pub response_rad: Vec<f64>,
    /// Samples per stimulus period, as given by the caller.
    pub cycle_samples: Option<usize>,
    /// Complete periods in the run (with `cycle_samples`).
    pub cycles: Option<usize>,
    /// Integration steps per sample.
    pub substeps: usize,
}

/// The driving signal: support-surface angle samples and their period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stimulus<'a> {
    /// SS, rad.
    pub samples_rad: &'a [f64],
    pub sample_rate_hz: f64,
    /// Samples per period, if the stimulus is periodic (e.g. a PRTS).
    pub cycle_samples: Option<usize>,
}

/// `len` samples of unit-RMS pink (1/f) noise from stream `stream` of `seed`.
pub fn pink_noise(len: usize, seed: u64, stream: u64) -> Vec<f64> {
    if len < 2 {
        return vec![0.0; len];
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    let mut white: Vec<f64> = (0..len).map(|_| StandardNormal.sample(&mut rng)).collect();
    let mut planner = RealFftPlanner::<f64>::new();
    let forward = planner.plan_fft_forward(len);
    let inverse = planner.plan_fft_inverse(len);
    let mut spectrum = forward.make_output_vec();
    // Lengths match the plan, so the transforms cannot fail.
    let _ = forward.process(&mut white, &mut spectrum);
    let last = spectrum.len() - 1;
    for (k, x) in spectrum.iter_mut().enumerate() {
        *x = if k == 0 {
            Complex64::new(0.0, 0.0)
        } else {
            *x / (k as f64).sqrt()
        };
        if k == last && len % 2 == 0 {
            x.im = 0.0;
        }
    }
    let mut pink = inverse.make_output_vec();
    let _ = inverse.process(&mut spectrum, &mut pink);
    let rms = (pink.iter().map(|v| v * v).sum::<f64>() / len as f64).sqrt();
    if rms > 0.0 {
        for v in &mut pink {
            *v /= rms;
        }
    }
    pink
}

/// The coefficients of C(s) = Σ aₖsᵏ + e^(−sτd) Σ bₖsᵏ, the loop's
/// characteristic quasi-polynomial: eq. 3's denominator times
/// (J s² − mgh)(τf s + 1).
fn characteristic(params: &LoopParameters, body: &Body) -> ([f64; 4], [f64; 4]) {
    let LoopParameters {
        kp,
        kd,
        tau_f,
        kf,
        kpas,
        bpas,
        ..
    } = *params;
    let (j, mgh) = (body.j_kgm2, body.gravity_stiffness());
    let a = [
        -mgh + kpas,
        -mgh * tau_f + kpas * tau_f + bpas,
        j + bpas * tau_f,
        j * tau_f,
    ];
    let b = [
        kp + kf * kp * mgh,
        kp * tau_f + kd + kf * kd * mgh,
        kd * tau_f - kf * kp * j,
        -kf * kd * j,
    ];
    (a, b)
}

/// The number of roots of the characteristic equation with positive real
/// part (0: asymptotically stable), by the argument principle along the
/// imaginary axis. Errors for marginal and neutral-unstable loops.
pub fn unstable_roots(params: &LoopParameters, body: &Body) -> Result<usize, SimulationError> {
    let (a, b) = characteristic(params, body);
    let tau = params.tau_d;
    let eval = |w: f64| -> Complex64 {
        let s = Complex64::new(0.0, w);
        let delay = (-s * tau).exp();
        let mut power = Complex64::new(1.0, 0.0);
        let mut sum = Complex64::new(0.0, 0.0);
        for k in 0..4 {
            sum += power * (a[k] + b[k] * delay);
            power *= s;
        }
        sum
    };
    let principal = a[3] - b[3].abs();
    if principal.is_nan() || principal <= 0.0 {
        return Err(SimulationError::Unstable(format!(
            "Kf·Kd/tau_f = {:.3} ≥ 1: the delayed torque feedback dominates at high frequencies (neutral-type instability)",
            -b[3] / a[3]
        )));
    }
    let c0 = eval(0.0);
    if c0.re == 0.0 {
        return Err(SimulationError::Unstable(
            "a root at s = 0 (marginally stable)".into(),
        ));
    }
    // Beyond w_max the lower-order terms change C by under 1 % of the s³ terms.
    let mut w_max = 10.0 / tau;
    for k in 0..3 {
        let ratio = 100.0 * (a[k].abs() + b[k].abs()) / principal;
        w_max = w_max.max(ratio.powf(1.0 / (3 - k) as f64));
    }
    let phase0 = c0.arg();
    let mut phase = phase0;
    let (mut w, mut previous) = (0.0, c0);
    let mut step = w_max * 1e-9;
    let max_step = 0.3 / tau;
    while w < w_max {
        let next = (w + step).min(w_max);
        let value = eval(next);
        if value.norm() == 0.0 {
            return Err(SimulationError::Unstable(format!(
                "a root on the imaginary axis at {:.4} Hz (marginally stable)",
                next / (2.0 * PI)
            )));
        }
        let increment = (value * previous.conj()).arg();
        if increment.abs() > 0.3 && step > w_max * 1e-15 {
            step /= 2.0;
            continue;
        }
        phase += increment;
        w = next;
        previous = value;
        if increment.abs() < 0.05 {
            step *= 1.5;
        }
        step = step.min(max_step);
    }
    // The s³ terms' own bounded wiggle, arg(a₃ + b₃e^(−iωτ)), is not a root.
    let wiggle = (a[3] + b[3] * Complex64::new(0.0, -w_max * tau).exp()).arg();
    let roots = ((1.5 * PI - (phase - phase0 - wiggle)) / PI).round();
    Ok(roots.max(0.0) as usize)
}

/// The piecewise-linear interpolant of samples at interval `dt`: 0 before the
/// first sample, the last value after the last. `segment` forces the segment
/// (for the end of a step, which belongs to the step's segment).
struct PiecewiseLinear<'a> {
    samples: &'a [f64],
    dt: f64,
}

impl PiecewiseLinear<'_> {
    fn at(&self, t: f64, segment: Option<usize>) -> (f64, f64) {
        if self.samples.is_empty() || (segment.is_none() && t < 0.0) {
            return (0.0, 0.0);
        }
        let i = segment.unwrap_or((t / self.dt).floor() as usize);
        if i + 1 >= self.samples.len() {
            return (self.samples[self.samples.len() - 1], 0.0);
        }
        let slope = (self.samples[i + 1] - self.samples[i]) / self.dt;
        (self.samples[i] + slope * (t - i as f64 * self.dt), slope)
    }
}

/// Simulates the loop driven by `stimulus`, starting at rest.
pub fn simulate(
    stimulus: &Stimulus,
    params: &LoopParameters,
    body: &Body,
    noise: &NoiseOptions,
) -> Result<Simulation, SimulationError> {
    if stimulus.cycle_samples == Some(0) {
        return Err(invalid(
            "cycle_samples",
            "0; a period has at least one sample",
        ));
    }
    let body = body
        .validated()
        .map_err(|e| invalid("subject", e.to_string()))?;
    let roots = unstable_roots(params, &body)?;
    if roots > 0 {
        return Err(SimulationError::Unstable(format!(
            "the characteristic equation has {roots} root(s) with positive real part"
        )));
    }
    let mut run = integrate(
        stimulus.samples_rad,
        stimulus.sample_rate_hz,
        params,
        &body,
        noise,
    )?;
    run.cycle_samples = stimulus.cycle_samples;
    run.cycles = stimulus.cycle_samples.map(|c| run.response_rad.len() / c);
    Ok(run)
}

/// The integration itself, without the stability check.
fn integrate(
    stimulus_rad: &[f64],
    sample_rate_hz: f64,
    params: &LoopParameters,
    body: &Body,
    noise: &NoiseOptions,
) -> Result<Simulation, SimulationError> {
    if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
        return Err(invalid(
            "sample_rate_hz",
            format!("{sample_rate_hz} is not a positive number of Hz"),
        ));
    }
    if let Some(i) = stimulus_rad.iter().position(|v| !v.is_finite()) {
        return Err(invalid(
            "stimulus",
            format!("sample {i} is not a finite number"),
        ));
    }
    for (field, v) in [
        ("noise.torque_rms_nm", noise.torque_rms_nm),
        ("noise.sensor_rms_rad", noise.sensor_rms_rad),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(invalid(field, format!("{v} must be a non-negative number")));
        }
    }
    let n = stimulus_rad.len();
    let dt = 1.0 / sample_rate_hz;
    let substeps_f = (dt / MAX_STEP_S.min(params.tau_d)).ceil().max(1.0);
    let steps = substeps_f * n as f64;
    if !steps.is_finite() || steps > MAX_INTEGRATION_STEPS as f64 {
        return Err(invalid(
            "stimulus",
            format!(
                "{n} samples at {sample_rate_hz} Hz need {steps:.3e} integration steps of at most {MAX_STEP_S} s (and at most tau_d), more than the {MAX_INTEGRATION_STEPS} allowed (about 5.5 h of simulated time); simulate fewer cycles"
            ),
        ));
    }
    let substeps = substeps_f as usize;
    let h = dt / substeps as f64;
    let scaled = |rms: f64, stream: u64| -> Vec<f64> {
        if rms == 0.0 {
            vec![0.0; n]
        } else {
            pink_noise(n, noise.seed, stream)
                .into_iter()
                .map(|v| v * rms)
                .collect()
        }
    };
    let torque_noise = scaled(noise.torque_rms_nm, 1);
    let sensor_noise = scaled(noise.sensor_rms_rad, 2);
    let stimulus = PiecewiseLinear {
        samples: stimulus_rad,
        dt,
    };
    let torque_noise = PiecewiseLinear {
        samples: &torque_noise,
        dt,
    };
    let sensor_noise = PiecewiseLinear {
        samples: &sensor_noise,
        dt,
    };

    let LoopParameters {
        wp,
        kp,
        kd,
        tau_d,
        tau_f,
        kf,
        kpas,
        bpas,
    } = *params;
    let (j, mgh) = (body.j_kgm2, body.gravity_stiffness());
    // The state part Kp(θ − y) + Kd(θ̇ − ẏ) of the controller output, at every step.
    let mut history: Vec<f64> = Vec::with_capacity(n * substeps + 1);
    let delayed_state = |history: &[f64], t: f64| -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        let position = t / h;
        let i = position.floor() as usize;
        if i + 1 >= history.len() {
            return history.last().copied().unwrap_or(0.0);
        }
        let fraction = position - i as f64;
        history[i] + fraction * (history[i + 1] - history[i])
    };
    // The delayed inputs (stimulus and sensor noise at t − τd) are piecewise
    // linear with kinks at τd + k·dt. Their segment is chosen per RK4 step
    // rather than from t, and a step that straddles a kink is split there:
    // otherwise the jump in the delayed stimulus velocity (Kd·Wp·SṠ) enters
    // through one stage at the wrong side (RK4 weights the end points 1/6),
    // which acts like a delay shorter by up to h/6 and biases the loop's
    // phase by 2πf·h/6 (first order in h; 2e-3 rad at 2 Hz for h = 1 ms).
    // `None`: before the stimulus starts, the delayed inputs are 0.
    let delayed_segment = |t: f64| -> Option<usize> {
        let position = (t - tau_d) / dt;
        (position >= -KINK_TOLERANCE).then(|| (position + KINK_TOLERANCE).floor() as usize)
    };
    // Derivatives of (θ, θ̇, y) and the controller's state part at time t,
    // with the segments of the current and the delayed inputs.
    let rhs = |history: &[f64],
               t: f64,
               x: [f64; 3],
               segment: Option<usize>,
               delayed: Option<usize>|
     -> ([f64; 3], f64) {
        let [theta, omega, y] = x;
        let td = t - tau_d;
        let ((ss_d, ss_rate_d), (ns_d, ns_rate_d)) = match delayed {
            Some(i) => (stimulus.at(td, Some(i)), sensor_noise.at(td, Some(i))),
            None => ((0.0, 0.0), (0.0, 0.0)),
        };
        let input_part = kp * (ns_d - wp * ss_d) + kd * (ns_rate_d - wp * ss_rate_d);
        let active = -(delayed_state(history, td) + input_part);
        let (ss, ss_rate) = stimulus.at(t, segment);
        let passive = -(kpas * (theta - ss) + bpas * (omega - ss_rate));
        let torque = active + passive + torque_noise.at(t, segment).0;
        let y_rate = (kf * torque - y) / tau_f;
        let derivative = [omega, (mgh * theta + torque) / j, y_rate];
        (derivative, kp * (theta - y) + kd * (omega - y_rate))
    };
    // One classical RK4 step from a to b, inside one segment of each input.
    let rk4 = |history: &[f64], a: f64, b: f64, x: [f64; 3], segment: Option<usize>| {
        let step = b - a;
        let delayed = delayed_segment(0.5 * (a + b));
        let f = |t: f64, x: [f64; 3]| rhs(history, t, x, segment, delayed).0;
        let along = |k: [f64; 3], scale: f64| {
            [
                x[0] + scale * k[0],
                x[1] + scale * k[1],
                x[2] + scale * k[2],
            ]
        };
        let k1 = f(a, x);
        let k2 = f(a + 0.5 * step, along(k1, 0.5 * step));
        let k3 = f(a + 0.5 * step, along(k2, 0.5 * step));
        let k4 = f(b, along(k3, step));
        let mut next = x;
        for i in 0..3 {
            next[i] += step / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        next
    };

    let mut x = [0.0; 3];
    let mut response = Vec::with_capacity(n);
    history.push(rhs(&history, 0.0, x, Some(0), delayed_segment(0.0)).1);
    for sample in 0..n {
        response.push(x[0]);
        if sample + 1 == n {
            break;
        }
        for sub in 0..substeps {
            let t = sample as f64 * dt + sub as f64 * h;
            let seg = Some(sample);
            // The first kink of the delayed inputs after t, if inside the step.
            let next_kink = ((t - tau_d) / dt + KINK_TOLERANCE).floor().max(-1.0) + 1.0;
            let kink = tau_d + next_kink * dt;
            x = if kink < t + h - KINK_TOLERANCE * dt {
                let middle = rk4(&history, t, kink, x, seg);
                rk4(&history, kink, t + h, middle, seg)
            } else {
                rk4(&history, t, t + h, x, seg)
            };
            let next_segment = if sub + 1 == substeps {
                Some(sample + 1)
            } else {
                seg
            };
            let state_part = rhs(&history, t + h, x, next_segment, delayed_segment(t + h)).1;
            history.push(state_part);
        }
        if x[0].is_nan() || x[0].abs() > FALL_ANGLE_RAD {
            return Err(SimulationError::Unstable(format!(
                "the body angle left ±{FALL_ANGLE_RAD} rad at t = {:.3} s",
                (sample + 1) as f64 * dt
            )));
        }
    }
    Ok(Simulation {
        sample_rate_hz,
        time_s: (0..n).map(|i| i as f64 * dt).collect(),
        stimulus_rad: stimulus_rad.to_vec(),
        response_rad: response,
        cycle_samples: None,
        cycles: None,
        substeps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::vaf::{periodic_response, variance_accounted_for};
    use crate::model::ic::Ic;
    use crate::model::ic_passive::IcPassive;
    use crate::model::REFERENCE_BODY;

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
        let run = simulate(&stimulus(&signal), &params, &body, &NoiseOptions::default()).unwrap();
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
        let run = simulate(&stimulus(&signal), &params, &body, &NoiseOptions::default()).unwrap();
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
            let error =
                simulate(&stimulus(&signal), &params, &body, &NoiseOptions::default()).unwrap_err();
            assert!(matches!(error, SimulationError::Unstable(_)), "{error}");
            // Independent route: integrating anyway, the body falls.
            let fall = integrate(
                &signal.position,
                100.0,
                &params,
                &body,
                &NoiseOptions::default(),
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
        let band =
            |lo: usize, hi: usize| spectrum[lo..hi].iter().map(|x| x.norm_sqr()).sum::<f64>();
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
        let a = simulate(&stimulus(&signal), &params, &body, &noise).unwrap();
        let b = simulate(&stimulus(&signal), &params, &body, &noise).unwrap();
        let bits = |s: &Simulation| {
            s.response_rad
                .iter()
                .map(|v| v.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&a), bits(&b));
        let clean = simulate(&stimulus(&signal), &params, &body, &NoiseOptions::default()).unwrap();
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
        let run = simulate(&stimulus(&signal), &params, &body, &NoiseOptions::default()).unwrap();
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
            None,
            &FitOptions::default(),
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
}
