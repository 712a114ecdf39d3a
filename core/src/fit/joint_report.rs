//! The joint fit's report: the JSON contract of `swayid fit-joint` and
//! `POST /v1/joint-fits`. Shared and fixed parameters are in `parameters`
//! (as in a single fit's report); each condition's own values of the
//! per-condition parameters are at `per_condition.{condition}.{parameter}`;
//! the per-condition cost, VAF, stability, model FRF and warnings are in
//! `condition_fits`, in the order the conditions were given. It reads back
//! from its own JSON to the same value.

use super::report::{Correlation, FitReport, FrfPoint, ParameterTable};
use crate::anthropometrics::Body;
use crate::quality::Warning;
use serde::de::{MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// Each condition's per-condition parameters, in the order the conditions
/// were given; serialised as a map keyed by condition name (read back in
/// the document's order).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PerCondition(pub Vec<(String, ParameterTable)>);

impl PerCondition {
    /// The per-condition parameters of `condition`.
    pub fn get(&self, condition: &str) -> Option<&ParameterTable> {
        self.0
            .iter()
            .find(|(name, _)| name == condition)
            .map(|(_, table)| table)
    }
}

impl Serialize for PerCondition {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (name, table) in &self.0 {
            map.serialize_entry(name, table)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for PerCondition {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct ConditionVisitor;
        impl<'de> Visitor<'de> for ConditionVisitor {
            type Value = PerCondition;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a map from condition name to its parameters")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<PerCondition, A::Error> {
                let mut conditions = Vec::new();
                while let Some(entry) = map.next_entry::<String, ParameterTable>()? {
                    conditions.push(entry);
                }
                Ok(PerCondition(conditions))
            }
        }
        deserializer.deserialize_map(ConditionVisitor)
    }
}

/// What a joint fit says about one condition on its own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConditionFit {
    pub condition: String,
    /// E of eq. 5 over this condition's frequencies alone.
    pub cost: f64,
    pub band_hz: [f64; 2],
    pub frequencies_used: usize,
    /// The closed loop with this condition's parameters is asymptotically
    /// stable (the simulator's check, as for a single fit).
    pub stable: bool,
    pub stability_note: Option<String>,
    /// Eq. 6 in percent against this condition's cycle-averaged series;
    /// null for an FRF given without them, or an unstable loop (`vaf_note`).
    pub vaf_pct: Option<f64>,
    pub vaf_measured_pct: Option<f64>,
    pub vaf_note: Option<String>,
    /// The fitted model with this condition's parameters at every measured
    /// frequency of its FRF.
    pub frf_model: Vec<FrfPoint>,
    /// The quality checks a single fit of this condition carries: those of
    /// its FRF, then those of the fit ([`crate::quality::fit_warnings`]).
    pub warnings: Vec<Warning>,
}

/// The joint fit's result: the JSON contract of CLI and API.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointFitReport {
    pub model: String,
    /// The one subject every condition is fitted with.
    pub subject: Body,
    /// The condition names, in the order given.
    pub conditions: Vec<String>,
    /// Identifiers of the parameters estimated per condition, in model order.
    pub per_condition_parameters: Vec<String>,
    /// The shared (estimated once for all conditions) and fixed parameters,
    /// in model order.
    pub parameters: ParameterTable,
    /// Each condition's values of the per-condition parameters.
    pub per_condition: PerCondition,
    /// Correlation of the estimated parameters; per-condition ones named
    /// `per_condition.{condition}.{parameter}`.
    pub correlation: Option<Correlation>,
    pub sem_note: Option<String>,
    pub sem_residual_note: Option<String>,
    /// E of eq. 5 over the stacked residuals: εᵀε/N with ε every
    /// condition's eq. 4 errors and N all their frequencies.
    pub cost: f64,
    /// Every condition's closed loop is stable.
    pub stable: bool,
    /// Frequencies fitted, summed over the conditions.
    pub frequencies_used: usize,
    pub starts: usize,
    /// Index (0-based) of the start that found the optimum; 0 is the initial values.
    pub best_start: usize,
    pub iterations: u64,
    pub evaluations: u64,
    pub jacobian_evaluations: u64,
    pub termination: String,
    /// Per condition, in the order of `conditions`.
    pub condition_fits: Vec<ConditionFit>,
}

impl JointFitReport {
    /// The estimate of `id` in `condition`: its per-condition value, or
    /// the shared or fixed one.
    pub fn parameter(&self, condition: &str, id: &str) -> Option<&super::ParameterEstimate> {
        self.per_condition
            .get(condition)
            .and_then(|table| table.0.iter().find(|p| p.id == id))
            .or_else(|| self.parameters.0.iter().find(|p| p.id == id))
    }

