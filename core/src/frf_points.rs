//! FRF points given directly instead of a recording: a published or
//! normative FRF, or one computed by another tool, to be fitted by the same
//! weighted log error (eqs. 4–5 of Pasma et al. 2018) as an FRF swayid
//! computed itself.
//!
//! Two ways in, one document:
//! - CSV with the header `f_hz,re,im[,coherence]` or
//!   `f_hz,gain,phase_deg[,coherence]` (gain |H| unitless, phase in
//!   degrees), read with a recording's CSV rules (separator from the header,
//!   decimal comma with semicolons; lines starting with `#` are comments);
//! - JSON `{"points": [{"f_hz", "re", "im" | "gain", "phase_deg",
//!   "coherence"?}], "subject"?, "label"?}`.
//!
//! A point without coherence has γ² = 1 (every point weighs by 1/(1 + f)
//! alone). Points are kept in the form they were given, so a stored document
//! reads back to the same bits; H = re + i·im, or
//! gain·(cos φ + i·sin φ) with φ = phase_deg·π/180. Frequencies must
//! increase from point to point. The bounds are [`crate::limits`]'s
//! `MAX_FRF_POINTS`, `MIN_FRF_GAIN`, `MAX_FRF_GAIN` and
//! `MAX_FRF_FREQUENCY_HZ`, checked before anything is fitted.

use crate::anthropometrics::{AnthropometricsError, Subject};
use crate::error::{nested, serde_field, ErrorKind, InputError};
use crate::fit::{FrfData, FrfSample};
use crate::limits::{
    self, LimitError, MAX_ABS_ANGLE_DEG, MAX_FRF_FREQUENCY_HZ, MAX_FRF_GAIN, MAX_FRF_POINTS,
    MIN_FRF_GAIN,
};
use crate::recording::csv::read_numbers;
use crate::recording::RecordingError;
use crate::units::AngleUnit;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// The response at one frequency, in the form it was given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointValue {
    /// Real and imaginary part of H (unitless).
    ReIm { re: f64, im: f64 },
    /// |H| (unitless) and arg H in degrees.
    GainPhase { gain: f64, phase_deg: f64 },
}

/// One FRF point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuredPoint {
    pub f_hz: f64,
    pub value: PointValue,
    /// γ² in [0, 1]; `None` (not given) counts as 1.
    pub coherence: Option<f64>,
}

impl MeasuredPoint {
    /// H as a complex number: re + i·im, or gain·(cos φ + i·sin φ) with φ
    /// the phase in radians.
    pub fn h(&self) -> Complex64 {
        match self.value {
            PointValue::ReIm { re, im } => Complex64::new(re, im),
            PointValue::GainPhase { gain, phase_deg } => {
                let phase = phase_deg * AngleUnit::Deg.to_radians_factor();
                Complex64::new(gain * phase.cos(), gain * phase.sin())
            }
        }
    }

    /// γ², 1 when not given.
    pub fn coherence_or_one(&self) -> f64 {
        self.coherence.unwrap_or(1.0)
    }
}

/// FRF points to fit, with the subject and a label if the document gives them.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfPoints {
    /// Ascending in frequency.
    pub points: Vec<MeasuredPoint>,
    pub subject: Option<Subject>,
    pub label: Option<String>,
}

