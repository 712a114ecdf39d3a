//! `swayid._swayid`: the compiled half of the Python package, a thin shell
//! over swayid-core's use cases (the same calls the `swayid` CLI and HTTP
//! service make), with NumPy arrays in and out.
//!
//! The public API, its docstrings and argument defaults live in the Python
//! package (`swayid/__init__.py`); these functions take every argument
//! explicitly. Small structured arguments (subject, fit options, recording
//! fields, simulation requests) arrive as JSON text and are read with the
//! core's own serde types, so errors name the field exactly as the HTTP API
//! names it. Sample series arrive as NumPy arrays (float64 or float32) or
//! sequences. An FRF of float64 arrays reads them where they are (the core's
//! [`Samples`] holds the array for the call); a `Recording` kept in Python
//! copies them once, so that what was checked cannot change under it; a
//! float32 array is widened in that one copy.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;
use std::time::Instant;
use swayid_core::anthropometrics::{AnthropometricsError, Subject};
use swayid_core::app::analysis::{fit_frf, fit_recording, AnalysisError};
use swayid_core::app::frf_points::fit_frf_points;
use swayid_core::app::signal_document::{
    choose_spec, published_signal, SignalDocument, SignalError,
};
use swayid_core::app::simulation::{SimulationRequest, SimulationRequestError};
use swayid_core::cancel::Cancel;
use swayid_core::error::InputError;
use swayid_core::fit::{FitError, FitOptions};
use swayid_core::frf_points::{FrfPoints, FrfPointsError};
use swayid_core::model::{model_by_name, UnknownModel};
use swayid_core::recording::{
    ErrorKind, InputOptions, Recording, RecordingError, RecordingFormat, Samples,
};
use swayid_core::spectral::{frequency_response, Binning, FrfOptions, SpectralError};
use swayid_core::units::AngleUnit;

/// Why a call failed (boxed: every binding returns it, and the error path
/// is the rare one).
struct Failure(Box<Reason>);

/// Bad input (raised as `swayid.InputError` with the field), or an error
/// Python already raised (type, I/O).
enum Reason {
    Input {
        field: String,
        kind: ErrorKind,
        message: String,
    },
    Python(PyErr),
}

fn input_error(field: impl Into<String>, kind: ErrorKind, message: impl Into<String>) -> Failure {
    Failure(Box::new(Reason::Input {
        field: field.into(),
        kind,
        message: message.into(),
    }))
}

impl From<PyErr> for Failure {
    fn from(error: PyErr) -> Self {
        Failure(Box::new(Reason::Python(error)))
    }
}

impl From<Failure> for PyErr {
    fn from(failure: Failure) -> Self {
        match *failure.0 {
            Reason::Python(error) => error,
            Reason::Input {
                field,
                kind,
                message,
            } => Python::attach(|py| {
                let kind = match kind {
                    ErrorKind::Malformed => "malformed",
                    ErrorKind::Invalid => "invalid",
                };
                match py
                    .import("swayid._errors")
                    .and_then(|module| module.getattr("InputError"))
                    .and_then(|class| class.call1((message, field, kind)))
                {
                    Ok(exception) => PyErr::from_value(exception),
                    Err(error) => error,
                }
            }),
        }
    }
}

/// An input error of the core, raised with its field and kind (the same
/// field HTTP names).
fn from_input(error: &dyn InputError) -> Failure {
    input_error(error.field().into_owned(), error.kind(), error.to_string())
}

macro_rules! input_errors {
    ($($error:ty),* $(,)?) => {
        $(impl From<$error> for Failure {
            fn from(error: $error) -> Self {
                from_input(&error)
            }
        })*
    };
}

input_errors!(
    RecordingError,
    AnalysisError,
    FitError,
    UnknownModel,
    prts::PrtsError,
    SimulationRequestError,
    SpectralError,
    SignalError,
    FrfPointsError,
);

impl From<AnthropometricsError> for Failure {
    /// A subject's own fields sit under `subject` in every request.
    fn from(error: AnthropometricsError) -> Self {
        input_error(
            format!("subject.{}", error.field()),
            error.kind(),
            error.to_string(),
        )
    }
}

