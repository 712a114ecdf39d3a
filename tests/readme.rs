//! Every example of the README, run: the shell commands of "A short tour of
//! the command line" against the built binary (here), and the curl commands
//! of "The HTTP service" against a real `swayid serve` on port 0 (in
//! `golden.rs`, whose HTTP tour is this one, its answers golden). The
//! README's `study.toml` block is the config the tour's batch example reads.
//! Not run: the set-up block (`cargo run -- serve`, `cargo test`: what runs
//! this test) and the Python block (`pip install`; python/tests runs the
//! Python API).
//!
//! What the tours need that the README leaves to the reader, and how the
//! test stands in for it:
//! - the commands run with `bash` in a scratch folder, `swayid` being the
//!   built binary (first on PATH); `examples/study/` is a copy of the
//!   repository's (make.sh writes into its own folder);
//! - `s01_frf.json`, `s01_fit.json` and `group.json` (the plot example's
//!   inputs) are `swayid frf`, `swayid fit` of the tour's `trial.csv` and
//!   `swayid group --fit` of it and the same simulation with seed 2, made
//!   just before the command that reads them;
//! - `study/` (the batch example's folder) holds the example study's four
//!   simulated recordings with their columns named `platform_deg` and
//!   `cog_deg` and its `subjects.csv`, and `study.toml` is the README's
//!   study config block;
//! - `lab.csv` (the convert example's input) is `trial.csv` as a lab
//!   exports it: two comment lines, header `time,platform_deg,cog_deg`, a
//!   units row `ms,deg,deg`, time in ms;
//! - curl: `localhost:8080` is the test server's address; `ID` is the
//!   recording the CSV upload stored (also `ID2`), `ID1` the simulated one,
//!   `ID3` one more simulated recording the test stores first (seed 2);
//!   `FIT_ID` (also `FIT1`) the recording's fit, `GROUP_ID` the group,
//!   `FIT2` the group's fit, `JOINT_FIT_ID` the joint fit. Requests are sent as curl would send them (POST
//!   with `-d`/`--data-binary`, `@file` read from the scratch folder, `>`
//!   writes the body to the file).

use crate::common::cli::{package_root, scratch_dir};
use std::path::Path;
use std::process::Command;

/// The README's text.
pub fn readme() -> String {
    std::fs::read_to_string(package_root().join("README.md")).unwrap()
}

/// The fenced code blocks in language `lang` of the section under
/// `heading` (up to the next heading of the same or a higher level).
pub fn blocks_under(text: &str, heading: &str, lang: &str) -> Vec<String> {
    let level = heading.chars().take_while(|c| *c == '#').count();
    let mut blocks = Vec::new();
    let mut inside_section = false;
    let mut block: Option<String> = None;
    for line in text.lines() {
        if let Some(current) = &mut block {
            if line.trim_end() == "```" {
                blocks.push(std::mem::take(current));
                block = None;
            } else {
                current.push_str(line);
                current.push('\n');
            }
            continue;
        }
        if line.starts_with('#') {
            let this_level = line.chars().take_while(|c| *c == '#').count();
            if line.trim_end() == heading {
                inside_section = true;
            } else if this_level <= level {
                inside_section = false;
            }
        } else if inside_section && line.trim_end() == format!("```{lang}") {
            block = Some(String::new());
        }
    }
    blocks
}

/// The commands of a shell block: lines ending in `\` joined to the next,
/// comments and blank lines dropped.
pub fn commands(block: &str) -> Vec<String> {
    let mut commands = Vec::new();
    let mut current = String::new();
    for line in block.lines() {
        let line = line.trim();
        if current.is_empty() && (line.is_empty() || line.starts_with('#')) {
            continue;
        }
        match line.strip_suffix('\\') {
            Some(head) => {
                current.push_str(head.trim_end());
                current.push(' ');
            }
            None => {
                current.push_str(line);
                commands.push(std::mem::take(&mut current));
            }
        }
    }
    assert!(
        current.is_empty(),
        "a block ends in a continuation: {current}"
    );
    commands
}

