//! Parametric models of the closed balance loop: each family describes its
//! parameters (identifier, unit, default start, default bounds with their
//! sources) and evaluates the sensitivity function H(f, p) = BS/SS with its
//! analytic gradient ∂H/∂p. A new family is one new file implementing
//! [`Model`] plus one line in [`MODELS`]; the fit, the simulator and the
//! `GET /v1/models` listing all read the families from here.

use crate::anthropometrics::Body;
use num_complex::Complex64;
use serde::Serialize;

pub mod ic;
pub mod ic_activation;
pub mod ic_dual;
pub mod ic_passive;
pub mod ic_pid;
pub mod impedance;

/// How a parameter's default start and bounds depend on the subject.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scaling {
    /// The numbers are used as they are.
    Absolute,
    /// The numbers are multiples of m·g·h (stiffness-like: N·m/rad, N·m·s/rad).
    TimesMgh,
    /// The numbers are divided by m·g·h (compliance-like: rad/(N·m)).
    PerMgh,
}

/// One estimable parameter of a model family.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParameterSpec {
    /// Identifier used in every interface (`Kp`, `tau_d`, …).
    pub id: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
    /// Default starting value, before [`ParameterSpec::scaling`].
    pub initial: f64,
    /// Default lower bound, before scaling.
    pub lower: f64,
    /// Default upper bound, before scaling.
    pub upper: f64,
    pub scaling: Scaling,
    /// Where the default start and bounds come from.
    pub source: &'static str,
}

impl ParameterSpec {
    fn scale(&self, value: f64, body: &Body) -> f64 {
        match self.scaling {
            Scaling::Absolute => value,
            Scaling::TimesMgh => value * body.gravity_stiffness(),
            Scaling::PerMgh => value / body.gravity_stiffness(),
        }
    }

    /// The default start for this subject, in [`ParameterSpec::unit`].
    pub fn initial_for(&self, body: &Body) -> f64 {
        self.scale(self.initial, body)
    }

    /// The default (lower, upper) bounds for this subject.
    pub fn bounds_for(&self, body: &Body) -> (f64, f64) {
        (self.scale(self.lower, body), self.scale(self.upper, body))
    }
}

/// A quantity fixed by the subject, not estimated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FixedQuantity {
    pub id: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
}

/// The subject quantities every inverted-pendulum family shares.
pub const FIXED_QUANTITIES: [FixedQuantity; 3] = [
    FixedQuantity {
        id: "m",
        unit: "kg",
        description: "body mass without the feet",
    },
    FixedQuantity {
        id: "h",
        unit: "m",
        description: "height of the centre of mass above the ankle axis",
    },
    FixedQuantity {
        id: "J",
        unit: "kg·m²",
        description: "moment of inertia of the body about the ankle axis",
    },
];

pub use crate::units::StimulusKind;

/// One measured FRF a family predicts: the response over one stimulus.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModelOutput {
    /// Identifier of the output (`surface`, `visual`, `torque`).
    pub id: &'static str,
    pub description: &'static str,
    pub stimulus_kind: StimulusKind,
    /// Unit of H: `1` (angle over angle) or `rad/(N·m)` (angle over torque).
    pub unit: &'static str,
}

/// The one output of the single-stimulus balance families: body sway over
/// support-surface tilt.
pub const SURFACE_OUTPUT: [ModelOutput; 1] = [ModelOutput {
    id: "surface",
    description: "body sway angle BS over support-surface tilt SS",
    stimulus_kind: StimulusKind::Angle,
    unit: "1",
}];

/// The characteristic quasi-polynomial of a family's closed loop,
/// C(s) = a(s) + e^(−s·tau_s)·b(s): the denominator of H cleared of its
/// fractions. Coefficients in rising powers of s; the loop is asymptotically
/// stable when C has no root with Re s ≥ 0 (checked by
/// [`crate::simulate::stability`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Characteristic {
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    /// The loop's delay, s (0 when it has none).
    pub tau_s: f64,
}

/// A model family of the SS → BS sensitivity function (or of the responses
/// to several stimuli, see [`Model::outputs`]).
pub trait Model: Send + Sync {
    /// Name used to select the family (`ic`, `ic-passive`, …).
    fn name(&self) -> &'static str;
    fn description(&self) -> &'static str;
    /// Where the family's transfer function comes from.
    fn citation(&self) -> &'static str;
    /// The transfer function, written out with its units.
    fn transfer_function(&self) -> &'static str;
    /// The estimable parameters, in the order of every parameter slice.
    fn parameters(&self) -> &'static [ParameterSpec];
    /// H(f, p) (unitless: angle over angle).
    fn frequency_response(&self, f_hz: f64, p: &[f64], body: &Body) -> Complex64;
    /// H(f, p), writing ∂H/∂pᵢ into `gradient` (one entry per parameter).
    fn frequency_response_gradient(
        &self,
        f_hz: f64,
        p: &[f64],
        body: &Body,
        gradient: &mut [Complex64],
    ) -> Complex64;