/// Reads `text` (JSON the Python side wrote) as a `T`; a value that does not
/// fit names its path below `prefix` (`subject.mass_kg`, `bounds.Kp`).
fn from_json<T: serde::de::DeserializeOwned>(prefix: &str, text: &str) -> Result<T, Failure> {
    let mut deserializer = serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(&mut deserializer).map_err(|e| {
        let path = e.path().to_string();
        let field = match (prefix, path.as_str()) {
            (_, ".") => prefix.to_string(),
            ("", path) => path.to_string(),
            (prefix, path) => format!("{prefix}.{path}"),
        };
        let shown = if field.is_empty() { "request" } else { &field };
        input_error(
            field.clone(),
            ErrorKind::Malformed,
            format!("{shown}: {}", e.inner()),
        )
    })
}

/// A contiguous float64 NumPy array lent to the core: the array object is
/// held (a strong reference) for as long as the [`Samples`] reading it live.
struct NumpyBuffer {
    _array: Py<PyArray1<f64>>,
    data: *const f64,
    len: usize,
}

// SAFETY: the pointer is into the data of the array `_array` keeps alive;
// it is only read, and only while the binding that lent it still holds
// its read-only borrow of the array (`Take::Lend`, dropped after the
// recording reading it).
unsafe impl Send for NumpyBuffer {}
unsafe impl Sync for NumpyBuffer {}

impl AsRef<[f64]> for NumpyBuffer {
    fn as_ref(&self) -> &[f64] {
        // SAFETY: see `Send`; `data` and `len` are those of a contiguous
        // slice of the live array.
        unsafe { std::slice::from_raw_parts(self.data, self.len) }
    }
}

/// How a binding takes series: `Copy` for a recording kept in Python (the
/// series then cannot change under it), `Lend` for one analysed within the
/// call, which reads contiguous float64 arrays where they are and keeps
/// their read-only borrows here until the call returns.
enum Take<'py> {
    Copy,
    Lend(Vec<PyReadonlyArray1<'py, f64>>),
}

/// A sample series as the core reads it: a contiguous float64 array lent
/// (no copy) or copied once, a float32 array widened in one copy; any other
/// sequence of numbers is converted element by element.
fn samples<'py>(
    field: &str,
    series: &Bound<'py, PyAny>,
    take: &mut Take<'py>,
) -> Result<Samples, Failure> {
    if let Ok(array) = series.extract::<PyReadonlyArray1<'py, f64>>() {
        if let (Take::Lend(borrows), Ok(slice)) = (&mut *take, array.as_slice()) {
            let buffer = NumpyBuffer {
                _array: array.as_unbound().clone_ref(series.py()),
                data: slice.as_ptr(),
                len: slice.len(),
            };
            borrows.push(array);
            return Ok(Samples::shared(std::sync::Arc::new(buffer)));
        }
        return Ok(match array.as_slice() {
            Ok(slice) => slice.to_vec(),
            Err(_) => array.as_array().to_vec(),
        }
        .into());
    }
    if let Ok(array) = series.extract::<PyReadonlyArray1<'py, f32>>() {
        return Ok(array.as_array().iter().map(|&v| f64::from(v)).collect());
    }
    series.extract::<Vec<f64>>().map(Samples::from).map_err(|_| {
        input_error(
            field,
            ErrorKind::Malformed,
            format!(
                "{field}: expected a one-dimensional NumPy array (float64 or float32) or a sequence of numbers"
            ),
        )
    })
}

fn frf_options(
    binning: &str,
    points_per_decade: Option<f64>,
    f_max_hz: Option<f64>,
) -> Result<FrfOptions, Failure> {
    Ok(FrfOptions {
        binning: Binning::parse(binning, points_per_decade)?,
        f_max_hz,
        ..FrfOptions::default()
    })
}

fn angle_unit(text: &str) -> Result<AngleUnit, Failure> {
    from_json(
        "unit",
        &serde_json::Value::String(text.to_string()).to_string(),
    )
}

fn array<'py>(py: Python<'py>, values: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    values.into_pyarray(py)
}

/// One recording: stimulus and response series, sample rate, cycle
/// definition and subject, in the canonical JSON shape of the CLI and API.
#[pyclass(frozen, name = "Recording", module = "swayid")]
struct PyRecording {
    recording: Recording,
    /// Sample times of a simulated recording, in s.
    time_s: Option<Vec<f64>>,
}