/// The words of a command as the shell splits them (single and double
/// quotes, no expansion; the README's commands need no more).
pub fn words(command: &str) -> Vec<String> {
    let mut words = Vec::new();
    let mut word: Option<String> = None;
    let mut chars = command.chars();
    while let Some(c) = chars.next() {
        match c {
            '\'' | '"' => {
                let w = word.get_or_insert_with(String::new);
                for q in chars.by_ref() {
                    if q == c {
                        break;
                    }
                    w.push(q);
                }
            }
            c if c.is_whitespace() => words.extend(word.take()),
            c => word.get_or_insert_with(String::new).push(c),
        }
    }
    words.extend(word);
    words
}

/// The README's command-line tour.
pub fn cli_tour() -> Vec<String> {
    let blocks = blocks_under(&readme(), "## A short tour of the command line", "sh");
    assert_eq!(blocks.len(), 1, "the CLI tour is one sh block");
    commands(&blocks[0])
}

/// The README's study config block.
pub fn study_config() -> String {
    let blocks = blocks_under(&readme(), "### The study config (`study.toml`)", "toml");
    assert_eq!(blocks.len(), 1, "the study config is one toml block");
    blocks[0].clone()
}

/// A request body as curl sends it.
#[derive(Debug, Clone)]
pub enum CurlBody {
    Text(String),
    /// `@file`, relative to the working folder.
    File(String),
}

/// One curl command of the README, as the request curl makes.
#[derive(Debug, Clone)]
pub struct CurlRequest {
    /// The command as written.
    pub command: String,
    pub method: &'static str,
    /// Path and query, after `localhost:8080`.
    pub path: String,
    pub headers: Vec<(String, String)>,
    pub body: Option<CurlBody>,
    /// `> file`: where the answer goes.
    pub out: Option<String>,
}

impl CurlRequest {
    /// Reads a curl command; an option this reader does not know fails the
    /// test (so the README cannot use one unnoticed).
    pub fn parse(command: &str) -> CurlRequest {
        let words = words(command);
        assert_eq!(words[0], "curl", "{command}");
        let mut request = CurlRequest {
            command: command.to_string(),
            method: "GET",
            path: String::new(),
            headers: Vec::new(),
            body: None,
            out: None,
        };
        let mut rest = words[1..].iter();
        while let Some(word) = rest.next() {
            let mut value = || {
                rest.next()
                    .unwrap_or_else(|| panic!("{command}: {word} needs a value"))
                    .clone()
            };
            match word.as_str() {
                "-s" => {}
                "-H" => {
                    let header = value();
                    let (name, v) = header.split_once(':').expect("-H 'name: value'");
                    request
                        .headers
                        .push((name.trim().to_ascii_lowercase(), v.trim().to_string()));
                }
                "-d" | "--data-binary" => {
                    let data = value();
                    request.method = "POST";
                    request.body = Some(match data.strip_prefix('@') {
                        Some(file) => CurlBody::File(file.to_string()),
                        None => CurlBody::Text(data),
                    });
                }
                ">" => request.out = Some(value()),
                url if url.starts_with("localhost:8080/") => {
                    request.path = url["localhost:8080".len()..].to_string();
                }
                other => panic!("{command}: curl option {other:?} is not translated by this test"),
            }
        }
        assert!(!request.path.is_empty(), "{command}: no localhost:8080 URL");
        // curl's default body type for -d, when no content-type is given.
        if request.body.is_some() && request.header("content-type").is_none() {
            request.headers.push((
                "content-type".into(),
                "application/x-www-form-urlencoded".into(),
            ));
        }
        request
    }

    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }
}

/// The README's HTTP tour.
pub fn http_tour() -> Vec<CurlRequest> {
    let blocks = blocks_under(&readme(), "## The HTTP service", "sh");
    assert_eq!(blocks.len(), 1, "the HTTP tour is one sh block");
    commands(&blocks[0])
        .iter()
        .map(|c| CurlRequest::parse(c))
        .collect()
}

