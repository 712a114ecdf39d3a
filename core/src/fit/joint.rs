//! A joint fit of one model family to several FRFs of one subject, one per
//! condition (stimulus amplitude, sensory condition), with some parameters
//! shared by every condition and others estimated per condition, as Peterka
//! (2002) and the sensory-reweighting studies after it fit one subject across
//! amplitudes: the body and the controller stay, the sensory weight moves.
//!
//! The problem is the single fit's (eqs. 4–5) summed over the conditions:
//! the coherence- and frequency-weighted complex log errors of every
//! condition, stacked into one residual vector, minimised by the same
//! bounded Levenberg–Marquardt solver from the same multi-start design
//! ([`super::multistart`], [`super::solver`]). The cost is eq. 5 over the
//! stacked vector, E = εᵀε/N with N every condition's frequencies, so each
//! frequency of each condition weighs the same (conditions on the same
//! stimulus have the same N, and then E is the mean of their eq. 5 costs).
//! The SEMs are eq. 7 and the residual covariance with the stacked
//! Jacobian ([`super::uncertainty`]): a shared parameter's column gathers
//! every condition's sensitivity, a per-condition parameter's column is
//! zero outside its condition. The residual SEM takes each condition's own
//! residual variance ([`super::sem::grouped_covariance`]): the same remnant
//! against a smaller tilt gives a lower coherence and a larger scatter of
//! the weighted log error, so one variance pooled over the conditions is
//! too small for the low-amplitude ones and too large for the others.
//! [`fit_joint_weighted`] can take eq. 4's coherence at the model instead
//! of as measured ([`CoherenceWeights`]), an option outside the paper's cost. Parameters are normalised as in a single fit
//! (one [0, 1] coordinate per free value), over the same bounds in every
//! condition (one subject, one set of bounds).
//!
//! The stable-optimum rule asks every condition's closed loop to be stable;
//! VAF, stability and warnings are given per condition as a single fit
//! gives them.

use super::joint_report::{ConditionFit, JointFitReport, PerCondition};
use super::multistart::{self, SearchProblem};
use super::report::{FrfPoint, ParameterEstimate, ParameterTable};
use super::residual::{self, LogError};
use super::{
    check_band, check_frf, check_work, model_vaf, reported_band, select_band, setup, uncertainty,
    CycleAverage, FitError, FitOptions, FrfData, Vaf,
};
use crate::anthropometrics::Body;
use crate::cancel::Cancel;
use crate::error::InputError;
use crate::limits::{self, LimitError, MAX_JOINT_MEMBERS};
use crate::model::Model;
use crate::quality::{self, Warning};
use argmin::core::{Error, Jacobian, Operator};
use nalgebra::{DMatrix, DVector};
use std::borrow::Cow;
use std::cell::RefCell;

/// One condition of a joint fit: its FRF and what a single fit of it would
/// also be given.
#[derive(Debug, Clone, Copy)]
pub struct JointCondition<'a> {
    /// The condition's name (unique within the fit).
    pub name: &'a str,
    pub data: &'a FrfData,
    /// The cycle-averaged series the FRF was computed from (recordings and
    /// groups), for the VAF; None for an FRF given on its own.
    pub cycle: Option<&'a CycleAverage>,
    /// The band this condition is fitted over, Hz, when the caller chose
    /// its points by harmonic (as [`crate::app::analysis`] does); None: the
    /// options' band.
    pub band_hz: Option<(f64, f64)>,
    /// The quality checks of the FRF, reported before the fit's own.
    pub inherited_warnings: &'a [Warning],
    /// The sample rate of the recording, for the band-above-Nyquist check.
    pub sample_rate_hz: Option<f64>,
}

impl<'a> JointCondition<'a> {
    /// A condition of FRF points only: no VAF, the options' band.
    pub fn frf(name: &'a str, data: &'a FrfData) -> Self {
        JointCondition {
            name,
            data,
            cycle: None,
            band_hz: None,
            inherited_warnings: &[],
            sample_rate_hz: None,
        }
    }
}

