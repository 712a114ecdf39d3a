//! `swayid stimulus multisine|sum-of-sines|stepped-sine`: write a designed
//! stimulus to stdout, as CSV `time,velocity,position` (the columns of
//! `swayid prts`) or as the JSON stimulus document.

use super::flags::flagged;
use super::output::write_signal;
use super::Format;
use clap::{Args, Subcommand};
use prts::{LineGrid, MultisineSpec, PhaseRule, SteppedSineSpec, SumOfSinesSpec};
use std::process::ExitCode;
use swayid_core::app::stimulus::{
    design_stimulus, parse_frequencies, parse_numbers, PlatformLimits, StimulusDesign,
    StimulusRequest,
};
use swayid_core::units::AngleUnit;

#[derive(Debug, Args)]
pub struct StimulusArgs {
    #[command(subcommand)]
    pub kind: StimulusKind,
}

#[derive(Debug, Subcommand)]
pub enum StimulusKind {
    /// A periodic multisine: power on chosen harmonics of the period only,
    /// flat or 1/f^k amplitudes, Schroeder or crest-factor-optimised phases.
    Multisine(MultisineArgs),
    /// A sum of sines at given frequencies, amplitudes and phases.
    SumOfSines(SumOfSinesArgs),
    /// One sine held for whole periods at each of a list of frequencies,
    /// with optional frequency ramps between steps.
    SteppedSine(SteppedSineArgs),
}

/// The flags every stimulus takes: sampling, unit, output and the
/// platform's limits.
#[derive(Debug, Args)]
pub struct CommonArgs {
    /// Sample rate, in Hz.
    #[arg(long = "sample-rate", value_name = "HZ")]
    pub sample_rate: f64,
    /// Angle unit of the amplitudes, limits and output (deg or rad); velocity
    /// is in that unit per second, acceleration per second squared.
    #[arg(long, default_value = "deg")]
    pub unit: AngleUnit,
    /// Refuse the design if its peak velocity exceeds this, in unit/s (the
    /// platform's limit).
    #[arg(long = "max-velocity", value_name = "UNIT_PER_S")]
    pub max_velocity: Option<f64>,
    /// Refuse the design if its peak acceleration exceeds this, in unit/s².
    #[arg(long = "max-acceleration", value_name = "UNIT_PER_S2")]
    pub max_acceleration: Option<f64>,
    /// csv: header `time,velocity,position`, one row per sample; json: the
    /// design, series, excited frequencies, crest factor and peak velocity
    /// and acceleration.
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    pub format: Format,
}

#[derive(Debug, Args)]
pub struct MultisineArgs {
    /// Period, in seconds; the lines are harmonics of 1/period.
    #[arg(long, value_name = "SECONDS")]
    pub period: f64,
    /// Excited lines: all, odd, odd-odd (harmonics 1, 5, 9, …), random-odd
    /// (one of every three odd harmonics left out at random, from --seed), or
    /// comma-separated harmonic numbers (1 = the fundamental).
    #[arg(long, default_value = "odd")]
    pub lines: LineGrid,
    /// Highest excited frequency, in Hz (below Nyquist; not needed with a
    /// list of lines).
    #[arg(long = "f-max", value_name = "HZ")]
    pub f_max: Option<f64>,
    /// Lowest excited frequency, in Hz.
    #[arg(long = "f-min", value_name = "HZ", default_value_t = 0.0)]
    pub f_min: f64,
    /// Amplitude spectrum ∝ 1/f^K: 0 flat, 1 for 1/f (−4 to 4).
    #[arg(long = "amplitude-exponent", value_name = "K", default_value_t = 0.0)]
    pub amplitude_exponent: f64,
    /// Phases: schroeder (closed form) or optimised (lowest crest factor).
    #[arg(long, default_value = "schroeder")]
    pub phases: PhaseRule,
    /// Seed of the random-odd grid.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Peak-to-peak amplitude of the position, in the unit of --unit.
    #[arg(long = "amplitude-pp", value_name = "ANGLE", default_value_t = 1.0)]
    pub amplitude_pp: f64,
    /// Number of complete periods.
    #[arg(long, default_value_t = 1)]
    pub cycles: usize,
    #[command(flatten)]
    pub common: CommonArgs,
}

