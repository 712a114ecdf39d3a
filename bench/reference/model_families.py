"""Frequency responses of swayid's model families computed independently,
block by block, with scipy.signal: each rational block (body dynamics BD,
neural controller NC, activation lag A, force feedback FF, joint impedance)
is a transfer function given by its numerator and denominator polynomials
and evaluated by scipy.signal.freqs; the delays e^(-s tau) are multiplied in
numerically; the blocks are combined by the closed-loop formulas written in
each family's doc comment (core/src/model/*.rs). It shares no code with
swayid.

Writes core/tests/data/model_families_reference.json: 200 log-spaced
frequencies from 0.01 to 10 Hz and, for each family at the parameters below
(subject m = 75 kg, h = 0.83 m, J = 66 kg m^2, g = 9.81 m/s^2), the real and
imaginary parts of H. Run from the repository root:

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install scipy numpy
    /tmp/venv/bin/python bench/reference/model_families.py
"""

import json
import sys

import numpy as np
import scipy
from scipy import signal

M, H, J, G = 75.0, 0.83, 66.0, 9.81
MGH = M * G * H
F_HZ = np.logspace(-2, 1, 200)
W = 2 * np.pi * F_HZ
S = 1j * W


def freqs(num, den):
    """H(i w) of num/den (coefficients in falling powers of s)."""
    _, h = signal.freqs(num, den, worN=W)
    return h


def delay(tau):
    return np.exp(-S * tau)


BD = freqs([1.0], [J, 0.0, -MGH])


def ff(tau_f, kf):
    return freqs([kf], [tau_f, 1.0])


def closed_loop(weight, q, tau_f, kf):
    """weight * Q * BD / (1 - FF Q + Q BD), Q = NC TD (times A)."""
    return weight * q * BD / (1.0 - ff(tau_f, kf) * q + q * BD)


def ic_pid(p):
    nc = freqs([p["Kd"], p["Kp"], p["Ki"]], [1.0, 0.0])  # (Kd s^2 + Kp s + Ki)/s
    return closed_loop(p["Wp"], nc * delay(p["tau_d"]), p["tau_f"], p["Kf"])


def ic_activation(p):
    nc = freqs([p["Kd"], p["Kp"]], [1.0])
    a = freqs([1.0], [p["tau_a"], 1.0])
    return closed_loop(p["Wp"], a * nc * delay(p["tau_d"]), p["tau_f"], p["Kf"])


def ic_dual(p, weight):
    nc = freqs([p["Kd"], p["Kp"]], [1.0])
    return closed_loop(p[weight], nc * delay(p["tau_d"]), p["tau_f"], p["Kf"])


def impedance(p):
    return freqs([1.0], [p["I"], p["B"], p["K"]]) * delay(p["tau_d"])


IC = {"Wp": 0.8, "Kp": 944.0, "Kd": 314.0, "tau_d": 0.097, "tau_f": 17.4, "Kf": 0.0018}
CASES = [
    ("ic-pid", "surface", {**IC, "Ki": 40.0}, ic_pid),
    ("ic-activation", "surface", {**IC, "tau_d": 0.06, "tau_a": 0.04}, ic_activation),
    ("ic-dual", "surface", {**IC, "Wp": 0.6, "Wv": 0.25}, lambda p: ic_dual(p, "Wp")),
    ("ic-dual", "visual", {**IC, "Wp": 0.6, "Wv": 0.25}, lambda p: ic_dual(p, "Wv")),
    ("impedance", "torque", {"I": 0.0588, "B": 0.2, "K": 4.0, "tau_d": 0.01}, impedance),
]


def main(out="core/tests/data/model_families_reference.json"):
    document = {
        "generator": "bench/reference/model_families.py (scipy.signal.freqs per block, delays multiplied in)",
        "scipy": scipy.__version__,
        "numpy": np.__version__,
        "subject": {"m_kg": M, "h_m": H, "J_kgm2": J},
        "f_hz": F_HZ.tolist(),
        "cases": [
            {
                "model": model,
                "output": output,
                "parameters": params,
                "re": h.real.tolist(),
                "im": h.imag.tolist(),
            }
            for model, output, params, fn in CASES
            for h in [fn(params)]
        ],
    }
    with open(out, "w") as f:
        json.dump(document, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main(*sys.argv[1:])
