//! Timing harness behind `bench/compare`: times swayid's stages in
//! process, without process start-up, and prints JSON for the comparison
//! with the NumPy/SciPy reference. Not part of the library; built only with
//! the `swayid-bench` crate, outside the default members, so that `cargo test` does not build it.
//!
//! Modes:
//! - `stages FILE…`: for each simulated recording (canonical JSON), the
//!   median time of PRTS generation, FRF, fit and end to end (read + parse +
//!   FRF + fit), plus everything the reference needs to compare against: the
//!   FRF points, the fit, and the default bounds and multi-start points in
//!   physical units (so the reference does not re-derive the Halton design).
//! - `scale OUT_DIR`: FRF time against recording length and sample rate, fit
//!   time against number of frequencies and starts; JSON on stdout and SVG
//!   plots in OUT_DIR.
//! - `peak-rss FILE`: reads, parses and fits one recording and prints the
//!   process's peak resident set (VmHWM) before and after.

#[path = "../../../core/benches/support/synthetic.rs"]
mod synthetic;

use anyhow::{bail, Context};
use plotters::prelude::*;
use prts::{PrtsSpec, SignalOptions};
use serde_json::{json, Value};
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;
use swayid_core::app::analysis::fit_recording;
use swayid_core::cancel::Cancel;
use swayid_core::fit::{fit, fit_with_vaf, starts::halton, FitOptions, FrfData};
use swayid_core::model::ic::Ic;
use swayid_core::model::{describe, REFERENCE_BODY};
use swayid_core::recording::Recording;
use swayid_core::spectral::{frequency_response, FrfOptions, Spectra};
use synthetic::{damped_response_recording, noisy_ic_frf};

/// Amplitude `swayid simulate` uses by default, in degrees peak to peak.
const SIMULATED_AMPLITUDE_PP: f64 = 1.0;

/// Median wall time of `work`, in seconds: at least `min_runs` runs and at
/// least `budget_s` seconds in all (at most 10 000 runs), after one warm-up.
fn median_seconds(min_runs: usize, budget_s: f64, mut work: impl FnMut()) -> (f64, usize) {
    work();
    let mut times = Vec::new();
    let started = Instant::now();
    while times.len() < min_runs
        || (started.elapsed().as_secs_f64() < budget_s && times.len() < 10_000)
    {
        let t = Instant::now();
        work();
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], times.len())
}

