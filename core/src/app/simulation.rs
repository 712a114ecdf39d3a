//! A simulation as callers ask for it — PRTS tilt, subject, model parameters
//! by identifier, noise — turned into a recording in the canonical shape.
//! Shared by `swayid simulate` and `POST /v1/simulations`; the simulation
//! itself is [`crate::simulate::simulate`].

use crate::anthropometrics::{AnthropometricsError, Subject};
use crate::cancel::Cancel;
use crate::error::{nested, InputError};
use crate::limits::{self, LimitError, MAX_SIMULATION_SAMPLES};
use crate::model::Model;
use crate::model::{model_by_name, UnknownModel};
use crate::recording::design::NamedDesign;
use crate::recording::{Recording, RecordingError, StimulusDesign};
use crate::simulate::{simulate, LoopParameters, NoiseOptions, SimulationError, Stimulus};
use crate::units::AngleUnit;
use prts::{PrtsError, PrtsSpec, SignalOptions};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::collections::BTreeMap;

/// What to simulate. As JSON every field but `subject` has a default:
/// `{"preset": "prts-80", "cycles": 6, "sample_rate_hz": 100,
/// "amplitude_pp": 1, "unit": "deg", "subject": {"mass_kg": 75, "height_m": 1.8},
/// "model": "ic", "parameters": {"Kp": 950}, "noise_torque_rms_nm": 0,
/// "noise_sensor_rms": 0, "seed": 1, "skip_cycles": 1}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationRequest {
    /// Named PRTS (`prts-80`, `prts-242`); ignored when `prts` is given.
    #[serde(default = "default_preset")]
    pub preset: String,
    /// A full PRTS spec instead of a preset.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prts: Option<PrtsSpec>,
    /// A stimulus design (`{"kind": "multisine", …}` or `{"kind": "prts",
    /// …}`) instead of `preset` and `prts`; a list of lines has no signal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stimulus_design: Option<StimulusDesign>,
    /// For `ic-dual`: the visual-scene stimulus' design, on lines disjoint
    /// from the support stimulus', same period.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub visual_design: Option<StimulusDesign>,
    /// Peak-to-peak visual-scene tilt, in `unit` (default: `amplitude_pp`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub visual_amplitude_pp: Option<f64>,
    /// Complete stimulus periods.
    #[serde(default = "default_cycles")]
    pub cycles: usize,
    /// Sample rate, in Hz.
    #[serde(default = "default_sample_rate")]
    pub sample_rate_hz: f64,
    /// Peak-to-peak tilt, in `unit`.
    #[serde(default = "default_amplitude")]
    pub amplitude_pp: f64,
    /// Angle unit of `amplitude_pp`, `noise_sensor_rms` and the recording.
    #[serde(default)]
    pub unit: AngleUnit,
    pub subject: Subject,
    /// Model family (`ic`, `ic-passive`, `ic-pid`, `ic-activation`; `ic-dual`
    /// and `impedance` are refused with the reason).
    #[serde(default = "default_model")]
    pub model: String,
    /// Parameters by identifier in their SI units (`Kp` N·m/rad, `tau_d` s, …);
    /// unset ones take the model's default start for the subject.
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
    /// RMS of pink noise on the ankle torque, in N·m.
    #[serde(default)]
    pub noise_torque_rms_nm: f64,
    /// RMS of pink noise on the sensed body angle, in `unit`.
    #[serde(default)]
    pub noise_sensor_rms: f64,
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Leading cycles the analysis skips as transient.
    #[serde(default = "default_skip_cycles")]
    pub skip_cycles: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub condition: Option<String>,
}

fn default_preset() -> String {
    "prts-80".into()
}
fn default_cycles() -> usize {
    6
}
fn default_sample_rate() -> f64 {
    100.0
}
fn default_amplitude() -> f64 {
    1.0
}
fn default_model() -> String {
    "ic".into()
}
fn default_seed() -> u64 {
    1
}
fn default_skip_cycles() -> usize {
    1
}

