//! Flags shared by the subcommands that read a recording or describe a
//! subject, and the parsing of `ID=VALUE` parameter lists. One definition
//! each, so that `frf`, `fit` and `simulate` accept the same spellings.

use super::flags::{flagged, flagged_recording};
use anyhow::{bail, Context};
use clap::Args;
use std::path::{Path, PathBuf};
use swayid_core::anthropometrics::{Body, BodySize, Subject};
use swayid_core::fit::{FitOptions, DEFAULT_STARTS};
use swayid_core::model::{model_by_name, Model};
use swayid_core::recording::c3d::Axis;
use swayid_core::recording::markers::SwayAngle;
use swayid_core::recording::options::{Align, GapPolicy, LengthUnit, TimeUnit};
use swayid_core::recording::{InputOptions, Recording, RecordingFormat};
use swayid_core::spectral::{Binning, Detrend, FrfOptions};
use swayid_core::units::{AngleUnit, StimulusKind};

/// A recording file and the fields the command line may override.
#[derive(Debug, Args)]
pub struct RecordingArgs {
    /// Recording file: CSV with a header row (columns `time` in seconds,
    /// optional; `stimulus`; `response`, or `hip` and `shoulder` with
    /// --hip-height/--shoulder-height; other names or positions with the
    /// --*-column flags; comma, semicolon or tab separated), the canonical
    /// JSON recording (by the .json extension or a leading `{`), a MATLAB
    /// level-5 MAT file (.mat; --variable), a C3D file (.c3d; analog
    /// channels by label, --platform-markers, hip/shoulder markers), or a
    /// NumPy .npy array or raw little-endian float64 rows (.f64), both with
    /// --columns. Flags below override the file's fields.
    pub recording: PathBuf,
    #[command(flatten)]
    pub fields: RecordingFieldArgs,
}

impl RecordingArgs {
    /// The recording in the file, with the flags applied.
    pub fn load(&self) -> anyhow::Result<Recording> {
        self.fields.load(&self.recording, None)
    }
}

