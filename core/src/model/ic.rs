//! Peterka's independent-channel (IC) model, eq. 3 of the seed paper
//! (Pasma et al.; after Peterka 2002, 2003):
//!
//! H(f, p) = Wp·NC·TD·BD / (1 − FF·NC·TD + NC·TD·BD), s = 2πif, with
//! BD = 1/(J s² − m g h), NC = Kp + Kd s, TD = e^(−s τd), FF = Kf/(τf s + 1).
//!
//! The closed-loop core here also carries a passive ankle impedance P (zero
//! for this family) so that [`super::ic_passive`] shares one formula and one
//! gradient.
//!
//! Default starts are Pasma et al. (2017)'s estimates (Kp ≈ 944 N·m/rad,
//! Kd ≈ 314 N·m·s/rad, τd ≈ 0.097 s, Wp ≈ 0.8, τf ≈ 17.4 s,
//! Kf ≈ 0.0018 rad/(N·m) for m = 75 kg, h = 0.83 m, J = 66 kg·m²), with the
//! stiffness-like ones rescaled by the subject's m g h (610.67 N·m/rad for
//! that subject). The default bounds are this project's choice, not a
//! published table: wide margins around Pasma et al.'s values (stiffness
//! 0.5–5 × mgh, delay 0.02–0.4 s, weight 0–1.5), meant to hold the usual
//! human range of the IC literature (Peterka 2002) while keeping every
//! multi-start point a plausible closed loop. Stiffness-like bounds scale
//! with m g h so that they fit any subject.

use super::{Characteristic, Model, ParameterSpec, Scaling};
use crate::anthropometrics::Body;
use num_complex::Complex64;
use std::f64::consts::TAU;

/// m g h of Pasma et al. (2017)'s subject (m = 75 kg, h = 0.83 m, g = 9.81 m/s²).
pub(crate) const PASMA_MGH: f64 = 75.0 * crate::anthropometrics::GRAVITY_M_PER_S2 * 0.83;
const PASMA: &str = "start: Pasma et al. (2017); bounds 0.02–0.4 s (project choice)";

/// The six IC parameters, shared (as the first six) with `ic-passive`.
pub(crate) const IC_PARAMETERS: [ParameterSpec; 6] = [
    ParameterSpec {
        id: "Wp",
        unit: "1",
        description: "proprioceptive weight (body-to-feet channel); vestibular + visual = 1 − Wp",
        initial: 0.8,
        lower: 0.0,
        upper: 1.5,
        scaling: Scaling::Absolute,
        source: "start: Pasma et al. (2017); bounds: weights sum to 1 (Peterka 2002), upper end widened to 1.5 so that fits above 1 are visible rather than clipped",
    },
    ParameterSpec {
        id: "Kp",
        unit: "N·m/rad",
        description: "reflexive stiffness (proportional gain of the neural controller)",
        initial: 944.0 / PASMA_MGH,
        lower: 0.5,
        upper: 5.0,
        scaling: Scaling::TimesMgh,
        source: "start: Pasma et al. (2017) 944 N·m/rad at mgh = 610.7 N·m/rad; bounds 0.5–5 × mgh (project choice)",
    },
    ParameterSpec {
        id: "Kd",
        unit: "N·m·s/rad",
        description: "reflexive damping (derivative gain of the neural controller)",
        initial: 314.0 / PASMA_MGH,
        lower: 0.05,
        upper: 1.5,
        scaling: Scaling::TimesMgh,
        source: "start: Pasma et al. (2017) 314 N·m·s/rad at mgh = 610.7 N·m/rad; bounds 0.05–1.5 s × mgh (project choice)",
    },
    ParameterSpec {
        id: "tau_d",
        unit: "s",
        description: "lumped time delay (neural, processing, muscle activation)",
        initial: 0.097,
        lower: 0.02,
        upper: 0.4,
        scaling: Scaling::Absolute,
        source: PASMA,
    },
    ParameterSpec {
        id: "tau_f",
        unit: "s",
        description: "time constant of the low-pass positive torque feedback",
        initial: 17.4,
        lower: 0.5,
        upper: 100.0,
        scaling: Scaling::Absolute,
        source: "start: Pasma et al. (2017); bounds 0.5–100 s (project choice)",
    },
    ParameterSpec {
        id: "Kf",
        unit: "rad/(N·m)",
        description: "gain of the low-pass positive torque feedback",
        initial: 0.0018 * PASMA_MGH,
        lower: 0.0,
        upper: 3.0,
        scaling: Scaling::PerMgh,
        source: "start: Pasma et al. (2017) 0.0018 rad/(N·m) at mgh = 610.7 N·m/rad; bounds 0–3 / mgh (project choice)",
    },
];

