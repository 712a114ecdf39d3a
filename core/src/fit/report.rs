//! The fit report: the JSON contract of the CLI and the API, and what the
//! service stores and reads back (to plot a stored fit exactly as it was
//! computed). Every identifier and unit is owned, so the report reads back
//! from its own JSON to the same value through the derived `Deserialize`.

use crate::anthropometrics::Body;
use serde::de::{MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// A parameter in the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParameterEstimate {
    /// The parameter's identifier (`Kp`, `tau_d`, …): the key of its entry
    /// in the report's `parameters` map.
    #[serde(skip)]
    pub id: String,
    pub value: f64,
    /// Standard error (eq. 7), in `unit`; null if fixed or not computable.
    pub sem: Option<f64>,
    /// sem / |value|; null when either is unavailable or value is 0.
    pub rel_sem: Option<f64>,
    /// Gauss–Newton standard error of the 2N real residuals, σ̂²(JᵣᵀJᵣ)⁻¹
    /// with σ̂² = SSE/(2N − n), in `unit`; null if fixed or not computable.
    /// Not part of the seed paper; better calibrated than eq. 7 on simulated
    /// recordings (docs/sem-calibration.md; [`super::sem`] explains both).
    pub sem_residual: Option<f64>,
    /// sem_residual / |value|.
    pub rel_sem_residual: Option<f64>,
    pub unit: String,
    /// The estimate lies on its lower or upper bound (free parameters only).
    pub at_bound: bool,
    pub fixed: bool,
    pub lower: f64,
    pub upper: f64,
}

/// Parameters in model order, serialised as a map keyed by identifier and
/// read back in the document's order, which is the model's as written (read
/// the JSON text, not a `serde_json::Value`, whose map sorts its keys).
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterTable(pub Vec<ParameterEstimate>);

impl Serialize for ParameterTable {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for estimate in &self.0 {
            map.serialize_entry(&estimate.id, estimate)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for ParameterTable {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct TableVisitor;
        impl<'de> Visitor<'de> for TableVisitor {
            type Value = ParameterTable;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a map from parameter identifier to its estimate")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<ParameterTable, A::Error> {
                let mut estimates = Vec::new();
                while let Some((id, mut estimate)) =
                    map.next_entry::<String, ParameterEstimate>()?
                {
                    estimate.id = id;
                    estimates.push(estimate);
                }
                Ok(ParameterTable(estimates))
            }
        }
        deserializer.deserialize_map(TableVisitor)
    }
}

/// Correlation matrix of the estimated (non-fixed, identifiable) parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Correlation {
    pub parameters: Vec<String>,
    pub matrix: Vec<Vec<f64>>,
}

/// The model FRF at one measured frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FrfPoint {
    pub f_hz: f64,
    pub re: f64,
    pub im: f64,
}

/// The fit result: the JSON contract of CLI and API. It reads back from
/// that JSON to the same value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitReport {
    pub model: String,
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
    /// The closed loop at the reported parameters is asymptotically stable
    /// (the characteristic equation has no root with Re s ≥ 0; the
    /// simulator's check). False only when no start reached a stable
    /// optimum, or with `allow_unstable`.
    pub stable: bool,
    /// Why the loop is not stable, when it is not.
    pub stability_note: Option<String>,
    /// Eq. 6 in percent (the denominator is the model's sway, as in the
    /// seed paper); null when there are no cycle-averaged series or the
    /// optimum is unstable (see `vaf_note`).
    pub vaf_pct: Option<f64>,
    /// VAF in percent with the measured sway's variance as the denominator;
    /// null as `vaf_pct`, or when the measured sway has no variance.
    pub vaf_measured_pct: Option<f64>,
    /// Why `vaf_pct` or `vaf_measured_pct` is null, if one is.
    pub vaf_note: Option<String>,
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
    #[serde(default)]
    pub warnings: Vec<crate::quality::Warning>,
    /// Percentile 95 % intervals of the free parameters from the cycle
    /// bootstrap ([`super::bootstrap`]), in each parameter's unit; left out
    /// unless a bootstrap was asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ci95_bootstrap: Option<super::bootstrap::Intervals>,
    /// Basic (reverse-percentile) 95 % intervals from the same resamples,
    /// [2θ̂ − q₉₇.₅, 2θ̂ − q₂.₅] (Davison & Hinkley 1997, eq. 5.6): unlike
    /// the percentile interval they take off a bias the refits repeat
    /// rather than doubling it (docs/sem-calibration.md); left out with
    /// `ci95_bootstrap`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ci95_bootstrap_basic: Option<super::bootstrap::Intervals>,
    /// The basic intervals widened for the few cycles resampled (each end's
    /// deviation from θ̂ times sqrt(m/(m − 1))·t_{m−1}(0.975)/z(0.975) for
    /// m analysed cycles, [`super::bootstrap::small_sample_expansion`]): the
    /// bootstrap interval whose coverage meets 95 ± 3 % for Wp, Kp, Kd and
    /// τD on 2-minute trials (docs/sem-calibration.md); left out with
    /// `ci95_bootstrap`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ci95_bootstrap_expanded: Option<super::bootstrap::Intervals>,
    /// The bootstrap's bias estimate per free parameter, mean of the
    /// resamples' estimates − the estimate, in the parameter's unit; left
    /// out with `ci95_bootstrap`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bootstrap_bias: Option<super::bootstrap::ByParameter<f64>>,
    /// The bootstrap's resamples, seed and failed refits; left out with
    /// `ci95_bootstrap`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bootstrap: Option<super::bootstrap::BootstrapSummary>,
    /// For a fit of several FRFs at once (a recording with two stimuli
    /// fitted with `ic-dual`): each output's share of the cost and its
    /// fitted FRF; left out otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outputs: Option<Vec<super::OutputFit>>,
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
