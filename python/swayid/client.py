"""An HTTP client for a running ``swayid serve``: recordings, FRFs, fits,
groups, simulations and PRTS signals, with the service's problem+json errors
raised as :class:`swayid.ApiError` (400/422 as :class:`swayid.ApiInputError`,
which is also a :class:`swayid.InputError`).

Standard library only (``urllib``) and NumPy (already the package's): the
API is JSON over HTTP/1.1 with a bearer token at most, which needs nothing
more, and a pipeline installing swayid gets no extra dependency. Recordings
go up as NumPy ``.npy`` (``application/x-npy``): the float64 samples as they
are in memory, 8 bytes each, instead of their decimal text (about 20), and
nothing to format or parse.
"""

from __future__ import annotations

import io
import json
import urllib.error
import urllib.parse
import urllib.request
from typing import Any, Mapping, Sequence

import numpy as np

from ._errors import ApiError, ApiInputError

# Members of a recording the binary upload carries as query parameters
# (the same names); anything else (`truth`, `metadata`, a PRTS that is not
# a preset, …) goes up as the JSON document instead.
_QUERY_MEMBERS = {"sample_rate_hz", "unit", "cycle_samples", "skip_cycles", "start_sample",
                  "stimulus_lag_samples", "cycle_starts", "stimulus_amplitude_pp", "label",
                  "condition"}
_SUBJECT_FORMS = ({"mass_kg", "height_m"}, {"m_kg", "h_m", "J_kgm2"})
_PRESETS = ("prts-80", "prts-242")


def _query(params: Mapping[str, Any]) -> str:
    pairs = []
    for key, value in params.items():
        if value is None:
            continue
        if isinstance(value, bool):
            value = "true" if value else "false"
        elif isinstance(value, (list, tuple)):
            value = ",".join(str(v) for v in value)
        pairs.append((key, str(value)))
    return urllib.parse.urlencode(pairs)


