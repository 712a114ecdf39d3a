//! A fit of several measured FRFs at once, one per output of a family that
//! predicts more than one (`ic-dual`: sway over support-surface tilt and
//! over visual-scene tilt). The residuals of eq. 4 of every output are
//! stacked into one vector and eq. 5's cost is εᵀε/N over all N points, so
//! a parameter both outputs share (Kp, Kd, τd, …) is estimated from both,
//! and each weight from its own FRF. The rest is the single-FRF fit's: the
//! same set-up, multi-start, stability rule and both SEMs.

use super::residual::LogError;
use super::{
    check_band, check_frf, check_work, invalid, multistart, select_band, setup, uncertainty,
    FitError, FitOptions, FitReport, Fitted, FrfData, FrfPoint, Vaf,
};
use crate::anthropometrics::Body;
use crate::cancel::Cancel;
use crate::error::InputError;
use crate::model::Model;
use serde::{Deserialize, Serialize};

/// One output's part of a fit of several FRFs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutputFit {
    /// The output's identifier ([`crate::model::ModelOutput::id`]).
    pub id: String,
    /// The unit of H (`1`, `rad/(N·m)`).
    pub unit: String,
    /// This output's FRF points in the band.
    pub frequencies_used: usize,
    /// Its share of eq. 5's sum, εᵀε over its points divided by the total N.
    pub cost: f64,
    /// The fitted model's H at every measured frequency of this output.
    pub frf_model: Vec<FrfPoint>,
}

/// The report of a fit of several FRFs: the joint fit (parameters, SEMs,
/// total cost, stability; `frf_model` is output 0's) and each output's part.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutputsFitReport {
    pub fit: FitReport,
    pub outputs: Vec<OutputFit>,
}

/// Fits `model` to one measured FRF per output (`frfs[k]` for
/// `model.outputs()[k]`, each in that output's unit) for the subject `body`.
/// No VAF: the outputs' time series are not given.
pub fn fit_outputs(
    model: &dyn Model,
    body: &Body,
    frfs: &[FrfData],
    options: &FitOptions,
    cancel: &Cancel,
) -> Result<OutputsFitReport, FitError> {
    let outputs = model.outputs();
    if frfs.len() != outputs.len() {
        return Err(invalid(
            "frfs",
            format!(
                "{} FRFs given; model {} predicts {} ({}), one FRF each in that order",
                frfs.len(),
                model.name(),
                outputs.len(),
                outputs.iter().map(|o| o.id).collect::<Vec<_>>().join(", ")
            ),
        ));
    }
    let body = body
        .validated()
        .map_err(|e| invalid("subject", e.to_string()))?;
    check_band(options.band_hz)?;
    check_work(options)?;
    // An FRF's own error, named by its output (`frfs.visual[3].h`).
    let named = |output: &str, e: FitError| {
        let field = e.field().replacen("frf", &format!("frfs.{output}"), 1);
        let reason = e.to_string();
        let reason = reason.split_once(": ").map_or(reason.as_str(), |(_, r)| r);
        invalid(field, reason.to_owned())
    };
    for (data, output) in frfs.iter().zip(outputs) {
        check_frf(data).map_err(|e| named(output.id, e))?;
    }
    let setup = setup::set_up(model, &body, options)?;
    let bands = frfs
        .iter()
        .zip(outputs)
        .map(|(data, output)| {
            select_band(data, options.band_hz, 1).map_err(|e| named(output.id, e))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let total: usize = bands.iter().map(Vec::len).sum();
    if total < setup.free.len() {
        return Err(FitError::BandTooFewFrequencies {
            low_hz: options.band_hz.0,
            high_hz: options.band_hz.1,
            found: total,
            needed: setup.free.len(),
            free: setup.free.len(),
        });
    }
    let problem = LogError::with_outputs(
        model,
        body,
        &bands,
        setup.template.clone(),
        setup.free.clone(),
        &setup.lower,
        &setup.upper,
    );
    if problem.weights.iter().all(|&w| w == 0.0) {
        return Err(FitError::ZeroWeights);
    }
    let optimum =
        multistart::multi_start(&problem, &setup.initial, &setup.template, options, cancel)?;
    let uncertainty = uncertainty::uncertainty(&problem, &optimum.p)?;
    let instability = multistart::instability(&problem, &optimum.p);
    // Each output's share of εᵀε/N, from the stacked residuals at the optimum.
    let (residuals, _) = problem.real_jacobian(&optimum.p);
    let mut shares = vec![0.0; outputs.len()];
    for (k, &output) in problem.outputs.iter().enumerate() {
        shares[output] += residuals[2 * k].powi(2) + residuals[2 * k + 1].powi(2);
    }
    let parts = frfs
        .iter()
        .zip(outputs)
        .enumerate()
        .map(|(k, (data, output))| OutputFit {
            id: output.id.to_owned(),
            unit: output.unit.to_owned(),
            frequencies_used: bands[k].len(),
            cost: shares[k] / total as f64,
            frf_model: data
                .points
                .iter()
                .map(|point| {
                    let h = model.output_response(k, point.f_hz, &optimum.p, &body);
                    FrfPoint {
                        f_hz: point.f_hz,
                        re: h.re,
                        im: h.im,
                    }
                })
                .collect(),
        })
        .collect();
    let fitted = Fitted {
        instability,
        model,
        body,
        data: &frfs[0],
        band_hz: super::reported_band(&frfs[0], options.band_hz),
        frequencies_used: total,
        x: problem.normalised(&optimum.p),
        setup,
        optimum,
        uncertainty,
    };
    let fit = fitted.report(Vaf::not_computed(
        "a fit of several FRFs without their time series: eq. 6 compares time series",
    ));
    Ok(OutputsFitReport {
        fit,
        outputs: parts,
    })
}
