//! `swayid prts`: write a PRTS perturbation signal to stdout.

use super::flags::flagged;
use super::output::write_signal;
use super::Format;
use clap::Args;
use prts::{PrtsSpec, SignalOptions};
use std::process::ExitCode;
use swayid_core::app::signal_document::{choose_spec, published_signal, SignalDocument};

#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct PrtsArgs {
    /// Named, published signal: prts-80 (order 4, 0.25 s states, 20 s period;
    /// the seed paper) or prts-242 (order 5, 0.25 s states, 60.5 s; Peterka 2002).
    #[arg(long, conflicts_with_all = ["order"])]
    pub preset: Option<String>,
    /// Shift-register stages n (2–7); the sequence has 3^n − 1 states.
    #[arg(long, requires = "state_duration")]
    pub order: Option<u8>,
    /// Duration of each ternary state, in seconds [required with --order].
    #[arg(long = "state-duration", value_name = "SECONDS")]
    pub state_duration: Option<f64>,
    /// Feedback coefficients, one per stage, each −1, 0 or 1, comma separated
    /// (e.g. 0,0,-1,1). Default: the built-in primitive feedback for the order.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub feedback: Option<Vec<i8>>,
    /// Initial register contents, one per stage, comma separated. Default: 0,…,0,1.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub seed: Option<Vec<i8>>,
    /// Start the sequence at this state (0-based circular shift).
    #[arg(long = "start-state", default_value_t = 0)]
    pub start_state: usize,
    /// Invert the sign of the signal.
    #[arg(long)]
    pub invert: bool,
    /// Sample rate, in Hz. State duration × sample rate must be a whole number.
    #[arg(long = "sample-rate", value_name = "HZ")]
    pub sample_rate: f64,
    /// Peak-to-peak amplitude of the position signal, in the unit of --unit.
    #[arg(long = "amplitude-pp", value_name = "ANGLE")]
    pub amplitude_pp: f64,
    /// Angle unit of the amplitude and of the output (deg or rad); velocity is
    /// in that unit per second.
    #[arg(long, default_value = "deg")]
    pub unit: swayid_core::units::AngleUnit,
    /// Number of complete periods.
    #[arg(long, default_value_t = 1)]
    pub cycles: usize,
    /// Zeros before the first period, in seconds.
    #[arg(long = "lead-in", value_name = "SECONDS", default_value_t = 0.0)]
    pub lead_in: f64,
    /// Zeros after the last period, in seconds.
    #[arg(long = "lead-out", value_name = "SECONDS", default_value_t = 0.0)]
    pub lead_out: f64,
    /// csv: header `time,velocity,position`, one row per sample; json: the
    /// series with period, fundamental and excited frequencies.
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    pub format: Format,
}

impl PrtsArgs {
    /// The spec these flags describe.
    pub fn spec(&self) -> anyhow::Result<PrtsSpec> {
        let mut spec = choose_spec(self.preset.as_deref(), self.order, self.state_duration)
            .map_err(flagged)?
            .ok_or_else(|| {
                anyhow::anyhow!(
                    "give either --preset (prts-80, prts-242) or --order with --state-duration"
                )
            })?;
        spec.feedback = self.feedback.clone();
        spec.seed = self.seed.clone();
        spec.start_state = self.start_state;
        spec.invert = self.invert;
        Ok(spec)
    }
}

pub fn run(args: PrtsArgs) -> anyhow::Result<ExitCode> {
    let spec = args.spec()?;
    let mut options = SignalOptions::new(args.sample_rate, args.amplitude_pp, args.cycles);
    options.lead_in_s = args.lead_in;
    options.lead_out_s = args.lead_out;
    let signal = published_signal(&spec, &options, args.unit).map_err(flagged)?;
    let document = SignalDocument::new(&spec, &signal, args.unit, args.cycles);
    write_signal(args.format, &document)?;
    Ok(ExitCode::SUCCESS)
}
