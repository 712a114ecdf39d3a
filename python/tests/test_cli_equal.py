"""The bindings give what the CLI gives for the same inputs: the CLI's JSON
is lossless (shortest round-trip floats), so values compare with ==."""

from __future__ import annotations

import numpy as np

import swayid

from conftest import REPO, SUBJECT


def test_prts_equals_cli(cli):
    expected = cli("prts", "--preset", "prts-80", "--sample-rate", "40", "--amplitude-pp", "2",
                   "--cycles", "2", "--lead-in", "1", "--format", "json")
    signal = swayid.prts("prts-80", sample_rate_hz=40, amplitude_pp=2, cycles=2, lead_in_s=1)
    assert signal.to_dict() == expected
    assert isinstance(signal.position, np.ndarray) and signal.position.dtype == np.float64


def test_prts_by_order_equals_cli(cli):
    expected = cli("prts", "--order", "3", "--state-duration", "0.1", "--sample-rate", "100",
                   "--amplitude-pp", "1", "--unit", "rad", "--invert", "--start-state", "4",
                   "--format", "json")
    signal = swayid.prts(order=3, state_duration_s=0.1, sample_rate_hz=100, amplitude_pp=1,
                         unit="rad", invert=True, start_state=4)
    assert signal.to_dict() == expected


def test_simulate_equals_cli(cli):
    expected = cli("simulate", "--mass", "75", "--height", "1.8", "--cycles", "3",
                   "--noise-torque", "1", "--seed", "3", "--param", "Kp=900",
                   "--format", "json")
    recording = swayid.simulate(SUBJECT, cycles=3, noise_torque_rms_nm=1.0, seed=3,
                                parameters={"Kp": 900})
    assert recording.to_dict() == expected
    assert recording.stimulus.tolist() == expected["stimulus"]
    assert recording.response.tolist() == expected["response"]


def test_frf_of_arrays_equals_cli(cli, trial):
    recording, path = trial
    expected = cli("frf", path, "--format", "json")
    frf = swayid.frf(recording.stimulus, recording.response, recording.sample_rate_hz,
                     cycle_samples=recording.cycle_samples, skip_cycles=1, unit="deg")
    points = expected["frequencies"]
    assert frf.f_hz.tolist() == [p["f_hz"] for p in points]
    assert frf.H.real.tolist() == [p["re"] for p in points]
    assert frf.H.imag.tolist() == [p["im"] for p in points]
    assert frf.gain.tolist() == [p["gain"] for p in points]
    assert frf.phase_deg.tolist() == [p["phase_deg"] for p in points]
    assert frf.coherence.tolist() == [p["coherence"] for p in points]
    assert frf.gain_ci95.tolist() == [p["gain_ci95"] for p in points]
    assert frf.phase_ci95_deg.tolist() == [p["phase_ci95_deg"] for p in points]
    assert frf.harmonics == [p["harmonics"] for p in points]
    assert frf.remnant_power == expected["remnant_power"]
    assert frf.cycles_analysed == expected["cycles_analysed"] == 2
    # The recording as read from the file gives the whole document.
    assert swayid.frf(swayid.read(path)).to_dict() == expected


def test_frf_binning_equals_cli(cli, trial):
    _, path = trial
    expected = cli("frf", path, "--binning", "log", "--points-per-decade", "5", "--f-max", "3",
                   "--format", "json")
    frf = swayid.frf(swayid.read(path), binning="log", points_per_decade=5, f_max_hz=3)
    assert frf.to_dict() == expected


def test_fit_equals_cli(cli, trial):
    recording, path = trial
    expected = cli("fit", path, "--format", "json", "--mass", "75", "--height", "1.8",
                   "--fix", "Kf=0", "--bound", "Kp=300,3000", "--initial", "tau_d=0.12",
                   "--starts", "3", "--band", "0.05,3")
    result = swayid.fit(recording, subject=SUBJECT, fixed={"Kf": 0}, bounds={"Kp": (300, 3000)},
                        initial={"tau_d": 0.12}, starts=3, band_hz=(0.05, 3))
    assert result.to_dict() == expected
    assert result.parameters["Kf"].fixed and result.parameters["Kf"].value == 0
    assert result.vaf_pct == expected["vaf_pct"]
    assert result.warnings == list(expected.get("warnings") or [])
    # Fitting the FRF object (computed once) gives the same report.
    assert swayid.fit(swayid.frf(recording), subject=SUBJECT, fixed={"Kf": 0},
                      bounds={"Kp": [300, 3000]}, initial={"tau_d": 0.12}, starts=3,
                      band_hz=(0.05, 3)).to_dict() == expected


def test_csv_file_equals_cli(cli, tmp_path, swayid_bin):
    import subprocess

    csv = subprocess.run([str(swayid_bin), "simulate", "--mass", "70", "--height", "1.7",
                          "--cycles", "3", "--noise-torque", "0.5", "--format", "csv"],
                         check=True, capture_output=True, text=True).stdout
    path = tmp_path / "trial.csv"
    path.write_text(csv)
    expected = cli("frf", path, "--prts", "prts-80", "--format", "json")
    assert swayid.frf(swayid.read(path, prts="prts-80")).to_dict() == expected


def test_mat_and_c3d_files_equal_cli(cli):
    # The repository's fixture files (written by MATLAB-compatible and C3D
    # tools, see fixtures/), read by both with the same options.
    fixtures = REPO / "fixtures"
    expected = cli("convert", fixtures / "mat" / "matrix.mat", "--stimulus-column", "1",
                   "--response-column", "2", "--sample-rate", "100", "--format", "json")
    read = swayid.read(fixtures / "mat" / "matrix.mat", stimulus_column="1",
                       response_column="2", sample_rate_hz=100.0)
    assert read.to_dict() == expected
    expected = cli("convert", fixtures / "c3d" / "trial.c3d", "--stimulus-column", "platform",
                   "--response-column", "sway", "--cycle-samples", "16", "--skip-cycles", "0",
                   "--format", "json")
    read = swayid.read(fixtures / "c3d" / "trial.c3d", stimulus_column="platform",
                       response_column="sway", cycle_samples=16, skip_cycles=0)
    assert read.to_dict() == expected
    assert (read.sample_rate_hz, len(read)) == (200.0, 32)
