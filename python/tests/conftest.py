"""Shared fixtures: the real ``swayid`` binary built by cargo (tests compare
against its JSON and run its HTTP service), a simulated trial on disk."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess

import pytest

import swayid

REPO = pathlib.Path(__file__).resolve().parents[2]
SUBJECT = {"mass_kg": 75.0, "height_m": 1.8}


def _missing(what: str) -> None:
    """Skip outside CI; in CI a missing prerequisite is a failure."""
    if os.environ.get("CI") == "true":
        pytest.fail(f"{what} (CI=true: required)")
    pytest.skip(what)


@pytest.fixture(scope="session")
def swayid_bin() -> pathlib.Path:
    path = pathlib.Path(os.environ.get("SWAYID_BIN", REPO / "target" / "debug" / "swayid"))
    if not path.is_file():
        _missing(f"no swayid binary at {path}: run `cargo build -p swayid` or set SWAYID_BIN")
    return path


@pytest.fixture(scope="session")
def cli(swayid_bin):
    """Runs the CLI with these arguments; returns its stdout parsed as JSON."""

    def run(*args: str) -> object:
        out = subprocess.run([str(swayid_bin), *map(str, args)], capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        return json.loads(out.stdout)

    return run


@pytest.fixture(scope="session")
def trial(tmp_path_factory) -> tuple[swayid.Recording, pathlib.Path]:
    """A noisy simulated 3-cycle trial at 100 Hz and its JSON file."""
    recording = swayid.simulate(SUBJECT, cycles=3, noise_torque_rms_nm=1.0, seed=3)
    path = tmp_path_factory.mktemp("trial") / "trial.json"
    path.write_text(recording.to_json())
    return recording, path