/// Everything that can be wrong with a joint fit, named by the field of the
/// joint request (`members[k]…`, `per_condition[k]`, or the fit options').
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum JointFitError {
    /// The fit options (`band_hz`, `starts`, `fixed`, …) or the search.
    #[error(transparent)]
    Fit(#[from] FitError),
    /// Condition `index`'s FRF or band; the message names the field inside it.
    #[error("members[{index}].{error}")]
    Member { index: usize, error: FitError },
    #[error("{0}")]
    Limit(#[from] LimitError),
    #[error("members: a joint fit needs at least one condition")]
    NoConditions,
    #[error("members[{index}].condition: {reason}")]
    ConditionName { index: usize, reason: String },
    #[error("per_condition[{index}]: {reason}")]
    PerCondition { index: usize, reason: String },
}

impl InputError for JointFitError {
    fn field(&self) -> Cow<'_, str> {
        match self {
            JointFitError::Fit(e) => e.field(),
            JointFitError::Member { index, error } => {
                format!("members[{index}].{}", error.field()).into()
            }
            JointFitError::Limit(e) => e.field(),
            JointFitError::NoConditions => "members".into(),
            JointFitError::ConditionName { index, .. } => {
                format!("members[{index}].condition").into()
            }
            JointFitError::PerCondition { index, .. } => format!("per_condition[{index}]").into(),
        }
    }
}

impl JointFitError {
    /// The work was stopped by its [`Cancel`], not refused.
    pub fn is_cancelled(&self) -> bool {
        matches!(self, JointFitError::Fit(e) if e.is_cancelled())
    }
}

/// Checks the conditions' names: each non-empty, within the label bound,
/// none twice.
pub fn check_condition_names<'a>(
    names: impl IntoIterator<Item = &'a str>,
) -> Result<(), JointFitError> {
    let names: Vec<&str> = names.into_iter().collect();
    if names.is_empty() {
        return Err(JointFitError::NoConditions);
    }
    limits::check_count("members", names.len(), MAX_JOINT_MEMBERS)?;
    for (index, name) in names.iter().enumerate() {
        limits::check_label(&format!("members[{index}].condition"), name)?;
        if name.trim().is_empty() {
            return Err(JointFitError::ConditionName {
                index,
                reason: "empty; name each condition (e.g. \"1deg\", \"eyes-closed\")".into(),
            });
        }
        if let Some(first) = names[..index].iter().position(|other| other == name) {
            return Err(JointFitError::ConditionName {
                index,
                reason: format!(
                    "{name:?} is already the condition of members[{first}]; each member is one condition (average the trials of one condition as a group first)"
                ),
            });
        }
    }
    Ok(())
}

/// Which parameters are per condition (true) rather than shared, by model
/// index: `per_condition` as given, else the model's default; a fixed
/// parameter is the same everywhere and cannot be per condition.
fn resolve_sharing(
    model: &dyn Model,
    per_condition: Option<&[String]>,
    options: &FitOptions,
) -> Result<Vec<bool>, JointFitError> {
    let specs = model.parameters();
    let mut flags = vec![false; specs.len()];
    let given: Vec<String> = match per_condition {
        Some(ids) => ids.to_vec(),
        None => model
            .per_condition_default()
            .iter()
            .map(|id| id.to_string())
            .filter(|id| !options.fixed.contains_key(id))
            .collect(),
    };
    for (index, id) in given.iter().enumerate() {
        let Some(i) = model.parameter_index(id) else {
            let allowed: Vec<&str> = specs.iter().map(|s| s.id).collect();
            return Err(JointFitError::PerCondition {
                index,
                reason: format!(
                    "{id:?} is not a parameter of model {}; allowed: {}",
                    model.name(),
                    allowed.join(", ")
                ),
            });
        };
        if flags[i] {
            return Err(JointFitError::PerCondition {
                index,
                reason: format!("{id} is listed twice"),
            });
        }
        if options.fixed.contains_key(id) {
            return Err(JointFitError::PerCondition {
                index,
                reason: format!(
                    "{id} is fixed (fixed.{id}): a fixed value is the same in every condition, so it cannot also be per condition"
                ),
            });
        }
        flags[i] = true;
    }
    Ok(flags)
}

