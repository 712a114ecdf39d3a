//! The bounds on every input that drives CPU, memory or the size of an
//! answer, in one place: the command line, a batch study and the HTTP
//! service all check these same constants before any work or allocation
//! starts, and openapi.yaml and README list them.
//!
//! Each bound is far beyond what a balance experiment produces and far
//! below what would overflow a computation or exhaust memory:
//!
//! | bound | value | why this value |
//! |---|---|---|
//! | [`MAX_ABS_ANGLE_DEG`] | 10⁶ deg (≈ 17 453 rad) | tilts and sway are a few degrees; spectra square and sum up to 10⁷ samples, so 10⁶ leaves ~280 decades before `f64` overflows (±10³⁰⁸ samples made powers infinite and answers `null`) |
//! | [`MIN_SAMPLE_RATE_HZ`]–[`MAX_SAMPLE_RATE_HZ`] | 10⁻³–10⁶ Hz | keeps durations, frequencies and the model's frequency responses finite |
//! | [`MAX_LABEL_CHARS`] | 256 characters | `label`, `condition` and group labels are names; lists return them for every item |
//! | [`MAX_METADATA_BYTES`] | 64 KiB of JSON | free-form notes kept with a recording, not data |
//! | [`MAX_SIMULATION_SAMPLES`] | 10⁶ samples | a 16-minute trial at 1 kHz; the simulator's time and memory grow with it (2·10⁷ samples took 12 s and 2.75 GB, so 10⁶ is about 0.6 s and 140 MB) |
//! | [`MAX_SIGNAL_SAMPLES`] | 2·10⁶ samples | one generated PRTS document (`swayid prts`, `GET /v1/prts`): ~100 MB of JSON |
//! | [`MAX_STIMULUS_LINES`] | 100 000 lines | excited lines of one multisine (`swayid stimulus multisine`, `GET /v1/stimuli/multisine`): a 1000 s period at 200 Hz resolution; synthesis is one FFT of the period whatever the count |
//! | [`MAX_OPTIMISED_CYCLE_SAMPLES`] | 262 144 samples | a period whose crest factor is optimised: each of the optimisation's few hundred FFTs grows with it (a 20 000-sample period takes tens of ms, so this is about a second) |
//! | [`MAX_SINES`] | 1000 frequencies | one sum of sines, or the steps of one stepped sine |
//! | [`MAX_SINE_TERMS`] | 10⁸ | a sum of sines is evaluated in closed form, frequencies × samples sines: about a second |
//! | [`MAX_PAGE_LIMIT`] | 1000 items | one page of a list; with the label bounds an item is at most ~3.5 KB |
//! | [`MAX_GROUP_MEMBERS`] | 1000 recordings | a study's subjects × trials; each member's FRF is held while averaging |
//! | [`MAX_FRF_POINTS`] | 20 000 points | FRF points fitted directly ([`crate::frf_points`]): every odd harmonic up to Nyquist of a 1 kHz recording with a 40 s cycle; each solver iteration evaluates the model at every point in the band (12 starts × 200 iterations × 20 000 points ≈ 5·10⁷ evaluations, a few seconds) |
//! | [`MIN_FRF_GAIN`]–[`MAX_FRF_GAIN`], [`MAX_FRF_FREQUENCY_HZ`] | 10⁻⁶–10⁶, 5·10⁵ Hz | an FRF point's \|H\| (sway over tilt is about 0.1–10) and frequency (the Nyquist frequency of the fastest sample rate): the log error stays finite |
//! | [`MAX_BOOTSTRAP_RESAMPLES`] | 2000 resamples | refits of one cycle bootstrap (`bootstrap`), each one start from the optimum: a 21-point band refits in well under a millisecond, so 2000 are about a second of CPU; percentile 95 % intervals need a few hundred |
//! | [`MAX_FRF_SET_MEMBERS`] | 1000 FRFs | one set of an FRF comparison ([`crate::frf_stats`]) or a distance's reference group: as a group's members, each FRF is held |
//! | [`MAX_PERMUTATIONS`] | 100 000 relabellings | a permutation test's p-value to ±0.0007 at 0.05; more buys nothing a report would show |
//! | [`MAX_PERMUTATION_WORK`] | 10⁹ | relabellings × FRFs × frequencies of one comparison: each relabelling sums one set's log H at every frequency, a few ns per term, so about a second |
//! | [`MAX_JOINT_MEMBERS`] | 16 conditions | one subject's amplitudes or sensory conditions in one joint fit; the solver's normal equations grow with the square of the free parameters (6 per-condition parameters × 16 is a 96 × 96 system) and the Halton design's dimension with their number |
//!
//! Subject sizes (body mass, height, m, h, J) are bounded in
//! [`crate::anthropometrics`], where the subject is defined.

