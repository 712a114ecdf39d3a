//! A double inverted pendulum (legs and trunk, knees locked) tracking a
//! moving target with the head, in the time domain: the postural-coordination
//! task of the closed-loop musculoskeletal paper (after Bardy et al. 2002),
//! reduced to its linear core so that its frequency response has a closed
//! form an analysis can be checked against.
//!
//! What is kept from the paper (its section III): the DIP in the sagittal
//! plane with the ankle angle θ₁ (legs from the vertical) and the hip angle
//! θ₂ (trunk relative to the legs), both positive when leaning forward; a PD
//! controller in the operational space acting on the head's horizontal
//! position x = (l₁ + l₂)·θ₁ + l₂·θ₂ (its Jacobian J = [l₁ + l₂, l₂]), mapped
//! to joint torques by Jᵀ; and the spindle reflexes as joint stiffness K_Ia
//! and damping K_II ("respectively the position and velocity feedback gains
//! at spindles level"). What is left out: the Hill muscles, the GTO torque
//! loop, the saturations and the delays, so the loop is linear:
//!
//! ```text
//! M q̈ = G q + Jᵀ (P (x_d − J q) + D (ẋ_d − J q̇)) − K_Ia q − K_II q̇
//! ```
//!
//! with M the mass matrix and G the gravity stiffness of the DIP linearised
//! about upright (Lagrange's equations for point masses at the segment CoMs
//! plus each segment's inertia about its CoM):
//!
//! ```text
//! M₁₁ = I₁ + m₁c₁² + I₂ + m₂(l₁² + c₂² + 2 l₁ c₂)   M₁₂ = I₂ + m₂(c₂² + l₁ c₂)
//! M₂₂ = I₂ + m₂c₂²
//! G₁₁ = g(m₁c₁ + m₂(l₁ + c₂))   G₁₂ = G₂₂ = g m₂ c₂
//! ```
//!
//! In such a loop the head is moved at low frequencies by leaning the whole
//! body (ankle and hip together: in-phase) and at high frequencies, where
//! inertia dominates, by the hip against the ankle (M⁻¹Jᵀ has components of
//! opposite sign: anti-phase), the two modes the paper reports.
//!
//! The target x_d is taken as piecewise linear between its samples (its
//! velocity constant within a sample), and the loop is integrated with the
//! same classical RK4 step as the IC simulator ([`super::integrator`]), at
//! most [`super::MAX_STEP_S`] per step and never across a sample.

use super::integrator::{rk4_step, substeps, PiecewiseLinear};
use super::stability::Instability;
use super::{invalid, SimulationError, FALL_ANGLE_RAD, MAX_STEP_S};
use crate::anthropometrics::GRAVITY_M_PER_S2;
use crate::cancel::Cancel;

/// Samples between two checks of the cancel flag.
const CANCEL_CHECK_SAMPLES: usize = 1000;

/// The two segments above the feet (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoublePendulum {
    /// Mass of both legs (shanks and thighs), kg.
    pub leg_mass_kg: f64,
    /// Ankle to hip joint, m.
    pub leg_length_m: f64,
    /// The legs' CoM above the ankle, m.
    pub leg_com_m: f64,
    /// The legs' moment of inertia about their CoM, kg·m².
    pub leg_inertia_kgm2: f64,
    /// Mass of head, arms and trunk (HAT), kg.
    pub trunk_mass_kg: f64,
    /// HAT's CoM above the hip joint, m.
    pub trunk_com_m: f64,
    /// HAT's moment of inertia about its CoM, kg·m².
    pub trunk_inertia_kgm2: f64,
    /// The tracked head point above the hip joint, m.
    pub head_m: f64,
}

/// The tracking controller and the spindle reflexes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingController {
    /// Operational-space stiffness on the head position, N/m.
    pub p_n_per_m: f64,
    /// Operational-space damping on the head velocity, N·s/m.
    pub d_ns_per_m: f64,
    /// Ankle and hip stiffness (K_Ia₁, K_Ia₂), N·m/rad.
    pub stiffness_nm_per_rad: [f64; 2],
    /// Ankle and hip damping (K_II₁, K_II₂), N·m·s/rad.
    pub damping_nms_per_rad: [f64; 2],
}

/// The joint angles of a simulated trial, in rad, one value per target sample.
#[derive(Debug, Clone, PartialEq)]
pub struct DipTrial {
    pub ankle_rad: Vec<f64>,
    pub hip_rad: Vec<f64>,
    /// RK4 steps per sample.
    pub substeps: usize,
}

