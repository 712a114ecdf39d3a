//! Parameter covariance of the fit, two ways, through one inverter.
//!
//! **Eq. 7 (`sem`, the seed paper's and the report's contract):**
//! P = E·(JᵀJ)⁻¹, SEM = sqrt(diag P), with J the Jacobian of the N-vector ε
//! of eq. 4, i.e. of the moduli |r(f)| (that is what `lsqnonlin` returns
//! when the user function returns ε, as the seed's lab code does), and E is
//! eq. 5's εᵀε/N. ∂|r|/∂p keeps only the component of ∂r/∂p along r, so
//! this J is not the solver's.
//!
//! **Gauss–Newton covariance of the 2N real residuals (`sem_residual`):**
//! P = σ̂²·(JᵣᵀJᵣ)⁻¹ with Jᵣ the Jacobian of (Re r, Im r) (2N × n, the
//! residuals the solver minimises; same sum of squares as εᵀε) and
//! σ̂² = Σ|r|²/(2N − n), the textbook least-squares covariance for
//! independent residuals of equal variance.
//!
//! They differ because eq. 7's J throws away the part of ∂r/∂p orthogonal
//! to r: at the optimum of a noisy fit r points in a random direction, so
//! |r| is insensitive to much of what moves the model, JᵀJ is too small and
//! the SEM too large. On seeded simulated recordings eq. 7 overstates the
//! spread of the estimates 2–4× for Wp, Kp, Kd, τD (25–50× for τF, KF) while the
//! residual SEM is close to the spread; see docs/sem-calibration.md for the
//! table, seeds and noise levels.
//!
//! [`covariance`] inverts either: JᵀJ is inverted through the SVD of J with
//! unit-norm columns, so that the conditioning test does not depend on the
//! parameters' units; if the scaled J is rank deficient or its condition
//! number exceeds [`MAX_CONDITION_NUMBER`], no SEM is given and the reason
//! says why (never a NaN).

use nalgebra::DMatrix;

/// Largest condition number of the column-scaled ε-Jacobian for which a
/// covariance is reported (JᵀJ then has about 1e16: the end of f64 precision).
pub const MAX_CONDITION_NUMBER: f64 = 1e8;

/// SEM per parameter and the correlation matrix, in the Jacobian's column order.
#[derive(Debug, Clone, PartialEq)]
pub struct Covariance {
    pub sem: Vec<f64>,
    pub correlation: DMatrix<f64>,
}

/// P = `scale`·(JᵀJ)⁻¹ for a residual Jacobian `jacobian` (rows × n, one
/// column per entry of `parameters`, which name them in the reasons):
/// eq. 7 with the ε-Jacobian and `scale` = E, or the residual covariance
/// with the (Re r, Im r) Jacobian and `scale` = σ̂².
pub fn covariance(
    jacobian: &DMatrix<f64>,
    scale: f64,
    parameters: &[&str],
) -> Result<Covariance, String> {
    let (rows, n) = jacobian.shape();
    if n == 0 {
        return Err("no free parameters".into());
    }
    if rows < n {
        return Err(format!("{rows} residuals cannot determine {n} parameters"));
    }
    if !(scale.is_finite() && scale >= 0.0) {
        return Err(format!(
            "the residual variance {scale} is not a finite number ≥ 0"
        ));
    }
    let name = |j: usize| parameters.get(j).copied().unwrap_or("?");
    let norms: Vec<f64> = (0..n).map(|j| jacobian.column(j).norm()).collect();
    if let Some(j) = norms.iter().position(|&v| v == 0.0 || !v.is_finite()) {
        return Err(format!(
            "the error does not depend on {} at the optimum (zero Jacobian column): it is not identifiable",
            name(j)
        ));
    }
    let mut scaled = jacobian.clone();
    for (j, &norm) in norms.iter().enumerate() {
        scaled.column_mut(j).scale_mut(1.0 / norm);
    }
    let svd = scaled.svd(false, true);
    let largest = svd.singular_values.max();
    let smallest = svd.singular_values.min();
    if smallest.is_nan() || smallest <= 0.0 || largest / smallest > MAX_CONDITION_NUMBER {
        return Err(format!(
            "JᵀJ is singular or ill-conditioned (condition number of the scaled Jacobian {:.3e} > {:.0e}): parameters not separately identifiable",
            largest / smallest,
            MAX_CONDITION_NUMBER
        ));
    }
    let v_t = svd.v_t.ok_or("SVD did not return V")?;
    // (JsᵀJs)⁻¹ = V Σ⁻² Vᵀ; undo the column scaling on both sides.
    let mut p = DMatrix::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            let mut sum = 0.0;
            for k in 0..n {
                sum +=
                    v_t[(k, i)] * v_t[(k, j)] / (svd.singular_values[k] * svd.singular_values[k]);
            }
            p[(i, j)] = scale * sum / (norms[i] * norms[j]);
        }
    }
    let sem: Vec<f64> = (0..n).map(|i| p[(i, i)].sqrt()).collect();
    let correlation = DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            1.0
        } else if sem[i] > 0.0 && sem[j] > 0.0 {
            p[(i, j)] / (sem[i] * sem[j])
        } else {
            0.0
        }
    });
    Ok(Covariance { sem, correlation })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn covariance_by_hand_and_refusals() {
        // JᵀJ = [[2, 1], [1, 1]] → inverse [[1, −1], [−1, 2]]; E = 0.5:
        // P = [[0.5, −0.5], [−0.5, 1]], SEM = (√0.5, 1), correlation −0.5/√0.5 = −√0.5.
        let j = DMatrix::from_row_slice(3, 2, &[1.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
        let c = covariance(&j, 0.5, &["a", "b"]).unwrap();
        assert!((c.sem[0] - 0.5f64.sqrt()).abs() < 1e-15);
        assert!((c.sem[1] - 1.0).abs() < 1e-15);
        assert!((c.correlation[(0, 1)] + 0.5f64.sqrt()).abs() < 1e-15);
        let dependent = DMatrix::from_row_slice(3, 2, &[1.0, 2.0, 2.0, 4.0, 3.0, 6.0]);
        assert!(covariance(&dependent, 1.0, &["a", "b"])
            .unwrap_err()
            .contains("ill-conditioned"));
        let flat = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 2.0, 0.0]);
        assert_eq!(
            covariance(&flat, 1.0, &["a", "b"]).unwrap_err(),
            "the error does not depend on b at the optimum (zero Jacobian column): it is not identifiable"
        );
        assert!(covariance(&j, f64::NAN, &["a", "b"]).is_err());
    }
}
