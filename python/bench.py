"""Python call overhead of swayid.frf and swayid.fit on a 2-minute 1 kHz
trial (120 000 samples; prts-80, six 20 s cycles), against the time the Rust
core alone takes for the same work (timed inside the extension).

Build the package in release mode first (``pip install ./python`` or
``maturin develop --release``), then ``python python/bench.py``. Prints the
minimum and median of interleaved runs; the numbers go into BENCHMARKS.md by hand.
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import sys
import time

# Import the installed package, not the source tree next to this script
# (where `maturin develop` leaves a debug build).
sys.path = [p for p in sys.path if os.path.abspath(p or ".") != os.path.dirname(os.path.abspath(__file__))]

import swayid  # noqa: E402
from swayid import _swayid  # noqa: E402

SUBJECT = {"mass_kg": 75.0, "height_m": 1.8}


def seconds(call) -> float:
    start = time.perf_counter()
    call()
    return time.perf_counter() - start


def interleaved(python_call, rust_call, repeats: int) -> tuple[list[float], list[float]]:
    """Alternates the Python call and the Rust-only run, so that both see the
    same load on a shared machine; returns the times of each."""
    python_s, rust_s = [], []
    for _ in range(repeats):
        python_s.append(seconds(python_call))
        rust_s.extend(rust_call())
    return python_s, rust_s


def report(name: str, python_s: list[float], rust_s: list[float]) -> None:
    for label, pick in (("min", min), ("median", statistics.median)):
        p, r = pick(python_s), pick(rust_s)
        print(f"{name:4} {label:6} python {p * 1e3:9.3f} ms  rust {r * 1e3:9.3f} ms  "
              f"overhead {(p - r) * 1e6:8.1f} µs = {100 * (p - r) / r:6.2f} %")


def main() -> None:
    trial = swayid.simulate(SUBJECT, cycles=6, sample_rate_hz=1000.0, noise_torque_rms_nm=1.0)
    stimulus, response = trial.stimulus, trial.response
    assert len(response) == 120_000
    print(f"swayid from {swayid.__file__}")
    print(f"machine: {platform.machine()}, {os.cpu_count()} cpus, load average {os.getloadavg()}")

    repeats = 400
    # The core timed on a recording of the same fields as the Python call
    # builds (no PRTS: the simulated trial's would add the ideal-harmonics
    # check to the core's work only).
    same = swayid.recording(stimulus, response, 1000.0, cycle_samples=20_000)
    python_frf, rust_frf = interleaved(
        lambda: swayid.frf(stimulus, response, 1000.0, cycle_samples=20_000),
        lambda: _swayid.bench_core_frf(same, 1), repeats)
    report("frf", python_frf, rust_frf)
    # What the FRF no longer does: copy both series into a kept Recording
    # (swayid.recording does, and checks it).
    copy = [seconds(lambda: swayid.recording(stimulus, response, 1000.0, cycle_samples=20_000))
            for _ in range(repeats)]
    print(f"     swayid.recording (one copy of both series + checks): min {min(copy) * 1e6:.1f} "
          f"µs, median {statistics.median(copy) * 1e6:.1f} µs")

    frf = swayid.frf(trial)
    subject_json = json.dumps(SUBJECT)
    python_fit, rust_fit = interleaved(
        lambda: swayid.fit(frf, SUBJECT),
        lambda: _swayid.bench_core_fit(frf, subject_json, 1), 100)
    report("fit", python_fit, rust_fit)
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
