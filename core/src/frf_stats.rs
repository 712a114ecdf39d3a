//! Statistics on sets of FRFs: whether two sets (two conditions, two groups
//! of subjects) differ, by a permutation test across subjects per frequency
//! and over the band, and how far one FRF lies from a reference group, by a
//! Mahalanobis distance per frequency.
//!
//! Both work on log H, not H. The seed paper fits the model by the squared
//! modulus of the complex log error |ln(H_model/H_data)|² (Pasma et al.
//! 2018, eqs. 4–5), because gain errors are relative (a factor of two counts
//! the same at 0.05 Hz as at 2 Hz) and phase errors additive; the same
//! metric here makes "the sets differ" mean what "the fit differs" means.
//! Re ln H is the log gain (nepers), Im ln H the phase (radians), so a
//! difference of 0.1 is a 10 % gain ratio or 5.7° alike.
//!
//! Phase wraps: each member's ln H at a frequency is taken relative to one
//! complex reference c (the complex mean of H over everyone compared, or
//! over the reference group), z = ln(H/c) with arg in (−π, π], so members
//! whose phases straddle ±180° (the sway lags a tilt by more than 180° above
//! about 1 Hz) are compared on one continuous branch, as
//! [`crate::group`] takes phase deviations about the mean phase. Dividing by
//! the same c shifts every z alike, so differences and covariances do not
//! depend on it; for the permutation test c is computed from all members
//! together, so it is the same under every relabelling.
//!
//! # The permutation test
//!
//! Per frequency k the statistic is the squared two-sample t of the sets'
//! mean log H, T_k = |z̄_A,k − z̄_B,k|² / (s²_k·(1/n_A + 1/n_B)), with s²_k
//! the pooled within-set variance of z (of the log gain plus of the phase:
//! Σ|z − z̄|² over both sets, each about its own mean, over n_A + n_B − 2);
//! over the band T = Σ_k T_k. Each frequency counts in units of its own
//! scatter: the remnant makes log H far noisier where the coherence is low
//! (above 1 Hz), and an unscaled sum would let those frequencies drown a
//! difference at the low ones (a Wp shift changes the gain most below
//! 0.5 Hz). s²_k is recomputed for every relabelling, from the split's
//! sums and the fixed total of |z|², so the permutation distribution is the
//! statistic's own. A pooled variance below 10⁻²⁴ (members identical within
//! their sets) is taken as 10⁻²⁴, so T stays finite.
//! Under the null hypothesis that both sets come from one population the set labels are
//! //! exchangeable (Good 2005, *Permutation, Parametric and Bootstrap Tests of
//! Hypotheses*, ch. 3), so T is compared with T* of relabelled sets of the
//! same sizes. When the number of distinct relabellings C(n_A + n_B, n_A)
//! is at most the permutations asked for, every one is enumerated and
//! p = #{T* ≥ T}/C (exact; the observed split is one of them). Otherwise
//! `permutations` random relabellings from a seeded ChaCha8 generator (the
//! simulator's noise generator) give p = (1 + #{T* ≥ T})/(1 + B), which
//! counts the observed split and is never 0 (Phipson & Smyth 2010, Stat.
//! Appl. Genet. Mol. Biol. 9:39). T* ≥ T is taken with a relative tolerance
//! of 10⁻¹² (and 10⁻²⁰ absolute), so a relabelling that gives the same split
//! (A and B swapped, for equal sizes) counts whatever the rounding of the
//! sums.
//!
//! Over the band there are two statistics, both fixed before any data, on
//! the same relabellings. The *omnibus* T = Σ_k T_k detects any difference,
//! but spends its evidence on K directions (2K degrees of freedom). The
//! *level* T_level is T_k's formula applied to each member's band mean of
//! log H, w = Σ_k z_k / K: it detects a common complex factor on H at every
//! frequency, with 2 degrees of freedom. That is the change a
//! proprioceptive weight makes: in the independent-channel model the
//! response to a support-surface tilt is Wp times a loop term that does
//! not contain Wp (Peterka 2002; the seed paper's eq. 3), so a Wp change
//! moves ln|H| by ln(Wp_B/Wp_A) at every frequency, and the sum of 21
//! squared t's dilutes what one band mean concentrates. (The isotropic
//! form, one pooled variance of the complex w rather than a 2 × 2
//! covariance, keeps T_level defined when the band means spread along one
//! line, as T_k's is.) The decision: the sets differ when either
//! statistic's p, Holm-adjusted over the two, is at most α (Holm 1979:
//! family-wise error ≤ α whatever the dependence between the two).
//!
//! Multiple comparisons: the band decision is the one test of "do the
//! sets differ", corrected over its two statistics as above. The per-frequency p-values are adjusted
//! by Holm's step-down method (Holm 1979, Scand. J. Stat. 6:65), which keeps
//! the family-wise error rate at α under any dependence between frequencies
//! (neighbouring harmonics share remnant noise, so they are dependent), and
//! `reject` per frequency is the Holm decision. Benjamini–Hochberg q-values
//! (Benjamini & Hochberg 1995, JRSS B 57:289; false discovery rate, valid
//! under positive dependence) are given beside them, for exploring which
//! frequencies differ, not for the decision.
//!
//! # The distance to a reference group
//!
//! Per frequency the 2-vector x = (Re z, Im z) = (log gain, phase) of the
//! FRF, against the reference members' mean μ and sample covariance S
//! (n − 1): D_k = √((x − μ)ᵀ S⁻¹ (x − μ)), in units of the group's own
//! spread. This is the idea of the Eurobench posture benchmarks'
//! human-likeness score (a robot's FRF compared per frequency with a group
//! of humans by a Mahalanobis distance on two parts of the FRF), computed on
//! the parts of log H rather than of H for the reasons above. Over the band,
//! D = √(Σ_k D_k² / K), the root mean square: for a new member of the
//! reference population each D_k² is about 2 on average (two dimensions),
//! so D is about √2 whatever the number of frequencies. S needs at least
//! three members (two give a covariance of rank one) and is refused, not
//! regularised, when singular: a made-up spread would make the distance
//! made up too.