/// Largest magnitude of an angle sample or amplitude, in degrees
/// (in radians: [`max_abs_angle`] with `AngleUnit::Rad`).
pub const MAX_ABS_ANGLE_DEG: f64 = 1e6;

/// Slowest sample rate accepted, in Hz.
pub const MIN_SAMPLE_RATE_HZ: f64 = 1e-3;

/// Fastest sample rate accepted, in Hz.
pub const MAX_SAMPLE_RATE_HZ: f64 = 1e6;

/// Longest `label` or `condition` (of a recording, simulation or group), in
/// characters (Unicode scalar values).
pub const MAX_LABEL_CHARS: usize = 256;

/// Largest `metadata` object of a recording, in bytes of compact JSON.
pub const MAX_METADATA_BYTES: usize = 65_536;

/// Most samples one simulation may produce (`cycles` × samples per cycle).
pub const MAX_SIMULATION_SAMPLES: usize = 1_000_000;

/// Most samples one generated PRTS signal document may hold (`cycles` ×
/// samples per cycle + lead-in + lead-out).
pub const MAX_SIGNAL_SAMPLES: usize = 2_000_000;

/// Most excited lines of one multisine.
pub const MAX_STIMULUS_LINES: usize = 100_000;

/// Longest period, in samples, whose crest factor is optimised.
pub const MAX_OPTIMISED_CYCLE_SAMPLES: usize = 262_144;

/// Most frequencies of one sum of sines, or steps of one stepped sine.
pub const MAX_SINES: usize = 1000;

/// Most sine evaluations (frequencies × samples) of one sum of sines.
pub const MAX_SINE_TERMS: u128 = 100_000_000;

/// Most items one list request returns.
pub const MAX_PAGE_LIMIT: u32 = 1000;

/// Most recordings in one group (each member's FRF is computed and kept).
pub const MAX_GROUP_MEMBERS: usize = 1000;

/// Most points of an FRF fitted directly (CSV rows or JSON `points`).
pub const MAX_FRF_POINTS: usize = 20_000;

/// Smallest |H| of an FRF point fitted directly (unitless): its logarithm is fitted.
pub const MIN_FRF_GAIN: f64 = 1e-6;

/// Largest |H| of an FRF point fitted directly (unitless).
pub const MAX_FRF_GAIN: f64 = 1e6;

/// Highest frequency of an FRF point fitted directly, in Hz: the Nyquist
/// frequency of [`MAX_SAMPLE_RATE_HZ`].
pub const MAX_FRF_FREQUENCY_HZ: f64 = MAX_SAMPLE_RATE_HZ / 2.0;
/// Most resamples of one cycle bootstrap ([`crate::fit::bootstrap`]).
pub const MAX_BOOTSTRAP_RESAMPLES: usize = 2000;
/// Most conditions (members) in one joint fit.
pub const MAX_JOINT_MEMBERS: usize = 16;

/// Most FRFs in one set of an FRF comparison, or in a distance's reference group.
pub const MAX_FRF_SET_MEMBERS: usize = 1000;

/// Most relabellings of one permutation test (`permutations`).
pub const MAX_PERMUTATIONS: usize = 100_000;

/// Most relabellings × FRFs × frequencies of one permutation test.
pub const MAX_PERMUTATION_WORK: u128 = 1_000_000_000;

