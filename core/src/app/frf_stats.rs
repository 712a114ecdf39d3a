//! FRF statistics as both shells ask for them: two sets of FRFs compared by
//! the permutation test, or one FRF's distance to a reference group, where
//! each FRF is a recording (its FRF computed with the request's FRF
//! options), an FRF already computed (a group's members) or FRF points
//! given on their own. The statistics are [`crate::frf_stats`]'s.

use crate::cancel::Cancel;
use crate::error::{ErrorKind, InputError};
use crate::fit::FrfData;
use crate::frf_points::FrfPoints;
use crate::frf_stats::{
    check_comparison_size, check_reference_size, compare_frfs, frf_distance, ComparisonOptions,
    FrfComparison, FrfDistance, FrfMember, FrfStatsError, SetName,
};
use crate::recording::Recording;
use crate::spectral::{frequency_response, Frf, FrfOptions, SpectralError};
use std::borrow::Cow;

/// What one FRF of a set is.
#[derive(Debug, Clone, Copy)]
pub enum FrfSource<'a> {
    /// A recording: its FRF is computed with the request's FRF options.
    Recording(&'a Recording),
    /// An FRF already computed (a stored recording's, a group member's).
    Analysed(&'a Frf),
    /// FRF points on their own, compared as given.
    Points(&'a FrfPoints),
}

/// One FRF of a set: its name (a file, an id) and what it is.
#[derive(Debug, Clone, Copy)]
pub struct NamedSource<'a> {
    pub name: &'a str,
    pub source: FrfSource<'a>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrfStatsRequestError {
    /// Member `field` (`a[2]`)'s FRF could not be computed; the field is the
    /// inner error's (the FRF options, the recording's fields).
    #[error("{field} ({name}): {error}")]
    Member {
        field: String,
        name: String,
        error: Box<SpectralError>,
    },
    #[error(transparent)]
    Stats(#[from] FrfStatsError),
}

impl InputError for FrfStatsRequestError {
    fn field(&self) -> Cow<'_, str> {
        match self {
            FrfStatsRequestError::Member { error, .. } => error.field(),
            FrfStatsRequestError::Stats(e) => e.field(),
        }
    }

    fn kind(&self) -> ErrorKind {
        match self {
            FrfStatsRequestError::Member { error, .. } => error.kind(),
            FrfStatsRequestError::Stats(e) => e.kind(),
        }
    }
}

/// The FRF of `source`, named as member `field`.
fn member(
    field: impl Fn() -> String,
    source: &NamedSource<'_>,
    frf_options: &FrfOptions,
) -> Result<FrfMember, FrfStatsRequestError> {
    let data = match source.source {
        FrfSource::Recording(recording) => {
            let frf = frequency_response(recording, frf_options).map_err(|e| {
                FrfStatsRequestError::Member {
                    field: field(),
                    name: source.name.to_string(),
                    error: Box::new(e),
                }
            })?;
            FrfData::from_frf(&frf)
        }
        FrfSource::Analysed(frf) => FrfData::from_frf(frf),
        FrfSource::Points(points) => points.frf_data(),
    };
    Ok(FrfMember {
        name: source.name.to_string(),
        data,
    })
}

fn members(
    set: SetName,
    sources: &[NamedSource<'_>],
    frf_options: &FrfOptions,
) -> Result<Vec<FrfMember>, FrfStatsRequestError> {
    sources
        .iter()
        .enumerate()
        .map(|(index, source)| member(|| format!("{set}[{index}]"), source, frf_options))
        .collect()
}

/// The permutation test of sets `a` and `b` (sizes and options checked
/// before any FRF is computed).
pub fn compare_sources(
    a: &[NamedSource<'_>],
    b: &[NamedSource<'_>],
    frf_options: &FrfOptions,
    options: &ComparisonOptions,
    cancel: &Cancel,
) -> Result<FrfComparison, FrfStatsRequestError> {
    check_comparison_size(a.len(), b.len(), options)?;
    let a = members(SetName::A, a, frf_options)?;
    let b = members(SetName::B, b, frf_options)?;
    Ok(compare_frfs(&a, &b, options, cancel)?)
}

/// The Mahalanobis distance of `frf` to the group `reference` (its size
/// checked before any FRF is computed).
pub fn distance_to_reference(
    frf: &NamedSource<'_>,
    reference: &[NamedSource<'_>],
    frf_options: &FrfOptions,
) -> Result<FrfDistance, FrfStatsRequestError> {
    check_reference_size(reference.len())?;
    let reference = members(SetName::Reference, reference, frf_options)?;
    let frf = member(|| "frf".into(), frf, frf_options)?;
    Ok(frf_distance(&frf, &reference)?)
}
