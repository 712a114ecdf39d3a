//! Group averages, the seed paper's analysis: FRFs and coherences averaged
//! across participants of one condition, and the model fitted to the
//! averaged FRF (with the VAF against the mean of the cycle-averaged series).
//!
//! H is averaged as a complex number (so that phase scatter lowers the mean
//! gain, as averaging spectra does), γ² arithmetically. The spread across
//! subjects is the sample SD of the individual gains and of the individual
//! phases about the mean phase (each deviation taken within ±180°).

use crate::anthropometrics::Body;
use crate::cancel::Cancel;
use crate::fit::{fit_with_vaf, FitError, FitOptions, FitReport, FrfData};
use crate::model::Model;
use crate::spectral::{unwrap_phase_deg, CycleAverage, Frf, FrfPoint};
use num_complex::Complex64;
use serde::Serialize;

/// Frequencies closer than this (relative) count as the same grid point.
const GRID_TOLERANCE: f64 = 1e-9;

/// One point of the averaged FRF with the spread across subjects.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupPoint {
    /// The complex mean of H, its gain and (unwrapped) phase, the mean γ²,
    /// and the mean PSDs; the bands are null (see the SDs instead).
    #[serde(flatten)]
    pub mean: FrfPoint,
    /// Sample SD of the individual gains (unitless); null for one member.
    pub gain_sd: Option<f64>,
    /// Sample SD of the individual phases about the mean phase, in degrees.
    pub phase_sd_deg: Option<f64>,
    /// Sample SD of the individual coherences.
    pub coherence_sd: Option<f64>,
}

/// The averaged FRF of a group.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupFrf {
    pub label: String,
    /// The members' names, in the order given.
    pub members: Vec<String>,
    pub frequencies: Vec<GroupPoint>,
    /// Mean of the members' even-harmonic response power shares, in %.
    pub even_harmonic_power_pct: f64,
    /// Mean of the members' cycle-averaged stimulus and response (radians);
    /// what the group fit's VAF compares against.
    #[serde(skip)]
    pub cycle_average: CycleAverage,
}