/// Something over one of these bounds: which field, its value and the bound.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LimitError {
    #[error("{field}: {chars} characters is too long; allowed: at most {max} characters")]
    TextTooLong {
        field: String,
        chars: usize,
        max: usize,
    },
    #[error("{field}: {count} items is too many; allowed: at most {max}")]
    TooManyItems {
        field: &'static str,
        count: usize,
        max: usize,
    },
    #[error("{field}: {value} {unit} is out of range; allowed: {min} to {max} {unit}")]
    OutOfRange {
        field: &'static str,
        value: f64,
        min: f64,
        max: f64,
        unit: &'static str,
    },
    #[error("metadata: {bytes} bytes of JSON is too large; allowed: at most {max} bytes")]
    MetadataTooLarge { bytes: usize, max: usize },
    #[error("{field}: {work} ({what}) is too much work; allowed: at most {max}, so fewer permutations, FRFs or frequencies")]
    TooMuchWork {
        field: &'static str,
        work: u128,
        what: String,
        max: u128,
    },
    #[error("{field}: {samples} samples ({what}) is too long; allowed: at most {max} samples")]
    TooManySamples {
        field: &'static str,
        samples: u128,
        what: String,
        max: usize,
    },
}

impl crate::error::InputError for LimitError {
    /// The field the bound is about (`label`, `metadata`, `cycles`).
    fn field(&self) -> std::borrow::Cow<'_, str> {
        match self {
            LimitError::TextTooLong { field, .. } => field.as_str().into(),
            LimitError::MetadataTooLarge { .. } => "metadata".into(),
            LimitError::TooManyItems { field, .. } => (*field).into(),
            LimitError::OutOfRange { field, .. } => (*field).into(),
            LimitError::TooManySamples { field, .. } => (*field).into(),
            LimitError::TooMuchWork { field, .. } => (*field).into(),
        }
    }
}

/// The largest angle magnitude in `unit` ([`MAX_ABS_ANGLE_DEG`] converted).
pub fn max_abs_angle(unit: crate::units::AngleUnit) -> f64 {
    // The ratio is exactly 1 for degrees.
    MAX_ABS_ANGLE_DEG
        * (crate::units::AngleUnit::Deg.to_radians_factor() / unit.to_radians_factor())
}

/// Largest RMS of the simulator's torque noise, in N·m: ten times the
/// gravitational torque of a 300 kg body with its centre of mass 1.5 m above
/// the ankle (the largest subject allowed), far beyond any physiological
/// noise, and small enough that the simulated sway stays finite.
pub const MAX_TORQUE_NOISE_RMS_NM: f64 = 1e5;

/// Largest magnitude of a recorded torque stimulus sample (and of a torque
/// PRTS's `stimulus_amplitude_pp`), in N·m: the same bound as the torque
/// noise, far beyond any torque a perturbation motor applies to a joint.
pub const MAX_ABS_TORQUE_NM: f64 = 1e5;

/// A torque amplitude from 0 to [`MAX_ABS_TORQUE_NM`], in N·m.
pub fn check_torque(field: &'static str, value: f64) -> Result<f64, LimitError> {
    check_range(field, value, 0.0, MAX_ABS_TORQUE_NM, "N·m")
}

/// A torque-noise RMS from 0 to [`MAX_TORQUE_NOISE_RMS_NM`], in N·m.
pub fn check_torque_noise(field: &'static str, value: f64) -> Result<f64, LimitError> {
    check_range(field, value, 0.0, MAX_TORQUE_NOISE_RMS_NM, "N·m")
}

/// A sample rate from [`MIN_SAMPLE_RATE_HZ`] to [`MAX_SAMPLE_RATE_HZ`].
pub fn check_sample_rate(field: &'static str, value: f64) -> Result<f64, LimitError> {
    check_range(field, value, MIN_SAMPLE_RATE_HZ, MAX_SAMPLE_RATE_HZ, "Hz")
}

/// An amplitude or RMS angle, in `unit`, from 0 to [`MAX_ABS_ANGLE_DEG`].
pub fn check_angle(
    field: &'static str,
    value: f64,
    unit: crate::units::AngleUnit,
) -> Result<f64, LimitError> {
    check_range(field, value, 0.0, max_abs_angle(unit), unit.symbol())
}

fn check_range(
    field: &'static str,
    value: f64,
    min: f64,
    max: f64,
    unit: &'static str,
) -> Result<f64, LimitError> {
    if value.is_finite() && (min..=max).contains(&value) {
        Ok(value)
    } else {
        Err(LimitError::OutOfRange {
            field,
            value,
            min,
            max,
            unit,
        })
    }
}

