//! Golden outputs: what every CLI subcommand writes for the fixtures and for
//! seeded simulated recordings at 100 Hz and 1 kHz, and what the service
//! answers to the README's HTTP tour (read from the README itself, see
//! `readme.rs`) on a fresh database, compared byte for byte with the files
//! committed under `tests/golden/`.
//!
//! These files are the proof that a refactoring changed nothing. They are
//! regenerated only on purpose, with the reason in the commit:
//!
//! ```sh
//! SWAYID_BLESS=1 cargo test -p swayid --test tests golden
//! ```
//!
//! Outputs larger than [`INLINE_LIMIT`] are kept as their SHA-256 digest and
//! length (a changed byte still fails the comparison) so that the repository
//! does not carry megabytes of samples.

use crate::common::cli::{package_root, run_ok, scratch_dir, simulate_noisy_subject};
use crate::readme::{placeholders_from, substitute, CurlBody, CurlRequest};
use crate::serve_binary::ServeProcess;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

const INLINE_LIMIT: usize = 64 * 1024;

fn golden_dir() -> PathBuf {
    package_root().join("tests/golden")
}

fn blessing() -> bool {
    std::env::var_os("SWAYID_BLESS").is_some_and(|v| v == "1")
}

/// The stored form of an output: itself, or its digest when large.
fn stored_form(bytes: &[u8]) -> Vec<u8> {
    if bytes.len() <= INLINE_LIMIT {
        return bytes.to_vec();
    }
    let digest = Sha256::digest(bytes);
    let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
    format!("sha256 {hex}\nbytes {}\n", bytes.len()).into_bytes()
}

/// Compares `bytes` with the golden file `name` (or writes it when blessing)
/// and returns a description of the mismatch, if any.
fn compare(name: &str, bytes: &[u8]) -> Option<String> {
    let path = golden_dir().join(name);
    let actual = stored_form(bytes);
    if blessing() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &actual).unwrap();
        return None;
    }
    match std::fs::read(&path) {
        Ok(expected) if expected == actual => None,
        Ok(expected) => Some(format!(
            "{name}: differs from the golden file ({} bytes stored, {} now){}",
            expected.len(),
            actual.len(),
            first_difference(&expected, &actual)
        )),
        Err(e) => Some(format!(
            "{name}: no golden file ({e}); bless with SWAYID_BLESS=1"
        )),
    }
}

fn first_difference(expected: &[u8], actual: &[u8]) -> String {
    let expected = String::from_utf8_lossy(expected);
    let actual = String::from_utf8_lossy(actual);
    for (k, (e, a)) in expected.lines().zip(actual.lines()).enumerate() {
        if e != a {
            let cut = |s: &str| s.chars().take(300).collect::<String>();
            return format!(
                "; first at line {}:\n  was: {}\n  now: {}",
                k + 1,
                cut(e),
                cut(a)
            );
        }
    }
    String::new()
}

fn assert_all_match(mismatches: Vec<String>) {
    assert!(
        mismatches.is_empty(),
        "{} golden outputs differ (regenerate on purpose with SWAYID_BLESS=1):\n{}",
        mismatches.len(),
        mismatches.join("\n")
    );
}

/// One CLI invocation and the golden file its stdout is compared with;
/// `files` are further files it writes (plots, batch results).
struct CliCase {
    golden: &'static str,
    args: &'static [&'static str],
    files: &'static [&'static str],
}

const SIMULATE_100: &[&str] = &[
    "simulate",
    "--preset",
    "prts-80",
    "--cycles",
    "6",
    "--sample-rate",
    "100",
    "--amplitude-pp",
    "1",
    "--mass",
    "75",
    "--height",
    "1.8",
    "--param",
    "Kp=950",
    "--noise-torque",
    "2",
    "--seed",
    "1",
];

const SIMULATE_1K: &[&str] = &[
    "simulate",
    "--preset",
    "prts-80",
    "--cycles",
    "3",
    "--sample-rate",
    "1000",
    "--amplitude-pp",
    "1",
    "--mass",
    "70",
    "--height",
    "1.75",
    "--noise-torque",
    "2",
    "--noise-sensor",
    "0.01",
    "--seed",
    "7",
];