/// The stacked log errors of every condition, in normalised coordinates:
/// one per shared free parameter, then… in model order, each per-condition
/// free parameter once per condition (condition order).
#[derive(Clone)]
struct JointLogError<'a> {
    /// Each condition's own log error (free parameters: the model's free
    /// ones; its full parameter vector is the condition's slice of p).
    conditions: Vec<LogError<'a>>,
    names: Vec<&'a str>,
    /// Parameters per condition (the model's count).
    n: usize,
    /// Per joint coordinate: the model parameter and its condition (None:
    /// shared by all).
    coordinates: Vec<(usize, Option<usize>)>,
    /// Per condition, per free position of its log error: the joint coordinate.
    columns: Vec<Vec<usize>>,
    rows: usize,
    /// As in [`LogError`]: the Jacobian computed with the last residuals.
    last_linearisation: RefCell<Option<(DVector<f64>, DMatrix<f64>)>>,
}

impl<'a> JointLogError<'a> {
    fn new(conditions: Vec<LogError<'a>>, names: Vec<&'a str>, per_condition: &[bool]) -> Self {
        let free = conditions[0].free.clone();
        let n = conditions[0].template.len();
        let mut coordinates = Vec::new();
        for &i in &free {
            if per_condition[i] {
                coordinates.extend((0..conditions.len()).map(|c| (i, Some(c))));
            } else {
                coordinates.push((i, None));
            }
        }
        let columns = (0..conditions.len())
            .map(|c| {
                free.iter()
                    .map(|&i| {
                        coordinates
                            .iter()
                            .position(|&(j, cond)| j == i && cond.is_none_or(|d| d == c))
                            .unwrap_or(0)
                    })
                    .collect()
            })
            .collect();
        let rows = conditions.iter().map(|c| 2 * c.frequencies_hz.len()).sum();
        JointLogError {
            conditions,
            names,
            n,
            coordinates,
            columns,
            rows,
            last_linearisation: RefCell::new(None),
        }
    }

    fn slice<'p>(&self, p: &'p [f64], c: usize) -> &'p [f64] {
        &p[c * self.n..(c + 1) * self.n]
    }

    /// The stacked residuals and Jacobian at the full vector p (every
    /// condition's parameters, condition after condition), in normalised
    /// coordinates or, with `physical`, in the parameters' units.
    fn linearise(&self, p: &[f64], physical: bool) -> (DVector<f64>, DMatrix<f64>) {
        let mut residuals = DVector::zeros(self.rows);
        let mut jacobian = DMatrix::zeros(self.rows, self.coordinates.len());
        let mut offset = 0;
        for (c, problem) in self.conditions.iter().enumerate() {
            let scale = if physical {
                vec![1.0; problem.free.len()]
            } else {
                problem.span.clone()
            };
            let (r, j) = problem.linearise(self.slice(p, c), &scale);
            residuals.rows_mut(offset, r.len()).copy_from(&r);
            for (k, &column) in self.columns[c].iter().enumerate() {
                jacobian
                    .view_mut((offset, column), (r.len(), 1))
                    .copy_from(&j.column(k));
            }
            offset += r.len();
        }
        (residuals, jacobian)
    }

    /// Condition `c`'s closed-loop stability at p.
    fn condition_instability(&self, p: &[f64], c: usize) -> Option<String> {
        multistart::instability(&self.conditions[c], self.slice(p, c))
    }
}

