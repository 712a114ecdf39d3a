//! Figures of `swayid frf`, `fit`, `group` and `plot`: the SVG holds the
//! axes, series, bands and parameter panel a reader expects, its labels do
//! not collide (boxes from the font's advance widths), its axes span what
//! they should; PNG and PDF files are valid, of the asked size, and a PNG's
//! pixels have the colours of what is drawn there.

use crate::common::cli::{run, run_ok, scratch_dir, simulate_noisy_subject};
use crate::common::svg::Svg;
use std::path::Path;

fn swayid(dir: &Path, args: &[&str]) -> std::process::Output {
    run_ok(dir, args, &[])
}

/// Simulated recordings: prts-80 at 100 Hz, 4 cycles, some torque noise.
fn simulated(dir: &Path, name: &str, seed: &str) {
    let recording = simulate_noisy_subject(dir, seed, &["--format", "json"]);
    std::fs::write(dir.join(name), recording).unwrap();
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

fn tick_labels(svg: &Svg, axis: &str) -> Vec<String> {
    svg.boxes_of(&format!("tick {axis}"))
        .iter()
        .map(|b| b.text.clone())
        .collect()
}

/// Left and right edge of the first plot frame, in px.
fn frame(svg: &Svg) -> (f64, f64, f64, f64) {
    let (_, x, y, w, h) = svg.rects.iter().find(|r| r.0 == "frame").unwrap().clone();
    (x, y, w, h)
}

/// Frequency at page x, from the positions of the "0.1" and "1" tick labels
/// (centred on their ticks): an independent reading of the log axis.
fn frequency_at(svg: &Svg, x: f64) -> f64 {
    let centre = |t: &str| {
        let b = svg
            .boxes_of("tick x")
            .into_iter()
            .find(|b| b.text == t)
            .unwrap();
        (b.x0 + b.x1) / 2.0
    };
    let (a, b) = (centre("0.1"), centre("1"));
    0.1 * 10f64.powf((x - a) / (b - a))
}

fn assert_no_collisions(svg: &Svg, what: &str) {
    let collisions = svg.collisions();
    assert!(collisions.is_empty(), "{what}: {collisions:?}");
}

#[test]
fn bode_and_timeseries_plots_have_their_axes_series_and_panel() {
    let dir = scratch_dir("plot");
    simulated(&dir, "rec.json", "7");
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

    // The fit's default band is 0.05–2.05 Hz: odd harmonics k = 1, 3, …, 41
    // of 0.05 Hz, 21 points; the FRF's 2.15–2.45 Hz points (of --f-max 2.5)
    // lie beyond the band and are not shown. The plain FRF has 25 points.
    let bode = read_svg(&dir.join("bode.svg"));
    // The coherence panel is too short for its long title: the short one.
    for label in [
        "Frequency (Hz)",
        "Gain (BS/SS, unitless)",
        "Phase (deg)",
        "Coherence γ²",
    ] {
        assert!(
            bode.texts.iter().any(|t| t == label),
            "{label} missing: {:?}",
            bode.texts
        );
    }
    // One shared frequency axis, labelled once, 1-2-5 from the first point.
    assert_eq!(
        bode.texts.iter().filter(|t| *t == "Frequency (Hz)").count(),
        1
    );
    assert_eq!(
        tick_labels(&bode, "x"),
        ["0.05", "0.1", "0.2", "0.5", "1", "2"]
    );
    // The x axis spans 0.05/1.2 … 2.05·1.2 Hz.
    let (x, _, w, _) = frame(&bode);
    let lo = frequency_at(&bode, x);
    let hi = frequency_at(&bode, x + w);
    assert!((lo / (0.05 / 1.2) - 1.0).abs() < 0.01, "{lo}");
    assert!((hi / (2.05 * 1.2) - 1.0).abs() < 0.01, "{hi}");
    // Phase labels on multiples of 45°, none with a trailing ".0".
    for label in tick_labels(&bode, "y") {
        assert!(!label.ends_with(".0"), "{label}");
    }
    let phase: Vec<f64> = bode
        .boxes_of("tick y")
        .iter()
        .filter_map(|b| b.text.replace('\u{2212}', "-").parse::<f64>().ok())
        .filter(|v| v.abs() >= 45.0 && v.fract() == 0.0 && *v as i64 % 45 == 0)
        .collect();
    assert!(phase.len() >= 2, "{:?}", tick_labels(&bode, "y"));
    assert_no_collisions(&bode, "bode.svg");
    // The fit band is shaded in each of the three panels, from 0.05 to 2.05 Hz.
    let bands: Vec<_> = bode.rects.iter().filter(|r| r.0 == "fit-band").collect();
    assert_eq!(bands.len(), 3);
    assert!((frequency_at(&bode, bands[0].1) / 0.05 - 1.0).abs() < 0.01);
    assert!((frequency_at(&bode, bands[0].1 + bands[0].3) / 2.05 - 1.0).abs() < 0.01);
    // 21 points in range, one marker each in three panels; bars in gain and phase.
    assert_eq!(bode.circles, 3 * 21);
    assert_eq!(count(&bode, BAND), 2 * 21);
    assert_eq!(count(&bode, MEASURED), 3);
    assert_eq!(count(&bode, FITTED), 2);
    assert!(bode.polylines.iter().any(|(s, n)| s == FITTED && *n == 240));
    // Parameters with the SEM's precision; the SEM named.
    assert!(
        bode.texts
            .iter()
            .any(|t| t == "ic model, value ± SEM (eq. 7):"),
        "{:?}",
        bode.texts
    );
    for start in ["Kp = ", "Wp = ", "tau_d = ", "VAF = "] {
        assert!(
            bode.texts.iter().any(|t| t.starts_with(start)),
            "{start}: {:?}",
            bode.texts
        );
    }
    let fit: serde_json::Value = {
        swayid(
            &dir,
            &["fit", "rec.json", "--f-max", "2.5", "--format", "json"],
        );
        let out = swayid(
            &dir,
            &["fit", "rec.json", "--f-max", "2.5", "--format", "json"],
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let kp = &fit["parameters"]["Kp"];
    let (value, sem) = (kp["value"].as_f64().unwrap(), kp["sem"].as_f64().unwrap());
    // Two significant figures of the SEM set the decimals of both.
    let place = 10f64.powi(sem.log10().floor() as i32 - 1);
    let line = bode.texts.iter().find(|t| t.starts_with("Kp = ")).unwrap();
    let numbers: Vec<f64> = line
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .filter_map(|s| s.parse().ok())
        .collect();
    assert!(
        (numbers[0] - (value / place).round() * place).abs() < place * 1e-6,
        "{line} vs {value}"
    );
    assert!(
        (numbers[1] - (sem / place).round() * place).abs() < place * 1e-6,
        "{line} vs {sem}"
    );

    // A plain FRF with --f-max: up to 2.5 Hz, no model, no fit band.
    let frf = read_svg(&dir.join("frf.svg"));
    assert_eq!(frf.circles, 3 * 25);
    assert_eq!(count(&frf, FITTED), 0);
    assert!(!frf.rects.iter().any(|r| r.0 == "fit-band"));
    assert!(!frf.texts.iter().any(|t| t.starts_with("Kp = ")));
    assert_no_collisions(&frf, "frf.svg");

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
    assert_eq!(tick_labels(&ts, "x"), ["0", "5", "10", "15"]);
    assert_no_collisions(&ts, "ts.svg");
    // One 20 s cycle at 100 Hz: 2000 samples in each of stimulus, measured and model.
    for colour in ["#5A5A5A", MEASURED, FITTED] {
        assert!(
            ts.polylines.iter().any(|(s, n)| s == colour && *n == 2000),
            "{colour}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn labels_do_not_collide_at_small_sizes_and_fonts() {
    let dir = scratch_dir("plot-small");
    simulated(&dir, "rec.json", "8");
    let fit = swayid(&dir, &["fit", "rec.json", "--format", "json"]);
    std::fs::write(dir.join("fit.json"), &fit.stdout).unwrap();
    let frf = swayid(&dir, &["frf", "rec.json", "--format", "json"]);
    std::fs::write(dir.join("frf.json"), &frf.stdout).unwrap();
    for (size, font) in [
        ("960x720", "10"),
        ("480x360", "8"),
        ("90x60mm", "7"),
        ("640x480", "14"),
    ] {
        swayid(
            &dir,
            &[
                "plot",
                "frf.json",
                "fit.json",
                "--out",
                "f.svg",
                "--size",
                size,
                "--font-size",
                font,
            ],
        );
        let svg = read_svg(&dir.join("f.svg"));
        assert_no_collisions(&svg, &format!("{size} at {font} pt"));
        assert!(
            tick_labels(&svg, "x").len() >= 2,
            "{size}: {:?}",
            tick_labels(&svg, "x")
        );
        // Every text stays on the page.
        for b in &svg.boxes {
            assert!(
                b.x0 >= -0.5 && b.x1 <= svg.width + 0.5,
                "{size}: {b:?} off the page"
            );
        }
    }
    // Up to Nyquist (50 Hz at 100 Hz) on request: the last label is 20 (or 50).
    swayid(
        &dir,
        &["plot", "frf.json", "--out", "all.svg", "--f-max", "all"],
    );
    let all = read_svg(&dir.join("all.svg"));
    let labels = tick_labels(&all, "x");
    assert!(
        labels.last().is_some_and(|l| l == "20" || l == "50"),
        "{labels:?}"
    );
    assert_no_collisions(&all, "all");
    // The overlay has a legend entry per file.
    let overlay = read_svg(&dir.join("f.svg"));
    assert!(overlay.texts.iter().any(|t| t == "frf.json"));
    assert!(overlay.texts.iter().any(|t| t == "fit.json (ic)"));

    // Bad figure flags name the flag.
    for (args, flag) in [
        (vec!["plot", "frf.json", "--out", "f.gif"], "--out"),
        (
            vec!["plot", "frf.json", "--out", "f.svg", "--size", "10x10"],
            "--size",
        ),
        (
            vec!["plot", "frf.json", "--out", "f.png", "--dpi", "5000"],
            "--dpi",
        ),
        (
            vec!["plot", "frf.json", "--out", "f.svg", "--font-size", "0"],
            "--font-size",
        ),
        (
            vec!["plot", "frf.json", "--out", "f.svg", "--f-max=-1"],
            "--f-max",
        ),
    ] {
        let out = run(&dir, &args, &[]);
        assert!(!out.status.success());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(flag), "{args:?}: {stderr}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn group_plots_draw_the_between_subject_spread_as_a_band() {
    let dir = scratch_dir("plot-group");
    for (name, seed) in [("a.json", "1"), ("b.json", "2"), ("c.json", "3")] {
        simulated(&dir, name, seed);
    }
    let group = swayid(
        &dir,
        &[
            "group", "a.json", "b.json", "c.json", "--label", "eo", "--plot", "sd.svg",
        ],
    );
    std::fs::write(dir.join("group.json"), &group.stdout).unwrap();
    let sd = read_svg(&dir.join("sd.svg"));
    // A band in the gain and in the phase panel, labelled.
    assert_eq!(sd.polygons.iter().filter(|c| *c == "spread").count(), 2);
    assert!(
        sd.texts
            .iter()
            .any(|t| t == "±1 SD between subjects (n = 3)"),
        "{:?}",
        sd.texts
    );
    swayid(
        &dir,
        &[
            "group", "a.json", "b.json", "c.json", "--label", "eo", "--plot", "ci.svg", "--spread",
            "ci95",
        ],
    );
    let ci = read_svg(&dir.join("ci.svg"));
    assert!(ci.texts.iter().any(|t| t == "95 % CI of the mean (n = 3)"));
    assert_no_collisions(&ci, "ci.svg");
    // `swayid plot` reads the group document and draws the same band.
    swayid(&dir, &["plot", "group.json", "--out", "g.svg"]);
    let g = read_svg(&dir.join("g.svg"));
    assert_eq!(g.polygons.iter().filter(|c| *c == "spread").count(), 2);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Width, height and RGBA pixels of a PNG.
fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgba);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn png_and_pdf_are_valid_files_of_the_asked_size_with_the_drawn_colours() {
    let dir = scratch_dir("plot-formats");
    simulated(&dir, "rec.json", "9");
    swayid(
        &dir,
        &["fit", "rec.json", "--plot", "bode.svg", "--size", "480x360"],
    );
    swayid(
        &dir,
        &[
            "fit", "rec.json", "--plot", "bode.png", "--size", "480x360", "--dpi", "192",
        ],
    );
    swayid(
        &dir,
        &[
            "fit",
            "rec.json",
            "--plot",
            "bode.pdf",
            "--size",
            "180x120mm",
        ],
    );
    let svg = read_svg(&dir.join("bode.svg"));
    let (w, h, pixels) = decode_png(&std::fs::read(dir.join("bode.png")).unwrap());
    // 480×360 px at 192 dpi: twice the pixels per px of 96 dpi.
    assert_eq!((w, h), (960, 720));
    let pixel = |x: f64, y: f64| {
        let (x, y) = ((x * 2.0).round() as usize, (y * 2.0).round() as usize);
        let i = (y * w as usize + x) * 4;
        [pixels[i], pixels[i + 1], pixels[i + 2]]
    };
    // Read the third (coherence) panel's frame from the SVG; its lower part
    // (γ² = 0.1) holds no data. Left of the fit band (0.05 Hz) it is white,
    // inside the band at 0.07 Hz (no grid line there) it is the band's grey.
    let frames: Vec<_> = svg.rects.iter().filter(|r| r.0 == "frame").collect();
    let (_, fx, fy, _, fh) = frames[2].clone();
    let y = fy + fh - 0.1 / 1.05 * fh;
    let x_band = |f: f64| {
        // Invert frequency_at: x for f.
        let centre = |t: &str| {
            let b = svg
                .boxes_of("tick x")
                .into_iter()
                .find(|b| b.text == t)
                .unwrap();
            (b.x0 + b.x1) / 2.0
        };
        let (a, b) = (centre("0.1"), centre("1"));
        a + (f / 0.1).log10() * (b - a)
    };
    let white = pixel((fx + x_band(0.05)) / 2.0, y);
    assert_eq!(white, [255, 255, 255]);
    let shade = pixel(x_band(0.07), y);
    assert_eq!(shade, [0xF0, 0xF0, 0xF0]);
    // The frame's left edge is black (1 px line at 2× is 2 px wide).
    let edge = pixel(fx, fy + fh / 2.0);
    assert!(edge.iter().all(|c| *c < 90), "{edge:?}");

    let pdf = std::fs::read(dir.join("bode.pdf")).unwrap();
    assert!(pdf.starts_with(b"%PDF-"));
    assert!(pdf.ends_with(b"%%EOF") || pdf.ends_with(b"%%EOF\n"));
    // 180 × 120 mm = 510.24 × 340.16 pt.
    let text = String::from_utf8_lossy(&pdf);
    let media = text.split("/MediaBox [").nth(1).unwrap();
    let numbers: Vec<f64> = media
        .split(']')
        .next()
        .unwrap()
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    assert!((numbers[2] - 510.236).abs() < 0.1, "{numbers:?}");
    assert!((numbers[3] - 340.157).abs() < 0.1, "{numbers:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