#[pymethods]
impl PyRecording {
    /// Samples per second, in Hz.
    #[getter]
    fn sample_rate_hz(&self) -> f64 {
        self.recording.sample_rate_hz
    }

    /// Support-surface angle per sample, in `unit`; None when the recording
    /// relies on its PRTS for an ideal stimulus.
    #[getter]
    fn stimulus<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.recording
            .stimulus
            .as_deref()
            .map(|s| PyArray1::from_slice(py, s))
    }

    /// Body-sway angle per sample, in `unit`.
    #[getter]
    fn response<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.recording.response)
    }

    /// Sample times, in s (from the simulation, else sample index / rate).
    #[getter]
    fn time_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        match &self.time_s {
            Some(t) => PyArray1::from_slice(py, t),
            None => {
                let fs = self.recording.sample_rate_hz;
                array(
                    py,
                    (0..self.recording.response.len())
                        .map(|i| i as f64 / fs)
                        .collect(),
                )
            }
        }
    }

    /// Angle unit of the series: "deg" or "rad".
    #[getter]
    fn unit(&self) -> &'static str {
        self.recording.unit.symbol()
    }

    /// Samples per stimulus cycle, if set.
    #[getter]
    fn cycle_samples(&self) -> Option<usize> {
        self.recording.cycle_samples
    }

    /// Leading cycles discarded as transient.
    #[getter]
    fn skip_cycles(&self) -> usize {
        self.recording.skip_cycles
    }

    #[getter]
    fn label(&self) -> Option<String> {
        self.recording.label.clone()
    }

    #[getter]
    fn condition(&self) -> Option<String> {
        self.recording.condition.clone()
    }

    /// The canonical JSON recording (as `swayid simulate --format json`
    /// writes and `POST /v1/recordings` reads).
    fn to_json(&self) -> Result<String, Failure> {
        serde_json::to_string(&self.recording)
            .map_err(|e| input_error("recording", ErrorKind::Invalid, e.to_string()))
    }

    /// The canonical JSON recording as a dict.
    fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let text = slf.get().to_json()?;
        slf.py().import("json")?.call_method1("loads", (text,))
    }

    fn __len__(&self) -> usize {
        self.recording.response.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Recording({} samples at {} Hz, unit {:?}, cycle_samples {:?})",
            self.recording.response.len(),
            self.recording.sample_rate_hz,
            self.recording.unit.symbol(),
            self.recording.cycle_samples
        )
    }
}

/// The nonparametric FRF of one recording (eqs. 1–2 of the seed paper):
/// H = BS/SS per point, coherence γ², Peterka's 95 % bands.
#[pyclass(frozen, name = "Frf", module = "swayid")]
struct PyFrf {
    frf: swayid_core::spectral::Frf,
    /// The recording's subject, the default body of a fit of this FRF.
    subject: Option<Subject>,
}

impl PyFrf {
    fn column(&self, value: impl Fn(&swayid_core::spectral::FrfPoint) -> f64) -> Vec<f64> {
        self.frf.frequencies.iter().map(value).collect()
    }

    /// An (n, 2) array of bands, NaN where a band is undefined (ν ≤ 2).
    fn bands<'py>(
        &self,
        py: Python<'py>,
        band: impl Fn(&swayid_core::spectral::FrfPoint) -> Option<[f64; 2]>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let flat: Vec<f64> = self
            .frf
            .frequencies
            .iter()
            .flat_map(|p| band(p).unwrap_or([f64::NAN; 2]))
            .collect();
        let array = Array2::from_shape_vec((self.frf.frequencies.len(), 2), flat)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
        Ok(array.into_pyarray(py))
    }
}