use crate::cancel::{Cancel, Cancelled};
use crate::error::InputError;
use crate::fit::FrfData;
use crate::group::{frequency_difference, GridDifference};
use crate::limits::{self, LimitError};
use num_complex::Complex64;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::borrow::Cow;

/// One FRF of a set: its name (a file, a recording id) and its points.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfMember {
    pub name: String,
    pub data: FrfData,
}

impl FrfMember {
    /// A recording's FRF (or a group's mean), as the fit reads it.
    pub fn from_frf(name: impl Into<String>, frf: &crate::spectral::Frf) -> FrfMember {
        FrfMember {
            name: name.into(),
            data: FrfData::from_frf(frf),
        }
    }
}

/// Which set a member belongs to, as the fields are named: `a`, `b`, or
/// `reference` and `frf` for a distance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SetName {
    A,
    B,
    Reference,
    Frf,
}

impl SetName {
    pub fn as_str(self) -> &'static str {
        match self {
            SetName::A => "a",
            SetName::B => "b",
            SetName::Reference => "reference",
            SetName::Frf => "frf",
        }
    }

    /// The field of member `index` (`a[2]`; the one FRF of a distance is `frf`).
    fn member(self, index: usize) -> String {
        match self {
            SetName::Frf => "frf".into(),
            _ => format!("{}[{index}]", self.as_str()),
        }
    }
}

impl std::fmt::Display for SetName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Default number of random relabellings: p-values to about ±0.002 at 0.05.
pub const DEFAULT_PERMUTATIONS: usize = 10_000;

/// Default significance level.
pub const DEFAULT_ALPHA: f64 = 0.05;

/// Relative tolerance of T* ≥ T (see the module documentation).
const TIE_TOLERANCE: f64 = 1e-12;

/// Absolute tolerance of T* ≥ T: rounding leaves about 10⁻³² of a T that is
/// 0 by hand (equal means), and no difference of log H below 10⁻¹⁰ (T
/// below 10⁻²⁰) means anything.
const TIE_FLOOR: f64 = 1e-20;

/// Smallest pooled variance of z (see the module documentation).
const VARIANCE_FLOOR: f64 = 1e-24;