    /// Condition `index` as a single fit's report: every parameter of the
    /// model in its order (the shared ones with the joint fit's SEMs), the
    /// correlation among them, the condition's cost, VAF, stability, model
    /// FRF and warnings, and the joint search's counts. What plots and the
    /// quality checks read.
    pub fn condition_report(&self, index: usize) -> Option<FitReport> {
        let fit = self.condition_fits.get(index)?;
        let own = self.per_condition.get(&fit.condition)?;
        let order: Vec<&str> = match crate::model::model_by_name(&self.model) {
            Ok(model) => model.parameters().iter().map(|s| s.id).collect(),
            Err(_) => self
                .parameters
                .0
                .iter()
                .chain(&own.0)
                .map(|p| p.id.as_str())
                .collect(),
        };
        let parameters = order
            .iter()
            .filter_map(|id| self.parameter(&fit.condition, id).cloned())
            .collect();
        // The joint correlation's rows and columns of this condition's
        // parameters, named as a single fit names them.
        let prefix = format!("per_condition.{}.", fit.condition);
        let correlation = self.correlation.as_ref().map(|c| {
            let keep: Vec<(usize, String)> = c
                .parameters
                .iter()
                .enumerate()
                .filter_map(|(k, name)| match name.strip_prefix(&prefix) {
                    Some(id) => Some((k, id.to_string())),
                    None if !name.starts_with("per_condition.") => Some((k, name.clone())),
                    None => None,
                })
                .collect();
            Correlation {
                parameters: keep.iter().map(|(_, id)| id.clone()).collect(),
                matrix: keep
                    .iter()
                    .map(|&(a, _)| keep.iter().map(|&(b, _)| c.matrix[a][b]).collect())
                    .collect(),
            }
        });
        Some(FitReport {
            model: self.model.clone(),
            subject: self.subject,
            parameters: ParameterTable(parameters),
            correlation,
            sem_note: self.sem_note.clone(),
            sem_residual_note: self.sem_residual_note.clone(),
            cost: fit.cost,
            stable: fit.stable,
            stability_note: fit.stability_note.clone(),
            vaf_pct: fit.vaf_pct,
            vaf_measured_pct: fit.vaf_measured_pct,
            vaf_note: fit.vaf_note.clone(),
            band_hz: fit.band_hz,
            frequencies_used: fit.frequencies_used,
            starts: self.starts,
            best_start: self.best_start,
            iterations: self.iterations,
            evaluations: self.evaluations,
            jacobian_evaluations: self.jacobian_evaluations,
            termination: self.termination.clone(),
            frf_model: fit.frf_model.clone(),
            warnings: fit.warnings.clone(),
            ci95_bootstrap: None,
            ci95_bootstrap_basic: None,
            ci95_bootstrap_expanded: None,
            bootstrap_bias: None,
            bootstrap: None,
            outputs: None,
        })
    }

    /// Every condition's warnings, each prefixed by its condition (for a
    /// pipeline's strict check).
    pub fn all_warnings(&self) -> impl Iterator<Item = (&str, &Warning)> {
        self.condition_fits
            .iter()
            .flat_map(|c| c.warnings.iter().map(move |w| (c.condition.as_str(), w)))
    }
}

/// Columns of the joint fit's tidy parameter CSV: the single fit's
/// ([`crate::export::PARAMETER_TABLE_HEADERS`]) after `condition`, which is
/// empty for a shared or fixed parameter.
pub fn joint_parameter_table_headers() -> Vec<&'static str> {
    std::iter::once("condition")
        .chain(crate::export::PARAMETER_TABLE_HEADERS)
        .collect()
}

impl JointFitReport {
    /// The parameters as tidy CSV, lossless: the shared and fixed ones
    /// (condition empty), then each condition's own.
    pub fn write_parameter_table<W: std::io::Write>(&self, writer: W) -> csv::Result<()> {
        use crate::export::{number, optional_number, write_csv_records};
        let rows = self
            .parameters
            .0
            .iter()
            .map(|p| ("", p))
            .chain(
                self.per_condition
                    .0
                    .iter()
                    .flat_map(|(c, table)| table.0.iter().map(move |p| (c.as_str(), p))),
            )
            .map(|(condition, p)| {
                vec![
                    condition.to_string(),
                    p.id.clone(),
                    number(p.value),
                    if p.unit.is_empty() { "1" } else { &p.unit }.to_string(),
                    optional_number(p.sem),
                    optional_number(p.sem_residual),
                    optional_number(p.rel_sem),
                    p.at_bound.to_string(),
                    p.fixed.to_string(),
                ]
            });
        write_csv_records(writer, &joint_parameter_table_headers(), rows)
    }
}