#[pymethods]
impl PyFrf {
    /// Frequency of each point, in Hz.
    #[getter]
    fn f_hz<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, self.column(|p| p.f_hz))
    }

    /// H = BS/SS (complex, unitless).
    #[getter(H)]
    fn h<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<num_complex::Complex64>> {
        let h: Vec<num_complex::Complex64> = self.frf.frequencies.iter().map(|p| p.h()).collect();
        h.into_pyarray(py)
    }

    /// |H| (unitless).
    #[getter]
    fn gain<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, self.column(|p| p.gain))
    }

    /// arg H, in degrees, unwrapped from the lowest frequency.
    #[getter]
    fn phase_deg<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, self.column(|p| p.phase_deg))
    }

    /// Squared coherence γ², 0 to 1.
    #[getter]
    fn coherence<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, self.column(|p| p.coherence))
    }

    /// 95 % band of the gain, (n, 2) [low, high]; NaN where undefined.
    #[getter]
    fn gain_ci95<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.bands(py, |p| p.gain_ci95)
    }

    /// 95 % band of the phase, (n, 2) [low, high] in degrees; NaN where undefined.
    #[getter]
    fn phase_ci95_deg<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.bands(py, |p| p.phase_ci95_deg)
    }

    /// Φ_SS,SS per point, in power_unit/Hz.
    #[getter]
    fn stimulus_psd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, self.column(|p| p.stimulus_psd))
    }

    /// Φ_BS,BS per point, in power_unit/Hz.
    #[getter]
    fn response_psd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, self.column(|p| p.response_psd))
    }

    /// Harmonic numbers averaged into each point.
    #[getter]
    fn harmonics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, self.frf.frequencies.iter().map(|p| p.harmonics.clone()))
    }

    /// Cycles averaged.
    #[getter]
    fn cycles_analysed(&self) -> usize {
        self.frf.cycles_analysed
    }

    /// Share of the response power on even harmonics, in %.
    #[getter]
    fn even_harmonic_power_pct(&self) -> f64 {
        self.frf.even_harmonic_power_pct
    }

    /// Share of the stimulus power on even harmonics, in %.
    #[getter]
    fn stimulus_even_harmonic_power_pct(&self) -> f64 {
        self.frf.stimulus_even_harmonic_power_pct
    }

    /// Variance of the cycle-averaged response, in power_unit.
    #[getter]
    fn periodic_power(&self) -> f64 {
        self.frf.periodic_power
    }

    /// Mean squared deviation of the cycles from their average, in power_unit.
    #[getter]
    fn remnant_power(&self) -> f64 {
        self.frf.remnant_power
    }

    /// "none", "peterka" or "log".
    #[getter]
    fn binning(&self) -> &'static str {
        self.frf.binning
    }

    /// The recording's angle unit squared ("deg^2", "rad^2").
    #[getter]
    fn power_unit(&self) -> String {
        self.frf.power_unit.clone()
    }

    /// In Hz.
    #[getter]
    fn sample_rate_hz(&self) -> f64 {
        self.frf.sample_rate_hz
    }

    #[getter]
    fn cycle_samples(&self) -> usize {
        self.frf.cycle_samples
    }

    /// 1 / cycle duration, in Hz.
    #[getter]
    fn fundamental_hz(&self) -> f64 {
        self.frf.fundamental_hz
    }

    /// Highest harmonic analysed, in Hz.
    #[getter]
    fn f_max_hz(&self) -> f64 {
        self.frf.f_max_hz
    }

    /// The FRF document (as `swayid frf --format json` writes it).
    fn to_json(&self) -> Result<String, Failure> {
        serde_json::to_string(&self.frf)
            .map_err(|e| input_error("frf", ErrorKind::Invalid, e.to_string()))
    }

    /// The FRF document as a dict.
    fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let text = slf.get().to_json()?;
        slf.py().import("json")?.call_method1("loads", (text,))
    }

    /// One row per FRF point as a pandas DataFrame (needs pandas).
    fn to_pandas<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        slf.py()
            .import("swayid._frames")?
            .call_method1("frf_frame", (slf,))
    }

    fn __len__(&self) -> usize {
        self.frf.frequencies.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Frf({} points, {}–{} Hz, {} cycles, binning {})",
            self.frf.frequencies.len(),
            self.frf.frequencies.first().map_or(f64::NAN, |p| p.f_hz),
            self.frf.frequencies.last().map_or(f64::NAN, |p| p.f_hz),
            self.frf.cycles_analysed,
            self.frf.binning
        )
    }
}

/// A fit report held natively: the small members go to Python as JSON, the
/// model FRF (one point per measured frequency, thousands at 1 kHz) as
/// arrays, and the whole document only when asked for.
#[pyclass(frozen, name = "FitReport", module = "swayid")]
struct PyFitReport {
    /// The report with an empty `frf_model`.
    summary: swayid_core::fit::FitReport,
    /// Its model FRF, kept apart so that the summary is written without
    /// copying it.
    frf_model: Vec<swayid_core::fit::FrfPoint>,
}