impl SearchProblem for JointLogError<'_> {
    fn dimension(&self) -> usize {
        self.coordinates.len()
    }

    fn parameters(&self, x: &[f64]) -> Vec<f64> {
        let mut p = Vec::with_capacity(self.n * self.conditions.len());
        for (c, problem) in self.conditions.iter().enumerate() {
            let own: Vec<f64> = self.columns[c].iter().map(|&k| x[k]).collect();
            p.extend(problem.parameters(&own));
        }
        p
    }

    fn normalised(&self, p: &[f64]) -> Vec<f64> {
        let problem = &self.conditions[0];
        self.coordinates
            .iter()
            .map(|&(i, condition)| {
                let k = problem.free.iter().position(|&j| j == i).unwrap_or(0);
                let c = condition.unwrap_or(0);
                (p[c * self.n + i] - problem.lower[k]) / problem.span[k]
            })
            .collect()
    }

    fn instability(&self, p: &[f64]) -> Option<String> {
        let unstable: Vec<String> = (0..self.conditions.len())
            .filter_map(|c| {
                self.condition_instability(p, c)
                    .map(|reason| format!("condition {:?}: {reason}", self.names[c]))
            })
            .collect();
        (!unstable.is_empty()).then(|| unstable.join("; "))
    }
}

impl Operator for JointLogError<'_> {
    type Param = DVector<f64>;
    type Output = DVector<f64>;

    fn apply(&self, x: &DVector<f64>) -> Result<DVector<f64>, Error> {
        let (residuals, jacobian) = self.linearise(&self.parameters(x.as_slice()), false);
        *self.last_linearisation.borrow_mut() = Some((x.clone(), jacobian));
        Ok(residuals)
    }
}

impl Jacobian for JointLogError<'_> {
    type Param = DVector<f64>;
    type Jacobian = DMatrix<f64>;

    fn jacobian(&self, x: &DVector<f64>) -> Result<DMatrix<f64>, Error> {
        match self.last_linearisation.borrow_mut().take() {
            Some((at, jacobian)) if at.as_slice() == x.as_slice() => Ok(jacobian),
            _ => Ok(self.linearise(&self.parameters(x.as_slice()), false).1),
        }
    }
}

/// The coherence in eq. 4's weights.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CoherenceWeights {
    /// As measured (eq. 2 of the same cycles): the paper's cost, the default.
    #[default]
    Measured,
    /// At the model: the fit with measured coherence, then one more search
    /// from its optimum with each point's coherence γ_m² = |H_m|²/(|H_m|² + q̂)
    /// at that optimum's model (q̂ = |H|²(1 − γ²)/γ², the point's
    /// noise-to-stimulus ratio). Weights no longer correlated with the
    /// point's error: this removes the upward gain bias of low-coherence
    /// conditions (docs/joint-fit.md). The cost and SEMs reported are those
    /// of the reweighted problem.
    AtModel,
}

