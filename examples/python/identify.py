"""Simulate a subject on a PRTS tilt, compute the FRF, fit the
independent-channel model and plot the Bode diagram (if matplotlib is
installed).

    python examples/python/identify.py [--plot bode.png]
"""

import argparse

import numpy as np

import swayid

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--plot", help="write the Bode plot to this image file (needs matplotlib)")
args = parser.parse_args()

subject = {"mass_kg": 75.0, "height_m": 1.8}  # kg, m
# Six 20 s cycles of prts-80 at 100 Hz, 1° peak to peak, torque noise 1 N·m RMS.
trial = swayid.simulate(subject, cycles=6, amplitude_pp=1.0, noise_torque_rms_nm=1.0, seed=7,
                        parameters={"Kp": 1000.0, "Kd": 300.0, "tau_d": 0.15})
print(trial)

# The FRF from the arrays themselves, as from any lab's own data.
frf = swayid.frf(trial.stimulus, trial.response, trial.sample_rate_hz,
                 cycle_samples=trial.cycle_samples, skip_cycles=1, binning="peterka")
print(frf)

result = swayid.fit(frf, subject=subject, fixed={"Kf": 0.0})
for parameter in result.parameters.values():
    print(f"  {parameter.id:6} {parameter.value:12.5g} ± {parameter.sem or float('nan'):.3g} "
          f"{parameter.unit or '1'}")
print(f"VAF {result.vaf_pct:.2f} %, cost {result.cost:.4g}, warnings: {result.warnings}")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no plot")
else:
    fig, (ax_gain, ax_phase, ax_coh) = plt.subplots(3, 1, sharex=True, figsize=(6, 8))
    ax_gain.loglog(frf.f_hz, frf.gain, "o", label="measured")
    ax_gain.loglog(result.f_hz, np.abs(result.H_model), "-", label="IC model")
    ax_gain.set_ylabel("gain BS/SS")
    ax_gain.legend()
    ax_phase.semilogx(frf.f_hz, frf.phase_deg, "o")
    ax_phase.semilogx(result.f_hz, np.degrees(np.unwrap(np.angle(result.H_model))), "-")
    ax_phase.set_ylabel("phase (deg)")
    ax_coh.semilogx(frf.f_hz, frf.coherence, "o")
    ax_coh.set_ylabel("coherence γ²")
    ax_coh.set_xlabel("frequency (Hz)")
    fig.tight_layout()
    if args.plot:
        fig.savefig(args.plot)
        print(f"wrote {args.plot}")
