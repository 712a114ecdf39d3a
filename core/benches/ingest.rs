//! Benchmarks of reading a 2-minute 1 kHz trial (120 000 samples of a
//! stimulus and a response) in each input format: CSV (the reference path),
//! canonical JSON, a MATLAB level-5 struct of the COMTEST export's shape
//! (`data` matrix plus `columnlabels`), C3D, and raw little-endian float64
//! rows (the service's binary upload). The inputs are built in
//! memory; the C3D trial is the committed fixture (written by the
//! independent `c3d` package) with its frames repeated to the trial length,
//! which the format allows because frames are fixed-size records after the
//! parameter section.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use swayid_core::recording::{InputOptions, Recording, RecordingFormat};

/// 2 minutes at 1 kHz.
const SAMPLES: usize = 120_000;
const RATE_HZ: f64 = 1000.0;

/// A stimulus and a response with full-precision decimals (what exports
/// hold), so the text formats are not flattered by short numbers.
fn signals() -> (Vec<f64>, Vec<f64>) {
    (0..SAMPLES)
        .map(|k| {
            let t = k as f64 / RATE_HZ;
            (
                (2.1 * t).sin() * 1.7,
                (2.1 * t - 0.4).sin() * 0.9 + 1e-3 * t,
            )
        })
        .unzip()
}

fn csv_text(stimulus: &[f64], response: &[f64]) -> String {
    let mut text = String::from("time,stimulus,response\n");
    for (k, (s, r)) in stimulus.iter().zip(response).enumerate() {
        text.push_str(&format!("{},{s},{r}\n", k as f64 / RATE_HZ));
    }
    text
}

/// One MAT level-5 data element: tag, payload, padding to 8 bytes.
fn element(kind: u32, payload: &[u8]) -> Vec<u8> {
    let mut out = kind.to_le_bytes().to_vec();
    out.extend((payload.len() as u32).to_le_bytes());
    out.extend(payload);
    out.resize(out.len().div_ceil(8) * 8, 0);
    out
}

/// A miMATRIX element of `class` with `dims`, `name` and the given parts.
fn mat_matrix(class: u8, dims: &[i32], name: &str, parts: &[Vec<u8>]) -> Vec<u8> {
    const MI_INT8: u32 = 1;
    const MI_INT32: u32 = 5;
    const MI_UINT32: u32 = 6;
    const MI_MATRIX: u32 = 14;
    let mut payload = element(MI_UINT32, &[class, 0, 0, 0, 0, 0, 0, 0]);
    let dims: Vec<u8> = dims.iter().flat_map(|d| d.to_le_bytes()).collect();
    payload.extend(element(MI_INT32, &dims));
    payload.extend(element(MI_INT8, name.as_bytes()));
    for part in parts {
        payload.extend(part);
    }
    element(MI_MATRIX, &payload)
}

/// A MAT file holding `trial = struct('data', [time platform sway],
/// 'columnlabels', {{'time ', 'platform', 'sway'}})`, uncompressed.
fn mat_bytes(stimulus: &[f64], response: &[f64]) -> Vec<u8> {
    const MX_CELL: u8 = 1;
    const MX_STRUCT: u8 = 2;
    const MX_CHAR: u8 = 4;
    const MX_DOUBLE: u8 = 6;
    const MI_INT8: u32 = 1;
    const MI_UINT16: u32 = 4;
    const MI_INT32: u32 = 5;
    const MI_DOUBLE: u32 = 9;
    let mut header = format!("{:<116}", "MATLAB 5.0 MAT-file, swayid bench").into_bytes();
    header.extend([0u8; 8]);
    header.extend(0x0100u16.to_le_bytes());
    header.extend(b"IM");
    // Column-major: all times, then all stimulus values, then all responses.
    let time = (0..stimulus.len()).map(|k| k as f64 / RATE_HZ);
    let values: Vec<u8> = time
        .chain(stimulus.iter().copied())
        .chain(response.iter().copied())
        .flat_map(f64::to_le_bytes)
        .collect();
    let data = mat_matrix(
        MX_DOUBLE,
        &[stimulus.len() as i32, 3],
        "",
        &[element(MI_DOUBLE, &values)],
    );
    let label = |text: &str| {
        let chars: Vec<u8> = text.encode_utf16().flat_map(u16::to_le_bytes).collect();
        mat_matrix(
            MX_CHAR,
            &[1, text.len() as i32],
            "",
            &[element(MI_UINT16, &chars)],
        )
    };
    let labels = mat_matrix(
        MX_CELL,
        &[1, 3],
        "",
        &[label("time "), label("platform"), label("sway")],
    );
    let mut names = [0u8; 64];
    names[..4].copy_from_slice(b"data");
    names[32..44].copy_from_slice(b"columnlabels");
    let trial = mat_matrix(
        MX_STRUCT,
        &[1, 1],
        "trial",
        &[
            element(MI_INT32, &32i32.to_le_bytes()),
            element(MI_INT8, &names),
            data,
            labels,
        ],
    );
    header.extend(trial);
    header
}

