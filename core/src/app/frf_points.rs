//! FRF points given directly (a published or normative FRF, or one computed
//! elsewhere) fitted with the model: the same subject, fit options, weighted
//! log error (eqs. 4–5), multi-start, stable-optimum rule and SEM (eq. 7) as
//! a recording's fit, without the VAF (eq. 6 compares time series, and
//! points have none). The CLI (`swayid fit --frf`), the HTTP service
//! (`POST /v1/frfs/{id}/fits`) and bindings call this.

use super::analysis::AnalysisError;
use crate::anthropometrics::Subject;
use crate::cancel::Cancel;
use crate::fit::{fit, FitOptions, FitReport};
use crate::frf_points::FrfPoints;
use crate::model::Model;
use crate::quality;

/// `model` fitted to `points` for `subject` (else the points' own subject).
/// `vaf_pct` and `vaf_measured_pct` are null with a `vaf_note`; the
/// warnings are the points' (low coherence, when given) and the fit's.
pub fn fit_frf_points(
    points: &FrfPoints,
    model: &dyn Model,
    subject: Option<&Subject>,
    options: &FitOptions,
    cancel: &Cancel,
) -> Result<FitReport, AnalysisError> {
    let subject = subject
        .or(points.subject.as_ref())
        .ok_or(AnalysisError::NoSubject)?;
    let body = subject.body()?;
    let mut report = fit(model, &body, &points.frf_data(), options, cancel)?;
    report.warnings = quality::fit_warnings(&quality::frf_points_warnings(points), &report, None);
    Ok(report)
}
