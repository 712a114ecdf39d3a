//! Quality checks on a result: what about a trial or a fit makes its numbers
//! less trustworthy than they look. Each check gives a [`Warning`] with a
//! stable code, a severity, a message for people, the measured value and the
//! threshold it was compared with. An FRF carries the checks of the
//! recording and its spectra ([`frf_warnings`]); a fit carries its FRF's
//! and its own ([`fit_warnings`]).
//!
//! Severity `warning` means the result should not be used as it is (a
//! pipeline can stop on it: `swayid fit --strict`); `info` means it is worth
//! knowing but common on good trials. The thresholds are the constants below
//! and are documented in README.md and openapi.yaml.

use crate::fit::FitReport;
use crate::recording::{Cycles, Recording};
use crate::spectral::ideal_prts::ideal_prts;
use crate::spectral::Frf;
use serde::{Deserialize, Serialize};

/// How much a warning matters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Severity {
    /// Worth knowing; common on good trials.
    Info,
    /// The result should not be used as it is.
    Warning,
}

/// The documented warning codes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Code {
    /// One analysed cycle: coherence is 1 by construction and there are no bands.
    OneCycle,
    /// Median γ² of the FRF points up to [`COHERENCE_BAND_HIGH_HZ`] below [`MIN_MEDIAN_COHERENCE`].
    LowCoherence,
    /// Share of response power on harmonics the stimulus does not excite above [`MAX_NONEXCITED_POWER_PCT`].
    HighNonexcitedPower,
    /// Linear trend share of the analysed response power above [`MAX_DRIFT_POWER_PCT`].
    Drift,
    /// The measured stimulus differs from the ideal PRTS by more than [`MAX_STIMULUS_DEVIATION_PCT`] of its power.
    StimulusNotIdeal,
    /// An estimated parameter lies on its lower or upper bound.
    ParameterAtBound,
    /// Relative residual SEM above [`MAX_REL_SEM`].
    PoorlyIdentified,
    /// The closed loop at the reported optimum is unstable.
    UnstableOptimum,
    /// VAF below [`MIN_VAF_PCT`].
    LowVaf,
    /// Explicit cycle windows overlap.
    OverlappingWindows,
    /// The requested frequency range reaches above the Nyquist frequency.
    BandAboveNyquist,
}

impl Code {
    /// The code as written in JSON and in `results.csv`.
    pub fn as_str(self) -> &'static str {
        match self {
            Code::OneCycle => "one_cycle",
            Code::LowCoherence => "low_coherence",
            Code::HighNonexcitedPower => "high_nonexcited_power",
            Code::Drift => "drift",
            Code::StimulusNotIdeal => "stimulus_not_ideal",
            Code::ParameterAtBound => "parameter_at_bound",
            Code::PoorlyIdentified => "poorly_identified",
            Code::UnstableOptimum => "unstable_optimum",
            Code::LowVaf => "low_vaf",
            Code::OverlappingWindows => "overlapping_windows",
            Code::BandAboveNyquist => "band_above_nyquist",
        }
    }
}

/// One finding of a quality check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Warning {
    pub code: Code,
    pub severity: Severity,
    pub message: String,
    /// The measured quantity the check compared (unit in the message); null
    /// when the check is a yes/no.
    pub value: Option<f64>,
    /// The limit it was compared with; null when the check is a yes/no.
    pub threshold: Option<f64>,
}

impl Warning {
    fn new(
        code: Code,
        severity: Severity,
        message: String,
        value: Option<f64>,
        threshold: Option<f64>,
    ) -> Warning {
        Warning {
            code,
            severity,
            message,
            value,
            threshold,
        }
    }
}

