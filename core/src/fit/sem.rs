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
//! **In a joint fit** the conditions' residuals have each their own
//! variance (the same remnant against different tilts), so `sem_residual`
//! takes each condition's own σ̂² in a sandwich ([`grouped_covariance`]).
//!
//! [`covariance`] inverts either: JᵀJ is inverted through the SVD of J with
//! unit-norm columns, so that the conditioning test does not depend on the
//! parameters' units; if the scaled J is rank deficient or its condition
//! number exceeds [`MAX_CONDITION_NUMBER`], no SEM is given and the reason
//! says why (never a NaN).

use nalgebra::{DMatrix, DVector};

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
    check_shape(jacobian)?;
    if !(scale.is_finite() && scale >= 0.0) {
        return Err(format!(
            "the residual variance {scale} is not a finite number ≥ 0"
        ));
    }
    let scaled = ScaledSvd::new(jacobian, parameters, false)?;
    let n = scaled.norms.len();
    // (JsᵀJs)⁻¹ = V Σ⁻² Vᵀ; undo the column scaling on both sides.
    let mut p = DMatrix::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            let mut sum = 0.0;
            for k in 0..n {
                sum += scaled.v_t[(k, i)] * scaled.v_t[(k, j)]
                    / (scaled.singular[k] * scaled.singular[k]);
            }
            p[(i, j)] = scale * sum / (scaled.norms[i] * scaled.norms[j]);
        }
    }
    Ok(Covariance::from_matrix(&p))
}

/// The residual covariance of residuals stacked from groups of different
/// variance (a joint fit's conditions: the same remnant noise against
/// different tilts gives each its own coherence, so its own scatter of the
/// weighted log error). `groups` names each group and its number of rows,
/// in the order of the rows of `jacobian` and `residuals`.
///
/// Each group's variance is its own, σ̂_c² = SSE_c/(R_c − t_c), with t_c the
/// leverage its rows take (the trace of the hat matrix J(JᵀJ)⁻¹Jᵀ over
/// them; the t_c add up to n, so the degrees of freedom add up to the
/// pooled R − n), and the covariance of the least-squares estimate under
/// that variance is the sandwich
/// P = (JᵀJ)⁻¹ (Σ_c σ̂_c² J_cᵀJ_c) (JᵀJ)⁻¹ (White 1980; the cost minimised
/// is unchanged). One group is σ̂²(JᵀJ)⁻¹ with σ̂² = SSE/(R − n); groups
/// that share no parameter get each its own fit's covariance.
pub fn grouped_covariance(
    jacobian: &DMatrix<f64>,
    residuals: &DVector<f64>,
    groups: &[(&str, usize)],
    parameters: &[&str],
) -> Result<Covariance, String> {
    check_shape(jacobian)?;
    let rows = jacobian.nrows();
    let counted: usize = groups.iter().map(|g| g.1).sum();
    if counted != rows || residuals.len() != rows {
        return Err(format!(
            "{} residuals and {rows} Jacobian rows in groups of {counted} rows",
            residuals.len()
        ));
    }
    let scaled = ScaledSvd::new(jacobian, parameters, true)?;
    let u = scaled.u.as_ref().ok_or("SVD did not return U")?;
    let n = scaled.norms.len();
    // Each row's residual variance, its group's σ̂_c².
    let mut variance = Vec::with_capacity(rows);
    let mut start = 0;
    for &(name, count) in groups {
        let range = start..start + count;
        start += count;
        // The leverage of the group's rows: Σ_i h_ii, h_ii = Σ_k U_ik².
        let leverage: f64 = range.clone().map(|i| u.row(i).norm_squared()).sum();
        let dof = count as f64 - leverage;
        if dof.is_nan() || dof <= 1e-9 * count as f64 {
            return Err(format!(
                "{name}: its {count} real residuals leave no degrees of freedom (the parameters take {leverage:.3} of them)"
            ));
        }
        let sse: f64 = range.map(|i| residuals[i] * residuals[i]).sum();
        let sigma2 = sse / dof;
        if !sigma2.is_finite() {
            return Err(format!(
                "{name}: the residual variance {sigma2} is not a finite number"
            ));
        }
        variance.extend(std::iter::repeat_n(sigma2, count));
    }
    // Js = U Σ Vᵀ: (JsᵀJs)⁻¹ JsᵀDJs (JsᵀJs)⁻¹ = V Σ⁻¹ (UᵀDU) Σ⁻¹ Vᵀ.
    let mut middle = DMatrix::zeros(n, n);
    for a in 0..n {
        for b in 0..n {
            let sum: f64 = (0..rows).map(|i| u[(i, a)] * variance[i] * u[(i, b)]).sum();
            middle[(a, b)] = sum / (scaled.singular[a] * scaled.singular[b]);
        }
    }
    let v = scaled.v_t.transpose();
    let mut p = &v * middle * &scaled.v_t;
    for i in 0..n {
        for j in 0..n {
            p[(i, j)] /= scaled.norms[i] * scaled.norms[j];
        }
    }
    Ok(Covariance::from_matrix(&p))
}

/// A Jacobian with columns to invert for and at least as many rows.
fn check_shape(jacobian: &DMatrix<f64>) -> Result<(), String> {
    let (rows, n) = jacobian.shape();
    if n == 0 {
        return Err("no free parameters".into());
    }
    if rows < n {
        return Err(format!("{rows} residuals cannot determine {n} parameters"));
    }
    Ok(())
}

