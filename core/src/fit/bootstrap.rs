//! The cycle bootstrap: percentile, basic and expanded basic 95 % intervals
//! and the bias estimate of the fitted parameters from refits to resampled
//! FRFs. A resample draws as many cycles as were
//! analysed, with replacement, from the analysed cycles; its FRF is that of
//! the cycles drawn (the caller's `frf_of`, e.g.
//! [`crate::spectral::CycleSpectra::frf_points`]); the model is refitted to
//! it from the reported optimum (one start: the optimum as initial values,
//! the request's bounds, fixed values and band). Not in the seed paper:
//! added because eq. 7 overstates the spread (docs/sem-calibration.md), and
//! its `sem` is kept as the paper defines it.
//!
//! Deterministic for a seed whatever the number of threads: resample i's
//! draw comes from stream i of a ChaCha8 generator seeded with the seed (as
//! the simulator's noise does), and each resample's refit depends on
//! nothing else.

use super::{fit, FitError, FitOptions, FitReport, FrfData};
use crate::cancel::Cancel;
use crate::error::{ErrorKind, InputError};
use crate::model::Model;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::de::{MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::borrow::Cow;
use std::fmt;

/// Resamples when `bootstrap` is asked for without a count (`--bootstrap`).
pub const DEFAULT_RESAMPLES: usize = 200;
/// Seed when none is given.
pub const DEFAULT_SEED: u64 = 0;
/// The intervals' coverage: the 2.5 % and 97.5 % percentiles.
pub const LEVEL: f64 = 0.95;

/// A bootstrap as asked for: `resamples` refits from the draws of `seed`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bootstrap {
    /// 1 to [`crate::limits::MAX_BOOTSTRAP_RESAMPLES`].
    pub resamples: usize,
    pub seed: u64,
}

/// The request's `bootstrap` (resamples) and `bootstrap_seed` members, as
/// the HTTP fit request, the command line and Python give them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BootstrapRequest {
    pub bootstrap: Option<usize>,
    pub bootstrap_seed: Option<u64>,
}

impl BootstrapRequest {
    /// The bootstrap asked for, checked against its bound; `None` when not
    /// asked for.
    pub fn checked(self) -> Result<Option<Bootstrap>, BootstrapError> {
        let max = crate::limits::MAX_BOOTSTRAP_RESAMPLES;
        match (self.bootstrap, self.bootstrap_seed) {
            (None, None) => Ok(None),
            (None, Some(_)) => Err(BootstrapError::SeedWithoutResamples),
            (Some(resamples), _) if !(1..=max).contains(&resamples) => {
                Err(BootstrapError::ResamplesOutOfRange {
                    value: resamples,
                    max,
                })
            }
            (Some(resamples), seed) => Ok(Some(Bootstrap {
                resamples,
                seed: seed.unwrap_or(DEFAULT_SEED),
            })),
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BootstrapError {
    #[error("bootstrap: {value} resamples; allowed: 1 to {max}")]
    ResamplesOutOfRange { value: usize, max: usize },
    #[error("bootstrap_seed: given without bootstrap (the number of resamples, e.g. 200)")]
    SeedWithoutResamples,
    /// The fit has no cycles to resample (FRF points, a group, a joint fit).
    #[error("bootstrap: resamples the analysed cycles of one recording, and {what} has none; fit a recording, or leave bootstrap out")]
    NoCycles { what: &'static str },
    #[error("bootstrap: the recording has {cycles} analysed cycle; resampling needs at least 2 (record more cycles, or skip fewer with skip_cycles)")]
    TooFewCycles { cycles: usize },
}

impl InputError for BootstrapError {
    fn field(&self) -> Cow<'_, str> {
        match self {
            BootstrapError::SeedWithoutResamples => "bootstrap_seed".into(),
            _ => "bootstrap".into(),
        }
    }

    fn kind(&self) -> ErrorKind {
        ErrorKind::Invalid
    }
}

/// What the report states of a bootstrap.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct BootstrapSummary {
    pub resamples: usize,
    pub seed: u64,
    /// Resamples whose refit failed or ended on an unstable loop (when the
    /// fit keeps to stable optima); the intervals come from the others.
    pub failed: usize,
}

/// A value per free parameter, in model order, serialised as a map from
/// identifier to the value (null when no resample succeeded).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ByParameter<T>(pub Vec<(String, Option<T>)>);

/// 95 % intervals `[lower, upper]` in each parameter's unit.
pub type Intervals = ByParameter<[f64; 2]>;

impl<T: Copy> ByParameter<T> {
    pub fn get(&self, id: &str) -> Option<T> {
        self.0.iter().find(|(i, _)| i == id).and_then(|(_, v)| *v)
    }
}

impl<T: Serialize> Serialize for ByParameter<T> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (id, interval) in &self.0 {
            map.serialize_entry(id, interval)?;
        }
        map.end()
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for ByParameter<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct ByParameterVisitor<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for ByParameterVisitor<T> {
            type Value = ByParameter<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a map from parameter identifier to a value or null")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<ByParameter<T>, A::Error> {
                let mut values = Vec::new();
                while let Some(entry) = map.next_entry::<String, Option<T>>()? {
                    values.push(entry);
                }
                Ok(ByParameter(values))
            }
        }
        deserializer.deserialize_map(ByParameterVisitor(std::marker::PhantomData))
    }
}