impl PyFitReport {
    fn new(mut report: swayid_core::fit::FitReport) -> Self {
        let frf_model = std::mem::take(&mut report.frf_model);
        PyFitReport {
            summary: report,
            frf_model,
        }
    }
}

#[pymethods]
impl PyFitReport {
    /// The report as `swayid fit --format json` writes it.
    fn to_json(&self) -> Result<String, Failure> {
        let mut report = self.summary.clone();
        report.frf_model = self.frf_model.clone();
        report_json(&report)
    }

    /// The report without its model FRF (`frf_model` is `[]`).
    fn summary_json(&self) -> Result<String, Failure> {
        report_json(&self.summary)
    }

    /// Frequencies of the model FRF, in Hz.
    #[getter]
    fn f_hz<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, self.frf_model.iter().map(|p| p.f_hz).collect())
    }

    /// The fitted model's H at `f_hz` (complex, unitless).
    #[getter(H)]
    fn h<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<num_complex::Complex64>> {
        let h: Vec<num_complex::Complex64> = self
            .frf_model
            .iter()
            .map(|p| num_complex::Complex64::new(p.re, p.im))
            .collect();
        h.into_pyarray(py)
    }
}

/// A recording from series: the fields in `fields_json` (the recording's
/// names: `sample_rate_hz`, `cycle_samples`, `skip_cycles`, `unit`, `prts`,
/// …) set on top; the series taken as `take` says.
fn recording_of<'py>(
    stimulus: Option<&Bound<'py, PyAny>>,
    response: &Bound<'py, PyAny>,
    fields_json: &str,
    cycle_starts: Option<Vec<usize>>,
    take: &mut Take<'py>,
) -> Result<Recording, Failure> {
    let overrides: InputOptions = from_json("", fields_json)?;
    let stimulus = stimulus.map(|s| samples("stimulus", s, take)).transpose()?;
    let response = samples("response", response, take)?;
    let mut recording = Recording::new(
        overrides.sample_rate_hz.unwrap_or(f64::NAN),
        Vec::new(),
        response,
    );
    recording.stimulus = stimulus;
    recording.cycle_starts = cycle_starts;
    overrides.apply(&mut recording)?;
    Ok(recording)
}

/// A recording from series (see `swayid.recording`).
#[pyfunction]
#[pyo3(signature = (stimulus, response, fields_json, cycle_starts))]
fn make_recording(
    stimulus: Option<&Bound<'_, PyAny>>,
    response: &Bound<'_, PyAny>,
    fields_json: &str,
    cycle_starts: Option<Vec<usize>>,
) -> Result<PyRecording, Failure> {
    let recording = recording_of(
        stimulus,
        response,
        fields_json,
        cycle_starts,
        &mut Take::Copy,
    )?;
    recording.validate()?;
    Ok(PyRecording {
        recording,
        time_s: None,
    })
}

/// The FRF of series (see `swayid.frf`).
#[pyfunction]
#[pyo3(signature = (stimulus, response, fields_json, cycle_starts, binning, points_per_decade, f_max_hz))]
#[allow(clippy::too_many_arguments)]
fn frf_of_series(
    py: Python<'_>,
    stimulus: Option<&Bound<'_, PyAny>>,
    response: &Bound<'_, PyAny>,
    fields_json: &str,
    cycle_starts: Option<Vec<usize>>,
    binning: &str,
    points_per_decade: Option<f64>,
    f_max_hz: Option<f64>,
) -> Result<PyFrf, Failure> {
    let options = frf_options(binning, points_per_decade, f_max_hz)?;
    let mut lent = Take::Lend(Vec::new());
    let recording = recording_of(stimulus, response, fields_json, cycle_starts, &mut lent)?;
    let frf = py.detach(|| frequency_response(&recording, &options))?;
    let subject = recording.subject;
    // The arrays' borrows end only after the recording reading them.
    drop(recording);
    drop(lent);
    Ok(PyFrf { frf, subject })
}