fn cli_cases() -> Vec<CliCase> {
    vec![
        CliCase {
            golden: "cli/prts_80_100hz.csv",
            args: &[
                "prts",
                "--preset",
                "prts-80",
                "--sample-rate",
                "100",
                "--amplitude-pp",
                "1",
                "--cycles",
                "2",
            ],
            files: &[],
        },
        CliCase {
            golden: "cli/prts_order4_1khz.json",
            args: &[
                "prts",
                "--order",
                "4",
                "--state-duration",
                "0.25",
                "--feedback",
                "0,0,-1,1",
                "--seed",
                "0,0,0,1",
                "--sample-rate",
                "1000",
                "--amplitude-pp",
                "0.5",
                "--format",
                "json",
            ],
            files: &[],
        },
        CliCase {
            golden: "cli/prts_242_20hz.json",
            args: &[
                "prts",
                "--preset",
                "prts-242",
                "--sample-rate",
                "20",
                "--amplitude-pp",
                "2",
                "--format",
                "json",
            ],
            files: &[],
        },
        CliCase {
            golden: "cli/frf_fixture_prts80_20hz.csv",
            args: &[
                "frf",
                "FIXTURES/prts80_20hz_3cycles.csv",
                "--stimulus-column",
                "position",
                "--response-column",
                "velocity",
                "--cycle-samples",
                "400",
                "--format",
                "csv",
            ],
            files: &[],
        },
        CliCase {
            golden: "cli/frf_fixture_hand_example.json",
            args: &["frf", "FIXTURES/hand_example.json", "--format", "json"],
            files: &[],
        },
        CliCase {
            golden: "cli/frf_100hz.csv",
            args: &[
                "frf",
                "trial100.csv",
                "--cycle-samples",
                "2000",
                "--format",
                "csv",
            ],
            files: &[],
        },
        CliCase {
            golden: "cli/frf_100hz_peterka.csv",
            args: &[
                "frf",
                "trial100.csv",
                "--cycle-samples",
                "2000",
                "--binning",
                "peterka",
                "--format",
                "csv",
                "--plot",
                "frf_100hz_peterka.svg",
            ],
            files: &["frf_100hz_peterka.svg"],
        },
        CliCase {
            golden: "cli/frf_100hz_log.json",
            args: &[
                "frf",
                "trial100.json",
                "--binning",
                "log",
                "--format",
                "json",
            ],
            files: &[],
        },
        CliCase {
            golden: "cli/fit_100hz.json",
            args: &[
                "fit",
                "trial100.csv",
                "--cycle-samples",
                "2000",
                "--mass",
                "75",
                "--height",
                "1.8",
                "--format",
                "json",
                "--plot",
                "fit_100hz_bode.svg",
                "--timeseries-plot",
                "fit_100hz_timeseries.svg",
            ],
            files: &["fit_100hz_bode.svg", "fit_100hz_timeseries.svg"],
        },
        CliCase {
            golden: "cli/fit_100hz.table",
            args: &[
                "fit",
                "trial100.csv",
                "--cycle-samples",
                "2000",
                "--mass",
                "75",
                "--height",
                "1.8",
                "--format",
                "table",
            ],
            files: &[],
        },
        CliCase {
            golden: "cli/fit_100hz_fixed_kf.json",
            args: &[
                "fit",
                "trial100.json",
                "--fix",
                "Kf=0",
                "--band",
                "0.05,1.5",
                "--starts",
                "4",
                "--format",
                "json",
            ],
            files: &[],
        },
        CliCase {
            golden: "cli/fit_100hz_passive.json",
            args: &[
                "fit",
                "trial100.json",
                "--model",
                "ic-passive",
                "--format",
                "json",
            ],
            files: &[],
        },
        CliCase {
            golden: "cli/frf_1khz.json",
            args: &[
                "frf",
                "trial1k.csv",
                "--sample-rate",
                "1000",
                "--cycle-samples",
                "20000",
                "--format",
                "json",
            ],
            files: &[],
        },
        CliCase {
            golden: "cli/fit_1khz.json",
            args: &[
                "fit",
                "trial1k.csv",
                "--sample-rate",
                "1000",
                "--cycle-samples",
                "20000",
                "--mass",
                "70",
                "--height",
                "1.75",
                "--format",
                "json",
            ],
            files: &[],
        },
        CliCase {
            golden: "cli/group.json",
            args: &[
                "group",
                "s01.csv",
                "s02.csv",
                "s03.csv",
                "--cycle-samples",
                "2000",
                "--label",
                "eo",
                "--fit",
                "--mass",
                "75",
                "--height",
                "1.8",
            ],
            files: &[],
        },
        CliCase {
            golden: "cli/compare_frfs.json",
            args: &[
                "compare-frfs",
                "--a",
                "s01.csv",
                "s02.csv",
                "--b",
                "s03.csv",
                "trial100.csv",
                "--cycle-samples",
                "2000",
                "--f-max",
                "2.05",
                "--permutations",
                "1000",
            ],
            files: &[],
        },
        CliCase {
            golden: "cli/frf_distance.json",
            args: &[
                "frf-distance",
                "trial100.csv",
                "--reference",
                "s01.csv",
                "s02.csv",
                "s03.csv",
                "--cycle-samples",
                "2000",
                "--f-max",
                "2.05",
            ],
            files: &[],
        },
    ]
}