/// `text` with each placeholder (a whole run of `A–Z 0–9 _`, such as `ID`
/// or `FIT_ID`) replaced by its value.
pub fn substitute(text: &str, values: &[(String, String)]) -> String {
    let mut out = String::new();
    let mut run = String::new();
    let flush = |run: &mut String, out: &mut String| {
        match values.iter().find(|(name, _)| name == run) {
            Some((_, value)) => out.push_str(value),
            None => out.push_str(run),
        }
        run.clear();
    };
    for c in text.chars() {
        if c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_' {
            run.push(c);
        } else {
            flush(&mut run, &mut out);
            out.push(c);
        }
    }
    flush(&mut run, &mut out);
    out
}

/// The placeholders an answer to `request` defines (see the module's
/// documentation).
pub fn placeholders_from(request: &CurlRequest) -> &'static [&'static str] {
    let template = request.path.split('?').next().unwrap_or("");
    match (request.method, template) {
        ("POST", "/v1/simulations") => &["ID1"],
        ("POST", "/v1/recordings") => &["ID", "ID2"],
        ("POST", "/v1/groups") => &["GROUP_ID"],
        ("POST", "/v1/joint-fits") => &["JOINT_FIT_ID"],
        ("POST", t) if t.starts_with("/v1/recordings/") && t.ends_with("/fits") => {
            &["FIT_ID", "FIT1"]
        }
        ("POST", t) if t.starts_with("/v1/groups/") && t.ends_with("/fits") => &["FIT2"],
        _ => &[],
    }
}

/// The tour's `swayid simulate … > trial.csv`, without its redirection.
pub fn command_of_simulate() -> String {
    let tour = cli_tour();
    let command = tour
        .iter()
        .find(|c| c.starts_with("swayid simulate") && c.ends_with("> trial.csv"))
        .expect("the CLI tour simulates trial.csv");
    command
        .trim_end_matches("> trial.csv")
        .trim_end()
        .to_string()
}

/// Runs one tour command with bash in `dir`, `swayid` being the built binary.
fn bash(dir: &Path, command: &str) -> std::process::Output {
    let bin = Path::new(env!("CARGO_BIN_EXE_swayid")).parent().unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    Command::new("bash")
        .args(["-e", "-o", "pipefail", "-c", command])
        .current_dir(dir)
        .env("PATH", path)
        .env_remove("SWAYID")
        .output()
        .unwrap()
}

