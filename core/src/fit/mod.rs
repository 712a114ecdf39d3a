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
//!
//! The steps, each in its own place: parameter set-up ([`setup`]: bounds,
//! initial and fixed values), band selection ([`select_band`]), the
//! multi-start search ([`multistart`]), the uncertainty at the optimum
//! ([`uncertainty`]: both SEMs, their notes, the correlation), the VAF
//! ([`vaf`]) and the report's assembly ([`report`] holds its types). A
//! family that predicts several FRFs at once (`ic-dual`) is fitted to all of
//! them together by [`fit_outputs`] ([`outputs`]).
//! A joint fit over several conditions of one subject ([`joint`]) runs the
//! same search and uncertainty on the stacked residuals.

use crate::anthropometrics::Body;
use crate::cancel::{Cancel, Cancelled};
use crate::model::Model;
use num_complex::Complex64;
use std::collections::BTreeMap;

pub mod bootstrap;
pub mod joint;
pub mod joint_report;
mod multistart;
pub mod outputs;
pub mod report;
pub mod residual;
pub mod sem;
mod setup;
pub mod solver;
pub mod starts;
mod uncertainty;
pub mod vaf;

pub use joint::{fit_joint, fit_joint_weighted, CoherenceWeights, JointCondition, JointFitError};
pub use joint_report::{ConditionFit, JointFitReport, PerCondition};
use multistart::Optimum;
pub use outputs::{fit_outputs, OutputFit, OutputsFitReport};
pub use report::{Correlation, FitReport, FrfPoint, ParameterEstimate, ParameterTable};
use residual::LogError;
use setup::ParameterSetup;
use uncertainty::Uncertainty;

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
/// Most starts one fit may ask for (≈70 µs each on a 21-point band: about
/// 0.1 s of CPU at the limit, from the bench's per-start figure).
pub const MAX_STARTS: usize = 1000;
/// Most solver iterations per start (each a model evaluation at every band
/// frequency and one Cholesky solve of at most 8 × 8).
pub const MAX_ITERATIONS: u64 = 10_000;

