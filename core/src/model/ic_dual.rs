//! The IC model for two stimuli at once, support-surface tilt SS and
//! visual-scene tilt VS, with Peterka (2002)'s sensory weights: the sensed
//! orientation error is Wp·(BS − SS) + Wv·(BS − VS) + Wves·BS with
//! Wp + Wv + Wves = 1 (seed paper, Pasma et al. 2018, Figure 1 and the text
//! after eq. 3), so the closed loop is that of eq. 3 and each stimulus
//! enters through its own weight:
//!
//! H_s = BS/SS = Wp·G, H_v = BS/VS = Wv·G,
//! G = NC·TD·BD / (1 − FF·NC·TD + NC·TD·BD), s = 2πif,
//!
//! with BD, NC, TD and FF as in eq. 3 (both unitless, rad/rad). The two
//! FRFs are fitted jointly ([`crate::fit::fit_outputs`]): the seed paper
//! notes that with the surface stimulus alone "visual and vestibular weight
//! cannot be separated"; a visual-scene stimulus separates them. The fit
//! bounds Wp and Wv each (a box), not their sum: Wp + Wv ≤ 1 is the model's
//! assumption, the remainder 1 − Wp − Wv the vestibular weight Wves, and a
//! fit that lands above 1 says the data do not follow it. Wv's default start
//! (0.2) and bounds (0–1.5, like Wp's) are this project's choice.

use super::ic::{closed_loop, ic_gradient, LoopCoefficients, LoopTerms, IC_PARAMETERS};
use super::{Characteristic, Model, ModelOutput, ParameterSpec, Scaling, StimulusKind};
use crate::anthropometrics::Body;
use num_complex::Complex64;

const IC_DUAL_PARAMETERS: [ParameterSpec; 7] = [
    IC_PARAMETERS[0],
    IC_PARAMETERS[1],
    IC_PARAMETERS[2],
    IC_PARAMETERS[3],
    IC_PARAMETERS[4],
    IC_PARAMETERS[5],
    ParameterSpec {
        id: "Wv",
        unit: "1",
        description: "visual weight (body-to-visual-scene channel); vestibular weight = 1 − Wp − Wv",
        initial: 0.2,
        lower: 0.0,
        upper: 1.5,
        scaling: Scaling::Absolute,
        source: "form: Peterka (2002)'s sensory weights, Wp + Wv + Wves = 1; start 0.2, bounds 0–1.5 like Wp (project choice)",
    },
];

const DUAL_OUTPUTS: [ModelOutput; 2] = [
    ModelOutput {
        id: "surface",
        description: "body sway angle BS over support-surface tilt SS: H_s = Wp·G",
        stimulus_kind: StimulusKind::Angle,
        unit: "1",
    },
    ModelOutput {
        id: "visual",
        description: "body sway angle BS over visual-scene tilt VS: H_v = Wv·G",
        stimulus_kind: StimulusKind::Angle,
        unit: "1",
    },
];

/// The IC family for a support-surface and a visual-scene stimulus.
pub struct IcDual;

/// The weight of output `output` (0: Wp, 1: Wv) and its parameter index.
fn weight(output: usize, p: &[f64]) -> (f64, usize) {
    if output == 0 {
        (p[0], 0)
    } else {
        (p[6], 6)
    }
}

impl Model for IcDual {
    fn name(&self) -> &'static str {
        "ic-dual"
    }

    fn description(&self) -> &'static str {
        "independent-channel model driven by support-surface and visual-scene tilt at once: two FRFs, H_s = Wp·G and H_v = Wv·G, fitted jointly"
    }

    fn citation(&self) -> &'static str {
        "Peterka (2002), J. Neurophysiol. 88:1097 (sensory weights, visual-scene stimuli); loop of eq. 3 of Pasma et al. (2018)"
    }

    fn transfer_function(&self) -> &'static str {
        "H_s = Wp·G (BS/SS), H_v = Wv·G (BS/VS), G = NC·TD·BD / (1 − FF·NC·TD + NC·TD·BD), BD, NC, TD, FF as in eq. 3; Wp + Wv ≤ 1, vestibular weight 1 − Wp − Wv; unitless (rad/rad)"
    }

    fn parameters(&self) -> &'static [ParameterSpec] {
        &IC_DUAL_PARAMETERS
    }

    fn outputs(&self) -> &'static [ModelOutput] {
        &DUAL_OUTPUTS
    }

    fn frequency_response(&self, f_hz: f64, p: &[f64], body: &Body) -> Complex64 {
        self.output_response(0, f_hz, p, body)
    }

    fn frequency_response_gradient(
        &self,
        f_hz: f64,
        p: &[f64],
        body: &Body,
        gradient: &mut [Complex64],
    ) -> Complex64 {
        self.output_response_gradient(0, f_hz, p, body, gradient)
    }

    fn output_response(&self, output: usize, f_hz: f64, p: &[f64], body: &Body) -> Complex64 {
        let t = LoopTerms::new(f_hz, p[1], p[2], p[3], p[4], p[5], body);
        closed_loop(weight(output, p).0, Complex64::new(0.0, 0.0), &t).0
    }

    fn output_response_gradient(
        &self,
        output: usize,
        f_hz: f64,
        p: &[f64],
        body: &Body,
        gradient: &mut [Complex64],
    ) -> Complex64 {
        let t = LoopTerms::new(f_hz, p[1], p[2], p[3], p[4], p[5], body);
        let (w, index) = weight(output, p);
        let (h, d_w, d_q, d_ff, _) = closed_loop(w, Complex64::new(0.0, 0.0), &t);
        ic_gradient(&t, p[5], (d_w, d_q, d_ff), gradient);
        // ic_gradient writes ∂H/∂(weight) at index 0; move it to this
        // output's own weight.
        gradient[0] = Complex64::new(0.0, 0.0);
        gradient[6] = Complex64::new(0.0, 0.0);
        gradient[index] = d_w;
        h
    }

    fn characteristic(&self, p: &[f64], body: &Body) -> Characteristic {
        // The weights sum to 1, so the loop is eq. 3's whatever Wp and Wv.
        LoopCoefficients::ic(p).characteristic(body)
    }

    fn simulation_unsupported(&self) -> Option<&'static str> {
        Some("ic-dual is driven by two stimuli (support surface and visual scene) and the simulator drives the support surface only; simulate the surface response with model ic and the same Wp, Kp, Kd, tau_d, tau_f, Kf")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ic::Ic;

    #[test]
    fn both_outputs_match_the_formula_and_the_surface_one_is_ic() {
        let body = Body {
            m_kg: 70.0,
            h_m: 0.9,
            j_kgm2: 70.0,
        };
        let p = [0.6, 900.0, 280.0, 0.12, 20.0, 0.001, 0.25];
        let f = 0.65;
        let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
        let bd = 1.0 / (70.0 * s * s - 70.0 * 9.81 * 0.9);
        let nc = p[1] + p[2] * s;
        let td = (-s * p[3]).exp();
        let ff = p[5] / (p[4] * s + 1.0);
        let g = nc * td * bd / (1.0 - ff * nc * td + nc * td * bd);
        for (output, w) in [(0, 0.6), (1, 0.25)] {
            let h = IcDual.output_response(output, f, &p, &body);
            assert!((h - w * g).norm() < 1e-14 * g.norm(), "output {output}");
        }
        assert_eq!(
            IcDual.frequency_response(f, &p, &body),
            Ic.frequency_response(f, &p[..6], &body)
        );
    }
}