impl DoublePendulum {
    /// The linearised mass matrix M (kg·m²) and gravity stiffness G (N·m/rad).
    fn matrices(&self) -> ([[f64; 2]; 2], [[f64; 2]; 2]) {
        let (m1, l1, c1, i1) = (
            self.leg_mass_kg,
            self.leg_length_m,
            self.leg_com_m,
            self.leg_inertia_kgm2,
        );
        let (m2, c2, i2) = (
            self.trunk_mass_kg,
            self.trunk_com_m,
            self.trunk_inertia_kgm2,
        );
        let m12 = i2 + m2 * (c2 * c2 + l1 * c2);
        let mass = [
            [
                i1 + m1 * c1 * c1 + i2 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2),
                m12,
            ],
            [m12, i2 + m2 * c2 * c2],
        ];
        let g = GRAVITY_M_PER_S2;
        let g12 = g * m2 * c2;
        let gravity = [[g * (m1 * c1 + m2 * (l1 + c2)), g12], [g12, g12]];
        (mass, gravity)
    }

    /// The head's Jacobian [∂x/∂θ₁, ∂x/∂θ₂], m/rad.
    fn jacobian(&self) -> [f64; 2] {
        [self.leg_length_m + self.head_m, self.head_m]
    }

    fn check(&self) -> Result<(), SimulationError> {
        for (field, value) in [
            ("leg_mass_kg", self.leg_mass_kg),
            ("leg_length_m", self.leg_length_m),
            ("leg_com_m", self.leg_com_m),
            ("leg_inertia_kgm2", self.leg_inertia_kgm2),
            ("trunk_mass_kg", self.trunk_mass_kg),
            ("trunk_com_m", self.trunk_com_m),
            ("trunk_inertia_kgm2", self.trunk_inertia_kgm2),
            ("head_m", self.head_m),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(invalid(
                    field,
                    format!("{value} is not allowed; it must be a finite number greater than zero"),
                ));
            }
        }
        Ok(())
    }
}

impl TrackingController {
    fn check(&self) -> Result<(), SimulationError> {
        let [ka1, ka2] = self.stiffness_nm_per_rad;
        let [kv1, kv2] = self.damping_nms_per_rad;
        for (field, value) in [
            ("p_n_per_m", self.p_n_per_m),
            ("d_ns_per_m", self.d_ns_per_m),
            ("stiffness_nm_per_rad[0]", ka1),
            ("stiffness_nm_per_rad[1]", ka2),
            ("damping_nms_per_rad[0]", kv1),
            ("damping_nms_per_rad[1]", kv2),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(invalid(
                    field,
                    format!("{value} is not allowed; it must be a finite number, 0 or more"),
                ));
            }
        }
        Ok(())
    }
}

