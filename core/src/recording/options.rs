//! How to read a recording file: one set of input options, set the same way
//! from CLI flags, a batch study's `[defaults.recording]` / per-file table and
//! HTTP query parameters, with the same names (the recording's field names;
//! the CLI drops the unit suffix and uses dashes).
//!
//! The options are of two kinds: how the file's text is to be read (columns,
//! units, comment and units rows, decimal comma, gaps, irregular time), and
//! recording fields that replace the file's own or supply what it lacks
//! (sample rate, cycle definition, PRTS, amplitude). Every field is optional;
//! [`InputOptions::or`] layers a per-file table over the defaults.

use super::{Recording, RecordingError};
use crate::recording::markers::{MarkerGeometry, SwayAngle};
use crate::units::{AngleUnit, StimulusKind};
use serde::{Deserialize, Deserializer};

/// Default longest run of missing samples filled by `gaps = "interpolate"`.
pub const DEFAULT_MAX_GAP_SAMPLES: usize = 10;

/// Largest `max_gap_samples` accepted: a gap of more than 10 s at 1 kHz is
/// no longer a dropout that interpolation should hide.
pub const MAX_MAX_GAP_SAMPLES: usize = 10_000;

/// Every way a caller says how a recording file is to be read. As TOML,
/// JSON or a query string every field is optional; names are the
/// recording's.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InputOptions {
    /// Hz. With a time column the two must agree within 0.1 %.
    pub sample_rate_hz: Option<f64>,
    pub cycle_samples: Option<usize>,
    pub skip_cycles: Option<usize>,
    pub start_sample: Option<usize>,
    /// Explicit response-window starts (sample indices): a list in TOML and
    /// JSON, comma-separated in a query string or on the command line.
    #[serde(deserialize_with = "list_or_comma_separated")]
    pub cycle_starts: Option<Vec<usize>>,
    pub stimulus_lag_samples: Option<i64>,
    /// Angle unit of the stimulus and response (default: a units row's, else deg).
    pub unit: Option<AngleUnit>,
    /// `angle` (default) or `torque`: the stimulus column holds a joint
    /// torque in N·m, not converted by `unit` (see [`StimulusKind`]).
    pub stimulus_kind: Option<StimulusKind>,
    /// A named PRTS design (`prts-80`, `prts-242`); `prts` is the older spelling.
    #[serde(alias = "prts")]
    pub preset: Option<String>,
    /// PRTS order, with `state_duration_s`, instead of a preset.
    pub order: Option<u8>,
    /// PRTS state duration, in s (overrides a preset's).
    pub state_duration_s: Option<f64>,
    /// In `unit`; for the ideal PRTS stimulus when the file has none.
    pub stimulus_amplitude_pp: Option<f64>,
    /// The stimulus design as JSON text (`{"kind": "multisine", …}`, see
    /// [`crate::recording::StimulusDesign`]), instead of a PRTS preset.
    pub stimulus_design: Option<String>,
    /// The visual stimulus' design as JSON text, with
    /// `visual_stimulus_column`.
    pub stimulus_visual_design: Option<String>,
    /// Column of the visual-scene angle, a second stimulus on lines
    /// disjoint from the support stimulus' (a name or a 1-based position;
    /// no default: read only when given). CSV, MAT and array files.
    pub visual_stimulus_column: Option<String>,

    /// Column of the support-surface angle: a name or a 1-based position
    /// (default `stimulus`; optional in the file when it is the default).
    pub stimulus_column: Option<String>,
    /// Column of the body-sway angle (default `response`).
    pub response_column: Option<String>,
    /// Column of the time stamps (default `time`; optional when the default).
    pub time_column: Option<String>,
    /// Column of the hip marker's AP displacement (default `hip`).
    pub hip_column: Option<String>,
    /// Column of the shoulder marker's AP displacement (default `shoulder`).
    pub shoulder_column: Option<String>,
    /// Compute the response from hip and shoulder markers: the hip marker's
    /// height above the ankle axis, in m (with `shoulder_height_m`).
    pub hip_height_m: Option<f64>,
    /// The shoulder marker's height above the ankle axis, in m.
    pub shoulder_height_m: Option<f64>,
    /// Body height for the marker geometry, in m (default: the subject's).
    pub marker_body_height_m: Option<f64>,
    /// Which angle the markers give: `com` (default), `leg`, `trunk`.
    pub sway_angle: Option<SwayAngle>,
    /// Older nested form of the marker geometry (batch configs).
    pub markers: Option<MarkerGeometry>,

    /// Lines before the header row that are not part of the table.
    pub skip_rows: Option<usize>,
    /// Lines starting with this character are comments (e.g. `#`).
    pub comment: Option<String>,
    /// The line after the header holds each column's unit (e.g. `s,deg,deg`).
    pub units_row: Option<bool>,
    /// Unit of the time column: `s` (default) or `ms`.
    pub time_unit: Option<TimeUnit>,
    /// Unit of marker displacements: `m` (default) or `mm`.
    pub marker_unit: Option<LengthUnit>,
    /// Numbers use a decimal comma (default: only with `;`-separated files).
    pub decimal_comma: Option<bool>,
    /// Resample irregular time stamps onto a uniform grid at this rate, in
    /// Hz, by linear interpolation.
    pub resample_hz: Option<f64>,
    /// Missing samples (blank or NaN cells): `refuse` (default) or `interpolate`.
    pub gaps: Option<GapPolicy>,
    /// Longest run of missing samples `interpolate` fills (default 10).
    pub max_gap_samples: Option<usize>,
    /// `none` (default) or `auto`: find the first full PRTS cycle.
    pub align: Option<Align>,
    /// MAT files: the variable holding the recording.
    pub variable: Option<String>,
    /// C3D files: the stimulus as the platform angle from two platform
    /// markers, `A,B` (their labels).
    pub platform_markers: Option<String>,
    /// C3D files: the anterior–posterior axis of the marker coordinates
    /// (`x`, default, `y` or `z`).
    pub ap_axis: Option<crate::recording::c3d::Axis>,
    /// Raw and NumPy arrays: the name of each column, in order,
    /// comma-separated (e.g. `stimulus,response`); the `*_column` options
    /// then choose among them.
    pub columns: Option<String>,
    /// Raw arrays: the binary layout; `f64le` (little-endian float64, rows
    /// interleaved) is the only one.
    pub format: Option<crate::recording::array::ArrayFormat>,
}

