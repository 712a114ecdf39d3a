"""Driver of bench/compare: swayid against the NumPy/SciPy reference
on the same simulated recordings, then the scale study, peak memory and the
HTTP load test. Run through bench/compare, which sets up the venv.

swayid's numbers come from its own release binaries (the CLI to simulate the
recordings, bench/src/bin/bench_stages.rs to time its stages in process); the
reference's numbers come from swayid_ref.py alone. Everything printed is also
written to bench/results/compare.md and bench/results/compare.json.
"""

import argparse
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import scipy

sys.path.insert(0, str(Path(__file__).resolve().parent))
import swayid_ref as ref  # noqa: E402

LINES = []


def say(text=""):
    print(text, flush=True)
    LINES.append(text)


def run(cmd, **kw):
    return subprocess.run(cmd, check=True, text=True, **kw)


def median_seconds(work, min_runs, budget_s):
    work()
    times = []
    started = time.perf_counter()
    while len(times) < min_runs or (time.perf_counter() - started < budget_s and len(times) < 1000):
        t = time.perf_counter()
        work()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def machine():
    model = "unknown"
    try:
        out = run(["lscpu"], capture_output=True).stdout
        model = re.search(r"Model name:\s*(.+)", out).group(1).strip()
    except Exception:
        pass
    return {"cpu": model, "cores": os.cpu_count(), "python": platform.python_version(),
            "numpy": np.__version__, "scipy": scipy.__version__}


def load():
    return Path("/proc/loadavg").read_text().split()[:3]