/// The DIP of `body` under `controller` tracking the head target `target_m`
/// (m, sampled at `sample_rate_hz`), from upright at rest. A loop that is
/// unstable shows as the fall of either joint past [`FALL_ANGLE_RAD`].
pub fn simulate_tracking(
    body: &DoublePendulum,
    controller: &TrackingController,
    target_m: &[f64],
    sample_rate_hz: f64,
    cancel: &Cancel,
) -> Result<DipTrial, SimulationError> {
    body.check()?;
    controller.check()?;
    if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
        return Err(SimulationError::SampleRate { sample_rate_hz });
    }
    if let Some(index) = target_m.iter().position(|v| !v.is_finite()) {
        return Err(SimulationError::StimulusNotFinite { index });
    }
    let n = target_m.len();
    let dt = 1.0 / sample_rate_hz;
    let substeps = substeps(
        n,
        sample_rate_hz,
        MAX_STEP_S,
        "",
        "; simulate a shorter trial",
    )?;
    let h = dt / substeps as f64;

    let (mass, gravity) = body.matrices();
    let jac = body.jacobian();
    let det = mass[0][0] * mass[1][1] - mass[0][1] * mass[1][0];
    let inverse = [
        [mass[1][1] / det, -mass[0][1] / det],
        [-mass[1][0] / det, mass[0][0] / det],
    ];
    let TrackingController {
        p_n_per_m: p,
        d_ns_per_m: d,
        stiffness_nm_per_rad: ka,
        damping_nms_per_rad: kv,
    } = *controller;
    let target = PiecewiseLinear {
        samples: target_m,
        dt,
    };
    // State (θ₁, θ₂, θ̇₁, θ̇₂).
    let rhs = |t: f64, x: [f64; 4], segment: usize| -> [f64; 4] {
        let q = [x[0], x[1]];
        let rate = [x[2], x[3]];
        let (x_d, v_d) = target.at(t, Some(segment));
        let head = jac[0] * q[0] + jac[1] * q[1];
        let head_rate = jac[0] * rate[0] + jac[1] * rate[1];
        let force = p * (x_d - head) + d * (v_d - head_rate);
        let net: [f64; 2] = std::array::from_fn(|i| {
            gravity[i][0] * q[0] + gravity[i][1] * q[1] + jac[i] * force
                - ka[i] * q[i]
                - kv[i] * rate[i]
        });
        [
            rate[0],
            rate[1],
            inverse[0][0] * net[0] + inverse[0][1] * net[1],
            inverse[1][0] * net[0] + inverse[1][1] * net[1],
        ]
    };
    let mut x = [0.0; 4];
    let mut ankle = Vec::with_capacity(n);
    let mut hip = Vec::with_capacity(n);
    for sample in 0..n {
        if sample % CANCEL_CHECK_SAMPLES == 0 {
            cancel.check()?;
        }
        ankle.push(x[0]);
        hip.push(x[1]);
        if sample + 1 == n {
            break;
        }
        for sub in 0..substeps {
            let a = sample as f64 * dt + sub as f64 * h;
            x = rk4_step(|t, x| rhs(t, x, sample), a, a + h, x);
        }
        if x.iter().any(|v| v.is_nan()) || x[0].abs().max(x[1].abs()) > FALL_ANGLE_RAD {
            return Err(SimulationError::Unstable(Instability::Fell {
                limit_rad: FALL_ANGLE_RAD,
                time_s: (sample + 1) as f64 * dt,
            }));
        }
    }
    Ok(DipTrial {
        ankle_rad: ankle,
        hip_rad: hip,
        substeps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coordination::{circular_mean_sd, coordination, CoordinationOptions, Mode};
    use num_complex::Complex64;
    use std::f64::consts::TAU;

    /// A 75 kg, 1.79 m subject (the paper's typical one), segments after
    /// Winter (1990) rounded: legs 0.293 of the mass, the hip joint 0.491 H
    /// above the ankle, their CoM 0.307 H; HAT 0.678 of the mass, its CoM
    /// 0.18 H above the hip; the head point (eye level) 0.42 H above the hip.
    const BODY: DoublePendulum = DoublePendulum {
        leg_mass_kg: 22.0,
        leg_length_m: 0.88,
        leg_com_m: 0.55,
        leg_inertia_kgm2: 1.4,
        trunk_mass_kg: 50.85,
        trunk_com_m: 0.32,
        trunk_inertia_kgm2: 3.3,
        head_m: 0.75,
    };

    /// Gains chosen (not identified) so that the loop is well damped (its
    /// slowest pole at Re s ≈ −2.4 /s, so a step's transient is gone after
    /// three skipped periods) and the mode changes inside 0.1–0.65 Hz.
    const CONTROLLER: TrackingController = TrackingController {
        p_n_per_m: 200.0,
        d_ns_per_m: 80.0,
        stiffness_nm_per_rad: [750.0, 800.0],
        damping_nms_per_rad: [200.0, 5.0],
    };

    /// Ankle − hip phase of the steady state at `f_hz`, in degrees, from the
    /// closed form of the 2×2 system, written out here apart from the
    /// simulator: with s = j2πf, (s²M + sC + K) Q = Jᵀ(P + sD) X, where
    /// C = D JᵀJ + K_II and K = P JᵀJ + K_Ia − G, solved by Cramer's rule;
    /// the common factor (P + sD) X cancels from Q₁/Q₂.
    fn closed_form_relative_phase_deg(f_hz: f64) -> f64 {
        let (m1, l1, c1, i1) = (22.0, 0.88, 0.55, 1.4);
        let (m2, c2, i2, l2) = (50.85, 0.32, 3.3, 0.75);
        let g = 9.81;
        let m = [
            [
                i1 + m1 * c1 * c1 + i2 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2),
                i2 + m2 * (c2 * c2 + l1 * c2),
            ],
            [i2 + m2 * (c2 * c2 + l1 * c2), i2 + m2 * c2 * c2],
        ];
        let gr = [
            [g * (m1 * c1 + m2 * (l1 + c2)), g * m2 * c2],
            [g * m2 * c2, g * m2 * c2],
        ];
        let j = [l1 + l2, l2];
        let (p, d, ka, kv) = (200.0, 80.0, [750.0, 800.0], [200.0, 5.0]);
        let s = Complex64::new(0.0, TAU * f_hz);
        let a = |r: usize, c: usize| {
            let diagonal = if r == c { 1.0 } else { 0.0 };
            s * s * m[r][c]
                + s * (d * j[r] * j[c] + diagonal * kv[r])
                + (p * j[r] * j[c] + diagonal * ka[r] - gr[r][c])
        };
        // Cramer: Q₁ ∝ b₁A₂₂ − A₁₂b₂, Q₂ ∝ A₁₁b₂ − A₂₁b₁, b = Jᵀ.
        let q1 = j[0] * a(1, 1) - a(0, 1) * j[1];
        let q2 = a(0, 0) * j[1] - a(1, 0) * j[0];
        (q1 / q2).arg().to_degrees()
    }

    #[test]
    fn closed_form_matches_an_independent_evaluation() {
        // The same closed form evaluated in plain Python complex arithmetic
        // (cmath, keeping the common factor (P + sD) in both joints):
        // −18.707° at 0.1 Hz, −85.632° at 0.5 Hz, −91.805° at 0.55 Hz,
        // −102.435° at 0.65 Hz.
        for (f, expected) in [
            (0.1, -18.707),
            (0.5, -85.632),
            (0.55, -91.805),
            (0.65, -102.435),
        ] {
            let phase = closed_form_relative_phase_deg(f);
            assert!((phase - expected).abs() < 1e-3, "{f} Hz: {phase}");
        }
    }

    #[test]
    fn coordination_recovers_the_dip_relative_phase_at_every_step() {
        // The paper's protocol: target 10 cm amplitude, 0.1 … 0.65 Hz in
        // 0.05 Hz steps, 10 periods each, sampled at 100 Hz.
        let spec = prts::SteppedSineSpec {
            frequencies_hz: (0..12)
                .map(|i| ((0.1 + 0.05 * f64::from(i)) * 1e12).round() / 1e12)
                .collect(),
            periods: 10,
            ramp_periods: 0.0,
        };
        let fs = 100.0;
        let (target, _) = spec.signal(fs, 0.2).unwrap();
        let trial =
            simulate_tracking(&BODY, &CONTROLLER, &target.position, fs, &Cancel::new()).unwrap();
        assert_eq!(trial.substeps, 10);
        let options = CoordinationOptions {
            steps: spec,
            skip_periods: 3,
            start_s: 0.0,
        };
        let report = coordination(&trial.ankle_rad, &trial.hip_rad, fs, &options).unwrap();
        assert_eq!(report.steps.len(), 12);
        let mut expected_transition = None;
        for step in &report.steps {
            let expected = closed_form_relative_phase_deg(step.frequency_hz);
            let error = (step.relative_phase_deg - expected + 180.0).rem_euclid(360.0) - 180.0;
            assert!(
                error.abs() < 1.0,
                "{} Hz: {step:?} against {expected}",
                step.frequency_hz
            );
            // Noise free and in steady state: the same phase every period.
            assert!(step.relative_phase_sd_deg < 0.5, "{step:?}");
            let mode = if expected.abs() < 90.0 {
                Mode::InPhase
            } else {
                Mode::AntiPhase
            };
            assert_eq!(step.mode, mode, "{step:?}");
            if mode == Mode::AntiPhase && expected_transition.is_none() {
                expected_transition = Some(step.frequency_hz);
            }
        }
        assert_eq!(report.steps[0].mode, Mode::InPhase);
        assert_eq!(expected_transition, Some(0.55));
        assert_eq!(report.transition_frequency_hz, expected_transition);
    }

    #[test]
    fn circular_spread_of_a_tiny_example_by_hand() {
        // Per-period phases 80°, 100°, 90°, 90°: the unit vectors' mean is
        // (cos 80° + cos 100° + 0 + 0)/4 = 0 along x and (sin 80° + sin 100°
        // + 1 + 1)/4 = (2·0.984 807 75 + 2)/4 = 0.992 403 88 along y, so the
        // mean is 90° and R̄ = 0.992 403 88; ln R̄ = −0.007 625 11,
        // √(0.015 250 22) = 0.123 492 rad = 7.0756°.
        let (mean, sd) = circular_mean_sd(&[80f64, 100.0, 90.0, 90.0].map(f64::to_radians));
        assert!((mean.to_degrees() - 90.0).abs() < 1e-12);
        assert!(
            (sd.to_degrees() - 7.0756).abs() < 1e-3,
            "{}",
            sd.to_degrees()
        );
    }

    #[test]
    fn bad_parameters_and_a_falling_loop_are_refused() {
        let mut body = BODY;
        body.trunk_mass_kg = -1.0;
        let e =
            simulate_tracking(&body, &CONTROLLER, &[0.0; 10], 100.0, &Cancel::new()).unwrap_err();
        assert_eq!(e.field(), "trunk_mass_kg");
        // Too little stiffness: gravity wins and the body falls.
        let weak = TrackingController {
            p_n_per_m: 10.0,
            d_ns_per_m: 0.0,
            stiffness_nm_per_rad: [0.0, 0.0],
            damping_nms_per_rad: [0.0, 0.0],
        };
        let mut target = vec![0.0; 2000];
        target[1] = 0.01;
        let e = simulate_tracking(&BODY, &weak, &target, 100.0, &Cancel::new()).unwrap_err();
        assert!(matches!(e, SimulationError::Unstable(_)), "{e}");
    }
}