/// Unit of a time column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TimeUnit {
    #[default]
    S,
    Ms,
}

/// Unit of marker displacements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    #[default]
    M,
    Mm,
}

/// What to do with missing samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GapPolicy {
    #[default]
    Refuse,
    Interpolate,
}

/// Whether to find the first full PRTS cycle in the recorded stimulus.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Align {
    #[default]
    None,
    Auto,
}

macro_rules! from_str_by_name {
    ($type:ty, $field:literal, $($name:literal => $value:expr),+) => {
        impl std::str::FromStr for $type {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                match s.trim().to_ascii_lowercase().as_str() {
                    $($name => Ok($value),)+
                    _ => Err(format!(
                        concat!($field, ": {:?} is not allowed; allowed: {}"),
                        s,
                        [$($name),+].join(", ")
                    )),
                }
            }
        }
    };
}
from_str_by_name!(TimeUnit, "time_unit", "s" => TimeUnit::S, "ms" => TimeUnit::Ms);
from_str_by_name!(LengthUnit, "marker_unit", "m" => LengthUnit::M, "mm" => LengthUnit::Mm);
from_str_by_name!(GapPolicy, "gaps", "refuse" => GapPolicy::Refuse, "interpolate" => GapPolicy::Interpolate);
from_str_by_name!(Align, "align", "none" => Align::None, "auto" => Align::Auto);

impl TimeUnit {
    /// Multiply a time in this unit by this factor to get seconds.
    pub fn to_seconds_factor(self) -> f64 {
        match self {
            TimeUnit::S => 1.0,
            TimeUnit::Ms => 1e-3,
        }
    }
}

impl LengthUnit {
    /// Multiply a length in this unit by this factor to get metres.
    pub fn to_metres_factor(self) -> f64 {
        match self {
            LengthUnit::M => 1.0,
            LengthUnit::Mm => 1e-3,
        }
    }
}

