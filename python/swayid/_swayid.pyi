"""Type stubs of the compiled module swayid._swayid (the public API is in
swayid/__init__.py; these are its building blocks)."""

from typing import Any, Sequence

import numpy as np
import numpy.typing as npt

__version__: str

class Recording:
    """One trial: stimulus (SS) and response (BS) in ``unit``, sample rate
    (Hz), cycle definition, subject; the canonical JSON recording."""

    @property
    def sample_rate_hz(self) -> float:
        """Samples per second, in Hz."""
    @property
    def stimulus(self) -> npt.NDArray[np.float64] | None:
        """Support-surface angle per sample, in ``unit``."""
    @property
    def response(self) -> npt.NDArray[np.float64]:
        """Body-sway angle per sample, in ``unit``."""
    @property
    def time_s(self) -> npt.NDArray[np.float64]:
        """Sample times, in s."""
    @property
    def unit(self) -> str:
        """``"deg"`` or ``"rad"``."""
    @property
    def cycle_samples(self) -> int | None:
        """Samples per stimulus cycle."""
    @property
    def skip_cycles(self) -> int:
        """Leading cycles dropped as transient."""
    @property
    def label(self) -> str | None: ...
    @property
    def condition(self) -> str | None: ...
    def to_json(self) -> str:
        """The canonical JSON recording (``swayid simulate --format json``)."""
    def to_dict(self) -> dict[str, Any]:
        """The canonical JSON recording as a dict."""
    def __len__(self) -> int: ...

class Frf:
    """The FRF of one trial (seed paper eqs. 1–2)."""

    @property
    def f_hz(self) -> npt.NDArray[np.float64]:
        """Frequency of each point, in Hz."""
    @property
    def H(self) -> npt.NDArray[np.complex128]:
        """H = BS/SS (complex, unitless)."""
    @property
    def gain(self) -> npt.NDArray[np.float64]:
        """|H| (unitless)."""
    @property
    def phase_deg(self) -> npt.NDArray[np.float64]:
        """arg H in degrees, unwrapped from the lowest frequency."""
    @property
    def coherence(self) -> npt.NDArray[np.float64]:
        """Squared coherence γ², 0 to 1."""
    @property
    def gain_ci95(self) -> npt.NDArray[np.float64]:
        """(n, 2) 95 % band of the gain; NaN where undefined."""
    @property
    def phase_ci95_deg(self) -> npt.NDArray[np.float64]:
        """(n, 2) 95 % band of the phase, in degrees; NaN where undefined."""
    @property
    def stimulus_psd(self) -> npt.NDArray[np.float64]:
        """Φ_SS,SS per point, in power_unit/Hz."""
    @property
    def response_psd(self) -> npt.NDArray[np.float64]:
        """Φ_BS,BS per point, in power_unit/Hz."""
    @property
    def harmonics(self) -> list[list[int]]:
        """Harmonic numbers averaged into each point."""
    @property
    def cycles_analysed(self) -> int: ...
    @property
    def even_harmonic_power_pct(self) -> float:
        """Share of the response power on even harmonics, in %."""
    @property
    def stimulus_even_harmonic_power_pct(self) -> float:
        """Share of the stimulus power on even harmonics, in %."""
    @property
    def periodic_power(self) -> float:
        """Variance of the cycle-averaged response, in power_unit."""
    @property
    def remnant_power(self) -> float:
        """Mean squared deviation of the cycles from their average, in power_unit."""
    @property
    def binning(self) -> str: ...
    @property
    def power_unit(self) -> str:
        """``"deg^2"`` or ``"rad^2"``."""
    @property
    def sample_rate_hz(self) -> float: ...
    @property
    def cycle_samples(self) -> int: ...
    @property
    def fundamental_hz(self) -> float:
        """1 / cycle duration, in Hz."""
    @property
    def f_max_hz(self) -> float:
        """Highest harmonic analysed, in Hz."""
    def to_json(self) -> str:
        """The FRF document (``swayid frf --format json``)."""
    def to_dict(self) -> dict[str, Any]: ...
    def to_pandas(self) -> Any:
        """One row per point as a pandas DataFrame (needs pandas)."""
    def __len__(self) -> int: ...

class FitReport:
    """A fit report held natively (see swayid.FitResult)."""

    def to_json(self) -> str:
        """The report (``swayid fit --format json``)."""
    def summary_json(self) -> str:
        """The report with ``frf_model`` empty."""
    @property
    def f_hz(self) -> npt.NDArray[np.float64]:
        """Frequencies of the model FRF, in Hz."""
    @property
    def H(self) -> npt.NDArray[np.complex128]:
        """The model's H at ``f_hz`` (complex, unitless)."""

def make_recording(stimulus: Any, response: Any, fields_json: str,
                   cycle_starts: Sequence[int] | None) -> Recording: ...
def frf_of_series(stimulus: Any, response: Any, fields_json: str,
                  cycle_starts: Sequence[int] | None, binning: str,
                  points_per_decade: float | None, f_max_hz: float | None) -> Frf: ...
def frf_of_recording(recording: Recording, fields_json: str, binning: str,
                     points_per_decade: float | None, f_max_hz: float | None) -> Frf: ...
def fit_of_frf(frf: Frf, subject_json: str | None, model: str, options_json: str) -> FitReport: ...
def fit_of_frf_points(text: str, subject_json: str | None, model: str,
                      options_json: str) -> FitReport: ...
def fit_of_recording(recording: Recording, fields_json: str, subject_json: str | None,
                     model: str, options_json: str, binning: str,
                     points_per_decade: float | None,
                     f_max_hz: float | None) -> tuple[Frf, FitReport]: ...
def simulate(request_json: str) -> Recording: ...
def read(path: str, fields_json: str) -> Recording: ...
def recording_from_json(text: str) -> Recording: ...
def prts_signal(preset: str | None, order: int | None, state_duration_s: float | None,
                feedback: Sequence[int] | None, seed: Sequence[int] | None, start_state: int,
                invert: bool, sample_rate_hz: float, amplitude_pp: float, unit: str,
                cycles: int, lead_in_s: float, lead_out_s: float) -> dict[str, Any]: ...
def bench_core_frf(recording: Recording, repeats: int) -> list[float]:
    """Seconds per run of the core's FRF alone (benchmark)."""
def bench_core_fit(frf: Frf, subject_json: str, repeats: int) -> list[float]:
    """Seconds per run of the core's ic fit alone (benchmark)."""
