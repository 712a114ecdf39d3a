//! Time-domain simulation of the independent-channel closed loop (with
//! optional passive ankle impedance), as in the seed paper's computer
//! simulations: the same loop as eq. 3, driven sample by sample.
//!
//! Signals (all angles in rad, torques in N·m):
//! - sensed orientation error e = θ − Wp·SS + n_s (θ = BS; Wp·(θ − SS) + (1 − Wp)·θ),
//! - controller input u = e − y, with y the force-feedback signal,
//!   τf·ẏ = Kf·T − y (low-pass positive feedback of the total ankle torque),
//! - active torque T_a(t) = −(Kp·u + Kd·u̇ + Ki·∫u)(t − τd) (PD, or PID for
//!   `ic-pid`, then the lumped delay), through the activation lag
//!   τA·Ṫ_a = −(…)(t − τd) − T_a for `ic-activation`,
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

//!
//! The module's parts: [`integrator`] (RK4 with the exact delay),
//! [`stability`] (the characteristic equation), [`noise`] (pink noise);
//! [`dip`], a double inverted pendulum tracking a target with the head (the
//! postural-coordination task), on the same RK4 step.

use crate::anthropometrics::Body;
use crate::cancel::{Cancel, Cancelled};
use crate::model::Model;

pub mod dip;
mod integrator;
pub mod noise;
pub mod stability;

