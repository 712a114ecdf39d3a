"""swayid: identification of human balance control from support-surface
tilt experiments, in Python.

The science is swayid-core (Rust), the same code the ``swayid`` command line
and HTTP service run; this package passes NumPy arrays in and out.

Data flow: a PRTS tilt stimulus (:func:`prts`) → a recording of stimulus SS
and body sway BS (:func:`read`, :func:`recording`, :func:`simulate`) → the
FRF H = BS/SS with coherence and 95 % bands (:func:`frf`) → the
independent-channel model fitted with SEM and VAF (:func:`fit`).

Units: angles in the recording's unit (``"deg"`` or ``"rad"``), times in s,
frequencies in Hz, sample rates in Hz, model parameters in SI with radians
(Kp N·m/rad, Kd N·m·s/rad, tau_d s, Kf and tau_f as the model lists them),
subject mass in kg, heights in m, inertia in kg·m².

Errors: bad input raises :class:`InputError` (a ValueError) whose ``field``
names the input as the HTTP API does. :class:`Client` talks to a running
``swayid serve``.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any, Mapping, Sequence

import numpy as np

from . import _swayid
from ._errors import ApiError, ApiInputError, InputError
from ._results import FitResult, Parameter, Signal
from ._swayid import Frf, Recording
from .client import Client

__version__: str = _swayid.__version__

__all__ = [
    "ApiError",
    "ApiInputError",
    "Client",
    "FitResult",
    "Frf",
    "InputError",
    "Parameter",
    "Recording",
    "Signal",
    "fit",
    "fit_points",
    "frf",
    "prts",
    "read",
    "recording",
    "simulate",
]

def _plain(value: Any, field: str) -> Any:
    """``value`` as JSON-ready Python data; non-finite numbers and
    unsupported types raise :class:`InputError` naming ``field``."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, int):
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            raise InputError(f"{field}: {value} is not a finite number", field, "malformed")
        return value
    if isinstance(value, Mapping):
        return {str(k): _plain(v, f"{field}.{k}" if field else str(k)) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_plain(v, field) for v in (value.tolist() if isinstance(value, np.ndarray) else value)]
    raise InputError(
        f"{field}: {type(value).__name__} is not a number, string, list or dict", field, "malformed"
    )


def _json(members: Mapping[str, Any]) -> str:
    """The members that are not None, as a JSON object."""
    return json.dumps({k: _plain(v, k) for k, v in members.items() if v is not None})


def _fields(
    sample_rate_hz: float | None,
    cycle_samples: int | None,
    skip_cycles: int | None,
    start_sample: int | None,
    stimulus_lag_samples: int | None,
    unit: str | None,
    prts: str | None,
    stimulus_amplitude_pp: float | None,
    markers: Mapping[str, Any] | None = None,
) -> str:
    return _json(
        {
            "sample_rate_hz": sample_rate_hz,
            "cycle_samples": cycle_samples,
            "skip_cycles": skip_cycles,
            "start_sample": start_sample,
            "stimulus_lag_samples": stimulus_lag_samples,
            "unit": unit,
            "prts": prts,
            "stimulus_amplitude_pp": stimulus_amplitude_pp,
            "markers": markers,
        }
    )


def _indices(values: Sequence[int] | None, field: str) -> list[int] | None:
    if values is None:
        return None
    plain = _plain(list(values), field)
    if not all(isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in plain):
        raise InputError(f"{field}: sample indices must be whole numbers ≥ 0", field, "malformed")
    return plain