/// What the bootstrap gives per free parameter.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BootstrapIntervals {
    /// Percentile intervals [q₂.₅, q₉₇.₅] of the resamples' estimates
    /// (Efron & Tibshirani 1993, ch. 13).
    pub percentile: Intervals,
    /// Basic (reverse-percentile) intervals [2θ̂ − q₉₇.₅, 2θ̂ − q₂.₅]
    /// (Davison & Hinkley 1997, eq. 5.6): they take the resamples'
    /// deviations θ* − θ̂ as those of θ̂ from the truth, so a bias the
    /// estimator adds at each refit is taken off rather than added again.
    pub basic: Intervals,
    /// The basic intervals widened for the few cycles resampled: each end's
    /// deviation from θ̂ times [`small_sample_expansion`] of the cycles
    /// analysed.
    pub expanded: Intervals,
    /// The bootstrap's bias estimate, mean(θ*) − θ̂ (Efron & Tibshirani
    /// 1993, eq. 10.2).
    pub bias: ByParameter<f64>,
}

/// The factor by which the bootstrap's deviations from θ̂ are widened when
/// m units (cycles) are resampled: sqrt(m/(m − 1)) · t_{m−1}(0.975) /
/// z(0.975). Resampling m units gives the plug-in variance, (m − 1)/m of
/// the unbiased one (Davison & Hinkley 1997, §5.2), and an estimate from m
/// units studentised by its own spread follows Student's t with m − 1
/// degrees of freedom, not the normal law the bootstrap quantiles mimic:
/// Hesterberg (2015, *What teachers should know about the bootstrap*, The
/// American Statistician 69(4)) widens the percentile interval by the same
/// two factors ("expanded percentile interval", there by moving the
/// percentiles out). 1.584 for the 5 analysed cycles of a 2-minute prts-80
/// trial, 1.192 for 11; `None` below 2 cycles.
pub fn small_sample_expansion(cycles: usize) -> Option<f64> {
    use statrs::distribution::{ContinuousCDF, Normal, StudentsT};
    if cycles < 2 {
        return None;
    }
    let m = cycles as f64;
    let tail = 1.0 - (1.0 - LEVEL) / 2.0;
    let t = StudentsT::new(0.0, 1.0, m - 1.0).ok()?.inverse_cdf(tail);
    let z = Normal::standard().inverse_cdf(tail);
    Some((m / (m - 1.0)).sqrt() * t / z)
}

/// One parameter's 95 % intervals and bias estimate from its estimate
/// `estimate` and the resamples' `values` (not empty; sorted here), the
/// basic interval also widened by `expansion`.
fn summarise(estimate: f64, values: &mut [f64], expansion: f64) -> Summary {
    values.sort_by(f64::total_cmp);
    let tail = (1.0 - LEVEL) / 2.0;
    let [lo, hi] = [percentile(values, tail), percentile(values, 1.0 - tail)];
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    let basic = [2.0 * estimate - hi, 2.0 * estimate - lo];
    Summary {
        percentile: [lo, hi],
        basic,
        expanded: basic.map(|end| estimate + expansion * (end - estimate)),
        bias: mean - estimate,
    }
}

/// [`summarise`]'s answer for one parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Summary {
    percentile: [f64; 2],
    basic: [f64; 2],
    expanded: [f64; 2],
    bias: f64,
}

/// The cycles resample `index` of `seed` draws: `cycles` indices in
/// 0..`cycles`, with replacement, from stream `index` of a ChaCha8
/// generator seeded with `seed`.
pub fn draw(seed: u64, index: usize, cycles: usize) -> Vec<usize> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index as u64);
    (0..cycles).map(|_| rng.random_range(0..cycles)).collect()
}

/// The percentile `q` (0 to 1) of `sorted` (ascending, not empty) by linear
/// interpolation between order statistics: position q·(n − 1) (NumPy's
/// default, Hyndman & Fan's type 7).
fn percentile(sorted: &[f64], q: f64) -> f64 {
    let position = q * (sorted.len() - 1) as f64;
    let below = position.floor() as usize;
    let above = (below + 1).min(sorted.len() - 1);
    let t = position - below as f64;
    sorted[below] + t * (sorted[above] - sorted[below])
}

