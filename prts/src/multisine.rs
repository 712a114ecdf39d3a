//! Multisines: periodic signals whose power lies only on chosen harmonics of
//! their period (the excited lines), with an amplitude spectrum the lab
//! chooses and phases that keep the crest factor low, so that a platform of
//! limited stroke puts as much power as possible on each line.
//!
//! The signal is built on the DFT grid of one period: the spectrum is zero on
//! every bin but the excited ones, and one inverse FFT gives the samples, so
//! the power on non-excited lines is zero up to rounding (Pintelon &
//! Schoukens 2012, *System Identification: A Frequency Domain Approach*, ch. 5).
//! Phases follow Schroeder (1970), *Synthesis of low-peak-factor signals and
//! binary sequences with low autocorrelation*, in his general form for any
//! power spectrum, or are optimised from there by the time-frequency swapping
//! (iterative clipping) of Van der Ouderaa, Schoukens & Renneboog (1988),
//! *Peak factor minimization using a time-frequency domain swapping
//! algorithm*, with a fixed number of iterations and no randomness, so the
//! same design gives the same samples.

use crate::stimulus::{
    check_total, crest_factor, crest_of, in_range, peak_abs, positive, Periodic, Stimulus,
    StimulusError,
};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use realfft::num_complex::Complex;
use realfft::RealFftPlanner;
use std::f64::consts::TAU;
use std::fmt;
use std::str::FromStr;

/// Largest |amplitude_exponent| (amplitude ∝ f^−k): 1/f⁴ already spans 20
/// decades of amplitude over 10⁵ lines.
pub const MAX_AMPLITUDE_EXPONENT: f64 = 4.0;

/// Clipping iterations without a lower crest factor after which the
/// clipping stage stops.
const STALL_ITERATIONS: usize = 15;

/// Which harmonics of 1/period carry power, within `f_min_hz..=f_max_hz`.
#[derive(Debug, Clone, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum LineGrid {
    /// Every harmonic.
    All,
    /// The odd harmonics 1, 3, 5, …: the even ones stay empty and show even
    /// nonlinear distortion (as a PRTS does).
    Odd,
    /// Harmonics 1, 5, 9, … (4m + 1): the odd lines 3, 7, 11, … stay empty
    /// too and show odd nonlinear distortion (Pintelon & Schoukens 2012,
    /// §4.3, "odd-odd multisine").
    OddOdd,
    /// The odd harmonics with one of every three consecutive ones, chosen at
    /// random from `seed`, left empty: a random harmonic grid that detects
    /// odd distortion without a fixed pattern (Pintelon & Schoukens 2012,
    /// §4.3). A last group of fewer than three keeps all its lines.
    RandomOdd,
    /// These harmonic numbers (1 = the fundamental), strictly increasing.
    List(Vec<u64>),
}

impl LineGrid {
    /// The grid's name in messages (`odd`, `odd-odd`, `list`, …).
    pub fn name(&self) -> &'static str {
        match self {
            LineGrid::All => "all",
            LineGrid::Odd => "odd",
            LineGrid::OddOdd => "odd-odd",
            LineGrid::RandomOdd => "random-odd",
            LineGrid::List(_) => "list",
        }
    }
}

impl fmt::Display for LineGrid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LineGrid::List(lines) => {
                let text: Vec<String> = lines.iter().map(u64::to_string).collect();
                f.write_str(&text.join(","))
            }
            grid => f.write_str(grid.name()),
        }
    }
}

/// Why a `lines` text could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("lines: {0:?} is neither a grid nor a list of harmonic numbers; allowed: all, odd, odd-odd, random-odd, or comma-separated whole harmonic numbers such as 1,3,7")]
pub struct LineGridParseError(pub String);

impl FromStr for LineGrid {
    type Err = LineGridParseError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text.trim().to_ascii_lowercase().as_str() {
            "all" => Ok(LineGrid::All),
            "odd" => Ok(LineGrid::Odd),
            "odd-odd" => Ok(LineGrid::OddOdd),
            "random-odd" => Ok(LineGrid::RandomOdd),
            list => list
                .split(',')
                .map(|item| item.trim().parse::<u64>())
                .collect::<Result<Vec<_>, _>>()
                .map(LineGrid::List)
                .map_err(|_| LineGridParseError(text.to_string())),
        }
    }
}