/// How to fit. Parameter maps are keyed by identifier (`Kp`, `tau_d`, …);
/// values in the parameter's unit. As JSON every field is optional:
/// `{"band_hz": [0, 2.05], "starts": 12, "max_iterations": 200,
/// "fixed": {"Kf": 0}, "bounds": {"Kp": [300, 3000]}, "initial": {"tau_d": 0.12}}`.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FitOptions {
    /// Inclusive frequency band, Hz.
    pub band_hz: (f64, f64),
    /// Number of starts, 1 to [`MAX_STARTS`]: the first is the initial
    /// values, the rest a Halton design over the bounds.
    pub starts: usize,
    /// Solver iterations per start, 1 to [`MAX_ITERATIONS`].
    pub max_iterations: u64,
    /// Parameters held at a value instead of estimated; each within its
    /// bounds (the defaults, or those given in `bounds`).
    pub fixed: BTreeMap<String, f64>,
    /// Bounds (lower, upper) replacing the defaults; a bound may not cross
    /// zero where the model's own range does not (no delay or time constant
    /// ≤ 0, no negative gain).
    pub bounds: BTreeMap<String, (f64, f64)>,
    /// Initial values replacing the defaults (first start), within the bounds.
    pub initial: BTreeMap<String, f64>,
    /// Report the best optimum even if its closed loop is unstable (and its
    /// VAF); by default the best stable one is reported.
    pub allow_unstable: bool,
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
            allow_unstable: false,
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
    /// `band_hz` is not an ordered, finite, non-negative pair (Hz).
    #[error("band_hz: [{low_hz}, {high_hz}] must satisfy 0 ≤ low < high")]
    BandInvalid { low_hz: f64, high_hz: f64 },
    /// Fewer FRF points in the band than free parameters.
    #[error(
        "frf: {found} frequencies in the band [{low_hz}, {high_hz}] Hz; at least {needed} are needed for {free} free parameters"
    )]
    BandTooFewFrequencies {
        low_hz: f64,
        high_hz: f64,
        found: usize,
        needed: usize,
        free: usize,
    },
    /// `starts` outside 1 to `max`.
    #[error("starts: {value}; allowed: 1 to {max} starts")]
    StartsOutOfRange { value: usize, max: usize },
    /// `max_iterations` outside 1 to `max`.
    #[error("max_iterations: {value}; allowed: 1 to {max} iterations per start")]
    IterationsOutOfRange { value: u64, max: u64 },
    /// The FRF point `index` has a frequency that is not positive (Hz).
    #[error("frf[{index}].f_hz: {f_hz} is not a positive frequency")]
    FrfFrequency { index: usize, f_hz: f64 },
    /// The FRF point `index` has a non-finite or zero response.
    #[error("frf[{index}].h: must be finite and non-zero (its logarithm is fitted)")]
    FrfResponse { index: usize },
    /// The FRF point `index` has a coherence outside [0, 1].
    #[error("frf[{index}].coherence: {coherence} is outside [0, 1]")]
    FrfCoherence { index: usize, coherence: f64 },
    /// Every coherence in the band is 0.
    #[error("frf: every coherence in the band is 0, so every residual has zero weight")]
    ZeroWeights,
    /// A bound given in `bounds` is not finite or not ordered (parameter unit).
    #[error("bounds.{id}: [{lower}, {upper}] must be finite with lower < upper")]
    BoundsNotOrdered {
        id: &'static str,
        lower: f64,
        upper: f64,
    },
    /// A value in `field` (`bounds` or `fixed`) crosses zero where the
    /// model's range does not; `rule` is `> 0` or `≥ 0`.
    #[error("{field}.{id}: {value} {unit}; {id} must be {rule}")]
    OutsideDomain {
        field: &'static str,
        id: &'static str,
        value: f64,
        unit: &'static str,
        rule: &'static str,
    },
    /// An initial value outside the parameter's bounds (parameter unit).
    #[error("initial.{id}: {value} is outside the bounds [{lower}, {upper}]")]
    InitialOutOfBounds {
        id: &'static str,
        value: f64,
        lower: f64,
        upper: f64,
    },
    /// A fixed value that is not a finite number.
    #[error("fixed.{id}: {value} is not a finite number")]
    FixedNotFinite { id: &'static str, value: f64 },
    /// A fixed value outside the parameter's bounds, in `unit`.
    #[error("fixed.{id}: {value} is outside the bounds [{lower}, {upper}] {unit}")]
    FixedOutOfBounds {
        id: &'static str,
        value: f64,
        lower: f64,
        upper: f64,
        unit: &'static str,
    },
    /// The cycle-averaged stimulus and response differ in length (samples).
    #[error("cycle: stimulus has {stimulus} samples and response {response}; they must be equal")]
    CycleLengths { stimulus: usize, response: usize },
    /// The solver returned without a parameter vector.
    #[error("fit: no result")]
    NoResult,
    /// The log error (eq. 4) is not finite at any start.
    #[error("fit: the log error is not finite at any start")]
    NotFiniteAtAnyStart,
    /// The log error (eq. 4) is not finite at the optimum found.
    #[error("fit: the log error is not finite at the optimum")]
    NotFiniteAtOptimum,
    /// The solver (argmin) failed; its own message.
    #[error("fit: {0}")]
    Solver(String),
    /// The fit's [`Cancel`] was set (time budget or client gone).
    #[error("fit: {0}")]
    Cancelled(#[from] Cancelled),
}

impl crate::error::InputError for FitError {
    /// The offending field of the request (`band_hz`, `bounds.Kp`, …).
    fn field(&self) -> std::borrow::Cow<'_, str> {
        match self {
            FitError::Invalid { field, .. } => field.as_str().into(),
            FitError::BandInvalid { .. } => "band_hz".into(),
            FitError::BandTooFewFrequencies { .. } | FitError::ZeroWeights => "frf".into(),
            FitError::StartsOutOfRange { .. } => "starts".into(),
            FitError::IterationsOutOfRange { .. } => "max_iterations".into(),
            FitError::FrfFrequency { index, .. } => format!("frf[{index}].f_hz").into(),
            FitError::FrfResponse { index } => format!("frf[{index}].h").into(),
            FitError::FrfCoherence { index, .. } => format!("frf[{index}].coherence").into(),
            FitError::BoundsNotOrdered { id, .. } => format!("bounds.{id}").into(),
            FitError::OutsideDomain { field, id, .. } => format!("{field}.{id}").into(),
            FitError::InitialOutOfBounds { id, .. } => format!("initial.{id}").into(),
            FitError::FixedNotFinite { id, .. } | FitError::FixedOutOfBounds { id, .. } => {
                format!("fixed.{id}").into()
            }
            FitError::CycleLengths { .. } => "cycle".into(),
            FitError::UnknownParameter { field, id, .. } => format!("{field}.{id}").into(),
            FitError::NoResult
            | FitError::NotFiniteAtAnyStart
            | FitError::NotFiniteAtOptimum
            | FitError::Solver(_)
            | FitError::Cancelled(_) => "fit".into(),
        }
    }
}

