//! A joint fit over several members of one subject, each one condition, as
//! both shells ask for it: a member is a recording (its FRF computed with
//! the request's FRF options, VAF against its cycle average), a group (its
//! averaged FRF, as a group fit reads it) or FRF points given on their own
//! (no VAF); the one subject is the request's, else the members' own, which
//! must agree. The fit itself is [`crate::fit::fit_joint`].

use crate::anthropometrics::{AnthropometricsError, Body, Subject};
use crate::app::analysis::{band_by_harmonic, group_body, AnalysisError};
use crate::cancel::Cancel;
use crate::error::{nested, ErrorKind, InputError};
use crate::fit::{fit_joint, FitOptions, FrfData, JointCondition, JointFitError, JointFitReport};
use crate::group::GroupFrf;
use crate::model::Model;
use crate::recording::Recording;
use crate::spectral::{frequency_response, Frf, FrfOptions};
use std::borrow::Cow;

/// What one member of a joint fit is.
#[derive(Debug, Clone, Copy)]
pub enum MemberSource<'a> {
    /// A recording: its FRF is computed with the request's FRF options.
    Recording(&'a Recording),
    /// A group's averaged FRF, with its members' names and subjects (its
    /// body is their mean, as for a group fit).
    Group {
        frf: &'a GroupFrf,
        members: &'a [(&'a str, Option<&'a Subject>)],
    },
    /// A recording's FRF already computed (a batch study keeps them), with
    /// the recording's subject: as [`MemberSource::Recording`] without
    /// computing it again.
    Analysed {
        frf: &'a Frf,
        subject: Option<&'a Subject>,
    },
    /// FRF points on their own (an FRF document): no time series, so no VAF.
    Frf {
        data: &'a FrfData,
        subject: Option<&'a Subject>,
    },
}

/// One member: its condition name and what it is.
#[derive(Debug, Clone, Copy)]
pub struct JointMember<'a> {
    pub condition: &'a str,
    pub source: MemberSource<'a>,
}