/// Least number of analysed cycles for a coherence below 1 and confidence bands.
pub const MIN_CYCLES: usize = 2;
/// Lowest median squared coherence that counts as a usable FRF.
pub const MIN_MEDIAN_COHERENCE: f64 = 0.5;
/// Highest frequency of the points the coherence median is taken over, Hz
/// (the upper end of the default fit band).
pub const COHERENCE_BAND_HIGH_HZ: f64 = crate::fit::DEFAULT_BAND_HZ.1;
/// Largest share of response power, in %, off the excited harmonics.
pub const MAX_NONEXCITED_POWER_PCT: f64 = 25.0;
/// Largest share of the analysed response power, in %, in a linear trend.
pub const MAX_DRIFT_POWER_PCT: f64 = 10.0;
/// Largest share of the measured cycle-averaged stimulus power, in %, that
/// the best-scaled ideal PRTS leaves unexplained.
pub const MAX_STIMULUS_DEVIATION_PCT: f64 = 10.0;
/// Largest relative residual SEM of a well identified parameter.
pub const MAX_REL_SEM: f64 = 1.0;
/// Parameters that most real trials identify weakly: `poorly_identified` is
/// `info` for them, `warning` for every other parameter.
pub const WEAKLY_IDENTIFIED: [&str; 2] = ["tau_f", "Kf"];
/// Lowest VAF, in %, of a usable fit.
pub const MIN_VAF_PCT: f64 = 50.0;

/// The checks of a recording and its FRF: cycles, coherence, power off the
/// excited lines, drift, the measured stimulus against the ideal PRTS,
/// overlapping windows and a requested range above Nyquist.
pub fn frf_warnings(
    recording: &Recording,
    frf: &Frf,
    requested_f_max_hz: Option<f64>,
) -> Vec<Warning> {
    let mut warnings = Vec::new();
    warnings.extend(one_cycle(frf.cycles_analysed));
    warnings.extend(low_coherence(
        frf.frequencies.iter().map(|p| (p.f_hz, p.coherence)),
    ));
    warnings.extend(high_nonexcited_power(frf.nonexcited_power_pct));
    warnings.extend(drift(recording, &frf.cycles, frf.detrend_slope_per_s));
    warnings.extend(stimulus_not_ideal(
        recording,
        &frf.cycle_average.stimulus_rad,
    ));
    warnings.extend(overlapping_windows(&frf.cycles));
    if let Some(f_max) = requested_f_max_hz {
        warnings.extend(above_nyquist("f_max_hz", f_max, frf.sample_rate_hz));
    }
    warnings
}

/// The checks of a fit (parameters on bounds, poorly identified parameters,
/// VAF, a band above Nyquist when the sample rate is known), after the
/// `inherited` ones of its FRF.
pub fn fit_warnings(
    inherited: &[Warning],
    report: &FitReport,
    sample_rate_hz: Option<f64>,
) -> Vec<Warning> {
    let mut warnings = inherited.to_vec();
    warnings.extend(unstable_optimum(report));
    warnings.extend(parameter_checks(report));
    warnings.extend(low_vaf(report.vaf_pct));
    if let Some(fs) = sample_rate_hz {
        warnings.extend(above_nyquist("band_hz", report.band_hz[1], fs));
    }
    warnings
}

/// The reported optimum's closed loop is unstable: no start reached a
/// stable one (or `allow_unstable` kept an unstable one). The periodic
/// steady state the VAF compares against does not exist there.
fn unstable_optimum(report: &FitReport) -> Option<Warning> {
    (!report.stable).then(|| {
        let why = report.stability_note.as_deref().unwrap_or("unstable closed loop");
        Warning::new(
            Code::UnstableOptimum,
            Severity::Warning,
            format!("the closed loop at the reported parameters is unstable ({why}); the parameters do not describe a subject who stands, and the VAF is not meaningful"),
            None,
            None,
        )
    })
}

/// `true` when any entry has severity `warning`.
pub fn any_warning(warnings: &[Warning]) -> bool {
    warnings.iter().any(|w| w.severity == Severity::Warning)
}

/// The codes joined with `;` (the `warnings` column of `results.csv`).
pub fn codes(warnings: &[Warning]) -> String {
    warnings
        .iter()
        .map(|w| w.code.as_str())
        .collect::<Vec<_>>()
        .join(";")
}

fn one_cycle(cycles_analysed: usize) -> Option<Warning> {
    (cycles_analysed < MIN_CYCLES).then(|| {
        Warning::new(
            Code::OneCycle,
            Severity::Warning,
            format!("{cycles_analysed} cycle analysed: the coherence is 1 by construction and there are no confidence bands; record at least {MIN_CYCLES} cycles after the skipped ones (skip_cycles, cycle_starts)"),
            Some(cycles_analysed as f64),
            Some(MIN_CYCLES as f64),
        )
    })
}

