//! Command-line interface: the subcommands, their flags (with units in every
//! help text) and the dispatch. Output goes to stdout, diagnostics to stderr.

use clap::{Parser, Subcommand, ValueEnum};
use std::process::ExitCode;

pub mod batch;
pub mod compare_frfs;
pub mod convert;
pub mod coordination;
pub mod figure;
pub mod fit;
pub mod fit_joint;
pub mod flags;
pub mod frf;
pub mod frf_distance;
pub mod group;
pub mod input;
pub mod output;
pub mod plot;
pub mod prts;
pub mod serve;
pub mod simulate;
pub mod stimulus;
pub mod token;

/// Identify how a person controls upright balance from support-surface tilt
/// experiments: generate PRTS perturbations, compute frequency response
/// functions with coherence, and fit the independent-channel model.
///
/// Angles are accepted in degrees or radians (say which with --unit where a
/// command reads angles); everything else is SI.
#[derive(Debug, Parser)]
#[command(name = "swayid", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Generate a pseudorandom ternary sequence (PRTS) perturbation signal.
    Prts(prts::PrtsArgs),
    /// Design a multisine, sum of sines or stepped sine stimulus, with its
    /// crest factor and peak velocity and acceleration.
    Stimulus(stimulus::StimulusArgs),
    /// Postural coordination of a stepped-sine trial: per step, ankle and hip
    /// amplitude and phase, their Hilbert relative phase (mean, circular SD),
    /// in-phase or anti-phase, and the transition frequency.
    Coordination(Box<coordination::CoordinationArgs>),
    /// Frequency response (FRF), coherence and 95 % bands of a recording.
    Frf(Box<frf::FrfArgs>),
    /// Fit the independent-channel model to a recording's FRF (or to FRF
    /// points given with --frf): parameters with SEM, cost and VAF.
    Fit(Box<fit::FitArgs>),
    /// Fit one model jointly to several recordings of one subject, one
    /// condition each: some parameters per condition (Wp by default), the
    /// rest shared; SEMs, and cost and VAF per condition.
    FitJoint(Box<fit_joint::FitJointArgs>),
    /// Compare two sets of FRFs (two conditions or groups): a permutation
    /// test on log H across subjects, per frequency (Holm-adjusted) and over
    /// the band.
    CompareFrfs(Box<compare_frfs::CompareFrfsArgs>),
    /// The Mahalanobis distance of one FRF to a reference group, per
    /// frequency on log gain and phase, and over the band.
    FrfDistance(Box<frf_distance::FrfDistanceArgs>),
    /// Analyse every recording of a study folder (FRF and fit, in parallel):
    /// results.csv, one JSON per recording, plots, group averages.
    Batch(batch::BatchArgs),
    /// Average the FRFs of several recordings (one condition) and optionally
    /// fit the model to the average, as the seed paper does.
    Group(Box<group::GroupArgs>),
    /// Simulate the independent-channel balance loop driven by a PRTS tilt and
    /// write the recording (time, stimulus, response).
    Simulate(simulate::SimulateArgs),
    /// Draw one Bode figure of several FRF, fit or group JSON files, overlaid
    /// with a legend, as SVG, PNG or PDF.
    Plot(plot::PlotArgs),
    /// Read a recording file with the input options and write the canonical
    /// recording that would be analysed and stored (JSON or CSV).
    Convert(Box<convert::ConvertArgs>),
    /// Run the HTTP service (JSON API described by openapi.yaml) on a SQLite database.
    Serve(serve::ServeArgs),
    /// Make, list and revoke the access tokens `swayid serve --auth tokens`
    /// checks (stored in the service's database).
    Token(token::TokenArgs),
}

/// Output formats shared by the subcommands that print tables of numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    Csv,
    Json,
}

pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Prts(args) => prts::run(args),
        Command::Stimulus(args) => stimulus::run(args),
        Command::Coordination(args) => coordination::run(*args),
        Command::Frf(args) => frf::run(*args),
        Command::Fit(args) => fit::run(*args),
        Command::FitJoint(args) => fit_joint::run(*args),
        Command::CompareFrfs(args) => compare_frfs::run(*args),
        Command::FrfDistance(args) => frf_distance::run(*args),
        Command::Simulate(args) => simulate::run(args),
        Command::Batch(args) => batch::run(args),
        Command::Group(args) => group::run(*args),
        Command::Plot(args) => plot::run(args),
        Command::Convert(args) => convert::run(*args),
        Command::Serve(args) => serve::run(args),
        Command::Token(args) => token::run(args),
    }
}