#[derive(Debug, Args)]
pub struct SumOfSinesArgs {
    /// Frequencies, in Hz: comma separated, or start:stop:step.
    #[arg(long, value_name = "HZ,…")]
    pub freqs: String,
    /// Zero-to-peak amplitudes, in the unit of --unit, one per frequency.
    #[arg(long, value_name = "ANGLE,…", allow_hyphen_values = true)]
    pub amplitudes: String,
    /// Phases, in degrees, one per frequency (default all 0):
    /// x(t) = Σ a sin(2π f t + φ).
    #[arg(long, value_name = "DEG,…", allow_hyphen_values = true)]
    pub phases: Option<String>,
    /// Length, in seconds.
    #[arg(long, value_name = "SECONDS")]
    pub duration: f64,
    #[command(flatten)]
    pub common: CommonArgs,
}

#[derive(Debug, Args)]
pub struct SteppedSineArgs {
    /// Step frequencies in playing order, in Hz: start:stop:step (e.g.
    /// 0.1:0.65:0.05) or comma separated.
    #[arg(long, value_name = "HZ")]
    pub freqs: String,
    /// Whole periods held at each step.
    #[arg(long, default_value_t = 10)]
    pub periods: u32,
    /// Periods of the linear frequency ramp between steps (0: none).
    #[arg(long = "ramp-periods", default_value_t = 0.0)]
    pub ramp_periods: f64,
    /// Peak-to-peak amplitude of the position, in the unit of --unit.
    #[arg(long = "amplitude-pp", value_name = "ANGLE", default_value_t = 1.0)]
    pub amplitude_pp: f64,
    #[command(flatten)]
    pub common: CommonArgs,
}

pub fn run(args: StimulusArgs) -> anyhow::Result<ExitCode> {
    let (design, common) = match args.kind {
        StimulusKind::Multisine(ref a)
            if a.f_max.is_none() && !matches!(a.lines, LineGrid::List(_)) =>
        {
            anyhow::bail!(
                "--f-max: required with --lines {}; give the highest excited frequency in Hz, or list the harmonics with --lines",
                a.lines
            )
        }
        StimulusKind::Multisine(a) => (
            StimulusDesign::Multisine {
                spec: MultisineSpec {
                    period_s: a.period,
                    f_min_hz: a.f_min,
                    // A list of lines needs no band.
                    f_max_hz: a.f_max.unwrap_or(0.0),
                    lines: a.lines,
                    amplitude_exponent: a.amplitude_exponent,
                    phases: a.phases,
                    seed: a.seed,
                },
                amplitude_pp: a.amplitude_pp,
                cycles: a.cycles,
            },
            a.common,
        ),
        StimulusKind::SumOfSines(a) => (
            StimulusDesign::SumOfSines(SumOfSinesSpec {
                frequencies_hz: parse_frequencies("frequencies_hz", &a.freqs).map_err(flagged)?,
                amplitudes: parse_numbers("amplitudes", &a.amplitudes).map_err(flagged)?,
                phases_deg: a
                    .phases
                    .as_deref()
                    .map(|t| parse_numbers("phases_deg", t))
                    .transpose()
                    .map_err(flagged)?
                    .unwrap_or_default(),
                duration_s: a.duration,
            }),
            a.common,
        ),
        StimulusKind::SteppedSine(a) => (
            StimulusDesign::SteppedSine {
                spec: SteppedSineSpec {
                    frequencies_hz: parse_frequencies("frequencies_hz", &a.freqs)
                        .map_err(flagged)?,
                    periods: a.periods,
                    ramp_periods: a.ramp_periods,
                },
                amplitude_pp: a.amplitude_pp,
            },
            a.common,
        ),
    };
    let request = StimulusRequest {
        design,
        sample_rate_hz: common.sample_rate,
        unit: common.unit,
        platform: PlatformLimits {
            max_velocity: common.max_velocity,
            max_acceleration: common.max_acceleration,
        },
    };
    let document = design_stimulus(&request).map_err(flagged)?;
    write_signal(common.format, &document)?;
    Ok(ExitCode::SUCCESS)
}
