//! Parameter set-up of a fit: the model's default bounds and starts for the
//! subject, then the caller's bounds, initial values and fixed values, each
//! checked against the model's parameters.

use super::{FitError, FitOptions};
use crate::anthropometrics::Body;
use crate::model::{Model, ParameterSpec};
use std::collections::BTreeMap;

/// Bounds, first start and fixed values of every parameter, in model order
/// and in the parameters' units.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ParameterSetup {
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    /// The first start (the defaults or the caller's initial values).
    pub initial: Vec<f64>,
    /// The first start with the fixed parameters at their fixed values: the
    /// vector whose free entries the solver overwrites.
    pub template: Vec<f64>,
    pub fixed: Vec<bool>,
    /// Indices of the free (estimated) parameters, in model order.
    pub free: Vec<usize>,
}

/// The entries of `map` with their parameter index, or the first unknown id.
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

/// A caller's value may not cross zero where the model's documented range
/// does not: a parameter whose default range is positive (a delay, a time
/// constant) stays positive, a non-negative one (a gain) non-negative.
fn check_domain(spec: &ParameterSpec, field: &'static str, value: f64) -> Result<(), FitError> {
    let (allowed, rule) = if spec.lower > 0.0 {
        (value > 0.0, "> 0")
    } else if spec.lower >= 0.0 {
        (value >= 0.0, "≥ 0")
    } else {
        (true, "")
    };
    if allowed {
        Ok(())
    } else {
        Err(FitError::OutsideDomain {
            field,
            id: spec.id,
            value,
            unit: spec.unit,
            rule,
        })
    }
}

/// The defaults for `body`, overridden by `options`' bounds, initial and
/// fixed values.
pub(crate) fn set_up(
    model: &dyn Model,
    body: &Body,
    options: &FitOptions,
) -> Result<ParameterSetup, FitError> {
    let specs = model.parameters();
    let (mut lower, mut upper): (Vec<f64>, Vec<f64>) =
        specs.iter().map(|spec| spec.bounds_for(body)).unzip();
    for (i, &(lo, hi)) in check_ids(model, "bounds", &options.bounds)? {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(FitError::BoundsNotOrdered {
                id: specs[i].id,
                lower: lo,
                upper: hi,
            });
        }
        check_domain(&specs[i], "bounds", lo)?;
        lower[i] = lo;
        upper[i] = hi;
    }
    let mut initial: Vec<f64> = specs.iter().map(|s| s.initial_for(body)).collect();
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
                return Err(FitError::InitialOutOfBounds {
                    id: specs[i].id,
                    value: initial[i],
                    lower: lower[i],
                    upper: upper[i],
                });
            }
        } else {
            // A default start outside overridden bounds moves onto the nearest bound.
            initial[i] = initial[i].clamp(lower[i], upper[i]);
        }
    }
    let mut template = initial.clone();
    let mut fixed = vec![false; specs.len()];
    for (i, &value) in check_ids(model, "fixed", &options.fixed)? {
        if !value.is_finite() {
            return Err(FitError::FixedNotFinite {
                id: specs[i].id,
                value,
            });
        }
        check_domain(&specs[i], "fixed", value)?;
        if !(lower[i] <= value && value <= upper[i]) {
            return Err(FitError::FixedOutOfBounds {
                id: specs[i].id,
                value,
                lower: lower[i],
                upper: upper[i],
                unit: specs[i].unit,
            });
        }
        template[i] = value;
        fixed[i] = true;
    }
    let free = (0..specs.len()).filter(|&i| !fixed[i]).collect();
    Ok(ParameterSetup {
        lower,
        upper,
        initial,
        template,
        fixed,
        free,
    })
}