/// A finished joint fit: the report, and the FRF computed for each
/// recording member (None for the other members), in member order.
#[derive(Debug, Clone, PartialEq)]
pub struct JointFit {
    pub frfs: Vec<Option<Frf>>,
    pub report: JointFitReport,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum JointError {
    /// Member `index`'s recording, FRF or group could not be analysed; the
    /// field is the inner error's (the FRF options, the recording's fields).
    #[error("members[{index}] ({condition}): {error}")]
    Member {
        index: usize,
        condition: String,
        error: Box<AnalysisError>,
    },
    #[error(transparent)]
    Fit(#[from] JointFitError),
    /// Not a source: the message already holds the subject error's.
    #[error("subject.{0}")]
    Subject(AnthropometricsError),
    #[error("subject: members[{index}] ({condition}) has no subject; a joint fit is of one person: give the subject in the request, or in every member")]
    NoSubject { index: usize, condition: String },
    #[error("subject: members[{index}] ({condition}) has the body {body:?} but members[0] has {first:?}; a joint fit is of one person: give one subject in the request")]
    SubjectMismatch {
        index: usize,
        condition: String,
        body: Body,
        first: Body,
    },
}

impl InputError for JointError {
    fn field(&self) -> Cow<'_, str> {
        match self {
            JointError::Member { error, .. } => error.field(),
            JointError::Fit(e) => e.field(),
            JointError::Subject(e) => nested("subject", &e.field()).into(),
            JointError::NoSubject { .. } | JointError::SubjectMismatch { .. } => "subject".into(),
        }
    }

    fn kind(&self) -> ErrorKind {
        match self {
            JointError::Member { error, .. } => error.kind(),
            _ => ErrorKind::Invalid,
        }
    }
}

impl JointError {
    /// The work was stopped by its [`Cancel`], not refused.
    pub fn is_cancelled(&self) -> bool {
        match self {
            JointError::Fit(e) => e.is_cancelled(),
            JointError::Member { error, .. } => {
                matches!(error.as_ref(), AnalysisError::Fit(e) if e.is_cancelled())
            }
            _ => false,
        }
    }
}

/// The one body of the joint fit: `subject` when given, else every
/// member's own (a recording's subject, a group's mean body, an FRF's
/// subject), which must all be the same.
fn joint_body(members: &[JointMember<'_>], subject: Option<&Subject>) -> Result<Body, JointError> {
    if let Some(subject) = subject {
        return subject.body().map_err(JointError::Subject);
    }
    let mut first: Option<Body> = None;
    for (index, member) in members.iter().enumerate() {
        let no_subject = || JointError::NoSubject {
            index,
            condition: member.condition.to_string(),
        };
        let wrap = |error: AnalysisError| JointError::Member {
            index,
            condition: member.condition.to_string(),
            error: Box::new(error),
        };
        let body = match member.source {
            MemberSource::Recording(recording) => recording
                .subject
                .as_ref()
                .ok_or_else(no_subject)?
                .body()
                .map_err(|e| wrap(e.into()))?,
            MemberSource::Group { members, .. } => group_body(members, None).map_err(wrap)?,
            MemberSource::Frf { subject, .. } | MemberSource::Analysed { subject, .. } => subject
                .ok_or_else(no_subject)?
                .body()
                .map_err(|e| wrap(e.into()))?,
        };
        match first {
            None => first = Some(body),
            Some(first) if first != body => {
                return Err(JointError::SubjectMismatch {
                    index,
                    condition: member.condition.to_string(),
                    body,
                    first,
                })
            }
            Some(_) => {}
        }
    }
    first.ok_or(JointError::Fit(JointFitError::NoConditions))
}

/// `model` fitted jointly to `members` (one subject): recordings' FRFs
/// computed with `frf_options` and fitted over the band chosen by harmonic
/// (as a single recording's fit is), the parameters in `per_condition`
/// (None: the model's default) per condition, the rest shared.
pub fn fit_joint_members(
    members: &[JointMember<'_>],
    frf_options: &FrfOptions,
    model: &dyn Model,
    subject: Option<&Subject>,
    per_condition: Option<&[String]>,
    options: &FitOptions,
    cancel: &Cancel,
) -> Result<JointFit, JointError> {
    // Names, count and subject are checked before any spectrum is computed.
    crate::fit::joint::check_condition_names(members.iter().map(|m| m.condition))?;
    let body = joint_body(members, subject)?;
    let mut prepared = Vec::with_capacity(members.len());
    for (index, member) in members.iter().enumerate() {
        prepared.push(match member.source {
            MemberSource::Recording(recording) => {
                let frf =
                    frequency_response(recording, frf_options).map_err(|e| JointError::Member {
                        index,
                        condition: member.condition.to_string(),
                        error: Box::new(e.into()),
                    })?;
                let data = FrfData::from_frf(&frf);
                Prepared::Recording(Cow::Owned(frf), data)
            }
            MemberSource::Analysed { frf, .. } => {
                Prepared::Recording(Cow::Borrowed(frf), FrfData::from_frf(frf))
            }
            MemberSource::Group { frf, .. } => Prepared::Group(
                frf,
                FrfData::from_points(frf.frequencies.iter().map(|p| &p.mean)),
            ),
            MemberSource::Frf { data, .. } => Prepared::Frf(data),
        });
    }
    let conditions: Vec<JointCondition<'_>> = members
        .iter()
        .zip(&prepared)
        .map(|(member, prepared)| match prepared {
            Prepared::Recording(frf, data) => JointCondition {
                name: member.condition,
                data,
                cycle: Some(&frf.cycle_average),
                band_hz: Some(band_by_harmonic(frf, options.band_hz)),
                inherited_warnings: &frf.warnings,
                sample_rate_hz: Some(frf.sample_rate_hz),
            },
            Prepared::Group(group, data) => JointCondition {
                cycle: Some(&group.cycle_average),
                ..JointCondition::frf(member.condition, data)
            },
            Prepared::Frf(data) => JointCondition::frf(member.condition, data),
        })
        .collect();
    let report = fit_joint(model, &body, &conditions, per_condition, options, cancel)?;
    drop(conditions);
    let frfs = prepared
        .into_iter()
        .map(|p| match p {
            Prepared::Recording(Cow::Owned(frf), _) => Some(frf),
            Prepared::Recording(Cow::Borrowed(_), _) => None,
            Prepared::Group(..) | Prepared::Frf(_) => None,
        })
        .collect();
    Ok(JointFit { frfs, report })
}

/// A member's FRF points as the fit reads them, with what they came from.
// At most `MAX_JOINT_MEMBERS` of them, built once per fit: boxing the large
// variant would buy nothing.
#[allow(clippy::large_enum_variant)]
enum Prepared<'a> {
    /// A recording's FRF: computed here (owned) or given (borrowed).
    Recording(Cow<'a, Frf>, FrfData),
    Group(&'a GroupFrf, FrfData),
    Frf(&'a FrfData),
}