pub use noise::pink_noise;
pub use stability::{check_stable, unstable_roots};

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
pub(super) const KINK_TOLERANCE: f64 = 1e-9;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    #[error("{field}: {reason}")]
    Invalid { field: String, reason: String },
    /// A parameter vector whose length is not the model's parameter count.
    #[error("parameters: {given} values for the {expected} parameters of {model}")]
    ParameterCount {
        given: usize,
        expected: usize,
        model: &'static str,
    },
    /// The parameter `id` is not a finite number.
    #[error("{id}: {value} is not a finite number")]
    ParameterNotFinite { id: &'static str, value: f64 },
    /// `sample_rate_hz` is not a positive number (Hz).
    #[error("sample_rate_hz: {sample_rate_hz} is not a positive number of Hz")]
    SampleRate { sample_rate_hz: f64 },
    /// The stimulus sample `index` is not a finite number.
    #[error("stimulus: sample {index} is not a finite number")]
    StimulusNotFinite { index: usize },
    /// A noise level (`noise.torque_rms_nm` in N·m, `noise.sensor_rms_rad`
    /// in rad) that is negative or not finite.
    #[error("{field}: {value} must be a non-negative number")]
    NoiseNegative { field: &'static str, value: f64 },
    /// `cycle_samples` is 0.
    #[error("cycle_samples: 0; a period has at least one sample")]
    NoCycleSamples,
    /// τd below the shortest delay `min_s` the integrator takes (s).
    #[error("tau_d: {tau_d} s; the simulator needs a delay of at least {min_s} s")]
    DelayTooShort { tau_d: f64, min_s: f64 },
    /// τF not positive (s).
    #[error("tau_f: {tau_f} s; the force-feedback time constant must be positive")]
    TimeConstantNotPositive { tau_f: f64 },
    #[error("unstable closed loop: {0}")]
    Unstable(stability::Instability),
    /// The simulation's [`Cancel`] was set (time budget or client gone).
    #[error("simulation: {0}")]
    Cancelled(#[from] Cancelled),
}

impl SimulationError {
    /// The field at fault in the simulator's own terms: a parameter id
    /// (`tau_d`, `Kf`), `stimulus`, `sample_rate_hz`, `noise.*`,
    /// `cycle_samples`; `parameters` for the loop as a whole.
    pub fn field(&self) -> std::borrow::Cow<'_, str> {
        match self {
            SimulationError::Invalid { field, .. } => field.as_str().into(),
            SimulationError::ParameterCount { .. } => "parameters".into(),
            SimulationError::ParameterNotFinite { id, .. } => (*id).into(),
            SimulationError::SampleRate { .. } => "sample_rate_hz".into(),
            SimulationError::StimulusNotFinite { .. } => "stimulus".into(),
            SimulationError::NoiseNegative { field, .. } => (*field).into(),
            SimulationError::NoCycleSamples => "cycle_samples".into(),
            SimulationError::DelayTooShort { .. } => "tau_d".into(),
            SimulationError::TimeConstantNotPositive { .. } => "tau_f".into(),
            SimulationError::Unstable(_) => "parameters".into(),
            SimulationError::Cancelled(_) => "simulation".into(),
        }
    }

    /// The work was stopped by its [`Cancel`], not refused.
    pub fn is_cancelled(&self) -> bool {
        matches!(self, SimulationError::Cancelled(_))
    }
}

pub(super) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> SimulationError {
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
    /// N·m/(rad·s): the PID's integral gain (0 but for `ic-pid`)
    pub ki: f64,
    /// s: the activation time constant (0, no lag, but for `ic-activation`)
    pub tau_a: f64,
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
    /// Reads a parameter vector of an IC-family model by identifier; Ki,
    /// tau_a, Kpas and Bpas default to 0 when the family has none. A family
    /// the simulator cannot run (two stimuli, a torque stimulus) is refused
    /// with the reason.
    pub fn from_model(model: &dyn Model, p: &[f64]) -> Result<Self, SimulationError> {
        if let Some(reason) = model.simulation_unsupported() {
            return Err(invalid("model", reason));
        }
        let specs = model.parameters();
        if p.len() != specs.len() {
            return Err(SimulationError::ParameterCount {
                given: p.len(),
                expected: specs.len(),
                model: model.name(),
            });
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
            ki: get("Ki", Some(0.0))?,
            tau_a: get("tau_a", Some(0.0))?,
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
            ("Ki", params.ki),
            ("Kf", params.kf),
            ("Kpas", params.kpas),
            ("Bpas", params.bpas),
        ] {
            if !v.is_finite() {
                return Err(SimulationError::ParameterNotFinite { id, value: v });
            }
        }
        if !(params.tau_d.is_finite() && params.tau_d >= MIN_DELAY_S) {
            return Err(SimulationError::DelayTooShort {
                tau_d: params.tau_d,
                min_s: MIN_DELAY_S,
            });
        }
        if !(params.tau_a.is_finite() && params.tau_a >= 0.0) {
            return Err(invalid(
                "tau_a",
                format!(
                    "{} s; the activation time constant must be 0 or more",
                    params.tau_a
                ),
            ));
        }
        if !(params.tau_f.is_finite() && params.tau_f > 0.0) {
            return Err(SimulationError::TimeConstantNotPositive {
                tau_f: params.tau_f,
            });
        }
        Ok(params)
    }

    /// [`LoopParameters::from_model`] for a simulation of `body`: every
    /// value must lie within the model's documented bounds for that subject
    /// (`GET /v1/models`), so that the stability check and the integration
    /// work on a loop of human size.
    pub fn for_simulation(
        model: &dyn Model,
        p: &[f64],
        body: &Body,
    ) -> Result<Self, SimulationError> {
        let params = LoopParameters::from_model(model, p)?;
        for (spec, &value) in model.parameters().iter().zip(p) {
            let (lower, upper) = spec.bounds_for(body);
            if !(lower <= value && value <= upper) {
                return Err(invalid(
                    spec.id,
                    format!(
                        "{value} {} is outside the {} model's bounds [{lower}, {upper}] for this subject",
                        spec.unit,
                        model.name()
                    ),
                ));
            }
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

/// Simulates the loop driven by `stimulus`, starting at rest.
pub fn simulate(
    stimulus: &Stimulus,
    params: &LoopParameters,
    body: &Body,
    noise: &NoiseOptions,
    cancel: &Cancel,
) -> Result<Simulation, SimulationError> {
    if stimulus.cycle_samples == Some(0) {
        return Err(SimulationError::NoCycleSamples);
    }
    let body = body
        .validated()
        .map_err(|e| invalid("subject", e.to_string()))?;
    stability::check_stable(params, &body)?;
    let mut run = integrator::integrate(
        stimulus.samples_rad,
        stimulus.sample_rate_hz,
        params,
        &body,
        noise,
        cancel,
    )?;
    run.cycle_samples = stimulus.cycle_samples;
    run.cycles = stimulus.cycle_samples.map(|c| run.response_rad.len() / c);
    Ok(run)
}

#[cfg(test)]
mod tests;