/// The simulated recordings the CLI cases read: written by `swayid simulate`
/// with fixed seeds, and themselves golden.
fn write_inputs(dir: &Path) -> Vec<String> {
    let mut mismatches = Vec::new();
    let mut simulate = |golden: &str, file: &str, args: &[&str]| {
        let out = run_ok(dir, args, &[]);
        std::fs::write(dir.join(file), &out.stdout).unwrap();
        mismatches.extend(compare(golden, &out.stdout));
    };
    simulate("cli/simulate_100hz.csv", "trial100.csv", SIMULATE_100);
    let json: Vec<&str> = SIMULATE_100
        .iter()
        .copied()
        .chain(["--format", "json"])
        .collect();
    simulate("cli/simulate_100hz.json", "trial100.json", &json);
    simulate("cli/simulate_1khz.csv", "trial1k.csv", SIMULATE_1K);
    let passive = [
        "simulate",
        "--model",
        "ic-passive",
        "--cycles",
        "3",
        "--mass",
        "60",
        "--height",
        "1.6",
        "--seed",
        "3",
        "--noise-torque",
        "1",
        "--format",
        "json",
    ];
    simulate("cli/simulate_passive.json", "passive.json", &passive);
    for seed in ["1", "2", "3"] {
        let recording = simulate_noisy_subject(dir, seed, &[]);
        std::fs::write(dir.join(format!("s0{seed}.csv")), recording).unwrap();
    }
    mismatches
}

#[test]
fn cli_outputs_match_the_golden_files() {
    let dir = scratch_dir("golden-cli");
    let mut mismatches = write_inputs(&dir);
    let fixtures = package_root().join("fixtures");
    for case in cli_cases() {
        let args: Vec<String> = case
            .args
            .iter()
            .map(|a| a.replace("FIXTURES", &fixtures.to_string_lossy()))
            .collect();
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = run_ok(&dir, &args, &[]);
        mismatches.extend(compare(case.golden, &out.stdout));
        for file in case.files {
            let bytes = std::fs::read(dir.join(file)).unwrap();
            mismatches.extend(compare(&format!("cli/{file}"), &bytes));
        }
    }
    assert_all_match(mismatches);
}