/// How the phases of the lines are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum PhaseRule {
    /// Schroeder's closed form for the amplitude spectrum.
    #[default]
    Schroeder,
    /// Schroeder's phases, then iterative clipping, keeping the phases of the
    /// lowest crest factor found.
    #[cfg_attr(feature = "serde", serde(alias = "optimized"))]
    Optimised,
}

impl FromStr for PhaseRule {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text.trim().to_ascii_lowercase().as_str() {
            "schroeder" => Ok(PhaseRule::Schroeder),
            "optimised" | "optimized" => Ok(PhaseRule::Optimised),
            other => Err(format!(
                "phases: {other:?} is not a phase rule; allowed: schroeder, optimised"
            )),
        }
    }
}

/// A multisine: the period, the band and grid of excited lines, the shape of
/// the amplitude spectrum and the phase rule.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct MultisineSpec {
    /// Period, in s; the lines are harmonics of 1/period_s.
    pub period_s: f64,
    /// Lowest excited frequency, in Hz (0: from the fundamental).
    #[cfg_attr(feature = "serde", serde(default))]
    pub f_min_hz: f64,
    /// Highest excited frequency, in Hz, below Nyquist.
    pub f_max_hz: f64,
    pub lines: LineGrid,
    /// Line amplitudes ∝ f^−k (0: flat; 1: 1/f).
    #[cfg_attr(feature = "serde", serde(default))]
    pub amplitude_exponent: f64,
    #[cfg_attr(feature = "serde", serde(default))]
    pub phases: PhaseRule,
    /// Seed of the random harmonic grid (`random-odd` only).
    #[cfg_attr(feature = "serde", serde(default))]
    pub seed: u64,
}

/// How to sample and scale a [`MultisineSpec`].
#[derive(Debug, Clone, PartialEq)]
pub struct MultisineOptions {
    pub sample_rate_hz: f64,
    /// Peak-to-peak amplitude of the position over a period, in the caller's
    /// angle unit (velocity in unit/s, acceleration in unit/s²).
    pub amplitude_pp: f64,
    pub cycles: usize,
}

/// The lines of a designed multisine: harmonic numbers, zero-to-peak
/// amplitudes (in the amplitude unit) and phases (rad) of
/// `x(t) = Σ a_i cos(2π k_i t / period + φ_i)`.
#[derive(Debug, Clone, PartialEq)]
pub struct MultisineLines {
    pub harmonics: Vec<u64>,
    pub amplitudes: Vec<f64>,
    pub phases_rad: Vec<f64>,
    /// Crest factor with Schroeder's phases, for comparison with the one
    /// reached (equal when `phases` is `schroeder`).
    pub schroeder_crest_factor: f64,
}

impl MultisineSpec {
    /// Samples in one period at `sample_rate_hz`; an error unless whole.
    pub fn cycle_samples(&self, sample_rate_hz: f64) -> Result<usize, StimulusError> {
        let fs = positive("sample_rate_hz", sample_rate_hz)?;
        let period = positive("period_s", self.period_s)?;
        let samples = period * fs;
        let rounded = samples.round();
        if (samples - rounded).abs() > 1e-9 * samples.max(1.0)
            || rounded < 4.0
            || rounded > crate::MAX_SAMPLES as f64
        {
            return Err(StimulusError::NotWholeSamples {
                name: "period_s",
                value: period,
                sample_rate_hz: fs,
                samples,
            });
        }
        Ok(rounded as usize)
    }