/// Fits `model` jointly to the FRFs of `conditions` (one subject, `body`):
/// the parameters in `per_condition` (None: the model's
/// [`Model::per_condition_default`]) once per condition, the others once
/// for all, with `options`' band, starts, bounds, initial and fixed values
/// applying to every condition; eq. 4's weights with the measured coherence.
pub fn fit_joint(
    model: &dyn Model,
    body: &Body,
    conditions: &[JointCondition<'_>],
    per_condition: Option<&[String]>,
    options: &FitOptions,
    cancel: &Cancel,
) -> Result<JointFitReport, JointFitError> {
    fit_joint_weighted(
        model,
        body,
        conditions,
        per_condition,
        options,
        CoherenceWeights::Measured,
        cancel,
    )
}

/// [`fit_joint`] with the coherence of eq. 4's weights chosen by `weights`.
pub fn fit_joint_weighted(
    model: &dyn Model,
    body: &Body,
    conditions: &[JointCondition<'_>],
    per_condition: Option<&[String]>,
    options: &FitOptions,
    weights: CoherenceWeights,
    cancel: &Cancel,
) -> Result<JointFitReport, JointFitError> {
    let body = body
        .validated()
        .map_err(|e| super::invalid("subject", e.to_string()))?;
    check_condition_names(conditions.iter().map(|c| c.name))?;
    check_band(options.band_hz)?;
    check_work(options)?;
    let member = |index: usize| move |error: FitError| JointFitError::Member { index, error };
    for (index, condition) in conditions.iter().enumerate() {
        check_frf(condition.data).map_err(member(index))?;
        if let Some(band) = condition.band_hz {
            check_band(band).map_err(member(index))?;
        }
    }
    let setup = setup::set_up(model, &body, options)?;
    let sharing = resolve_sharing(model, per_condition, options)?;
    let mut problems = Vec::with_capacity(conditions.len());
    for (index, condition) in conditions.iter().enumerate() {
        let band = condition.band_hz.unwrap_or(options.band_hz);
        let in_band = select_band(condition.data, band, setup.free.len()).map_err(member(index))?;
        let problem = LogError::new(
            model,
            body,
            &in_band,
            setup.template.clone(),
            setup.free.clone(),
            &setup.lower,
            &setup.upper,
        );
        if problem.weights.iter().all(|&w| w == 0.0) {
            return Err(member(index)(FitError::ZeroWeights));
        }
        problems.push(problem);
    }
    let names: Vec<&str> = conditions.iter().map(|c| c.name).collect();
    let problem = JointLogError::new(problems, names.clone(), &sharing);
    let repeated = |v: &[f64]| v.repeat(conditions.len());
    let optimum = multistart::multi_start(
        &problem,
        &repeated(&setup.initial),
        &repeated(&setup.template),
        options,
        cancel,
    )?;
    let (problem, optimum) = match weights {
        CoherenceWeights::Measured => (problem, optimum),
        CoherenceWeights::AtModel => {
            let reweighted = JointLogError::new(
                problem
                    .conditions
                    .iter()
                    .enumerate()
                    .map(|(c, own)| own.with_coherence_at_model(problem.slice(&optimum.p, c)))
                    .collect(),
                names.clone(),
                &sharing,
            );
            // One search from the first optimum: the weights move the
            // optimum by a fraction of its SEM, not to another basin.
            let again = FitOptions {
                starts: 1,
                ..options.clone()
            };
            let second = multistart::multi_start(
                &reweighted,
                &optimum.p,
                &repeated(&setup.template),
                &again,
                cancel,
            )?;
            let optimum = multistart::Optimum {
                iterations: optimum.iterations + second.iterations,
                evaluations: optimum.evaluations + second.evaluations,
                jacobian_evaluations: optimum.jacobian_evaluations + second.jacobian_evaluations,
                termination: second.termination,
                p: second.p,
                ..optimum
            };
            (reweighted, optimum)
        }
    };
    let p = &optimum.p;
    let specs = model.parameters();
    let ids: Vec<String> = problem
        .coordinates
        .iter()
        .map(|&(i, condition)| match condition {
            Some(c) => format!("per_condition.{}.{}", names[c], specs[i].id),
            None => specs[i].id.to_string(),
        })
        .collect();
    let id_refs: Vec<&str> = ids.iter().map(String::as_str).collect();
    let (real_residuals, real_jacobian) = problem.linearise(p, true);
    // Each condition's own residual variance: the same remnant against
    // different tilts gives each condition its own coherence and so its own
    // scatter of the weighted log error.
    let rows: Vec<(&str, usize)> = names
        .iter()
        .zip(&problem.conditions)
        .map(|(name, c)| (*name, 2 * c.frequencies_hz.len()))
        .collect();
    let uncertainty =
        uncertainty::uncertainty_at(&real_residuals, &real_jacobian, &id_refs, Some(&rows))?;
    let x = problem.normalised(p);

    let estimate = |i: usize, c: usize| {
        let k = problem
            .coordinates
            .iter()
            .position(|&(j, cond)| j == i && cond.is_none_or(|d| d == c));
        let value = p[c * problem.n + i];
        let sem = k.and_then(|k| uncertainty.sem[k]);
        let sem_residual = k.and_then(|k| uncertainty.sem_residual[k]);
        let relative = |s: Option<f64>| s.filter(|_| value != 0.0).map(|s| s / value.abs());
        ParameterEstimate {
            id: specs[i].id.to_owned(),
            value,
            sem,
            rel_sem: relative(sem),
            sem_residual,
            rel_sem_residual: relative(sem_residual),
            unit: specs[i].unit.to_owned(),
            at_bound: k.is_some_and(|k| x[k] <= 1e-9 || x[k] >= 1.0 - 1e-9),
            fixed: setup.fixed[i],
            lower: setup.lower[i],
            upper: setup.upper[i],
        }
    };
    let parameters = ParameterTable(
        (0..specs.len())
            .filter(|&i| !sharing[i])
            .map(|i| estimate(i, 0))
            .collect(),
    );
    let per_condition = PerCondition(
        names
            .iter()
            .enumerate()
            .map(|(c, name)| {
                let table = (0..specs.len())
                    .filter(|&i| sharing[i])
                    .map(|i| estimate(i, c))
                    .collect();
                (name.to_string(), ParameterTable(table))
            })
            .collect(),
    );

    let mut condition_fits = Vec::with_capacity(conditions.len());
    for (c, condition) in conditions.iter().enumerate() {
        let own = problem.slice(p, c);
        let instability = problem.condition_instability(p, c);
        let (residuals, _) = problem.conditions[c].real_jacobian(own);
        let (epsilon, _) =
            residual::epsilon_jacobian(&residuals, &DMatrix::zeros(residuals.len(), 0));
        let vaf = match (condition.cycle, &instability, options.allow_unstable) {
            (None, _, _) => Vaf::not_computed(
                "no cycle-averaged time series (the FRF was given on its own): eq. 6 compares time series",
            ),
            (Some(_), Some(reason), false) => Vaf::not_computed(format!(
                "the loop of this condition is unstable ({reason}): it has no periodic steady state, so eq. 6 is undefined"
            )),
            (Some(cycle), _, _) => {
                model_vaf(model, &body, own, cycle).map_err(member(c))?
            }
        };
        let band = condition_band(condition, options.band_hz);
        condition_fits.push(ConditionFit {
            condition: condition.name.to_string(),
            cost: epsilon.norm_squared() / epsilon.len() as f64,
            band_hz: [band.0, band.1],
            frequencies_used: problem.conditions[c].frequencies_hz.len(),
            stable: instability.is_none(),
            stability_note: instability,
            vaf_pct: vaf.pct,
            vaf_measured_pct: vaf.measured_pct,
            vaf_note: vaf.note,
            frf_model: condition
                .data
                .points
                .iter()
                .map(|point| {
                    let h = model.frequency_response(point.f_hz, own, &body);
                    FrfPoint {
                        f_hz: point.f_hz,
                        re: h.re,
                        im: h.im,
                    }
                })
                .collect(),
            warnings: Vec::new(),
        });
    }
    let mut report = JointFitReport {
        model: model.name().to_owned(),
        subject: body,
        conditions: names.iter().map(|n| n.to_string()).collect(),
        per_condition_parameters: (0..specs.len())
            .filter(|&i| sharing[i])
            .map(|i| specs[i].id.to_string())
            .collect(),
        parameters,
        per_condition,
        correlation: uncertainty.correlation,
        sem_note: uncertainty.sem_note,
        sem_residual_note: uncertainty.sem_residual_note,
        cost: uncertainty.cost,
        stable: condition_fits.iter().all(|c| c.stable),
        frequencies_used: condition_fits.iter().map(|c| c.frequencies_used).sum(),
        starts: optimum.starts_run,
        best_start: optimum.best_start,
        iterations: optimum.iterations,
        evaluations: optimum.evaluations,
        jacobian_evaluations: optimum.jacobian_evaluations,
        termination: optimum.termination,
        condition_fits,
    };
    for (c, condition) in conditions.iter().enumerate() {
        if let Some(single) = report.condition_report(c) {
            report.condition_fits[c].warnings = quality::fit_warnings(
                condition.inherited_warnings,
                &single,
                condition.sample_rate_hz,
            );
        }
    }
    Ok(report)
}

/// The band of a condition as its report states it, by the single fit's
/// rules: as asked, except that a low end below the condition's lowest
/// point (the default 0) is stated as the first point fitted.
fn condition_band(condition: &JointCondition<'_>, asked: (f64, f64)) -> (f64, f64) {
    match condition.band_hz {
        Some(used) => (asked.0.max(used.0.min(asked.1)), asked.1),
        None => reported_band(condition.data, asked),
    }
}

#[cfg(test)]
#[path = "joint_tests.rs"]
mod tests;