/// The checks of FRF points given directly (no recording behind them): the
/// coherence, when the points give it (a point without one has γ² = 1).
pub fn frf_points_warnings(points: &crate::frf_points::FrfPoints) -> Vec<Warning> {
    low_coherence(points.points.iter().map(|p| (p.f_hz, p.coherence_or_one())))
        .into_iter()
        .collect()
}

/// Median γ² of the points (f in Hz, γ²) at or below [`COHERENCE_BAND_HIGH_HZ`].
fn low_coherence(points: impl IntoIterator<Item = (f64, f64)>) -> Option<Warning> {
    let mut values: Vec<f64> = points
        .into_iter()
        .filter(|&(f_hz, _)| f_hz <= COHERENCE_BAND_HIGH_HZ * (1.0 + 1e-12))
        .map(|(_, coherence)| coherence)
        .collect();
    let median = median(&mut values)?;
    (median < MIN_MEDIAN_COHERENCE).then(|| {
        Warning::new(
            Code::LowCoherence,
            Severity::Warning,
            format!("median squared coherence {median:.3} of the {} FRF points up to {COHERENCE_BAND_HIGH_HZ} Hz is below {MIN_MEDIAN_COHERENCE}: most of the sway is not explained by the stimulus", values.len()),
            Some(median),
            Some(MIN_MEDIAN_COHERENCE),
        )
    })
}