    /// The excited harmonic numbers at `sample_rate_hz`, checked: the band
    /// below Nyquist and holding at least one line of the grid.
    pub fn harmonics(&self, sample_rate_hz: f64) -> Result<Vec<u64>, StimulusError> {
        let n = self.cycle_samples(sample_rate_hz)?;
        let fs = sample_rate_hz;
        // Harmonics strictly below Nyquist: k < n/2.
        let nyquist_harmonic = n.div_ceil(2) as u64;
        in_range(
            "amplitude_exponent",
            self.amplitude_exponent,
            -MAX_AMPLITUDE_EXPONENT,
            MAX_AMPLITUDE_EXPONENT,
        )?;
        if let LineGrid::List(lines) = &self.lines {
            return check_list(lines, nyquist_harmonic);
        }
        positive("f_max_hz", self.f_max_hz)?;
        if !(self.f_min_hz.is_finite() && self.f_min_hz >= 0.0) {
            return Err(StimulusError::OutOfRange {
                name: "f_min_hz",
                value: self.f_min_hz,
                min: 0.0,
                max: self.f_max_hz,
            });
        }
        if self.f_max_hz >= fs / 2.0 {
            return Err(StimulusError::AboveNyquist {
                name: "f_max_hz",
                frequency_hz: self.f_max_hz,
                nyquist_hz: fs / 2.0,
            });
        }
        // The band in harmonic numbers; the tolerance keeps a decimal f_max
        // such as 3.05 Hz × 20 s = 61 on its line.
        let low = ((self.f_min_hz * self.period_s) * (1.0 - 1e-12))
            .ceil()
            .max(1.0) as u64;
        let high = ((self.f_max_hz * self.period_s) * (1.0 + 1e-12)).floor() as u64;
        let high = high.min(nyquist_harmonic - 1);
        let band = low..=high;
        let lines: Vec<u64> = match self.lines {
            LineGrid::All => band.collect(),
            LineGrid::Odd => band.filter(|k| k % 2 == 1).collect(),
            LineGrid::OddOdd => band.filter(|k| k % 4 == 1).collect(),
            LineGrid::RandomOdd => random_odd(band, self.seed),
            LineGrid::List(_) => Vec::new(),
        };
        if lines.is_empty() {
            return Err(StimulusError::NoLines {
                grid: self.lines.name(),
                fundamental_hz: 1.0 / self.period_s,
                f_min_hz: self.f_min_hz,
                f_max_hz: self.f_max_hz,
            });
        }
        Ok(lines)
    }

    /// The multisine sampled as `options` ask, with its lines.
    pub fn signal(
        &self,
        options: &MultisineOptions,
    ) -> Result<(Stimulus, MultisineLines), StimulusError> {
        let fs = positive("sample_rate_hz", options.sample_rate_hz)?;
        let amplitude_pp = positive("amplitude_pp", options.amplitude_pp)?;
        if options.cycles == 0 {
            return Err(StimulusError::NoCycles);
        }
        let n = self.cycle_samples(fs)?;
        let total = check_total("cycles", n as u128 * options.cycles as u128)?;
        let harmonics = self.harmonics(fs)?;
        let relative: Vec<f64> = harmonics
            .iter()
            .map(|&k| (k as f64).powf(-self.amplitude_exponent))
            .collect();

        let mut grid = Grid::new(n);
        let schroeder = schroeder_phases(&relative);
        let mut position = grid.synthesise(&harmonics, &relative, &schroeder, |_| 1.0.into());
        let schroeder_crest_factor = crest_factor(&position);
        let phases = match self.phases {
            PhaseRule::Schroeder => schroeder,
            PhaseRule::Optimised => {
                // The search runs on a coarser grid when the period is
                // oversampled more than OPTIMISE_OVERSAMPLING times: the
                // phases are the same on any grid holding the lines, and a
                // power-of-two grid with 8 samples per cycle of the highest
                // line finds the peaks within a few per cent at a fraction
                // of the cost. The crest factor reported is the full grid's.
                let highest = harmonics.last().copied().unwrap_or(1) as usize;
                let coarse = (OPTIMISE_OVERSAMPLING * (highest + 1)).next_power_of_two();
                let phases = if coarse < n {
                    let mut search = Grid::new(coarse);
                    let start =
                        search.synthesise(&harmonics, &relative, &schroeder, |_| 1.0.into());
                    let found = search
                        .optimise(&harmonics, &relative, schroeder.clone(), &start)
                        .0;
                    // A few steps of the finest norm on the full grid, where
                    // the peaks between coarse samples show.
                    let signal = grid.synthesise(&harmonics, &relative, &found, |_| 1.0.into());
                    let mut best = Best {
                        crest: crest_factor(&signal),
                        phases: found.clone(),
                        signal,
                    };
                    let last = LP_NORMS[LP_NORMS.len() - 1];
                    grid.minimise_lp(
                        &harmonics,
                        &relative,
                        found,
                        last,
                        REFINE_ITERATIONS,
                        &mut best,
                    );
                    best.phases
                } else {
                    grid.optimise(&harmonics, &relative, schroeder.clone(), &position)
                        .0
                };
                let optimised = grid.synthesise(&harmonics, &relative, &phases, |_| 1.0.into());
                // Never worse than the closed form it started from.
                if crest_factor(&optimised) < schroeder_crest_factor {
                    position = optimised;
                    phases
                } else {
                    schroeder
                }
            }
        };
        let crest = crest_factor(&position);

        // Scale to the asked peak-to-peak position.
        let (low, high) = position
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), &v| (l.min(v), h.max(v)));
        let scale = amplitude_pp / (high - low);
        let amplitudes: Vec<f64> = relative.iter().map(|a| a * scale).collect();
        position.iter_mut().for_each(|v| *v *= scale);
        // d/dt e^{jωt} = jω e^{jωt}: velocity and acceleration are the same
        // lines times jω and −ω².
        let omega = |k: u64| TAU * k as f64 / self.period_s;
        let velocity = grid.synthesise(&harmonics, &amplitudes, &phases, |k| {
            Complex::new(0.0, omega(k))
        });
        let acceleration = grid.synthesise(&harmonics, &amplitudes, &phases, |k| {
            (-omega(k) * omega(k)).into()
        });
        let stimulus = Stimulus {
            sample_rate_hz: fs,
            peak_velocity: peak_abs(&velocity),
            peak_acceleration: peak_abs(&acceleration),
            position: repeat(position, options.cycles, total),
            velocity: repeat(velocity, options.cycles, total),
            excited_frequencies_hz: harmonics
                .iter()
                .map(|&k| k as f64 / self.period_s)
                .collect(),
            crest_factor: crest,
            periodic: Some(Periodic {
                period_s: self.period_s,
                fundamental_hz: 1.0 / self.period_s,
                cycle_samples: n,
                cycles: options.cycles,
            }),
        };
        Ok((
            stimulus,
            MultisineLines {
                harmonics,
                amplitudes,
                phases_rad: phases,
                schroeder_crest_factor,
            },
        ))
    }
}

