//! The uncertainty of a fit at its optimum: E of eq. 5, both covariances of
//! [`super::sem`] (eq. 7 and the residual Gauss–Newton one), their notes and
//! the correlation matrix. A free parameter the error does not depend on at
//! all (τF once Kf is 0) is left out, so that the others keep their SEMs.

use super::report::Correlation;
use super::residual::{self, LogError};
use super::{sem, FitError};

/// The uncertainty at the optimum, per free parameter (in the order of the
/// problem's free parameters).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Uncertainty {
    /// E of eq. 5.
    pub cost: f64,
    /// Eq. 7's SEM per free parameter; None if not computable.
    pub sem: Vec<Option<f64>>,
    /// The residual SEM per free parameter; None if not computable.
    pub sem_residual: Vec<Option<f64>>,
    pub correlation: Option<Correlation>,
    pub sem_note: Option<String>,
    pub sem_residual_note: Option<String>,
}

/// Eq. 5 and both SEMs of `problem` at the full parameter vector `p`.
pub(crate) fn uncertainty(problem: &LogError<'_>, p: &[f64]) -> Result<Uncertainty, FitError> {
    let specs = problem.model.parameters();
    let ids: Vec<&str> = problem.free.iter().map(|&i| specs[i].id).collect();
    let (real_residuals, real_jacobian) = problem.real_jacobian(p);
    uncertainty_at(&real_residuals, &real_jacobian, &ids, None)
}

/// Eq. 5 and both SEMs from the 2N real residuals (Re r₁, Im r₁, …) at the
/// optimum and their Jacobian in physical units (one column per free
/// parameter, named by `ids`): for one FRF, or for the residuals of several
/// stacked, where eq. 5's N counts every condition's frequencies and eq. 7's
/// J is the stacked ε-Jacobian. `conditions` names the stacked conditions
/// and their numbers of real residuals, in order: the residual SEM then
/// takes each condition's own residual variance
/// ([`sem::grouped_covariance`]); None: one variance for all.
pub(crate) fn uncertainty_at(
    real_residuals: &nalgebra::DVector<f64>,
    real_jacobian: &nalgebra::DMatrix<f64>,
    ids: &[&str],
    conditions: Option<&[(&str, usize)]>,
) -> Result<Uncertainty, FitError> {
    let (epsilon, jacobian) = residual::epsilon_jacobian(real_residuals, real_jacobian);
    let cost = epsilon.norm_squared() / epsilon.len() as f64;
    if !cost.is_finite() {
        return Err(FitError::NotFiniteAtOptimum);
    }
    // Free positions of the parameters the error depends on.
    let identifiable: Vec<usize> = (0..ids.len())
        .filter(|&k| {
            let norm = jacobian.column(k).norm();
            norm.is_finite() && norm > 0.0
        })
        .collect();
    let without_effect: Vec<&str> = (0..ids.len())
        .filter(|k| !identifiable.contains(k))
        .map(|k| ids[k])
        .collect();
    let identifiable_ids: Vec<&str> = identifiable.iter().map(|&k| ids[k]).collect();
    let covariance = sem::covariance(
        &jacobian.select_columns(&identifiable),
        cost,
        &identifiable_ids,
    );
    // The residual covariance: σ̂² = SSE/(2N − n) needs 2N > n.
    let dof = real_residuals.len().checked_sub(identifiable.len());
    let residual_covariance = match (dof, conditions) {
        (Some(dof), Some(groups)) if dof > 0 => sem::grouped_covariance(
            &real_jacobian.select_columns(&identifiable),
            real_residuals,
            groups,
            &identifiable_ids,
        ),
        (Some(dof), None) if dof > 0 => sem::covariance(
            &real_jacobian.select_columns(&identifiable),
            real_residuals.norm_squared() / dof as f64,
            &identifiable_ids,
        ),
        _ => Err(format!(
            "{} real residuals leave no degrees of freedom for {} parameters",
            real_residuals.len(),
            identifiable.len()
        )),
    };
    let no_effect_note = (!without_effect.is_empty()).then(|| {
        format!(
            "the error does not depend on {} at the optimum (zero Jacobian column): not identifiable, no SEM; the other parameters' SEMs are computed without it",
            without_effect.join(", ")
        )
    });
    let note = |c: &Result<sem::Covariance, String>| match c {
        Err(reason) => Some(reason.clone()),
        Ok(_) => no_effect_note.clone(),
    };
    // The SEM of each free parameter, None for the unidentifiable ones.
    let per_free = |c: &Result<sem::Covariance, String>| -> Vec<Option<f64>> {
        (0..ids.len())
            .map(|k| match c {
                Ok(c) => identifiable
                    .iter()
                    .position(|&m| m == k)
                    .map(|column| c.sem[column])
                    .filter(|v| v.is_finite()),
                Err(_) => None,
            })
            .collect()
    };
    let correlation = covariance.as_ref().ok().map(|c| Correlation {
        parameters: identifiable_ids.iter().map(|id| id.to_string()).collect(),
        matrix: (0..identifiable.len())
            .map(|a| {
                (0..identifiable.len())
                    .map(|b| c.correlation[(a, b)])
                    .collect()
            })
            .collect(),
    });
    Ok(Uncertainty {
        cost,
        sem: per_free(&covariance),
        sem_residual: per_free(&residual_covariance),
        correlation,
        sem_note: note(&covariance),
        sem_residual_note: note(&residual_covariance),
    })
}