fn bash_ok(dir: &Path, command: &str) -> std::process::Output {
    let out = bash(dir, command);
    assert!(
        out.status.success(),
        "{command}: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Makes the files the tour's commands read but no earlier command writes
/// (see the module's documentation), just before `command` needs them.
fn prepare_inputs(dir: &Path, command: &str) {
    let words = words(command);
    let reads = |name: &str| words.iter().any(|w| w == name) && !dir.join(name).exists();
    let fit_flags = "--cycle-samples 2000 --mass 75 --height 1.8";
    for (file, make) in [
        (
            "s01_frf.json",
            "swayid frf trial.csv --cycle-samples 2000 --format json > s01_frf.json".to_string(),
        ),
        (
            "s01_fit.json",
            format!("swayid fit trial.csv {fit_flags} --format json > s01_fit.json"),
        ),
        (
            "group.json",
            format!(
                "{} > trial_s02.csv && swayid group trial.csv trial_s02.csv {fit_flags} --fit --label eo > group.json",
                command_of_simulate().replace("--seed 1", "--seed 2")
            ),
        ),
    ] {
        if reads(file) {
            bash_ok(dir, &make);
        }
    }
    // The joint fit's four amplitudes: the tour's subject with Wp falling
    // as the tilt grows (0.95, 0.9, 0.8, 0.7 at 0.5°, 1°, 2°, 4°).
    for (file, amplitude, wp) in [
        ("s01_05.csv", 0.5, 0.95),
        ("s01_1.csv", 1.0, 0.9),
        ("s01_2.csv", 2.0, 0.8),
        ("s01_4.csv", 4.0, 0.7),
    ] {
        if reads(file) {
            let simulate = command_of_simulate()
                .replace("--amplitude-pp 1", &format!("--amplitude-pp {amplitude}"))
                .replace("--param Kp=950", &format!("--param Kp=950 --param Wp={wp}"));
            bash_ok(dir, &format!("{simulate} > {file}"));
        }
    }
    if reads("study.toml") {
        std::fs::write(dir.join("study.toml"), study_config()).unwrap();
    }
    if reads("study/") && !dir.join("study").exists() {
        let made = dir.join("made");
        copy_example_study(&made);
        bash_ok(dir, "bash made/make.sh");
        std::fs::create_dir_all(dir.join("study")).unwrap();
        std::fs::copy(made.join("subjects.csv"), dir.join("study/subjects.csv")).unwrap();
        for name in ["s01_eo.csv", "s02_eo.csv", "s01_ec.csv", "s02_ec.csv"] {
            let text = std::fs::read_to_string(made.join(name)).unwrap();
            let (header, rest) = text.split_once('\n').unwrap();
            assert_eq!(header, "time,stimulus,response");
            let renamed = format!("time,platform_deg,cog_deg\n{rest}");
            std::fs::write(dir.join("study").join(name), renamed).unwrap();
        }
    }
    if reads("lab.csv") {
        let trial = std::fs::read_to_string(dir.join("trial.csv")).unwrap();
        let mut lab = String::from("# exported by the lab's force plate software\n# subject s01\n");
        lab.push_str("time,platform_deg,cog_deg\nms,deg,deg\n");
        for line in trial.lines().skip(1) {
            let mut cells = line.split(',');
            let t: f64 = cells.next().unwrap().parse().unwrap();
            let rest: Vec<&str> = cells.collect();
            // Whole milliseconds, as lab software writes them.
            lab.push_str(&format!("{},{}\n", (1000.0 * t).round(), rest.join(",")));
        }
        std::fs::write(dir.join("lab.csv"), lab).unwrap();
    }
}

fn copy_example_study(to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    let example = package_root().join("examples/study");
    for file in ["make.sh", "study.toml", "subjects.csv"] {
        std::fs::copy(example.join(file), to.join(file)).unwrap();
    }
}

/// The CSV rows of a file (header first), split at commas.
fn rows(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// The column `name` of a CSV table's rows, parsed.
fn column(rows: &[Vec<String>], name: &str) -> Vec<f64> {
    let k = rows[0].iter().position(|h| h == name).unwrap();
    rows[1..].iter().map(|r| r[k].parse().unwrap()).collect()
}

fn magic(path: &Path, prefix: &[u8]) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        bytes.starts_with(prefix),
        "{} is not a {prefix:?} file",
        path.display()
    );
}

#[test]
fn the_command_line_tour_runs_as_written() {
    let dir = scratch_dir("readme-cli");
    copy_example_study(&dir.join("examples/study"));
    let tour = cli_tour();
    assert!(tour.len() >= 10, "{tour:#?}");
    for command in &tour {
        prepare_inputs(&dir, command);
        let out = bash_ok(&dir, command);
        let stdout = String::from_utf8_lossy(&out.stdout);
        let args = words(command);
        let has = |flag: &str| args.iter().any(|a| a == flag);
        // The subcommand of the (last) swayid in the command line.
        let at = args.iter().rposition(|w| w == "swayid").unwrap();
        match (args[at + 1].as_str(), args.get(at + 2).map(String::as_str)) {
            ("prts", Some("--preset")) => {
                // 6 cycles of 20 s at 100 Hz; 1 degree peak to peak.
                let table = rows(&dir.join("prts.csv"));
                assert_eq!(table[0], ["time", "velocity", "position"]);
                assert!(table.len() > 12_000, "{} rows", table.len());
                let position = column(&table, "position");
                let max = position.iter().copied().fold(f64::MIN, f64::max);
                let min = position.iter().copied().fold(f64::MAX, f64::min);
                assert!((max - min - 1.0).abs() < 1e-9, "{min}..{max}");
            }
            ("prts", _) => {
                // Order 4: 3⁴ − 1 = 80 states of 0.25 s.
                // 0.25 s states at 1 kHz: 250 samples each, 20 000 a period.
                let document: serde_json::Value = serde_json::from_str(&stdout).unwrap();
                assert_eq!(document["states_in_period"], 80, "{stdout}");
                assert_eq!(document["cycle_samples"], 20_000);
            }
            ("simulate", _) if has("--visual-design") => {
                // Both stimuli and the sway, 6 cycles of 20 s at 100 Hz; the
                // visual multisine 4° peak to peak.
                let table = rows(&dir.join("dual.csv"));
                assert_eq!(
                    table[0],
                    ["time", "stimulus", "stimulus_visual", "response"]
                );
                assert_eq!(table.len(), 1 + 12_000);
                let visual = column(&table, "stimulus_visual");
                let max = visual.iter().copied().fold(f64::MIN, f64::max);
                let min = visual.iter().copied().fold(f64::MAX, f64::min);
                assert!((max - min - 4.0).abs() < 1e-9, "{min}..{max}");
            }
            ("fit", _) if has("ic-dual") => {
                // The simulated Kp = 950 N·m/rad and visual weight Wv = 0.2.
                let table: Vec<Vec<&str>> =
                    stdout.lines().map(|l| l.split(',').collect()).collect();
                let value = |id: &str| -> f64 {
                    let row = table.iter().find(|r| r[0] == id).unwrap();
                    row[1].parse().unwrap()
                };
                assert!((value("Kp") - 950.0).abs() < 95.0, "Kp {}", value("Kp"));
                assert!((value("Wv") - 0.2).abs() < 0.02, "Wv {}", value("Wv"));
            }
            ("simulate", _) => {
                let table = rows(&dir.join("trial.csv"));
                assert_eq!(table[0], ["time", "stimulus", "response"]);
                assert_eq!(table.len(), 1 + 12_000);
            }
            ("frf", _) => {
                // Peterka's binning of the odd harmonics below Nyquist.
                let table: Vec<Vec<String>> = stdout
                    .lines()
                    .map(|l| l.split(',').map(str::to_string).collect())
                    .collect();
                assert_eq!(table[0][0], "f_hz");
                let gain = column(&table, "gain");
                assert!(gain.len() > 5 && gain.iter().all(|g| g.is_finite() && *g > 0.0));
                crate::common::svg::Svg::parse(
                    &std::fs::read_to_string(dir.join("frf.svg")).unwrap(),
                );
            }
            ("fit", _) if has("table") => {
                let vaf: f64 = stdout
                    .lines()
                    .find_map(|l| l.strip_prefix("VAF = "))
                    .and_then(|v| v.trim_end_matches(" %").parse().ok())
                    .unwrap_or_else(|| panic!("no VAF line: {stdout}"));
                assert!(vaf > 90.0, "VAF {vaf} %");
                magic(&dir.join("bode.pdf"), b"%PDF");
                magic(&dir.join("vaf.png"), b"\x89PNG");
            }
            ("fit", _) => {
                // The parameter table; the simulation's Kp = 950 N·m/rad.
                let table: Vec<Vec<&str>> =
                    stdout.lines().map(|l| l.split(',').collect()).collect();
                assert_eq!(
                    table[0].join(","),
                    "id,value,unit,sem,sem_residual,rel_sem,at_bound,fixed"
                );
                let kp = table.iter().find(|r| r[0] == "Kp").unwrap();
                let value: f64 = kp[1].parse().unwrap();
                assert!((value - 950.0).abs() < 95.0, "Kp {value}");
            }
            ("plot", _) => {
                let svg = std::fs::read_to_string(dir.join("overlay.svg")).unwrap();
                let svg = crate::common::svg::Svg::parse(&svg);
                assert!(svg.polylines.len() > 3);
            }
            ("batch", Some("--init")) => {
                let template = std::fs::read_to_string(dir.join("my-study/study.toml")).unwrap();
                swayid_core::app::study::StudyConfig::from_toml_str(&template).unwrap();
            }
            ("batch", _) => {
                // Four recordings, each fitted; with groups per condition.
                let results = if has("study/") {
                    "results/results.csv"
                } else {
                    "examples/study/results/results.csv"
                };
                let table = rows(&dir.join(results));
                assert_eq!(table.len(), 5, "{results}");
                let status = table[0].iter().position(|h| h == "status").unwrap();
                assert!(table[1..].iter().all(|r| r[status] == "ok"), "{table:?}");
                let groups = if has("study/") {
                    "results/groups.csv"
                } else {
                    "examples/study/results/groups.csv"
                };
                assert_eq!(rows(&dir.join(groups)).len(), 3, "{groups}");
            }
            ("convert", _) => {
                // Time in ms at 10 ms steps read as 100 Hz; every sample kept.
                let document: serde_json::Value = serde_json::from_str(&stdout).unwrap();
                assert_eq!(document["sample_rate_hz"].as_f64(), Some(100.0));
                assert_eq!(document["stimulus"].as_array().map(Vec::len), Some(12_000));
            }
            ("stimulus", Some("multisine")) => {
                // Odd lines of a 20 s period up to 2 Hz: 0.05, 0.15, …, 1.95 Hz
                // (20 lines), 1° peak to peak, optimised phases (crest factor
                // at most 1.5 for a flat odd multisine).
                let document: serde_json::Value = serde_json::from_str(&stdout).unwrap();
                let lines: Vec<f64> = document["excited_frequencies_hz"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|f| f.as_f64().unwrap())
                    .collect();
                assert_eq!(lines.len(), 20, "{lines:?}");
                for (k, f) in lines.iter().enumerate() {
                    assert!((f - 0.05 * (2 * k + 1) as f64).abs() < 1e-12, "{lines:?}");
                }
                let crest = document["crest_factor"].as_f64().unwrap();
                assert!(crest <= 1.5, "crest factor {crest}");
                let position: Vec<f64> = document["position"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect();
                let max = position.iter().copied().fold(f64::MIN, f64::max);
                let min = position.iter().copied().fold(f64::MAX, f64::min);
                assert!((max - min - 1.0).abs() < 1e-9, "{min}..{max}");
            }
            ("stimulus", Some("stepped-sine")) => {
                // 12 steps from 0.1 to 0.65 Hz, 10 periods each, plus ramps:
                // at least 10 · Σ 1/f seconds of signal at 100 Hz.
                let table: Vec<Vec<&str>> =
                    stdout.lines().map(|l| l.split(',').collect()).collect();
                assert_eq!(table[0], ["time", "velocity", "position"]);
                let periods: f64 = (0..12).map(|k| 10.0 / (0.1 + 0.05 * k as f64)).sum();
                let last: f64 = table.last().unwrap()[0].parse().unwrap();
                assert!(last >= periods - 0.01, "{last} s < {periods} s");
            }
            ("fit-joint", _) => {
                // Shared Kp within 10 % of the simulated 950 N·m/rad; each
                // condition's Wp within 0.1 of the one simulated.
                let value = |condition: &str, id: &str| -> f64 {
                    let row = stdout
                        .lines()
                        .map(|l| l.split_whitespace().collect::<Vec<_>>())
                        .find(|w| w.len() > 2 && w[0] == condition && w[1] == id)
                        .unwrap_or_else(|| panic!("no {condition} {id} row: {stdout}"));
                    row[2].parse().unwrap()
                };
                let kp = value("shared", "Kp");
                assert!((kp - 950.0).abs() < 95.0, "Kp {kp}");
                for (condition, wp) in [
                    ("0.5deg", 0.95),
                    ("1deg", 0.9),
                    ("2deg", 0.8),
                    ("4deg", 0.7),
                ] {
                    let fitted = value(condition, "Wp");
                    assert!((fitted - wp).abs() < 0.1, "{condition}: Wp {fitted}");
                }
            }
            ("compare-frfs", _) => {
                // 2 + 2 subjects: C(4, 2) = 6 splits, all enumerated; the
                // observed split and its mirror (the sets swapped) reach T,
                // so p is 2/6, 4/6 or 1: a multiple of 1/6 from 1/3 on.
                let c: serde_json::Value = serde_json::from_str(&stdout).unwrap();
                assert_eq!(c["exact"], true, "{c}");
                assert_eq!(c["permutations"], 6);
                // Both band statistics (omnibus and level) so; Holm over the
                // two doubles the smaller, so no rejection with 2 + 2.
                for statistic in ["omnibus", "level"] {
                    let p = c["band"][statistic]["p_value"].as_f64().unwrap();
                    assert!(
                        p >= 2.0 / 6.0 - 1e-12 && ((6.0 * p) - (6.0 * p).round()).abs() < 1e-9,
                        "{statistic}: {p}"
                    );
                    assert!(c["band"][statistic]["p_holm"].as_f64().unwrap() >= p);
                }
                assert_eq!(c["band"]["reject"], false);
                // Odd harmonics of 0.05 Hz up to 2.05 Hz: 21 frequencies.
                let frequencies = c["frequencies"].as_array().unwrap();
                assert_eq!(frequencies.len(), 21);
                // A holds the higher proprioceptive weights (0.95, 0.9
                // against 0.8, 0.7): its sway follows the platform more at
                // the lowest frequency.
                assert!(frequencies[0]["gain_ratio"].as_f64().unwrap() > 1.0, "{c}");
            }
            ("frf-distance", _) => {
                let d: serde_json::Value = serde_json::from_str(&stdout).unwrap();
                assert_eq!(d["reference"].as_array().unwrap().len(), 3);
                let per: Vec<f64> = d["frequencies"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|f| f["distance"].as_f64().unwrap())
                    .collect();
                assert_eq!(per.len(), 21);
                // The band's distance is the root mean square of the 21.
                let rms = (per.iter().map(|x| x * x).sum::<f64>() / 21.0).sqrt();
                assert!(
                    (d["distance"].as_f64().unwrap() - rms).abs() < 1e-12 * rms.max(1.0),
                    "{d}"
                );
            }
            (other, _) => panic!("{command}: no check for `swayid {other}`; add one"),
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_readme_parts_are_read_as_a_shell_reads_them() {
    // Quotes group words and are removed; a continuation joins lines.
    assert_eq!(
        words(r#"swayid convert lab.csv --comment '#' -d '{"a": 1}' "x y""#),
        [
            "swayid",
            "convert",
            "lab.csv",
            "--comment",
            "#",
            "-d",
            r#"{"a": 1}"#,
            "x y"
        ]
    );
    assert_eq!(
        commands("# comment\nswayid a \\\n  --b 1\n\nswayid c\n"),
        ["swayid a --b 1", "swayid c"]
    );
    let values = vec![
        ("ID".to_string(), "r1".to_string()),
        ("ID1".to_string(), "s1".to_string()),
        ("FIT_ID".to_string(), "f1".to_string()),
    ];
    assert_eq!(
        substitute("/v1/recordings/ID/fits?x=FIT_ID&y=ID1,IDX", &values),
        "/v1/recordings/r1/fits?x=f1&y=s1,IDX"
    );
    let request = CurlRequest::parse(
        "curl -s 'localhost:8080/v1/recordings?x=1' -H 'content-type: text/csv' --data-binary @trial.csv",
    );
    assert_eq!(
        (request.method, request.path.as_str()),
        ("POST", "/v1/recordings?x=1")
    );
    assert_eq!(request.header("content-type"), Some("text/csv"));
    assert!(matches!(request.body, Some(CurlBody::File(ref f)) if f == "trial.csv"));
    // -d without a content type is a form post, as curl sends it.
    let request = CurlRequest::parse("curl -s localhost:8080/v1/groups -d '{}'");
    assert_eq!(
        request.header("content-type"),
        Some("application/x-www-form-urlencoded")
    );
    // The README's config block is a valid study config.
    swayid_core::app::study::StudyConfig::from_toml_str(&study_config()).unwrap();
}