fn median(values: &mut [f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let mid = values.len() / 2;
    Some(if values.len() % 2 == 0 {
        (values[mid - 1] + values[mid]) / 2.0
    } else {
        values[mid]
    })
}

fn high_nonexcited_power(nonexcited_pct: f64) -> Option<Warning> {
    (nonexcited_pct > MAX_NONEXCITED_POWER_PCT).then(|| {
        Warning::new(
            Code::HighNonexcitedPower,
            Severity::Warning,
            format!("{nonexcited_pct:.1} % of the response power lies on harmonics the stimulus does not excite (limit {MAX_NONEXCITED_POWER_PCT} %): a nonlinear or non-stationary response, or a wrong cycle length"),
            Some(nonexcited_pct),
            Some(MAX_NONEXCITED_POWER_PCT),
        )
    })
}

/// Slope of the analysed response in (recording unit) per sample, from the
/// means of the analysed windows: a window of a periodic signal has the same
/// mean wherever it starts, so the differences between window means are the
/// trend's alone. Least squares over the windows' starts; `None` with fewer
/// than two distinct starts.
pub fn trend_slope_per_sample(response: &[f64], cycles: &Cycles) -> Option<f64> {
    let n = cycles.cycle_samples;
    let starts = &cycles.response_starts;
    if starts.len() < 2 {
        return None;
    }
    let means: Vec<f64> = starts
        .iter()
        .map(|&s| response[s..s + n].iter().sum::<f64>() / n as f64)
        .collect();
    let count = starts.len() as f64;
    let start_mean = starts.iter().map(|&s| s as f64).sum::<f64>() / count;
    let value_mean = means.iter().sum::<f64>() / count;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (&s, m) in starts.iter().zip(&means) {
        let ds = s as f64 - start_mean;
        sxy += ds * (m - value_mean);
        sxx += ds * ds;
    }
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Share in % of the analysed response's power (about its mean) that a line
/// of `slope` per sample accounts for, over the analysed samples.
fn trend_share_pct(response: &[f64], cycles: &Cycles, slope: f64) -> Option<f64> {
    let count = (cycles.response_starts.len() * cycles.cycle_samples) as f64;
    let (mut t_sum, mut y_sum) = (0.0, 0.0);
    for_each_analysed(response, cycles, |t, y| {
        t_sum += t;
        y_sum += y;
    });
    let (t_mean, y_mean) = (t_sum / count, y_sum / count);
    let (mut t_var, mut y_var) = (0.0, 0.0);
    for_each_analysed(response, cycles, |t, y| {
        t_var += (t - t_mean).powi(2);
        y_var += (y - y_mean).powi(2);
    });
    (y_var > 0.0).then(|| 100.0 * slope * slope * t_var / y_var)
}

/// Calls `visit(t, y)` for every analysed sample in order, `t` its index in
/// the recording: window by window over slices rather than one chained
/// iterator, so the sums above take no iterator step per sample.
fn for_each_analysed(response: &[f64], cycles: &Cycles, mut visit: impl FnMut(f64, f64)) {
    let n = cycles.cycle_samples;
    for &start in &cycles.response_starts {
        for (i, &y) in response[start..start + n].iter().enumerate() {
            visit((start + i) as f64, y);
        }
    }
}

/// The trend of the response before any detrending; `removed_slope` is the
/// slope already taken out (`detrend = linear`), when it was.
fn drift(recording: &Recording, cycles: &Cycles, removed_slope: Option<f64>) -> Option<Warning> {
    let slope = trend_slope_per_sample(&recording.response, cycles)?;
    let share = trend_share_pct(&recording.response, cycles, slope)?;
    if share <= MAX_DRIFT_POWER_PCT {
        return None;
    }
    let per_minute = slope * recording.sample_rate_hz * 60.0;
    let unit = recording.unit.symbol();
    Some(match removed_slope {
        Some(_) => Warning::new(
            Code::Drift,
            Severity::Info,
            format!("the response drifted by {per_minute:.3} {unit}/min ({share:.1} % of its power, limit {MAX_DRIFT_POWER_PCT} %); the line was removed (detrend = linear)"),
            Some(share),
            Some(MAX_DRIFT_POWER_PCT),
        ),
        None => Warning::new(
            Code::Drift,
            Severity::Warning,
            format!("the response drifts by {per_minute:.3} {unit}/min, {share:.1} % of its power (limit {MAX_DRIFT_POWER_PCT} %), which biases the FRF at the lowest frequencies; use detrend = linear (--detrend linear)"),
            Some(share),
            Some(MAX_DRIFT_POWER_PCT),
        ),
    })
}

/// The measured cycle-averaged stimulus against the ideal PRTS period (when
/// both a recorded stimulus and its `prts` are known): the share of the
/// measured power (about its mean) that the best-scaled ideal signal leaves
/// unexplained, 100·(1 − ρ²) with ρ their correlation.
fn stimulus_not_ideal(recording: &Recording, measured: &[f64]) -> Option<Warning> {
    recording.stimulus.as_ref()?;
    let spec = recording.prts_spec()?;
    let ideal = ideal_prts(spec, recording.sample_rate_hz, measured.len())?;
    let ideal = &ideal.position;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (mean_a, mean_b) = (mean(measured), mean(ideal));
    // The sums of products of the centred signals, each in sample order.
    let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
    for (x, y) in measured.iter().zip(ideal) {
        let (a, b) = (x - mean_a, y - mean_b);
        ab += a * b;
        aa += a * a;
        bb += b * b;
    }
    if aa == 0.0 || bb == 0.0 {
        return None;
    }
    let deviation = 100.0 * (1.0 - ab * ab / (aa * bb)).max(0.0);
    (deviation > MAX_STIMULUS_DEVIATION_PCT).then(|| {
        Warning::new(
            Code::StimulusNotIdeal,
            Severity::Warning,
            format!("{deviation:.1} % of the measured stimulus power (cycle average) is not explained by the ideal PRTS of `prts` (limit {MAX_STIMULUS_DEVIATION_PCT} %): check prts, start_sample or stimulus_lag_samples"),
            Some(deviation),
            Some(MAX_STIMULUS_DEVIATION_PCT),
        )
    })
}

fn overlapping_windows(cycles: &Cycles) -> Option<Warning> {
    let mut starts = cycles.response_starts.clone();
    starts.sort_unstable();
    let gap = starts.windows(2).map(|w| w[1] - w[0]).min()?;
    let n = cycles.cycle_samples;
    (gap < n).then(|| {
        Warning::new(
            Code::OverlappingWindows,
            Severity::Warning,
            format!("cycle_starts has windows only {gap} samples apart with {n} samples per cycle: overlapping windows share samples, so the cycles are not independent and the coherence and bands are too optimistic"),
            Some(gap as f64),
            Some(n as f64),
        )
    })
}

fn above_nyquist(field: &str, f_hz: f64, sample_rate_hz: f64) -> Option<Warning> {
    let nyquist = sample_rate_hz / 2.0;
    (f_hz > nyquist).then(|| {
        Warning::new(
            Code::BandAboveNyquist,
            Severity::Warning,
            format!("{field} reaches {f_hz} Hz, above the Nyquist frequency {nyquist} Hz of the {sample_rate_hz} Hz recording: nothing is measured there"),
            Some(f_hz),
            Some(nyquist),
        )
    })
}

fn parameter_checks(report: &FitReport) -> Vec<Warning> {
    let mut warnings = Vec::new();
    for p in report.parameters.0.iter().filter(|p| !p.fixed) {
        let unit = if p.unit.is_empty() { "" } else { &p.unit };
        if p.at_bound {
            warnings.push(Warning::new(
                Code::ParameterAtBound,
                Severity::Warning,
                format!("{} = {} {unit} lies on its bounds [{}, {}]: the optimum may lie outside; widen the bounds or fix the parameter", p.id, p.value, p.lower, p.upper),
                Some(p.value),
                Some(if (p.value - p.lower).abs() <= (p.upper - p.value).abs() { p.lower } else { p.upper }),
            ));
        }
        if let Some(rel) = p.rel_sem_residual.filter(|&r| r > MAX_REL_SEM) {
            let severity = if WEAKLY_IDENTIFIED.contains(&p.id.as_str()) {
                Severity::Info
            } else {
                Severity::Warning
            };
            warnings.push(Warning::new(
                Code::PoorlyIdentified,
                severity,
                format!("{}: relative residual SEM {:.0} % (limit {:.0} %): the data hardly determine it; consider fixing it", p.id, 100.0 * rel, 100.0 * MAX_REL_SEM),
                Some(rel),
                Some(MAX_REL_SEM),
            ));
        }
    }
    warnings
}

fn low_vaf(vaf_pct: Option<f64>) -> Option<Warning> {
    let vaf = vaf_pct?;
    (vaf < MIN_VAF_PCT).then(|| {
        Warning::new(
            Code::LowVaf,
            Severity::Warning,
            format!("VAF {vaf:.1} % is below {MIN_VAF_PCT} %: the fitted model does not reproduce the cycle-averaged sway"),
            Some(vaf),
            Some(MIN_VAF_PCT),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&mut []), None);
    }

    #[test]
    fn trend_slope_ignores_the_periodic_part() {
        // Period 4 (1, −1, 2, −2) plus 0.5 per sample over three cycles.
        let periodic = [1.0, -1.0, 2.0, -2.0];
        let response: Vec<f64> = (0..12).map(|i| periodic[i % 4] + 0.5 * i as f64).collect();
        let cycles = Cycles {
            cycle_samples: 4,
            response_starts: vec![0, 4, 8],
            stimulus_starts: vec![0, 4, 8],
            samples: 12,
            duration_s: 12.0,
            cycles_found: 3,
            cycles_skipped: 0,
            cycles_analysed: 3,
            ignored_trailing_samples: 0,
        };
        let slope = trend_slope_per_sample(&response, &cycles).unwrap();
        assert!((slope - 0.5).abs() < 1e-15, "{slope}");
        // By hand: t over 0…11 has Σ(t − 5.5)² = 143; the response about
        // its mean 2.75 has Σp² = 30, the line 0.25·143 = 35.75 and the
        // cross term 2·0.5·Σ p·(t − 5.5) = −9: 56.75 in all.
        let share = trend_share_pct(&response, &cycles, 0.5).unwrap();
        let by_hand = 100.0 * 0.25 * 143.0 / 56.75;
        assert!((share - by_hand).abs() < 1e-12, "{share} {by_hand}");
    }

    #[test]
    fn codes_join_with_semicolons() {
        let w = |code| Warning::new(code, Severity::Info, String::new(), None, None);
        assert_eq!(
            codes(&[w(Code::OneCycle), w(Code::LowVaf)]),
            "one_cycle;low_vaf"
        );
        let json = serde_json::to_string(&w(Code::HighNonexcitedPower)).unwrap();
        assert!(
            json.contains(r#""code":"high_nonexcited_power","severity":"info""#),
            "{json}"
        );
    }
}
