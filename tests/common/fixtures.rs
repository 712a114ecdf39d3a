//! Inputs with known answers: recordings of exactly known systems, marker
//! CSVs, and noise-free or noisy simulations of the IC loop.

use serde_json::Value;
use swayid_core::anthropometrics::Subject;
use swayid_core::cancel::Cancel;
use swayid_core::model::ic::Ic;
use swayid_core::model::REFERENCE_BODY;
use swayid_core::recording::Recording;
use swayid_core::simulate::{simulate, LoopParameters, NoiseOptions, Stimulus};
use swayid_core::units::AngleUnit;

/// The IC model's parameter ids, in the order of its parameter slices.
pub const IC_IDS: [&str; 6] = ["Wp", "Kp", "Kd", "tau_d", "tau_f", "Kf"];
/// Pasma et al. (2017)'s typical values for m = 75 kg, h = 0.83 m,
/// J = 66 kg·m², in the order of [`IC_IDS`].
pub const PASMA: [f64; 6] = [0.8, 944.0, 314.0, 0.097, 17.4, 0.0018];

/// [`PASMA`] as a JSON object by parameter id (a request's `parameters`).
pub fn pasma_parameters() -> Value {
    IC_IDS
        .iter()
        .zip(PASMA)
        .map(|(id, v)| (id.to_string(), serde_json::json!(v)))
        .collect::<serde_json::Map<_, _>>()
        .into()
}

/// A PRTS-driven recording (JSON) whose response is the stimulus delayed by
/// `delay` samples and scaled by `gain`: an exactly known linear system.
pub fn delayed_recording(sample_rate_hz: f64, cycles: usize, gain: f64, delay: usize) -> Value {
    let spec = prts::PrtsSpec::preset("prts-80").unwrap();
    let signal = spec
        .signal(&prts::SignalOptions::new(sample_rate_hz, 1.0, cycles))
        .unwrap();
    let n = signal.position.len();
    let response: Vec<f64> = (0..n)
        .map(|i| gain * signal.position[(i + n - delay) % n])
        .collect();
    serde_json::json!({
        "sample_rate_hz": sample_rate_hz,
        "stimulus": signal.position,
        "response": response,
        "unit": "deg",
        "cycle_samples": signal.cycle_samples,
    })
}

/// A CSV of a square-wave tilt (8-sample cycle, odd harmonics only, 3 cycles
/// at 8 Hz) and the hip and shoulder markers (at 0.9 m and 1.45 m) of a body
/// that sways rigidly 0.01 rad per unit of tilt: leg and trunk angles equal,
/// so the CoM angle is the same 0.01 rad and H = 0.01 at every harmonic.
pub fn rigid_sway_markers_csv(hip_column: &str, shoulder_column: &str) -> String {
    let mut text = format!("time,stimulus,{hip_column},{shoulder_column}\n");
    for i in 0..24 {
        let s: f64 = if i % 8 < 4 { 1.0 } else { -1.0 };
        let theta = 0.01 * s;
        text += &format!(
            "{},{s},{},{}\n",
            i as f64 / 8.0,
            0.9 * theta.sin(),
            1.45 * theta.sin()
        );
    }
    text
}

/// The IC loop with parameters `truth` (in the order of [`IC_IDS`]) on the
/// reference body, driven by prts-80 at 1° peak to peak, 6 cycles at 100 Hz,
/// with `noise`: a recording in radians with its cycle length and subject.
pub fn simulated_recording(truth: &[f64], noise: &NoiseOptions) -> Recording {
    let body = REFERENCE_BODY;
    let spec = prts::PrtsSpec::preset("prts-80").unwrap();
    let signal = spec
        .signal(&prts::SignalOptions::new(100.0, 1f64.to_radians(), 6))
        .unwrap();
    let run = simulate(
        &Stimulus {
            samples_rad: &signal.position,
            sample_rate_hz: 100.0,
            cycle_samples: Some(signal.cycle_samples),
        },
        &LoopParameters::from_model(&Ic, truth).unwrap(),
        &body,
        noise,
        &Cancel::never(),
    )
    .unwrap();
    let mut recording = Recording::new(100.0, run.stimulus_rad, run.response_rad);
    recording.unit = AngleUnit::Rad;
    recording.cycle_samples = Some(signal.cycle_samples);
    recording.subject = Some(Subject::Body(body));
    recording
}
