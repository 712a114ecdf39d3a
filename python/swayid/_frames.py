"""pandas views of swayid results (pandas is optional)."""

from __future__ import annotations

from typing import Any


def _pandas() -> Any:
    try:
        import pandas
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError("to_pandas() needs pandas: pip install pandas") from error
    return pandas


def frf_frame(frf: Any) -> Any:
    """One row per FRF point: f_hz (Hz), H (complex), gain, phase_deg (deg),
    coherence, 95 % bands, PSDs (power_unit/Hz), harmonics."""
    pandas = _pandas()
    gain_ci = frf.gain_ci95
    phase_ci = frf.phase_ci95_deg
    return pandas.DataFrame(
        {
            "f_hz": frf.f_hz,
            "H": frf.H,
            "gain": frf.gain,
            "phase_deg": frf.phase_deg,
            "coherence": frf.coherence,
            "gain_ci95_lo": gain_ci[:, 0],
            "gain_ci95_hi": gain_ci[:, 1],
            "phase_ci95_lo_deg": phase_ci[:, 0],
            "phase_ci95_hi_deg": phase_ci[:, 1],
            "stimulus_psd": frf.stimulus_psd,
            "response_psd": frf.response_psd,
            "harmonics": frf.harmonics,
        }
    )


def parameters_frame(result: Any) -> Any:
    """One row per model parameter: value, sem, rel_sem, unit, bounds, flags."""
    pandas = _pandas()
    rows = [dict(p.as_dict(), id=p.id) for p in result.parameters.values()]
    return pandas.DataFrame(rows).set_index("id")