def prts(
    preset: str | None = None,
    *,
    sample_rate_hz: float,
    amplitude_pp: float,
    order: int | None = None,
    state_duration_s: float | None = None,
    feedback: Sequence[int] | None = None,
    seed: Sequence[int] | None = None,
    start_state: int = 0,
    invert: bool = False,
    unit: str = "deg",
    cycles: int = 1,
    lead_in_s: float = 0.0,
    lead_out_s: float = 0.0,
) -> Signal:
    """A pseudorandom ternary sequence (PRTS) tilt signal.

    Give ``preset`` (``"prts-80"``: order 4, 0.25 s states, 20 s period;
    ``"prts-242"``: order 5, 60.5 s) or ``order`` (2–7) with
    ``state_duration_s`` (s). ``sample_rate_hz`` (Hz) times the state
    duration must be a whole number. ``amplitude_pp`` is the peak-to-peak
    position in ``unit`` (``"deg"``/``"rad"``); velocity is in unit/s.
    ``feedback``/``seed``: one digit (−1, 0, 1) per stage; ``start_state``
    shifts the sequence; ``invert`` flips its sign; ``cycles`` whole periods
    with ``lead_in_s``/``lead_out_s`` (s) of zeros around them.

    Equals ``swayid prts --format json`` and ``GET /v1/prts``.
    """
    document = _swayid.prts_signal(
        preset,
        _integer(order, "order"),
        _number(state_duration_s, "state_duration_s"),
        None if feedback is None else _indices_signed(feedback, "feedback"),
        None if seed is None else _indices_signed(seed, "seed"),
        _integer(start_state, "start_state"),
        bool(invert),
        _number(sample_rate_hz, "sample_rate_hz"),
        _number(amplitude_pp, "amplitude_pp"),
        unit,
        _integer(cycles, "cycles"),
        _number(lead_in_s, "lead_in_s"),
        _number(lead_out_s, "lead_out_s"),
    )
    return Signal(document)


def _number(value: Any, field: str) -> Any:
    if value is None:
        return None
    plain = _plain(value, field)
    if isinstance(plain, bool) or not isinstance(plain, (int, float)):
        raise InputError(f"{field}: {value!r} is not a number", field, "malformed")
    return float(plain)


def _integer(value: Any, field: str) -> Any:
    if value is None:
        return None
    plain = _plain(value, field)
    if isinstance(plain, bool) or not isinstance(plain, int) or plain < 0:
        raise InputError(f"{field}: {value!r} is not a whole number ≥ 0", field, "malformed")
    if field == "order" and plain > 255:
        raise InputError(f"order: {plain} is not an order of 2 to 7", field, "invalid")
    return plain


def _indices_signed(values: Sequence[int], field: str) -> list[int]:
    plain = _plain(list(values), field)
    if not all(isinstance(v, int) and not isinstance(v, bool) for v in plain):
        raise InputError(f"{field}: give whole numbers −1, 0 or 1", field, "malformed")
    return plain


def recording(
    stimulus: Any,
    response: Any,
    sample_rate_hz: float,
    *,
    cycle_samples: int | None = None,
    skip_cycles: int | None = None,
    start_sample: int | None = None,
    cycle_starts: Sequence[int] | None = None,
    stimulus_lag_samples: int | None = None,
    unit: str | None = None,
    prts: str | None = None,
    stimulus_amplitude_pp: float | None = None,
) -> Recording:
    """A recording from series: ``stimulus`` (support-surface angle SS) and
    ``response`` (body-sway angle BS), one value per sample in ``unit``
    (default ``"deg"``), NumPy float64/float32 arrays or sequences;
    ``stimulus`` may be None with ``prts`` (and ``stimulus_amplitude_pp``).
    ``sample_rate_hz`` in Hz; ``cycle_samples`` samples per stimulus period
    (or from ``prts``); ``skip_cycles`` leading cycles dropped as transient
    (default 1). The series are copied once (a float64 array's later
    changes do not reach the recording, which is validated here)."""
    return _swayid.make_recording(
        stimulus,
        response,
        _fields(sample_rate_hz, cycle_samples, skip_cycles, start_sample,
                stimulus_lag_samples, unit, prts, stimulus_amplitude_pp),
        _indices(cycle_starts, "cycle_starts"),
    )


