"""The joint multi-condition fit done independently in NumPy/SciPy: the
stacked weighted log errors of several FRFs of one subject (eq. 4 of each
condition, concatenated), some parameters shared and some per condition,
minimised by scipy.optimize.least_squares(method="trf", bounds) from the
given starts, best start kept; E = sum |r|^2 / N over every condition's
frequencies (eq. 5 of the stacked vector). The model, the per-condition log
error and its analytic Jacobian are swayid_ref.py's (eq. 3-4); nothing is
taken from swayid but the FRFs, the bounds and the start points, which
bench/src/bin/joint_twins.rs writes (bench/results/joint_twins.json).

Each set is fitted three ways, as bench/compare does for single fits:
SciPy's default tolerances (1e-8), tight ones (1e-12) and the lab default
jac="2-point"; "best" is the lowest cost of the three.

Usage (in bench/.venv, see BENCHMARKS.md "Joint fit"):
    python bench/reference/joint_reference.py bench/results/joint_twins.json \
        > bench/results/joint_reference.json
"""

import json
import sys
from pathlib import Path

import numpy as np
import scipy
from scipy.optimize import least_squares

sys.path.insert(0, str(Path(__file__).resolve().parent))
import swayid_ref as ref  # noqa: E402

PARAMETERS = ["Wp", "Kp", "Kd", "tau_d", "tau_f", "Kf"]


class JointLogError:
    """Eq. 4 of every condition stacked; theta holds the joint coordinates."""

    def __init__(self, conditions, coordinates, body, band):
        self.problems = []
        for c in conditions:
            f = np.asarray(c["f_hz"])
            h = np.asarray(c["re"]) + 1j * np.asarray(c["im"])
            self.problems.append(ref.LogError(f, h, np.asarray(c["coherence"]), body, band))
        names = [c["name"] for c in conditions]
        # index[c][i]: the coordinate holding parameter i in condition c.
        self.index = [[None] * len(PARAMETERS) for _ in names]
        for k, coordinate in enumerate(coordinates):
            i = PARAMETERS.index(coordinate["id"])
            for c, name in enumerate(names):
                if coordinate["condition"] in (None, name):
                    self.index[c][i] = k
        self.n = len(coordinates)

    def condition_parameters(self, theta, c):
        return np.array([theta[k] for k in self.index[c]])

    def residuals(self, theta):
        return np.concatenate([
            p.residuals(self.condition_parameters(theta, c)) for c, p in enumerate(self.problems)])

    def jacobian(self, theta):
        blocks = []
        for c, p in enumerate(self.problems):
            j = p.jacobian(self.condition_parameters(theta, c))  # 2N x 6
            block = np.zeros((j.shape[0], self.n))
            for i, k in enumerate(self.index[c]):
                block[:, k] += j[:, i]
            blocks.append(block)
        return np.vstack(blocks)

    def cost(self, theta):
        r = self.residuals(theta)
        return float(np.sum(r ** 2) / (len(r) // 2))


def fit(problem, lower, upper, starts, tol, jac):
    best = None
    for index, start in enumerate(starts):
        result = least_squares(
            problem.residuals, np.asarray(start, float),
            jac=problem.jacobian if jac == "analytic" else jac,
            bounds=(lower, upper), method="trf", x_scale=upper - lower,
            ftol=tol, xtol=tol, gtol=tol)
        if best is None or result.cost < best[1].cost:
            best = (index, result)
    theta = best[1].x
    return {"cost": problem.cost(theta), "values": theta.tolist(), "best_start": best[0]}


def main():
    document = json.loads(Path(sys.argv[1]).read_text())
    body = (document["body"]["m_kg"], document["body"]["h_m"], document["body"]["J_kgm2"])
    lower = np.asarray(document["lower"], float)
    upper = np.asarray(document["upper"], float)
    band = tuple(document["band_hz"])
    out = []
    for s in document["sets"]:
        problem = JointLogError(s["conditions"], document["coordinates"], body, band)
        runs = {
            "tol_1e-8": fit(problem, lower, upper, document["starts"], 1e-8, "analytic"),
            "tol_1e-12": fit(problem, lower, upper, document["starts"], 1e-12, "analytic"),
            "2-point": fit(problem, lower, upper, document["starts"], 1e-8, "2-point"),
        }
        best = min(runs.values(), key=lambda r: r["cost"])
        swayid = s["swayid"]
        out.append({
            "seed": s["seed"],
            "frequencies": [len(p.f) for p in problem.problems],
            "best": best,
            "runs": runs,
            "cost_at_swayid_optimum": problem.cost(np.asarray(swayid["values"])),
            "relative_cost_difference": (swayid["cost"] - best["cost"]) / best["cost"],
        })
        print(f"seed {s['seed']}: SciPy best E = {best['cost']!r}, swayid E = {swayid['cost']!r}, "
              f"relative difference {out[-1]['relative_cost_difference']:.2e}", file=sys.stderr)
    print(json.dumps({
        "about": "Output of bench/reference/joint_reference.py on bench/results/joint_twins.json",
        "numpy": np.__version__, "scipy": scipy.__version__,
        "sets": out,
    }, indent=2))


if __name__ == "__main__":
    main()