impl FitError {
    /// The work was stopped by its [`Cancel`], not refused.
    pub fn is_cancelled(&self) -> bool {
        matches!(self, FitError::Cancelled(_))
    }
}

pub(crate) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> FitError {
    FitError::Invalid {
        field: field.into(),
        reason: reason.into(),
    }
}

/// Fits `model` to the FRF points `data` for the subject `body`, without a
/// VAF (`vaf_pct` null): there are no time series to compare.
pub fn fit(
    model: &dyn Model,
    body: &Body,
    data: &FrfData,
    options: &FitOptions,
    cancel: &Cancel,
) -> Result<FitReport, FitError> {
    let fitted = fit_points(model, body, data, options, cancel)?;
    Ok(fitted.report(Vaf::not_computed(
        "no cycle-averaged time series (the FRF was fitted on its own): eq. 6 compares time series",
    )))
}

/// Fits `model` to `data` for the subject `body`, with the VAF (eq. 6)
/// against the cycle-averaged series `cycle` the FRF was computed from.
pub fn fit_with_vaf(
    model: &dyn Model,
    body: &Body,
    data: &FrfData,
    cycle: &CycleAverage,
    options: &FitOptions,
    cancel: &Cancel,
) -> Result<FitReport, FitError> {
    let fitted = fit_points(model, body, data, options, cancel)?;
    let vaf = match (&fitted.instability, options.allow_unstable) {
        (Some(reason), false) => Vaf::not_computed(format!(
            "no start reached a stable optimum ({reason}): the loop has no periodic steady state, so eq. 6 is undefined"
        )),
        _ => model_vaf(model, &fitted.body, &fitted.optimum.p, cycle)?,
    };
    Ok(fitted.report(vaf))
}

/// A finished optimisation, before its report is assembled.
struct Fitted<'a> {
    model: &'a dyn Model,
    body: Body,
    data: &'a FrfData,
    band_hz: (f64, f64),
    frequencies_used: usize,
    setup: ParameterSetup,
    /// Normalised coordinates of the optimum's free parameters.
    x: Vec<f64>,
    optimum: Optimum,
    uncertainty: Uncertainty,
    /// Why the loop at the optimum is not stable, if it is not.
    instability: Option<String>,
}

/// Both VAFs, or why they are missing.
struct Vaf {
    pct: Option<f64>,
    measured_pct: Option<f64>,
    note: Option<String>,
}

impl Vaf {
    fn not_computed(reason: impl Into<String>) -> Vaf {
        Vaf {
            pct: None,
            measured_pct: None,
            note: Some(reason.into()),
        }
    }
}