/// The IC family.
pub struct Ic;

/// Harmonics between exact evaluations of the delay on the VAF's grid
/// ([`Model::harmonic_responses`]).
pub const DELAY_ANCHOR: usize = 32;

/// Loop quantities at one frequency, with the derivatives the gradients need.
#[derive(Clone, Copy)]
pub(crate) struct LoopTerms {
    pub s: Complex64,
    /// e^(−s τd)
    pub delay: Complex64,
    /// NC·TD
    pub q: Complex64,
    /// BD
    pub bd: Complex64,
    /// 1/(τf s + 1)
    pub low_pass: Complex64,
    /// FF = Kf/(τf s + 1)
    pub ff: Complex64,
}

impl LoopTerms {
    #[inline]
    pub fn new(f_hz: f64, kp: f64, kd: f64, tau_d: f64, tau_f: f64, kf: f64, body: &Body) -> Self {
        let s = Complex64::new(0.0, TAU * f_hz);
        let delay = (-s * tau_d).exp();
        let q = (kp + kd * s) * delay;
        let bd = (body.j_kgm2 * s * s - body.gravity_stiffness()).inv();
        let low_pass = (tau_f * s + 1.0).inv();
        LoopTerms {
            s,
            delay,
            q,
            bd,
            low_pass,
            ff: kf * low_pass,
        }
    }
}

/// H = BD(P + Wp Q) / (1 − FF Q + BD(P + Q)) and its partial derivatives
/// with respect to Wp, Q, FF and P: (H, ∂H/∂Wp, ∂H/∂Q, ∂H/∂FF, ∂H/∂P).
/// With P = 0 this is eq. 3.
///
/// Inlined so that callers wanting only H (the VAF, the model FRF) do not
/// pay for the derivatives: the compiler drops the unused ones.
#[inline]
pub(crate) fn closed_loop(
    wp: f64,
    passive: Complex64,
    t: &LoopTerms,
) -> (Complex64, Complex64, Complex64, Complex64, Complex64) {
    let numerator = t.bd * (passive + wp * t.q);
    let denominator_inv = (1.0 - t.ff * t.q + t.bd * (passive + t.q)).inv();
    let h = numerator * denominator_inv;
    let d_wp = t.bd * t.q * denominator_inv;
    // Quotient rule, written as (∂N − H ∂D)/D.
    let d_q = (t.bd * wp - h * (t.bd - t.ff)) * denominator_inv;
    let d_ff = h * t.q * denominator_inv;
    let d_p = t.bd * (1.0 - h) * denominator_inv;
    (h, d_wp, d_q, d_ff, d_p)
}

/// The product of two polynomials (coefficients in rising powers).
fn polynomial_product(p: &[f64], q: &[f64]) -> Vec<f64> {
    let mut product = vec![0.0; (p.len() + q.len()).saturating_sub(1)];
    for (i, &a) in p.iter().enumerate() {
        for (j, &b) in q.iter().enumerate() {
            product[i + j] += a * b;
        }
    }
    product
}

/// The IC-family loop as the characteristic equation sees it: the neural
/// controller Kp + Kd·s + Ki/s, the activation lag 1/(τA s + 1) (τA = 0:
/// none), the delay, the force feedback and the passive impedance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LoopCoefficients {
    pub kp: f64,
    pub kd: f64,
    pub ki: f64,
    pub tau_a: f64,
    pub tau_d: f64,
    pub tau_f: f64,
    pub kf: f64,
    pub kpas: f64,
    pub bpas: f64,
}