    /// The closed loop's characteristic quasi-polynomial at `p`: the one
    /// stability rule of the fit (stable optimum) and the simulator.
    fn characteristic(&self, p: &[f64], body: &Body) -> Characteristic;

    /// H at the harmonics k·fs/n, k = 1 … `count`, of a period of `n`
    /// samples at `sample_rate_hz` (for the VAF's periodic response, which
    /// needs every harmonic up to Nyquist). A family may evaluate the grid
    /// more cheaply than point by point; each value must agree with
    /// [`Model::frequency_response`] at k·fs/n to rounding.
    fn harmonic_responses(
        &self,
        sample_rate_hz: f64,
        n: usize,
        count: usize,
        p: &[f64],
        body: &Body,
    ) -> Vec<Complex64> {
        (1..=count)
            .map(|k| self.frequency_response(k as f64 * sample_rate_hz / n as f64, p, body))
            .collect()
    }

    /// Index of a parameter by identifier.
    fn parameter_index(&self, id: &str) -> Option<usize> {
        self.parameters().iter().position(|spec| spec.id == id)
    }

    /// The measured FRFs the family predicts, in order; output 0 is
    /// [`Model::frequency_response`]. One for every family but `ic-dual`.
    fn outputs(&self) -> &'static [ModelOutput] {
        &SURFACE_OUTPUT
    }

    /// H of output `output` (an index into [`Model::outputs`]) with its
    /// gradient.
    fn output_response_gradient(
        &self,
        output: usize,
        f_hz: f64,
        p: &[f64],
        body: &Body,
        gradient: &mut [Complex64],
    ) -> Complex64 {
        debug_assert_eq!(output, 0);
        self.frequency_response_gradient(f_hz, p, body, gradient)
    }

    /// H of output `output`.
    fn output_response(&self, output: usize, f_hz: f64, p: &[f64], body: &Body) -> Complex64 {
        debug_assert_eq!(output, 0);
        self.frequency_response(f_hz, p, body)
    }

    /// The subject quantities H depends on (none for `impedance`).
    fn fixed(&self) -> &'static [FixedQuantity] {
        &FIXED_QUANTITIES
    }

    /// Why the time-domain simulator cannot run this family, when it cannot.
    fn simulation_unsupported(&self) -> Option<&'static str> {
        None
    }

    /// The parameters a joint fit over conditions of one subject estimates
    /// per condition unless told otherwise (the rest are shared): the
    /// proprioceptive weight `Wp` where the family has one, since sensory
    /// reweighting across stimulus amplitudes and sensory conditions moves
    /// the weights while the body and controller stay (Peterka 2002). A
    /// family with other weights overrides this.
    fn per_condition_default(&self) -> Vec<&'static str> {
        self.parameters()
            .iter()
            .filter(|spec| spec.id == "Wp")
            .map(|spec| spec.id)
            .collect()
    }
}

/// Every model family, in listing order.
pub static MODELS: [&dyn Model; 6] = [
    &ic::Ic,
    &ic_passive::IcPassive,
    &ic_pid::IcPid,
    &ic_activation::IcActivation,
    &ic_dual::IcDual,
    &impedance::Impedance,
];

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("model: {name:?} is not a model family; allowed: {allowed}")]
pub struct UnknownModel {
    pub name: String,
    pub allowed: String,
}

impl crate::error::InputError for UnknownModel {
    fn field(&self) -> std::borrow::Cow<'_, str> {
        "model".into()
    }
}

/// The family called `name`.
pub fn model_by_name(name: &str) -> Result<&'static dyn Model, UnknownModel> {
    MODELS
        .iter()
        .copied()
        .find(|m| m.name() == name)
        .ok_or_else(|| UnknownModel {
            name: name.to_owned(),
            allowed: MODELS
                .iter()
                .map(|m| m.name())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// A parameter as listed for one subject: defaults resolved to numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParameterDescription {
    #[serde(flatten)]
    pub spec: ParameterSpec,
    pub initial_for_subject: f64,
    pub lower_for_subject: f64,
    pub upper_for_subject: f64,
}

/// A family as listed by `GET /v1/models`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelDescription {
    pub name: &'static str,
    pub description: &'static str,
    pub citation: &'static str,
    pub transfer_function: &'static str,
    /// The FRFs the family predicts, each with its stimulus and unit.
    pub outputs: &'static [ModelOutput],
    /// Whether `simulate` runs the family (and why not, when it does not).
    pub simulation: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub simulation_note: Option<&'static str>,
    pub fixed: &'static [FixedQuantity],
    pub parameters: Vec<ParameterDescription>,
    /// The subject the `*_for_subject` values are resolved for.
    pub subject: Body,
}

/// Pasma et al. (2017)'s reference subject, used to resolve defaults when no
/// subject is given: m = 75 kg, h = 0.83 m, J = 66 kg·m².
pub const REFERENCE_BODY: Body = Body {
    m_kg: 75.0,
    h_m: 0.83,
    j_kgm2: 66.0,
};

