//! `swayid simulate`: simulate the independent-channel loop driven by a PRTS
//! or another stimulus design (and, for `ic-dual`, a visual-scene stimulus
//! too) and write the recording (stimuli and body sway) to stdout.

use super::flags::flagged;
use super::input::{parameter_value, SubjectArgs};
use super::output::{json_line, write_csv_columns, write_file, write_json};
use super::Format;
use clap::Args;
use std::process::ExitCode;
use swayid_core::app::simulation::{SimulatedRecording, SimulationRequest};
use swayid_core::cancel::Cancel;
use swayid_core::model::model_by_name;
use swayid_core::recording::design::parse_design;
use swayid_core::units::AngleUnit;

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Named PRTS perturbation: prts-80 (20 s period) or prts-242 (60.5 s).
    #[arg(long, default_value = "prts-80")]
    pub preset: String,
    /// A stimulus design as JSON instead of --preset, e.g.
    /// {"kind":"multisine","period_s":20,"f_max_hz":2.05,"lines":"odd"}.
    #[arg(long = "stimulus-design", value_name = "JSON")]
    pub stimulus_design: Option<String>,
    /// With --model ic-dual: the visual-scene stimulus' design as JSON, on
    /// lines disjoint from the support stimulus' and with its period.
    #[arg(long = "visual-design", value_name = "JSON")]
    pub visual_design: Option<String>,
    /// Peak-to-peak visual-scene tilt, in the unit of --unit [--amplitude-pp].
    #[arg(long = "visual-amplitude-pp", value_name = "ANGLE")]
    pub visual_amplitude_pp: Option<f64>,
    /// Number of complete stimulus periods.
    #[arg(long, default_value_t = 6)]
    pub cycles: usize,
    /// Sample rate, in Hz.
    #[arg(long = "sample-rate", value_name = "HZ", default_value_t = 100.0)]
    pub sample_rate: f64,
    /// Peak-to-peak amplitude of the support-surface tilt, in the unit of --unit.
    #[arg(long = "amplitude-pp", value_name = "ANGLE", default_value_t = 1.0)]
    pub amplitude_pp: f64,
    /// Angle unit of --amplitude-pp, --noise-sensor and the output (deg or rad).
    #[arg(long, default_value = "deg")]
    pub unit: AngleUnit,
    #[command(flatten)]
    pub subject: SubjectArgs,
    /// Model family: ic, ic-passive, ic-pid, ic-activation, or ic-dual with
    /// --visual-design (impedance has no time-domain loop here and is
    /// refused).
    #[arg(long, default_value = "ic")]
    pub model: String,
    /// A model parameter in its SI unit, e.g. Kp=950 (N·m/rad) or tau_d=0.1 (s);
    /// repeatable. Unset parameters take the model's default start for the subject.
    #[arg(long = "param", value_name = "ID=VALUE")]
    pub params: Vec<String>,
    /// RMS of pink noise on the ankle torque, in N·m.
    #[arg(long = "noise-torque", value_name = "NM", default_value_t = 0.0)]
    pub noise_torque: f64,
    /// RMS of pink noise on the sensed body angle, in the unit of --unit.
    #[arg(long = "noise-sensor", value_name = "ANGLE", default_value_t = 0.0)]
    pub noise_sensor: f64,
    /// Seed of the noise generator.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Leading cycles the analysis should skip as transient (recorded in JSON).
    #[arg(long = "skip-cycles", default_value_t = 1)]
    pub skip_cycles: usize,
    /// csv: header `time,stimulus,response`; json: the recording document
    /// (with `truth`: the true parameters, subject, noise and seed).
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    pub format: Format,
    /// Also write the truth (model, every parameter in SI units, subject,
    /// noise, seed) as JSON to this file; for CSV output, which has no room
    /// for it.
    #[arg(long = "truth-out", value_name = "FILE.json")]
    pub truth_out: Option<std::path::PathBuf>,
}

impl SimulateArgs {
    /// The simulation these flags ask for.
    fn request(&self) -> anyhow::Result<SimulationRequest> {
        let mut request = SimulationRequest::new(self.subject.subject_or(None)?);
        request.preset = self.preset.clone();
        request.cycles = self.cycles;
        request.sample_rate_hz = self.sample_rate;
        request.amplitude_pp = self.amplitude_pp;
        request.unit = self.unit;
        request.model = self.model.clone();
        request.noise_torque_rms_nm = self.noise_torque;
        request.noise_sensor_rms = self.noise_sensor;
        request.seed = self.seed;
        request.skip_cycles = self.skip_cycles;
        request.stimulus_design = self
            .stimulus_design
            .as_deref()
            .map(|text| parse_design("stimulus_design", text))
            .transpose()
            .map_err(flagged)?;
        request.visual_design = self
            .visual_design
            .as_deref()
            .map(|text| parse_design("visual_design", text))
            .transpose()
            .map_err(flagged)?;
        request.visual_amplitude_pp = self.visual_amplitude_pp;
        let model = model_by_name(&self.model).map_err(flagged)?;
        for assignment in &self.params {
            let (id, value) = parameter_value(model, "--param", assignment)?;
            request.parameters.insert(id, value);
        }
        Ok(request)
    }
}

pub fn run(args: SimulateArgs) -> anyhow::Result<ExitCode> {
    let SimulatedRecording { recording, time_s } =
        args.request()?.run(&Cancel::never()).map_err(flagged)?;
    if let (Some(path), Some(truth)) = (&args.truth_out, &recording.truth) {
        write_file(path, &json_line(truth)?)?;
    }
    match args.format {
        Format::Csv => {
            let stimulus = recording.stimulus.as_deref().unwrap_or_default();
            match recording.stimulus_visual.as_deref() {
                Some(visual) => write_csv_columns(
                    &["time", "stimulus", "stimulus_visual", "response"],
                    &[&time_s, stimulus, visual, &recording.response],
                )?,
                None => write_csv_columns(
                    &["time", "stimulus", "response"],
                    &[&time_s, stimulus, &recording.response],
                )?,
            }
        }
        Format::Json => write_json(&recording)?,
    }
    Ok(ExitCode::SUCCESS)
}