/// A list of sample indices, as a list or as one comma-separated string.
fn list_or_comma_separated<'de, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<Option<Vec<usize>>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Given {
        List(Vec<usize>),
        Text(String),
    }
    match Given::deserialize(deserializer)? {
        Given::List(list) => Ok(Some(list)),
        Given::Text(text) => parse_sample_list(&text)
            .map(Some)
            .map_err(serde::de::Error::custom),
    }
}

/// `"0,2000,4000"` → the sample indices.
pub fn parse_sample_list(text: &str) -> Result<Vec<usize>, String> {
    text.split(',')
        .map(|s| {
            s.trim().parse::<usize>().map_err(|_| {
                format!("{s:?} is not a sample index; give comma-separated non-negative integers")
            })
        })
        .collect()
}

/// How one column is chosen: by name (ignoring case and surrounding
/// spaces) or by 1-based position (an all-digit value).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ColumnRef<'a> {
    Name(&'a str),
    Position(usize),
}

impl<'a> ColumnRef<'a> {
    pub fn parse(text: &'a str) -> ColumnRef<'a> {
        let trimmed = text.trim();
        if !trimmed.is_empty() && trimmed.bytes().all(|b| b.is_ascii_digit()) {
            // An all-digit value too long for usize is no valid position either.
            ColumnRef::Position(trimmed.parse().unwrap_or(0))
        } else {
            ColumnRef::Name(trimmed)
        }
    }

    /// The 0-based index of this column among `headers`.
    pub fn find(&self, headers: &[String]) -> Option<usize> {
        match *self {
            ColumnRef::Position(p) => (p >= 1 && p <= headers.len()).then(|| p - 1),
            ColumnRef::Name(name) => headers
                .iter()
                .position(|h| h.trim().eq_ignore_ascii_case(name)),
        }
    }
}

/// One column the options ask for: which option names it, the reference,
/// and whether it may be absent from the file (only when left at its
/// default name and not essential).
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnChoice {
    /// The option naming the column (`stimulus_column`, …).
    pub option: &'static str,
    /// Name or position as given.
    pub reference: String,
    pub optional: bool,
}

impl ColumnChoice {
    fn new(option: &'static str, given: &Option<String>, default: &str, essential: bool) -> Self {
        ColumnChoice {
            option,
            reference: given.clone().unwrap_or_else(|| default.to_string()),
            optional: given.is_none() && !essential,
        }
    }

    /// The column's 0-based index among `headers`; `None` for an optional
    /// column that is not there, an error naming the columns found for a
    /// required one.
    pub fn resolve(&self, headers: &[String]) -> Result<Option<usize>, RecordingError> {
        match ColumnRef::parse(&self.reference).find(headers) {
            Some(index) => Ok(Some(index)),
            None if self.optional => Ok(None),
            None => Err(RecordingError::MissingColumn {
                option: self.option,
                column: self.reference.clone(),
                available: headers.to_vec(),
            }),
        }
    }
}

/// The columns a table-shaped file (CSV, MAT) is read from.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnChoices {
    pub time: ColumnChoice,
    pub stimulus: ColumnChoice,
    /// The response column, or the hip and shoulder columns with markers.
    pub response: Vec<ColumnChoice>,
    /// The visual-scene stimulus column, when one is asked for.
    pub visual: Option<ColumnChoice>,
}

impl InputOptions {
    /// These options, with `fallback`'s where these have none.
    pub fn or(&self, fallback: &InputOptions) -> InputOptions {
        macro_rules! pick {
            ($($field:ident),+) => {
                InputOptions { $($field: self.$field.clone().or_else(|| fallback.$field.clone())),+ }
            };
        }
        pick!(
            sample_rate_hz,
            cycle_samples,
            skip_cycles,
            start_sample,
            cycle_starts,
            stimulus_lag_samples,
            unit,
            stimulus_kind,
            preset,
            order,
            state_duration_s,
            stimulus_amplitude_pp,
            stimulus_design,
            stimulus_visual_design,
            visual_stimulus_column,
            stimulus_column,
            response_column,
            time_column,
            hip_column,
            shoulder_column,
            hip_height_m,
            shoulder_height_m,
            marker_body_height_m,
            sway_angle,
            markers,
            skip_rows,
            comment,
            units_row,
            time_unit,
            marker_unit,
            decimal_comma,
            resample_hz,
            gaps,
            max_gap_samples,
            align,
            variable,
            platform_markers,
            ap_axis,
            columns,
            format
        )
    }

