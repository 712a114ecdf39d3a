//! A second-order joint impedance for torque-perturbation experiments: the
//! joint angle over the torque applied to it,
//!
//! H(f, p) = e^(−s τd) / (I s² + B s + K), s = 2πif, in rad/(N·m),
//!
//! with I the moment of inertia (kg·m²), B the viscosity (damping,
//! N·m·s/rad), K the stiffness (N·m/rad) and an optional delay τd (s; fix it
//! at 0 for none) for a lag between the applied and the measured torque.
//! This is the linear second-order model of a joint that the arm-stiffness
//! paper among the project's papers builds on (Katayama & Kawato 1993,
//! "Virtual trajectory and stiffness ellipse during multijoint arm movement
//! predicted by neural inverse models", Biol. Cybern. 69:353: the joint's
//! I·θ̈ + viscosity·θ̇ + stiffness·θ = τ, with elbow impedance "measured in
//! vivo with small perturbations … by using a linear second-order model").
//! Its default start is that paper's forearm: I = 0.0588 kg·m² (its
//! Table 1, link 2), viscosity 0.2 N·m·s/rad (the smallest elbow viscosity
//! it assumes) and stiffness 4 N·m/rad (the middle of Bennett's at-rest
//! elbow stiffness of 3–5 N·m/rad that it quotes); damping ratio 0.21. The
//! bounds are this project's choice, wide enough for a finger joint up to a
//! standing body about the ankle (Pasma et al.'s J = 66 kg·m²):
//! I 0.001–100 kg·m², B 0–500 N·m·s/rad, K 0.1–10⁴ N·m/rad, τd 0–0.1 s.
//! The subject's m, h, J are not used.
//!
//! The family has no feedback loop: it is stable when I s² + B s + K has no
//! root with Re s ≥ 0 (I, B, K > 0), and the time-domain simulator, which
//! runs the balance loop driven by a surface angle, does not run it.

use super::{
    Characteristic, FixedQuantity, Model, ModelOutput, ParameterSpec, Scaling, StimulusKind,
};
use crate::anthropometrics::Body;
use num_complex::Complex64;
use std::f64::consts::TAU;

const IMPEDANCE_PARAMETERS: [ParameterSpec; 4] = [
    ParameterSpec {
        id: "I",
        unit: "kg·m²",
        description: "moment of inertia of the perturbed segment about the joint",
        initial: 0.0588,
        lower: 0.001,
        upper: 100.0,
        scaling: Scaling::Absolute,
        source: "start: Katayama & Kawato (1993) Table 1, forearm 0.0588 kg·m²; bounds 0.001–100 kg·m² (project choice)",
    },
    ParameterSpec {
        id: "B",
        unit: "N·m·s/rad",
        description: "joint viscosity (damping)",
        initial: 0.2,
        lower: 0.0,
        upper: 500.0,
        scaling: Scaling::Absolute,
        source: "start: Katayama & Kawato (1993)'s smallest elbow viscosity 0.2 N·m·s/rad; bounds 0–500 N·m·s/rad (project choice)",
    },
    ParameterSpec {
        id: "K",
        unit: "N·m/rad",
        description: "joint stiffness",
        initial: 4.0,
        lower: 0.1,
        upper: 10_000.0,
        scaling: Scaling::Absolute,
        source: "start: Bennett's at-rest elbow stiffness 3–5 N·m/rad as quoted by Katayama & Kawato (1993); bounds 0.1–10⁴ N·m/rad (project choice)",
    },
    ParameterSpec {
        id: "tau_d",
        unit: "s",
        description: "delay between the applied torque and the measured angle (fix at 0 for none)",
        initial: 0.0,
        lower: 0.0,
        upper: 0.1,
        scaling: Scaling::Absolute,
        source: "start 0 s (no delay), bounds 0–0.1 s (project choice)",
    },
];

const TORQUE_OUTPUT: [ModelOutput; 1] = [ModelOutput {
    id: "torque",
    description: "joint angle over the applied joint torque",
    stimulus_kind: StimulusKind::Torque,
    unit: "rad/(N·m)",
}];

/// The second-order joint impedance family.
pub struct Impedance;

impl Impedance {
    /// (s, e^(−s τd), 1/(I s² + B s + K)) at `f_hz`.
    fn terms(f_hz: f64, p: &[f64]) -> (Complex64, Complex64, Complex64) {
        let s = Complex64::new(0.0, TAU * f_hz);
        let delay = (-s * p[3]).exp();
        let admittance = (p[0] * s * s + p[1] * s + p[2]).inv();
        (s, delay, admittance)
    }
}

impl Model for Impedance {
    fn name(&self) -> &'static str {
        "impedance"
    }

    fn description(&self) -> &'static str {
        "second-order joint impedance for torque perturbations: angle over torque = e^(−s tau_d)/(I s² + B s + K)"
    }

    fn citation(&self) -> &'static str {
        "linear second-order joint model as in Katayama & Kawato (1993), Biol. Cybern. 69:353 (elbow inertia, viscosity and stiffness)"
    }

    fn transfer_function(&self) -> &'static str {
        "H = e^(−s tau_d) / (I s² + B s + K), angle over torque in rad/(N·m); I in kg·m², B in N·m·s/rad, K in N·m/rad, tau_d in s"
    }

    fn parameters(&self) -> &'static [ParameterSpec] {
        &IMPEDANCE_PARAMETERS
    }

    fn outputs(&self) -> &'static [ModelOutput] {
        &TORQUE_OUTPUT
    }

    fn fixed(&self) -> &'static [FixedQuantity] {
        &[]
    }

    fn frequency_response(&self, f_hz: f64, p: &[f64], _body: &Body) -> Complex64 {
        let (_, delay, admittance) = Impedance::terms(f_hz, p);
        delay * admittance
    }

    fn frequency_response_gradient(
        &self,
        f_hz: f64,
        p: &[f64],
        _body: &Body,
        gradient: &mut [Complex64],
    ) -> Complex64 {
        let (s, delay, admittance) = Impedance::terms(f_hz, p);
        let h = delay * admittance;
        // ∂H/∂c = −H·(∂D/∂c)/D for D = I s² + B s + K.
        let d_k = -h * admittance;
        gradient[0] = d_k * s * s;
        gradient[1] = d_k * s;
        gradient[2] = d_k;
        gradient[3] = -s * h;
        h
    }

    fn characteristic(&self, p: &[f64], _body: &Body) -> Characteristic {
        Characteristic {
            a: vec![p[2], p[1], p[0]],
            b: Vec::new(),
            tau_s: 0.0,
        }
    }

    fn simulation_unsupported(&self) -> Option<&'static str> {
        Some("impedance is driven by a joint torque and has no balance loop; the simulator runs the independent-channel loop driven by a support-surface angle")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_second_order_formula() {
        let body = crate::model::REFERENCE_BODY;
        let p = [0.06, 0.25, 5.0, 0.01];
        let f = 1.5;
        let w = 2.0 * std::f64::consts::PI * f;
        // I(iw)² + B(iw) + K = (K − I w²) + i B w.
        let d = Complex64::new(5.0 - 0.06 * w * w, 0.25 * w);
        let expected = Complex64::from_polar(1.0, -w * 0.01) / d;
        let h = Impedance.frequency_response(f, &p, &body);
        assert!((h - expected).norm() < 1e-14 * expected.norm());
    }
}