/// Validation, parameter set-up, band selection, multi-start and
/// uncertainty: everything but the VAF.
fn fit_points<'a>(
    model: &'a dyn Model,
    body: &Body,
    data: &'a FrfData,
    options: &FitOptions,
    cancel: &Cancel,
) -> Result<Fitted<'a>, FitError> {
    let outputs = model.outputs();
    if outputs.len() > 1 {
        return Err(invalid(
            "model",
            format!(
                "{} predicts {} FRFs at once ({}) and one was given: it needs one FRF per stimulus, fitted together (fit_outputs in the core API)",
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
    check_frf(data)?;
    let setup = setup::set_up(model, &body, options)?;
    let in_band = select_band(data, options.band_hz, setup.free.len())?;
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
        return Err(FitError::ZeroWeights);
    }
    let optimum =
        multistart::multi_start(&problem, &setup.initial, &setup.template, options, cancel)?;
    let uncertainty = uncertainty::uncertainty(&problem, &optimum.p)?;
    let instability = multistart::instability(&problem, &optimum.p);
    Ok(Fitted {
        instability,
        model,
        body,
        data,
        band_hz: reported_band(data, options.band_hz),
        frequencies_used: in_band.len(),
        x: problem.normalised(&optimum.p),
        setup,
        optimum,
        uncertainty,
    })
}

fn check_band((low, high): (f64, f64)) -> Result<(), FitError> {
    if low.is_finite() && high.is_finite() && 0.0 <= low && low < high {
        Ok(())
    } else {
        Err(FitError::BandInvalid {
            low_hz: low,
            high_hz: high,
        })
    }
}

/// The work a fit may ask for: `starts` and `max_iterations` within their
/// documented ranges, checked before anything is allocated.
fn check_work(options: &FitOptions) -> Result<(), FitError> {
    if !(1..=MAX_STARTS).contains(&options.starts) {
        return Err(FitError::StartsOutOfRange {
            value: options.starts,
            max: MAX_STARTS,
        });
    }
    if !(1..=MAX_ITERATIONS).contains(&options.max_iterations) {
        return Err(FitError::IterationsOutOfRange {
            value: options.max_iterations,
            max: MAX_ITERATIONS,
        });
    }
    Ok(())
}

/// Every point has a positive frequency, a finite non-zero H and γ² in [0, 1].
fn check_frf(data: &FrfData) -> Result<(), FitError> {
    for (i, point) in data.points.iter().enumerate() {
        if !(point.f_hz.is_finite() && point.f_hz > 0.0) {
            return Err(FitError::FrfFrequency {
                index: i,
                f_hz: point.f_hz,
            });
        }
        if !(point.h.re.is_finite() && point.h.im.is_finite()) || point.h.norm() == 0.0 {
            return Err(FitError::FrfResponse { index: i });
        }
        if !(0.0..=1.0).contains(&point.coherence) {
            return Err(FitError::FrfCoherence {
                index: i,
                coherence: point.coherence,
            });
        }
    }
    Ok(())
}

/// The points inside the inclusive band (with a relative tolerance of 1e-9
/// for frequencies computed as k/T), at least one per free parameter.
fn select_band(
    data: &FrfData,
    (band_lo, band_hi): (f64, f64),
    free: usize,
) -> Result<Vec<&FrfSample>, FitError> {
    let tolerance = 1e-9 * band_hi;
    let in_band: Vec<&FrfSample> = data
        .points
        .iter()
        .filter(|p| p.f_hz >= band_lo - tolerance && p.f_hz <= band_hi + tolerance)
        .collect();
    if in_band.len() < free.max(1) {
        return Err(FitError::BandTooFewFrequencies {
            low_hz: band_lo,
            high_hz: band_hi,
            found: in_band.len(),
            needed: free.max(1),
            free,
        });
    }
    Ok(in_band)
}

/// The band as the report states it: as asked, except that a low end below
/// the lowest FRF point (the default 0 Hz: "from the lowest excited
/// harmonic") is stated as that point's frequency.
fn reported_band(data: &FrfData, (low, high): (f64, f64)) -> (f64, f64) {
    let lowest = data
        .points
        .iter()
        .map(|p| p.f_hz)
        .fold(f64::INFINITY, f64::min);
    (low.max(lowest.min(high)), high)
}

/// Eq. 6 of the model at `p` against the cycle-averaged series, and the VAF
/// over the measured sway's variance.
fn model_vaf(
    model: &dyn Model,
    body: &Body,
    p: &[f64],
    cycle: &CycleAverage,
) -> Result<Vaf, FitError> {
    if cycle.stimulus_rad.len() != cycle.response_rad.len() {
        return Err(FitError::CycleLengths {
            stimulus: cycle.stimulus_rad.len(),
            response: cycle.response_rad.len(),
        });
    }
    let fs = cycle.sample_rate_hz;
    let n = cycle.stimulus_rad.len();
    let (pct, measured) =
        vaf::periodic_vafs(&cycle.stimulus_rad, &cycle.response_rad, fs, |count| {
            model.harmonic_responses(fs, n, count, p, body)
        })
        .map_err(|e| invalid("cycle", e.to_string()))?;
    Ok(match measured {
        Ok(measured) => Vaf {
            pct: Some(pct),
            measured_pct: Some(measured),
            note: None,
        },
        Err(e) => Vaf {
            pct: Some(pct),
            measured_pct: None,
            note: Some(e.to_string()),
        },
    })
}

impl Fitted<'_> {
    /// The report of this fit, with its VAFs or why they are missing.
    fn report(self, vaf: Vaf) -> FitReport {
        let Fitted {
            instability,
            model,
            body,
            data,
            band_hz,
            frequencies_used,
            setup,
            x,
            optimum,
            uncertainty,
        } = self;
        let p = &optimum.p;
        let estimates = model
            .parameters()
            .iter()
            .enumerate()
            .map(|(i, spec)| {
                // The parameter's position among the free ones, which index
                // both the normalised coordinates and the SEMs.
                let k = setup.free.iter().position(|&j| j == i);
                let sem = k.and_then(|k| uncertainty.sem[k]);
                let sem_residual = k.and_then(|k| uncertainty.sem_residual[k]);
                let relative = |s: Option<f64>| s.filter(|_| p[i] != 0.0).map(|s| s / p[i].abs());
                ParameterEstimate {
                    id: spec.id.to_owned(),
                    value: p[i],
                    sem,
                    rel_sem: relative(sem),
                    sem_residual,
                    rel_sem_residual: relative(sem_residual),
                    unit: spec.unit.to_owned(),
                    at_bound: k.is_some_and(|k| x[k] <= 1e-9 || x[k] >= 1.0 - 1e-9),
                    fixed: setup.fixed[i],
                    lower: setup.lower[i],
                    upper: setup.upper[i],
                }
            })
            .collect();
        let frf_model = data
            .points
            .iter()
            .map(|point| {
                let h = model.frequency_response(point.f_hz, p, &body);
                FrfPoint {
                    f_hz: point.f_hz,
                    re: h.re,
                    im: h.im,
                }
            })
            .collect();
        let mut report = FitReport {
            model: model.name().to_owned(),
            subject: body,
            parameters: ParameterTable(estimates),
            correlation: uncertainty.correlation,
            sem_note: uncertainty.sem_note,
            sem_residual_note: uncertainty.sem_residual_note,
            cost: uncertainty.cost,
            stable: instability.is_none(),
            stability_note: instability,
            vaf_pct: vaf.pct,
            vaf_measured_pct: vaf.measured_pct,
            vaf_note: vaf.note,
            band_hz: [band_hz.0, band_hz.1],
            frequencies_used,
            starts: optimum.starts_run,
            best_start: optimum.best_start,
            iterations: optimum.iterations,
            evaluations: optimum.evaluations,
            jacobian_evaluations: optimum.jacobian_evaluations,
            termination: optimum.termination,
            frf_model,
            warnings: Vec::new(),
            ci95_bootstrap: None,
            ci95_bootstrap_basic: None,
            ci95_bootstrap_expanded: None,
            bootstrap_bias: None,
            bootstrap: None,
            outputs: None,
        };
        report.warnings = crate::quality::fit_warnings(&[], &report, None);
        report
    }
}

#[cfg(test)]
mod tests;
