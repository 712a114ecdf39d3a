"""Result types built on the JSON contracts of swayid-core: the fit report
(parameters with SEM, cost, VAF, warnings) and the PRTS signal document."""

from __future__ import annotations

import functools
import json
from typing import Any, Iterator, Mapping

import numpy as np

from ._swayid import FitReport, Frf


class Parameter:
    """One model parameter of a fit: ``value`` and its standard errors in
    ``unit`` (N·m/rad for Kp, N·m·s/rad for Kd, s for tau_d, …), bounds and
    flags. Every member of the report's parameter entry is an attribute."""

    value: float
    sem: float | None
    rel_sem: float | None
    sem_residual: float | None
    rel_sem_residual: float | None
    unit: str
    at_bound: bool
    fixed: bool
    lower: float
    upper: float

    def __init__(self, id: str, entry: Mapping[str, Any]) -> None:
        self.id = id
        self._entry = dict(entry)
        for key, value in entry.items():
            setattr(self, key, value)

    def as_dict(self) -> dict[str, Any]:
        """The report's entry for this parameter."""
        return dict(self._entry)

    def __repr__(self) -> str:
        sem = self._entry.get("sem")
        unit = self._entry.get("unit") or "1"
        sem_text = "—" if sem is None else f"{sem:.6g}"
        return f"Parameter({self.id} = {self._entry.get('value'):.6g} ± {sem_text} {unit})"


class FitResult(Mapping[str, Any]):
    """A model fitted to an FRF (seed paper eqs. 4–7): parameters with SEM
    (eq. 7), correlation, cost E (eq. 5), VAF in % (eq. 6), warnings, and the
    model FRF at the measured frequencies. Indexing (``result["cost"]``)
    reads the report exactly as ``swayid fit --format json`` writes it."""

    def __init__(self, native: FitReport, frf: Frf | None = None) -> None:
        # The report stays native until it is read: a pipeline that fits
        # many trials pays for Python objects only for what it looks at.
        self._native = native
        self._report: dict[str, Any] | None = None
        #: The FRF that was fitted.
        self.frf = frf

    @functools.cached_property
    def _summary(self) -> dict[str, Any]:
        """Everything but the model FRF, which can hold thousands of points
        (it is read as arrays, or with the whole report on demand)."""
        summary: dict[str, Any] = json.loads(self._native.summary_json())
        return summary

    @functools.cached_property
    def parameters(self) -> dict[str, Parameter]:
        """The parameters by id (value, sem, unit, …)."""
        return {id: Parameter(id, entry) for id, entry in self._summary["parameters"].items()}

    @property
    def report(self) -> dict[str, Any]:
        """The whole report as a dict (parsed once, on first use)."""
        if self._report is None:
            self._report = json.loads(self._native.to_json())
        return self._report

    # Mapping over the report's members.
    def __getitem__(self, key: str) -> Any:
        return self.report[key] if key == "frf_model" else self._summary[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._summary)

    def __len__(self) -> int:
        return len(self._summary)

    @property
    def model(self) -> str:
        """Model family (``ic``, ``ic-passive``, ``ic-pid``, ``ic-activation``, ``impedance``)."""
        return self._summary["model"]

    @property
    def subject(self) -> dict[str, float]:
        """The pendulum fitted: m_kg (kg), h_m (m), J_kgm2 (kg·m²)."""
        return self._summary["subject"]

    @property
    def parameter_values(self) -> dict[str, float]:
        """Parameter values by id, in their units."""
        return {id: p.value for id, p in self.parameters.items()}

    @property
    def sems(self) -> dict[str, float | None]:
        """Standard errors (eq. 7) by id, in the parameters' units."""
        return {id: p.sem for id, p in self.parameters.items()}

    @property
    def vaf_pct(self) -> float | None:
        """Variance accounted for (eq. 6), in %."""
        return self._summary.get("vaf_pct")

    @property
    def cost(self) -> float:
        """E of eq. 5 at the optimum (unitless)."""
        return self._summary["cost"]

    @property
    def warnings(self) -> list[Any]:
        """Quality warnings of the report (empty when it has none)."""
        return list(self._summary.get("warnings") or [])

    @property
    def correlation(self) -> np.ndarray | None:
        """Correlation matrix of the estimated parameters (order:
        ``correlation_parameters``), or None."""
        c = self._summary.get("correlation")
        return None if c is None else np.asarray(c["matrix"], dtype=float)

    @property
    def correlation_parameters(self) -> list[str]:
        c = self._summary.get("correlation")
        return [] if c is None else list(c["parameters"])

    @property
    def f_hz(self) -> np.ndarray:
        """Frequencies of the model FRF, in Hz."""
        return self._native.f_hz

    @property
    def H_model(self) -> np.ndarray:
        """The fitted model's H at ``f_hz`` (complex, unitless)."""
        return self._native.H

    def to_dict(self) -> dict[str, Any]:
        """The report as a dict (a fresh copy)."""
        return json.loads(self._native.to_json())

    def to_json(self) -> str:
        """The report as JSON text, as ``swayid fit --format json`` writes it."""
        return self._native.to_json()

    def to_pandas(self) -> Any:
        """One row per parameter as a pandas DataFrame (needs pandas)."""
        from ._frames import parameters_frame

        return parameters_frame(self)

    def __repr__(self) -> str:
        vaf = self.vaf_pct
        vaf_text = "—" if vaf is None else f"{vaf:.2f} %"
        params = ", ".join(repr(p) for p in self.parameters.values())
        return f"FitResult({self.model}: {params}; VAF {vaf_text}; cost {self.cost:.4g})"


class Signal:
    """A PRTS perturbation signal (``swayid prts --format json``): the spec,
    timing, excited frequencies (Hz) and the series: ``time_s`` (s),
    ``velocity`` (unit/s) and ``position`` (unit)."""

    def __init__(self, document: dict[str, Any]) -> None:
        document = dict(document)
        document["spec"] = json.loads(document["spec"])
        self._document = document
        self.spec: dict[str, Any] = document["spec"]
        self.unit: str = document["unit"]
        self.sample_rate_hz: float = document["sample_rate_hz"]
        self.samples: int = document["samples"]
        self.states_in_period: int = document["states_in_period"]
        self.samples_per_state: int = document["samples_per_state"]
        self.cycle_samples: int = document["cycle_samples"]
        self.cycles: int = document["cycles"]
        self.lead_in_samples: int = document["lead_in_samples"]
        self.lead_out_samples: int = document["lead_out_samples"]
        self.period_s: float = document["period_s"]
        self.fundamental_hz: float = document["fundamental_hz"]
        self.excited_frequencies_hz: np.ndarray = document["excited_frequencies_hz"]
        self.time_s: np.ndarray = document["time_s"]
        self.velocity: np.ndarray = document["velocity"]
        self.position: np.ndarray = document["position"]

    def to_dict(self) -> dict[str, Any]:
        """The signal document with lists for the arrays (the CLI's JSON)."""
        return {
            key: value.tolist() if isinstance(value, np.ndarray) else value
            for key, value in self._document.items()
        }

    def __len__(self) -> int:
        return self.samples

    def __repr__(self) -> str:
        return (
            f"Signal({self.samples} samples at {self.sample_rate_hz} Hz, period "
            f"{self.period_s} s, {self.cycles} cycles, unit {self.unit})"
        )