/// How to run the permutation test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComparisonOptions {
    /// Random relabellings (enumerated exactly when there are no more
    /// distinct ones than this), 1 to [`limits::MAX_PERMUTATIONS`].
    pub permutations: usize,
    /// Seed of the ChaCha8 generator of the relabellings.
    pub seed: u64,
    /// Significance level of `reject`, in (0, 1).
    pub alpha: f64,
}

impl Default for ComparisonOptions {
    fn default() -> Self {
        ComparisonOptions {
            permutations: DEFAULT_PERMUTATIONS,
            seed: 1,
            alpha: DEFAULT_ALPHA,
        }
    }
}

/// One statistic over the band.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BandStatistic {
    /// The statistic (unitless; see [`BandTest`]).
    pub statistic: f64,
    /// Its permutation p-value, unadjusted.
    pub p_value: f64,
    /// Holm-adjusted over the two band statistics.
    pub p_holm: f64,
}

/// The test over the band: two statistics, chosen before any data, and one
/// decision (see the module documentation).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BandTest {
    /// T = Σ_k T_k: any difference, frequency by frequency.
    pub omnibus: BandStatistic,
    /// T_level, the squared t of the band-mean log H: a common factor on H
    /// at every frequency (the change a Wp change makes).
    pub level: BandStatistic,
    /// Either statistic's Holm-adjusted p ≤ α: the sets differ.
    pub reject: bool,
}

/// The test at one frequency.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrequencyTest {
    pub f_hz: f64,
    /// Mean log gain of A minus that of B, as a gain ratio exp(Δ) (unitless).
    pub gain_ratio: f64,
    /// Mean phase of A minus that of B, in degrees.
    pub phase_difference_deg: f64,
    /// T_k = |z̄_A,k − z̄_B,k|² / (s²_k·(1/n_A + 1/n_B)), the squared
    /// two-sample t of the mean log H (unitless).
    pub statistic: f64,
    /// Unadjusted permutation p-value.
    pub p_value: f64,
    /// Holm-adjusted p-value (family-wise error over the frequencies).
    pub p_holm: f64,
    /// Benjamini–Hochberg q-value (false discovery rate), for exploration.
    pub q_bh: f64,
    /// p_holm ≤ α.
    pub reject: bool,
}

/// A finished comparison of two sets of FRFs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrfComparison {
    /// The members' names, in the order given.
    pub a: Vec<String>,
    pub b: Vec<String>,
    /// Relabellings the p-values are computed from (every distinct one when
    /// `exact`).
    pub permutations: usize,
    /// Whether every distinct relabelling was enumerated (p exact).
    pub exact: bool,
    pub seed: u64,
    pub alpha: f64,
    pub band: BandTest,
    pub frequencies: Vec<FrequencyTest>,
}

/// The distance at one frequency.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrequencyDistance {
    pub f_hz: f64,
    /// D_k, in units of the reference group's spread.
    pub distance: f64,
    /// The FRF's gain over the reference members' geometric mean gain (unitless).
    pub gain_ratio: f64,
    /// The FRF's phase minus the reference members' mean phase, in degrees.
    pub phase_difference_deg: f64,
}

