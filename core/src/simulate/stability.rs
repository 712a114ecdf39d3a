//! Stability of the closed loop before any integration: the characteristic
//! quasi-polynomial of eq. 3's loop (its denominator times
//! (J s² − mgh)(τf s + 1)) is checked for roots in the right half-plane by
//! the argument principle along the imaginary axis.

use super::{LoopParameters, SimulationError};
use crate::anthropometrics::Body;
use num_complex::Complex64;
use std::f64::consts::PI;

/// Why a closed loop is not asymptotically stable, with the numbers found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Instability {
    /// Roots of the characteristic equation in the right half-plane.
    #[error("the characteristic equation has {roots} root(s) with positive real part")]
    RightHalfPlaneRoots { roots: usize },
    /// Kf·Kd/τF ≥ 1 (`ratio`): a neutral-type loop.
    #[error(
        "Kf·Kd/tau_f = {ratio:.3} ≥ 1: the delayed torque feedback dominates at high frequencies (neutral-type instability)"
    )]
    NeutralType { ratio: f64 },
    /// A root at s = 0.
    #[error("a root at s = 0 (marginally stable)")]
    RootAtZero,
    /// A root on the imaginary axis at `f_hz` (Hz).
    #[error("a root on the imaginary axis at {f_hz:.4} Hz (marginally stable)")]
    RootOnImaginaryAxis { f_hz: f64 },
    /// The integrated body angle left ±`limit_rad` (rad) at `time_s` (s).
    #[error("the body angle left ±{limit_rad} rad at t = {time_s:.3} s")]
    Fell { limit_rad: f64, time_s: f64 },
}

/// Most steps of the frequency sweep. The sweep's range grows with the
/// loop's coefficients (near a neutral-type instability, without limit), so
/// the work is capped here, whatever the parameters: about 10 ms.
pub const MAX_SWEEP_STEPS: usize = 200_000;

/// The coefficients of C(s) = Σ aₖsᵏ + e^(−sτd) Σ bₖsᵏ, the loop's
/// characteristic quasi-polynomial: eq. 3's denominator times
/// (J s² − mgh)(τf s + 1).
fn characteristic(params: &LoopParameters, body: &Body) -> ([f64; 4], [f64; 4]) {
    let LoopParameters {
        kp,
        kd,
        tau_f,
        kf,
        kpas,
        bpas,
        ..
    } = *params;
    let (j, mgh) = (body.j_kgm2, body.gravity_stiffness());
    let a = [
        -mgh + kpas,
        -mgh * tau_f + kpas * tau_f + bpas,
        j + bpas * tau_f,
        j * tau_f,
    ];
    let b = [
        kp + kf * kp * mgh,
        kp * tau_f + kd + kf * kd * mgh,
        kd * tau_f - kf * kp * j,
        -kf * kd * j,
    ];
    (a, b)
}

/// `Ok` when the loop is asymptotically stable; otherwise why not (roots in
/// the right half-plane, a marginal or neutral loop, or a sweep beyond its
/// bound). The one stability check of the simulator and of the fit's optima.
pub fn check_stable(params: &LoopParameters, body: &Body) -> Result<(), SimulationError> {
    match unstable_roots(params, body)? {
        0 => Ok(()),
        roots => Err(SimulationError::Unstable(
            Instability::RightHalfPlaneRoots { roots },
        )),
    }
}

/// The number of roots of the characteristic equation with positive real
/// part (0: asymptotically stable), by the argument principle along the
/// imaginary axis. Errors for marginal and neutral-unstable loops.
pub fn unstable_roots(params: &LoopParameters, body: &Body) -> Result<usize, SimulationError> {
    let (a, b) = characteristic(params, body);
    let tau = params.tau_d;
    let eval = |w: f64| -> Complex64 {
        let s = Complex64::new(0.0, w);
        let delay = (-s * tau).exp();
        let mut power = Complex64::new(1.0, 0.0);
        let mut sum = Complex64::new(0.0, 0.0);
        for k in 0..4 {
            sum += power * (a[k] + b[k] * delay);
            power *= s;
        }
        sum
    };
    let principal = a[3] - b[3].abs();
    if principal.is_nan() || principal <= 0.0 {
        return Err(SimulationError::Unstable(Instability::NeutralType {
            ratio: -b[3] / a[3],
        }));
    }
    let c0 = eval(0.0);
    if c0.re == 0.0 {
        return Err(SimulationError::Unstable(Instability::RootAtZero));
    }
    // Beyond w_max the lower-order terms change C by under 1 % of the s³ terms.
    let mut w_max = 10.0 / tau;
    for k in 0..3 {
        let ratio = 100.0 * (a[k].abs() + b[k].abs()) / principal;
        w_max = w_max.max(ratio.powf(1.0 / (3 - k) as f64));
    }
    if !w_max.is_finite() {
        return Err(super::invalid(
            "parameters",
            "the characteristic equation's coefficients are not finite numbers",
        ));
    }
    let phase0 = c0.arg();
    let mut phase = phase0;
    let (mut w, mut previous) = (0.0, c0);
    let mut step = w_max * 1e-9;
    let max_step = 0.3 / tau;
    let mut steps = 0;
    while w < w_max {
        steps += 1;
        if steps > MAX_SWEEP_STEPS {
            return Err(super::invalid(
                "parameters",
                format!(
                    "the stability check needs more than {MAX_SWEEP_STEPS} steps to sweep the imaginary axis up to {w_max:.3e} rad/s (Kf·Kd/tau_f = {:.9}, too close to the neutral-type limit 1, or gains far beyond a human loop's)",
                    -b[3] / a[3]
                ),
            ));
        }
        let next = (w + step).min(w_max);
        let value = eval(next);
        if value.norm() == 0.0 {
            return Err(SimulationError::Unstable(
                Instability::RootOnImaginaryAxis {
                    f_hz: next / (2.0 * PI),
                },
            ));
        }
        let increment = (value * previous.conj()).arg();
        if increment.abs() > 0.3 && step > w_max * 1e-15 {
            step /= 2.0;
            continue;
        }
        phase += increment;
        w = next;
        previous = value;
        if increment.abs() < 0.05 {
            step *= 1.5;
        }
        step = step.min(max_step);
    }
    // The s³ terms' own bounded wiggle, arg(a₃ + b₃e^(−iωτ)), is not a root.
    let wiggle = (a[3] + b[3] * Complex64::new(0.0, -w_max * tau).exp()).arg();
    let roots = ((1.5 * PI - (phase - phase0 - wiggle)) / PI).round();
    Ok(roots.max(0.0) as usize)
}