/// The C3D fixture with its frames repeated to `frames` frames: the header's
/// last frame and the POINT:FRAMES parameter say the new count.
fn c3d_bytes(frames: u16) -> Vec<u8> {
    let path = format!("{}/../fixtures/c3d/trial.c3d", env!("CARGO_MANIFEST_DIR"));
    let fixture = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let word = |i: usize| u16::from_le_bytes([fixture[2 * i - 2], fixture[2 * i - 1]]);
    let (first, last, data_block) = (word(4), word(5), usize::from(word(9)));
    let start = (data_block - 1) * 512;
    let stored = usize::from(last - first + 1);
    let frame_bytes = (fixture.len() - start) / stored;
    let mut out = fixture[..start].to_vec();
    out[8..10].copy_from_slice(&(first + frames - 1).to_le_bytes());
    set_int16_parameter(&mut out[512..start], b"FRAMES", frames);
    set_int16_parameter(
        &mut out[512..start],
        b"ACTUAL_END_FIELD",
        first + frames - 1,
    );
    let data = &fixture[start..start + stored * frame_bytes];
    for _ in 0..usize::from(frames).div_ceil(stored) {
        out.extend(data);
    }
    out.truncate(start + usize::from(frames) * frame_bytes);
    out
}

/// Sets the first value of the int16 parameter `name` in a C3D parameter
/// section: a record is name length, group, name, offset (2 bytes), type
/// (2 = int16), number of dimensions, the dimensions, then the values.
fn set_int16_parameter(section: &mut [u8], name: &[u8], value: u16) {
    let at = (0..section.len() - name.len() - 2)
        .find(|&i| {
            usize::from(section[i]) == name.len() && &section[i + 2..i + 2 + name.len()] == name
        })
        .unwrap_or_else(|| panic!("the fixture has no {}", String::from_utf8_lossy(name)));
    let after = at + 2 + name.len();
    assert_eq!(section[after + 2], 2, "int16");
    let values = after + 4 + usize::from(section[after + 3]);
    section[values..values + 2].copy_from_slice(&value.to_le_bytes());
}

fn parse_formats(c: &mut Criterion) {
    let (stimulus, response) = signals();
    let csv = csv_text(&stimulus, &response);
    let json = serde_json::to_string(&Recording::new(RATE_HZ, stimulus.clone(), response.clone()))
        .unwrap();
    let mat = mat_bytes(&stimulus, &response);
    // Two analog samples per frame: 60 000 frames hold 120 000 samples.
    let c3d = c3d_bytes((SAMPLES / 2) as u16);
    let f64le: Vec<u8> = stimulus
        .iter()
        .zip(&response)
        .flat_map(|(s, r)| [*s, *r])
        .flat_map(f64::to_le_bytes)
        .collect();
    let columns = |stimulus: &str, response: &str| InputOptions {
        stimulus_column: Some(stimulus.into()),
        response_column: Some(response.into()),
        ..InputOptions::default()
    };
    let inputs = [
        (
            "csv",
            csv.as_bytes(),
            RecordingFormat::Csv,
            InputOptions::default(),
        ),
        (
            "json",
            json.as_bytes(),
            RecordingFormat::Json,
            InputOptions::default(),
        ),
        (
            "mat",
            &mat[..],
            RecordingFormat::Mat,
            InputOptions {
                variable: Some("trial".into()),
                ..columns("platform", "sway")
            },
        ),
        (
            "c3d",
            &c3d[..],
            RecordingFormat::C3d,
            columns("platform", "sway"),
        ),
        (
            "f64le",
            &f64le[..],
            RecordingFormat::F64le,
            InputOptions {
                columns: Some("stimulus,response".into()),
                sample_rate_hz: Some(RATE_HZ),
                ..InputOptions::default()
            },
        ),
    ];
    let mut group = c.benchmark_group("read 2 min at 1 kHz");
    for (name, bytes, format, options) in &inputs {
        // Every input gives the whole trial (so no format is timed on less).
        let recording = Recording::from_bytes(bytes, *format, options)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(recording.response.len(), SAMPLES, "{name}");
        group.bench_function(*name, |b| {
            b.iter(|| Recording::from_bytes(black_box(bytes), *format, options).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, parse_formats);
criterion_main!(benches);