impl LoopCoefficients {
    /// The loop of the six IC parameters (Wp, Kp, Kd, τd, τf, Kf).
    pub fn ic(p: &[f64]) -> Self {
        LoopCoefficients {
            kp: p[1],
            kd: p[2],
            ki: 0.0,
            tau_a: 0.0,
            tau_d: p[3],
            tau_f: p[4],
            kf: p[5],
            kpas: 0.0,
            bpas: 0.0,
        }
    }

    /// C(s): the denominator 1 − FF·Q + BD·(P + Q) of eq. 3 (Q = A·NC·TD,
    /// P = Kpas + Bpas·s) times (J s² − mgh)(τf s + 1), times s when Ki ≠ 0
    /// and (τA s + 1) when τA > 0, so that every factor is a polynomial:
    /// a(s) = (τf s + 1)·s^[Ki≠0]·(τA s + 1)·(J s² − mgh + P(s)) and
    /// b(s) = N(s)·((τf s + 1) − Kf·(J s² − mgh)), N(s) = (Kp + Kd s)·s^[Ki≠0] + Ki.
    pub fn characteristic(&self, body: &Body) -> Characteristic {
        let (j, mgh) = (body.j_kgm2, body.gravity_stiffness());
        let mut a = polynomial_product(&[1.0, self.tau_f], &[-mgh + self.kpas, self.bpas, j]);
        let mut controller = vec![self.kp, self.kd];
        if self.ki != 0.0 {
            a = polynomial_product(&a, &[0.0, 1.0]);
            controller = vec![self.ki, self.kp, self.kd];
        }
        if self.tau_a > 0.0 {
            a = polynomial_product(&a, &[1.0, self.tau_a]);
        }
        let b = polynomial_product(
            &controller,
            &[1.0 + self.kf * mgh, self.tau_f, -self.kf * j],
        );
        Characteristic {
            a,
            b,
            tau_s: self.tau_d,
        }
    }
}

/// Writes the gradient of the six IC parameters given ∂H/∂Wp, ∂H/∂Q, ∂H/∂FF.
#[inline]
pub(crate) fn ic_gradient(
    t: &LoopTerms,
    kf: f64,
    (d_wp, d_q, d_ff): (Complex64, Complex64, Complex64),
    gradient: &mut [Complex64],
) {
    gradient[0] = d_wp;
    gradient[1] = d_q * t.delay;
    gradient[2] = d_q * t.s * t.delay;
    gradient[3] = -d_q * t.s * t.q;
    gradient[4] = -d_ff * kf * t.s * t.low_pass * t.low_pass;
    gradient[5] = d_ff * t.low_pass;
}