fn check_list(lines: &[u64], nyquist_harmonic: u64) -> Result<Vec<u64>, StimulusError> {
    if lines.is_empty() {
        return Err(StimulusError::Empty { name: "lines" });
    }
    let mut previous = 0;
    for (index, &harmonic) in lines.iter().enumerate() {
        let problem = if harmonic == 0 {
            Some("0, the mean, which carries no oscillation")
        } else if harmonic <= previous {
            Some("not above the one before it")
        } else if harmonic >= nyquist_harmonic {
            Some("not below the Nyquist frequency")
        } else {
            None
        };
        if let Some(problem) = problem {
            return Err(StimulusError::BadLine {
                index,
                harmonic,
                problem,
                nyquist_harmonic,
            });
        }
        previous = harmonic;
    }
    Ok(lines.to_vec())
}

/// The odd harmonics of `band`, one of every three consecutive left out at
/// random.
fn random_odd(band: std::ops::RangeInclusive<u64>, seed: u64) -> Vec<u64> {
    let odd: Vec<u64> = band.filter(|k| k % 2 == 1).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut lines = Vec::with_capacity(odd.len());
    for group in odd.chunks(3) {
        if group.len() < 3 {
            lines.extend_from_slice(group);
            continue;
        }
        // The modulo bias of 2^64 mod 3 is 2^-63: immaterial.
        let skip = (rng.next_u64() % 3) as usize;
        lines.extend(
            group
                .iter()
                .enumerate()
                .filter(|&(i, _)| i != skip)
                .map(|(_, &k)| k),
        );
    }
    lines
}

/// Schroeder's phases for lines with amplitudes `amplitudes`, taken in
/// order: φ_n = −2π Σ_{l<n} (n − l) p_l, p_l the power share of line l
/// (Schroeder 1970, eq. 11). Each line's group delay is a sweep time times
/// the power of the lines below it, so the signal sweeps once through the
/// band. The lines are counted by index, not harmonic number, because a grid
/// of spacing d (odd: 2, odd-odd: 4) repeats its envelope every period / d:
/// the sweep must fit in that, which the index form does (for a flat odd
/// grid it is the familiar −π n(n − 1)/F).
pub fn schroeder_phases(amplitudes: &[f64]) -> Vec<f64> {
    let total: f64 = amplitudes.iter().map(|a| a * a).sum();
    let (mut share_below, mut moment_below) = (0.0, 0.0);
    amplitudes
        .iter()
        .enumerate()
        .map(|(n, &a)| {
            let phase = (-TAU * (n as f64 * share_below - moment_below)).rem_euclid(TAU);
            let p = a * a / total;
            share_below += p;
            moment_below += n as f64 * p;
            phase
        })
        .collect()
}

