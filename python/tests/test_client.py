"""swayid.Client against a real `swayid serve` on a free port with a fresh
SQLite database: every resource, and problem+json errors as exceptions."""

from __future__ import annotations

import subprocess

import pytest

import swayid

from conftest import SUBJECT


@pytest.fixture(scope="module")
def client(swayid_bin, tmp_path_factory):
    db = tmp_path_factory.mktemp("service") / "swayid.db"
    process = subprocess.Popen(
        [str(swayid_bin), "serve", "--addr", "127.0.0.1:0", "--db", str(db)],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        line = process.stdout.readline()
        assert line.startswith("listening on "), line
        yield swayid.Client("http://" + line.split()[-1])
    finally:
        process.terminate()
        process.wait(timeout=30)


def test_health_and_prts_equal_local(client):
    assert client.health() is not None
    remote = client.prts("prts-80", sample_rate_hz=40, amplitude_pp=2, cycles=2)
    assert remote == swayid.prts("prts-80", sample_rate_hz=40, amplitude_pp=2, cycles=2).to_dict()
    assert "ic" in str(client.models())


def test_recordings_frf_and_fits(client, trial):
    recording, _ = trial
    summary = client.post_recording(recording)
    rid = summary["id"]
    stored = client.get_recording(rid)
    assert stored["recording"] == recording.to_dict()
    assert client.recording(rid).to_json() == recording.to_json()
    assert rid in [item["id"] for item in client.list_recordings()["items"]]

    local_frf = swayid.frf(recording).to_dict()
    assert client.frf(rid)["frequencies"] == local_frf["frequencies"]

    fit = client.fit(rid, subject=SUBJECT, fixed={"Kf": 0}, bounds={"Kp": (300, 3000)}, starts=2)
    local = swayid.fit(recording, SUBJECT, fixed={"Kf": 0}, bounds={"Kp": (300, 3000)}, starts=2)
    assert fit["parameters"] == local["parameters"]
    assert fit["vaf_pct"] == local.vaf_pct
    assert client.get_fit(fit["id"])["parameters"] == local["parameters"]
    assert fit["id"] in str(client.list_fits(rid))

    client.delete_recording(rid)
    with pytest.raises(swayid.ApiError) as raised:
        client.get_recording(rid)
    assert raised.value.status == 404
    assert not isinstance(raised.value, swayid.InputError)


def test_groups(client):
    ids = [client.post_recording(swayid.simulate(SUBJECT, cycles=3, seed=seed,
                                                 noise_torque_rms_nm=1.0))["id"]
           for seed in (1, 2)]
    group = client.post_group(ids, "pair")
    assert group["id"]
    assert client.get_group(group["id"])["label"] == "pair"
    fit = client.fit_group(group["id"], starts=2)
    assert fit["parameters"]["Kp"]["unit"] == "N·m/rad"
    assert fit["id"] in str(client.list_group_fits(group["id"]))
    with pytest.raises(swayid.ApiError) as raised:
        client.delete_recording(ids[0])
    assert raised.value.status == 409
    client.delete_group(group["id"])
    client.delete_recording(ids[0])


def test_simulations_equal_local(client):
    remote = client.simulate(SUBJECT, cycles=3, seed=5, noise_torque_rms_nm=0.5)
    local = swayid.simulate(SUBJECT, cycles=3, seed=5, noise_torque_rms_nm=0.5).to_dict()
    assert remote["recording"] == local


def test_problem_json_becomes_input_error_with_field(client, trial):
    recording, _ = trial
    rid = client.post_recording(recording)["id"]
    with pytest.raises(swayid.ApiInputError) as raised:
        client.fit(rid, subject={"mass_kg": -1, "height_m": 1.8})
    error = raised.value
    assert (error.status, error.field) == (422, "subject.mass_kg")
    assert isinstance(error, swayid.InputError) and isinstance(error, ValueError)
    assert "mass" in error.detail
    with pytest.raises(swayid.ApiInputError) as raised:
        client.post_recording({"sample_rate_hz": 100, "response": "x"})
    assert raised.value.status == 422 and raised.value.field == "response"
