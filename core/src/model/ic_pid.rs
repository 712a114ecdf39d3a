//! The IC model with Peterka (2002)'s PID neural controller: eq. 3 of the
//! seed paper (Pasma et al. 2018) with an integral term added to NC,
//!
//! H(f, p) = Wp·NC·TD·BD / (1 − FF·NC·TD + NC·TD·BD), s = 2πif,
//! NC = Kp + Kd·s + Ki/s, BD = 1/(J s² − m g h), TD = e^(−s τd),
//! FF = Kf/(τf s + 1),
//!
//! with Ki in N·m/(rad·s). The seed paper itself uses the PD form (its
//! Figure 1); Peterka (2002, J. Neurophysiol. 88:1097, "Sensorimotor
//! integration in human postural control") models the neural controller as
//! a PID, whose integral term this family restores. Peterka's published
//! Ki values are not among ../shared/papers, so Ki's default start and
//! bounds are this project's choice: a start of 0.05 × mgh per second (an
//! integral time constant Kp/Ki of about 30 s, slow beside the loop's
//! dynamics) within 0–1 × mgh per second. With Ki = 0 it is the `ic` family.

use super::ic::{closed_loop, ic_gradient, LoopCoefficients, LoopTerms, IC_PARAMETERS};
use super::{Characteristic, Model, ParameterSpec, Scaling};
use crate::anthropometrics::Body;
use num_complex::Complex64;

const IC_PID_PARAMETERS: [ParameterSpec; 7] = [
    IC_PARAMETERS[0],
    IC_PARAMETERS[1],
    IC_PARAMETERS[2],
    IC_PARAMETERS[3],
    IC_PARAMETERS[4],
    IC_PARAMETERS[5],
    ParameterSpec {
        id: "Ki",
        unit: "N·m/(rad·s)",
        description: "integral gain of the PID neural controller (Peterka 2002)",
        initial: 0.05,
        lower: 0.0,
        upper: 1.0,
        scaling: Scaling::TimesMgh,
        source: "form: Peterka (2002)'s PID controller; start 0.05 × mgh /s, bounds 0–1 × mgh /s (project choice: Peterka's values are not in the project's papers)",
    },
];

/// The IC family with a PID neural controller.
pub struct IcPid;

/// The loop terms with Q = (Kp + Kd s + Ki/s)·TD.
fn pid_terms(f_hz: f64, p: &[f64], body: &Body) -> LoopTerms {
    let mut t = LoopTerms::new(f_hz, p[1], p[2], p[3], p[4], p[5], body);
    t.q += p[6] / t.s * t.delay;
    t
}

impl Model for IcPid {
    fn name(&self) -> &'static str {
        "ic-pid"
    }

    fn description(&self) -> &'static str {
        "independent-channel model with Peterka (2002)'s PID neural controller: NC = Kp + Kd s + Ki/s"
    }

    fn citation(&self) -> &'static str {
        "Peterka (2002), J. Neurophysiol. 88:1097 (PID neural controller); otherwise eq. 3 of Pasma et al. (2018)"
    }

    fn transfer_function(&self) -> &'static str {
        "H = Wp·NC·TD·BD / (1 − FF·NC·TD + NC·TD·BD), NC = Kp + Kd s + Ki/s (Ki in N·m/(rad·s)), BD, TD, FF as in eq. 3; unitless (rad/rad)"
    }

    fn parameters(&self) -> &'static [ParameterSpec] {
        &IC_PID_PARAMETERS
    }

    fn frequency_response(&self, f_hz: f64, p: &[f64], body: &Body) -> Complex64 {
        closed_loop(p[0], Complex64::new(0.0, 0.0), &pid_terms(f_hz, p, body)).0
    }

    fn frequency_response_gradient(
        &self,
        f_hz: f64,
        p: &[f64],
        body: &Body,
        gradient: &mut [Complex64],
    ) -> Complex64 {
        let t = pid_terms(f_hz, p, body);
        let (h, d_wp, d_q, d_ff, _) = closed_loop(p[0], Complex64::new(0.0, 0.0), &t);
        // ∂Q/∂Kp, ∂Q/∂Kd and ∂Q/∂τd (= −s·Q) are those of eq. 3 with the full Q.
        ic_gradient(&t, p[5], (d_wp, d_q, d_ff), gradient);
        gradient[6] = d_q * t.delay / t.s;
        h
    }

    fn characteristic(&self, p: &[f64], body: &Body) -> Characteristic {
        LoopCoefficients {
            ki: p[6],
            ..LoopCoefficients::ic(p)
        }
        .characteristic(body)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ic::Ic;

    /// The transfer function written out term by term, and Ki = 0 giving eq. 3.
    #[test]
    fn matches_the_pid_formula_and_reduces_to_ic() {
        let body = Body {
            m_kg: 75.0,
            h_m: 0.83,
            j_kgm2: 66.0,
        };
        let p = [0.75, 950.0, 310.0, 0.11, 15.0, 0.0015, 40.0];
        let f = 0.35;
        let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
        let bd = 1.0 / (66.0 * s * s - 75.0 * 9.81 * 0.83);
        let nc = p[1] + p[2] * s + p[6] / s;
        let td = (-s * p[3]).exp();
        let ff = p[5] / (p[4] * s + 1.0);
        let expected = p[0] * nc * td * bd / (1.0 - ff * nc * td + nc * td * bd);
        let h = IcPid.frequency_response(f, &p, &body);
        assert!((h - expected).norm() < 1e-14 * expected.norm());
        let without = [p[0], p[1], p[2], p[3], p[4], p[5], 0.0];
        let ic = Ic.frequency_response(f, &without[..6], &body);
        assert!((IcPid.frequency_response(f, &without, &body) - ic).norm() < 1e-15 * ic.norm());
    }
}
