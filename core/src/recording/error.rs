//! Everything that can be wrong with a recording or with a request to analyse
//! it. Each error names the field it is about, says what was wrong and what is
//! allowed, and says whether the input could not be read at all (malformed)
//! or was read but makes no sense (invalid) — the HTTP service maps these to
//! 400 and 422.

pub use crate::error::ErrorKind;
use crate::error::{serde_field, InputError};
use std::borrow::Cow;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecordingError {
    /// JSON that is not JSON, or cut short.
    #[error("{field}: malformed JSON: {message}")]
    JsonSyntax { field: String, message: String },
    /// JSON that parses but does not have the recording's shape (a missing,
    /// unknown or wrongly typed field).
    #[error("{field}: {message}")]
    JsonShape { field: String, message: String },
    /// CSV that cannot be split into rows and fields.
    #[error("csv: malformed CSV at line {line}: {message}")]
    CsvSyntax { line: u64, message: String },
    #[error("{option}: the file has no column {column:?}; columns found: {available:?} (choose the column by name or 1-based position with {option})")]
    MissingColumn {
        option: &'static str,
        column: String,
        available: Vec<String>,
    },
    #[error("{column}[{index}]: {text:?} on line {line} is not a number")]
    CsvNotNumber {
        column: String,
        index: usize,
        line: u64,
        text: String,
    },
    #[error("csv: no data rows after the header; at least one sample is needed")]
    CsvEmpty,
    #[error("time[{index}]: the time stamps are irregular: the step to {at} is {step_s} s against a sample interval of {interval_s} s (more than 1 % off); give resample_hz to resample onto a uniform grid, or fix the time column")]
    TimeJitter {
        index: usize,
        at: String,
        step_s: f64,
        interval_s: f64,
    },
    #[error("time[{index}]: the time stamp at {at} is not after the one before it; time must increase from row to row")]
    TimeNotIncreasing { index: usize, at: String },
    #[error("sample_rate_hz: {given_hz} Hz is given, but the time column gives {time_hz} Hz (they differ by more than 0.1 %); leave sample_rate_hz out, or correct it or the time column{hint}")]
    RateMismatch {
        given_hz: f64,
        time_hz: f64,
        hint: &'static str,
    },
    #[error("time_unit: the time column's median step is {median_step} (read as seconds), which looks like milliseconds; give time_unit = \"ms\" (or time_unit = \"s\" if seconds are meant)")]
    TimeLooksLikeMs { median_step: f64 },
    #[error("resample_hz: resampling needs a time column (time_column, default `time`); the file has none")]
    ResampleWithoutTime,
    #[error("resample_hz: resampling {duration_s} s at {rate_hz} Hz gives {samples} samples, more than the {max} allowed (16 × the file's samples)")]
    ResampleTooLong {
        duration_s: f64,
        rate_hz: f64,
        samples: f64,
        max: usize,
    },
    #[error("{column}[{index}]: the cell at {at} is missing (blank or NaN); give gaps = \"interpolate\" to fill short gaps, or fix the file")]
    Gap {
        column: String,
        index: usize,
        at: String,
    },
    #[error("{column}[{index}]: {len} missing samples from {at} on are more than max_gap_samples = {max}; raise max_gap_samples or fix the file")]
    GapTooLong {
        column: String,
        index: usize,
        len: usize,
        max: usize,
        at: String,
    },
    #[error("{column}[{index}]: the gap at {at} reaches the {edge} of the series and cannot be interpolated; trim the file")]
    GapAtEdge {
        column: String,
        index: usize,
        at: String,
        edge: &'static str,
    },
    #[error("max_gap_samples: {value} is more than the {max} allowed")]
    MaxGapTooLarge { value: usize, max: usize },
    #[error("{column}: the units row says {text:?}; allowed: {allowed} (or give the unit option, which wins over the units row)")]
    UnitsRow {
        column: String,
        text: String,
        allowed: &'static str,
    },
    #[error("unit: the units row gives {stimulus} for the stimulus and {response} for the response; give unit to say which applies")]
    UnitsDisagree {
        stimulus: &'static str,
        response: &'static str,
    },
    #[error("comment: {value:?} is not allowed; give one ASCII character, e.g. \"#\" or \"%\"")]
    CommentPrefix { value: String },
    #[error("skip_rows: the file has only {lines} lines, fewer than the {skip} to skip before the header")]
    SkipRowsPastEnd { skip: usize, lines: usize },
    #[error("csv: no units row after the header (units_row = true)")]
    NoUnitsRow,
    #[error("{missing}: hip_height_m and shoulder_height_m go together (the response is computed from both markers)")]
    MarkerHeightsUnpaired { missing: &'static str },
    #[error("{what}: {message}")]
    C3d { what: String, message: String },
    #[error("align: the recorded stimulus does not clearly match the PRTS (normalised correlation peak {peak:.3}, needs at least 0.5; second peak {second_peak_ratio:.2} of it, allowed at most 0.6); check the preset and the stimulus column, or give start_sample instead of align = \"auto\"")]
    AlignUnclear { peak: f64, second_peak_ratio: f64 },
    #[error("align: {message}; align = \"auto\" cannot be used here")]
    Align { message: String },
    #[error("file: not UTF-8 text (byte {at}); CSV and JSON recordings must be UTF-8")]
    NotUtf8 { at: usize },
    #[error("{variable}: {message}")]
    Mat { variable: String, message: String },
    /// A raw or NumPy array body that is not the array it claims to be
    /// (`file`), or columns that do not name it (`columns`, `format`).
    #[error("{field}: {message}")]
    Array {
        field: &'static str,
        message: String,
    },
    #[error("variable: {variable:?} is not a variable of the MAT file; variables found: {available:?} (choose one with variable)")]
    MatVariable {
        variable: String,
        available: Vec<String>,
    },
    #[error("order: a PRTS order needs state_duration_s (s), or give a preset instead")]
    OrderWithoutDuration,
    #[error("sample_rate_hz: not given and no time column to derive it from; give sample_rate_hz (Hz) or a uniform time column in seconds")]
    NoSampleRate,
    #[error("{field}: {value} is not allowed; it must be a finite number greater than zero")]
    NotPositive { field: &'static str, value: f64 },
    #[error("{series}[{index}]: {value} is not a finite number; all samples must be finite")]
    NotFinite {
        series: &'static str,
        index: usize,
        value: f64,
    },
    #[error("{series}[{index}]: {value} {unit} is out of range; allowed: magnitudes up to {max} {unit} ({} deg)", crate::limits::MAX_ABS_ANGLE_DEG)]
    AngleOutOfRange {
        series: &'static str,
        index: usize,
        value: f64,
        max: f64,
        unit: &'static str,
    },
    /// A torque stimulus sample beyond [`crate::limits::MAX_ABS_TORQUE_NM`].
    #[error("stimulus[{index}]: {value} N·m is out of range; allowed: torques up to {max} N·m in magnitude (stimulus_kind = torque: the stimulus is in N·m, not in unit)")]
    TorqueOutOfRange { index: usize, value: f64, max: f64 },
    #[error("{0}")]
    Limit(#[from] crate::limits::LimitError),
    #[error("{series}: is empty; at least one cycle of samples is needed")]
    EmptySeries { series: &'static str },
    #[error("response: has {response} samples but stimulus has {stimulus}; the two series must be equally long")]
    LengthMismatch { stimulus: usize, response: usize },
    #[error("stimulus: missing; give the recorded stimulus, or a prts spec (with stimulus_amplitude_pp) to analyse against the ideal signal")]
    MissingStimulus,
    #[error("stimulus_amplitude_pp: missing; without a recorded stimulus the ideal PRTS signal is used and needs its peak-to-peak amplitude in the recording's unit")]
    MissingStimulusAmplitude,
    #[error("cycle_samples: missing; give cycle_samples (samples per stimulus period) or a prts spec from which the period follows")]
    MissingCycleLength,
    #[error("cycle_samples: {value} is too short; a cycle needs at least {min} samples")]
    CycleTooShort { value: usize, min: usize },
    #[error("cycle_samples: {cycle_samples} does not match the PRTS period, which is {prts_cycle_samples} samples ({period_s} s at {sample_rate_hz} Hz)")]
    CycleMismatchPrts {
        cycle_samples: usize,
        prts_cycle_samples: usize,
        period_s: f64,
        sample_rate_hz: f64,
    },
    #[error("{field}.{error}")]
    Design {
        field: &'static str,
        error: prts::StimulusError,
    },
    #[error("{field}.{error}")]
    DesignPrts {
        field: &'static str,
        error: prts::PrtsError,
    },
    #[error("stimulus_design: given together with prts; give one of them (prts is the same as stimulus_design {{\"kind\": \"prts\", …}})")]
    PrtsAndDesign,
    #[error("{field}: a list of lines has no amplitudes or phases, so no ideal stimulus can be generated from it; record the stimulus, or name a prts or multisine design")]
    LinesWithoutSignal { field: &'static str },
    #[error("cycle_samples: {cycle_samples} does not match the period of {field}, which is {design_cycle_samples} samples at {sample_rate_hz} Hz; both stimuli and the cycles must share one period")]
    CycleMismatchDesign {
        field: &'static str,
        cycle_samples: usize,
        design_cycle_samples: usize,
        sample_rate_hz: f64,
    },
    #[error("stimulus_visual_design: missing; a visual stimulus needs its design (the lines it excites, disjoint from the support stimulus' lines)")]
    VisualWithoutDesign,
    #[error("stimulus_visual: missing; stimulus_visual_design is given, so record the visual-scene angle series as stimulus_visual")]
    VisualDesignWithoutSeries,
    #[error("stimulus_visual: has {visual} samples but response has {response}; the series must be equally long")]
    VisualLengthMismatch { visual: usize, response: usize },
    #[error("stimulus_visual: a visual-scene stimulus is an angle; stimulus_kind torque is not allowed with it")]
    VisualTorque,
    #[error("stimulus_visual_design: harmonics {} are excited by both stimuli (stimulus_design or prts, and stimulus_visual_design); the two designs must excite disjoint lines, e.g. odd harmonics for one and even for the other", join_lines(lines))]
    LinesOverlap { lines: Vec<usize> },
    #[error("response: missing or empty; give the body-sway angle series as response, or hip and shoulder marker series as response_from_markers")]
    MissingResponse,
    #[error("response_from_markers: given together with response; give one of them (the markers are converted into the response)")]
    ResponseTwice,
    // The wrapped errors are not exposed as sources: their message is
    // already part of this one, and a chain printer would repeat it.
    #[error("response_from_markers.{0}")]
    Markers(crate::recording::markers::MarkerError),
    #[error("prts: {0}")]
    Prts(prts::PrtsError),
    #[error("subject.{0}")]
    Subject(crate::anthropometrics::AnthropometricsError),
    #[error("response: {available} samples are fewer than the {needed} needed for one analysed cycle (start_sample {start_sample} + (skip_cycles {skip_cycles} + 1) × cycle_samples {cycle_samples})")]
    TooFewCycles {
        available: usize,
        needed: usize,
        start_sample: usize,
        skip_cycles: usize,
        cycle_samples: usize,
    },
    #[error("cycle_starts: is empty; list at least one cycle start or leave the field out")]
    NoCycleStarts,
    #[error("cycle_starts[{index}]: the cycle from sample {start} to {end} runs past the end of the {len}-sample series")]
    CycleStartOutside {
        index: usize,
        start: usize,
        end: usize,
        len: usize,
    },
    #[error("cycle_starts[{index}]: {start} does not come after cycle_starts[{}] = {previous}; the starts must be strictly increasing (no repeats; overlapping windows are allowed)", index - 1)]
    CycleStartsNotIncreasing {
        index: usize,
        start: usize,
        previous: usize,
    },
    #[error("stimulus_lag_samples: with a lag of {lag} samples the stimulus window of cycle {cycle} (samples {start} to {end}) falls outside the {len}-sample series")]
    StimulusWindowOutside {
        cycle: usize,
        lag: i64,
        start: i64,
        end: i64,
        len: usize,
    },
}

/// Harmonic numbers as `2, 4, 6` (at most the first ten, then how many more).
fn join_lines(lines: &[usize]) -> String {
    let mut text: Vec<String> = lines.iter().take(10).map(usize::to_string).collect();
    if lines.len() > 10 {
        text.push(format!("and {} more", lines.len() - 10));
    }
    text.join(", ")
}

impl From<crate::recording::markers::MarkerError> for RecordingError {
    fn from(error: crate::recording::markers::MarkerError) -> Self {
        RecordingError::Markers(error)
    }
}

impl From<prts::PrtsError> for RecordingError {
    fn from(error: prts::PrtsError) -> Self {
        RecordingError::Prts(error)
    }
}

impl From<crate::anthropometrics::AnthropometricsError> for RecordingError {
    fn from(error: crate::anthropometrics::AnthropometricsError) -> Self {
        RecordingError::Subject(error)
    }
}

impl InputError for RecordingError {
    /// The field the error is about, in the recording's JSON vocabulary:
    /// `"stimulus"`, `"cycle_samples"`, `"response[17]"`, `"subject.mass_kg"`.
    fn field(&self) -> Cow<'_, str> {
        use RecordingError::*;
        match self {
            JsonSyntax { field, .. } | JsonShape { field, .. } => field.as_str().into(),
            CsvSyntax { .. } | CsvEmpty => "csv".into(),
            MissingColumn { option, .. } => (*option).into(),
            CsvNotNumber { column, index, .. }
            | Gap { column, index, .. }
            | GapTooLong { column, index, .. }
            | GapAtEdge { column, index, .. } => format!("{column}[{index}]").into(),
            TimeJitter { index, .. } | TimeNotIncreasing { index, .. } => {
                format!("time[{index}]").into()
            }
            RateMismatch { .. } => "sample_rate_hz".into(),
            TimeLooksLikeMs { .. } => "time_unit".into(),
            ResampleWithoutTime | ResampleTooLong { .. } => "resample_hz".into(),
            MaxGapTooLarge { .. } => "max_gap_samples".into(),
            UnitsRow { column, .. } => column.as_str().into(),
            UnitsDisagree { .. } => "unit".into(),
            CommentPrefix { .. } => "comment".into(),
            SkipRowsPastEnd { .. } => "skip_rows".into(),
            NoUnitsRow => "units_row".into(),
            MarkerHeightsUnpaired { missing } => (*missing).into(),
            OrderWithoutDuration => "order".into(),
            Mat { variable, .. } => variable.as_str().into(),
            Array { field, .. } => (*field).into(),
            NotUtf8 { .. } => "file".into(),
            C3d { what, .. } => what.as_str().into(),
            AlignUnclear { .. } | Align { .. } => "align".into(),
            MatVariable { .. } => "variable".into(),
            NoSampleRate => "sample_rate_hz".into(),
            NotPositive { field, .. } => (*field).into(),
            TorqueOutOfRange { index, .. } => format!("stimulus[{index}]").into(),
            NotFinite { series, index, .. } | AngleOutOfRange { series, index, .. } => {
                format!("{series}[{index}]").into()
            }
            Limit(e) => e.field(),
            EmptySeries { series } => (*series).into(),
            LengthMismatch { .. } => "response".into(),
            MissingStimulus => "stimulus".into(),
            MissingStimulusAmplitude => "stimulus_amplitude_pp".into(),
            MissingCycleLength | CycleTooShort { .. } | CycleMismatchPrts { .. } => {
                "cycle_samples".into()
            }
            Prts(_) => "prts".into(),
            Design { field, error } => format!("{field}.{}", error.field()).into(),
            DesignPrts { field, error } => {
                format!("{field}.{}", prts::PrtsError::field(error)).into()
            }
            PrtsAndDesign => "stimulus_design".into(),
            LinesWithoutSignal { field } => (*field).into(),
            CycleMismatchDesign { .. } => "cycle_samples".into(),
            VisualWithoutDesign | LinesOverlap { .. } => "stimulus_visual_design".into(),
            VisualDesignWithoutSeries | VisualTorque => "stimulus_visual".into(),
            VisualLengthMismatch { .. } => "stimulus_visual".into(),
            MissingResponse => "response".into(),
            ResponseTwice => "response_from_markers".into(),
            Markers(e) => format!("response_from_markers.{}", e.field()).into(),
            Subject(e) => format!("subject.{}", e.field()).into(),
            TooFewCycles { .. } => "response".into(),
            NoCycleStarts => "cycle_starts".into(),
            CycleStartOutside { index, .. } | CycleStartsNotIncreasing { index, .. } => {
                format!("cycle_starts[{index}]").into()
            }
            StimulusWindowOutside { .. } => "stimulus_lag_samples".into(),
        }
    }

    /// Malformed (the JSON or CSV text cannot be parsed: HTTP 400) or
    /// invalid (it parses, but a value has the wrong type, a field is
    /// missing or unknown, or a value is out of range: HTTP 422). A CSV cell
    /// that is not a number is a wrong type, as a string in a JSON series
    /// is.
    fn kind(&self) -> ErrorKind {
        use RecordingError::*;
        match self {
            JsonSyntax { .. }
            | CsvSyntax { .. }
            | CommentPrefix { .. }
            | MarkerHeightsUnpaired { .. }
            | OrderWithoutDuration
            | Mat { .. }
            | NotUtf8 { .. } => ErrorKind::Malformed,
            C3d { what, .. } if what == "file" => ErrorKind::Malformed,
            Array { field, .. } if *field == "file" => ErrorKind::Malformed,
            _ => ErrorKind::Invalid,
        }
    }
}

impl RecordingError {
    /// Classifies a serde_json error met while reading a recording at `path`
    /// (as tracked by serde_path_to_error; `"."` is the top level).
    pub(crate) fn from_json(path: String, error: &serde_json::Error) -> Self {
        let message = error.to_string();
        // A missing field is reported at its parent; the message names it.
        let field = serde_field(&path, &message).unwrap_or_else(|| "recording".into());
        match error.classify() {
            serde_json::error::Category::Data => RecordingError::JsonShape { field, message },
            _ => RecordingError::JsonSyntax { field, message },
        }
    }
}