impl Model for Ic {
    fn name(&self) -> &'static str {
        "ic"
    }

    fn description(&self) -> &'static str {
        "Peterka's independent-channel model: inverted pendulum, PD neural controller with lumped delay, sensory weighting Wp, low-pass positive torque feedback (seed paper eq. 3)"
    }

    fn citation(&self) -> &'static str {
        "Pasma et al. (2018), Front. Comput. Neurosci., eq. 3; after Peterka (2002), J. Neurophysiol. 88:1097, and Peterka (2003)"
    }

    fn transfer_function(&self) -> &'static str {
        "H = Wp·NC·TD·BD / (1 − FF·NC·TD + NC·TD·BD), BD = 1/(J s² − m g h), NC = Kp + Kd s, TD = e^(−s τd), FF = Kf/(τf s + 1); unitless (rad/rad)"
    }

    fn characteristic(&self, p: &[f64], body: &Body) -> Characteristic {
        LoopCoefficients::ic(p).characteristic(body)
    }

    fn parameters(&self) -> &'static [ParameterSpec] {
        &IC_PARAMETERS
    }

    fn frequency_response(&self, f_hz: f64, p: &[f64], body: &Body) -> Complex64 {
        let t = LoopTerms::new(f_hz, p[1], p[2], p[3], p[4], p[5], body);
        closed_loop(p[0], Complex64::new(0.0, 0.0), &t).0
    }

    fn frequency_response_gradient(
        &self,
        f_hz: f64,
        p: &[f64],
        body: &Body,
        gradient: &mut [Complex64],
    ) -> Complex64 {
        let t = LoopTerms::new(f_hz, p[1], p[2], p[3], p[4], p[5], body);
        let (h, d_wp, d_q, d_ff, _) = closed_loop(p[0], Complex64::new(0.0, 0.0), &t);
        ic_gradient(&t, p[5], (d_wp, d_q, d_ff), gradient);
        h
    }

    /// Eq. 3 on the harmonic grid with one complex division per point:
    /// with BD = 1/(J s² − mgh), FF = Kf/(τf s + 1) and Q = (Kp + Kd s)
    /// e^(−s τd), multiplying the numerator and denominator of
    /// BD·Wp·Q / (1 − FF·Q + BD·Q) by (J s² − mgh)(τf s + 1) gives
    /// H = Wp Q (τf s + 1) / [(J s² − mgh)(τf s + 1 − Kf Q) + Q (τf s + 1)],
    /// where J s² − mgh = −(J ω² + mgh) is real. The delay steps by one
    /// rotation e^(−i ω₁ τd) per harmonic and is recomputed exactly every
    /// [`DELAY_ANCHOR`] harmonics, so its rounding stays within a few tens
    /// of ulps (Kahan's bound for repeated complex products).
    fn harmonic_responses(
        &self,
        sample_rate_hz: f64,
        n: usize,
        count: usize,
        p: &[f64],
        body: &Body,
    ) -> Vec<Complex64> {
        let (wp, kp, kd, tau_d, tau_f, kf) = (p[0], p[1], p[2], p[3], p[4], p[5]);
        let (j, g) = (body.j_kgm2, body.gravity_stiffness());
        let omega = |k: usize| TAU * (k as f64 * sample_rate_hz / n as f64);
        let exact_delay = |k: usize| {
            let (sin, cos) = (omega(k) * tau_d).sin_cos();
            Complex64::new(cos, -sin)
        };
        let step = exact_delay(1);
        let mut delay = Complex64::new(1.0, 0.0);
        let mut out = Vec::with_capacity(count);
        for k in 1..=count {
            delay = if k % DELAY_ANCHOR == 1 {
                exact_delay(k)
            } else {
                delay * step
            };
            let w = omega(k);
            let q = Complex64::new(kp, kd * w) * delay;
            let low_pass = Complex64::new(1.0, tau_f * w);
            let a = -(j * w * w + g);
            let numerator = wp * q * low_pass;
            let denominator = a * (low_pass - kf * q) + q * low_pass;
            out.push(numerator / denominator);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Eq. 3 evaluated literally, term by term, at one frequency by hand-built
    /// complex arithmetic (no shared helpers).
    #[test]
    fn matches_equation_3_written_out() {
        let body = Body {
            m_kg: 75.0,
            h_m: 0.83,
            j_kgm2: 66.0,
        };
        let (wp, kp, kd, tau_d, tau_f, kf) = (0.8, 944.0, 314.0, 0.097, 17.4, 0.0018);
        let f = 0.55;
        let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
        let bd = 1.0 / (66.0 * s * s - 75.0 * 9.81 * 0.83);
        let nc = kp + kd * s;
        let td = Complex64::from_polar(1.0, -2.0 * std::f64::consts::PI * f * tau_d);
        let ff = kf / (tau_f * s + 1.0);
        let expected = wp * nc * td * bd / (1.0 - ff * nc * td + nc * td * bd);
        let h = Ic.frequency_response(f, &[wp, kp, kd, tau_d, tau_f, kf], &body);
        assert!((h - expected).norm() < 1e-14 * expected.norm());
    }
}