    /// The marker geometry, if the response is to come from markers: the
    /// flat fields, else the nested `markers` table. `body_height_m` (the
    /// subject's) is used when neither gives the body height.
    pub fn marker_geometry(
        &self,
        body_height_m: Option<f64>,
    ) -> Result<Option<MarkerGeometry>, RecordingError> {
        let geometry = match (self.hip_height_m, self.shoulder_height_m) {
            (Some(hip_height_m), Some(shoulder_height_m)) => Some(MarkerGeometry {
                hip_height_m,
                shoulder_height_m,
                height_m: self.marker_body_height_m,
                angle: self.sway_angle.unwrap_or_default(),
            }),
            (None, None) => self.markers.map(|mut m| {
                m.height_m = self.marker_body_height_m.or(m.height_m);
                m
            }),
            (None, Some(_)) => {
                return Err(RecordingError::MarkerHeightsUnpaired {
                    missing: "hip_height_m",
                })
            }
            (Some(_), None) => {
                return Err(RecordingError::MarkerHeightsUnpaired {
                    missing: "shoulder_height_m",
                })
            }
        };
        Ok(geometry.map(|mut g| {
            g.height_m = g.height_m.or(body_height_m);
            g
        }))
    }

    /// The columns these options choose.
    pub fn columns(&self, markers: bool) -> ColumnChoices {
        ColumnChoices {
            time: ColumnChoice::new("time_column", &self.time_column, "time", false),
            stimulus: ColumnChoice::new(
                "stimulus_column",
                &self.stimulus_column,
                "stimulus",
                false,
            ),
            visual: self.visual_stimulus_column.as_ref().map(|_| {
                ColumnChoice::new(
                    "visual_stimulus_column",
                    &self.visual_stimulus_column,
                    "stimulus_visual",
                    true,
                )
            }),
            response: if markers {
                vec![
                    ColumnChoice::new("hip_column", &self.hip_column, "hip", true),
                    ColumnChoice::new("shoulder_column", &self.shoulder_column, "shoulder", true),
                ]
            } else {
                vec![ColumnChoice::new(
                    "response_column",
                    &self.response_column,
                    "response",
                    true,
                )]
            },
        }
    }

    /// `max_gap_samples`, checked against its bound.
    pub fn max_gap_samples(&self) -> Result<usize, RecordingError> {
        let value = self.max_gap_samples.unwrap_or(DEFAULT_MAX_GAP_SAMPLES);
        if value > MAX_MAX_GAP_SAMPLES {
            return Err(RecordingError::MaxGapTooLarge {
                value,
                max: MAX_MAX_GAP_SAMPLES,
            });
        }
        Ok(value)
    }

    /// Sets every given recording field on `recording`.
    pub fn apply(&self, recording: &mut Recording) -> Result<(), RecordingError> {
        if let Some(v) = self.sample_rate_hz {
            recording.sample_rate_hz = v;
        }
        if let Some(v) = self.cycle_samples {
            recording.cycle_samples = Some(v);
        }
        if let Some(v) = self.skip_cycles {
            recording.skip_cycles = v;
        }
        if let Some(v) = self.start_sample {
            recording.start_sample = v;
        }
        if let Some(v) = &self.cycle_starts {
            recording.cycle_starts = Some(v.clone());
        }
        if let Some(v) = self.stimulus_lag_samples {
            recording.stimulus_lag_samples = v;
        }
        if let Some(v) = self.unit {
            recording.unit = v;
        }
        if let Some(v) = self.stimulus_kind {
            recording.stimulus_kind = v;
        }
        if self.order.is_some() && self.state_duration_s.is_none() && self.preset.is_none() {
            return Err(RecordingError::OrderWithoutDuration);
        }
        if let Some(spec) = crate::app::signal_document::choose_spec(
            self.preset.as_deref(),
            self.order,
            self.state_duration_s,
        )? {
            recording.prts = Some(spec);
        }
        if let Some(v) = self.stimulus_amplitude_pp {
            recording.stimulus_amplitude_pp = Some(v);
        }
        if let Some(text) = &self.stimulus_design {
            recording.stimulus_design = Some(crate::recording::design::parse_design(
                "stimulus_design",
                text,
            )?);
        }
        if let Some(text) = &self.stimulus_visual_design {
            recording.stimulus_visual_design = Some(crate::recording::design::parse_design(
                "stimulus_visual_design",
                text,
            )?);
        }
        if self.align == Some(Align::Auto) {
            self.align_auto(recording)?;
        }
        Ok(())
    }