/// The DFT grid of one period: FFT plans and the buffers one evaluation of
/// the crest-factor search works in, kept so that an evaluation allocates
/// nothing.
struct Grid {
    n: usize,
    forward: std::sync::Arc<dyn realfft::RealToComplex<f64>>,
    inverse: std::sync::Arc<dyn realfft::ComplexToReal<f64>>,
    spectrum: Vec<Complex<f64>>,
    /// Scratch of both transforms (the larger of the two plans' needs).
    fft_scratch: Vec<Complex<f64>>,
    /// e^{jφ} of each line: the synthesis and the gradient share them.
    phasors: Vec<Complex<f64>>,
    /// The period of the phases last evaluated.
    signal: Vec<f64>,
    /// (x/s)^(p−1) per sample, then the transform's input (overwritten).
    weights: Vec<f64>,
}

impl Grid {
    fn new(n: usize) -> Self {
        let mut planner = RealFftPlanner::<f64>::new();
        let forward = planner.plan_fft_forward(n);
        let inverse = planner.plan_fft_inverse(n);
        let spectrum = forward.make_output_vec();
        let scratch_len = forward.get_scratch_len().max(inverse.get_scratch_len());
        Grid {
            n,
            forward,
            inverse,
            spectrum,
            fft_scratch: vec![Complex::new(0.0, 0.0); scratch_len],
            phasors: Vec::new(),
            signal: vec![0.0; n],
            weights: vec![0.0; n],
        }
    }

    /// One period of Σ a_i Re(factor(k_i) e^{j(2π k_i n/N + φ_i)}).
    fn synthesise(
        &mut self,
        harmonics: &[u64],
        amplitudes: &[f64],
        phases: &[f64],
        factor: impl Fn(u64) -> Complex<f64>,
    ) -> Vec<f64> {
        self.set_phasors(phases);
        self.synthesise_from_phasors(harmonics, amplitudes, factor);
        self.signal.clone()
    }

    fn set_phasors(&mut self, phases: &[f64]) {
        self.phasors.clear();
        self.phasors
            .extend(phases.iter().map(|&phi| Complex::from_polar(1.0, phi)));
    }

    /// [`Grid::synthesise`] into `self.signal`, from the phasors already set.
    fn synthesise_from_phasors(
        &mut self,
        harmonics: &[u64],
        amplitudes: &[f64],
        factor: impl Fn(u64) -> Complex<f64>,
    ) {
        self.spectrum.fill(Complex::new(0.0, 0.0));
        for ((&k, &a), &phasor) in harmonics.iter().zip(amplitudes).zip(&self.phasors) {
            // The unnormalised inverse sums both halves of the Hermitian
            // spectrum: a/2 on bin k gives a cos(…). Every k is below n/2.
            self.spectrum[k as usize] = phasor * (a / 2.0) * factor(k);
        }
        // The lengths are the plan's and bins 0 and n/2 are zero, so the
        // transform cannot fail.
        let _ = self.inverse.process_with_scratch(
            &mut self.spectrum,
            &mut self.signal,
            &mut self.fft_scratch,
        );
    }

    /// The forward DFT of `signal` (overwritten) into `self.spectrum`.
    fn analyse(&mut self, signal: &mut [f64]) {
        let _ =
            self.forward
                .process_with_scratch(signal, &mut self.spectrum, &mut self.fft_scratch);
    }

