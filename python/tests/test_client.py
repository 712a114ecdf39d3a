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


class _Recorded(swayid.Client):
    """The client with the content type of each request it sends noted (the
    transport itself is the client's own, to the real server)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.sent: list[str | None] = []

    def _request(self, method, path, *, content_type=None, **kwargs):
        self.sent.append(content_type)
        return super()._request(method, path, content_type=content_type, **kwargs)


def test_recordings_go_up_as_npy_and_store_the_same_values(client, trial):
    simulated, _ = trial
    recorded = _Recorded(client.base_url, token="t0ken")
    # Members the query carries (rate, cycle length, unit): sent as .npy.
    plain = swayid.recording(simulated.stimulus, simulated.response, 100.0,
                             cycle_samples=2000, unit="deg")
    rid = recorded.post_recording(plain)["id"]
    assert recorded.sent == ["application/x-npy"]
    stored = recorded.get_recording(rid)["recording"]
    # Every sample back bit for bit (float64 .npy is lossless), the fields as set.
    assert stored["stimulus"] == simulated.stimulus.tolist()
    assert stored["response"] == simulated.response.tolist()
    assert (stored["sample_rate_hz"], stored["cycle_samples"], stored["unit"]) == (100.0, 2000,
                                                                                   "deg")
    assert recorded.frf(rid)["frequencies"] == swayid.frf(plain).to_dict()["frequencies"]

    # A preset PRTS, a subject and labels are query parameters too; the
    # stored document equals the JSON upload's.
    document = plain.to_dict()
    document.update(prts=swayid.prts("prts-80", sample_rate_hz=4, amplitude_pp=1).spec,
                    subject=SUBJECT, label="s01", condition="eyes closed")
    json_id = client.post_recording(document)["id"]
    as_json = client.get_recording(json_id)["recording"]
    full = client.recording(json_id)
    recorded.sent.clear()
    npy_id = recorded.post_recording(full)["id"]
    assert recorded.sent == ["application/x-npy"]
    assert recorded.get_recording(npy_id)["recording"] == as_json

    # What no query parameter carries (the simulation's truth) goes as JSON.
    recorded.sent.clear()
    recorded.post_recording(simulated)
    assert recorded.sent == ["application/json"]


def test_post_arrays_without_a_stimulus_uses_the_preset(client, trial):
    simulated, _ = trial
    summary = client.post_arrays(None, simulated.response, sample_rate_hz=100.0,
                                 time_s=simulated.time_s, preset="prts-80",
                                 stimulus_amplitude_pp=1.0)
    stored = client.get_recording(summary["id"])["recording"]
    assert "stimulus" not in stored
    assert stored["response"] == simulated.response.tolist()
    assert stored["stimulus_amplitude_pp"] == 1.0