fn stages(files: &[String], budget_s: f64) -> anyhow::Result<Value> {
    let mut out = Vec::new();
    for file in files {
        let text = std::fs::read_to_string(file).with_context(|| format!("reading {file}"))?;
        let recording = Recording::parse_json_str(&text)?;
        let body = recording
            .subject
            .context("the recording has no subject")?
            .body()?;
        let fs = recording.sample_rate_hz;
        let spec = recording
            .prts
            .clone()
            .unwrap_or(PrtsSpec::preset("prts-80")?);
        let cycle = spec.cycle_samples(fs)?;
        let cycles = recording.response.len() / cycle;
        let frf_options = FrfOptions::default();
        let fit_options = FitOptions::default();

        let prts_options = SignalOptions::new(fs, SIMULATED_AMPLITUDE_PP, cycles);
        let (t_prts, n_prts) = median_seconds(5, budget_s, || {
            black_box(spec.signal(&prts_options).expect("valid preset"));
        });
        let frf = frequency_response(&recording, &frf_options)?;
        let (t_frf, n_frf) = median_seconds(5, budget_s, || {
            black_box(frequency_response(&recording, &frf_options).expect("valid"));
        });
        // The FFT and cycle averaging alone, without the FRF's bands, checks
        // and cycle-averaged series: the part the reference's FRF also does.
        let stimulus = recording.stimulus_series()?;
        let (t_spectra, _) = median_seconds(5, budget_s, || {
            black_box(Spectra::of_windows(
                &stimulus,
                &recording.response,
                &frf.cycles,
                fs,
            ));
        });
        // The FRF's floor: the real FFTs of the analysed stimulus and
        // response windows alone (plans cached, as the FRF uses them).
        let n = frf.cycles.cycle_samples;
        let fft = swayid_core::spectral::fft_plans::forward(n);
        let (mut input, mut output) = (vec![0.0; n], fft.make_output_vec());
        let (t_fft, _) = median_seconds(5, budget_s, || {
            let windows = frf
                .cycles
                .stimulus_starts
                .iter()
                .map(|&s| &stimulus[s..s + n])
                .chain(
                    frf.cycles
                        .response_starts
                        .iter()
                        .map(|&s| &recording.response[s..s + n]),
                );
            for window in windows {
                input.copy_from_slice(window);
                fft.process(&mut input, &mut output)
                    .expect("planned length");
            }
            black_box(&output);
        });
        let data = FrfData::from_frf(&frf);
        let report = fit_with_vaf(
            &Ic,
            &body,
            &data,
            &frf.cycle_average,
            &fit_options,
            &Cancel::never(),
        )?;
        let (t_fit, n_fit) = median_seconds(3, budget_s, || {
            black_box(
                fit_with_vaf(
                    &Ic,
                    &body,
                    &data,
                    &frf.cycle_average,
                    &fit_options,
                    &Cancel::never(),
                )
                .expect("fits"),
            );
        });
        let (t_e2e, n_e2e) = median_seconds(3, budget_s, || {
            let text = std::fs::read_to_string(file).expect("readable");
            let recording = Recording::parse_json_str(&text).expect("parses");
            black_box(
                fit_recording(
                    &recording,
                    &frf_options,
                    &Ic,
                    None,
                    &fit_options,
                    &Cancel::never(),
                )
                .expect("fits"),
            );
        });

        // The multi-start design swayid uses, in physical units.
        let description = describe(&Ic, &body);
        let lower: Vec<f64> = description
            .parameters
            .iter()
            .map(|p| p.lower_for_subject)
            .collect();
        let upper: Vec<f64> = description
            .parameters
            .iter()
            .map(|p| p.upper_for_subject)
            .collect();
        let mut starts = vec![description
            .parameters
            .iter()
            .map(|p| p.initial_for_subject)
            .collect::<Vec<f64>>()];
        for x in halton(lower.len(), fit_options.starts - 1) {
            starts.push(
                x.iter()
                    .enumerate()
                    .map(|(i, v)| lower[i] + v * (upper[i] - lower[i]))
                    .collect(),
            );
        }
        out.push(json!({
            "file": file,
            "sample_rate_hz": fs,
            "samples": recording.response.len(),
            "timings_s": {"prts": t_prts, "frf": t_frf, "spectra": t_spectra, "fft": t_fft, "fit": t_fit, "end_to_end": t_e2e},
            "runs": {"prts": n_prts, "frf": n_frf, "fit": n_fit, "end_to_end": n_e2e},
            "frf": frf.frequencies.iter().map(|p| [p.f_hz, p.re, p.im, p.coherence]).collect::<Vec<_>>(),
            "fit": {
                "ids": report.parameters.0.iter().map(|p| p.id.as_str()).collect::<Vec<_>>(),
                "values": report.values(),
                "sem": report.parameters.0.iter().map(|p| p.sem).collect::<Vec<_>>(),
                "cost": report.cost,
                "vaf_pct": report.vaf_pct,
                "best_start": report.best_start,
                "iterations": report.iterations,
                "evaluations": report.evaluations,
                "frequencies_used": report.frequencies_used,
            },
            "design": {"band_hz": fit_options.band_hz, "lower": lower, "upper": upper, "starts": starts},
        }));
    }
    Ok(json!({ "recordings": out }))
}

/// A recording of `cycles` prts-80 periods at `fs` (the criterion benches'
/// synthetic recording); every cycle is analysed.
fn scale_recording(fs: f64, cycles: usize) -> anyhow::Result<Recording> {
    let mut recording = damped_response_recording(fs, cycles);
    recording.skip_cycles = 0;
    Ok(recording)
}