/// The Mahalanobis distance of one FRF to a reference group.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrfDistance {
    pub frf: String,
    pub reference: Vec<String>,
    /// D = √(Σ_k D_k² / K), the root mean square over the frequencies.
    pub distance: f64,
    pub frequencies: Vec<FrequencyDistance>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrfStatsError {
    #[error("{set}: {count} FRFs is too few; allowed: at least {min}")]
    TooFew {
        set: SetName,
        count: usize,
        min: usize,
    },
    #[error("{0}")]
    Limit(#[from] LimitError),
    #[error("alpha: {0} is out of range; allowed: more than 0 and less than 1")]
    Alpha(f64),
    #[error("{field} ({name}): has no frequency points; allowed: at least one")]
    NoPoints { field: String, name: String },
    #[error("{0}")]
    GridMismatch(Box<GridMismatch>),
    #[error("{field} ({name}): H = {re} + {im}i at {f_hz} Hz has no logarithm; allowed: a finite, non-zero H")]
    NoLogarithm {
        field: String,
        name: String,
        f_hz: f64,
        re: f64,
        im: f64,
    },
    #[error("reference: the members' log gain and phase at {f_hz} Hz do not spread in two dimensions (covariance determinant {determinant:e}; identical members, or all on one line); a Mahalanobis distance needs a spread in both")]
    Singular { f_hz: f64, determinant: f64 },
    #[error(transparent)]
    Cancelled(#[from] Cancelled),
}

/// A member not on the frequencies of the first member compared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} ({name}): {reason} of {reference_field} ({reference}); the FRFs compared must share their frequencies (same stimulus period, sample rate, frequency limit and binning)")]
pub struct GridMismatch {
    pub field: String,
    pub name: String,
    pub reference_field: String,
    pub reference: String,
    pub reason: GridDifference,
}

impl InputError for FrfStatsError {
    fn field(&self) -> Cow<'_, str> {
        match self {
            FrfStatsError::TooFew { set, .. } => set.as_str().into(),
            FrfStatsError::Limit(e) => e.field(),
            FrfStatsError::Alpha(_) => "alpha".into(),
            FrfStatsError::NoPoints { field, .. } | FrfStatsError::NoLogarithm { field, .. } => {
                field.as_str().into()
            }
            FrfStatsError::GridMismatch(e) => e.field.as_str().into(),
            FrfStatsError::Singular { .. } => "reference".into(),
            FrfStatsError::Cancelled(_) => "".into(),
        }
    }
}

/// The sizes and the permutation count within [`crate::limits`]; callers
/// check this before they read or analyse any member.
pub fn check_comparison_size(
    a: usize,
    b: usize,
    options: &ComparisonOptions,
) -> Result<(), FrfStatsError> {
    limits::check_count("a", a, limits::MAX_FRF_SET_MEMBERS)?;
    limits::check_count("b", b, limits::MAX_FRF_SET_MEMBERS)?;
    for (set, count) in [(SetName::A, a), (SetName::B, b)] {
        if count < 2 {
            return Err(FrfStatsError::TooFew { set, count, min: 2 });
        }
    }
    limits::check_permutations(options.permutations)?;
    if !(options.alpha > 0.0 && options.alpha < 1.0) {
        return Err(FrfStatsError::Alpha(options.alpha));
    }
    Ok(())
}

/// The reference group's size within [`crate::limits`] (at least three).
pub fn check_reference_size(members: usize) -> Result<(), FrfStatsError> {
    limits::check_count("reference", members, limits::MAX_FRF_SET_MEMBERS)?;
    if members < 3 {
        return Err(FrfStatsError::TooFew {
            set: SetName::Reference,
            count: members,
            min: 3,
        });
    }
    Ok(())
}

/// Every member on the frequencies of the first one, in `sets` order.
fn check_grid(sets: &[(SetName, &[FrfMember])]) -> Result<(), FrfStatsError> {
    let mut reference: Option<(String, &FrfMember)> = None;
    for (set, members) in sets {
        for (index, member) in members.iter().enumerate() {
            let field = set.member(index);
            if member.data.points.is_empty() {
                return Err(FrfStatsError::NoPoints {
                    field,
                    name: member.name.clone(),
                });
            }
            let Some((reference_field, first)) = &reference else {
                reference = Some((field, member));
                continue;
            };
            let f_hz = |m: &FrfMember| m.data.points.iter().map(|p| p.f_hz).collect::<Vec<_>>();
            if let Some(reason) = frequency_difference(&f_hz(first), &f_hz(member)) {
                return Err(FrfStatsError::GridMismatch(Box::new(GridMismatch {
                    field,
                    name: member.name.clone(),
                    reference_field: reference_field.clone(),
                    reference: first.name.clone(),
                    reason,
                })));
            }
        }
    }
    Ok(())
}

/// The complex mean of H at each frequency over `members`: the branch
/// reference c of every z = ln(H/c).
fn complex_means<'a>(
    members: impl Iterator<Item = &'a FrfMember> + Clone,
    k: usize,
) -> Vec<Complex64> {
    let n = members.clone().count() as f64;
    (0..k)
        .map(|i| {
            members
                .clone()
                .map(|m| m.data.points[i].h)
                .sum::<Complex64>()
                / n
        })
        .collect()
}

