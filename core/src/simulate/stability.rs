//! Stability of the closed loop before any integration: the characteristic
//! quasi-polynomial of eq. 3's loop (its denominator times
//! (J s² − mgh)(τf s + 1)) is checked for roots in the right half-plane by
//! the argument principle along the imaginary axis.

use super::{LoopParameters, SimulationError};
use crate::anthropometrics::Body;
use crate::model::ic::LoopCoefficients;
use crate::model::Characteristic;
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

/// The loop's characteristic quasi-polynomial (see
/// [`crate::model::Characteristic`]): eq. 3's denominator times
/// (J s² − mgh)(τf s + 1), and s for an integral term, (τA s + 1) for an
/// activation lag.
fn characteristic(params: &LoopParameters, body: &Body) -> Characteristic {
    LoopCoefficients {
        kp: params.kp,
        kd: params.kd,
        ki: params.ki,
        tau_a: params.tau_a,
        tau_d: params.tau_d,
        tau_f: params.tau_f,
        kf: params.kf,
        kpas: params.kpas,
        bpas: params.bpas,
    }
    .characteristic(body)
}

/// `Ok` when the loop is asymptotically stable; otherwise why not (roots in
/// the right half-plane, a marginal or neutral loop, or a sweep beyond its
/// bound). The one stability check of the simulator and of the fit's optima.
pub fn check_stable(params: &LoopParameters, body: &Body) -> Result<(), SimulationError> {
    check_characteristic(&characteristic(params, body))
}

/// [`check_stable`] for any family's characteristic quasi-polynomial
/// ([`crate::model::Model::characteristic`]).
pub fn check_characteristic(c: &Characteristic) -> Result<(), SimulationError> {
    match characteristic_unstable_roots(c)? {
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
    characteristic_unstable_roots(&characteristic(params, body))
}

/// [`unstable_roots`] of a characteristic quasi-polynomial
/// a(s) + e^(−sτ) b(s) with deg b ≤ deg a = n: along the positive imaginary
/// axis its argument grows by (n − 2r)·π/2 when it has r roots in the right
/// half-plane and none on the axis.
pub fn characteristic_unstable_roots(c: &Characteristic) -> Result<usize, SimulationError> {
    let n = c.a.len().max(c.b.len()).saturating_sub(1);
    let coefficient = |v: &[f64], k: usize| v.get(k).copied().unwrap_or(0.0);
    let a: Vec<f64> = (0..=n).map(|k| coefficient(&c.a, k)).collect();
    let b: Vec<f64> = (0..=n).map(|k| coefficient(&c.b, k)).collect();
    let tau = c.tau_s;
    let eval = |w: f64| -> Complex64 {
        let s = Complex64::new(0.0, w);
        let delay = (-s * tau).exp();
        let mut power = Complex64::new(1.0, 0.0);
        let mut sum = Complex64::new(0.0, 0.0);
        for k in 0..=n {
            sum += power * (a[k] + b[k] * delay);
            power *= s;
        }
        sum
    };
    let principal = if tau > 0.0 {
        a[n] - b[n].abs()
    } else {
        a[n] + b[n]
    };
    if principal.is_nan() || principal <= 0.0 {
        return Err(SimulationError::Unstable(Instability::NeutralType {
            ratio: -b[n] / a[n],
        }));
    }
    let c0 = eval(0.0);
    if c0.re == 0.0 {
        return Err(SimulationError::Unstable(Instability::RootAtZero));
    }
    // Beyond w_max the lower-order terms change C by under 1 % of the sⁿ terms.
    // Without a delay, 10/τ is no bound: the coefficients alone set it.
    let mut w_max: f64 = if tau > 0.0 { 10.0 / tau } else { 1.0 };
    for k in 0..n {
        let ratio = 100.0 * (a[k].abs() + b[k].abs()) / principal;
        w_max = w_max.max(ratio.powf(1.0 / (n - k) as f64));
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
    let max_step = if tau > 0.0 { 0.3 / tau } else { w_max };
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
    // The sⁿ terms' own bounded wiggle, arg(aₙ + bₙe^(−iωτ)), is not a root;
    // nor is the phase of iⁿ itself (n·π/2), counted from arg(C(0)).
    let wiggle = (a[n] + b[n] * Complex64::new(0.0, -w_max * tau).exp()).arg();
    let roots = ((n as f64 * 0.5 * PI - (phase - phase0 - wiggle)) / PI).round();
    Ok(roots.max(0.0) as usize)
}
