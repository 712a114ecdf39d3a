//! Fitting a model family to a measured FRF, as the seed paper does (eqs.
//! 4–7): minimise E = εᵀε/N of the coherence- and frequency-weighted complex
//! log error over a band (the lowest excited harmonic to 2.05 Hz by
//! default) within bounds, from a
//! deterministic set of starts, and report every parameter with its SEM
//! (eq. 7), the correlation matrix and the VAF (eq. 6).
//!
//! The same input always gives the same output bit for bit: the starts are a
//! fixed design, the starts run one after another, and ties between equally
//! good optima go to the earliest start.

use crate::anthropometrics::Body;
use crate::model::Model;
use argmin::core::{Executor, State};
use nalgebra::DVector;
use num_complex::Complex64;
use serde::ser::SerializeMap;
use serde::{Serialize, Serializer};
use std::collections::BTreeMap;

pub mod report_json;
pub mod residual;
pub mod sem;
pub mod solver;
pub mod starts;
pub mod vaf;

use residual::LogError;
use solver::BoundedLevenbergMarquardt;

/// One point of a measured FRF.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrfSample {
    pub f_hz: f64,
    /// BS/SS at f (unitless).
    pub h: Complex64,
    /// Squared coherence γ² at f, in [0, 1].
    pub coherence: f64,
}

/// A measured FRF, usually at the excited (odd) harmonics.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FrfData {
    pub points: Vec<FrfSample>,
}

/// One period of the cycle-averaged stimulus and response (radians), for the
/// VAF: the spectral analysis produces it alongside the FRF.
pub use crate::spectral::CycleAverage;

impl FrfData {
    /// The points of a nonparametric FRF, as the fit reads them.
    pub fn from_frf(frf: &crate::spectral::Frf) -> FrfData {
        FrfData::from_points(&frf.frequencies)
    }

    /// FRF points (of one recording, or a group's mean), as the fit reads them.
    pub fn from_points<'a>(
        points: impl IntoIterator<Item = &'a crate::spectral::FrfPoint>,
    ) -> FrfData {
        FrfData {
            points: points
                .into_iter()
                .map(|p| FrfSample {
                    f_hz: p.f_hz,
                    h: p.h(),
                    coherence: p.coherence,
                })
                .collect(),
        }
    }
}

/// Default frequency band of the fit, Hz: from the lowest excited harmonic
/// (a band starting at 0 holds every FRF point, which all lie on excited
/// harmonics) to the seed paper's 2.05 Hz. For the seed paper's 80-state PRTS
/// (20 s period) this is its 0.05–2.05 Hz; for a 242-state one (60.5 s) it
/// keeps the harmonics at 0.0165 and 0.0496 Hz that 0.05 Hz would drop.
pub const DEFAULT_BAND_HZ: (f64, f64) = (0.0, 2.05);
/// Default number of starts: the literature defaults plus 11 Halton points.
pub const DEFAULT_STARTS: usize = 12;
/// Default iteration limit of each start.
pub const DEFAULT_MAX_ITERATIONS: u64 = 200;

/// How to fit. Parameter maps are keyed by identifier (`Kp`, `tau_d`, …);
/// values in the parameter's unit. As JSON every field is optional:
/// `{"band_hz": [0, 2.05], "starts": 12, "max_iterations": 200,
/// "fixed": {"Kf": 0}, "bounds": {"Kp": [300, 3000]}, "initial": {"tau_d": 0.12}}`.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FitOptions {
    /// Inclusive frequency band, Hz.
    pub band_hz: (f64, f64),
    /// Number of starts (≥ 1): the first is the initial values, the rest a
    /// Halton design over the bounds.
    pub starts: usize,
    pub max_iterations: u64,
    /// Parameters held at a value instead of estimated.
    pub fixed: BTreeMap<String, f64>,
    /// Bounds (lower, upper) replacing the defaults.
    pub bounds: BTreeMap<String, (f64, f64)>,
    /// Initial values replacing the defaults (first start).
    pub initial: BTreeMap<String, f64>,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            band_hz: DEFAULT_BAND_HZ,
            starts: DEFAULT_STARTS,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            fixed: BTreeMap::new(),
            bounds: BTreeMap::new(),
            initial: BTreeMap::new(),
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    #[error("{field}: {reason}")]
    Invalid { field: String, reason: String },
    #[error("{field}: {id:?} is not a parameter of model {model}; allowed: {allowed}")]
    UnknownParameter {
        field: &'static str,
        id: String,
        model: &'static str,
        allowed: String,
    },
    #[error("fit: {0}")]
    Solver(String),
}