/// z = ln(H/c) of every point of `member` (see the module documentation).
fn log_relative(
    member: &FrfMember,
    field: impl Fn() -> String,
    centres: &[Complex64],
) -> Result<Vec<Complex64>, FrfStatsError> {
    member
        .data
        .points
        .iter()
        .zip(centres)
        .map(|(p, &c)| {
            let norm = p.h.norm();
            if !(norm > 0.0 && norm.is_finite()) {
                return Err(FrfStatsError::NoLogarithm {
                    field: field(),
                    name: member.name.clone(),
                    f_hz: p.f_hz,
                    re: p.h.re,
                    im: p.h.im,
                });
            }
            // A zero centre (members cancelling exactly) leaves H itself.
            let ratio = if c.norm() > 0.0 { p.h / c } else { p.h };
            Ok(Complex64::new(ratio.norm().ln(), ratio.arg()))
        })
        .collect()
}

/// The number of distinct splits C(n, k), saturating at `u128::MAX`.
fn binomial(n: usize, k: usize) -> u128 {
    let k = k.min(n - k);
    let mut c: u128 = 1;
    for i in 0..k {
        // c·(n − i) is divisible by (i + 1) after the multiplication.
        c = match c.checked_mul((n - i) as u128) {
            Some(v) => v / (i as u128 + 1),
            None => return u128::MAX,
        };
    }
    c
}

/// Sums over every member at each frequency: of z, and of |z|².
struct Totals {
    z: Vec<Complex64>,
    squares: Vec<f64>,
}

/// The set means' difference z̄_A − z̄_B and the pooled within-set variance
/// s² at one frequency, from set A's sum of z.
fn difference_and_variance(
    sum_a: Complex64,
    total: Complex64,
    squares: f64,
    n_a: f64,
    n: f64,
) -> (Complex64, f64) {
    let n_b = n - n_a;
    let (mean_a, mean_b) = (sum_a / n_a, (total - sum_a) / n_b);
    // Σ|z − z̄_set|² = Σ|z|² − n_A|z̄_A|² − n_B|z̄_B|²: no cancellation to
    // fear, as z is taken about the pooled complex mean and so is of the
    // order of its own spread.
    let within = squares - n_a * mean_a.norm_sqr() - n_b * mean_b.norm_sqr();
    (mean_a - mean_b, (within / (n - 2.0)).max(VARIANCE_FLOOR))
}

/// T of every column of `z` (the K frequencies, then the band mean) for
/// the split whose first set is `chosen` (indices into `z`), written into
/// `per_column`; returns the omnibus T = Σ_k T_k over the frequencies.
fn split_statistic(
    z: &[Vec<Complex64>],
    totals: &Totals,
    chosen: &[usize],
    per_column: &mut [f64],
) -> f64 {
    let (n, n_a) = (z.len() as f64, chosen.len() as f64);
    let scale = 1.0 / n_a + 1.0 / (n - n_a);
    for (k, t) in per_column.iter_mut().enumerate() {
        let sum_a: Complex64 = chosen.iter().map(|&i| z[i][k]).sum();
        let (d, variance) = difference_and_variance(sum_a, totals.z[k], totals.squares[k], n_a, n);
        *t = d.norm_sqr() / (variance * scale);
    }
    per_column[..per_column.len() - 1].iter().sum()
}

/// Whether T* counts as at least T.
fn at_least(t_star: f64, t: f64) -> bool {
    t_star >= t - TIE_TOLERANCE * t.abs() - TIE_FLOOR
}

/// The next combination of `chosen.len()` of `0..n` in lexicographic order;
/// false after the last.
fn next_combination(chosen: &mut [usize], n: usize) -> bool {
    let k = chosen.len();
    for i in (0..k).rev() {
        if chosen[i] < n - k + i {
            chosen[i] += 1;
            for j in i + 1..k {
                chosen[j] = chosen[j - 1] + 1;
            }
            return true;
        }
    }
    false
}

/// Holm's step-down adjusted p-values, in the order given:
/// p̃_(i) = max_{j ≤ i} min(1, (m − j + 1)·p_(j)) over the ascending p_(j).
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&i, &j| p[i].total_cmp(&p[j]));
    let mut adjusted = vec![0.0; m];
    let mut running = 0.0_f64;
    for (rank, &i) in order.iter().enumerate() {
        running = running.max(((m - rank) as f64 * p[i]).min(1.0));
        adjusted[i] = running;
    }
    adjusted
}