/// The input options as flags: the recording's field names without the unit
/// suffix and with dashes (the same options as a study's
/// `[defaults.recording]` and the HTTP query parameters).
#[derive(Debug, Args)]
pub struct RecordingFieldArgs {
    /// Sample rate, in Hz [CSV: default derived from the time column; both
    /// given must agree within 0.1 %].
    #[arg(long = "sample-rate", value_name = "HZ")]
    pub sample_rate: Option<f64>,
    /// Samples per stimulus period (cycle).
    #[arg(long = "cycle-samples", value_name = "SAMPLES")]
    pub cycle_samples: Option<usize>,
    /// Leading cycles discarded as transient [file's value, else 1].
    #[arg(long = "skip-cycles", alias = "skip", value_name = "CYCLES")]
    pub skip_cycles: Option<usize>,
    /// Sample at which the first cycle starts [file's value, else 0].
    #[arg(long = "start-sample", value_name = "SAMPLE")]
    pub start_sample: Option<usize>,
    /// Explicit response-window starts, comma-separated sample indices
    /// (instead of --start-sample and --skip-cycles).
    #[arg(long = "cycle-starts", value_name = "SAMPLES", value_delimiter = ',')]
    pub cycle_starts: Option<Vec<usize>>,
    /// Stimulus windows start this many samples after the response windows
    /// (negative: before).
    #[arg(
        long = "stimulus-lag",
        value_name = "SAMPLES",
        allow_hyphen_values = true
    )]
    pub stimulus_lag: Option<i64>,
    /// Angle unit of the series (deg or rad) [file's value or units row, else deg].
    #[arg(long)]
    pub unit: Option<AngleUnit>,
    /// What the stimulus column holds: angle (a tilt, in --unit) or torque
    /// (a joint torque in N·m, never converted; fit it with --model
    /// impedance) [file's value, else angle].
    #[arg(long = "stimulus-kind", value_name = "angle|torque")]
    pub stimulus_kind: Option<StimulusKind>,
    /// Named PRTS design the platform played (prts-80, prts-242): gives the
    /// cycle length, and the ideal stimulus when the file has none.
    #[arg(long, alias = "prts")]
    pub preset: Option<String>,
    /// Peak-to-peak amplitude of the ideal PRTS stimulus, in the unit of
    /// --unit (only used when the file has no stimulus).
    #[arg(long = "stimulus-amplitude-pp", value_name = "ANGLE")]
    pub stimulus_amplitude_pp: Option<f64>,
    /// The stimulus design the platform played, as JSON, instead of
    /// --preset: {"kind":"multisine",…} (a multisine spec), {"kind":"prts",…}
    /// or {"kind":"lines","period_s":…,"harmonics":[…]}; gives the cycle
    /// length and the lines the FRF is computed on.
    #[arg(long = "stimulus-design", value_name = "JSON")]
    pub stimulus_design: Option<String>,
    /// Column holding the stimulus: a name or a 1-based position [stimulus].
    #[arg(long = "stimulus-column", value_name = "NAME|N")]
    pub stimulus_column: Option<String>,
    /// Column holding a second stimulus, the visual-scene angle (in --unit),
    /// on lines disjoint from the support stimulus' (with
    /// --visual-stimulus-design): each stimulus gets its FRF, and --model
    /// ic-dual fits both.
    #[arg(
        long = "visual-stimulus-column",
        value_name = "NAME|N",
        requires = "visual_stimulus_design"
    )]
    pub visual_stimulus_column: Option<String>,
    /// The visual stimulus' design, as JSON (as --stimulus-design).
    #[arg(long = "visual-stimulus-design", value_name = "JSON")]
    pub visual_stimulus_design: Option<String>,
    /// Column holding the response: a name or a 1-based position [response].
    #[arg(long = "response-column", value_name = "NAME|N")]
    pub response_column: Option<String>,
    /// Column holding the time: a name or a 1-based position [time].
    #[arg(long = "time-column", value_name = "NAME|N")]
    pub time_column: Option<String>,
    /// Compute the response (body-sway angle) from hip and shoulder
    /// marker columns (AP displacement, in --marker-unit); the hip marker's
    /// height above the ankle axis, in m (with --shoulder-height).
    #[arg(long = "hip-height", value_name = "M", requires = "shoulder_height")]
    pub hip_height: Option<f64>,
    /// Height of the shoulder marker above the ankle axis, in m.
    #[arg(long = "shoulder-height", value_name = "M", requires = "hip_height")]
    pub shoulder_height: Option<f64>,
    /// Body height for the marker geometry, in m [default: --height].
    #[arg(long = "marker-body-height", value_name = "M")]
    pub marker_body_height: Option<f64>,
    /// Which angle the markers give as the response: com (whole-body CoM
    /// without feet, the seed's body sway), leg or trunk [com].
    #[arg(long = "sway-angle", value_parser = parse_sway_angle)]
    pub sway_angle: Option<SwayAngle>,
    /// Column holding the hip marker displacement [hip].
    #[arg(long = "hip-column", value_name = "NAME|N")]
    pub hip_column: Option<String>,
    /// Column holding the shoulder marker displacement [shoulder].
    #[arg(long = "shoulder-column", value_name = "NAME|N")]
    pub shoulder_column: Option<String>,
    /// Lines before the header row to skip.
    #[arg(long = "skip-rows", value_name = "LINES")]
    pub skip_rows: Option<usize>,
    /// Lines starting with this character are comments (e.g. '#').
    #[arg(long, value_name = "CHAR")]
    pub comment: Option<String>,
    /// The line after the header gives each column's unit (e.g. s,deg,deg).
    #[arg(long = "units-row")]
    pub units_row: bool,
    /// Unit of the time column: s or ms [s].
    #[arg(long = "time-unit", value_name = "s|ms")]
    pub time_unit: Option<TimeUnit>,
    /// Unit of the marker columns: m or mm [m].
    #[arg(long = "marker-unit", value_name = "m|mm")]
    pub marker_unit: Option<LengthUnit>,
    /// Numbers use a decimal comma [default: only in ;-separated files].
    #[arg(long = "decimal-comma")]
    pub decimal_comma: bool,
    /// Resample irregular time stamps onto a uniform grid at this rate, in
    /// Hz (linear interpolation; needs a time column).
    #[arg(long = "resample-hz", value_name = "HZ")]
    pub resample_hz: Option<f64>,
    /// Missing samples (blank or NaN cells): refuse, or interpolate runs of
    /// up to --max-gap-samples linearly [refuse].
    #[arg(long, value_name = "refuse|interpolate")]
    pub gaps: Option<GapPolicy>,
    /// Longest run of missing samples --gaps interpolate fills [10].
    #[arg(long = "max-gap-samples", value_name = "SAMPLES")]
    pub max_gap_samples: Option<usize>,
    /// none, or auto: find the first full PRTS cycle in the recorded stimulus [none].
    #[arg(long, value_name = "none|auto")]
    pub align: Option<Align>,
    /// MAT files: the variable holding the recording.
    #[arg(long, value_name = "NAME")]
    pub variable: Option<String>,
    /// C3D files: the stimulus as the platform angle from two platform
    /// marker labels, A,B (atan of their vertical over their AP distance).
    #[arg(long = "platform-markers", value_name = "A,B")]
    pub platform_markers: Option<String>,
    /// C3D files: the anterior–posterior axis of the marker coordinates
    /// (the vertical is z, or y when the AP axis is z) [x].
    #[arg(long = "ap-axis", value_name = "x|y|z")]
    pub ap_axis: Option<Axis>,
    /// NumPy .npy and raw float64 (.f64) files: the name of each column, in
    /// order, comma-separated (e.g. stimulus,response); the --*-column
    /// flags then choose among them.
    #[arg(long, value_name = "NAMES")]
    pub columns: Option<String>,
}

