//! `swayid compare-frfs`: two sets of FRFs (two conditions, two groups of
//! subjects) compared by the permutation test of `swayid_core::frf_stats`,
//! per frequency and over the band; to stdout as one JSON document. The
//! files are recordings (their FRFs computed with the FRF flags) or, with
//! --frf-points, FRF point files; `swayid frf-distance` reads them alike.

use super::flags::flagged;
use super::input::{FrfOptionArgs, RecordingFieldArgs};
use super::output::{file_label, write_json};
use anyhow::Context;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use swayid_core::app::frf_stats::{compare_sources, FrfSource, NamedSource};
use swayid_core::cancel::Cancel;
use swayid_core::frf_points::FrfPoints;
use swayid_core::frf_stats::{ComparisonOptions, DEFAULT_ALPHA, DEFAULT_PERMUTATIONS};
use swayid_core::recording::Recording;

/// The files of a set and how they are read.
#[derive(Debug, Args)]
pub struct FrfFileArgs {
    /// The files are FRF point files (CSV `f_hz,re,im` or
    /// `f_hz,gain,phase_deg`, or the JSON points document, as `swayid fit
    /// --frf` reads), compared as given, instead of recordings.
    #[arg(long = "frf-points")]
    pub frf_points: bool,
    #[command(flatten)]
    pub fields: RecordingFieldArgs,
    #[command(flatten)]
    pub frf: FrfOptionArgs,
}

/// What the files held: recordings or FRF points, in file order.
pub enum Loaded {
    Recordings(Vec<Recording>),
    Points(Vec<FrfPoints>),
}

impl FrfFileArgs {
    /// The files' contents, read as the flags say.
    pub fn load(&self, paths: &[PathBuf]) -> anyhow::Result<Loaded> {
        if self.frf_points {
            let points = paths
                .iter()
                .map(|path| {
                    let text = std::fs::read_to_string(path)
                        .with_context(|| format!("reading {}", path.display()))?;
                    // Errors in the file's text name the file's own fields.
                    FrfPoints::from_text(&text)
                        .map_err(anyhow::Error::new)
                        .with_context(|| format!("reading {}", path.display()))
                })
                .collect::<anyhow::Result<_>>()?;
            return Ok(Loaded::Points(points));
        }
        let recordings = paths
            .iter()
            .map(|path| self.fields.load(path, None))
            .collect::<anyhow::Result<_>>()?;
        Ok(Loaded::Recordings(recordings))
    }
}

impl Loaded {
    /// The members named by their files.
    pub fn sources<'a>(&'a self, names: &'a [String]) -> Vec<NamedSource<'a>> {
        let source = |k: usize| match self {
            Loaded::Recordings(r) => FrfSource::Recording(&r[k]),
            Loaded::Points(p) => FrfSource::Points(&p[k]),
        };
        names
            .iter()
            .enumerate()
            .map(|(k, name)| NamedSource {
                name,
                source: source(k),
            })
            .collect()
    }
}

/// The files' names as members are named.
pub fn names(paths: &[PathBuf]) -> Vec<String> {
    paths.iter().map(|p| file_label(p)).collect()
}

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct CompareFrfsArgs {
    /// The first set's files (at least two), all on one frequency grid.
    #[arg(long = "a", value_name = "FILE", num_args = 1.., required = true)]
    pub a: Vec<PathBuf>,
    /// The second set's files (at least two), on the same grid.
    #[arg(long = "b", value_name = "FILE", num_args = 1.., required = true)]
    pub b: Vec<PathBuf>,
    /// Random relabellings of the subjects (1 to 100 000); when the sets
    /// have no more distinct splits than this, every split is enumerated
    /// and p is exact.
    #[arg(long, default_value_t = DEFAULT_PERMUTATIONS)]
    pub permutations: usize,
    /// Seed of the relabellings.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Significance level of `reject`, in (0, 1).
    #[arg(long, default_value_t = DEFAULT_ALPHA)]
    pub alpha: f64,
    #[command(flatten)]
    pub files: FrfFileArgs,
}

pub fn run(args: CompareFrfsArgs) -> anyhow::Result<ExitCode> {
    let options = ComparisonOptions {
        permutations: args.permutations,
        seed: args.seed,
        alpha: args.alpha,
    };
    // Sizes and options are checked before any file is read.
    swayid_core::frf_stats::check_comparison_size(args.a.len(), args.b.len(), &options)
        .map_err(flagged)?;
    let frf_options = args.files.frf.options()?;
    let (a, b) = (args.files.load(&args.a)?, args.files.load(&args.b)?);
    let (a_names, b_names) = (names(&args.a), names(&args.b));
    let comparison = compare_sources(
        &a.sources(&a_names),
        &b.sources(&b_names),
        &frf_options,
        &options,
        &Cancel::never(),
    )
    .map_err(flagged)?;
    write_json(&comparison)?;
    Ok(ExitCode::SUCCESS)
}
