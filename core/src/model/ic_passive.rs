//! The IC model with intrinsic (passive) ankle stiffness and damping,
//! P = Kpas + Bpas·s, acting on the ankle angle (body relative to feet,
//! BS − SS), with the force feedback sensing the total ankle torque:
//!
//! H = (P·BD + Wp·NC·TD·BD) / (1 − FF·NC·TD + P·BD + NC·TD·BD).
//!
//! With Kpas = Bpas = 0 it is the `ic` family. The passive bounds are a
//! project choice made to include Loram & Lakie (2002)'s intrinsic ankle
//! stiffness of roughly 0.9 × mgh in quiet stance (bounds 0–1.5 × mgh);
//! intrinsic damping is small (bounds 0–0.3 s × mgh).

use super::ic::{closed_loop, ic_gradient, LoopCoefficients, LoopTerms, IC_PARAMETERS};
use super::{Characteristic, Model, ParameterSpec, Scaling};
use crate::anthropometrics::Body;
use num_complex::Complex64;

const IC_PASSIVE_PARAMETERS: [ParameterSpec; 8] = [
    IC_PARAMETERS[0],
    IC_PARAMETERS[1],
    IC_PARAMETERS[2],
    IC_PARAMETERS[3],
    IC_PARAMETERS[4],
    IC_PARAMETERS[5],
    ParameterSpec {
        id: "Kpas",
        unit: "N·m/rad",
        description: "intrinsic (passive) ankle stiffness on the body-to-feet angle",
        initial: 0.2,
        lower: 0.0,
        upper: 1.5,
        scaling: Scaling::TimesMgh,
        source: "bounds include Loram & Lakie (2002)'s ≈0.9 × mgh; start 0.2 × mgh",
    },
    ParameterSpec {
        id: "Bpas",
        unit: "N·m·s/rad",
        description: "intrinsic (passive) ankle damping on the body-to-feet angular velocity",
        initial: 0.02,
        lower: 0.0,
        upper: 0.3,
        scaling: Scaling::TimesMgh,
        source: "small intrinsic damping; start 0.02 s × mgh, bounds 0–0.3 s × mgh",
    },
];

/// The IC family with passive ankle impedance.
pub struct IcPassive;

impl Model for IcPassive {
    fn name(&self) -> &'static str {
        "ic-passive"
    }

    fn description(&self) -> &'static str {
        "independent-channel model plus intrinsic ankle stiffness Kpas and damping Bpas on the body-to-feet angle"
    }

    fn citation(&self) -> &'static str {
        "eq. 3 of Pasma et al. (2018) with a passive ankle impedance in parallel with the active torque (Peterka 2002); intrinsic stiffness after Loram & Lakie (2002)"
    }

    fn transfer_function(&self) -> &'static str {
        "H = (P·BD + Wp·NC·TD·BD) / (1 − FF·NC·TD + P·BD + NC·TD·BD), P = Kpas + Bpas s, otherwise eq. 3; unitless (rad/rad)"
    }

    fn parameters(&self) -> &'static [ParameterSpec] {
        &IC_PASSIVE_PARAMETERS
    }

    fn characteristic(&self, p: &[f64], body: &Body) -> Characteristic {
        LoopCoefficients {
            kpas: p[6],
            bpas: p[7],
            ..LoopCoefficients::ic(p)
        }
        .characteristic(body)
    }

    fn frequency_response(&self, f_hz: f64, p: &[f64], body: &Body) -> Complex64 {
        let t = LoopTerms::new(f_hz, p[1], p[2], p[3], p[4], p[5], body);
        closed_loop(p[0], p[6] + p[7] * t.s, &t).0
    }

    fn frequency_response_gradient(
        &self,
        f_hz: f64,
        p: &[f64],
        body: &Body,
        gradient: &mut [Complex64],
    ) -> Complex64 {
        let t = LoopTerms::new(f_hz, p[1], p[2], p[3], p[4], p[5], body);
        let (h, d_wp, d_q, d_ff, d_p) = closed_loop(p[0], p[6] + p[7] * t.s, &t);
        ic_gradient(&t, p[5], (d_wp, d_q, d_ff), gradient);
        gradient[6] = d_p;
        gradient[7] = d_p * t.s;
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_issue_formula_and_reduces_to_ic() {
        let body = Body {
            m_kg: 75.0,
            h_m: 0.83,
            j_kgm2: 66.0,
        };
        let p = [0.7, 900.0, 300.0, 0.12, 20.0, 0.001, 400.0, 25.0];
        let f = 0.85;
        let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
        let bd = 1.0 / (66.0 * s * s - 75.0 * 9.81 * 0.83);
        let q = (p[1] + p[2] * s) * (-s * p[3]).exp();
        let ff = p[5] / (p[4] * s + 1.0);
        let passive = p[6] + p[7] * s;
        let expected = (passive * bd + p[0] * q * bd) / (1.0 - ff * q + passive * bd + q * bd);
        let h = IcPassive.frequency_response(f, &p, &body);
        assert!((h - expected).norm() < 1e-14 * expected.norm());
        let without = [p[0], p[1], p[2], p[3], p[4], p[5], 0.0, 0.0];
        let ic = super::super::ic::Ic.frequency_response(f, &without[..6], &body);
        assert_eq!(IcPassive.frequency_response(f, &without, &body), ic);
    }
}