    /// The crest-factor optimisation from `phases` (whose signal is
    /// `start`), in two deterministic stages; returns the phases of the
    /// lowest crest factor met, and their signal.
    ///
    /// 1. Iterative clipping (Van der Ouderaa et al. 1988): clip the period
    ///    below its peak, keep the phases of the clipped signal's spectrum on
    ///    the excited lines and restore their amplitudes: a few cheap
    ///    iterations that move Schroeder's sweep off its peaks (alone it
    ///    stalls around crest factor 1.5–1.6).
    /// 2. Guillaume et al. (1991), *Crest-factor minimization using nonlinear
    ///    Chebyshev approximation methods*: minimise the L_p norm of the
    ///    period over the phases for p = 8, 32, 128 in turn (as p grows the
    ///    norm tends to the peak), here by L-BFGS with the exact gradient,
    ///    one inverse and one forward FFT per evaluation, in place of their
    ///    Gauss-Newton steps.
    ///
    /// On a heavily oversampled period [`MultisineSpec::signal`] runs this on
    /// a coarser grid and refines the result on the full one.
    fn optimise(
        &mut self,
        harmonics: &[u64],
        amplitudes: &[f64],
        mut phases: Vec<f64>,
        start: &[f64],
    ) -> (Vec<f64>, Vec<f64>) {
        let mut best = Best {
            crest: crest_factor(start),
            phases: phases.clone(),
            signal: start.to_vec(),
        };
        let mut signal = start.to_vec();
        let mut stalled = 0;
        for _ in 0..CLIP_ITERATIONS {
            let rms = (signal.iter().map(|v| v * v).sum::<f64>() / self.n as f64).sqrt();
            let crest = peak_abs(&signal) / rms;
            // Clip a third of the way from the peak down to the RMS: deep
            // enough to move the phases, shallow enough not to distort them
            // away from the amplitude spectrum.
            let level = rms * (crest - CLIP_DEPTH * (crest - 1.0));
            signal.iter_mut().for_each(|v| *v = v.clamp(-level, level));
            self.analyse(&mut signal);
            for (phase, &k) in phases.iter_mut().zip(harmonics) {
                let x = self.spectrum[k as usize];
                if x.norm_sqr() > 0.0 {
                    *phase = x.arg();
                }
            }
            signal = self.synthesise(harmonics, amplitudes, &phases, |_| 1.0.into());
            if best.offer(&phases, &signal) {
                stalled = 0;
            } else {
                stalled += 1;
                if stalled >= STALL_ITERATIONS {
                    break;
                }
            }
        }
        let mut phases = best.phases.clone();
        for p in LP_NORMS {
            phases = self.minimise_lp(harmonics, amplitudes, phases, p, LP_ITERATIONS, &mut best);
        }
        (best.phases, best.signal)
    }

    /// L-BFGS (Nocedal & Wright 2006, alg. 7.4, memory [`LBFGS_MEMORY`]) on
    /// ln(Σ |x_n / s|^p) / p over the phases, with backtracking (Armijo)
    /// steps; `s` is the starting peak, so the powers neither overflow nor
    /// all underflow. Every signal evaluated is offered to `best`.
    fn minimise_lp(
        &mut self,
        harmonics: &[u64],
        amplitudes: &[f64],
        mut phases: Vec<f64>,
        p: i32,
        iterations: usize,
        best: &mut Best,
    ) -> Vec<f64> {
        let scale = peak_abs(&self.synthesise(harmonics, amplitudes, &phases, |_| 1.0.into()));
        let mut gradient = vec![0.0; phases.len()];
        let mut value = self.lp_norm(
            harmonics,
            amplitudes,
            &phases,
            p,
            scale,
            &mut gradient,
            best,
        );
        let mut memory: std::collections::VecDeque<(Vec<f64>, Vec<f64>, f64)> =
            std::collections::VecDeque::with_capacity(LBFGS_MEMORY);
        let mut trial_gradient = vec![0.0; phases.len()];
        for _ in 0..iterations {
            let mut direction = lbfgs_direction(&gradient, &memory);
            let mut slope = dot(&gradient, &direction);
            if slope.is_nan() || slope >= 0.0 {
                memory.clear();
                direction = gradient.iter().map(|g| -g).collect();
                slope = -dot(&gradient, &gradient);
                if slope.is_nan() || slope >= 0.0 {
                    break;
                }
            }
            // Without curvature pairs yet, a first step that turns no phase
            // by more than 0.1 rad.
            let mut step = if memory.is_empty() {
                0.1 / direction.iter().fold(0.0f64, |m, d| m.max(d.abs()))
            } else {
                1.0
            };
            let mut accepted = None;
            for _ in 0..LINE_SEARCH_STEPS {
                let trial: Vec<f64> = phases
                    .iter()
                    .zip(&direction)
                    .map(|(phi, d)| phi + step * d)
                    .collect();
                let trial_value = self.lp_norm(
                    harmonics,
                    amplitudes,
                    &trial,
                    p,
                    scale,
                    &mut trial_gradient,
                    best,
                );
                if trial_value <= value + 1e-4 * step * slope {
                    accepted = Some((trial, trial_value));
                    break;
                }
                step *= 0.5;
            }
            let Some((trial, trial_value)) = accepted else {
                break;
            };
            let s: Vec<f64> = trial.iter().zip(&phases).map(|(a, b)| a - b).collect();
            let y: Vec<f64> = trial_gradient
                .iter()
                .zip(&gradient)
                .map(|(a, b)| a - b)
                .collect();
            let curvature = dot(&s, &y);
            if curvature > 1e-300 {
                if memory.len() == LBFGS_MEMORY {
                    memory.pop_front();
                }
                memory.push_back((s, y, 1.0 / curvature));
            }
            let improvement = value - trial_value;
            phases = trial;
            value = trial_value;
            std::mem::swap(&mut gradient, &mut trial_gradient);
            if improvement < 1e-12 * value.abs().max(1e-300) {
                break;
            }
        }
        phases
    }