/// The FRF of a recording, with `fields_json` set on top of its fields.
#[pyfunction]
#[pyo3(signature = (recording, fields_json, binning, points_per_decade, f_max_hz))]
fn frf_of_recording(
    py: Python<'_>,
    recording: &Bound<'_, PyRecording>,
    fields_json: &str,
    binning: &str,
    points_per_decade: Option<f64>,
    f_max_hz: Option<f64>,
) -> Result<PyFrf, Failure> {
    let options = frf_options(binning, points_per_decade, f_max_hz)?;
    let recording = with_fields(&recording.get().recording, fields_json)?;
    let frf = py.detach(|| frequency_response(&recording, &options))?;
    Ok(PyFrf {
        frf,
        subject: recording.subject,
    })
}

/// `recording` itself when no fields are set, else a copy with them set.
fn with_fields<'a>(
    recording: &'a Recording,
    fields_json: &str,
) -> Result<std::borrow::Cow<'a, Recording>, Failure> {
    let overrides: InputOptions = from_json("", fields_json)?;
    if overrides == InputOptions::default() {
        return Ok(std::borrow::Cow::Borrowed(recording));
    }
    let mut copy = recording.clone();
    overrides.apply(&mut copy)?;
    Ok(std::borrow::Cow::Owned(copy))
}

fn fit_inputs(
    subject_json: Option<&str>,
    model: &str,
    options_json: &str,
) -> Result<
    (
        Option<Subject>,
        &'static dyn swayid_core::model::Model,
        FitOptions,
    ),
    Failure,
> {
    let subject = subject_json
        .map(|text| from_json::<Subject>("subject", text))
        .transpose()?;
    let model = model_by_name(model)?;
    let options: FitOptions = from_json("", options_json)?;
    Ok((subject, model, options))
}

/// A fit of an FRF (see `swayid.fit`).
#[pyfunction]
#[pyo3(signature = (frf, subject_json, model, options_json))]
fn fit_of_frf(
    py: Python<'_>,
    frf: &Bound<'_, PyFrf>,
    subject_json: Option<&str>,
    model: &str,
    options_json: &str,
) -> Result<PyFitReport, Failure> {
    let (subject, model, options) = fit_inputs(subject_json, model, options_json)?;
    let frf = frf.get();
    let subject = subject
        .or(frf.subject)
        .ok_or(Failure::from(AnalysisError::NoSubject))?;
    // The core's error becomes a (boxed) `Failure` inside the closure: it is
    // large, and `detach` would move it out by value.
    let report = py.detach(|| {
        fit_frf(&frf.frf, model, &subject, &options, &Cancel::never()).map_err(Failure::from)
    })?;
    Ok(PyFitReport::new(report))
}

/// A fit of a recording; returns its FRF and the fit report.
#[pyfunction]
#[pyo3(signature = (recording, fields_json, subject_json, model, options_json, binning, points_per_decade, f_max_hz))]
#[allow(clippy::too_many_arguments)]
fn fit_of_recording(
    py: Python<'_>,
    recording: &Bound<'_, PyRecording>,
    fields_json: &str,
    subject_json: Option<&str>,
    model: &str,
    options_json: &str,
    binning: &str,
    points_per_decade: Option<f64>,
    f_max_hz: Option<f64>,
) -> Result<(PyFrf, PyFitReport), Failure> {
    let (subject, model, options) = fit_inputs(subject_json, model, options_json)?;
    let frf_options = frf_options(binning, points_per_decade, f_max_hz)?;
    let recording = with_fields(&recording.get().recording, fields_json)?;
    let result = py.detach(|| {
        fit_recording(
            &recording,
            &frf_options,
            model,
            subject.as_ref(),
            &options,
            &Cancel::never(),
        )
        .map_err(Failure::from)
    })?;
    Ok((
        PyFrf {
            frf: result.frf,
            subject: subject.or(recording.subject),
        },
        PyFitReport::new(result.fit),
    ))
}

/// A fit of FRF points given as CSV or JSON text (see `swayid.fit_points`).
#[pyfunction]
#[pyo3(signature = (text, subject_json, model, options_json))]
fn fit_of_frf_points(
    py: Python<'_>,
    text: &str,
    subject_json: Option<&str>,
    model: &str,
    options_json: &str,
) -> Result<PyFitReport, Failure> {
    let (subject, model, options) = fit_inputs(subject_json, model, options_json)?;
    let points = FrfPoints::from_text(text)?;
    let report = py.detach(|| {
        fit_frf_points(&points, model, subject.as_ref(), &options, &Cancel::never())
            .map_err(Failure::from)
    })?;
    Ok(PyFitReport::new(report))
}