fn parse_sway_angle(text: &str) -> Result<SwayAngle, String> {
    match text {
        "com" => Ok(SwayAngle::Com),
        "leg" => Ok(SwayAngle::Leg),
        "trunk" => Ok(SwayAngle::Trunk),
        _ => Err(format!("{text:?}: allowed: com, leg, trunk")),
    }
}

impl RecordingFieldArgs {
    /// The input options these flags give; `body_height_m` (e.g. --height)
    /// is the marker geometry's body height unless --marker-body-height is set.
    pub fn options(&self, body_height_m: Option<f64>) -> InputOptions {
        InputOptions {
            sample_rate_hz: self.sample_rate,
            cycle_samples: self.cycle_samples,
            skip_cycles: self.skip_cycles,
            start_sample: self.start_sample,
            cycle_starts: self.cycle_starts.clone(),
            stimulus_lag_samples: self.stimulus_lag,
            unit: self.unit,
            stimulus_kind: self.stimulus_kind,
            preset: self.preset.clone(),
            stimulus_amplitude_pp: self.stimulus_amplitude_pp,
            stimulus_design: self.stimulus_design.clone(),
            stimulus_visual_design: self.visual_stimulus_design.clone(),
            visual_stimulus_column: self.visual_stimulus_column.clone(),
            stimulus_column: self.stimulus_column.clone(),
            response_column: self.response_column.clone(),
            time_column: self.time_column.clone(),
            hip_column: self.hip_column.clone(),
            shoulder_column: self.shoulder_column.clone(),
            hip_height_m: self.hip_height,
            shoulder_height_m: self.shoulder_height,
            marker_body_height_m: self.marker_body_height.or(body_height_m),
            sway_angle: self.sway_angle,
            skip_rows: self.skip_rows,
            comment: self.comment.clone(),
            units_row: self.units_row.then_some(true),
            time_unit: self.time_unit,
            marker_unit: self.marker_unit,
            decimal_comma: self.decimal_comma.then_some(true),
            resample_hz: self.resample_hz,
            gaps: self.gaps,
            max_gap_samples: self.max_gap_samples,
            align: self.align,
            variable: self.variable.clone(),
            platform_markers: self.platform_markers.clone(),
            ap_axis: self.ap_axis,
            columns: self.columns.clone(),
            ..InputOptions::default()
        }
    }

    /// The recording in `path`, with the flags applied.
    pub fn load(&self, path: &Path, body_height_m: Option<f64>) -> anyhow::Result<Recording> {
        let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
        let format = RecordingFormat::detect(&path.to_string_lossy(), &bytes);
        Recording::from_bytes(&bytes, format, &self.options(body_height_m))
            .map_err(flagged_recording)
            .with_context(|| format!("reading {}", path.display()))
    }
}