/// What is wrong with FRF points; each names its field (`points[3].im` in
/// JSON, `im[3]` for the CSV row 3 after the header) and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrfPointsError {
    #[error("{field}: malformed JSON: {message}")]
    JsonSyntax { field: String, message: String },
    #[error("{field}: {message}")]
    JsonShape { field: String, message: String },
    /// CSV syntax, or a cell that is not a number (the recording's errors).
    #[error(transparent)]
    Csv(RecordingError),
    #[error("csv: the header is {found:?}; FRF points need the columns f_hz,re,im[,coherence] or f_hz,gain,phase_deg[,coherence] (gain |H| unitless, phase in degrees)")]
    CsvHeader { found: Vec<String> },
    #[error("{field}: missing{at}; every point needs {needed}")]
    Missing {
        field: String,
        at: String,
        needed: &'static str,
    },
    #[error("{field}: give one form of H per point: re and im, or gain and phase_deg, not both")]
    BothForms { field: String },
    #[error("{field}: {value}{at} is not allowed; allowed: {allowed}")]
    OutOfRange {
        field: String,
        value: f64,
        at: String,
        allowed: String,
    },
    #[error("{field}: {f_hz} Hz{at} is not above the point before it ({previous_hz} Hz); points must be in increasing frequency")]
    NotIncreasing {
        field: String,
        f_hz: f64,
        previous_hz: f64,
        at: String,
    },
    #[error("points: no FRF points; at least one is needed")]
    Empty,
    /// Reading stopped at the first row past the bound.
    #[error("points: the file has more than {max} rows of points; allowed: at most {max}")]
    TooManyRows { max: usize },
    #[error("{0}")]
    Limit(#[from] LimitError),
    /// Not a source: the message already holds the subject error's.
    #[error("subject.{0}")]
    Subject(AnthropometricsError),
}

impl InputError for FrfPointsError {
    fn field(&self) -> Cow<'_, str> {
        match self {
            FrfPointsError::JsonSyntax { field, .. }
            | FrfPointsError::JsonShape { field, .. }
            | FrfPointsError::Missing { field, .. }
            | FrfPointsError::BothForms { field }
            | FrfPointsError::OutOfRange { field, .. }
            | FrfPointsError::NotIncreasing { field, .. } => field.as_str().into(),
            FrfPointsError::Csv(e) => e.field(),
            FrfPointsError::CsvHeader { .. } => "csv".into(),
            FrfPointsError::Empty | FrfPointsError::TooManyRows { .. } => "points".into(),
            FrfPointsError::Limit(e) => e.field(),
            FrfPointsError::Subject(e) => nested("subject", &e.field()).into(),
        }
    }

    /// Malformed: JSON or CSV syntax; everything else parses but is not
    /// usable.
    fn kind(&self) -> ErrorKind {
        match self {
            FrfPointsError::JsonSyntax { .. } => ErrorKind::Malformed,
            FrfPointsError::Csv(e) => e.kind(),
            _ => ErrorKind::Invalid,
        }
    }
}

/// A point as JSON holds it: every member optional, so that a missing one
/// is named by [`FrfPoints::validated`] with what the point needs.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PointJson {
    f_hz: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    re: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    im: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    gain: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    phase_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    coherence: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct DocumentJson {
    points: Vec<PointJson>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    subject: Option<Subject>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    label: Option<String>,
}

/// Where a point came from, for naming its fields in errors.
#[derive(Clone, Copy)]
enum Source<'a> {
    /// `points[i].name`.
    Json,
    /// `name[i]` with the line of each row.
    Csv(&'a [u64]),
}

impl Source<'_> {
    fn field(&self, index: usize, name: &str) -> String {
        match self {
            Source::Json => format!("points[{index}].{name}"),
            Source::Csv(_) => format!("{name}[{index}]"),
        }
    }

    fn point(&self, index: usize) -> String {
        match self {
            Source::Json => format!("points[{index}]"),
            Source::Csv(_) => format!("row {index}"),
        }
    }

    fn at(&self, index: usize) -> String {
        match self {
            Source::Json => String::new(),
            Source::Csv(lines) => lines
                .get(index)
                .map_or_else(String::new, |line| format!(" on line {line}")),
        }
    }
}

/// Serialises in the form given: the canonical JSON document.
impl Serialize for FrfPoints {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let points = self
            .points
            .iter()
            .map(|p| {
                let (re, im, gain, phase_deg) = match p.value {
                    PointValue::ReIm { re, im } => (Some(re), Some(im), None, None),
                    PointValue::GainPhase { gain, phase_deg } => {
                        (None, None, Some(gain), Some(phase_deg))
                    }
                };
                PointJson {
                    f_hz: Some(p.f_hz),
                    re,
                    im,
                    gain,
                    phase_deg,
                    coherence: p.coherence,
                }
            })
            .collect();
        DocumentJson {
            points,
            subject: self.subject,
            label: self.label.clone(),
        }
        .serialize(serializer)
    }
}