impl crate::error::InputError for FitError {
    /// The offending field of the request (`band_hz`, `bounds.Kp`, …).
    fn field(&self) -> std::borrow::Cow<'_, str> {
        match self {
            FitError::Invalid { field, .. } => field.as_str().into(),
            FitError::UnknownParameter { field, id, .. } => format!("{field}.{id}").into(),
            FitError::Solver(_) => "fit".into(),
        }
    }
}

fn invalid(field: impl Into<String>, reason: impl Into<String>) -> FitError {
    FitError::Invalid {
        field: field.into(),
        reason: reason.into(),
    }
}

/// A parameter in the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParameterEstimate {
    #[serde(skip)]
    pub id: &'static str,
    pub value: f64,
    /// Standard error (eq. 7), in `unit`; null if fixed or not computable.
    pub sem: Option<f64>,
    /// sem / |value|; null when either is unavailable or value is 0.
    pub rel_sem: Option<f64>,
    /// Gauss–Newton standard error of the 2N real residuals, σ̂²(JᵣᵀJᵣ)⁻¹
    /// with σ̂² = SSE/(2N − n), in `unit`; null if fixed or not computable.
    /// Not part of the seed paper; better calibrated than eq. 7 on simulated
    /// recordings (docs/sem-calibration.md; [`sem`] explains both).
    pub sem_residual: Option<f64>,
    /// sem_residual / |value|.
    pub rel_sem_residual: Option<f64>,
    pub unit: &'static str,
    /// The estimate lies on its lower or upper bound.
    pub at_bound: bool,
    pub fixed: bool,
    pub lower: f64,
    pub upper: f64,
}

/// Parameters in model order, serialised as a map keyed by identifier.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterTable(pub Vec<ParameterEstimate>);

impl Serialize for ParameterTable {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for estimate in &self.0 {
            map.serialize_entry(estimate.id, estimate)?;
        }
        map.end()
    }
}

/// Correlation matrix of the estimated (non-fixed) parameters.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Correlation {
    pub parameters: Vec<&'static str>,
    pub matrix: Vec<Vec<f64>>,
}

/// The model FRF at one measured frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct FrfPoint {
    pub f_hz: f64,
    pub re: f64,
    pub im: f64,
}

/// The fit result: the JSON contract of CLI and API. It reads back from
/// that JSON ([`report_json`]) to the same value.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitReport {
    pub model: &'static str,
    pub subject: Body,
    pub parameters: ParameterTable,
    /// Null when the SEM is not available (see `sem_note`).
    pub correlation: Option<Correlation>,
    /// Why the SEM and correlation are null, if they are.
    pub sem_note: Option<String>,
    /// Why `sem_residual` is null, if it is.
    pub sem_residual_note: Option<String>,
    /// E of eq. 5 at the optimum.
    pub cost: f64,
    /// Eq. 6 in percent; null when no cycle-averaged series were given.
    pub vaf_pct: Option<f64>,
    pub band_hz: [f64; 2],
    pub frequencies_used: usize,
    pub starts: usize,
    /// Index (0-based) of the start that found the optimum; 0 is the initial values.
    pub best_start: usize,
    /// Solver iterations, summed over all starts.
    pub iterations: u64,
    /// Residual (eq. 4) evaluations, summed over all starts.
    pub evaluations: u64,
    /// Jacobian evaluations, summed over all starts.
    pub jacobian_evaluations: u64,
    /// Why the best start stopped.
    pub termination: String,
    /// The fitted model at every measured frequency.
    pub frf_model: Vec<FrfPoint>,
    /// Quality checks of the fit ([`crate::quality::fit_warnings`]), after
    /// those of the FRF it was fitted to when the caller adds them.
    pub warnings: Vec<crate::quality::Warning>,
}

impl FitReport {
    pub fn parameter(&self, id: &str) -> Option<&ParameterEstimate> {
        self.parameters.0.iter().find(|p| p.id == id)
    }