    /// `align = "auto"`: only where no window was given.
    fn align_auto(&self, recording: &mut Recording) -> Result<(), RecordingError> {
        if self.start_sample.is_some() || recording.cycle_starts.is_some() {
            return Err(RecordingError::Align {
                message: "start_sample or cycle_starts is given".into(),
            });
        }
        let alignment = recording.align_to_prts()?;
        recording
            .input
            .get_or_insert(super::InputReport {
                gaps_filled: 0,
                resampled: None,
                alignment: None,
            })
            .alignment = Some(alignment);
        Ok(())
    }
}

/// How the text or bytes of a recording file are to be read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RecordingFormat {
    Json,
    Csv,
    /// MATLAB level-5 MAT file ([`crate::recording::mat`]).
    Mat,
    /// C3D motion-capture file ([`crate::recording::c3d`]).
    C3d,
    /// NumPy `.npy` array ([`crate::recording::array`]).
    Npy,
    /// Raw little-endian float64 rows ([`crate::recording::array`]).
    F64le,
}

/// The text every level-5 MAT file's header starts with.
const MAT_MAGIC: &[u8] = b"MATLAB 5.0 MAT-file";

impl RecordingFormat {
    /// MAT by a `.mat` name or its header, C3D by a `.c3d` name, NumPy by
    /// a `.npy` name or its magic string, raw float64 rows by a `.f64` name,
    /// JSON by a `.json` name or a leading `{`, else CSV.
    pub fn detect(file_name: &str, bytes: &[u8]) -> RecordingFormat {
        let extension = std::path::Path::new(file_name)
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        if extension.as_deref() == Some("mat") || bytes.starts_with(MAT_MAGIC) {
            RecordingFormat::Mat
        } else if extension.as_deref() == Some("c3d") {
            RecordingFormat::C3d
        } else if extension.as_deref() == Some("npy")
            || bytes.starts_with(crate::recording::array::NPY_MAGIC)
        {
            RecordingFormat::Npy
        } else if extension.as_deref() == Some("f64") {
            RecordingFormat::F64le
        } else if extension.as_deref() == Some("json") || bytes.trim_ascii_start().starts_with(b"{")
        {
            RecordingFormat::Json
        } else {
            RecordingFormat::Csv
        }
    }
}

impl Recording {
    /// Parses `text` as `format` with `options`; the result still has to be
    /// validated ([`Recording::validate`], or by analysing it).
    pub fn from_text(
        text: &str,
        format: RecordingFormat,
        options: &InputOptions,
    ) -> Result<Recording, RecordingError> {
        Recording::from_bytes(text.as_bytes(), format, options)
    }

    /// Parses the bytes of a file as `format` with `options`; text formats
    /// must be UTF-8.
    pub fn from_bytes(
        bytes: &[u8],
        format: RecordingFormat,
        options: &InputOptions,
    ) -> Result<Recording, RecordingError> {
        let text = || {
            std::str::from_utf8(bytes).map_err(|e| RecordingError::NotUtf8 {
                at: e.valid_up_to(),
            })
        };
        let mut recording = match format {
            RecordingFormat::Json => Recording::parse_json_str(text()?)?,
            RecordingFormat::Csv => Recording::from_csv_str(text()?, options)?,
            RecordingFormat::Mat => Recording::from_mat_bytes(bytes, options)?,
            RecordingFormat::C3d => Recording::from_c3d_bytes(bytes, options)?,
            RecordingFormat::Npy => Recording::from_npy_bytes(bytes, options)?,
            RecordingFormat::F64le => Recording::from_f64le_bytes(bytes, options)?,
        };
        options.apply(&mut recording)?;
        Ok(recording)
    }
}
