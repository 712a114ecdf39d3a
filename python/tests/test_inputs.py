"""Inputs the bindings accept (NumPy float64/float32, lists, strided
arrays), results checked by hand, and bad input raising with the field."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

import swayid

from conftest import SUBJECT


@pytest.fixture(scope="module")
def signal():
    return swayid.prts("prts-80", sample_rate_hz=100, amplitude_pp=1, cycles=3)


def test_response_twice_the_stimulus_has_gain_two_and_full_coherence(signal):
    # BS = 2·SS exactly: H = Φ_SB/Φ_SS = 2 + 0j, γ² = 1 at every excited harmonic.
    frf = swayid.frf(signal.position, 2.0 * signal.position, 100.0, cycle_samples=2000)
    assert len(frf) == 500
    np.testing.assert_allclose(frf.H, 2.0, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(frf.coherence, 1.0, rtol=1e-12)
    np.testing.assert_allclose(frf.f_hz, 0.05 + 0.1 * np.arange(500), rtol=1e-12)
    assert frf.cycles_analysed == 2


def test_delayed_response_has_linear_phase(signal):
    # BS(t) = SS(t − d), a circular shift of d = 5 samples (0.05 s) per cycle:
    # H(f) = exp(−2πi f d), gain 1, phase −360° f d.
    d = 5
    stimulus = signal.position
    response = np.roll(stimulus, d)
    frf = swayid.frf(stimulus, response, 100.0, cycle_samples=2000)
    low = frf.f_hz < 5
    np.testing.assert_allclose(frf.gain[low], 1.0, rtol=1e-9)
    np.testing.assert_allclose(frf.phase_deg[low], -360.0 * frf.f_hz[low] * d / 100.0, atol=1e-7)


def test_float32_float64_lists_and_strided_arrays_agree(signal):
    stim32 = signal.position.astype(np.float32)
    resp32 = (0.5 * signal.position + 0.01 * np.sin(np.arange(6000))).astype(np.float32)
    stim64, resp64 = stim32.astype(np.float64), resp32.astype(np.float64)
    reference = swayid.frf(stim64, resp64, 100.0, cycle_samples=2000).to_dict()
    assert swayid.frf(stim32, resp32, 100.0, cycle_samples=2000).to_dict() == reference
    assert swayid.frf(stim64.tolist(), resp64.tolist(), 100, cycle_samples=2000).to_dict() == reference
    strided = np.empty((6000, 2))
    strided[:, 0], strided[:, 1] = stim64, resp64
    assert swayid.frf(strided[:, 0], strided[:, 1], 100.0,
                      cycle_samples=2000).to_dict() == reference


def test_float64_input_is_not_copied_on_the_python_side():
    # 120 000 samples (2 min at 1 kHz): the FRF reads the arrays where they
    # are (Rust lends them to the core; `Samples`' own test checks that a
    # shared buffer is read in place); NumPy allocates nothing of that size
    # either (tracemalloc sees NumPy's allocations, not Rust's).
    stimulus = swayid.prts("prts-80", sample_rate_hz=1000, amplitude_pp=1, cycles=6).position
    response = 0.5 * stimulus
    tracemalloc.start()
    try:
        swayid.frf(stimulus, response, 1000.0, cycle_samples=20000)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert len(stimulus) == 120_000
    assert peak < stimulus.nbytes / 4, peak


def field_of(call, *args, **kwargs):
    with pytest.raises(swayid.InputError) as raised:
        call(*args, **kwargs)
    assert isinstance(raised.value, ValueError)
    assert str(raised.value).startswith(raised.value.field.split(".")[0])
    return raised.value.field


def test_bad_input_names_the_field(signal):
    s = signal.position
    assert field_of(swayid.frf, s, s, -1.0, cycle_samples=2000) == "sample_rate_hz"
    assert field_of(swayid.frf, s, s, float("nan"), cycle_samples=2000) == "sample_rate_hz"
    assert field_of(swayid.frf, s, s, 100.0, cycle_samples=2) == "cycle_samples"
    assert field_of(swayid.frf, s, s, 100.0, cycle_samples=7000) == "response"
    assert field_of(swayid.frf, s, ["a", "b"], 100.0, cycle_samples=2000) == "response"
    assert field_of(swayid.frf, s, s, 100.0, cycle_samples=2000, binning="octave") == "binning"
    assert field_of(swayid.frf, s, s, 100.0, cycle_samples=2000, unit="grad") == "unit"
    frf = swayid.frf(s, 0.5 * s, 100.0, cycle_samples=2000)
    assert field_of(swayid.fit, frf) == "subject"
    assert field_of(swayid.fit, frf, {"mass_kg": -75, "height_m": 1.8}) == "subject.mass_kg"
    assert field_of(swayid.fit, frf, SUBJECT, model="pid") == "model"
    assert field_of(swayid.fit, frf, SUBJECT, fixed={"Kx": 1}) == "fixed.Kx"
    assert field_of(swayid.fit, frf, SUBJECT, starts=0) == "starts"
    assert field_of(swayid.fit, frf, SUBJECT, band_hz=(2, 1)) == "band_hz"
    assert field_of(swayid.prts, order=9, state_duration_s=0.1, sample_rate_hz=100,
                    amplitude_pp=1) == "order"
    assert field_of(swayid.prts, "prts-81", sample_rate_hz=100, amplitude_pp=1) == "preset"
    assert field_of(swayid.prts, "prts-80", sample_rate_hz=3, amplitude_pp=1) == "state_duration_s"
    assert field_of(swayid.simulate, SUBJECT, parameters={"Kx": 1}) == "parameters.Kx"
    assert field_of(swayid.simulate, {"mass_kg": 75}) == "subject"


def test_malformed_and_invalid_map_to_400_and_422(signal):
    s = signal.position
    with pytest.raises(swayid.InputError) as raised:
        swayid.frf(s, ["x"], 100.0, cycle_samples=2000)
    assert (raised.value.kind, raised.value.status) == ("malformed", 400)
    with pytest.raises(swayid.InputError) as raised:
        swayid.frf(s, s, -5.0, cycle_samples=2000)
    assert (raised.value.kind, raised.value.status) == ("invalid", 422)


def test_missing_file_raises_os_error(tmp_path):
    with pytest.raises(FileNotFoundError):
        swayid.read(tmp_path / "missing.csv")


def test_fit_recovers_the_simulated_parameters():
    # Noise-free simulation with known parameters: the fit returns them, up
    # to the time discretisation of the simulated loop (RK4 at 100 Hz).
    truth = {"Kp": 1100.0, "Kd": 320.0, "tau_d": 0.14}
    recording = swayid.simulate(SUBJECT, cycles=3, parameters=truth)
    result = swayid.fit(recording, starts=2)
    for id, value in truth.items():
        assert result.parameters[id].value == pytest.approx(value, rel=1e-3)
    assert result.vaf_pct == pytest.approx(100.0, abs=0.01)
    assert result.parameters["Kp"].unit == "N·m/rad"


def test_to_pandas_has_one_row_per_point(signal):
    pandas = pytest.importorskip("pandas")
    frf = swayid.frf(signal.position, 2 * signal.position, 100.0, cycle_samples=2000)
    frame = frf.to_pandas()
    assert isinstance(frame, pandas.DataFrame) and len(frame) == 500
    assert frame["gain"].iloc[0] == pytest.approx(2.0, rel=1e-12)


def test_fit_result_to_pandas_has_one_row_per_parameter(signal):
    pytest.importorskip("pandas")
    recording = swayid.simulate(SUBJECT, cycles=3)
    frame = swayid.fit(recording, starts=1).to_pandas()
    assert list(frame.index) == ["Wp", "Kp", "Kd", "tau_d", "tau_f", "Kf"]
    assert frame.loc["Kp", "unit"] == "N·m/rad"


def test_missing_stimulus_is_the_ideal_prts(signal):
    # No stimulus series: the recording's PRTS (1° peak to peak) stands in,
    # so a response of twice that signal has H = 2.
    frf = swayid.frf(None, 2.0 * signal.position, 100.0, prts="prts-80",
                     stimulus_amplitude_pp=1.0)
    np.testing.assert_allclose(frf.H, 2.0, rtol=1e-12, atol=1e-12)


def test_npy_and_raw_f64_files_equal_the_cli(cli, trial, tmp_path):
    # The same series written by NumPy as .npy (float64, and float32 in
    # Fortran order) and as raw little-endian float64 rows: read() gives
    # what `swayid frf FILE --columns …` gives.
    recording, _ = trial
    # (No time column: float32 time stamps would not give 100 Hz exactly.)
    table = np.column_stack([recording.stimulus, recording.response])
    cases = [
        ("trial.npy", lambda p: np.save(p, table)),
        ("trial32.npy", lambda p: np.save(p, np.asfortranarray(table.astype(np.float32)))),
        ("trial.f64", lambda p: table.astype("<f8").tofile(p)),
    ]
    for name, write in cases:
        path = tmp_path / name
        write(path)
        expected = cli("frf", path, "--columns", "stimulus,response", "--sample-rate", "100",
                       "--prts", "prts-80", "--format", "json")
        read = swayid.read(path, columns=["stimulus", "response"], sample_rate_hz=100.0,
                           prts="prts-80")
        assert swayid.frf(read).to_dict() == expected, name
        if name != "trial32.npy":
            assert read.response.tolist() == recording.response.tolist()
    with pytest.raises(swayid.InputError) as raised:
        swayid.read(tmp_path / "trial.npy", columns="stimulus", sample_rate_hz=100.0,
                    prts="prts-80")
    assert raised.value.field == "columns"