def _drop_none(members: Mapping[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in members.items() if v is not None}


class Client:
    """A client of the swayid HTTP API at ``base_url`` (e.g.
    ``"http://127.0.0.1:8080"``); ``token`` is sent as ``Authorization:
    Bearer``. ``timeout`` in s per request. Methods return the service's
    JSON documents as dicts (units as the API documents them)."""

    def __init__(self, base_url: str, token: str | None = None, timeout: float = 300.0) -> None:
        self.base_url = base_url.rstrip("/")
        self.token = token
        self.timeout = timeout

    # -- transport -----------------------------------------------------
    def _request(
        self,
        method: str,
        path: str,
        *,
        query: Mapping[str, Any] | None = None,
        body: bytes | None = None,
        content_type: str | None = None,
        accept: str = "application/json",
    ) -> tuple[int, bytes, str]:
        url = self.base_url + path
        if query:
            text = _query(query)
            if text:
                url += "?" + text
        request = urllib.request.Request(url, data=body, method=method)
        request.add_header("Accept", accept)
        if content_type is not None:
            request.add_header("Content-Type", content_type)
        if self.token is not None:
            request.add_header("Authorization", f"Bearer {self.token}")
        try:
            with urllib.request.urlopen(request, timeout=self.timeout) as response:
                return response.status, response.read(), response.headers.get("Content-Type", "")
        except urllib.error.HTTPError as error:
            raise self._problem(error.code, error.read(), error.headers.get("Content-Type", ""))

    @staticmethod
    def _problem(status: int, body: bytes, content_type: str) -> ApiError:
        """The problem+json body of an error response as an exception."""
        document: Any = None
        detail = body.decode("utf-8", "replace")
        field = type_uri = title = None
        if "json" in content_type:
            try:
                document = json.loads(body)
            except ValueError:
                document = None
        if isinstance(document, dict):
            detail = str(document.get("detail", detail))
            field = document.get("field")
            type_uri = document.get("type")
            title = document.get("title")
        error_class = ApiInputError if status in (400, 422) else ApiError
        return error_class(status, detail, field, type=type_uri, title=title, body=document)

    def _json(self, method: str, path: str, *, query: Mapping[str, Any] | None = None,
              document: Any = None) -> Any:
        body = None if document is None else json.dumps(document).encode()
        _, data, _ = self._request(method, path, query=query, body=body,
                                   content_type=None if body is None else "application/json")
        return json.loads(data) if data else None

    # -- service -------------------------------------------------------
    def health(self) -> Any:
        """``GET /healthz``."""
        return self._json("GET", "/healthz")

    def models(self) -> Any:
        """``GET /v1/models``: the model families with parameters, units, bounds."""
        return self._json("GET", "/v1/models")

    def prts(self, preset: str | None = None, *, sample_rate_hz: float, amplitude_pp: float,
             **query: Any) -> Any:
        """``GET /v1/prts``: the signal document (same keywords as :func:`swayid.prts`)."""
        return self._json("GET", "/v1/prts", query=dict(
            query, preset=preset, sample_rate_hz=sample_rate_hz, amplitude_pp=amplitude_pp))

    # -- recordings ----------------------------------------------------
    def post_recording(self, recording: Any) -> Any:
        """``POST /v1/recordings`` with a :class:`swayid.Recording`, a dict in
        the canonical recording shape, or its JSON text; returns the summary
        (``id``, samples, cycles, …). A :class:`swayid.Recording` whose other
        members all have a query parameter (rate, unit, cycles, a PRTS
        preset, subject, label, condition) is sent as ``.npy``
        (:meth:`post_arrays`); the stored recording is the same either way."""
        if hasattr(recording, "to_dict") and hasattr(recording, "response"):
            query = _binary_query(recording.to_dict())
            if query is not None:
                return self.post_arrays(recording.stimulus, recording.response, **query)
        if hasattr(recording, "to_json"):
            body = recording.to_json().encode()
        elif isinstance(recording, (str, bytes)):
            body = recording.encode() if isinstance(recording, str) else recording
        else:
            body = json.dumps(recording).encode()
        _, data, _ = self._request("POST", "/v1/recordings", body=body,
                                   content_type="application/json")
        return json.loads(data)

    def post_arrays(self, stimulus: Any, response: Any, *, sample_rate_hz: float,
                    time_s: Any = None, **query: Any) -> Any:
        """``POST /v1/recordings`` with the series as one NumPy ``.npy``
        (float64 columns ``time``, ``stimulus``, ``response``;
        ``application/x-npy``): ``stimulus`` (may be None with ``preset``
        and ``stimulus_amplitude_pp``) and ``response`` in ``unit``,
        ``time_s`` in s (optional), ``sample_rate_hz`` in Hz; the
        recording's other fields as query parameters (``cycle_samples``,
        ``unit``, ``preset``, ``mass_kg``, ``height_m``, ``label``, …).
        Returns the summary."""
        names, columns = [], []
        for name, series in (("time", time_s), ("stimulus", stimulus), ("response", response)):
            if series is not None:
                names.append(name)
                columns.append(np.asarray(series, dtype=np.float64))
        buffer = io.BytesIO()
        np.save(buffer, np.column_stack(columns), allow_pickle=False)
        query = dict(query, sample_rate_hz=sample_rate_hz, columns=names)
        _, data, _ = self._request("POST", "/v1/recordings", query=query,
                                   body=buffer.getvalue(), content_type="application/x-npy")
        return json.loads(data)

    def post_recording_csv(self, csv_text: str | bytes, **query: Any) -> Any:
        """``POST /v1/recordings`` with a CSV table; the recording's fields as
        query parameters (``sample_rate_hz`` Hz, ``cycle_samples``, ``unit``,
        ``preset``, ``mass_kg``, ``height_m``, ``label``, …)."""
        body = csv_text.encode() if isinstance(csv_text, str) else csv_text
        _, data, _ = self._request("POST", "/v1/recordings", query=query, body=body,
                                   content_type="text/csv")
        return json.loads(data)

    def get_recording(self, recording_id: str) -> Any:
        """``GET /v1/recordings/{id}``: the stored recording document."""
        return self._json("GET", f"/v1/recordings/{_segment(recording_id)}")

    def recording(self, recording_id: str) -> Any:
        """The stored recording as a :class:`swayid.Recording`, for local
        analysis (every number reads back to the bits that were posted)."""
        from ._swayid import recording_from_json

        document = self.get_recording(recording_id)["recording"]
        return recording_from_json(json.dumps(document))

    def list_recordings(self, *, label: str | None = None, condition: str | None = None,
                        limit: int | None = None, offset: int | None = None) -> Any:
        """``GET /v1/recordings``: a page of summaries, newest first."""
        return self._json("GET", "/v1/recordings", query=dict(
            label=label, condition=condition, limit=limit, offset=offset))

    def delete_recording(self, recording_id: str) -> None:
        """``DELETE /v1/recordings/{id}`` (refused with 409 while a group uses it)."""
        self._request("DELETE", f"/v1/recordings/{_segment(recording_id)}")

    def frf(self, recording_id: str, *, binning: str | None = None,
            points_per_decade: float | None = None, f_max_hz: float | None = None) -> Any:
        """``GET /v1/recordings/{id}/frf``: the FRF document."""
        return self._json("GET", f"/v1/recordings/{_segment(recording_id)}/frf", query=dict(
            binning=binning, points_per_decade=points_per_decade, f_max_hz=f_max_hz))

    # -- fits ----------------------------------------------------------
    def fit(self, recording_id: str, *, subject: Mapping[str, float] | None = None,
            model: str | None = None, **options: Any) -> Any:
        """``POST /v1/recordings/{id}/fits``: fit and store; returns the fit
        (report with ``id``). Options as :func:`swayid.fit`: ``fixed``,
        ``bounds``, ``initial``, ``starts``, ``band_hz``, ``max_iterations``,
        ``binning``, ``points_per_decade``, ``f_max_hz``."""
        return self._json("POST", f"/v1/recordings/{_segment(recording_id)}/fits",
                          document=_fit_request(subject, model, options))

    def list_fits(self, recording_id: str, **query: Any) -> Any:
        """``GET /v1/recordings/{id}/fits``."""
        return self._json("GET", f"/v1/recordings/{_segment(recording_id)}/fits", query=query)

    def get_fit(self, fit_id: str) -> Any:
        """``GET /v1/fits/{id}``."""
        return self._json("GET", f"/v1/fits/{_segment(fit_id)}")

    # -- groups --------------------------------------------------------
    def post_group(self, recording_ids: Sequence[str], label: str, *, binning: str | None = None,
                   points_per_decade: float | None = None, f_max_hz: float | None = None) -> Any:
        """``POST /v1/groups``: define a group; returns it with its averaged FRF."""
        return self._json("POST", "/v1/groups", document=_drop_none(dict(
            recording_ids=list(recording_ids), label=label, binning=binning,
            points_per_decade=points_per_decade, f_max_hz=f_max_hz)))

    def get_group(self, group_id: str) -> Any:
        """``GET /v1/groups/{id}``."""
        return self._json("GET", f"/v1/groups/{_segment(group_id)}")

    def delete_group(self, group_id: str) -> None:
        """``DELETE /v1/groups/{id}``."""
        self._request("DELETE", f"/v1/groups/{_segment(group_id)}")

    def fit_group(self, group_id: str, *, subject: Mapping[str, float] | None = None,
                  model: str | None = None, **options: Any) -> Any:
        """``POST /v1/groups/{id}/fits``: the fit of the group's averaged FRF."""
        return self._json("POST", f"/v1/groups/{_segment(group_id)}/fits",
                          document=_fit_request(subject, model, options))

    def list_group_fits(self, group_id: str, **query: Any) -> Any:
        """``GET /v1/groups/{id}/fits``."""
        return self._json("GET", f"/v1/groups/{_segment(group_id)}/fits", query=query)

    # -- simulations ---------------------------------------------------
    def simulate(self, subject: Mapping[str, float], *, store: bool = False,
                 **request: Any) -> Any:
        """``POST /v1/simulations?include=recording``: a simulated recording
        with its summary (keywords as :func:`swayid.simulate`); with
        ``store=True`` it is stored too."""
        document = _drop_none(dict(request, subject=dict(subject)))
        if store:
            document["store"] = True
        return self._json("POST", "/v1/simulations", document=document,
                          query={"include": "recording"})


def _binary_query(document: Mapping[str, Any]) -> dict[str, Any] | None:
    """The query parameters that carry a recording's members other than its
    series, or None when one of them has none."""
    query: dict[str, Any] = {}
    for key, value in document.items():
        if key in ("stimulus", "response"):
            continue
        if key in _QUERY_MEMBERS:
            query[key] = value
        elif key == "subject" and isinstance(value, dict) and set(value) in _SUBJECT_FORMS:
            query.update(value)
        elif key == "prts":
            preset = _preset_of(value)
            if preset is None:
                return None
            query["preset"] = preset
        else:
            return None
    return query


def _preset_of(spec: Any) -> str | None:
    """The preset name whose PRTS spec is ``spec``, if any."""
    from . import prts

    for name in _PRESETS:
        # The shortest signal of the preset: one sample per 0.25 s state.
        preset = prts(name, sample_rate_hz=4.0, amplitude_pp=1.0)
        if preset.spec == spec:
            return name
    return None


def _segment(value: str) -> str:
    return urllib.parse.quote(str(value), safe="")


def _fit_request(subject: Mapping[str, float] | None, model: str | None,
                 options: Mapping[str, Any]) -> dict[str, Any]:
    document = _drop_none(dict(options, subject=None if subject is None else dict(subject),
                               model=model))
    if "bounds" in document:
        document["bounds"] = {k: list(v) for k, v in document["bounds"].items()}
    if "band_hz" in document:
        document["band_hz"] = list(document["band_hz"])
    return document