    /// ln(Σ |x_n / scale|^p) / p for the signal of `phases`, its gradient in
    /// `gradient`; the signal is offered to `best`.
    #[allow(clippy::too_many_arguments)]
    fn lp_norm(
        &mut self,
        harmonics: &[u64],
        amplitudes: &[f64],
        phases: &[f64],
        p: i32,
        scale: f64,
        gradient: &mut [f64],
        best: &mut Best,
    ) -> f64 {
        self.set_phasors(phases);
        self.synthesise_from_phasors(harmonics, amplitudes, |_| 1.0.into());
        let pass = lp_pass(
            &self.signal,
            &mut self.weights,
            p.trailing_zeros(),
            1.0 / scale,
        );
        best.offer_measured(
            crest_of(pass.peak, pass.sum_squares, self.n),
            phases,
            &self.signal,
        );
        // ∂/∂φ_k ln(S)/p = (1/S) Σ w_n ∂(x_n/s)/∂φ_k with
        // ∂x_n/∂φ_k = −a_k sin(2πkn/N + φ_k) = −a_k Im(e^{j(2πkn/N + φ_k)}):
        // the sum over n is the conjugate of the forward DFT of w at bin k.
        let mut weights = std::mem::take(&mut self.weights);
        self.analyse(&mut weights);
        self.weights = weights;
        let sum = pass.sum_power;
        for (((g, &k), &a), &phasor) in gradient
            .iter_mut()
            .zip(harmonics)
            .zip(amplitudes)
            .zip(&self.phasors)
        {
            let w = self.spectrum[k as usize].conj();
            *g = -(a / scale) * (phasor * w).im / sum;
        }
        sum.ln() / f64::from(p)
    }
}

/// What one pass over a period gives the L_p objective: Σ (x/s)^p, and the
/// peak and Σ x² of the crest factor.
struct LpPass {
    sum_power: f64,
    peak: f64,
    sum_squares: f64,
}

/// Lanes of [`lp_pass`]'s sums: independent running sums the compiler keeps
/// in vector registers, where one running sum is a chain of dependent adds
/// as long as the period.
const LANES: usize = 8;

/// The weights (x/s)^(p−1) of the L_p gradient into `weights`, for p = 2^m
/// (`squarings` = m), with the sums of one pass over `signal`. y^(p−1) is
/// y · y² · y⁴ ⋯ y^(p/2): m − 1 squarings and as many products, no
/// division, and 0 at y = 0.
fn lp_pass(signal: &[f64], weights: &mut [f64], squarings: u32, inverse_scale: f64) -> LpPass {
    let mut sums = LaneSums::default();
    let mut chunks = signal.chunks_exact(LANES);
    let mut weight_chunks = weights.chunks_exact_mut(LANES);
    for (x, w) in (&mut chunks).zip(&mut weight_chunks) {
        sums.add_block(x, w, squarings, inverse_scale);
    }
    sums.add_block(
        chunks.remainder(),
        weight_chunks.into_remainder(),
        squarings,
        inverse_scale,
    );
    LpPass {
        sum_power: sums.power.iter().sum(),
        peak: sums.peak.iter().fold(0.0, |m, &v| m.max(v)),
        sum_squares: sums.squares.iter().sum(),
    }
}

/// [`lp_pass`]'s running sums, one per lane.
#[derive(Default)]
struct LaneSums {
    power: [f64; LANES],
    peak: [f64; LANES],
    squares: [f64; LANES],
}