#[test]
fn batch_outputs_match_the_golden_files() {
    let dir = scratch_dir("golden-batch");
    let study = dir.join("study");
    std::fs::create_dir_all(&study).unwrap();
    for seed in ["1", "2", "3", "4"] {
        let recording = simulate_noisy_subject(&dir, seed, &[]);
        std::fs::write(study.join(format!("s0{seed}.csv")), recording).unwrap();
    }
    std::fs::write(
        study.join("subjects.csv"),
        "file,mass_kg,height_m,condition\ns01.csv,75,1.8,eo\ns02.csv,72,1.78,eo\ns03.csv,75,1.8,ec\ns04.csv,80,1.85,ec\n",
    )
    .unwrap();
    std::fs::write(
        study.join("study.toml"),
        "subjects_csv = \"subjects.csv\"\ngroup_by = \"condition\"\nplots = true\n[defaults]\nf_max_hz = 2.5\n\
         [defaults.recording]\nprts = \"prts-80\"\n[defaults.fit]\nstarts = 6\n[files.\"s03.csv\"]\nmodel = \"ic\"\n",
    )
    .unwrap();
    run_ok(
        &dir,
        &["batch", "study", "--jobs", "2", "--out", "results"],
        &[],
    );
    let mut mismatches = Vec::new();
    let mut names: Vec<_> = std::fs::read_dir(dir.join("results"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    mismatches.extend(compare("batch/files.txt", names.join("\n").as_bytes()));
    for name in &names {
        let bytes = std::fs::read(dir.join("results").join(name)).unwrap();
        mismatches.extend(compare(&format!("batch/{name}"), &bytes));
    }
    assert_all_match(mismatches);
}

/// Replaces what differs between runs (ids, timestamps) by stable tokens:
/// the k-th distinct UUID becomes `<id-k>`, an RFC 3339 time `<time>`.
struct Normaliser {
    ids: Vec<String>,
}

impl Normaliser {
    fn apply(&mut self, text: &str) -> String {
        let chars: Vec<char> = text.chars().collect();
        let mut out = String::with_capacity(text.len());
        let mut k = 0;
        while k < chars.len() {
            if let Some(len) = uuid_at(&chars[k..]) {
                let id: String = chars[k..k + len].iter().collect();
                let n = match self.ids.iter().position(|s| *s == id) {
                    Some(n) => n,
                    None => {
                        self.ids.push(id);
                        self.ids.len() - 1
                    }
                };
                out.push_str(&format!("<id-{}>", n + 1));
                k += len;
            } else if let Some(len) = timestamp_at(&chars[k..]) {
                out.push_str("<time>");
                k += len;
            } else {
                out.push(chars[k]);
                k += 1;
            }
        }
        out
    }
}

fn uuid_at(s: &[char]) -> Option<usize> {
    const GROUPS: [usize; 5] = [8, 4, 4, 4, 12];
    let mut k = 0;
    for (g, len) in GROUPS.iter().enumerate() {
        for _ in 0..*len {
            if !s.get(k)?.is_ascii_hexdigit() {
                return None;
            }
            k += 1;
        }
        if g < 4 {
            if *s.get(k)? != '-' {
                return None;
            }
            k += 1;
        }
    }
    Some(k)
}

/// `YYYY-MM-DDTHH:MM:SS` followed by any fraction and zone up to the quote.
fn timestamp_at(s: &[char]) -> Option<usize> {
    let shape = "dddd-dd-ddTdd:dd:dd";
    for (k, c) in shape.chars().enumerate() {
        let x = *s.get(k)?;
        let ok = if c == 'd' { x.is_ascii_digit() } else { x == c };
        if !ok {
            return None;
        }
    }
    let mut k = shape.len();
    while let Some(x) = s.get(k) {
        if x.is_ascii_digit() || matches!(x, '.' | 'Z' | '+' | ':' | '-') {
            k += 1;
        } else {
            break;
        }
    }
    Some(k)
}

/// One request of the HTTP tour, the golden file of its answer (none for
/// PDF and PNG figures, checked by their signature instead) and the
/// placeholders its answer's `id` stands for in later requests.
struct HttpStep {
    golden: String,
    request: CurlRequest,
    defines: &'static [&'static str],
}

/// A request the README does not show, written as curl.
fn extra(golden: &str, command: &str, defines: &'static [&'static str]) -> HttpStep {
    HttpStep {
        golden: golden.to_string(),
        request: CurlRequest::parse(command),
        defines,
    }
}