/// How the FRF is computed from the recording.
#[derive(Debug, Args)]
pub struct FrfOptionArgs {
    /// none (every odd harmonic), peterka (Peterka's overlapping frequency
    /// averaging) or log (about --points-per-decade points per decade).
    #[arg(long, default_value = "none")]
    pub binning: String,
    /// Points per decade of --binning log.
    #[arg(long = "points-per-decade", value_name = "POINTS")]
    pub points_per_decade: Option<f64>,
    /// Highest frequency analysed, in Hz [default: all harmonics below Nyquist].
    #[arg(long = "f-max", value_name = "HZ")]
    pub f_max: Option<f64>,
    /// What is taken out of the response before its spectra: none, mean, or
    /// linear (one line over the analysed span, its slope from the
    /// differences between cycles; for a drifting sway).
    #[arg(long, default_value = "mean", value_parser = clap::builder::PossibleValuesParser::new(Detrend::NAMES))]
    pub detrend: String,
}

impl FrfOptionArgs {
    pub fn options(&self) -> anyhow::Result<FrfOptions> {
        Ok(FrfOptions {
            binning: Binning::parse(&self.binning, self.points_per_decade).map_err(flagged)?,
            f_max_hz: self.f_max,
            detrend: Detrend::parse(&self.detrend).with_context(|| {
                format!(
                    "--detrend: {:?} is not allowed; allowed: {}",
                    self.detrend,
                    Detrend::NAMES.join(", ")
                )
            })?,
        })
    }
}

/// The subject, by body size or by the pendulum quantities directly.
#[derive(Debug, Args)]
pub struct SubjectArgs {
    /// Body mass, in kg (with --height; m, h, J from Winter's tables).
    #[arg(long, value_name = "KG", requires = "height", conflicts_with_all = ["m", "h", "j"])]
    pub mass: Option<f64>,
    /// Body height, in m (with --mass).
    #[arg(long, value_name = "M", requires = "mass")]
    pub height: Option<f64>,
    /// Body mass without the feet, in kg (with --h and --J, instead of --mass/--height).
    #[arg(long, value_name = "KG", requires_all = ["h", "j"])]
    pub m: Option<f64>,
    /// Centre-of-mass height above the ankle, in m.
    #[arg(long, value_name = "M", requires_all = ["m", "j"])]
    pub h: Option<f64>,
    /// Moment of inertia about the ankle, in kg·m².
    #[arg(long = "J", value_name = "KGM2", requires_all = ["m", "h"])]
    pub j: Option<f64>,
}

impl SubjectArgs {
    /// The subject the flags give, if any (clap has checked the pairings).
    pub fn subject(&self) -> Option<Subject> {
        match (self.mass, self.height, self.m, self.h, self.j) {
            (Some(mass_kg), Some(height_m), ..) => {
                Some(Subject::Size(BodySize { mass_kg, height_m }))
            }
            (_, _, Some(m_kg), Some(h_m), Some(j_kgm2)) => {
                Some(Subject::Body(Body { m_kg, h_m, j_kgm2 }))
            }
            _ => None,
        }
    }

    /// The subject from the flags, else `fallback` (e.g. the recording's).
    pub fn subject_or(&self, fallback: Option<&Subject>) -> anyhow::Result<Subject> {
        match self.subject().or_else(|| fallback.copied()) {
            Some(subject) => Ok(subject),
            None => bail!("give the subject as --mass and --height, or as --m, --h and --J"),
        }
    }
}