/// The SVD of a Jacobian with unit-norm columns, refused (with the reason)
/// where a column is zero or the condition number exceeds
/// [`MAX_CONDITION_NUMBER`].
struct ScaledSvd {
    /// The columns' norms, to undo the scaling.
    norms: Vec<f64>,
    u: Option<DMatrix<f64>>,
    singular: DVector<f64>,
    v_t: DMatrix<f64>,
}

impl ScaledSvd {
    fn new(jacobian: &DMatrix<f64>, parameters: &[&str], with_u: bool) -> Result<Self, String> {
        let n = jacobian.ncols();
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
        let svd = scaled.svd(with_u, true);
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
        Ok(ScaledSvd {
            norms,
            u: svd.u,
            singular: svd.singular_values,
            v_t,
        })
    }
}

impl Covariance {
    /// The SEMs and correlation of a covariance matrix.
    fn from_matrix(p: &DMatrix<f64>) -> Covariance {
        let n = p.nrows();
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
        Covariance { sem, correlation }
    }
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

    #[test]
    fn grouped_covariance_by_hand() {
        // Two groups with a parameter each: group a (rows 1–2, residuals 1, −1)
        // depends on a only, b (rows 3–5, residuals 3, 0, −3) on b only. Each
        // group's leverage is 1, so σ̂_a² = 2/(2 − 1) = 2, σ̂_b² = 18/(3 − 1) = 9,
        // and P = diag(σ̂_a²/2, σ̂_b²/3) = diag(1, 3). (One pooled variance,
        // 20/(5 − 2), would give 5/3 and 10/9 instead.)
        let j = DMatrix::from_row_slice(5, 2, &[1., 0., 1., 0., 0., 1., 0., 1., 0., 1.]);
        let r = DVector::from_row_slice(&[1.0, -1.0, 3.0, 0.0, -3.0]);
        let c = grouped_covariance(&j, &r, &[("a", 2), ("b", 3)], &["a", "b"]).unwrap();
        assert!((c.sem[0] - 1.0).abs() < 1e-14, "{}", c.sem[0]);
        assert!((c.sem[1] - 3f64.sqrt()).abs() < 1e-14, "{}", c.sem[1]);
        assert!(c.correlation[(0, 1)].abs() < 1e-14);
        // One group is the pooled covariance σ̂²(JᵀJ)⁻¹, σ̂² = SSE/(R − n).
        let one = grouped_covariance(&j, &r, &[("all", 5)], &["a", "b"]).unwrap();
        let pooled = covariance(&j, 20.0 / 3.0, &["a", "b"]).unwrap();
        for k in 0..2 {
            assert!((one.sem[k] - pooled.sem[k]).abs() < 1e-14 * pooled.sem[k]);
        }
        // A group its parameter fits exactly has no degrees of freedom left.
        let exact = DMatrix::from_row_slice(3, 2, &[1., 0., 0., 1., 0., 1.]);
        let err = grouped_covariance(
            &exact,
            &DVector::from_row_slice(&[0.0, 1.0, -1.0]),
            &[("a", 1), ("b", 2)],
            &["a", "b"],
        )
        .unwrap_err();
        assert!(
            err.starts_with("a: its 1 real residuals leave no degrees of freedom"),
            "{err}"
        );
    }

    #[test]
    fn grouped_covariance_is_the_sandwich_with_leverage_degrees_of_freedom() {
        // A shared column and a column of group b only, against the sandwich
        // written out with explicit inverses: A = JᵀJ, H = J A⁻¹ Jᵀ,
        // σ̂_c² = Σ_c r²/(R_c − Σ_c H_ii), P = A⁻¹ (Σ_c σ̂_c² J_cᵀJ_c) A⁻¹.
        let j = DMatrix::from_row_slice(
            7,
            2,
            &[
                1.0, 0.0, 2.0, 0.0, 0.5, 0.0, 1.0, 1.0, 1.5, -0.5, 0.2, 2.0, -1.0, 1.0,
            ],
        );
        let r = DVector::from_row_slice(&[0.3, -0.1, 0.2, 1.2, -0.7, 0.4, -0.9]);
        let groups = [("a", 3), ("b", 4)];
        let c = grouped_covariance(&j, &r, &groups, &["s", "b"]).unwrap();
        let a_inv = (j.transpose() * &j).try_inverse().unwrap();
        let hat = &j * &a_inv * j.transpose();
        let mut meat = DMatrix::zeros(2, 2);
        let mut start = 0;
        for (_, count) in groups {
            let rows = j.rows(start, count);
            let leverage: f64 = (start..start + count).map(|i| hat[(i, i)]).sum();
            let sse = r.rows(start, count).norm_squared();
            meat += rows.transpose() * rows * (sse / (count as f64 - leverage));
            start += count;
        }
        let p = &a_inv * meat * &a_inv;
        for k in 0..2 {
            let expected = p[(k, k)].sqrt();
            assert!(
                (c.sem[k] - expected).abs() < 1e-12 * expected,
                "{k}: {} vs {expected}",
                c.sem[k]
            );
        }
        let rho = p[(0, 1)] / (p[(0, 0)] * p[(1, 1)]).sqrt();
        assert!((c.correlation[(0, 1)] - rho).abs() < 1e-12);
    }
}