/// Describes a family with its defaults resolved for `body`.
pub fn describe(model: &dyn Model, body: &Body) -> ModelDescription {
    ModelDescription {
        name: model.name(),
        description: model.description(),
        citation: model.citation(),
        transfer_function: model.transfer_function(),
        outputs: model.outputs(),
        simulation: model.simulation_unsupported().is_none(),
        simulation_note: model.simulation_unsupported(),
        fixed: model.fixed(),
        parameters: model
            .parameters()
            .iter()
            .map(|spec| {
                let (lower, upper) = spec.bounds_for(body);
                ParameterDescription {
                    spec: *spec,
                    initial_for_subject: spec.initial_for(body),
                    lower_for_subject: lower,
                    upper_for_subject: upper,
                }
            })
            .collect(),
        subject: *body,
    }
}

/// Every family, described for `body`.
pub fn describe_all(body: &Body) -> Vec<ModelDescription> {
    MODELS.iter().map(|m| describe(*m, body)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central finite differences of H against the analytic gradient, for
    /// every parameter of every family, at frequencies across the band.
    #[test]
    fn analytic_gradient_matches_finite_differences() {
        let body = REFERENCE_BODY;
        for model in MODELS {
            let mut p: Vec<f64> = model
                .parameters()
                .iter()
                .map(|s| s.initial_for(&body))
                .collect();
            if let Some(i) = model.parameter_index("Kpas") {
                p[i] = 200.0;
            }
            if let Some(i) = model.parameter_index("Bpas") {
                p[i] = 30.0;
            }
            // A default of 0 (impedance's delay) would make a step relative
            // to the value meaningless: move it inside its bounds.
            for (value, spec) in p.iter_mut().zip(model.parameters()) {
                if *value == 0.0 {
                    let (lower, upper) = spec.bounds_for(&body);
                    *value = 0.75 * lower + 0.25 * upper;
                }
            }
            let n = p.len();
            for output in 0..model.outputs().len() {
                for &f in &[0.05, 0.35, 1.05, 2.05, 4.0] {
                    let mut gradient = vec![Complex64::new(0.0, 0.0); n];
                    let h = model.output_response_gradient(output, f, &p, &body, &mut gradient);
                    assert_eq!(h, model.output_response(output, f, &p, &body));
                    if output == 0 {
                        assert_eq!(h, model.frequency_response(f, &p, &body));
                    }
                    for i in 0..n {
                        let step = 1e-6 * p[i].abs().max(1e-6);
                        let mut up = p.clone();
                        up[i] += step;
                        let mut down = p.clone();
                        down[i] -= step;
                        let fd = (model.output_response(output, f, &up, &body)
                            - model.output_response(output, f, &down, &body))
                            / (2.0 * step);
                        let error = (fd - gradient[i]).norm();
                        // Relative to the derivative's size, or to H/p when it is tiny.
                        assert!(
                            error <= 1e-6 * (gradient[i].norm() + h.norm() / p[i].abs()),
                            "{} output {output} ∂H/∂{} at {f} Hz: analytic {} vs finite difference {fd}",
                            model.name(),
                            model.parameters()[i].id,
                            gradient[i]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn defaults_contain_pasma_2017_values() {
        let body = REFERENCE_BODY;
        let pasma = [
            ("Wp", 0.8),
            ("Kp", 944.0),
            ("Kd", 314.0),
            ("tau_d", 0.097),
            ("tau_f", 17.4),
            ("Kf", 0.0018),
        ];
        for model in MODELS.iter().filter(|m| m.name() != "impedance") {
            for (id, value) in pasma {
                let spec = &model.parameters()[model.parameter_index(id).unwrap()];
                let (lo, hi) = spec.bounds_for(&body);
                assert!(
                    lo < value && value < hi,
                    "{id} = {value} outside [{lo}, {hi}]"
                );
                assert!(
                    (spec.initial_for(&body) - value).abs() <= 1e-12 * value,
                    "{id} start"
                );
            }
        }
        assert!(model_by_name("ic-passive").is_ok());
        let error = model_by_name("pid").err().unwrap().to_string();
        assert_eq!(
            error,
            "model: \"pid\" is not a model family; allowed: ic, ic-passive, ic-pid, ic-activation, ic-dual, impedance"
        );
    }

    #[test]
    fn listing_serialises_with_units_and_resolved_bounds() {
        let listing = serde_json::to_value(describe_all(&REFERENCE_BODY)).unwrap();
        assert_eq!(listing[0]["name"], "ic");
        assert_eq!(listing[1]["parameters"].as_array().unwrap().len(), 8);
        let kp = &listing[0]["parameters"][1];
        assert_eq!(kp["id"], "Kp");
        assert_eq!(kp["unit"], "N·m/rad");
        assert_eq!(kp["scaling"], "times_mgh");
        // 0.5 × 75 kg × 9.81 m/s² × 0.83 m.
        assert!((kp["lower_for_subject"].as_f64().unwrap() - 305.33625).abs() < 1e-9);
        assert_eq!(listing[0]["fixed"][2]["id"], "J");
    }
}