def frf(
    stimulus: Any,
    response: Any = None,
    sample_rate_hz: float | None = None,
    *,
    cycle_samples: int | None = None,
    skip_cycles: int | None = None,
    start_sample: int | None = None,
    cycle_starts: Sequence[int] | None = None,
    stimulus_lag_samples: int | None = None,
    unit: str | None = None,
    prts: str | None = None,
    stimulus_amplitude_pp: float | None = None,
    binning: str = "none",
    points_per_decade: float | None = None,
    f_max_hz: float | None = None,
) -> Frf:
    """The frequency response function of a trial (seed paper eqs. 1–2).

    ``stimulus`` and ``response`` are the support-surface (SS) and body-sway
    (BS) angles, one value per sample, in ``unit`` (``"deg"`` default, or
    ``"rad"``): NumPy float64 arrays (read where they are, not copied, when
    contiguous; else copied once), float32 arrays (widened once) or
    sequences of numbers. Or pass a :class:`Recording` as the only
    positional argument; the keywords then replace its fields.
    ``sample_rate_hz`` in Hz; ``cycle_samples`` samples per stimulus period
    (or from ``prts``, a preset name); ``skip_cycles`` leading cycles
    dropped as transient (default 1); ``start_sample``/``cycle_starts``
    where cycles start; ``stimulus_lag_samples`` stimulus windows start this
    many samples after the response windows.

    ``binning``: ``"none"`` (every odd harmonic), ``"peterka"`` (Peterka's
    overlapping groups) or ``"log"`` (``points_per_decade`` per decade);
    ``f_max_hz`` (Hz) the highest frequency analysed.

    Returns an :class:`Frf`: arrays ``f_hz`` (Hz), ``H`` (complex,
    unitless), ``gain``, ``phase_deg`` (deg), ``coherence`` (γ²),
    ``gain_ci95``/``phase_ci95_deg`` ((n, 2) bands), PSDs; ``to_dict()``
    equals ``swayid frf --format json``; ``to_pandas()`` with pandas.
    """
    fields = _fields(sample_rate_hz,
                     cycle_samples, skip_cycles, start_sample, stimulus_lag_samples,
                     unit, prts, stimulus_amplitude_pp)
    if isinstance(stimulus, Recording):
        if response is not None or cycle_starts is not None:
            raise InputError(
                "response: give either a Recording or the stimulus and response series",
                "response",
                "malformed",
            )
        return _swayid.frf_of_recording(
            stimulus, fields, binning, _number(points_per_decade, "points_per_decade"),
            _number(f_max_hz, "f_max_hz"))
    if response is None:
        raise InputError("response: the body-sway series is required", "response", "malformed")
    if sample_rate_hz is None:
        raise InputError("sample_rate_hz: the sample rate (Hz) is required", "sample_rate_hz",
                         "malformed")
    return _swayid.frf_of_series(
        stimulus, response, fields, _indices(cycle_starts, "cycle_starts"), binning,
        _number(points_per_decade, "points_per_decade"), _number(f_max_hz, "f_max_hz"))


def fit(
    frf_or_recording: Frf | Recording,
    subject: Mapping[str, float] | None = None,
    model: str = "ic",
    *,
    fixed: Mapping[str, float] | None = None,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    starts: int | None = None,
    initial: Mapping[str, float] | None = None,
    band_hz: tuple[float, float] | None = None,
    max_iterations: int | None = None,
    binning: str = "none",
    points_per_decade: float | None = None,
    f_max_hz: float | None = None,
) -> FitResult:
    """The model family ``model`` (``"ic"``: Peterka's independent channel,
    eq. 3; ``"ic-passive"``, ``"ic-pid"``, ``"ic-activation"``,
    ``"impedance"`` for a torque stimulus; see the README's "Model
    families") fitted to an FRF (seed paper eqs. 4–7).

    ``frf_or_recording``: an :class:`Frf` (from :func:`frf`) or a
    :class:`Recording` (its FRF is computed with ``binning``,
    ``points_per_decade``, ``f_max_hz`` first). ``subject``: the body as
    ``{"mass_kg": kg, "height_m": m}`` (Winter's tables) or ``{"m_kg": kg,
    "h_m": m, "J_kgm2": kg·m²}``; default: the recording's. Parameter maps by
    id in SI units: ``fixed`` (held at a value, e.g. ``{"Kf": 0}``),
    ``bounds`` (``{"Kp": (300, 3000)}`` in N·m/rad), ``initial`` (first
    start). ``starts``: multi-start count (default 12); ``band_hz``: fitted
    band in Hz (default (0.05, 2.05)); ``max_iterations`` per start.

    Returns a :class:`FitResult`: ``parameters`` (value, sem, unit, …),
    ``vaf_pct`` (%), ``cost``, ``warnings``; ``to_dict()`` equals
    ``swayid fit --format json``.
    """
    options = _json(
        {
            "fixed": fixed,
            "bounds": None if bounds is None else {k: list(v) for k, v in bounds.items()},
            "starts": starts,
            "initial": initial,
            "band_hz": None if band_hz is None else list(band_hz),
            "max_iterations": max_iterations,
        }
    )
    subject_json = None if subject is None else json.dumps(_plain(subject, "subject"))
    if isinstance(frf_or_recording, Frf):
        if binning != "none" or points_per_decade is not None or f_max_hz is not None:
            raise InputError(
                "binning: the FRF is already computed; binning, points_per_decade and f_max_hz "
                "apply to a Recording",
                "binning",
                "malformed",
            )
        return FitResult(_swayid.fit_of_frf(frf_or_recording, subject_json, model, options),
                         frf_or_recording)
    if isinstance(frf_or_recording, Recording):
        frf_result, report = _swayid.fit_of_recording(
            frf_or_recording, "{}", subject_json, model, options, binning,
            _number(points_per_decade, "points_per_decade"), _number(f_max_hz, "f_max_hz"))
        return FitResult(report, frf_result)
    raise InputError(
        f"frf_or_recording: expected swayid.Frf or swayid.Recording, got "
        f"{type(frf_or_recording).__name__}",
        "frf_or_recording",
        "malformed",
    )


