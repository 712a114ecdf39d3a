//! Reading a fit report back from its canonical JSON (what the service
//! stores), so that a stored fit can be plotted exactly as it was computed
//! instead of being fitted again. The report's identifiers and units are the
//! model's own `'static` strings, found through the model registry; a
//! document that names an unknown model or parameter is refused.

use super::{Correlation, FitReport, FrfPoint, ParameterEstimate, ParameterTable};
use crate::anthropometrics::Body;
use crate::model::{model_by_name, Model};
use serde::Deserialize;
use std::collections::BTreeMap;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReportJsonError {
    #[error(transparent)]
    Model(#[from] crate::model::UnknownModel),
    #[error("parameters: {id:?} is not a parameter of model {model}")]
    UnknownParameter { model: &'static str, id: String },
    #[error("parameters: {id:?} of model {model} is missing")]
    MissingParameter {
        model: &'static str,
        id: &'static str,
    },
}

/// The report as written, with owned strings.
#[derive(Deserialize)]
struct ReportDocument {
    model: String,
    subject: Body,
    parameters: BTreeMap<String, ParameterDocument>,
    correlation: Option<CorrelationDocument>,
    sem_note: Option<String>,
    sem_residual_note: Option<String>,
    cost: f64,
    vaf_pct: Option<f64>,
    band_hz: [f64; 2],
    frequencies_used: usize,
    starts: usize,
    best_start: usize,
    iterations: u64,
    evaluations: u64,
    jacobian_evaluations: u64,
    termination: String,
    frf_model: Vec<FrfPoint>,
    /// Absent from fits stored before the quality checks.
    #[serde(default)]
    warnings: Vec<crate::quality::Warning>,
}

#[derive(Deserialize)]
struct ParameterDocument {
    value: f64,
    sem: Option<f64>,
    rel_sem: Option<f64>,
    sem_residual: Option<f64>,
    rel_sem_residual: Option<f64>,
    at_bound: bool,
    fixed: bool,
    lower: f64,
    upper: f64,
}

#[derive(Deserialize)]
struct CorrelationDocument {
    parameters: Vec<String>,
    matrix: Vec<Vec<f64>>,
}

fn parameter_id(model: &dyn Model, id: &str) -> Result<&'static str, ReportJsonError> {
    model
        .parameters()
        .iter()
        .find(|p| p.id == id)
        .map(|p| p.id)
        .ok_or_else(|| ReportJsonError::UnknownParameter {
            model: model.name(),
            id: id.to_string(),
        })
}

impl TryFrom<ReportDocument> for FitReport {
    type Error = ReportJsonError;

    fn try_from(mut doc: ReportDocument) -> Result<Self, ReportJsonError> {
        let model = model_by_name(&doc.model)?;
        if let Some(id) = doc
            .parameters
            .keys()
            .find(|id| model.parameter_index(id).is_none())
        {
            return Err(ReportJsonError::UnknownParameter {
                model: model.name(),
                id: id.clone(),
            });
        }
        // Model order, as the fit writes them.
        let parameters = model
            .parameters()
            .iter()
            .map(|spec| {
                let p =
                    doc.parameters
                        .remove(spec.id)
                        .ok_or(ReportJsonError::MissingParameter {
                            model: model.name(),
                            id: spec.id,
                        })?;
                Ok(ParameterEstimate {
                    id: spec.id,
                    value: p.value,
                    sem: p.sem,
                    rel_sem: p.rel_sem,
                    sem_residual: p.sem_residual,
                    rel_sem_residual: p.rel_sem_residual,
                    unit: spec.unit,
                    at_bound: p.at_bound,
                    fixed: p.fixed,
                    lower: p.lower,
                    upper: p.upper,
                })
            })
            .collect::<Result<Vec<_>, ReportJsonError>>()?;
        let correlation = doc
            .correlation
            .map(|c| {
                Ok::<_, ReportJsonError>(Correlation {
                    parameters: c
                        .parameters
                        .iter()
                        .map(|id| parameter_id(model, id))
                        .collect::<Result<_, _>>()?,
                    matrix: c.matrix,
                })
            })
            .transpose()?;
        Ok(FitReport {
            model: model.name(),
            subject: doc.subject,
            parameters: ParameterTable(parameters),
            correlation,
            sem_note: doc.sem_note,
            sem_residual_note: doc.sem_residual_note,
            cost: doc.cost,
            vaf_pct: doc.vaf_pct,
            band_hz: doc.band_hz,
            frequencies_used: doc.frequencies_used,
            starts: doc.starts,
            best_start: doc.best_start,
            iterations: doc.iterations,
            evaluations: doc.evaluations,
            jacobian_evaluations: doc.jacobian_evaluations,
            termination: doc.termination,
            frf_model: doc.frf_model,
            warnings: doc.warnings,
        })
    }
}

impl<'de> Deserialize<'de> for FitReport {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let document = ReportDocument::deserialize(deserializer)?;
        FitReport::try_from(document).map_err(serde::de::Error::custom)
    }
}