impl GroupFrf {
    /// The averaged points as the spectral FRF type (for plotting).
    pub fn mean_points(&self) -> Vec<FrfPoint> {
        self.frequencies.iter().map(|p| p.mean.clone()).collect()
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GroupError {
    #[error("recording_ids: a group needs at least one recording")]
    Empty,
    #[error("{0}")]
    Limit(#[from] crate::limits::LimitError),
    #[error("recording_ids: {differing:?} do not share the frequency grid of {reference:?} ({reason}); a group's recordings must have the same cycle length, sample rate, frequency limit and binning")]
    GridMismatch {
        reference: String,
        differing: Vec<String>,
        reason: GridDifference,
    },
}

/// How a member's frequency grid differs from the reference member's.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridDifference {
    #[error("{points} frequency points against {reference_points}")]
    Points {
        points: usize,
        reference_points: usize,
    },
    #[error("{f_hz} Hz against {reference_f_hz} Hz")]
    Frequency { f_hz: f64, reference_f_hz: f64 },
    /// An FRF over a torque (rad/(N·m)) beside one over an angle (unitless).
    #[error("stimulus_kind {kind} against {reference_kind} (an FRF over a torque is in rad/(N·m), over an angle unitless)")]
    StimulusKind {
        kind: crate::units::StimulusKind,
        reference_kind: crate::units::StimulusKind,
    },
    #[error("cycles of {cycle_samples} samples at {sample_rate_hz} Hz against {reference_cycle_samples} at {reference_sample_rate_hz} Hz")]
    Cycles {
        cycle_samples: usize,
        sample_rate_hz: f64,
        reference_cycle_samples: usize,
        reference_sample_rate_hz: f64,
    },
}

impl crate::error::InputError for GroupError {
    fn field(&self) -> std::borrow::Cow<'_, str> {
        match self {
            GroupError::Limit(e) => e.field(),
            _ => "recording_ids".into(),
        }
    }
}

/// The group's label and member count within [`crate::limits`]; callers
/// check this before they load or analyse any member.
pub fn check_group_size(label: &str, members: usize) -> Result<(), GroupError> {
    crate::limits::check_label("label", label)?;
    crate::limits::check_count("recording_ids", members, crate::limits::MAX_GROUP_MEMBERS)?;
    Ok(())
}

/// Why `frf` is not on the grid of `reference`, if it is not.
fn grid_difference(reference: &Frf, frf: &Frf) -> Option<GridDifference> {
    if reference.stimulus_kind != frf.stimulus_kind {
        return Some(GridDifference::StimulusKind {
            kind: frf.stimulus_kind,
            reference_kind: reference.stimulus_kind,
        });
    }
    let f_hz = |frf: &Frf| frf.frequencies.iter().map(|p| p.f_hz).collect::<Vec<_>>();
    if let Some(difference) = frequency_difference(&f_hz(reference), &f_hz(frf)) {
        return Some(difference);
    }
    let (ra, rb) = (&reference.cycle_average, &frf.cycle_average);
    if ra.stimulus_rad.len() != rb.stimulus_rad.len() || ra.sample_rate_hz != rb.sample_rate_hz {
        return Some(GridDifference::Cycles {
            cycle_samples: rb.stimulus_rad.len(),
            sample_rate_hz: rb.sample_rate_hz,
            reference_cycle_samples: ra.stimulus_rad.len(),
            reference_sample_rate_hz: ra.sample_rate_hz,
        });
    }
    None
}

/// Why the frequencies `f_hz` are not those of `reference` (in Hz), if they
/// are not: another count, or a frequency more than [`GRID_TOLERANCE`]
/// (relative) away. Shared with [`crate::frf_stats`], whose sets of FRFs
/// must share their frequencies as a group's members do.
pub(crate) fn frequency_difference(reference: &[f64], f_hz: &[f64]) -> Option<GridDifference> {
    if reference.len() != f_hz.len() {
        return Some(GridDifference::Points {
            points: f_hz.len(),
            reference_points: reference.len(),
        });
    }
    reference
        .iter()
        .zip(f_hz)
        .find(|(a, b)| (*a - *b).abs() > GRID_TOLERANCE * a.abs())
        .map(|(&a, &b)| GridDifference::Frequency {
            f_hz: b,
            reference_f_hz: a,
        })
}

/// Sample SD (n − 1); `None` for fewer than two values.
fn sample_sd(values: &[f64]) -> Option<f64> {
    let n = values.len();
    if n < 2 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    Some((values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt())
}

fn mean_of(series: impl Iterator<Item = f64>, n: usize) -> f64 {
    series.sum::<f64>() / n as f64
}

/// Averages the FRFs of `members` (name, FRF), which must share their grid.
pub fn group_average(label: &str, members: &[(&str, &Frf)]) -> Result<GroupFrf, GroupError> {
    check_group_size(label, members.len())?;
    let (&(reference_name, reference), rest) = members.split_first().ok_or(GroupError::Empty)?;
    let mut reason = None;
    let differing: Vec<String> = rest
        .iter()
        .filter_map(|(name, frf)| {
            let why = grid_difference(reference, frf)?;
            reason.get_or_insert(why);
            Some(name.to_string())
        })
        .collect();
    if let Some(reason) = reason {
        return Err(GroupError::GridMismatch {
            reference: reference_name.to_string(),
            differing,
            reason,
        });
    }
    let n = members.len();
    let mut frequencies = Vec::with_capacity(reference.frequencies.len());
    for (k, first) in reference.frequencies.iter().enumerate() {
        let points: Vec<&FrfPoint> = members.iter().map(|(_, frf)| &frf.frequencies[k]).collect();
        let h = points.iter().map(|p| p.h()).sum::<Complex64>() / n as f64;
        let mean_phase = h.arg().to_degrees();
        let gains: Vec<f64> = points.iter().map(|p| p.gain).collect();
        let deviations: Vec<f64> = points
            .iter()
            .map(|p| {
                let d = p.phase_deg - mean_phase;
                d - 360.0 * (d / 360.0).round()
            })
            .collect();
        let coherences: Vec<f64> = points.iter().map(|p| p.coherence).collect();
        // The spread is about the mean phase, so the deviations' own mean is
        // not subtracted a second time: SD = sqrt(Σd²/(n − 1)).
        let phase_sd_deg = (n >= 2)
            .then(|| (deviations.iter().map(|d| d * d).sum::<f64>() / (n - 1) as f64).sqrt());
        frequencies.push(GroupPoint {
            mean: FrfPoint {
                f_hz: mean_of(points.iter().map(|p| p.f_hz), n),
                re: h.re,
                im: h.im,
                gain: h.norm(),
                phase_deg: mean_phase,
                coherence: mean_of(coherences.iter().copied(), n),
                gain_ci95: None,
                phase_ci95_deg: None,
                harmonics: first.harmonics.clone(),
                stimulus_psd: mean_of(points.iter().map(|p| p.stimulus_psd), n),
                response_psd: mean_of(points.iter().map(|p| p.response_psd), n),
            },
            gain_sd: sample_sd(&gains),
            phase_sd_deg,
            coherence_sd: sample_sd(&coherences),
        });
    }
    let mut means: Vec<FrfPoint> = frequencies.iter().map(|p| p.mean.clone()).collect();
    unwrap_phase_deg(&mut means);
    for (point, unwrapped) in frequencies.iter_mut().zip(means) {
        point.mean.phase_deg = unwrapped.phase_deg;
    }
    let samples = reference.cycle_average.stimulus_rad.len();
    let mean_series = |series: fn(&CycleAverage) -> &Vec<f64>| -> Vec<f64> {
        (0..samples)
            .map(|i| {
                mean_of(
                    members.iter().map(|(_, frf)| series(&frf.cycle_average)[i]),
                    n,
                )
            })
            .collect()
    };
    Ok(GroupFrf {
        label: label.to_string(),
        members: members.iter().map(|(name, _)| name.to_string()).collect(),
        frequencies,
        even_harmonic_power_pct: mean_of(members.iter().map(|(_, f)| f.even_harmonic_power_pct), n),
        cycle_average: CycleAverage {
            sample_rate_hz: reference.cycle_average.sample_rate_hz,
            stimulus_rad: mean_series(|c| &c.stimulus_rad),
            response_rad: mean_series(|c| &c.response_rad),
        },
    })
}

/// The mean of the members' bodies (m, h, J each averaged): the pendulum the
/// group's averaged FRF is fitted with.
pub fn mean_body(bodies: &[Body]) -> Option<Body> {
    let n = bodies.len();
    (n > 0).then(|| Body {
        m_kg: mean_of(bodies.iter().map(|b| b.m_kg), n),
        h_m: mean_of(bodies.iter().map(|b| b.h_m), n),
        j_kgm2: mean_of(bodies.iter().map(|b| b.j_kgm2), n),
    })
}

/// `model` fitted to the group's averaged FRF, with the VAF against the mean
/// cycle-averaged series.
pub fn fit_group(
    group: &GroupFrf,
    model: &dyn Model,
    body: &Body,
    options: &FitOptions,
    cancel: &Cancel,
) -> Result<FitReport, FitError> {
    let data = FrfData::from_points(group.frequencies.iter().map(|p| &p.mean));
    fit_with_vaf(model, body, &data, &group.cycle_average, options, cancel)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::InputError;
    use crate::recording::Recording;
    use crate::spectral::{frequency_response, FrfOptions};

    /// A square-wave stimulus with the response `gain` × stimulus delayed by
    /// `delay` samples (cycle of 8 samples, 3 cycles).
    fn frf(gain: f64, delay: usize, fs: f64) -> Frf {
        let n = 8;
        let stimulus: Vec<f64> = (0..3 * n)
            .map(|i| if i % n < n / 2 { 1.0 } else { -1.0 })
            .collect();
        let response: Vec<f64> = (0..3 * n)
            .map(|i| gain * stimulus[(i + 3 * n - delay) % (3 * n)])
            .collect();
        let mut recording = Recording::new(fs, stimulus, response);
        recording.cycle_samples = Some(n);
        frequency_response(&recording, &FrfOptions::default()).unwrap()
    }

    #[test]
    fn complex_mean_and_spread_by_hand() {
        // Gains 1 and 3, no delay: H = 1 and 3 on every harmonic → mean 2,
        // gain SD sqrt(((1−2)² + (3−2)²)/1) = √2, phase 0 with SD 0.
        let a = frf(1.0, 0, 8.0);
        let b = frf(3.0, 0, 8.0);
        let group = group_average("g", &[("a", &a), ("b", &b)]).unwrap();
        assert_eq!(group.members, vec!["a", "b"]);
        for p in &group.frequencies {
            assert!((p.mean.re - 2.0).abs() < 1e-12 && p.mean.im.abs() < 1e-12);
            assert!((p.gain_sd.unwrap() - 2f64.sqrt()).abs() < 1e-12);
            assert!(p.phase_sd_deg.unwrap().abs() < 1e-9);
            assert!((p.mean.coherence - 1.0).abs() < 1e-12);
        }
        // A response delayed by one sample of eight has phase −45° at
        // harmonic 1; with an undelayed member the complex mean is
        // (1 + e^{−iπ/4})/2: gain cos(22.5°) = 0.92388, phase −22.5°, and each
        // phase deviates 22.5° from it: SD sqrt(2·22.5²/1) = 31.8198°.
        let c = frf(1.0, 1, 8.0);
        let group = group_average("g", &[("a", &a), ("c", &c)]).unwrap();
        let first = &group.frequencies[0];
        assert!((first.mean.gain - 22.5f64.to_radians().cos()).abs() < 1e-12);
        assert!((first.mean.phase_deg + 22.5).abs() < 1e-9);
        assert!((first.phase_sd_deg.unwrap() - 31.819805).abs() < 1e-5);
        // The mean cycle average is the mean of the two responses.
        let want = (a.cycle_average.response_rad[1] + c.cycle_average.response_rad[1]) / 2.0;
        assert!((group.cycle_average.response_rad[1] - want).abs() < 1e-15);
    }

    #[test]
    fn a_different_grid_names_the_recordings() {
        let a = frf(1.0, 0, 8.0);
        let b = frf(1.0, 0, 16.0);
        let c = frf(2.0, 0, 8.0);
        let e = group_average("g", &[("a", &a), ("b", &b), ("c", &c)]).unwrap_err();
        match &e {
            GroupError::GridMismatch {
                reference,
                differing,
                reason,
            } => {
                assert_eq!(reference, "a");
                assert_eq!(differing, &vec!["b".to_string()]);
                // The same 8-sample cycle at 16 Hz instead of 8 Hz: the
                // fundamental is 2 Hz, not 1 Hz (same number of points).
                assert_eq!(
                    reason,
                    &GridDifference::Frequency {
                        f_hz: 2.0,
                        reference_f_hz: 1.0
                    }
                );
                assert_eq!(reason.to_string(), "2 Hz against 1 Hz");
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(e.field(), "recording_ids");
        assert_eq!(group_average("g", &[]).unwrap_err(), GroupError::Empty);
    }

    #[test]
    fn mean_body_averages_each_quantity() {
        let body = mean_body(&[
            Body {
                m_kg: 70.0,
                h_m: 1.0,
                j_kgm2: 80.0,
            },
            Body {
                m_kg: 80.0,
                h_m: 0.9,
                j_kgm2: 60.0,
            },
        ])
        .unwrap();
        assert_eq!((body.m_kg, body.h_m, body.j_kgm2), (75.0, 0.95, 70.0));
        assert_eq!(mean_body(&[]), None);
    }
}