def fit_points(
    points: str | os.PathLike[str],
    subject: Mapping[str, float] | None = None,
    model: str = "ic",
    *,
    fixed: Mapping[str, float] | None = None,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    starts: int | None = None,
    initial: Mapping[str, float] | None = None,
    band_hz: tuple[float, float] | None = None,
    max_iterations: int | None = None,
) -> FitResult:
    """The model family ``model`` fitted to FRF points given directly (a
    published or normative FRF, or one computed elsewhere), as ``swayid fit
    --frf FILE``: the same cost (eqs. 4–5, weighted by the points'
    coherence) and SEM (eq. 7); no VAF (``vaf_pct`` is None, ``vaf_note``
    says why).

    ``points``: a path to, or the text of, CSV with the header
    ``f_hz,re,im[,coherence]`` or ``f_hz,gain,phase_deg[,coherence]`` (gain
    unitless, phase in degrees; coherence 1 when absent), or JSON
    ``{"points": [{"f_hz", "re", "im" | "gain", "phase_deg",
    "coherence"?}], "subject"?, "label"?}``. ``subject`` (default: the
    document's) and the fit options as for :func:`fit`.
    """
    if isinstance(points, os.PathLike) or (
        isinstance(points, str) and "\n" not in points and os.path.exists(points)
    ):
        with open(points, encoding="utf-8") as file:
            text = file.read()
    elif isinstance(points, str):
        text = points
    else:
        raise InputError(
            f"points: expected a path or CSV/JSON text, got {type(points).__name__}",
            "points",
            "malformed",
        )
    options = _json(
        {
            "fixed": fixed,
            "bounds": None if bounds is None else {k: list(v) for k, v in bounds.items()},
            "starts": starts,
            "initial": initial,
            "band_hz": None if band_hz is None else list(band_hz),
            "max_iterations": max_iterations,
        }
    )
    subject_json = None if subject is None else json.dumps(_plain(subject, "subject"))
    return FitResult(_swayid.fit_of_frf_points(text, subject_json, model, options))