/// The CSV header forms: their columns of H.
const RE_IM: [&str; 2] = ["re", "im"];
const GAIN_PHASE: [&str; 2] = ["gain", "phase_deg"];

impl FrfPoints {
    /// Reads FRF points from text: JSON when it starts with `{`, CSV otherwise.
    pub fn from_text(text: &str) -> Result<FrfPoints, FrfPointsError> {
        let body = text.strip_prefix('\u{feff}').unwrap_or(text);
        if body.trim_start().starts_with('{') {
            FrfPoints::from_json_str(body)
        } else {
            FrfPoints::from_csv_str(text)
        }
    }

    /// Reads and validates the JSON document.
    pub fn from_json_str(text: &str) -> Result<FrfPoints, FrfPointsError> {
        if text.trim_start().starts_with('[') {
            return Err(FrfPointsError::JsonShape {
                field: "points".into(),
                message: "FRF points are a JSON object {\"points\": [...]}, not an array".into(),
            });
        }
        let mut deserializer = serde_json::Deserializer::from_str(text);
        let document: DocumentJson = serde_path_to_error::deserialize(&mut deserializer)
            .map_err(|e| json_error(&e.path().to_string(), e.inner()))?;
        deserializer.end().map_err(|e| json_error(".", &e))?;
        limits::check_count("points", document.points.len(), MAX_FRF_POINTS)?;
        if let Some(label) = &document.label {
            limits::check_label("label", label)?;
        }
        if let Some(subject) = &document.subject {
            subject.body().map_err(FrfPointsError::Subject)?;
        }
        Ok(FrfPoints {
            points: validated(&document.points, Source::Json)?,
            subject: document.subject,
            label: document.label,
        })
    }

    /// Reads and validates CSV points (no subject or label: a caller adds them).
    pub fn from_csv_str(text: &str) -> Result<FrfPoints, FrfPointsError> {
        let table = read_numbers(text, Some(b'#'), MAX_FRF_POINTS).map_err(FrfPointsError::Csv)?;
        if table.rows.len() > MAX_FRF_POINTS {
            return Err(FrfPointsError::TooManyRows {
                max: MAX_FRF_POINTS,
            });
        }
        let names: Vec<&str> = table.headers.iter().map(|h| h.trim()).collect();
        let form = match names.as_slice() {
            ["f_hz", a, b] | ["f_hz", a, b, "coherence"] if [*a, *b] == RE_IM => RE_IM,
            ["f_hz", a, b] | ["f_hz", a, b, "coherence"] if [*a, *b] == GAIN_PHASE => GAIN_PHASE,
            _ => {
                return Err(FrfPointsError::CsvHeader {
                    found: table.headers.clone(),
                })
            }
        };
        let lines: Vec<u64> = table.rows.iter().map(|(line, _)| *line).collect();
        let cell = |row: &[f64], i: usize| row.get(i).copied().filter(|v| !v.is_nan());
        let points: Vec<PointJson> = table
            .rows
            .iter()
            .map(|(_, row)| {
                let mut point = PointJson {
                    f_hz: cell(row, 0),
                    coherence: if names.len() == 4 { cell(row, 3) } else { None },
                    ..PointJson::default()
                };
                if form == RE_IM {
                    (point.re, point.im) = (cell(row, 1), cell(row, 2));
                } else {
                    (point.gain, point.phase_deg) = (cell(row, 1), cell(row, 2));
                }
                // A blank coherence cell in a file with the column is a gap,
                // not "1".
                if names.len() == 4 && point.coherence.is_none() {
                    point.coherence = Some(f64::NAN);
                }
                point
            })
            .collect();
        Ok(FrfPoints {
            points: validated(&points, Source::Csv(&lines))?,
            subject: None,
            label: None,
        })
    }

    /// The points as the fit reads them (coherence 1 where not given).
    pub fn frf_data(&self) -> FrfData {
        FrfData {
            points: self
                .points
                .iter()
                .map(|p| FrfSample {
                    f_hz: p.f_hz,
                    h: p.h(),
                    coherence: p.coherence_or_one(),
                })
                .collect(),
        }
    }

