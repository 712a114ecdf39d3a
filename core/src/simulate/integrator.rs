//! The RK4 integration of the loop, sample by sample, with the exact
//! lumped delay (see the module doc of [`super`] for the scheme): no
//! stability check here, only the fall check during the run.

use super::noise::pink_noise;
use super::stability::Instability;
use super::{
    invalid, LoopParameters, NoiseOptions, Simulation, SimulationError, FALL_ANGLE_RAD,
    KINK_TOLERANCE, MAX_INTEGRATION_STEPS, MAX_STEP_S,
};
use crate::anthropometrics::Body;
use crate::cancel::Cancel;

/// Samples between two checks of the cancel flag (at 1 kHz, every second of
/// simulated time: a few ms of work).
const CANCEL_CHECK_SAMPLES: usize = 1000;

/// The integrated state: body angle θ, its rate θ̇, the force-feedback
/// signal y, the controller's integral z and the muscle activation a.
const STATES: usize = 5;

/// The piecewise-linear interpolant of samples at interval `dt`: 0 before the
/// first sample, the last value after the last. `segment` forces the segment
/// (for the end of a step, which belongs to the step's segment).
pub(super) struct PiecewiseLinear<'a> {
    pub(super) samples: &'a [f64],
    pub(super) dt: f64,
}

/// RK4 steps per sample for `n` samples at `sample_rate_hz` with steps of at
/// most `max_step_s`, refused before any work when the run would take more
/// than [`MAX_INTEGRATION_STEPS`]; `bound` and `advice` complete the message
/// (what else bounds the step, what to do).
pub(super) fn substeps(
    n: usize,
    sample_rate_hz: f64,
    max_step_s: f64,
    bound: &str,
    advice: &str,
) -> Result<usize, SimulationError> {
    let substeps = (1.0 / sample_rate_hz / max_step_s).ceil().max(1.0);
    let steps = substeps * n as f64;
    if !steps.is_finite() || steps > MAX_INTEGRATION_STEPS as f64 {
        return Err(invalid(
            "stimulus",
            format!(
                "{n} samples at {sample_rate_hz} Hz need {steps:.3e} integration steps of at most {MAX_STEP_S} s{bound}, more than the {MAX_INTEGRATION_STEPS} allowed{advice}"
            ),
        ));
    }
    Ok(substeps as usize)
}

/// One classical Runge–Kutta 4 step of ẋ = f(t, x) from `a` to `b`; `f`
/// must be smooth on [a, b] (callers split steps at the inputs' kinks).
pub(super) fn rk4_step<const N: usize>(
    f: impl Fn(f64, [f64; N]) -> [f64; N],
    a: f64,
    b: f64,
    x: [f64; N],
) -> [f64; N] {
    let step = b - a;
    let along =
        |k: [f64; N], scale: f64| -> [f64; N] { std::array::from_fn(|i| x[i] + scale * k[i]) };
    let k1 = f(a, x);
    let k2 = f(a + 0.5 * step, along(k1, 0.5 * step));
    let k3 = f(a + 0.5 * step, along(k2, 0.5 * step));
    let k4 = f(b, along(k3, step));
    let mut next = x;
    for i in 0..N {
        next[i] += step / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    next
}

impl PiecewiseLinear<'_> {
    pub(super) fn at(&self, t: f64, segment: Option<usize>) -> (f64, f64) {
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

/// The integration itself, without the stability check.
pub(super) fn integrate(
    stimulus_rad: &[f64],
    sample_rate_hz: f64,
    params: &LoopParameters,
    body: &Body,
    noise: &NoiseOptions,
    cancel: &Cancel,
) -> Result<Simulation, SimulationError> {
    if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
        return Err(SimulationError::SampleRate { sample_rate_hz });
    }
    if let Some(i) = stimulus_rad.iter().position(|v| !v.is_finite()) {
        return Err(SimulationError::StimulusNotFinite { index: i });
    }
    for (field, v) in [
        ("noise.torque_rms_nm", noise.torque_rms_nm),
        ("noise.sensor_rms_rad", noise.sensor_rms_rad),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(SimulationError::NoiseNegative { field, value: v });
        }
    }
    let n = stimulus_rad.len();
    let dt = 1.0 / sample_rate_hz;
    let substeps = substeps(
        n,
        sample_rate_hz,
        MAX_STEP_S.min(params.tau_d),
        " (and at most tau_d)",
        " (about 5.5 h of simulated time); simulate fewer cycles",
    )?;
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
        ki,
        tau_a,
        tau_d,
        tau_f,
        kf,
        kpas,
        bpas,
    } = *params;
    let (j, mgh) = (body.j_kgm2, body.gravity_stiffness());
    // The state part Kp(θ − y) + Kd(θ̇ − ẏ) + Ki·z of the controller output,
    // at every step (z = ∫u dt holds the integrated inputs too: it is smooth,
    // so its linear interpolation in the buffer is second-order accurate).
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
    // Derivatives of the state (θ, θ̇, y, z, a) and the controller's state
    // part at time t, with the segments of the current and the delayed
    // inputs: z = ∫u dt (the PID's integral, Peterka 2002) and a the
    // activation, τA·ȧ = c(t − τd) − a (Schovanec 2001 eq. 1, linear); with
    // τA = 0 the delayed controller output c acts directly.
    let rhs = |history: &[f64],
               t: f64,
               x: [f64; STATES],
               segment: Option<usize>,
               delayed: Option<usize>|
     -> ([f64; STATES], f64) {
        let [theta, omega, y, z, activation] = x;
        let td = t - tau_d;
        let ((ss_d, ss_rate_d), (ns_d, ns_rate_d)) = match delayed {
            Some(i) => (stimulus.at(td, Some(i)), sensor_noise.at(td, Some(i))),
            None => ((0.0, 0.0), (0.0, 0.0)),
        };
        let input_part = kp * (ns_d - wp * ss_d) + kd * (ns_rate_d - wp * ss_rate_d);
        let command = delayed_state(history, td) + input_part;
        let (active, activation_rate) = if tau_a > 0.0 {
            (-activation, (command - activation) / tau_a)
        } else {
            (-command, 0.0)
        };
        let (ss, ss_rate) = stimulus.at(t, segment);
        let passive = -(kpas * (theta - ss) + bpas * (omega - ss_rate));
        let torque = active + passive + torque_noise.at(t, segment).0;
        let y_rate = (kf * torque - y) / tau_f;
        let error = theta - y + sensor_noise.at(t, segment).0 - wp * ss;
        let derivative = [
            omega,
            (mgh * theta + torque) / j,
            y_rate,
            error,
            activation_rate,
        ];
        (
            derivative,
            kp * (theta - y) + kd * (omega - y_rate) + ki * z,
        )
    };
    // One classical RK4 step from a to b, inside one segment of each input.
    let rk4 = |history: &[f64], a: f64, b: f64, x: [f64; STATES], segment: Option<usize>| {
        let delayed = delayed_segment(0.5 * (a + b));
        rk4_step(|t, x| rhs(history, t, x, segment, delayed).0, a, b, x)
    };

    let mut x = [0.0; STATES];
    let mut response = Vec::with_capacity(n);
    history.push(rhs(&history, 0.0, x, Some(0), delayed_segment(0.0)).1);
    for sample in 0..n {
        if sample % CANCEL_CHECK_SAMPLES == 0 {
            cancel.check()?;
        }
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
            return Err(SimulationError::Unstable(Instability::Fell {
                limit_rad: FALL_ANGLE_RAD,
                time_s: (sample + 1) as f64 * dt,
            }));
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