/// The golden name of the README's `k`-th request: its number and path.
fn readme_golden(k: usize, request: &CurlRequest) -> String {
    let template = request.path.split('?').next().unwrap_or("");
    let slug: String = template
        .trim_start_matches('/')
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    format!(
        "http/readme_{:02}_{}_{slug}",
        k + 1,
        request.method.to_ascii_lowercase()
    )
}

/// The HTTP tour: one more simulated recording (the README's `ID3`), the
/// README's curl commands in order ([`crate::readme::http_tour`]), then
/// reads the README does not show (a recording, a group, lists, SVG
/// figures, a PRTS).
/// The README's array uploads send the CSV trial's stimulus and response
/// columns as they are: `trial.f64` (rows of little-endian float64) and
/// `trial.npy` (NumPy format 1.0, written here byte by byte from the format's
/// specification: magic, version, header length, the header dict padded with
/// spaces to a multiple of 64 bytes and ended by a newline, then the data).
fn write_array_files(dir: &Path, csv: &[u8]) {
    let text = std::str::from_utf8(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let stimulus = header.iter().position(|h| *h == "stimulus").unwrap();
    let response = header.iter().position(|h| *h == "response").unwrap();
    let mut data = Vec::new();
    let mut rows = 0;
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        for column in [stimulus, response] {
            let value: f64 = cells[column].parse().unwrap();
            data.extend_from_slice(&value.to_le_bytes());
        }
        rows += 1;
    }
    std::fs::write(dir.join("trial.f64"), &data).unwrap();
    let mut dict = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({rows}, 2), }}");
    while (10 + dict.len() + 1) % 64 != 0 {
        dict.push(' ');
    }
    dict.push('\n');
    let mut npy = b"\x93NUMPY\x01\x00".to_vec();
    npy.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    npy.extend_from_slice(dict.as_bytes());
    npy.extend_from_slice(&data);
    std::fs::write(dir.join("trial.npy"), npy).unwrap();
}

fn tour() -> Vec<HttpStep> {
    let json = "-H 'content-type: application/json'";
    let mut steps = vec![extra(
        "http/setup_simulation",
        &format!(
            r#"curl -s localhost:8080/v1/simulations {json} -d '{{"subject": {{"mass_kg": 70, "height_m": 1.7}}, "noise_torque_rms_nm": 2, "seed": 2, "store": true}}'"#
        ),
        &["ID3"],
    )];
    for (k, request) in crate::readme::http_tour().into_iter().enumerate() {
        steps.push(HttpStep {
            golden: readme_golden(k, &request),
            defines: placeholders_from(&request),
            request,
        });
    }
    for (golden, path) in [
        ("http/extra_recording", "/v1/recordings/ID"),
        ("http/extra_fit_bode", "/v1/fits/FIT_ID/bode.svg"),
        (
            "http/extra_fit_timeseries",
            "/v1/fits/FIT_ID/timeseries.svg",
        ),
        ("http/extra_group", "/v1/groups/GROUP_ID"),
        ("http/extra_group_frf", "/v1/groups/GROUP_ID/frf.svg"),
        ("http/extra_recordings", "/v1/recordings"),
        (
            "http/extra_prts",
            "/v1/prts?preset=prts-80&sample_rate_hz=20&amplitude_pp=1&cycles=1",
        ),
    ] {
        steps.push(extra(
            golden,
            &format!("curl -s 'localhost:8080{path}'"),
            &[],
        ));
    }
    steps
}

/// The golden file's extension for a media type; None for binary figures.
fn extension(content_type: &str) -> Option<&'static str> {
    match content_type.split(';').next().unwrap_or("").trim() {
        "application/json" | "application/problem+json" => Some("json"),
        "text/csv" => Some("csv"),
        "image/svg+xml" => Some("svg"),
        _ => None,
    }
}