    /// Whether any point gives its coherence.
    pub fn coherence_given(&self) -> bool {
        self.points.iter().any(|p| p.coherence.is_some())
    }

    /// The points as FRF points of the spectral analysis, for plotting: gain
    /// and phase (the phase as given, else arg H, unwrapped from the lowest
    /// frequency up), no confidence bands, no harmonics, no spectra (0).
    pub fn spectral_points(&self) -> Vec<crate::spectral::FrfPoint> {
        let mut points: Vec<crate::spectral::FrfPoint> = self
            .points
            .iter()
            .map(|p| {
                let h = p.h();
                let (gain, phase_deg) = match p.value {
                    PointValue::GainPhase { gain, phase_deg } => (gain, phase_deg),
                    PointValue::ReIm { .. } => (h.norm(), h.arg().to_degrees()),
                };
                crate::spectral::FrfPoint {
                    f_hz: p.f_hz,
                    re: h.re,
                    im: h.im,
                    gain,
                    phase_deg,
                    coherence: p.coherence_or_one(),
                    gain_ci95: None,
                    phase_ci95_deg: None,
                    harmonics: Vec::new(),
                    stimulus_psd: 0.0,
                    response_psd: 0.0,
                }
            })
            .collect();
        crate::spectral::unwrap_phase_deg(&mut points);
        points
    }
}

fn json_error(path: &str, error: &serde_json::Error) -> FrfPointsError {
    let message = error.to_string();
    let field = serde_field(path, &message).unwrap_or_else(|| "points".into());
    match error.classify() {
        serde_json::error::Category::Data => FrfPointsError::JsonShape { field, message },
        _ => FrfPointsError::JsonSyntax { field, message },
    }
}

