//! The whole identification of one recording in one call: recording → cycles
//! → spectra → FRF → fit; and of a group of recordings: their FRFs →
//! the group average → the fit with the group's body. The CLI and the HTTP
//! service both go through here, so that they cannot disagree on how a
//! recording is fitted.

use crate::anthropometrics::{AnthropometricsError, Body, Subject};
use crate::cancel::Cancel;
use crate::error::{nested, ErrorKind, InputError};
use crate::fit::bootstrap::{Bootstrap, BootstrapError, Resampling};
use crate::fit::{fit_outputs, fit_with_vaf, FitError, FitOptions, FitReport, FrfData};
use crate::group::{fit_group, group_average, mean_body, GroupError, GroupFrf};
use crate::model::{Model, StimulusKind};
use crate::quality;
use crate::recording::{Recording, RecordingError};
use crate::spectral::{
    frequency_response, CycleSpectra, Frf, FrfOptions, SpectralError, StimulusFrfs,
};
use std::borrow::{Borrow, Cow};

/// The FRF of a recording and the model fitted to it.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingFit {
    pub frf: Frf,
    pub fit: FitReport,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    #[error(transparent)]
    Recording(#[from] RecordingError),
    #[error(transparent)]
    Spectral(#[from] SpectralError),
    #[error(transparent)]
    Fit(#[from] FitError),
    /// Not a source: the message already holds the subject error's.
    #[error("subject.{0}")]
    Subject(AnthropometricsError),
    #[error("subject: the fit needs the subject's body: give {{\"mass_kg\", \"height_m\"}} or {{\"m_kg\", \"h_m\", \"J_kgm2\"}} in the recording or the request")]
    NoSubject,
    #[error(transparent)]
    Group(#[from] GroupError),
    #[error(transparent)]
    Bootstrap(#[from] BootstrapError),
    #[error("subject: recording {member:?} of the group has no subject; the group is fitted with the mean of its members' m, h and J, or give one subject in the request")]
    MemberWithoutSubject { member: String },
}

impl From<AnthropometricsError> for AnalysisError {
    fn from(error: AnthropometricsError) -> Self {
        AnalysisError::Subject(error)
    }
}

impl InputError for AnalysisError {
    /// The offending field, as the recording and fit errors name it.
    fn field(&self) -> Cow<'_, str> {
        match self {
            AnalysisError::Recording(e) => e.field(),
            AnalysisError::Spectral(e) => e.field(),
            AnalysisError::Fit(e) => e.field(),
            AnalysisError::Subject(e) => nested("subject", &e.field()).into(),
            AnalysisError::NoSubject | AnalysisError::MemberWithoutSubject { .. } => {
                "subject".into()
            }
            AnalysisError::Group(e) => e.field(),
            AnalysisError::Bootstrap(e) => e.field(),
        }
    }

    /// Malformed input (HTTP 400) or semantically invalid (HTTP 422).
    fn kind(&self) -> ErrorKind {
        match self {
            AnalysisError::Recording(e) => e.kind(),
            AnalysisError::Spectral(e) => e.kind(),
            _ => ErrorKind::Invalid,
        }
    }
}

/// The FRF of `recording` and `model` fitted to it, with the VAF against the
/// cycle-averaged series. `subject` overrides the recording's own subject.
pub fn fit_recording(
    recording: &Recording,
    frf_options: &FrfOptions,
    model: &dyn Model,
    subject: Option<&Subject>,
    options: &FitOptions,
    cancel: &Cancel,
) -> Result<RecordingFit, AnalysisError> {
    let (frf, fit) = fit_recording_with(
        recording,
        || frequency_response(recording, frf_options),
        model,
        subject,
        options,
        cancel,
    )?;
    Ok(RecordingFit { frf, fit })
}

/// [`fit_recording`] with the FRF from `frf`: for a caller that holds the
/// recording validated ([`crate::spectral::frequency_response_valid`]) or
/// its FRF already. The subject is checked before `frf` is called, as in
/// [`fit_recording`]; the FRF comes back with the fit.
pub fn fit_recording_with<F: Borrow<Frf>>(
    recording: &Recording,
    frf: impl FnOnce() -> Result<F, SpectralError>,
    model: &dyn Model,
    subject: Option<&Subject>,
    options: &FitOptions,
    cancel: &Cancel,
) -> Result<(F, FitReport), AnalysisError> {
    // The model's stimulus, the subject and (then) the spectra, cheapest first.
    stimulus_matches(model, recording.stimulus_kind)?;
    // A family whose H uses no subject quantity (`impedance`) needs no
    // subject; its report states the reference body it was not used with.
    let unused = Subject::Body(crate::model::REFERENCE_BODY);
    let subject = subject
        .or(recording.subject.as_ref())
        .or(model.fixed().is_empty().then_some(&unused))
        .ok_or(AnalysisError::NoSubject)?;
    subject.body()?;
    let frf = frf()?;
    let fit = fit_frf(frf.borrow(), model, subject, options, cancel)?;
    Ok((frf, fit))
}

/// `model` fitted to an FRF already computed from a recording, for the
/// body of `subject`, with the VAF against the FRF's cycle-averaged series:
/// the second half of [`fit_recording`], for a caller that keeps the FRF.
pub fn fit_frf(
    frf: &Frf,
    model: &dyn Model,
    subject: &Subject,
    options: &FitOptions,
    cancel: &Cancel,
) -> Result<FitReport, AnalysisError> {
    let body = subject.body()?;
    stimulus_matches(model, frf.stimulus_kind)?;
    if let (Some(frfs), 2) = (&frf.frfs, model.outputs().len()) {
        return fit_stimuli(frfs, model, &body, options, cancel);
    }
    let by_harmonic = harmonic_band(frf, options);
    let mut fit = fit_with_vaf(
        model,
        &body,
        &FrfData::from_frf(frf),
        &frf.cycle_average,
        &by_harmonic,
        cancel,
    )?;
    // Reported as asked, except that a low end below the lowest FRF point
    // (the default 0) is reported as that point's frequency.
    fit.band_hz = [
        options
            .band_hz
            .0
            .max(by_harmonic.band_hz.0.min(options.band_hz.1)),
        options.band_hz.1,
    ];
    fit.warnings = quality::fit_warnings(&frf.warnings, &fit, Some(frf.sample_rate_hz));
    Ok(fit)
}

/// `options` with the band as [`band_by_harmonic`] gives it for `frf`:
/// what the fit of a recording's FRF is run with.
fn harmonic_band(frf: &Frf, options: &FitOptions) -> FitOptions {
    FitOptions {
        band_hz: band_by_harmonic(frf, options.band_hz),
        ..options.clone()
    }
}

/// The cycle bootstrap ([`crate::fit::bootstrap`]) of `fit`, the fit of
/// `model` with `options` to `frf`, the FRF of `recording`: its
/// `ci95_bootstrap`, `ci95_bootstrap_basic`, `ci95_bootstrap_expanded`,
/// `bootstrap_bias` and `bootstrap` are set. Each resample's FRF is that of
/// the cycles drawn ([`CycleSpectra`]); the refits run on every core the
/// process may use.
pub fn bootstrap_fit(
    recording: &Recording,
    frf: &Frf,
    fit: &mut FitReport,
    model: &dyn Model,
    options: &FitOptions,
    bootstrap: &Bootstrap,
    cancel: &Cancel,
) -> Result<(), AnalysisError> {
    let cycles = frf.cycles.cycles_analysed;
    if cycles < 2 {
        return Err(BootstrapError::TooFewCycles { cycles }.into());
    }
    let stimulus = recording.stimulus_series()?;
    let spectra = CycleSpectra::of_frf(recording, &stimulus, frf);
    let frf_of = |picks: &[usize]| FrfData::from_points(&spectra.frf_points(picks));
    let resampling = Resampling {
        cycles,
        frf_of: &frf_of,
        threads: std::thread::available_parallelism().map_or(1, std::num::NonZero::get),
    };
    let (intervals, summary) = crate::fit::bootstrap::bootstrap(
        model,
        fit,
        &harmonic_band(frf, options),
        &resampling,
        bootstrap,
        cancel,
    )?;
    fit.ci95_bootstrap = Some(intervals.percentile);
    fit.ci95_bootstrap_basic = Some(intervals.basic);
    fit.ci95_bootstrap_expanded = Some(intervals.expanded);
    fit.bootstrap_bias = Some(intervals.bias);
    fit.bootstrap = Some(summary);
    Ok(())
}

/// A two-output family (`ic-dual`) fitted to the two FRFs of a trial with
/// two stimuli at once ([`fit_outputs`]), the support stimulus' FRF for
/// its first output and the visual one's for its second. The band is taken
/// as given: the two FRFs lie on different lines, so no one FRF's points
/// stand for it. No VAF: eq. 6 compares the time series of one stimulus.
fn fit_stimuli(
    frfs: &StimulusFrfs,
    model: &dyn Model,
    body: &Body,
    options: &FitOptions,
    cancel: &Cancel,
) -> Result<FitReport, AnalysisError> {
    let data = [
        FrfData::from_frf(&frfs.support),
        FrfData::from_frf(&frfs.visual),
    ];
    let report = fit_outputs(model, body, &data, options, cancel)?;
    let mut fit = report.fit;
    fit.outputs = Some(report.outputs);
    let inherited: Vec<quality::Warning> = frfs
        .support
        .warnings
        .iter()
        .chain(&frfs.visual.warnings)
        .cloned()
        .collect();
    fit.warnings = quality::fit_warnings(&inherited, &fit, Some(frfs.support.sample_rate_hz));
    Ok(fit)
}

/// A model predicts the FRF over one kind of stimulus (an angle for the
/// balance families, a torque for `impedance`): a recording of the other
/// kind is refused by name, before any work.
fn stimulus_matches(model: &dyn Model, kind: StimulusKind) -> Result<(), FitError> {
    let output = &model.outputs()[0];
    if output.stimulus_kind == kind {
        return Ok(());
    }
    let allowed: Vec<&str> = crate::model::MODELS
        .iter()
        .filter(|m| m.outputs()[0].stimulus_kind == kind)
        .map(|m| m.name())
        .collect();
    Err(FitError::Invalid {
        field: "model".to_owned(),
        reason: format!(
            "{} predicts {} ({}), but the recording's stimulus_kind is {}; models for that stimulus: {}",
            model.name(),
            output.description,
            output.unit,
            kind,
            allowed.join(", ")
        ),
    })
}

/// The band `(low, high)` in Hz as the frequencies of the first and last FRF
/// points it holds, the points chosen by harmonic index: harmonics
/// k_low = ⌈low/f0⌉ … k_high = ⌊high/f0⌋ (up to rounding of the division),
/// and a point (one harmonic, or a group of them) belongs when its mean
/// harmonic lies in that range, an integer comparison. The fit's own
/// frequency test then holds exactly these points, whatever the rounding of
/// k·f0 (a band edge on a harmonic is never lost to it). With fewer than two
/// points the band is left as given for the fit to refuse.
pub(crate) fn band_by_harmonic(frf: &Frf, (low, high): (f64, f64)) -> (f64, f64) {
    let f0 = frf.fundamental_hz;
    let valid = low.is_finite() && high.is_finite() && 0.0 <= low && low < high && f0 > 0.0;
    if !valid {
        return (low, high);
    }
    let k_low = (low / f0 * (1.0 - 1e-12)).ceil();
    let k_high = (high / f0 * (1.0 + 1e-12)).floor();
    let inside: Vec<f64> = frf
        .frequencies
        .iter()
        .filter(|p| {
            let count = p.harmonics.len() as f64;
            let sum = p.harmonics.iter().sum::<usize>() as f64;
            count > 0.0 && sum >= k_low * count && sum <= k_high * count
        })
        .map(|p| p.f_hz)
        .collect();
    match (inside.first(), inside.last()) {
        (Some(&first), Some(&last)) if first < last => (first, last),
        _ => (low, high),
    }
}

/// The averaged FRF of `members` (name, recording), each analysed with
/// `frf_options`; they must share their frequency grid.
pub fn average_recordings(
    label: &str,
    members: &[(&str, &Recording)],
    frf_options: &FrfOptions,
) -> Result<GroupFrf, AnalysisError> {
    let frfs = members
        .iter()
        .map(|(_, recording)| frequency_response(recording, frf_options))
        .collect::<Result<Vec<Frf>, _>>()?;
    let named: Vec<(&str, &Frf)> = members.iter().map(|(name, _)| *name).zip(&frfs).collect();
    Ok(group_average(label, &named)?)
}

/// The pendulum a group is fitted with: `subject` when given, else the mean
/// of the members' bodies ([`mean_body`]), each member needing a subject.
/// `members` pairs each member's name with its subject, if it has one.
pub fn group_body(
    members: &[(&str, Option<&Subject>)],
    subject: Option<&Subject>,
) -> Result<Body, AnalysisError> {
    if let Some(subject) = subject {
        return Ok(subject.body()?);
    }
    let bodies = members
        .iter()
        .map(|(name, member_subject)| {
            member_subject
                .ok_or_else(|| AnalysisError::MemberWithoutSubject {
                    member: name.to_string(),
                })?
                .body()
                .map_err(AnalysisError::from)
        })
        .collect::<Result<Vec<Body>, _>>()?;
    mean_body(&bodies).ok_or(AnalysisError::Group(GroupError::Empty))
}

/// The one group-fit rule, shared by `POST /v1/groups/{id}/fits`,
/// `swayid group --fit` and `swayid batch`: `model` fitted to the group's
/// averaged FRF with the pendulum of [`group_body`] and the fit options
/// given for the group (never one member's).
pub fn fit_group_frf(
    group: &GroupFrf,
    members: &[(&str, Option<&Subject>)],
    subject: Option<&Subject>,
    model: &dyn Model,
    options: &FitOptions,
    cancel: &Cancel,
) -> Result<FitReport, AnalysisError> {
    let body = group_body(members, subject)?;
    Ok(fit_group(group, model, &body, options, cancel)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn analysis_errors_name_the_request_field() {
        let cases: [(AnalysisError, &str, ErrorKind); 6] = [
            (AnalysisError::NoSubject, "subject", ErrorKind::Invalid),
            (
                AnalysisError::MemberWithoutSubject { member: "a".into() },
                "subject",
                ErrorKind::Invalid,
            ),
            (
                crate::anthropometrics::HEIGHT_M
                    .check(0.0)
                    .unwrap_err()
                    .into(),
                "subject.height_m",
                ErrorKind::Invalid,
            ),
            (
                RecordingError::JsonSyntax {
                    field: "recording".into(),
                    message: "EOF".into(),
                }
                .into(),
                "recording",
                ErrorKind::Malformed,
            ),
            (
                SpectralError::PointsPerDecade { value: 0.0 }.into(),
                "points_per_decade",
                ErrorKind::Invalid,
            ),
            (
                GroupError::Empty.into(),
                "recording_ids",
                ErrorKind::Invalid,
            ),
        ];
        for (error, field, kind) in cases {
            assert_eq!(
                (error.field(), error.kind()),
                (field.into(), kind),
                "{error}"
            );
        }
        // The subject's message is given once, under its path.
        let e = AnalysisError::from(crate::anthropometrics::HEIGHT_M.check(175.0).unwrap_err());
        assert_eq!(
            e.to_string(),
            "subject.height_m: 175 m is outside the human range 0.5 to 2.5 m; did you give cm?"
        );
        assert!(std::error::Error::source(&e).is_none());
    }
}