/// What is resampled, and on how many threads.
pub struct Resampling<'a> {
    /// Analysed cycles, drawn from.
    pub cycles: usize,
    /// The FRF of the cycles drawn (indices in 0..`cycles`, repeats allowed).
    pub frf_of: &'a (dyn Fn(&[usize]) -> FrfData + Sync),
    /// Threads the refits run on (at least 1 is used).
    pub threads: usize,
}

/// The bootstrap of the fit `report` of `model` with `options` over
/// `resampling`. Each refit starts once from the report's optimum. Errors
/// only when cancelled.
pub fn bootstrap(
    model: &dyn Model,
    report: &FitReport,
    options: &FitOptions,
    resampling: &Resampling,
    bootstrap: &Bootstrap,
    cancel: &Cancel,
) -> Result<(BootstrapIntervals, BootstrapSummary), FitError> {
    let Resampling {
        cycles,
        frf_of,
        threads,
    } = *resampling;
    let free: Vec<(usize, &str)> = report
        .parameters
        .0
        .iter()
        .enumerate()
        .filter(|(_, p)| !p.fixed)
        .map(|(i, p)| (i, p.id.as_str()))
        .collect();
    let warm = FitOptions {
        starts: 1,
        initial: free
            .iter()
            .map(|&(i, id)| (id.to_owned(), report.parameters.0[i].value))
            .collect(),
        ..options.clone()
    };
    let refit = |index: usize| -> Result<Option<Vec<f64>>, FitError> {
        cancel.check()?;
        let data = frf_of(&draw(bootstrap.seed, index, cycles));
        match fit(model, &report.subject, &data, &warm, cancel) {
            Ok(fitted) if fitted.stable || options.allow_unstable => Ok(Some(fitted.values())),
            Ok(_) => Ok(None),
            Err(e) if e.is_cancelled() => Err(e),
            Err(_) => Ok(None),
        }
    };
    let resamples = bootstrap.resamples;
    let threads = threads.clamp(1, resamples.max(1));
    // Thread t takes resamples t, t + threads, …; the results are put back
    // in resample order, so the answer does not depend on `threads`.
    let per_thread: Vec<Vec<Result<Option<Vec<f64>>, FitError>>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let refit = &refit;
                scope.spawn(move || (t..resamples).step_by(threads).map(refit).collect())
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
            })
            .collect()
    });
    let mut results = vec![None; resamples];
    for (t, list) in per_thread.into_iter().enumerate() {
        for (j, result) in list.into_iter().enumerate() {
            results[t + j * threads] = Some(result);
        }
    }
    let mut estimates = Vec::with_capacity(resamples);
    for result in results.into_iter().flatten() {
        if let Some(values) = result? {
            estimates.push(values);
        }
    }
    // At least 2 cycles are drawn from (the caller's check), so the factor
    // exists; 1 would leave the basic interval as it is.
    let expansion = small_sample_expansion(cycles).unwrap_or(1.0);
    let mut out = BootstrapIntervals::default();
    for &(i, id) in &free {
        let mut values: Vec<f64> = estimates.iter().map(|v| v[i]).collect();
        let found = (!values.is_empty())
            .then(|| summarise(report.parameters.0[i].value, &mut values, expansion));
        out.percentile
            .0
            .push((id.to_owned(), found.map(|f| f.percentile)));
        out.basic.0.push((id.to_owned(), found.map(|f| f.basic)));
        out.expanded
            .0
            .push((id.to_owned(), found.map(|f| f.expanded)));
        out.bias.0.push((id.to_owned(), found.map(|f| f.bias)));
    }
    Ok((
        out,
        BootstrapSummary {
            resamples,
            seed: bootstrap.seed,
            failed: resamples - estimates.len(),
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate_between_order_statistics_as_numpy_does() {
        // numpy.percentile([1, 2, 3, 4, 10], [2.5, 97.5]) = [1.1, 9.4]:
        // positions 0.1 and 3.9.
        let sorted = [1.0, 2.0, 3.0, 4.0, 10.0];
        assert!((percentile(&sorted, 0.025) - 1.1).abs() < 1e-12);
        assert!((percentile(&sorted, 0.975) - 9.4).abs() < 1e-12);
        assert_eq!(percentile(&[7.0], 0.025), 7.0);
    }

    #[test]
    fn basic_intervals_reflect_the_percentiles_about_the_estimate() {
        // Resamples 3, 1, 10, 2, 4 of an estimate 2.5: sorted 1, 2, 3, 4, 10;
        // percentiles 1.1 and 9.4 (positions 0.1 and 3.9); basic
        // [2·2.5 − 9.4, 2·2.5 − 1.1] = [−4.4, 3.9]; mean 4, bias 4 − 2.5 = 1.5;
        // widened by 2: [2.5 − 2·6.9, 2.5 + 2·1.4] = [−11.3, 5.3].
        let mut values = [3.0, 1.0, 10.0, 2.0, 4.0];
        let found = summarise(2.5, &mut values, 2.0);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        let [lo, hi] = found.percentile;
        assert!(close(lo, 1.1) && close(hi, 9.4), "{found:?}");
        let [lo, hi] = found.basic;
        assert!(close(lo, -4.4) && close(hi, 3.9), "{found:?}");
        let [lo, hi] = found.expanded;
        assert!(close(lo, -11.3) && close(hi, 5.3), "{found:?}");
        assert!(close(found.bias, 1.5), "{found:?}");
        // Resamples symmetric about the estimate: percentile and basic
        // intervals agree.
        let mut symmetric = [9.0, 11.0, 10.0, 8.0, 12.0];
        let found = summarise(10.0, &mut symmetric, 1.0);
        assert!(close(found.percentile[0], 8.1) && close(found.percentile[1], 11.9));
        assert!(close(found.basic[0], 8.1) && close(found.basic[1], 11.9));
        assert_eq!(found.expanded, found.basic);
        assert!(close(found.bias, 0.0));
    }

    #[test]
    fn the_expansion_is_the_plug_in_and_student_factors() {
        // sqrt(m/(m − 1)) · t_{m−1}(0.975) / z(0.975), with t and z from
        // scipy.stats (t.ppf(0.975, 4) = 2.7764451051977987, t.ppf(0.975,
        // 10) = 2.2281388519649385, t.ppf(0.975, 1) = 12.706204736432095,
        // norm.ppf(0.975) = 1.959963984540054).
        for (cycles, factor) in [
            (5, 1.5837842021560775),
            (11, 1.1923136145998676),
            (2, 9.168172071676302),
        ] {
            let found = small_sample_expansion(cycles).unwrap();
            assert!((found - factor).abs() < 1e-9 * factor, "{cycles}: {found}");
        }
        assert_eq!(small_sample_expansion(1), None);
        assert_eq!(small_sample_expansion(0), None);
    }

    #[test]
    fn by_parameter_maps_read_back_in_order_with_nulls() {
        let text = r#"{"Wp":-0.25,"Kp":null,"Kd":1.5}"#;
        let bias: ByParameter<f64> = serde_json::from_str(text).unwrap();
        assert_eq!(bias.get("Wp"), Some(-0.25));
        assert_eq!(bias.get("Kp"), None);
        assert_eq!(bias.0[2].0, "Kd");
        assert_eq!(serde_json::to_string(&bias).unwrap(), text);
    }

    #[test]
    fn draws_depend_on_seed_and_index_only_and_stay_in_range() {
        let a = draw(5, 3, 6);
        assert_eq!(a, draw(5, 3, 6));
        assert_ne!(a, draw(5, 4, 6));
        assert_ne!(a, draw(6, 3, 6));
        assert_eq!(a.len(), 6);
        assert!(a.iter().all(|&i| i < 6));
        // Over many draws every cycle is drawn about equally often (1/6 each).
        let mut counts = [0usize; 6];
        for index in 0..1000 {
            for i in draw(1, index, 6) {
                counts[i] += 1;
            }
        }
        // 6000 draws: 1000 ± 4 SD (SD = sqrt(6000·(1/6)(5/6)) ≈ 29).
        assert!(
            counts.iter().all(|&c| (884..=1116).contains(&c)),
            "{counts:?}"
        );
    }

    #[test]
    fn requests_are_checked_against_the_bound() {
        let ask = |bootstrap, bootstrap_seed| {
            BootstrapRequest {
                bootstrap,
                bootstrap_seed,
            }
            .checked()
        };
        assert_eq!(ask(None, None), Ok(None));
        assert_eq!(
            ask(Some(200), None),
            Ok(Some(Bootstrap {
                resamples: 200,
                seed: DEFAULT_SEED
            }))
        );
        assert_eq!(
            ask(Some(5), Some(9)),
            Ok(Some(Bootstrap {
                resamples: 5,
                seed: 9
            }))
        );
        let e = ask(Some(0), None).unwrap_err();
        assert_eq!(e.field(), "bootstrap");
        assert_eq!(e.to_string(), "bootstrap: 0 resamples; allowed: 1 to 2000");
        assert!(ask(Some(2001), None).is_err());
        assert!(ask(Some(2000), None).is_ok());
        assert_eq!(ask(None, Some(1)).unwrap_err().field(), "bootstrap_seed");
    }
}