/// Benjamini–Hochberg q-values, in the order given:
/// q_(i) = min_{j ≥ i} min(1, m·p_(j)/j) over the ascending p_(j).
pub fn benjamini_hochberg(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&i, &j| p[i].total_cmp(&p[j]));
    let mut adjusted = vec![0.0; m];
    let mut running = 1.0_f64;
    for (rank, &i) in order.iter().enumerate().rev() {
        running = running.min(m as f64 * p[i] / (rank + 1) as f64);
        adjusted[i] = running;
    }
    adjusted
}

/// Checks on every [`CANCEL_EVERY`] relabellings.
const CANCEL_EVERY: usize = 256;

/// The permutation test of whether the FRFs of `a` and `b` differ (see the
/// module documentation for the statistic, the p-values and the
/// multiple-comparison handling).
pub fn compare_frfs(
    a: &[FrfMember],
    b: &[FrfMember],
    options: &ComparisonOptions,
    cancel: &Cancel,
) -> Result<FrfComparison, FrfStatsError> {
    check_comparison_size(a.len(), b.len(), options)?;
    check_grid(&[(SetName::A, a), (SetName::B, b)])?;
    let k = a[0].data.points.len();
    limits::check_permutation_work(options.permutations, a.len() + b.len(), k)?;
    let centres = complex_means(a.iter().chain(b), k);
    let mut z = Vec::with_capacity(a.len() + b.len());
    for (set, members) in [(SetName::A, a), (SetName::B, b)] {
        for (index, member) in members.iter().enumerate() {
            z.push(log_relative(member, || set.member(index), &centres)?);
        }
    }
    // The band mean of z, w = Σ_k z_k / K, as one more column: T_level is
    // T_k's formula on w, and each relabelling computes both at once.
    for member in &mut z {
        let w = member.iter().sum::<Complex64>() / k as f64;
        member.push(w);
    }
    let n = z.len();
    let totals = Totals {
        z: (0..=k).map(|i| z.iter().map(|m| m[i]).sum()).collect(),
        squares: (0..=k)
            .map(|i| z.iter().map(|m| m[i].norm_sqr()).sum())
            .collect(),
    };
    let observed: Vec<usize> = (0..a.len()).collect();
    let mut t_k = vec![0.0; k + 1];
    let t = split_statistic(&z, &totals, &observed, &mut t_k);
    let mut scratch = vec![0.0; k + 1];
    let mut band_count = 0usize;
    let mut counts = vec![0usize; k + 1];
    let mut tally = |band: f64, per: &[f64]| {
        band_count += usize::from(at_least(band, t));
        for ((count, &s), &o) in counts.iter_mut().zip(per).zip(&t_k) {
            *count += usize::from(at_least(s, o));
        }
    };
    let splits = binomial(n, a.len());
    let exact = splits <= options.permutations as u128;
    let used = if exact {
        let mut chosen = observed.clone();
        let mut done = 0usize;
        loop {
            if done % CANCEL_EVERY == 0 {
                cancel.check()?;
            }
            let band = split_statistic(&z, &totals, &chosen, &mut scratch);
            tally(band, &scratch);
            done += 1;
            if !next_combination(&mut chosen, n) {
                break;
            }
        }
        done
    } else {
        let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
        let mut order: Vec<usize> = (0..n).collect();
        for done in 0..options.permutations {
            if done % CANCEL_EVERY == 0 {
                cancel.check()?;
            }
            // A partial Fisher–Yates shuffle: the first n_A of `order` are a
            // uniform random subset (continuing from the last shuffle keeps
            // it uniform).
            for i in 0..a.len() {
                let j = rand::RngExt::random_range(&mut rng, i..n);
                order.swap(i, j);
            }
            let band = split_statistic(&z, &totals, &order[..a.len()], &mut scratch);
            tally(band, &scratch);
        }
        options.permutations
    };
    let p = |count: usize| {
        if exact {
            count as f64 / used as f64
        } else {
            (1 + count) as f64 / (1 + used) as f64
        }
    };
    let p_k: Vec<f64> = counts[..k].iter().map(|&c| p(c)).collect();
    let p_holm = holm(&p_k);
    let q_bh = benjamini_hochberg(&p_k);
    let band_p = [p(band_count), p(counts[k])];
    let band_holm = holm(&band_p);
    let (n_a, n_b) = (a.len() as f64, b.len() as f64);
    let frequencies = (0..k)
        .map(|i| {
            let sum_a: Complex64 = z[..a.len()].iter().map(|m| m[i]).sum();
            let d = sum_a / n_a - (totals.z[i] - sum_a) / n_b;
            FrequencyTest {
                f_hz: a[0].data.points[i].f_hz,
                gain_ratio: d.re.exp(),
                phase_difference_deg: d.im.to_degrees(),
                statistic: t_k[i],
                p_value: p_k[i],
                p_holm: p_holm[i],
                q_bh: q_bh[i],
                reject: p_holm[i] <= options.alpha,
            }
        })
        .collect();
    Ok(FrfComparison {
        a: a.iter().map(|m| m.name.clone()).collect(),
        b: b.iter().map(|m| m.name.clone()).collect(),
        permutations: used,
        exact,
        seed: options.seed,
        alpha: options.alpha,
        band: BandTest {
            omnibus: BandStatistic {
                statistic: t,
                p_value: band_p[0],
                p_holm: band_holm[0],
            },
            level: BandStatistic {
                statistic: t_k[k],
                p_value: band_p[1],
                p_holm: band_holm[1],
            },
            reject: band_holm.iter().any(|&p| p <= options.alpha),
        },
        frequencies,
    })
}