/// The model family and how to fit it.
#[derive(Debug, Args)]
pub struct FitOptionArgs {
    /// Model family: ic (Peterka's independent channel), ic-passive (with
    /// intrinsic ankle stiffness and damping), ic-pid (PID neural controller,
    /// Ki in N·m/(rad·s)), ic-activation (activation lag tau_a, s), impedance
    /// (angle over torque, rad/(N·m), for a recording with stimulus_kind
    /// torque); GET /v1/models lists their parameters. ic-dual fits two FRFs
    /// at once and is refused for one recording.
    #[arg(long, default_value = "ic")]
    pub model: String,
    /// Hold a parameter at a value (its SI unit), e.g. Kf=0; repeatable.
    #[arg(long = "fix", value_name = "ID=VALUE")]
    pub fix: Vec<String>,
    /// Replace a parameter's bounds, e.g. Kp=300,3000 (N·m/rad); repeatable.
    #[arg(long = "bound", value_name = "ID=LOW,HIGH")]
    pub bound: Vec<String>,
    /// Replace a parameter's initial value (first start), e.g. tau_d=0.12 (s).
    #[arg(long = "initial", value_name = "ID=VALUE")]
    pub initial: Vec<String>,
    /// Frequency band of the fit, in Hz, as LOW,HIGH [default 0,2.05: from the
    /// lowest excited harmonic to 2.05 Hz; FRF points chosen by harmonic index].
    #[arg(long, value_name = "LOW,HIGH")]
    pub band: Option<String>,
    /// Number of starts of the multi-start search (the initial values plus
    /// a Halton design over the bounds).
    #[arg(long, default_value_t = DEFAULT_STARTS)]
    pub starts: usize,
    /// Report the best optimum even when its closed loop is unstable (with
    /// its VAF); by default the best stable optimum among the starts.
    #[arg(long)]
    pub allow_unstable: bool,
}

impl FitOptionArgs {
    pub fn model(&self) -> anyhow::Result<&'static dyn Model> {
        model_by_name(&self.model).map_err(flagged)
    }

    pub fn options(&self, model: &dyn Model) -> anyhow::Result<FitOptions> {
        let mut options = FitOptions {
            starts: self.starts,
            allow_unstable: self.allow_unstable,
            ..FitOptions::default()
        };
        if let Some(band) = &self.band {
            options.band_hz = low_high("--band", band)?;
        }
        for text in &self.fix {
            let (id, value) = parameter_value(model, "--fix", text)?;
            options.fixed.insert(id, value);
        }
        for text in &self.initial {
            let (id, value) = parameter_value(model, "--initial", text)?;
            options.initial.insert(id, value);
        }
        for text in &self.bound {
            let (id, bounds) = parameter_bounds(model, "--bound", text)?;
            options.bounds.insert(id, bounds);
        }
        Ok(options)
    }
}

/// Parses `ID=VALUE` (e.g. `Kp=950`) against the model's parameter list.
pub fn parameter_value(model: &dyn Model, flag: &str, text: &str) -> anyhow::Result<(String, f64)> {
    let (id, value) = text
        .split_once('=')
        .with_context(|| format!("{flag} {text:?}: expected ID=VALUE, e.g. Kp=950"))?;
    let id = known_parameter(model, flag, id.trim())?;
    let value = value
        .trim()
        .parse()
        .with_context(|| format!("{flag} {id}: {value:?} is not a number"))?;
    Ok((id, value))
}

/// Parses `ID=LOW,HIGH` (e.g. `Kp=300,3000`).
pub fn parameter_bounds(
    model: &dyn Model,
    flag: &str,
    text: &str,
) -> anyhow::Result<(String, (f64, f64))> {
    let (id, range) = text
        .split_once('=')
        .with_context(|| format!("{flag} {text:?}: expected ID=LOW,HIGH, e.g. Kp=300,3000"))?;
    let id = known_parameter(model, flag, id.trim())?;
    let bounds = low_high(&format!("{flag} {id}"), range)?;
    Ok((id, bounds))
}

/// Parses `LOW,HIGH` (two numbers); `what` names the flag in errors.
fn low_high(what: &str, text: &str) -> anyhow::Result<(f64, f64)> {
    let (low, high) = text
        .split_once(',')
        .with_context(|| format!("{what}: {text:?} is not LOW,HIGH (two numbers)"))?;
    let number = |s: &str| -> anyhow::Result<f64> {
        s.trim()
            .parse()
            .with_context(|| format!("{what}: {s:?} is not a number"))
    };
    Ok((number(low)?, number(high)?))
}

fn known_parameter(model: &dyn Model, flag: &str, id: &str) -> anyhow::Result<String> {
    if model.parameter_index(id).is_some() {
        return Ok(id.to_string());
    }
    let allowed: Vec<&str> = model.parameters().iter().map(|s| s.id).collect();
    bail!(
        "{flag} {id}: not a parameter of {}; allowed: {}",
        model.name(),
        allowed.join(", ")
    )
}