/// What a README answer must show besides a 2xx status: the fits fit (the
/// README's simulated trial and the group are fitted with VAF above 90 %
/// and a stable optimum), a simulation answers with its summary only,
/// figures are what their extension says.
fn check_answer(request: &CurlRequest, content_type: &str, body: &[u8]) {
    let what = &request.command;
    let template = request.path.split('?').next().unwrap_or("");
    let json = || -> serde_json::Value {
        serde_json::from_slice(body).unwrap_or_else(|e| panic!("{what}: {e}"))
    };
    if request.method == "POST" && template.ends_with("/fits") {
        let fit = json();
        for vaf in ["vaf_pct", "vaf_measured_pct"] {
            let value = fit[vaf].as_f64().unwrap_or(f64::NAN);
            assert!(value > 90.0, "{what}: {vaf} {value}");
        }
        assert_eq!(fit["stable"], true, "{what}");
    }
    if template == "/v1/simulations" {
        let answer = json();
        assert!(answer.get("recording").is_none(), "{what}");
        assert!(
            answer["summary"]["cycles_analysed"].as_u64() >= Some(1),
            "{what}"
        );
    }
    if request.header("accept") == Some("text/csv") {
        assert!(
            content_type.starts_with("text/csv"),
            "{what}: {content_type}"
        );
    }
    let signature: &[u8] = match template.rsplit('.').next() {
        Some("pdf") => b"%PDF",
        Some("png") => b"\x89PNG",
        Some("svg") => b"<svg",
        _ => b"",
    };
    assert!(
        body.starts_with(signature),
        "{what}: not a {signature:?} file"
    );
}

#[tokio::test]
async fn http_tour_matches_the_golden_files() {
    let dir = scratch_dir("golden-http");
    // The CSV the README uploads is the CLI tour's trial.csv.
    let simulate = crate::readme::words(&crate::readme::command_of_simulate());
    assert_eq!(
        simulate[1..],
        *SIMULATE_100,
        "the README's simulate command"
    );
    let out = run_ok(&dir, SIMULATE_100, &[]);
    std::fs::write(dir.join("trial.csv"), &out.stdout).unwrap();
    write_array_files(&dir, &out.stdout);
    let server = ServeProcess::start(&dir.join("tour.db"));
    let client = reqwest::Client::new();
    let mut values: Vec<(String, String)> = Vec::new();
    let mut normaliser = Normaliser { ids: Vec::new() };
    let mut mismatches = Vec::new();
    for step in tour() {
        let request = &step.request;
        let url = server.url(&substitute(&request.path, &values));
        let mut http = match request.method {
            "POST" => client.post(&url),
            _ => client.get(&url),
        };
        for (name, value) in &request.headers {
            http = http.header(name, value);
        }
        http = match &request.body {
            None => http,
            Some(CurlBody::Text(text)) => http.body(substitute(text, &values)),
            Some(CurlBody::File(file)) => http.body(std::fs::read(dir.join(file)).unwrap()),
        };
        let response = http.send().await.unwrap();
        let status = response.status().as_u16();
        let content_type = response
            .headers()
            .get("content-type")
            .map(|v| v.to_str().unwrap().to_string())
            .unwrap_or_default();
        let body = response.bytes().await.unwrap();
        assert!(
            (200..300).contains(&status),
            "{}: {status} {}",
            request.command,
            String::from_utf8_lossy(&body)
        );
        check_answer(request, &content_type, &body);
        if let Some(file) = &request.out {
            std::fs::write(dir.join(file), &body).unwrap();
        }
        if !step.defines.is_empty() {
            let value: serde_json::Value = serde_json::from_slice(&body).unwrap();
            let id = value["id"].as_str().unwrap().to_string();
            for name in step.defines {
                values.push((name.to_string(), id.clone()));
            }
        }
        if let Some(ext) = extension(&content_type) {
            let text = format!(
                "{status} {content_type}\n{}",
                normaliser.apply(&String::from_utf8_lossy(&body))
            );
            mismatches.extend(compare(&format!("{}.{ext}", step.golden), text.as_bytes()));
        }
    }
    drop(server);
    assert_all_match(mismatches);
}