fn report_json(report: &swayid_core::fit::FitReport) -> Result<String, Failure> {
    serde_json::to_string(report).map_err(|e| input_error("fit", ErrorKind::Invalid, e.to_string()))
}

/// A simulated recording from a simulation request (the JSON of
/// `POST /v1/simulations`).
#[pyfunction]
fn simulate(py: Python<'_>, request_json: &str) -> Result<PyRecording, Failure> {
    let request: SimulationRequest = from_json("", request_json)?;
    let simulated = py.detach(|| request.run(&Cancel::never()))?;
    Ok(PyRecording {
        recording: simulated.recording,
        time_s: Some(simulated.time_s),
    })
}

/// The recording in the file at `path`, read as the CLI reads it (format
/// from the name and contents) with the input options in `fields_json`
/// (the CLI's and HTTP's names; unset columns at the CLI's defaults, the
/// time column optional).
#[pyfunction]
fn read(py: Python<'_>, path: PathBuf, fields_json: &str) -> Result<PyRecording, Failure> {
    let options: InputOptions = from_json("", fields_json)?;
    let bytes = std::fs::read(&path).map_err(PyErr::from)?;
    let format = RecordingFormat::detect(&path.to_string_lossy(), &bytes);
    let recording = py.detach(|| Recording::from_bytes(&bytes, format, &options))?;
    Ok(PyRecording {
        recording,
        time_s: None,
    })
}

/// A recording from its canonical JSON (e.g. `GET /v1/recordings/{id}`).
#[pyfunction]
fn recording_from_json(text: &str) -> Result<PyRecording, Failure> {
    Ok(PyRecording {
        recording: Recording::from_json_str(text)?,
        time_s: None,
    })
}

/// A PRTS signal as a dict: the `swayid prts --format json` document with
/// `spec` as JSON text and the series as arrays.
#[pyfunction]
#[pyo3(signature = (preset, order, state_duration_s, feedback, seed, start_state, invert, sample_rate_hz, amplitude_pp, unit, cycles, lead_in_s, lead_out_s))]
#[allow(clippy::too_many_arguments)]
fn prts_signal<'py>(
    py: Python<'py>,
    preset: Option<&str>,
    order: Option<u8>,
    state_duration_s: Option<f64>,
    feedback: Option<Vec<i64>>,
    seed: Option<Vec<i64>>,
    start_state: usize,
    invert: bool,
    sample_rate_hz: f64,
    amplitude_pp: f64,
    unit: &str,
    cycles: usize,
    lead_in_s: f64,
    lead_out_s: f64,
) -> Result<Bound<'py, PyDict>, Failure> {
    if preset.is_some() && order.is_some() {
        return Err(input_error(
            "order",
            ErrorKind::Malformed,
            "give either preset or order (with state_duration_s), not both",
        ));
    }
    let unit = angle_unit(unit)?;
    let mut spec = choose_spec(preset, order, state_duration_s)?.ok_or_else(|| {
        input_error(
            if order.is_some() {
                "state_duration_s"
            } else {
                "preset"
            },
            ErrorKind::Malformed,
            "give either preset (prts-80, prts-242) or order with state_duration_s",
        )
    })?;
    spec.feedback = feedback.map(|d| ternary("feedback", d)).transpose()?;
    spec.seed = seed.map(|d| ternary("seed", d)).transpose()?;
    spec.start_state = start_state;
    spec.invert = invert;
    let mut options = prts::SignalOptions::new(sample_rate_hz, amplitude_pp, cycles);
    options.lead_in_s = lead_in_s;
    options.lead_out_s = lead_out_s;
    // The same bounds as `swayid prts` and `GET /v1/prts`, checked first.
    let signal = py.detach(|| published_signal(&spec, &options, unit))?;
    let document = SignalDocument::new(&spec, &signal, unit, cycles);
    let out = PyDict::new(py);
    let spec_json = serde_json::to_string(&spec)
        .map_err(|e| input_error("prts", ErrorKind::Invalid, e.to_string()))?;
    out.set_item("spec", spec_json)?;
    out.set_item("unit", document.unit)?;
    out.set_item("sample_rate_hz", document.sample_rate_hz)?;
    out.set_item("samples", document.samples)?;
    out.set_item("states_in_period", document.states_in_period)?;
    out.set_item("samples_per_state", document.samples_per_state)?;
    out.set_item("cycle_samples", document.cycle_samples)?;
    out.set_item("cycles", document.cycles)?;
    out.set_item("lead_in_samples", document.lead_in_samples)?;
    out.set_item("lead_out_samples", document.lead_out_samples)?;
    out.set_item("period_s", document.period_s)?;
    out.set_item("fundamental_hz", document.fundamental_hz)?;
    out.set_item(
        "excited_frequencies_hz",
        PyArray1::from_slice(py, document.excited_frequencies_hz),
    )?;
    let time_s = document.time_s;
    out.set_item("time_s", array(py, time_s))?;
    out.set_item("velocity", array(py, signal.velocity))?;
    out.set_item("position", array(py, signal.position))?;
    Ok(out)
}