def build(root, debug):
    profile = "debug" if debug else "release"
    say(f"## Build ({profile}, once)")
    target = Path(os.environ.get("CARGO_TARGET_DIR", root / "target"))
    has_http = (root / "bench" / "src" / "bin" / "bench_http.rs").exists()
    run(["cargo", "build", *([] if debug else ["--release"]), "-p", "swayid", "--bin", "swayid",
         "-p", "swayid-bench", "--bin", "bench_stages", *(["--bin", "bench_http"] if has_http else [])],
        cwd=root)
    # Copied out at once: a shared target directory may be rebuilt by others.
    bin_dir = Path(tempfile.mkdtemp(prefix="swayid-bench-bin-"))
    swayid = bin_dir / "swayid"
    stages = bin_dir / "bench_stages"
    shutil.copy2(target / profile / "swayid", swayid)
    shutil.copy2(target / profile / "bench_stages", stages)
    http_bin = None
    if has_http:
        http_bin = bin_dir / "bench_http"
        shutil.copy2(target / profile / "bench_http", http_bin)
    version = run([str(swayid), "--version"], capture_output=True).stdout.strip()
    commit = run(["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True).stdout.strip()
    say(f"{version} at commit {commit}")
    return swayid, stages, http_bin


def draw(seed):
    """Subject, IC parameters and noise of simulated recording `seed`."""
    rng = np.random.default_rng(seed)
    m = rng.uniform(60.0, 90.0)
    h = rng.uniform(0.80, 1.00)
    j = m * h * h * rng.uniform(1.00, 1.10)
    mgh = m * 9.81 * h
    params = {"Wp": rng.uniform(0.6, 1.0), "Kp": mgh * rng.uniform(1.3, 1.9),
              "Kd": mgh * rng.uniform(0.35, 0.6), "tau_d": rng.uniform(0.08, 0.13),
              "tau_f": rng.uniform(5.0, 40.0), "Kf": rng.uniform(0.3, 1.5) / mgh}
    return (m, h, j), params, rng.uniform(0.5, 3.0)


def simulate(swayid, out, seed, fs, cycles=6):
    body, params, noise = draw(seed)
    cmd = [str(swayid), "simulate", "--preset", "prts-80", "--cycles", str(cycles),
           "--sample-rate", str(fs), "--m", repr(body[0]), "--h", repr(body[1]),
           "--J", repr(body[2]), "--noise-torque", repr(noise), "--seed", str(seed),
           "--format", "json"]
    for key, value in params.items():
        cmd += ["--param", f"{key}={value!r}"]
    with open(out, "w") as fh:
        run(cmd, stdout=fh)
    return " ".join(cmd[1:])


def reference_stages(path, design, budget_s):
    """Times and results of the reference on one recording."""
    text_load = lambda: json.loads(Path(path).read_text())  # noqa: E731
    recording = text_load()
    fs = recording["sample_rate_hz"]
    n = recording["cycle_samples"]
    stimulus = np.asarray(recording["stimulus"], float)
    response = np.asarray(recording["response"], float)
    cycles = len(response) // n
    s = recording["subject"]
    body = (s["m_kg"], s["h_m"], s["J_kgm2"])
    lower, upper, starts = design["lower"], design["upper"], design["starts"]

    t = {}
    t["prts"] = median_seconds(lambda: ref.prts_position(4, 0.25, fs, 1.0, cycles), 5, budget_s)
    position = ref.prts_position(4, 0.25, fs, 1.0, cycles)
    t["frf"] = median_seconds(lambda: ref.frequency_response(stimulus, response, fs, n, 1), 5, budget_s)
    f, h, coh, ss_avg, bs_avg = ref.frequency_response(stimulus, response, fs, n, 1)
    problem = ref.LogError(f, h, coh, body)

    def fit_stage(tol, jac):
        result = ref.fit(problem, lower, upper, starts, tol=tol, jac=jac)
        result["sem"] = problem.sem(result["values"])
        result["vaf_pct"] = ref.vaf(ss_avg * np.pi / 180, bs_avg * np.pi / 180, fs, result["values"], body)
        return result

    t["fit"] = median_seconds(lambda: fit_stage(1e-8, "analytic"), 3, budget_s)
    fits = {"default": fit_stage(1e-8, "analytic")}
    start = time.perf_counter()
    fits["tight"] = fit_stage(1e-12, "analytic")
    t["fit_tight"] = time.perf_counter() - start
    start = time.perf_counter()
    fits["2-point"] = fit_stage(1e-8, "2-point")
    t["fit_2point"] = time.perf_counter() - start
    t["end_to_end"] = median_seconds(
        lambda: ref.analyse(text_load(), lower, upper, starts), 3, budget_s)
    return {"times": t, "f": f, "h": h, "coherence": coh, "fits": fits, "problem": problem,
            "stimulus_max_abs_diff": float(np.max(np.abs(position - stimulus))),
            "cycle": (ss_avg, bs_avg), "body": body, "fs": fs}


def table(headers, rows):
    say("| " + " | ".join(headers) + " |")
    say("|" + "|".join("---" for _ in headers) + "|")
    for row in rows:
        say("| " + " | ".join(str(c) for c in row) + " |")


def ms(seconds):
    return f"{seconds * 1e3:.3g} ms" if seconds >= 1e-3 else f"{seconds * 1e6:.3g} µs"


def compare(swayid, stages_bin, tmp, seeds, budget_s, results):
    say("## Recordings")
    files = []
    commands = []
    for fs in (100, 1000):
        for seed in seeds:
            path = tmp / f"rec_{fs}hz_seed{seed}.json"
            commands.append(simulate(swayid, path, seed, fs))
            files.append(path)
    say(f"{len(files)} recordings (prts-80, 6 × 20 s cycles, first skipped; seeds {seeds[0]}–{seeds[-1]} "
        f"at 100 Hz and at 1 kHz), e.g. `swayid {commands[0]}`")
    say()
    env = dict(os.environ, BENCH_BUDGET_S=str(budget_s))
    rust = json.loads(run([str(stages_bin), "stages", *map(str, files)], capture_output=True,
                          env=env).stdout)["recordings"]
    per = []
    for r in rust:
        py = reference_stages(r["file"], r["design"], budget_s)
        per.append((r, py))

    # Timing per stage.
    say("## Time per stage (median over recordings of each recording's median)")
    rows = []
    summary = {}
    for fs in (100, 1000):
        group = [(r, p) for r, p in per if r["sample_rate_hz"] == fs]
        for stage, py_key, label in [("prts", "prts", "PRTS generation"), ("frf", "frf", "FRF + coherence"),
                                     ("spectra", "frf", "of which FFT + cycle-averaged spectra (swayid)"),
                                     ("fft", "frf", "of which the real FFTs alone: the FRF's floor (swayid)"),
                                     ("fit", "fit", "fit (SciPy ftol=xtol=gtol=1e-8)"),
                                     ("fit", "fit_tight", "fit (SciPy tolerances 1e-12)"),
                                     ("fit", "fit_2point", "fit (SciPy 2-point Jacobian)"),
                                     ("end_to_end", "end_to_end", "end to end incl. JSON parsing")]:
            rs = statistics.median(r["timings_s"][stage] for r, _ in group)
            ps = statistics.median(p["times"][py_key] for _, p in group)
            rows.append([f"{fs} Hz", label, ms(rs), ms(ps), f"{ps / rs:.1f}×"])
            summary[f"{fs}hz_{py_key}"] = {"swayid_s": rs, "scipy_s": ps, "ratio": ps / rs}
    table(["rate", "stage", "swayid", "NumPy/SciPy", "SciPy/swayid"], rows)
    say()
    results["timing"] = summary

    # Agreement.
    say("## Agreement")
    h_rel, coh_rel, f_same, stim = 0.0, 0.0, True, 0.0
    # Per-window rounding (~1e-12) is amplified by 1/γ where the cross
    # spectrum nearly cancels over the cycles, so the scaled difference and
    # the difference on points with some coherence say more than the maximum.
    scaled, coherent = 0.0, [0.0, 0.0]
    bands = (2.05, 10.0, 50.0, float("inf"))
    by_band = {}  # (rate, band) -> [max |ΔH|/|H|, max |Δγ²|/γ²]
    cost_rows, better, ties, worse = [], 0, 0, []
    z_max = np.zeros(6)
    sem_rel, vaf_diff, cost_report_rel = 0.0, 0.0, 0.0
    for r, p in per:
        frf = np.array(r["frf"])
        f_same &= bool(np.array_equal(frf[:, 0], p["f"]))
        hr = frf[:, 1] + 1j * frf[:, 2]
        rel = np.abs(hr - p["h"]) / np.abs(p["h"])
        rel_coh = np.abs(frf[:, 3] - p["coherence"]) / p["coherence"]
        h_rel = max(h_rel, float(rel.max()))
        coh_rel = max(coh_rel, float(rel_coh.max()))
        gamma = np.sqrt(p["coherence"])
        scaled = max(scaled, float(np.max(rel * gamma)), float(np.max(rel_coh * gamma)))
        some = p["coherence"] >= 1e-4
        coherent = [max(coherent[0], float(rel[some].max())), max(coherent[1], float(rel_coh[some].max()))]
        for top in bands:
            keep = p["f"] <= top * (1 + 1e-9)
            cell = by_band.setdefault((r["sample_rate_hz"], top), [0.0, 0.0])
            cell[0] = max(cell[0], float(rel[keep].max()))
            cell[1] = max(cell[1], float(rel_coh[keep].max()))
        stim = max(stim, p["stimulus_max_abs_diff"])
        problem = p["problem"]
        sw = np.array(r["fit"]["values"])
        e_sw = problem.cost(sw)
        cost_report_rel = max(cost_report_rel, abs(r["fit"]["cost"] - e_sw) / e_sw)
        best_name = min(p["fits"], key=lambda k: p["fits"][k]["cost"])
        e_best = p["fits"][best_name]["cost"]
        rel_e = (e_sw - e_best) / e_best
        if rel_e < -1e-9:
            better += 1
        elif rel_e <= 1e-9:
            ties += 1
        else:
            worse.append((r["file"], e_sw, e_best, rel_e))
        sem_sw = np.array([np.nan if v is None else v for v in r["fit"]["sem"]])
        sem_py = problem.sem(sw)
        sem_rel = max(sem_rel, float(np.nanmax(np.abs(sem_sw - sem_py) / sem_py)))
        vaf_py = ref.vaf(p["cycle"][0] * np.pi / 180, p["cycle"][1] * np.pi / 180, p["fs"], sw, p["body"])
        vaf_diff = max(vaf_diff, abs(vaf_py - r["fit"]["vaf_pct"]))
        z = np.abs(sw - p["fits"][best_name]["values"]) / sem_sw
        z_max = np.fmax(z_max, z)
        cost_rows.append([Path(r["file"]).name, f"{e_sw:.10g}", f"{e_best:.10g} ({best_name})",
                          f"{rel_e:+.2e}", r["fit"]["best_start"], p["fits"][best_name]["best_start"],
                          f"{np.nanmax(z):.2e}"])
    n = len(per)
    say(f"- Frequencies: identical sets in every recording: {f_same}")
    say(f"- PRTS: reference position vs the recorded stimulus, max |Δ| = {stim:.2e} deg")
    say(f"- FRF over every excited harmonic below Nyquist: max |ΔH|/|H| = {h_rel:.2e}, coherence "
        f"max |Δγ²|/γ² = {coh_rel:.2e} (requirement ≤ 1e-9: "
        f"{'met' if max(h_rel, coh_rel) <= 1e-9 else 'NOT met'}); by band:")
    say()
    table(["rate", "harmonics up to", "max |ΔH|/|H|", "max |Δγ²|/γ²"],
          [[f"{fs:g} Hz", "Nyquist" if top == float("inf") else f"{top:g} Hz", f"{v[0]:.2e}", f"{v[1]:.2e}"]
           for (fs, top), v in sorted(by_band.items())])
    say()
    say(f"- FRF on points with γ² ≥ 1e-4: max |ΔH|/|H| = {coherent[0]:.2e}, |Δγ²|/γ² = {coherent[1]:.2e}; "
        f"over all points the differences times γ are at most {scaled:.2e} (rounding amplified by 1/γ "
        f"where the cross spectrum cancels)")
    say(f"- Cost E (eq. 5, evaluated by the reference at both optima): swayid better than SciPy's best "
        f"by > 1e-9 relative in {better}/{n}, equal within 1e-9 in {ties}/{n}, worse in {len(worse)}/{n}")
    for file, e_sw, e_best, rel_e in worse:
        say(f"  - WORSE: {Path(file).name}: swayid E = {e_sw:.12g}, SciPy best {e_best:.12g} ({rel_e:+.3e})")
    say(f"- swayid's reported E vs the reference's E at swayid's parameters: max rel. diff {cost_report_rel:.2e}")
    say(f"- SEM (eq. 7) at swayid's optimum, swayid vs reference: max rel. diff {sem_rel:.2e}; "
        f"VAF (eq. 6): max |Δ| = {vaf_diff:.2e} percentage points")
    ids = rust[0]["fit"]["ids"]
    say("- Parameters, max over recordings of |p_swayid − p_SciPy best| / SEM: "
        + ", ".join(f"{i} {z:.2e}" for i, z in zip(ids, z_max)))
    say()
    table(["recording", "E swayid", "E SciPy best (run)", "rel. diff", "best start swayid",
           "best start SciPy", "max |Δp|/SEM"], cost_rows)
    say()
    results["agreement"] = {"frequencies_identical": f_same, "frf_max_rel": h_rel,
                            "frf_coherent_max_rel": coherent, "frf_max_rel_times_gamma": scaled, "frf_by_band": {f"{fs:g}Hz<= {top}": v for (fs, top), v in by_band.items()}, "coherence_max_rel": coh_rel,
                            "cost_better": better, "cost_equal": ties,
                            "cost_worse": [list(w) for w in worse], "sem_max_rel": sem_rel,
                            "vaf_max_abs_pp": vaf_diff,
                            "param_max_over_sem": dict(zip(ids, map(float, z_max)))}
    # The CLI end to end, process start-up included.
    times = []
    for path in (files[0], files[len(seeds)]):
        ts = []
        for _ in range(5):
            t = time.perf_counter()
            run([str(swayid), "fit", str(path), "--format", "json"], capture_output=True)
            ts.append(time.perf_counter() - t)
        times.append((path.name, statistics.median(ts)))
    say("CLI `swayid fit FILE --format json`, one process per run (median of 5): "
        + ", ".join(f"{name} {ms(t)}" for name, t in times))
    say()
    results["cli_fit_process_s"] = dict(times)


def scale(stages_bin, out_dir, budget_s, results):
    say("## Scale (swayid, in process)")
    env = dict(os.environ, BENCH_BUDGET_S=str(budget_s))
    data = json.loads(run([str(stages_bin), "scale", str(out_dir)], capture_output=True, env=env).stdout)
    rates = sorted({row["sample_rate_hz"] for row in data["frf"]})
    cycles = sorted({row["cycles"] for row in data["frf"]})
    say("FRF + coherence, median time by sample rate (rows) and 20 s cycles (columns):")
    say()
    rows = []
    for fs in rates:
        cells = {row["cycles"]: row for row in data["frf"] if row["sample_rate_hz"] == fs}
        rows.append([f"{fs:g} Hz"] + [ms(cells[c]["median_s"]) for c in cycles])
    table(["rate"] + [f"{c} cyc" for c in cycles], rows)
    per_sample = [row["ns_per_sample"] for row in data["frf"] if row["samples"] >= 100_000]
    say()
    say(f"Fitted exponent of time in samples: {data['frf_exponent_in_samples']:.3f} "
        f"over all sizes, {data['frf_exponent_above_1e5_samples']:.3f} above 10⁵ samples; "
        f"{min(per_sample):.1f}–{max(per_sample):.1f} ns per sample above 10⁵ samples")
    say()
    say("Fit, 12 starts, by number of frequencies in 0.05–2.05 Hz (synthetic IC FRF):")
    say()
    table(["frequencies", "median", "evaluations (residual + Jacobian)", "µs per evaluation"],
          [[r["frequencies"], ms(r["median_s"]), r["evaluations"] + r["jacobian_evaluations"],
            f"{r['us_per_evaluation']:.2f}"] for r in data["fit_by_frequencies"]])
    say()
    say(f"Exponent in frequencies: {data['fit_exponent_in_frequencies']:.3f}")
    say()
    say("Fit, 21 frequencies, by number of starts:")
    say()
    table(["starts", "median", "evaluations", "best start", "cost"],
          [[r["starts"], ms(r["median_s"]), r["evaluations"], r["best_start"], f"{r['cost']:.10g}"]
           for r in data["fit_by_starts"]])
    say()
    say(f"Exponent in starts: {data['fit_exponent_in_starts']:.3f}")
    say(f"Plots: {', '.join(Path(p).name for p in data['plots'])} in bench/results/")
    say()
    results["scale"] = data


def peak_memory(swayid, stages_bin, tmp, results):
    say("## Peak memory, 1-hour recording at 1 kHz (180 cycles, 3.6 M samples)")
    path = tmp / "one_hour_1khz.json"
    t = time.perf_counter()
    simulate(swayid, path, 7, 1000, cycles=180)
    say(f"simulated in {time.perf_counter() - t:.1f} s; file {path.stat().st_size / 1e6:.0f} MB")
    out = {}
    for name, cmd in [("swayid fit (CLI)", [str(swayid), "fit", str(path), "--format", "json"]),
                      ("swayid frf (CLI)", [str(swayid), "frf", str(path), "--format", "json"])]:
        proc = subprocess.run(["/usr/bin/time", "-v", *cmd], capture_output=True, text=True, check=True)
        rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", proc.stderr).group(1))
        wall = re.search(r"Elapsed \(wall clock\) time.*: (.+)", proc.stderr).group(1)
        out[name] = {"max_rss_kib": rss, "wall": wall}
        say(f"- {name}: max RSS {rss / 1024:.0f} MiB, wall {wall}")
    inproc = json.loads(run([str(stages_bin), "peak-rss", str(path)], capture_output=True).stdout)
    say(f"- in process (bench_stages peak-rss): VmHWM {inproc['peak_rss_kib_after_parse'] / 1024:.0f} MiB "
        f"after reading + parsing, {inproc['peak_rss_kib_after_fit'] / 1024:.0f} MiB after FRF + fit "
        f"({inproc['seconds']:.2f} s)")
    code = ("import json,resource,sys,time; sys.path.insert(0, sys.argv[2]); import swayid_ref as r; "
            "d=json.load(open(sys.argv[1])); t=time.perf_counter(); import numpy as np; "
            "f,h,c,ss,bs=r.frequency_response(np.asarray(d['stimulus']),np.asarray(d['response']),"
            "d['sample_rate_hz'],d['cycle_samples'],1); "
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, time.perf_counter()-t)")
    proc = run([sys.executable, "-c", code, str(path), str(Path(__file__).parent)], capture_output=True)
    py_rss, py_t = proc.stdout.split()
    say(f"- reference (json.load + NumPy FRF): max RSS {int(py_rss) / 1024:.0f} MiB, FRF {float(py_t):.2f} s")
    say()
    out["in_process"] = inproc
    out["reference_max_rss_kib"] = int(py_rss)
    results["memory"] = out


def http(swayid, http_bin, tmp, results, seconds):
    say("## HTTP: POST recording + fit (`swayid serve` on loopback)")
    help_text = run([str(swayid), "--help"], capture_output=True).stdout
    if "serve" not in help_text or http_bin is None:
        say("NOT YET RUN: this build of swayid has no `serve` subcommand (the service branch has not "
            "been merged).")
        results["http"] = "not run: no serve subcommand"
        say()
        return
    recording = tmp / "http_100hz.json"
    simulate(swayid, recording, 1, 100)
    log = open(tmp / "serve.log", "w")
    server = subprocess.Popen([str(swayid), "serve", "--addr", "127.0.0.1:0", "--db", str(tmp / "bench.db")],
                              stdout=subprocess.PIPE, stderr=log, text=True,
                              env=dict(os.environ, RUST_LOG="warn"))
    try:
        line = server.stdout.readline()
        if not line.startswith("listening on "):
            raise RuntimeError(f"swayid serve did not start: {line!r}; see {tmp / 'serve.log'}")
        base = "http://" + line.split()[-1]
        data = json.loads(run([str(http_bin), base, str(recording), str(seconds), "1", "4", "16"],
                              capture_output=True).stdout)
    finally:
        server.terminate()
        server.wait(timeout=30)
        log.close()
    say(f"One operation = `POST /v1/recordings` (the 2-minute 100 Hz recording, "
        f"{recording.stat().st_size / 1e3:.0f} kB of JSON) then `POST /v1/recordings/{{id}}/fits` with `{{}}` "
        f"(default IC fit, 12 starts); {seconds:g} s per level; SQLite store in a temp dir; client and "
        f"server on the same 2 cores (client on one thread).")
    say()
    table(["clients", "operations/s", "operation p50", "operation p99", "POST recording p50 / p99",
           "POST fit p50 / p99", "errors"],
          [[lv["clients"], f"{lv['operations_per_s']:.1f}", f"{lv['operation']['p50_ms']:.2f} ms",
            f"{lv['operation']['p99_ms']:.2f} ms",
            f"{lv['post_recording']['p50_ms']:.2f} / {lv['post_recording']['p99_ms']:.2f} ms",
            f"{lv['post_fit']['p50_ms']:.2f} / {lv['post_fit']['p99_ms']:.2f} ms", lv["errors"]]
           for lv in data["levels"]])
    say()
    results["http"] = data


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--root", type=Path, required=True)
    parser.add_argument("--quick", action="store_true", help="4 seeds per rate, short budgets")
    parser.add_argument("--debug", action="store_true",
                        help="debug build: checks the harness, the timings mean nothing")
    parser.add_argument("--seeds", type=int, default=12, help="recordings per sample rate")
    parser.add_argument("--only", nargs="*", default=["compare", "scale", "memory", "http"])
    args = parser.parse_args()
    seeds = list(range(1, (4 if args.quick else args.seeds) + 1))
    budget = 0.05 if args.quick else 0.5
    out_dir = args.root / "bench" / "results"
    out_dir.mkdir(parents=True, exist_ok=True)
    results = {"machine": machine(), "load_before": load()}
    say("# swayid vs NumPy/SciPy")
    say(f"{results['machine']}; load average at start {' '.join(results['load_before'])}")
    say()
    swayid, stages_bin, http_bin = build(args.root, args.debug)
    say()
    tmp = Path(tempfile.mkdtemp(prefix="swayid-bench-"))
    if "compare" in args.only:
        compare(swayid, stages_bin, tmp, seeds, budget, results)
    if "scale" in args.only:
        scale(stages_bin, out_dir, budget, results)
    if "memory" in args.only:
        peak_memory(swayid, stages_bin, tmp, results)
    if "http" in args.only:
        http(swayid, http_bin, tmp, results, 2.0 if args.quick else 8.0)
    results["load_after"] = load()
    say(f"load average at end {' '.join(results['load_after'])}")
    suffix = "" if set(args.only) == {"compare", "scale", "memory", "http"} and not (args.quick or args.debug) else "-partial"
    (out_dir / f"compare{suffix}.md").write_text("\n".join(LINES) + "\n")
    (out_dir / f"compare{suffix}.json").write_text(json.dumps(results, indent=1, default=str) + "\n")
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