impl LaneSums {
    /// Up to [`LANES`] samples: each step runs over all lanes at once, so
    /// the loops have a fixed length the compiler turns into vector code.
    fn add_block(&mut self, x: &[f64], w: &mut [f64], squarings: u32, inverse_scale: f64) {
        let len = x.len().min(w.len()).min(LANES);
        let mut y = [0.0; LANES];
        for lane in 0..len {
            y[lane] = x[lane] * inverse_scale;
        }
        let mut power = y;
        let mut weight = y;
        for _ in 1..squarings {
            for lane in 0..LANES {
                power[lane] *= power[lane];
                weight[lane] *= power[lane];
            }
        }
        for lane in 0..len {
            w[lane] = weight[lane];
            self.power[lane] += weight[lane] * y[lane];
            let magnitude = x[lane].abs();
            if magnitude > self.peak[lane] {
                self.peak[lane] = magnitude;
            }
            self.squares[lane] += x[lane] * x[lane];
        }
    }
}

/// The lowest crest factor met so far, its phases and its signal.
struct Best {
    crest: f64,
    phases: Vec<f64>,
    signal: Vec<f64>,
}

impl Best {
    /// Keeps `signal` if its crest factor is lower; says whether it was.
    fn offer(&mut self, phases: &[f64], signal: &[f64]) -> bool {
        self.offer_measured(crest_factor(signal), phases, signal)
    }

    /// [`Best::offer`] with the signal's crest factor already known.
    fn offer_measured(&mut self, crest: f64, phases: &[f64], signal: &[f64]) -> bool {
        let lower = crest < self.crest * (1.0 - 1e-9);
        if lower {
            self.crest = crest;
            self.phases.clear();
            self.phases.extend_from_slice(phases);
            self.signal.clear();
            self.signal.extend_from_slice(signal);
        }
        lower
    }
}

/// The L-BFGS two-loop recursion: −H∇ from the curvature pairs (s, y, 1/yᵀs).
fn lbfgs_direction(
    gradient: &[f64],
    memory: &std::collections::VecDeque<(Vec<f64>, Vec<f64>, f64)>,
) -> Vec<f64> {
    let mut q: Vec<f64> = gradient.to_vec();
    let mut alphas = Vec::with_capacity(memory.len());
    for (s, y, rho) in memory.iter().rev() {
        let alpha = rho * dot(s, &q);
        q.iter_mut().zip(y).for_each(|(q, y)| *q -= alpha * y);
        alphas.push(alpha);
    }
    if let Some((s, y, _)) = memory.back() {
        let gamma = dot(s, y) / dot(y, y);
        q.iter_mut().for_each(|q| *q *= gamma);
    }
    for ((s, y, rho), alpha) in memory.iter().zip(alphas.into_iter().rev()) {
        let beta = rho * dot(y, &q);
        q.iter_mut()
            .zip(s)
            .for_each(|(q, s)| *q += (alpha - beta) * s);
    }
    q.iter_mut().for_each(|q| *q = -*q);
    q
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

/// Samples per cycle of the highest line on the grid the crest-factor search
/// runs on (at least; rounded up to a power of two).
const OPTIMISE_OVERSAMPLING: usize = 8;

/// How far below the peak each clipping step cuts, as a share of the way
/// from the peak to the RMS.
const CLIP_DEPTH: f64 = 0.3;

/// Clipping iterations before the L_p stage, at most.
const CLIP_ITERATIONS: usize = 20;

/// The L_p norms minimised in turn (powers of two, so |x|^p = x^p is
/// reached by squarings).
const LP_NORMS: [i32; 3] = [8, 32, 128];

/// L-BFGS iterations per norm, at most.
const LP_ITERATIONS: usize = 40;

/// L-BFGS iterations of the finest norm on the full grid after a coarse
/// search.
const REFINE_ITERATIONS: usize = 20;

/// Curvature pairs L-BFGS keeps.
const LBFGS_MEMORY: usize = 8;

/// Halvings of a step before the line search gives up.
const LINE_SEARCH_STEPS: usize = 30;

/// `period` repeated `cycles` times (`total` samples).
fn repeat(mut period: Vec<f64>, cycles: usize, total: usize) -> Vec<f64> {
    let n = period.len();
    period.reserve(total - n);
    for _ in 1..cycles {
        period.extend_from_within(..n);
    }
    period
}