/// Refuses a label or condition longer than [`MAX_LABEL_CHARS`]; counts
/// characters only as far as needed.
pub fn check_label(field: &str, text: &str) -> Result<(), LimitError> {
    if text.chars().nth(MAX_LABEL_CHARS).is_some() {
        return Err(LimitError::TextTooLong {
            field: field.into(),
            chars: text.chars().count(),
            max: MAX_LABEL_CHARS,
        });
    }
    Ok(())
}

/// Refuses a list longer than `max`.
pub fn check_count(field: &'static str, count: usize, max: usize) -> Result<(), LimitError> {
    if count > max {
        return Err(LimitError::TooManyItems { field, count, max });
    }
    Ok(())
}

/// A permutation count from 1 to [`MAX_PERMUTATIONS`].
pub fn check_permutations(permutations: usize) -> Result<(), LimitError> {
    if !(1..=MAX_PERMUTATIONS).contains(&permutations) {
        return Err(LimitError::OutOfRange {
            field: "permutations",
            value: permutations as f64,
            min: 1.0,
            max: MAX_PERMUTATIONS as f64,
            unit: "relabellings",
        });
    }
    Ok(())
}

/// Refuses a permutation test over [`MAX_PERMUTATION_WORK`] (relabellings ×
/// FRFs × frequencies), computed in `u128` before any work.
pub fn check_permutation_work(
    permutations: usize,
    members: usize,
    frequencies: usize,
) -> Result<(), LimitError> {
    let work = permutations as u128 * members as u128 * frequencies as u128;
    if work > MAX_PERMUTATION_WORK {
        return Err(LimitError::TooMuchWork {
            field: "permutations",
            work,
            what: format!(
                "{permutations} relabellings × {members} FRFs × {frequencies} frequencies"
            ),
            max: MAX_PERMUTATION_WORK,
        });
    }
    Ok(())
}

/// Refuses a metadata object whose compact JSON exceeds [`MAX_METADATA_BYTES`].
pub fn check_metadata(
    metadata: &serde_json::Map<String, serde_json::Value>,
) -> Result<(), LimitError> {
    let bytes = serde_json::to_vec(metadata).map_or(usize::MAX, |v| v.len());
    if bytes > MAX_METADATA_BYTES {
        return Err(LimitError::MetadataTooLarge {
            bytes,
            max: MAX_METADATA_BYTES,
        });
    }
    Ok(())
}

/// The samples of `cycles` periods of `cycle_samples` plus `extra` (lead-in
/// and lead-out), refused above `max` — computed in `u128`, before anything
/// is generated.
pub fn check_samples(
    field: &'static str,
    cycles: usize,
    cycle_samples: usize,
    extra: u128,
    max: usize,
) -> Result<usize, LimitError> {
    let samples = (cycles as u128) * (cycle_samples as u128) + extra;
    if samples > max as u128 {
        let what = if extra > 0 {
            format!("{cycles} cycles of {cycle_samples} samples plus {extra} lead-in/out")
        } else {
            format!("{cycles} cycles of {cycle_samples} samples")
        };
        return Err(LimitError::TooManySamples {
            field,
            samples,
            what,
            max,
        });
    }
    Ok(samples as usize)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::InputError;
    use crate::units::AngleUnit;

    #[test]
    fn angle_bound_in_each_unit() {
        assert_eq!(max_abs_angle(AngleUnit::Deg), 1e6);
        // 1e6 deg × π/180 = 17 453.292 519 943 295 rad.
        assert!((max_abs_angle(AngleUnit::Rad) - 17_453.292_519_943_295).abs() < 1e-9);
    }

    #[test]
    fn labels_count_characters_not_bytes() {
        let ok: String = "é".repeat(256); // 512 bytes, 256 characters
        assert!(check_label("label", &ok).is_ok());
        let long: String = "x".repeat(257);
        let error = check_label("label", &long).unwrap_err();
        assert_eq!(
            error.to_string(),
            "label: 257 characters is too long; allowed: at most 256 characters"
        );
    }

    #[test]
    fn samples_counted_without_overflow() {
        assert_eq!(check_samples("cycles", 50, 2000, 0, 100_000), Ok(100_000));
        let error = check_samples("cycles", usize::MAX, usize::MAX, 1, 10).unwrap_err();
        assert_eq!(error.field(), "cycles");
        // (2^64 − 1)² + 1 = 2^128 − 2^65 + 2.
        assert!(error
            .to_string()
            .starts_with("cycles: 340282366920938463426481119284349108226 samples"));
    }
}