    /// Every parameter value, in model order.
    pub fn values(&self) -> Vec<f64> {
        self.parameters.0.iter().map(|p| p.value).collect()
    }
}

fn check_ids<'a, V>(
    model: &dyn Model,
    field: &'static str,
    map: &'a BTreeMap<String, V>,
) -> Result<Vec<(usize, &'a V)>, FitError> {
    map.iter()
        .map(|(id, v)| {
            model
                .parameter_index(id)
                .map(|i| (i, v))
                .ok_or_else(|| FitError::UnknownParameter {
                    field,
                    id: id.clone(),
                    model: model.name(),
                    allowed: model
                        .parameters()
                        .iter()
                        .map(|p| p.id)
                        .collect::<Vec<_>>()
                        .join(", "),
                })
        })
        .collect()
}

/// The outcome of one start.
struct StartResult {
    x: Vec<f64>,
    sum_of_squares: f64,
    iterations: u64,
    evaluations: u64,
    jacobian_evaluations: u64,
    termination: String,
}

fn run_start(
    problem: LogError<'_>,
    start: Vec<f64>,
    max_iterations: u64,
) -> Result<StartResult, FitError> {
    let n = start.len();
    let solver = BoundedLevenbergMarquardt::new(DVector::zeros(n), DVector::from_element(n, 1.0));
    let result = Executor::new(problem, solver)
        .configure(|state| {
            state
                .param(DVector::from_vec(start))
                .max_iters(max_iterations)
        })
        .timer(false)
        .run()
        .map_err(|e| FitError::Solver(e.to_string()))?;
    let state = result.state();
    // The solver only moves to points that lower the cost, so the current
    // point is the best one.
    let x = state
        .get_param()
        .ok_or_else(|| FitError::Solver("no result".into()))?
        .as_slice()
        .to_vec();
    let termination = match result.solver().exit_reason() {
        Some(reason) => format!("converged: {reason}"),
        None => state
            .get_termination_reason()
            .map_or("not terminated".into(), |r| r.text().to_owned()),
    };
    let counts = &result.problem().counts;
    Ok(StartResult {
        x,
        sum_of_squares: state.get_cost(),
        iterations: state.get_iter(),
        evaluations: counts.get("operator_count").copied().unwrap_or(0),
        jacobian_evaluations: counts.get("jacobian_count").copied().unwrap_or(0),
        termination,
    })
}