def simulate(
    subject: Mapping[str, float],
    *,
    preset: str = "prts-80",
    prts: Mapping[str, Any] | None = None,
    cycles: int = 6,
    sample_rate_hz: float = 100.0,
    amplitude_pp: float = 1.0,
    unit: str = "deg",
    model: str = "ic",
    parameters: Mapping[str, float] | None = None,
    noise_torque_rms_nm: float = 0.0,
    noise_sensor_rms: float = 0.0,
    seed: int = 1,
    skip_cycles: int = 1,
    label: str | None = None,
    condition: str | None = None,
) -> Recording:
    """A simulated trial of the closed loop (the model in the time domain,
    driven by a PRTS tilt), as ``swayid simulate`` and ``POST
    /v1/simulations`` make it.

    ``subject``: ``{"mass_kg": kg, "height_m": m}`` or ``{"m_kg": kg, "h_m":
    m, "J_kgm2": kg·m²}``; ``preset`` (or a full ``prts`` spec
    dict), ``cycles`` periods at ``sample_rate_hz`` (Hz), tilt
    ``amplitude_pp`` peak to peak in ``unit``; ``parameters`` by id in SI
    units (Kp N·m/rad, tau_d s, …; unset: the model's default for the
    subject); pink noise of ``noise_torque_rms_nm`` (N·m RMS) on the ankle
    torque and ``noise_sensor_rms`` (``unit`` RMS) on the sensed angle,
    from ``seed``. Returns a :class:`Recording` with ``time_s`` (s).
    """
    request = _json(
        {
            "preset": preset,
            "prts": prts,
            "cycles": cycles,
            "sample_rate_hz": sample_rate_hz,
            "amplitude_pp": amplitude_pp,
            "unit": unit,
            "subject": subject,
            "model": model,
            "parameters": parameters,
            "noise_torque_rms_nm": noise_torque_rms_nm,
            "noise_sensor_rms": noise_sensor_rms,
            "seed": seed,
            "skip_cycles": skip_cycles,
            "label": label,
            "condition": condition,
        }
    )
    return _swayid.simulate(request)


def read(
    path: str | os.PathLike[str],
    *,
    sample_rate_hz: float | None = None,
    cycle_samples: int | None = None,
    skip_cycles: int | None = None,
    start_sample: int | None = None,
    stimulus_lag_samples: int | None = None,
    unit: str | None = None,
    prts: str | None = None,
    stimulus_amplitude_pp: float | None = None,
    markers: Mapping[str, Any] | None = None,
    time_column: str | None = None,
    stimulus_column: str | None = None,
    response_column: str | None = None,
    hip_column: str | None = None,
    shoulder_column: str | None = None,
    columns: str | Sequence[str] | None = None,
    variable: str | None = None,
    **options: Any,
) -> Recording:
    """The recording in a file, read as ``swayid frf FILE`` reads it, format
    from the name and contents: the canonical JSON recording (``.json`` or a
    leading ``{``); CSV with a header row (``time`` in s, optional;
    ``stimulus``; ``response``, or the hip/shoulder marker columns in m with
    ``markers={"hip_height_m": m, "shoulder_height_m": m}``; comma,
    semicolon or tab separated); MATLAB ``.mat`` (v5/v7; ``variable``);
    C3D (``.c3d``; ``platform_markers="A,B"``, ``ap_axis``); NumPy ``.npy``
    ((samples, k) float64 or float32) and raw little-endian float64 rows
    (``.f64``), whose k ``columns`` are named in order (``"stimulus,response"``
    or a list). The keywords replace or supply the file's fields
    (``sample_rate_hz`` in Hz, ``unit`` of the series, ``prts`` preset, …);
    ``options`` takes every other input option of ``swayid frf`` and
    ``POST /v1/recordings`` by the same name. Columns (``*_column``) are
    chosen by name or 1-based position, by default ``time`` (optional),
    ``stimulus``, ``response``, ``hip``, ``shoulder``. Other options:
    ``skip_rows``, ``comment``, ``units_row``, ``time_unit``, ``gaps``,
    ``max_gap_samples``, ``resample_hz`` in Hz, ``align``, ``sway_angle``, …"""
    fields = json.loads(_fields(sample_rate_hz, cycle_samples, skip_cycles, start_sample,
                                stimulus_lag_samples, unit, prts, stimulus_amplitude_pp, markers))
    if columns is not None and not isinstance(columns, str):
        columns = ",".join(str(c) for c in columns)
    extra = json.loads(_json(dict(
        options, columns=columns, variable=variable, time_column=time_column,
        stimulus_column=stimulus_column, response_column=response_column,
        hip_column=hip_column, shoulder_column=shoulder_column)))
    return _swayid.read(os.fspath(path), json.dumps({**fields, **extra}))