/// Digits of a feedback or seed list as the PRTS spec holds them; a value
/// outside i8 cannot be ternary and is refused here with its position.
fn ternary(field: &'static str, digits: Vec<i64>) -> Result<Vec<i8>, Failure> {
    digits
        .into_iter()
        .enumerate()
        .map(|(index, d)| {
            i8::try_from(d).map_err(|_| {
                input_error(
                    field,
                    ErrorKind::Invalid,
                    format!("{field}[{index}]: {d} is not −1, 0 or 1"),
                )
            })
        })
        .collect()
}

/// Seconds each of `repeats` runs of the core's FRF took on these series
/// (for the overhead benchmark: the Rust time without the Python call).
#[pyfunction]
fn bench_core_frf(
    py: Python<'_>,
    recording: &Bound<'_, PyRecording>,
    repeats: usize,
) -> Result<Vec<f64>, Failure> {
    let recording = &recording.get().recording;
    let options = FrfOptions::default();
    py.detach(|| {
        (0..repeats)
            .map(|_| {
                let start = Instant::now();
                frequency_response(recording, &options)?;
                Ok(start.elapsed().as_secs_f64())
            })
            .collect()
    })
}

/// Seconds each of `repeats` runs of the core's fit of this FRF took.
#[pyfunction]
fn bench_core_fit(
    py: Python<'_>,
    frf: &Bound<'_, PyFrf>,
    subject_json: &str,
    repeats: usize,
) -> Result<Vec<f64>, Failure> {
    let (subject, model, options) = fit_inputs(Some(subject_json), "ic", "{}")?;
    let subject = subject.ok_or(Failure::from(AnalysisError::NoSubject))?;
    let frf = &frf.get().frf;
    py.detach(|| {
        (0..repeats)
            .map(|_| {
                let start = Instant::now();
                fit_frf(frf, model, &subject, &options, &Cancel::never())?;
                Ok(start.elapsed().as_secs_f64())
            })
            .collect()
    })
}

#[pymodule]
fn _swayid(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add("__version__", env!("CARGO_PKG_VERSION"))?;
    module.add_class::<PyRecording>()?;
    module.add_class::<PyFrf>()?;
    module.add_class::<PyFitReport>()?;
    module.add_function(wrap_pyfunction!(make_recording, module)?)?;
    module.add_function(wrap_pyfunction!(frf_of_series, module)?)?;
    module.add_function(wrap_pyfunction!(frf_of_recording, module)?)?;
    module.add_function(wrap_pyfunction!(fit_of_frf, module)?)?;
    module.add_function(wrap_pyfunction!(fit_of_recording, module)?)?;
    module.add_function(wrap_pyfunction!(fit_of_frf_points, module)?)?;
    module.add_function(wrap_pyfunction!(simulate, module)?)?;
    module.add_function(wrap_pyfunction!(read, module)?)?;
    module.add_function(wrap_pyfunction!(recording_from_json, module)?)?;
    module.add_function(wrap_pyfunction!(prts_signal, module)?)?;
    module.add_function(wrap_pyfunction!(bench_core_frf, module)?)?;
    module.add_function(wrap_pyfunction!(bench_core_fit, module)?)?;
    Ok(())
}