/// `n` frequencies spread evenly over the default band, coherence falling
/// linearly from 0.9 to 0.5.
fn synthetic_frf(n: usize) -> FrfData {
    let (lo, hi) = swayid_core::fit::DEFAULT_BAND_HZ;
    noisy_ic_frf((0..n).map(|k| {
        let f = lo + (hi - lo) * k as f64 / (n - 1) as f64;
        (f, 0.9 - 0.4 * (f - lo) / (hi - lo))
    }))
}

/// Slope of log(y) against log(x): the exponent of a power law.
fn log_log_slope(points: &[(f64, f64)]) -> f64 {
    let logs: Vec<(f64, f64)> = points.iter().map(|(x, y)| (x.ln(), y.ln())).collect();
    let n = logs.len() as f64;
    let mx = logs.iter().map(|p| p.0).sum::<f64>() / n;
    let my = logs.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = logs.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = logs.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    sxy / sxx
}

/// One log-log panel: a line with markers per series of (x, y) points.
fn plot_series(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> anyhow::Result<()> {
    let all: Vec<(f64, f64)> = series.iter().flat_map(|s| s.1.iter().copied()).collect();
    let (x_min, x_max) = all
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (y_min, y_max) = all
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(
            (x_min * 0.8..x_max * 1.25).log_scale(),
            (y_min * 0.8..y_max * 1.25).log_scale(),
        )?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()?;
    for (index, (name, points)) in series.iter().enumerate() {
        let color = Palette99::pick(index).to_rgba();
        chart
            .draw_series(LineSeries::new(
                points.iter().copied(),
                color.stroke_width(2),
            ))?
            .label(name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color));
        chart.draw_series(points.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    Ok(())
}

fn scale(out_dir: &Path, budget_s: f64) -> anyhow::Result<Value> {
    std::fs::create_dir_all(out_dir)?;
    let options = FrfOptions::default();
    let mut frf_rows = Vec::new();
    let mut frf_series = Vec::new();
    let mut all_points = Vec::new();
    for fs in [100.0, 200.0, 500.0, 1000.0, 2000.0] {
        let mut points = Vec::new();
        for cycles in [1usize, 2, 5, 10, 20, 40, 60] {
            let recording = scale_recording(fs, cycles)?;
            let samples = recording.response.len();
            let frf = frequency_response(&recording, &options)?;
            let (t, runs) = median_seconds(3, budget_s, || {
                black_box(frequency_response(&recording, &options).expect("valid"));
            });
            frf_rows.push(json!({
                "sample_rate_hz": fs, "cycles": cycles, "samples": samples,
                "frequencies": frf.frequencies.len(), "median_s": t,
                "ns_per_sample": t * 1e9 / samples as f64, "runs": runs,
            }));
            points.push((samples as f64, t * 1e3));
            all_points.push((samples as f64, t));
        }
        frf_series.push((format!("{fs} Hz"), points));
    }
    let frf_exponent = log_log_slope(&all_points);
    // Above 10⁵ samples the fixed costs (plans, bands, F quantiles) no longer count.
    let large: Vec<(f64, f64)> = all_points.iter().copied().filter(|p| p.0 >= 1e5).collect();
    let frf_exponent_large = log_log_slope(&large);

    let mut by_frequencies = Vec::new();
    let mut n_points = Vec::new();
    for n in [6usize, 11, 21, 41, 81, 161, 321] {
        let data = synthetic_frf(n);
        let report = fit(
            &Ic,
            &REFERENCE_BODY,
            &data,
            &FitOptions::default(),
            &Cancel::never(),
        )?;
        let (t, runs) = median_seconds(3, budget_s, || {
            black_box(
                fit(
                    &Ic,
                    &REFERENCE_BODY,
                    &data,
                    &FitOptions::default(),
                    &Cancel::never(),
                )
                .expect("fits"),
            );
        });
        by_frequencies.push(json!({
            "frequencies": n, "starts": report.starts, "median_s": t, "runs": runs,
            "evaluations": report.evaluations, "jacobian_evaluations": report.jacobian_evaluations,
            "us_per_evaluation": t * 1e6 / (report.evaluations + report.jacobian_evaluations) as f64,
        }));
        n_points.push((n as f64, t * 1e3));
    }
    let mut by_starts = Vec::new();
    let mut s_points = Vec::new();
    let data = synthetic_frf(21);
    for starts in [1usize, 2, 4, 8, 12, 24, 48] {
        let options = FitOptions {
            starts,
            ..FitOptions::default()
        };
        let report = fit(&Ic, &REFERENCE_BODY, &data, &options, &Cancel::never())?;
        let (t, runs) = median_seconds(3, budget_s, || {
            black_box(fit(&Ic, &REFERENCE_BODY, &data, &options, &Cancel::never()).expect("fits"));
        });
        by_starts.push(json!({
            "frequencies": 21, "starts": starts, "median_s": t, "runs": runs,
            "evaluations": report.evaluations, "cost": report.cost, "best_start": report.best_start,
        }));
        s_points.push((starts as f64, t * 1e3));
    }
    let frequency_exponent = log_log_slope(&n_points);
    let starts_exponent = log_log_slope(&s_points);

    let frf_svg = out_dir.join("frf_scaling.svg");
    {
        let root = SVGBackend::new(&frf_svg, (720, 480)).into_drawing_area();
        root.fill(&WHITE)?;
        plot_series(
            &root,
            &format!("swayid FRF time vs recording length (slope {frf_exponent:.2})"),
            "samples in the recording",
            "median time (ms)",
            &frf_series,
        )?;
        root.present()?;
    }
    let fit_svg = out_dir.join("fit_scaling.svg");
    {
        let root = SVGBackend::new(&fit_svg, (1080, 440)).into_drawing_area();
        root.fill(&WHITE)?;
        let (left, right) = root.split_horizontally(540);
        plot_series(
            &left,
            &format!("fit time vs frequencies, 12 starts (slope {frequency_exponent:.2})"),
            "frequencies fitted",
            "median time (ms)",
            &[("ic fit".to_string(), n_points)],
        )?;
        plot_series(
            &right,
            &format!("fit time vs starts, 21 frequencies (slope {starts_exponent:.2})"),
            "starts",
            "median time (ms)",
            &[("ic fit".to_string(), s_points)],
        )?;
        root.present()?;
    }
    Ok(json!({
        "frf": frf_rows,
        "frf_exponent_in_samples": frf_exponent,
        "frf_exponent_above_1e5_samples": frf_exponent_large,
        "fit_by_frequencies": by_frequencies,
        "fit_exponent_in_frequencies": frequency_exponent,
        "fit_by_starts": by_starts,
        "fit_exponent_in_starts": starts_exponent,
        "plots": [frf_svg, fit_svg],
    }))
}

/// Peak resident set so far (VmHWM of /proc/self/status), in KiB.
fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn peak_rss(file: &str) -> anyhow::Result<Value> {
    let before = peak_rss_kib();
    let started = Instant::now();
    let text = std::fs::read_to_string(file)?;
    let recording = Recording::parse_json_str(&text)?;
    drop(text);
    let after_parse = peak_rss_kib();
    let result = fit_recording(
        &recording,
        &FrfOptions::default(),
        &Ic,
        None,
        &FitOptions::default(),
        &Cancel::never(),
    )?;
    Ok(json!({
        "file": file,
        "samples": recording.response.len(),
        "seconds": started.elapsed().as_secs_f64(),
        "frequencies": result.frf.frequencies.len(),
        "cost": result.fit.cost,
        "peak_rss_kib_at_start": before,
        "peak_rss_kib_after_parse": after_parse,
        "peak_rss_kib_after_fit": peak_rss_kib(),
    }))
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    // Per-measurement time budget, seconds (BENCH_BUDGET_S).
    let budget_s: f64 = std::env::var("BENCH_BUDGET_S")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.3);
    let value = match args.first().map(String::as_str) {
        Some("stages") => stages(&args[1..], budget_s)?,
        Some("scale") => scale(
            Path::new(args.get(1).map_or("bench/results", String::as_str)),
            budget_s,
        )?,
        Some("peak-rss") => peak_rss(args.get(1).context("peak-rss FILE")?)?,
        _ => bail!("usage: bench_stages stages FILE… | scale OUT_DIR | peak-rss FILE"),
    };
    println!("{}", serde_json::to_string(&value)?);
    Ok(())
}
