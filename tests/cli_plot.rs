//! `--plot` and `--timeseries-plot` on `swayid frf` and `fit`: the SVG files
//! parse as XML and hold the axes, labels and series a reader expects.

use crate::common::cli::{run_ok, scratch_dir, simulate_noisy_subject};
use crate::common::svg::Svg;
use std::path::Path;

fn swayid(dir: &Path, args: &[&str]) -> std::process::Output {
    run_ok(dir, args, &[])
}

/// Simulated recording: prts-80 at 100 Hz, 4 cycles, some torque noise.
fn simulated(dir: &Path) {
    let recording = simulate_noisy_subject(dir, "7", &["--format", "json"]);
    std::fs::write(dir.join("rec.json"), recording).unwrap();
}

fn read_svg(path: &Path) -> Svg {
    Svg::parse(&std::fs::read_to_string(path).unwrap())
}

fn count(svg: &Svg, stroke: &str) -> usize {
    svg.polylines.iter().filter(|(s, _)| s == stroke).count()
}

const MEASURED: &str = "#1F77B4";
const BAND: &str = "#8CB4D7";
const FITTED: &str = "#D62728";

#[test]
fn bode_and_timeseries_plots_have_their_axes_and_series() {
    let dir = scratch_dir("plot");
    simulated(&dir);
    swayid(
        &dir,
        &[
            "fit",
            "rec.json",
            "--f-max",
            "2.5",
            "--plot",
            "bode.svg",
            "--timeseries-plot",
            "ts.svg",
        ],
    );
    swayid(
        &dir,
        &["frf", "rec.json", "--f-max", "2.5", "--plot", "frf.svg"],
    );

    // Odd harmonics of 0.05 Hz up to 2.5 Hz: k = 1, 3, …, 49: 25 points.
    let points = 25;
    let bode = read_svg(&dir.join("bode.svg"));
    for label in [
        "Frequency (Hz)",
        "Gain (BS/SS, unitless)",
        "Phase (deg)",
        "Coherence γ² (unitless)",
    ] {
        assert!(
            bode.texts.iter().any(|t| t == label),
            "{label} missing: {:?}",
            bode.texts
        );
    }
    assert_eq!(
        bode.texts.iter().filter(|t| *t == "Frequency (Hz)").count(),
        3
    );
    // One marker per point in each of the three panels.
    assert_eq!(bode.circles, 3 * points);
    // Gain and phase bands per point (3 cycles × 1 harmonic: ν = 6 > 2), one legend entry.
    assert_eq!(count(&bode, BAND), 2 * points + 1);
    // Measured lines in three panels, model curves in gain and phase, a legend entry each.
    assert_eq!(count(&bode, MEASURED), 3 + 1);
    assert_eq!(count(&bode, FITTED), 2 + 1);
    assert!(bode.polylines.iter().any(|(s, n)| s == FITTED && *n == 240));
    for start in ["Model: ic", "Kp = ", "Wp = ", "tau_d = ", "VAF = "] {
        assert!(
            bode.texts.iter().any(|t| t.starts_with(start)),
            "{start}: {:?}",
            bode.texts
        );
    }

    let frf = read_svg(&dir.join("frf.svg"));
    assert_eq!(frf.circles, 3 * points);
    assert_eq!(count(&frf, FITTED), 0);
    assert!(!frf.texts.iter().any(|t| t.starts_with("Kp = ")));

    let ts = read_svg(&dir.join("ts.svg"));
    for label in [
        "Time in cycle (s)",
        "Support surface SS (deg)",
        "Body sway BS (deg)",
    ] {
        assert!(
            ts.texts.iter().any(|t| t == label),
            "{label} missing: {:?}",
            ts.texts
        );
    }
    assert!(ts.texts.iter().any(|t| t.contains("VAF")));
    // One 20 s cycle at 100 Hz: 2000 samples in each of stimulus, measured and model.
    assert!(ts
        .polylines
        .iter()
        .any(|(s, n)| s == "#5A5A5A" && *n == 2000));
    assert!(ts
        .polylines
        .iter()
        .any(|(s, n)| s == MEASURED && *n == 2000));
    assert!(ts.polylines.iter().any(|(s, n)| s == FITTED && *n == 2000));
    std::fs::remove_dir_all(&dir).unwrap();
}