/// Fits `model` to `data` for the subject `body`.
pub fn fit(
    model: &dyn Model,
    body: &Body,
    data: &FrfData,
    cycle: Option<&CycleAverage>,
    options: &FitOptions,
) -> Result<FitReport, FitError> {
    let body = body
        .validated()
        .map_err(|e| invalid("subject", e.to_string()))?;
    let specs = model.parameters();
    let (band_lo, band_hi) = options.band_hz;
    if !(band_lo.is_finite() && band_hi.is_finite() && 0.0 <= band_lo && band_lo < band_hi) {
        return Err(invalid(
            "band_hz",
            format!("[{band_lo}, {band_hi}] must satisfy 0 ≤ low < high"),
        ));
    }
    if options.starts == 0 {
        return Err(invalid("starts", "0; at least 1 start is needed"));
    }
    for (i, point) in data.points.iter().enumerate() {
        if !(point.f_hz.is_finite() && point.f_hz > 0.0) {
            return Err(invalid(
                format!("frf[{i}].f_hz"),
                format!("{} is not a positive frequency", point.f_hz),
            ));
        }
        if !(point.h.re.is_finite() && point.h.im.is_finite()) || point.h.norm() == 0.0 {
            return Err(invalid(
                format!("frf[{i}].h"),
                "must be finite and non-zero (its logarithm is fitted)",
            ));
        }
        if !(0.0..=1.0).contains(&point.coherence) {
            return Err(invalid(
                format!("frf[{i}].coherence"),
                format!("{} is outside [0, 1]", point.coherence),
            ));
        }
    }

    // Parameter set-up: defaults, then the caller's bounds, starts and fixes.
    let mut lower: Vec<f64> = Vec::with_capacity(specs.len());
    let mut upper: Vec<f64> = Vec::with_capacity(specs.len());
    for spec in specs {
        let (lo, hi) = spec.bounds_for(&body);
        lower.push(lo);
        upper.push(hi);
    }
    for (i, &(lo, hi)) in check_ids(model, "bounds", &options.bounds)? {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(invalid(
                format!("bounds.{}", specs[i].id),
                format!("[{lo}, {hi}] must be finite with lower < upper"),
            ));
        }
        lower[i] = lo;
        upper[i] = hi;
    }
    let mut initial: Vec<f64> = specs.iter().map(|s| s.initial_for(&body)).collect();
    let overridden: Vec<usize> = check_ids(model, "initial", &options.initial)?
        .into_iter()
        .map(|(i, v)| {
            initial[i] = *v;
            i
        })
        .collect();
    for i in 0..specs.len() {
        if overridden.contains(&i) {
            if !(lower[i] <= initial[i] && initial[i] <= upper[i]) {
                return Err(invalid(
                    format!("initial.{}", specs[i].id),
                    format!(
                        "{} is outside the bounds [{}, {}]",
                        initial[i], lower[i], upper[i]
                    ),
                ));
            }
        } else {
            // A default start outside overridden bounds moves onto the nearest bound.
            initial[i] = initial[i].clamp(lower[i], upper[i]);
        }
    }
    let mut template = initial.clone();
    let mut is_fixed = vec![false; specs.len()];
    for (i, &value) in check_ids(model, "fixed", &options.fixed)? {
        if !value.is_finite() {
            return Err(invalid(
                format!("fixed.{}", specs[i].id),
                format!("{value} is not a finite number"),
            ));
        }
        template[i] = value;
        is_fixed[i] = true;
    }
    let free: Vec<usize> = (0..specs.len()).filter(|&i| !is_fixed[i]).collect();

    // The band.
    let tolerance = 1e-9 * band_hi;
    let in_band: Vec<&FrfSample> = data
        .points
        .iter()
        .filter(|p| p.f_hz >= band_lo - tolerance && p.f_hz <= band_hi + tolerance)
        .collect();
    if in_band.len() < free.len().max(1) {
        return Err(invalid(
            "frf",
            format!(
                "{} frequencies in the band [{band_lo}, {band_hi}] Hz; at least {} are needed for {} free parameters",
                in_band.len(),
                free.len().max(1),
                free.len()
            ),
        ));
    }
    let reference = LogError::new(
        model,
        body,
        &in_band,
        template.clone(),
        free.clone(),
        &lower,
        &upper,
    );
    if reference.weights.iter().all(|&w| w == 0.0) {
        return Err(invalid(
            "frf",
            "every coherence in the band is 0, so every residual has zero weight",
        ));
    }
    let n_points = in_band.len();

    // Multi-start.
    let mut best: Option<(usize, StartResult)> = None;
    let (mut iterations, mut evaluations, mut jacobian_evaluations) = (0, 0, 0);
    let starts_run;
    if free.is_empty() {
        starts_run = 0;
    } else {
        let mut start_points = vec![reference.normalised(&initial)];
        start_points.extend(starts::halton(free.len(), options.starts - 1));
        starts_run = start_points.len();
        for (index, start) in start_points.into_iter().enumerate() {
            let outcome = run_start(reference.clone(), start, options.max_iterations)?;
            iterations += outcome.iterations;
            evaluations += outcome.evaluations;
            jacobian_evaluations += outcome.jacobian_evaluations;
            let better = match &best {
                None => outcome.sum_of_squares.is_finite(),
                Some((_, current)) => outcome.sum_of_squares < current.sum_of_squares,
            };
            if better {
                best = Some((index, outcome));
            }
        }
    }
    let (best_start, termination, p) = match best {
        Some((index, outcome)) => (index, outcome.termination, reference.parameters(&outcome.x)),
        None if free.is_empty() => (
            0,
            "every parameter fixed: nothing to fit".to_owned(),
            template.clone(),
        ),
        None => {
            return Err(FitError::Solver(
                "the log error is not finite at any start".into(),
            ))
        }
    };

    // Eq. 5 and eq. 7 at the optimum.
    let (real_residuals, real_jacobian) = reference.real_jacobian(&p);
    let (epsilon, jacobian) = residual::epsilon_jacobian(&real_residuals, &real_jacobian);
    let cost = epsilon.norm_squared() / n_points as f64;
    if !cost.is_finite() {
        return Err(FitError::Solver(
            "the log error is not finite at the optimum".into(),
        ));
    }
    // A parameter the error does not depend on at all (τF once KF is fixed
    // at 0) has no SEM; it is left out so the others keep theirs.
    let identifiable: Vec<usize> = (0..free.len())
        .filter(|&k| {
            let norm = jacobian.column(k).norm();
            norm.is_finite() && norm > 0.0
        })
        .collect();
    let without_effect: Vec<&str> = (0..free.len())
        .filter(|k| !identifiable.contains(k))
        .map(|k| specs[free[k]].id)
        .collect();
    let identifiable_ids: Vec<&str> = identifiable.iter().map(|&k| specs[free[k]].id).collect();
    let covariance = sem::covariance(
        &jacobian.select_columns(&identifiable),
        cost,
        &identifiable_ids,
    );
    // The residual covariance: σ̂² = SSE/(2N − n) needs 2N > n.
    let residual_covariance = match real_residuals.len().checked_sub(identifiable.len()) {
        Some(dof) if dof > 0 => sem::covariance(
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
    let (sem_note, sem_residual_note) = (note(&covariance), note(&residual_covariance));
    let x = reference.normalised(&p);
    let mut estimates = Vec::with_capacity(specs.len());
    let pick = |c: &Result<sem::Covariance, String>, k: Option<usize>| match (c, k) {
        (Ok(c), Some(k)) => Some(c.sem[k]).filter(|v| v.is_finite()),
        _ => None,
    };
    for (i, spec) in specs.iter().enumerate() {
        let free_index = free
            .iter()
            .position(|&j| j == i)
            .and_then(|k| identifiable.iter().position(|&m| m == k));
        let sem = pick(&covariance, free_index);
        let sem_residual = pick(&residual_covariance, free_index);
        let relative = |s: Option<f64>| s.filter(|_| p[i] != 0.0).map(|s| s / p[i].abs());
        let at_bound = free_index.is_some_and(|k| x[k] <= 1e-9 || x[k] >= 1.0 - 1e-9);
        estimates.push(ParameterEstimate {
            id: spec.id,
            value: p[i],
            sem,
            rel_sem: relative(sem),
            sem_residual,
            rel_sem_residual: relative(sem_residual),
            unit: spec.unit,
            at_bound,
            fixed: is_fixed[i],
            lower: lower[i],
            upper: upper[i],
        });
    }
    let correlation = covariance.ok().map(|c| Correlation {
        parameters: identifiable_ids.clone(),
        matrix: (0..identifiable.len())
            .map(|a| {
                (0..identifiable.len())
                    .map(|b| c.correlation[(a, b)])
                    .collect()
            })
            .collect(),
    });
    let vaf_pct = match cycle {
        None => None,
        Some(cycle) => {
            if cycle.stimulus_rad.len() != cycle.response_rad.len() {
                return Err(invalid(
                    "cycle",
                    format!(
                        "stimulus has {} samples and response {}; they must be equal",
                        cycle.stimulus_rad.len(),
                        cycle.response_rad.len()
                    ),
                ));
            }
            let estimated =
                vaf::periodic_response(&cycle.stimulus_rad, cycle.sample_rate_hz, |f| {
                    model.frequency_response(f, &p, &body)
                })
                .map_err(|e| invalid("cycle", e.to_string()))?;
            Some(
                vaf::variance_accounted_for(&cycle.response_rad, &estimated)
                    .map_err(|e| invalid("cycle", e.to_string()))?,
            )
        }
    };
    let frf_model = data
        .points
        .iter()
        .map(|point| {
            let h = model.frequency_response(point.f_hz, &p, &body);
            FrfPoint {
                f_hz: point.f_hz,
                re: h.re,
                im: h.im,
            }
        })
        .collect();
    let mut report = FitReport {
        model: model.name(),
        subject: body,
        parameters: ParameterTable(estimates),
        correlation,
        sem_note,
        sem_residual_note,
        cost,
        vaf_pct,
        band_hz: [band_lo, band_hi],
        frequencies_used: n_points,
        starts: starts_run,
        best_start,
        iterations,
        evaluations,
        jacobian_evaluations,
        termination,
        frf_model,
        warnings: Vec::new(),
    };
    report.warnings = crate::quality::fit_warnings(&[], &report, None);
    Ok(report)
}

#[cfg(test)]
mod tests;