/// The points, each checked: a frequency in (0, MAX_FRF_FREQUENCY_HZ],
/// increasing; one complete form of H with MIN_FRF_GAIN ≤ |H| ≤
/// MAX_FRF_GAIN (and a finite phase within ±MAX_ABS_ANGLE_DEG); γ² in [0, 1].
fn validated(raw: &[PointJson], source: Source<'_>) -> Result<Vec<MeasuredPoint>, FrfPointsError> {
    if raw.is_empty() {
        return Err(FrfPointsError::Empty);
    }
    const NEEDED: &str = "f_hz and either re and im, or gain and phase_deg";
    let mut points = Vec::with_capacity(raw.len());
    let mut previous: Option<f64> = None;
    for (i, p) in raw.iter().enumerate() {
        let field = |name: &str| source.field(i, name);
        let missing = |name: &str| FrfPointsError::Missing {
            field: field(name),
            at: source.at(i),
            needed: NEEDED,
        };
        let out_of_range = |name: &str, value: f64, allowed: String| FrfPointsError::OutOfRange {
            field: field(name),
            value,
            at: source.at(i),
            allowed,
        };
        let f_hz = p.f_hz.ok_or_else(|| missing("f_hz"))?;
        if !(f_hz.is_finite() && f_hz > 0.0 && f_hz <= MAX_FRF_FREQUENCY_HZ) {
            return Err(out_of_range(
                "f_hz",
                f_hz,
                format!("a frequency above 0 and at most {MAX_FRF_FREQUENCY_HZ} Hz"),
            ));
        }
        if let Some(previous_hz) = previous.filter(|&prev| f_hz <= prev) {
            return Err(FrfPointsError::NotIncreasing {
                field: field("f_hz"),
                f_hz,
                previous_hz,
                at: source.at(i),
            });
        }
        previous = Some(f_hz);
        let re_im = p.re.is_some() || p.im.is_some();
        let gain_phase = p.gain.is_some() || p.phase_deg.is_some();
        let gain_allowed = || format!("|H| from {MIN_FRF_GAIN} to {MAX_FRF_GAIN}");
        let value = match (re_im, gain_phase) {
            (true, true) => {
                return Err(FrfPointsError::BothForms {
                    field: source.point(i),
                })
            }
            (false, false) => return Err(missing("re")),
            (true, false) => {
                let re = p.re.ok_or_else(|| missing("re"))?;
                let im = p.im.ok_or_else(|| missing("im"))?;
                for (name, v) in [("re", re), ("im", im)] {
                    if !(v.is_finite() && v.abs() <= MAX_FRF_GAIN) {
                        return Err(out_of_range(
                            name,
                            v,
                            format!(
                                "a finite number with |H| from {MIN_FRF_GAIN} to {MAX_FRF_GAIN}"
                            ),
                        ));
                    }
                }
                let modulus = re.hypot(im);
                if !(MIN_FRF_GAIN..=MAX_FRF_GAIN).contains(&modulus) {
                    return Err(FrfPointsError::OutOfRange {
                        field: field("re"),
                        value: modulus,
                        at: format!("{} (|H| of re, im)", source.at(i)),
                        allowed: gain_allowed(),
                    });
                }
                PointValue::ReIm { re, im }
            }
            (false, true) => {
                let gain = p.gain.ok_or_else(|| missing("gain"))?;
                let phase_deg = p.phase_deg.ok_or_else(|| missing("phase_deg"))?;
                if !(MIN_FRF_GAIN..=MAX_FRF_GAIN).contains(&gain) {
                    return Err(out_of_range("gain", gain, gain_allowed()));
                }
                if !(phase_deg.is_finite() && phase_deg.abs() <= MAX_ABS_ANGLE_DEG) {
                    return Err(out_of_range(
                        "phase_deg",
                        phase_deg,
                        format!("a finite angle within ±{MAX_ABS_ANGLE_DEG} deg"),
                    ));
                }
                PointValue::GainPhase { gain, phase_deg }
            }
        };
        if let Some(c) = p.coherence {
            if c.is_nan() {
                return Err(FrfPointsError::Missing {
                    field: field("coherence"),
                    at: source.at(i),
                    needed: "its coherence when the file has a coherence column (leave the column out for γ² = 1)",
                });
            }
            if !(0.0..=1.0).contains(&c) {
                return Err(out_of_range(
                    "coherence",
                    c,
                    "γ² from 0 to 1 (or leave it out for 1)".into(),
                ));
            }
        }
        points.push(MeasuredPoint {
            f_hz,
            value,
            coherence: p.coherence,
        });
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_csv_forms_and_json_read_the_same_numbers() {
        let re_im = FrfPoints::from_csv_str("f_hz,re,im\n0.05,0.5,-0.25\n0.15,1e-1,2\n").unwrap();
        assert_eq!(
            re_im.points[1],
            MeasuredPoint {
                f_hz: 0.15,
                value: PointValue::ReIm { re: 0.1, im: 2.0 },
                coherence: None
            }
        );
        assert_eq!(re_im.frf_data().points[0].coherence, 1.0);
        // gain 2 at 90°: H = 2·(cos 90° + i sin 90°), computed here by hand.
        let gp = FrfPoints::from_csv_str("f_hz;gain;phase_deg;coherence\n0,05;2;90;0,5\n").unwrap();
        let h = gp.points[0].h();
        assert!((h.re - 0.0).abs() < 1e-15 && (h.im - 2.0).abs() < 1e-15);
        assert_eq!(gp.points[0].coherence, Some(0.5));
        assert_eq!(gp.points[0].f_hz, 0.05);
        let json = FrfPoints::from_json_str(
            r#"{"points": [{"f_hz": 0.05, "gain": 2, "phase_deg": 90, "coherence": 0.5}], "label": "x"}"#,
        )
        .unwrap();
        assert_eq!(json.points, gp.points);
        assert_eq!(json.label.as_deref(), Some("x"));
        // The document writes the form given and reads back to the same value.
        let text = serde_json::to_string(&json).unwrap();
        assert_eq!(
            text,
            r#"{"points":[{"f_hz":0.05,"gain":2.0,"phase_deg":90.0,"coherence":0.5}],"label":"x"}"#
        );
        assert_eq!(FrfPoints::from_text(&text).unwrap(), json);
    }

    #[test]
    fn errors_name_the_field_row_and_column() {
        let cases: [(&str, &str, &str); 10] = [
            ("f_hz,re\n1,2\n", "csv", "the header is [\"f_hz\", \"re\"]"),
            (
                "f_hz,re,im\n0.1,1,0\n0.2,x,1\n",
                "re[1]",
                "\"x\" on line 3 is not a number",
            ),
            ("f_hz,re,im\n0.1,1,\n", "im[0]", "im[0]: missing on line 2"),
            (
                "f_hz,re,im\n0.2,1,0\n0.1,1,0\n",
                "f_hz[1]",
                "0.1 Hz on line 3 is not above the point before it (0.2 Hz)",
            ),
            (
                "f_hz,re,im\n-1,1,0\n",
                "f_hz[0]",
                "-1 on line 2 is not allowed; allowed: a frequency above 0",
            ),
            (
                "f_hz,gain,phase_deg,coherence\n1,1,0,1.5\n",
                "coherence[0]",
                "1.5 on line 2 is not allowed; allowed: γ² from 0 to 1",
            ),
            (
                "f_hz,gain,phase_deg,coherence\n1,1,0,\n",
                "coherence[0]",
                "missing on line 2; every point needs its coherence",
            ),
            (
                "f_hz,gain,phase_deg\n1,0,0\n",
                "gain[0]",
                "0 on line 2 is not allowed; allowed: |H| from 0.000001 to 1000000",
            ),
            ("f_hz,re,im\n1,0,0\n", "re[0]", "|H| of re, im"),
            ("f_hz,re,im\n", "points", "no FRF points"),
        ];
        for (text, field, message) in cases {
            let e = FrfPoints::from_csv_str(text).unwrap_err();
            assert_eq!(e.field(), field, "{e}");
            assert!(e.to_string().contains(message), "{e}");
            assert_eq!(e.kind(), ErrorKind::Invalid, "{e}");
        }
        let json_cases: [(&str, &str, &str); 6] = [
            (
                r#"{"points": [{"f_hz": 1, "re": 1}]}"#,
                "points[0].im",
                "missing; every point needs",
            ),
            (
                r#"{"points": [{"f_hz": 1, "re": 1, "im": 0, "gain": 1}]}"#,
                "points[0]",
                "not both",
            ),
            (
                r#"{"points": [{"f_hz": 1, "re": 1, "im": 0, "coh": 1}]}"#,
                "points[0].coh",
                "unknown field",
            ),
            (
                r#"{"points": [{"f_hz": 1, "gain": 1, "phase_deg": 0}], "subject": {"mass_kg": 75, "height_m": 175}}"#,
                "subject.height_m",
                "did you give cm",
            ),
            (r#"{"points": []}"#, "points", "no FRF points"),
            (r#"[1]"#, "points", "not an array"),
        ];
        for (text, field, message) in json_cases {
            let e = FrfPoints::from_json_str(text).unwrap_err();
            assert_eq!(e.field(), field, "{e}");
            assert!(e.to_string().contains(message), "{e}");
        }
        let e = FrfPoints::from_json_str(r#"{"points": [{"f_hz": 1,"#).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Malformed);
    }

    #[test]
    fn too_many_points_are_refused_while_reading() {
        let mut text = String::from("f_hz,re,im\n");
        for k in 1..=MAX_FRF_POINTS + 5 {
            text.push_str(&format!("{k},1,0\n"));
        }
        let e = FrfPoints::from_csv_str(&text).unwrap_err();
        assert_eq!(e.field(), "points");
        assert_eq!(
            e.to_string(),
            "points: the file has more than 20000 rows of points; allowed: at most 20000"
        );
        // JSON counts its points exactly.
        let points: Vec<String> = (1..=MAX_FRF_POINTS + 1)
            .map(|k| format!(r#"{{"f_hz":{k},"re":1,"im":0}}"#))
            .collect();
        let e = FrfPoints::from_json_str(&format!(r#"{{"points":[{}]}}"#, points.join(",")))
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "points: 20001 items is too many; allowed: at most 20000"
        );
    }
}