/// The Mahalanobis distance of `frf` to the group `reference` (see the
/// module documentation).
pub fn frf_distance(
    frf: &FrfMember,
    reference: &[FrfMember],
) -> Result<FrfDistance, FrfStatsError> {
    check_reference_size(reference.len())?;
    check_grid(&[
        (SetName::Reference, reference),
        (SetName::Frf, std::slice::from_ref(frf)),
    ])?;
    let k = reference[0].data.points.len();
    let centres = complex_means(reference.iter(), k);
    let z = reference
        .iter()
        .enumerate()
        .map(|(index, m)| log_relative(m, || SetName::Reference.member(index), &centres))
        .collect::<Result<Vec<_>, _>>()?;
    let x = log_relative(frf, || "frf".into(), &centres)?;
    let n = z.len() as f64;
    let mut frequencies = Vec::with_capacity(k);
    for (i, x) in x.iter().enumerate() {
        let f_hz = reference[0].data.points[i].f_hz;
        let mean = z.iter().map(|m| m[i]).sum::<Complex64>() / n;
        let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
        for m in &z {
            let d = m[i] - mean;
            sxx += d.re * d.re;
            syy += d.im * d.im;
            sxy += d.re * d.im;
        }
        let (sxx, syy, sxy) = (sxx / (n - 1.0), syy / (n - 1.0), sxy / (n - 1.0));
        let determinant = sxx * syy - sxy * sxy;
        // Singular relative to the spread's own scale: the smaller
        // eigenvalue below 10⁻¹² of the larger (det ≈ λ₁λ₂ ≤ 10⁻¹²·λ₁²).
        let trace = sxx + syy;
        if determinant.is_nan() || determinant <= 1e-12 * trace * trace {
            return Err(FrfStatsError::Singular { f_hz, determinant });
        }
        let d = x - mean;
        // (x − μ)ᵀ S⁻¹ (x − μ) with S⁻¹ = [[syy, −sxy], [−sxy, sxx]]/det.
        let squared =
            (syy * d.re * d.re - 2.0 * sxy * d.re * d.im + sxx * d.im * d.im) / determinant;
        frequencies.push(FrequencyDistance {
            f_hz,
            distance: squared.max(0.0).sqrt(),
            gain_ratio: d.re.exp(),
            phase_difference_deg: d.im.to_degrees(),
        });
    }
    let distance = (frequencies
        .iter()
        .map(|f| f.distance * f.distance)
        .sum::<f64>()
        / frequencies.len() as f64)
        .sqrt();
    Ok(FrfDistance {
        frf: frf.name.clone(),
        reference: reference.iter().map(|m| m.name.clone()).collect(),
        distance,
        frequencies,
    })
}

#[cfg(test)]
mod tests;