/// Everything that can be wrong with a simulation request.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationRequestError {
    // Messages of wrapped errors are given once: transparent, not as
    // "message: source" with the same text twice.
    #[error(transparent)]
    Prts(#[from] PrtsError),
    /// Named under `subject` in the request.
    #[error("subject.{0}")]
    Subject(AnthropometricsError),
    #[error(transparent)]
    Model(#[from] UnknownModel),
    #[error("parameters.{id}: not a parameter of {model}; allowed: {allowed}")]
    UnknownParameter {
        id: String,
        model: &'static str,
        allowed: String,
    },
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    #[error("{0}")]
    Limit(#[from] LimitError),
    #[error(transparent)]
    Recording(#[from] RecordingError),
    #[error("visual_design: {0}")]
    Visual(&'static str),
}

impl From<AnthropometricsError> for SimulationRequestError {
    fn from(error: AnthropometricsError) -> Self {
        SimulationRequestError::Subject(error)
    }
}

impl InputError for SimulationRequestError {
    /// The request field at fault (`preset`, `subject.mass_kg`,
    /// `parameters.Kp`, …); empty when the request as a whole is.
    fn field(&self) -> Cow<'_, str> {
        match self {
            SimulationRequestError::Prts(e) => match e {
                // The signal options are members of the request itself; the
                // sequence's own parameters sit under `prts`.
                PrtsError::UnknownPreset { .. }
                | PrtsError::NotPositive { .. }
                | PrtsError::NotWholeSamples { .. }
                | PrtsError::NoCycles
                | PrtsError::TooLong { .. } => InputError::field(e),
                _ => "prts".into(),
            },
            SimulationRequestError::Subject(e) => nested("subject", &e.field()).into(),
            SimulationRequestError::Model(_) => "model".into(),
            SimulationRequestError::UnknownParameter { id, .. } => {
                format!("parameters.{id}").into()
            }
            SimulationRequestError::Simulation(e) => {
                let field = e.field();
                match field.as_ref() {
                    "Wp" | "Kp" | "Kd" | "tau_d" | "tau_f" | "Kf" | "Kpas" | "Bpas" => {
                        format!("parameters.{field}").into()
                    }
                    _ => field,
                }
            }
            SimulationRequestError::Limit(e) => e.field(),
            SimulationRequestError::Recording(e) => e.field(),
            SimulationRequestError::Visual(_) => "visual_design".into(),
        }
    }
}

/// A simulated recording and its sample times (s).
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedRecording {
    pub recording: Recording,
    pub time_s: Vec<f64>,
}

impl SimulationRequest {
    /// A request with every default and this subject.
    pub fn new(subject: Subject) -> Self {
        SimulationRequest {
            preset: default_preset(),
            prts: None,
            stimulus_design: None,
            visual_design: None,
            visual_amplitude_pp: None,
            cycles: default_cycles(),
            sample_rate_hz: default_sample_rate(),
            amplitude_pp: default_amplitude(),
            unit: AngleUnit::default(),
            subject,
            model: default_model(),
            parameters: BTreeMap::new(),
            noise_torque_rms_nm: 0.0,
            noise_sensor_rms: 0.0,
            seed: default_seed(),
            skip_cycles: default_skip_cycles(),
            label: None,
            condition: None,
        }
    }

    /// The request's own sizes within [`crate::limits`]: texts, the sample
    /// rate, the tilt amplitude and sensor noise (angles in `unit`).
    fn check_bounds(&self) -> Result<(), SimulationRequestError> {
        if let Some(label) = &self.label {
            limits::check_label("label", label)?;
        }
        if let Some(condition) = &self.condition {
            limits::check_label("condition", condition)?;
        }
        limits::check_sample_rate("sample_rate_hz", self.sample_rate_hz)?;
        limits::check_angle("amplitude_pp", self.amplitude_pp, self.unit)?;
        limits::check_angle("noise_sensor_rms", self.noise_sensor_rms, self.unit)?;
        limits::check_torque_noise("noise_torque_rms_nm", self.noise_torque_rms_nm)?;
        Ok(())
    }

    /// Simulates the loop and returns the recording (series in `unit`, the
    /// PRTS spec, cycle length and subject filled in).
    pub fn run(&self, cancel: &Cancel) -> Result<SimulatedRecording, SimulationRequestError> {
        self.check_bounds()?;
        let body = self.subject.body()?;
        let model = model_by_name(&self.model)?;
        let mut p: Vec<f64> = model
            .parameters()
            .iter()
            .map(|s| s.initial_for(&body))
            .collect();
        for (id, value) in &self.parameters {
            let index = model.parameter_index(id).ok_or_else(|| {
                let allowed: Vec<&str> = model.parameters().iter().map(|s| s.id).collect();
                SimulationRequestError::UnknownParameter {
                    id: id.clone(),
                    model: model.name(),
                    allowed: allowed.join(", "),
                }
            })?;
            p[index] = *value;
        }
        let visual_wv = match (model.parameter_index("Wv"), &self.visual_design) {
            (Some(index), Some(_)) => Some(p[index]),
            (Some(_), None) => {
                return Err(SimulationRequestError::Visual(
                    "missing; model ic-dual is driven by two stimuli, so give the visual-scene stimulus' design",
                ))
            }
            (None, Some(_)) => {
                return Err(SimulationRequestError::Visual(
                    "a visual-scene stimulus needs model ic-dual",
                ))
            }
            (None, None) => None,
        };
        let params = match visual_wv {
            None => LoopParameters::for_simulation(model, &p, &body)?,
            Some(_) => dual_loop(model, &p, &body)?,
        };
        let support = self.support_design()?;
        let support_named = NamedDesign {
            field: "stimulus_design",
            design: support.as_ref(),
        };
        // The length is known from the request: refused before the stimulus
        // or anything else is generated.
        let cycle_samples = match &support {
            StimulusDesign::Prts(spec) => spec.cycle_samples(self.sample_rate_hz)?,
            _ => support_named.cycle_samples(self.sample_rate_hz)?,
        };
        limits::check_samples(
            "cycles",
            self.cycles,
            cycle_samples,
            0,
            MAX_SIMULATION_SAMPLES,
        )?;
        let support_position = match &support {
            StimulusDesign::Prts(spec) => {
                spec.signal(&SignalOptions::new(
                    self.sample_rate_hz,
                    self.amplitude_pp,
                    self.cycles,
                ))?
                .position
            }
            _ => {
                if self.cycles == 0 {
                    return Err(PrtsError::NoCycles.into());
                }
                let period = support_named.period(self.sample_rate_hz, self.amplitude_pp)?;
                repeat(&period, self.cycles)
            }
        };
        let support_rad = self.unit.to_radians(&support_position);
        let visual_rad = match &self.visual_design {
            Some(design) => {
                let named = NamedDesign {
                    field: "visual_design",
                    design: design.as_ref(),
                };
                let amplitude = self.visual_amplitude_pp.unwrap_or(self.amplitude_pp);
                limits::check_angle("visual_amplitude_pp", amplitude, self.unit)?;
                if named.cycle_samples(self.sample_rate_hz)? != cycle_samples {
                    return Err(SimulationRequestError::Visual(
                        "its period differs from the support stimulus'; both must share one period",
                    ));
                }
                let period = named.period(self.sample_rate_hz, amplitude)?;
                Some(self.unit.to_radians(&repeat(&period, self.cycles)))
            }
            None => None,
        };
        // The sensed error of the dual loop is θ − (Wp·SS + Wv·VS): the
        // loop with unit weight driven by the weighted sum (`dual_loop`).
        let driving: Vec<f64> = match (&visual_rad, visual_wv) {
            (Some(visual), Some(wv)) => {
                let wp = p[0];
                support_rad
                    .iter()
                    .zip(visual)
                    .map(|(s, v)| wp * s + wv * v)
                    .collect()
            }
            _ => support_rad.clone(),
        };
        let noise = NoiseOptions {
            torque_rms_nm: self.noise_torque_rms_nm,
            sensor_rms_rad: self.noise_sensor_rms * self.unit.to_radians_factor(),
            seed: self.seed,
        };
        let stimulus = Stimulus {
            samples_rad: &driving,
            sample_rate_hz: self.sample_rate_hz,
            cycle_samples: Some(cycle_samples),
        };
        let run = simulate(&stimulus, &params, &body, &noise, cancel)?;
        let mut recording = Recording::new(
            run.sample_rate_hz,
            self.unit.from_radians(&support_rad),
            self.unit.from_radians(&run.response_rad),
        );
        recording.unit = self.unit;
        recording.cycle_samples = Some(cycle_samples);
        recording.skip_cycles = self.skip_cycles;
        match support {
            // A PRTS stays in `prts`, as it always was.
            StimulusDesign::Prts(spec) => recording.prts = Some(spec),
            design => recording.stimulus_design = Some(design),
        }
        recording.stimulus_visual = visual_rad.map(|v| self.unit.from_radians(&v).into());
        recording.stimulus_visual_design = self.visual_design.clone();
        recording.subject = Some(self.subject);
        recording.label = self.label.clone();
        recording.condition = self.condition.clone();
        recording.truth = Some(crate::recording::Truth {
            model: model.name().to_string(),
            parameters: model
                .parameters()
                .iter()
                .zip(&p)
                .map(|(spec, &value)| (spec.id.to_string(), value))
                .collect(),
            subject: self.subject,
            noise_torque_rms_nm: self.noise_torque_rms_nm,
            noise_sensor_rms: self.noise_sensor_rms,
            seed: self.seed,
        });
        Ok(SimulatedRecording {
            recording,
            time_s: run.time_s,
        })
    }
}

impl SimulationRequest {
    /// The support stimulus: `stimulus_design`, or the PRTS of `prts` or
    /// `preset`.
    fn support_design(&self) -> Result<StimulusDesign, SimulationRequestError> {
        if let Some(design) = &self.stimulus_design {
            return Ok(design.clone());
        }
        Ok(StimulusDesign::Prts(match &self.prts {
            Some(spec) => spec.clone(),
            None => PrtsSpec::preset(&self.preset)?,
        }))
    }
}

/// `cycles` copies of one period.
fn repeat(period: &[f64], cycles: usize) -> Vec<f64> {
    let mut series = Vec::with_capacity(period.len() * cycles);
    for _ in 0..cycles {
        series.extend_from_slice(period);
    }
    series
}

/// The loop of `ic-dual` (whose first six parameters are `ic`'s) as the
/// simulator runs it: every value within the family's bounds, and unit
/// weight, the weights going into the driving input instead. The loop
/// itself does not depend on the weights (their sum is 1, seed paper eq. 3).
fn dual_loop(
    model: &dyn Model,
    p: &[f64],
    body: &crate::anthropometrics::Body,
) -> Result<LoopParameters, SimulationRequestError> {
    for (spec, &value) in model.parameters().iter().zip(p) {
        let (lower, upper) = spec.bounds_for(body);
        if !(lower <= value && value <= upper) {
            return Err(crate::simulate::SimulationError::Invalid {
                field: spec.id.to_string(),
                reason: format!(
                    "{value} {} is outside the {} model's bounds [{lower}, {upper}] for this subject",
                    spec.unit,
                    model.name()
                ),
            }
            .into());
        }
    }
    let ic = model_by_name("ic")?;
    let mut params = LoopParameters::from_model(ic, &p[..ic.parameters().len()])?;
    params.wp = 1.0;
    Ok(params)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anthropometrics::BodySize;
    use crate::error::ErrorKind;

    fn request() -> SimulationRequest {
        let mut request = SimulationRequest::new(Subject::Size(BodySize {
            mass_kg: 75.0,
            height_m: 1.8,
        }));
        request.cycles = 2;
        request
    }

    fn refused(edit: impl FnOnce(&mut SimulationRequest)) -> SimulationRequestError {
        let mut request = request();
        edit(&mut request);
        request.run(&Cancel::never()).unwrap_err()
    }

    #[test]
    fn simulation_errors_name_the_request_field_once() {
        let e = refused(|r| r.preset = "prts80".into());
        assert_eq!((e.field(), e.kind()), ("preset".into(), ErrorKind::Invalid));
        assert_eq!(
            e.to_string(),
            r#"preset: unknown preset "prts80"; allowed: prts-80, prts-242"#
        );
        assert!(std::error::Error::source(&e).is_none());
        assert_eq!(
            refused(|r| r.sample_rate_hz = 0.0).field(),
            "sample_rate_hz"
        );
        assert_eq!(refused(|r| r.cycles = 0).field(), "cycles");
        // prts-80 at 1 kHz is 20 000 samples a cycle: 51 cycles are over 10⁶.
        let e = refused(|r| {
            r.sample_rate_hz = 1000.0;
            r.cycles = 51;
        });
        assert_eq!(e.field(), "cycles");
        assert_eq!(
            e.to_string(),
            "cycles: 1020000 samples (51 cycles of 20000 samples) is too long; allowed: at most 1000000 samples"
        );
        assert_eq!(refused(|r| r.amplitude_pp = 2e6).field(), "amplitude_pp");
        assert_eq!(
            refused(|r| r.label = Some("l".repeat(257))).field(),
            "label"
        );
        assert_eq!(refused(|r| r.model = "pid".into()).field(), "model");
        let e = refused(|r| {
            r.parameters.insert("Kq".into(), 1.0);
        });
        assert_eq!(e.field(), "parameters.Kq");
        let e = refused(|r| {
            r.subject = Subject::Size(BodySize {
                mass_kg: 0.0,
                height_m: 1.8,
            })
        });
        assert_eq!(e.field(), "subject.mass_kg");
        assert!(
            e.to_string()
                .starts_with("subject.mass_kg: 0 kg is outside the human range 10 to 300 kg"),
            "{e}"
        );
        // Kp below m·g·h (≈ 700 N·m/rad here) but inside its bounds
        // (from 0.5·m·g·h): the body falls over.
        let e = refused(|r| {
            r.parameters.insert("Kp".into(), 400.0);
        });
        assert_eq!(e.field(), "parameters");
        assert_eq!(
            e.to_string().matches("unstable closed loop").count(),
            1,
            "{e}"
        );
    }
}
