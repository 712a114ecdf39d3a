//! The simulated twins of the joint fit's checks: one subject (Pasma et
//! al. 2017's m, h, J and controller) balancing on prts-80 at 0.5°, 1°, 2°
//! and 4° peak to peak, with the proprioceptive weight falling as the
//! amplitude grows (sensory reweighting, Peterka 2002) and everything else
//! the same, pink torque and sensor noise seeded per condition; simulated by
//! `app::simulation` (6 cycles at 100 Hz, the first skipped). Shared by the
//! joint-fit tests, the coverage study, the criterion bench and the writer
//! of the NumPy/SciPy reference's input (`bench/src/bin/joint_twins.rs`),
//! so that all of them use the same recordings.

// Each includer uses its own part of it.
#![allow(dead_code)]

use swayid_core::anthropometrics::{Body, Subject};
use swayid_core::app::simulation::SimulationRequest;
use swayid_core::cancel::Cancel;
use swayid_core::recording::Recording;
use swayid_core::units::AngleUnit;

/// The conditions, by peak-to-peak amplitude.
pub const CONDITIONS: [&str; 4] = ["0.5deg", "1deg", "2deg", "4deg"];
/// Peak-to-peak tilt of each condition, degrees.
pub const AMPLITUDES_DEG: [f64; 4] = [0.5, 1.0, 2.0, 4.0];
/// The proprioceptive weight of each condition.
pub const WP: [f64; 4] = [0.95, 0.85, 0.75, 0.65];
/// The shared parameters (Pasma et al. 2017), SI units.
pub const SHARED: [(&str, f64); 5] = [
    ("Kp", 944.0),
    ("Kd", 314.0),
    ("tau_d", 0.097),
    ("tau_f", 17.4),
    ("Kf", 0.0018),
];
/// Pink noise on the ankle torque (N·m RMS) and on the sensed angle (rad
/// RMS): human-like coherence at 1° (docs/sem-calibration.md).
pub const TORQUE_NOISE_NM: f64 = 3.0;
pub const SENSOR_NOISE_RAD: f64 = 5e-4;

/// Pasma et al. (2017)'s subject: m = 75 kg, h = 0.83 m, J = 66 kg·m².
pub const BODY: Body = Body {
    m_kg: 75.0,
    h_m: 0.83,
    j_kgm2: 66.0,
};

/// The true value of `id` in condition `k`.
pub fn truth(k: usize, id: &str) -> f64 {
    if id == "Wp" {
        return WP[k];
    }
    SHARED
        .iter()
        .find(|(name, _)| *name == id)
        .map(|(_, v)| *v)
        .unwrap_or(f64::NAN)
}

/// The four recordings of twin set `seed` (condition k simulated with
/// noise seed 4·seed + k), angles in radians.
pub fn twins(seed: u64) -> Vec<Recording> {
    twins_with_noise(seed, TORQUE_NOISE_NM, SENSOR_NOISE_RAD)
}

/// As [`twins`], with pink noise of `torque_rms_nm` (N·m) on the ankle
/// torque and `sensor_rms_rad` (rad) on the sensed angle; 0 and 0 give the
/// noise-free twins (the model's own response).
pub fn twins_with_noise(seed: u64, torque_rms_nm: f64, sensor_rms_rad: f64) -> Vec<Recording> {
    (0..CONDITIONS.len())
        .map(|k| {
            let mut request = SimulationRequest::new(Subject::Body(BODY));
            request.unit = AngleUnit::Rad;
            request.amplitude_pp = AMPLITUDES_DEG[k].to_radians();
            request.parameters = SHARED.iter().map(|(id, v)| (id.to_string(), *v)).collect();
            request.parameters.insert("Wp".into(), WP[k]);
            request.noise_torque_rms_nm = torque_rms_nm;
            request.noise_sensor_rms = sensor_rms_rad;
            request.seed = 4 * seed + k as u64;
            request.condition = Some(CONDITIONS[k].to_string());
            request
                .run(&Cancel::never())
                .expect("the twins' parameters are a stable loop within the bounds")
                .recording
        })
        .collect()
}
