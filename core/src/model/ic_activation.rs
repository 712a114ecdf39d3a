//! The IC model with first-order muscle-activation dynamics: eq. 3 of the
//! seed paper (Pasma et al. 2018) with A = 1/(τA s + 1) multiplying the
//! neural controller,
//!
//! H(f, p) = Wp·A·NC·TD·BD / (1 − FF·A·NC·TD + A·NC·TD·BD), s = 2πif,
//! A = 1/(τA s + 1), NC = Kp + Kd·s, BD = 1/(J s² − m g h),
//! TD = e^(−s τd), FF = Kf/(τf s + 1).
//!
//! A is the contraction dynamics of Schovanec's review of muscle models
//! ("Modeling human movement systems: ocular dynamics and skeletal
//! systems", IEEE Control Systems Magazine, 2001, eq. 1):
//! ȧ + (β + (1 − β)u)·a/τact = u/τact with β = τact/τdeact. With equal
//! activation and deactivation time constants (β = 1) it is linear,
//! τact·ȧ + a = u, whose transfer function from neural input u to activation
//! a is A = 1/(τA s + 1) with τA = τact. The seed paper lumps this lag into
//! τd (its Figure 1: "all delays in the loop are lumped, including muscle
//! activation"); this family separates it. τA's default start (0.04 s) and
//! bounds (0.005–0.15 s) are this project's choice around the usual
//! 0.01–0.1 s of activation time constants; the review gives no number.
//! With τA → 0 it is the `ic` family.

use super::ic::{closed_loop, ic_gradient, LoopCoefficients, LoopTerms, IC_PARAMETERS};
use super::{Characteristic, Model, ParameterSpec, Scaling};
use crate::anthropometrics::Body;
use num_complex::Complex64;

const IC_ACTIVATION_PARAMETERS: [ParameterSpec; 7] = [
    IC_PARAMETERS[0],
    IC_PARAMETERS[1],
    IC_PARAMETERS[2],
    IC_PARAMETERS[3],
    IC_PARAMETERS[4],
    IC_PARAMETERS[5],
    ParameterSpec {
        id: "tau_a",
        unit: "s",
        description: "muscle-activation time constant: A = 1/(tau_a s + 1) multiplies the neural controller",
        initial: 0.04,
        lower: 0.005,
        upper: 0.15,
        scaling: Scaling::Absolute,
        source: "form: first-order contraction dynamics, Schovanec (2001) eq. 1 with equal activation and deactivation time constants; start 0.04 s, bounds 0.005–0.15 s (project choice around the usual 0.01–0.1 s)",
    },
];

/// The IC family with a first-order activation lag.
pub struct IcActivation;

/// The loop terms with Q = A·NC·TD, and A.
fn activation_terms(f_hz: f64, p: &[f64], body: &Body) -> (LoopTerms, LoopTerms, Complex64) {
    let plain = LoopTerms::new(f_hz, p[1], p[2], p[3], p[4], p[5], body);
    let a = (p[6] * plain.s + 1.0).inv();
    let mut lagged = plain;
    lagged.q *= a;
    (plain, lagged, a)
}

impl Model for IcActivation {
    fn name(&self) -> &'static str {
        "ic-activation"
    }

    fn description(&self) -> &'static str {
        "independent-channel model with first-order muscle-activation dynamics A = 1/(tau_a s + 1) in series with the neural controller"
    }

    fn citation(&self) -> &'static str {
        "Schovanec (2001), IEEE Control Syst. Mag., eq. 1 (activation dynamics, linear for equal activation and deactivation time constants); otherwise eq. 3 of Pasma et al. (2018)"
    }

    fn transfer_function(&self) -> &'static str {
        "H = Wp·A·NC·TD·BD / (1 − FF·A·NC·TD + A·NC·TD·BD), A = 1/(tau_a s + 1), NC, BD, TD, FF as in eq. 3; unitless (rad/rad)"
    }

    fn parameters(&self) -> &'static [ParameterSpec] {
        &IC_ACTIVATION_PARAMETERS
    }

    fn frequency_response(&self, f_hz: f64, p: &[f64], body: &Body) -> Complex64 {
        let (_, lagged, _) = activation_terms(f_hz, p, body);
        closed_loop(p[0], Complex64::new(0.0, 0.0), &lagged).0
    }

    fn frequency_response_gradient(
        &self,
        f_hz: f64,
        p: &[f64],
        body: &Body,
        gradient: &mut [Complex64],
    ) -> Complex64 {
        let (plain, lagged, a) = activation_terms(f_hz, p, body);
        let (h, d_wp, d_q, d_ff, _) = closed_loop(p[0], Complex64::new(0.0, 0.0), &lagged);
        // Q = A·(NC·TD): the derivatives of NC·TD scale by A.
        ic_gradient(&plain, p[5], (d_wp, d_q * a, d_ff), gradient);
        // ∂A/∂τA = −s·A², so ∂Q/∂τA = −s·A·Q.
        gradient[6] = -d_q * plain.s * a * lagged.q;
        h
    }

    fn characteristic(&self, p: &[f64], body: &Body) -> Characteristic {
        LoopCoefficients {
            tau_a: p[6],
            ..LoopCoefficients::ic(p)
        }
        .characteristic(body)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ic::Ic;

    #[test]
    fn matches_the_activation_formula_and_tends_to_ic() {
        let body = Body {
            m_kg: 75.0,
            h_m: 0.83,
            j_kgm2: 66.0,
        };
        let p = [0.8, 944.0, 314.0, 0.08, 17.4, 0.0018, 0.05];
        let f = 1.25;
        let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
        let bd = 1.0 / (66.0 * s * s - 75.0 * 9.81 * 0.83);
        let a = 1.0 / (0.05 * s + 1.0);
        let nc = p[1] + p[2] * s;
        let td = (-s * p[3]).exp();
        let ff = p[5] / (p[4] * s + 1.0);
        let expected = p[0] * a * nc * td * bd / (1.0 - ff * a * nc * td + a * nc * td * bd);
        let h = IcActivation.frequency_response(f, &p, &body);
        assert!((h - expected).norm() < 1e-14 * expected.norm());
        // τA = 1e-9 s: A differs from 1 by 8e-9, and H from eq. 3 by about as much.
        let tiny = [p[0], p[1], p[2], p[3], p[4], p[5], 1e-9];
        let ic = Ic.frequency_response(f, &tiny[..6], &body);
        let lagged = IcActivation.frequency_response(f, &tiny, &body);
        assert!((lagged - ic).norm() < 1e-7 * ic.norm());
        assert!(lagged != ic);
    }
}
