//! Spectral identification (seed paper, System Identification section):
//! recording → cycles → per-cycle DFT → cycle-averaged spectra → FRF
//! (eq. 1), coherence (eq. 2), Peterka's 95 % confidence bands, the
//! even-harmonic nonlinearity check, and the cycle-averaged time series.
//!
//! Spectra are one-sided densities. For a cycle of N samples at fs Hz with
//! DFT X[k] = Σ x[n] e^{−2πikn/N}, harmonic k (0 < k < N/2, frequency
//! k·fs/N) has
//!
//! Φ_xy[k] = 2 / (fs·N) · mean over cycles of conj(X[k])·Y[k],
//!
//! in (recording unit)²/Hz, so Σ_k Φ_xx[k]·fs/N is the mean square of the
//! cycle (Parseval) without its mean. The FRF H = Φ_SS,BS / Φ_SS,SS and the
//! coherence γ² = |Φ_SS,BS|² / (Φ_SS,SS Φ_BS,BS) are ratios, so the unit and
//! the scale cancel; H of angle over angle is unitless.
//!
//! Averaging the cross spectrum over cycles (not the coefficients first, then
//! squaring) is what makes γ² < 1 when the response has a non-periodic part;
//! for a periodic stimulus H is the same either way (Peterka 2002).

pub mod binning;
pub mod cycle_spectra;
mod error;
pub mod fft_plans;
pub(crate) mod ideal_prts;

pub use binning::{Binning, DEFAULT_POINTS_PER_DECADE, PETERKA_GROUPS_80};
pub use cycle_spectra::CycleSpectra;
pub use error::{SpectralError, NOT_ODD_HARMONIC_MESSAGE};

use crate::recording::design::{line_mask, NamedDesign};
use crate::recording::{Cycles, Recording, RecordingError, ValidRecording};
use crate::units::StimulusKind;
use ideal_prts::ideal_prts;
use num_complex::Complex64;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, FisherSnedecor};
use std::sync::Arc;

/// Largest share of stimulus power on even harmonics, in %, that still counts
/// as an odd-harmonic (PRTS-like) perturbation.
pub const MAX_STIMULUS_EVEN_POWER_PCT: f64 = 1.0;

/// Stimulus power below this fraction of a reference is rounding, not
/// excitation (double-precision rounding sits near 1e-32): an odd harmonic
/// below it relative to the strongest is not excited and is left out (an
/// FRF there would only amplify rounding), and a stimulus whose harmonics
/// together fall below it relative to its total (DC included) has no power.
const ROUNDING_POWER_FRACTION: f64 = 1e-20;

/// Confidence level of the bands.
pub const CONFIDENCE: f64 = 0.95;

/// What to compute.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FrfOptions {
    pub binning: Binning,
    /// Highest frequency analysed, in Hz (inclusive); `None`: every harmonic
    /// below Nyquist.
    pub f_max_hz: Option<f64>,
    /// What is taken out of the response before its spectra.
    pub detrend: Detrend,
}

/// What is taken out of the response before its spectra.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Detrend {
    /// Nothing: the cycle average keeps the response's offset.
    None,
    /// The mean of the analysed response, from the cycle average (no
    /// harmonic k ≥ 1 sees a constant, so the FRF is that of `none`).
    #[default]
    Mean,
    /// One straight line over the whole analysed span, its slope estimated
    /// from the means of the analysed windows (a periodic part has the same
    /// mean in every whole cycle, so it cancels exactly; a line fitted inside
    /// each window would take part of the periodic response with it), then
    /// the mean.
    Linear,
}

impl Detrend {
    pub const NAMES: [&'static str; 3] = ["none", "mean", "linear"];

    pub fn name(self) -> &'static str {
        match self {
            Detrend::None => "none",
            Detrend::Mean => "mean",
            Detrend::Linear => "linear",
        }
    }

    /// Reads `none`, `mean` or `linear`.
    pub fn parse(text: &str) -> Option<Detrend> {
        match text {
            "none" => Some(Detrend::None),
            "mean" => Some(Detrend::Mean),
            "linear" => Some(Detrend::Linear),
            _ => None,
        }
    }
}

/// The nonparametric frequency response of one recording. Serialises to the
/// canonical FRF JSON (openapi.yaml's `Frf`) plus extras; [`Frf::cycle_average`] is not
/// serialised (it is long) but is public for the fit's VAF.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Frf {
    /// One entry per FRF point, ascending in frequency.
    pub frequencies: Vec<FrfPoint>,
    pub cycles_analysed: usize,
    /// Quality checks of the recording and its spectra ([`crate::quality`]).
    pub warnings: Vec<crate::quality::Warning>,
    /// Share of the response power, in %, on the harmonics up to `f_max_hz`
    /// that the stimulus does not excite (the even ones and any odd one
    /// without stimulus power): nonlinearity, non-stationarity or a wrong
    /// cycle length.
    pub nonexcited_power_pct: f64,
    /// What was taken out of the response before its spectra.
    pub detrend: Detrend,
    /// Slope removed with `detrend = linear`, in the recording's unit per
    /// second; null otherwise.
    pub detrend_slope_per_s: Option<f64>,
    /// Share of the response power (cycle-averaged PSD) on the even
    /// harmonics, in %, over harmonics 1 … `f_max_hz` (DC excluded).
    pub even_harmonic_power_pct: f64,
    /// Variance of the cycle-averaged response, in `power_unit`.
    pub periodic_power: f64,
    /// Mean squared deviation of the analysed response cycles from their
    /// average (the remnant, non-periodic sway), in `power_unit`.
    pub remnant_power: f64,
    /// `none`, `peterka` or `log`.
    pub binning: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub points_per_decade: Option<f64>,
    /// Unit of `periodic_power`, `remnant_power` and of the PSDs per point:
    /// the recording's angle unit squared (`deg^2`, `rad^2`); PSDs per Hz.
    pub power_unit: String,
    pub sample_rate_hz: f64,
    pub cycle_samples: usize,
    /// 1 / cycle duration, in Hz.
    pub fundamental_hz: f64,
    /// Highest harmonic frequency analysed, in Hz.
    pub f_max_hz: f64,
    /// Share of the stimulus power on even harmonics, in % (the odd-harmonic
    /// check; at most [`MAX_STIMULUS_EVEN_POWER_PCT`]): over the harmonics up
    /// to `f_max_hz` (2.05 Hz by default), out of the even ones and the odd
    /// ones where the ideal PRTS (`prts`, when given) has power.
    pub stimulus_even_harmonic_power_pct: f64,
    /// `torque` when the stimulus is a torque (N·m); left out for an angle.
    #[serde(skip_serializing_if = "StimulusKind::is_angle")]
    pub stimulus_kind: StimulusKind,
    /// Unit of H: `rad/(N·m)` over a torque; left out for an angle stimulus,
    /// where H is unitless. Over a torque the response PSD, `periodic_power`
    /// and `remnant_power` are in rad² (`power_unit`) and the stimulus PSD
    /// in (N·m)²/Hz.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unit: Option<&'static str>,
    /// Which windows were analysed.
    pub cycles: Cycles,
    /// What reading the file changed (gaps filled, resampling), if anything.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub input: Option<crate::recording::InputReport>,
    /// For a recording with two stimuli (`stimulus_visual`): each
    /// stimulus' FRF on its own lines, with its coherence; the document's
    /// own points are the support stimulus'. Left out otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frfs: Option<Box<StimulusFrfs>>,
    #[serde(skip)]
    pub cycle_average: CycleAverage,
}

/// The FRFs of a trial with two stimuli on disjoint lines.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StimulusFrfs {
    /// Body sway over the support-surface stimulus, on its lines.
    pub support: Frf,
    /// Body sway over the visual-scene stimulus (`stimulus_visual`), on its
    /// lines.
    pub visual: Frf,
}

impl Frf {
    /// Bytes this FRF holds on the heap (points, their harmonics, the cycle
    /// averages and lists), for a cache bounded in bytes.
    pub fn heap_bytes(&self) -> usize {
        let points: usize = self
            .frequencies
            .iter()
            .map(|p| size_of::<FrfPoint>() + p.harmonics.len() * size_of::<usize>())
            .sum();
        let series = self.cycle_average.stimulus_rad.len() + self.cycle_average.response_rad.len();
        let starts = self.cycles.response_starts.len() + self.cycles.stimulus_starts.len();
        let stimuli = self
            .frfs
            .as_ref()
            .map_or(0, |f| f.support.heap_bytes() + f.visual.heap_bytes());
        points
            + series * size_of::<f64>()
            + starts * size_of::<usize>()
            + self.warnings.len() * size_of::<crate::quality::Warning>()
            + stimuli
    }
}

/// One FRF point (one harmonic, or a group of them averaged).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct FrfPoint {
    /// Frequency in Hz (mean of the member harmonics).
    pub f_hz: f64,
    /// Real and imaginary part of H (unitless).
    pub re: f64,
    pub im: f64,
    /// |H|.
    pub gain: f64,
    /// arg H in degrees, unwrapped continuously from the lowest frequency.
    pub phase_deg: f64,
    /// γ², from 0 to 1.
    pub coherence: f64,
    /// Peterka's 95 % band for the gain, [|H| − r, |H| + r] (lower end
    /// clipped at 0); `null` when ν ≤ 2 (one cycle and one harmonic).
    pub gain_ci95: Option<[f64; 2]>,
    /// 95 % band for the phase, phase ± asin(r/|H|), in degrees; ±180°
    /// when r ≥ |H| (phase undetermined); `null` when ν ≤ 2.
    pub phase_ci95_deg: Option<[f64; 2]>,
    /// Harmonic numbers k (frequency k·fundamental_hz) averaged here.
    pub harmonics: Vec<usize>,
    /// Φ_SS,SS and Φ_BS,BS averaged over the members, in power_unit/Hz.
    pub stimulus_psd: f64,
    pub response_psd: f64,
}

impl FrfPoint {
    /// H as a complex number.
    pub fn h(&self) -> Complex64 {
        Complex64::new(self.re, self.im)
    }
}

/// The cycle-averaged stimulus and response windows in radians (a torque
/// stimulus in N·m): what a fitted
/// model is simulated against for the variance accounted for.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct CycleAverage {
    pub sample_rate_hz: f64,
    pub stimulus_rad: Vec<f64>,
    pub response_rad: Vec<f64>,
}

/// Cycle-averaged one-sided spectra of a recording at the harmonics
/// k = 0 … N/2 of its cycle (see the module docs for the scaling).
#[derive(Debug, Clone, PartialEq)]
pub struct Spectra {
    pub fundamental_hz: f64,
    pub cycles: usize,
    /// Φ_SS,SS[k], in unit²/Hz.
    pub stimulus_psd: Vec<f64>,
    /// Φ_BS,BS[k], in unit²/Hz.
    pub response_psd: Vec<f64>,
    /// Φ_SS,BS[k] = conj(SS)·BS, in unit²/Hz.
    pub cross_psd: Vec<Complex64>,
}

/// Per-sample sums of the analysed stimulus and response windows, taken
/// while the windows are copied for their FFTs so that the cycle average
/// needs no second pass over the recording.
struct WindowSums {
    stimulus: Vec<f64>,
    response: Vec<f64>,
}

impl Spectra {
    /// Spectra of the windows `stimulus[s..s+N]` and `response[r..r+N]` for
    /// each pair of starts. One FFT plan and one set of buffers serve all
    /// windows.
    pub fn of_windows(
        stimulus: &[f64],
        response: &[f64],
        cycles: &Cycles,
        sample_rate_hz: f64,
    ) -> Spectra {
        Self::of_windows_summing(stimulus, response, cycles, sample_rate_hz, None)
    }

    /// [`Spectra::of_windows`], also adding each window into `sums` if given.
    fn of_windows_summing(
        stimulus: &[f64],
        response: &[f64],
        cycles: &Cycles,
        sample_rate_hz: f64,
        sums: Option<&mut WindowSums>,
    ) -> Spectra {
        let n = cycles.cycle_samples;
        let bins = n / 2 + 1;
        let mut sxx = vec![0.0; bins];
        let mut syy = vec![0.0; bins];
        let mut sxy = vec![Complex64::new(0.0, 0.0); bins];
        for_each_window_dft(stimulus, response, cycles, sums, |x, y| {
            for ((((sxx, syy), sxy), x), y) in
                sxx.iter_mut().zip(&mut syy).zip(&mut sxy).zip(x).zip(y)
            {
                *sxx += x.norm_sqr();
                *syy += y.norm_sqr();
                *sxy += x.conj() * y;
            }
        });
        Spectra::scaled(sxx, syy, sxy, sample_rate_hz, n, cycles.cycles_analysed)
    }

    /// The spectra from the raw sums Σ|X|², Σ|Y|², Σ conj(X)·Y over
    /// `cycles` windows of `n` samples: scaled to one-sided densities
    /// averaged over the cycles (the module docs' 2 / (fs·N) per cycle).
    fn scaled(
        mut sxx: Vec<f64>,
        mut syy: Vec<f64>,
        mut sxy: Vec<Complex64>,
        sample_rate_hz: f64,
        n: usize,
        cycles: usize,
    ) -> Spectra {
        let scale = 2.0 / (sample_rate_hz * n as f64 * cycles as f64);
        sxx.iter_mut()
            .chain(syy.iter_mut())
            .for_each(|v| *v *= scale);
        sxy.iter_mut().for_each(|v| *v *= scale);
        Spectra {
            fundamental_hz: sample_rate_hz / n as f64,
            cycles,
            stimulus_psd: sxx,
            response_psd: syy,
            cross_psd: sxy,
        }
    }

    /// Share in % of `psd` over harmonics 1..=k_top that lies on even k.
    fn even_share_pct(psd: &[f64], k_top: usize) -> Option<f64> {
        let band = &psd[1..=k_top];
        let total: f64 = band.iter().sum();
        let even: f64 = band.iter().skip(1).step_by(2).sum();
        (total > 0.0).then(|| 100.0 * even / total)
    }
}

/// Calls `each(X, Y)` with the DFTs (harmonics 0 … N/2) of each analysed
/// stimulus and response window pair, in the order of `cycles`, adding each
/// window into `sums` if given. One FFT plan and one set of buffers serve
/// all windows.
fn for_each_window_dft(
    stimulus: &[f64],
    response: &[f64],
    cycles: &Cycles,
    mut sums: Option<&mut WindowSums>,
    mut each: impl FnMut(&[Complex64], &[Complex64]),
) {
    let n = cycles.cycle_samples;
    let fft = crate::spectral::fft_plans::forward(n);
    let mut input = fft.make_input_vec();
    let mut scratch = fft.make_scratch_vec();
    let mut x = fft.make_output_vec();
    let mut y = fft.make_output_vec();
    for (&s, &r) in cycles.stimulus_starts.iter().zip(&cycles.response_starts) {
        let stimulus_sum = sums.as_deref_mut().map(|sums| &mut sums.stimulus[..]);
        copy_window(&stimulus[s..s + n], &mut input, stimulus_sum);
        // Lengths come from the same plan, so processing cannot fail.
        let _ = fft.process_with_scratch(&mut input, &mut x, &mut scratch);
        let response_sum = sums.as_deref_mut().map(|sums| &mut sums.response[..]);
        copy_window(&response[r..r + n], &mut input, response_sum);
        let _ = fft.process_with_scratch(&mut input, &mut y, &mut scratch);
        each(&x, &y);
    }
}

/// Copies a window into the FFT input (which the transform overwrites),
/// adding it into `sum` in the same pass.
fn copy_window(window: &[f64], input: &mut [f64], sum: Option<&mut [f64]>) {
    match sum {
        Some(sum) => {
            for ((dst, acc), &v) in input.iter_mut().zip(sum).zip(window) {
                *dst = v;
                *acc += v;
            }
        }
        None => input.copy_from_slice(window),
    }
}

/// The FRF, coherence, confidence bands, nonlinearity check and cycle
/// averages of a recording (the main entry point of the science core's
/// first half).
pub fn frequency_response(
    recording: &Recording,
    options: &FrfOptions,
) -> Result<Frf, SpectralError> {
    check_options(options)?;
    let cycles = recording.cycles()?;
    let stimulus = recording.stimulus_series()?;
    let excitation = excitation(recording, cycles.cycle_samples)?;
    Ok(check_all(recording, cycles, &stimulus, &excitation, options)?.finish())
}

/// [`frequency_response`] of a recording validated once: its cycles and
/// stimulus as resolved then, and its excited lines (for a PRTS, from the
/// ideal signal's spectrum) computed on the first call and kept with it.
pub fn frequency_response_valid(
    valid: &ValidRecording,
    options: &FrfOptions,
) -> Result<Frf, SpectralError> {
    Ok(frequency_response_checked(valid, options)?.finish())
}

/// The first step of [`frequency_response_valid`]: the spectra and every
/// check that can refuse the recording, with the figures they give
/// ([`CheckedFrf::figures`]); [`CheckedFrf::finish`] then makes the points,
/// cycle averages and warnings, and cannot fail. A caller that needs only
/// the checks' verdict and figures can act on them before the rest is made
/// (the service stores a recording meanwhile).
pub fn frequency_response_checked<'a>(
    valid: &'a ValidRecording,
    options: &FrfOptions,
) -> Result<CheckedFrf<'a>, SpectralError> {
    check_options(options)?;
    let recording = valid.recording();
    let cycles = valid.cycles();
    let excitation = valid
        .excitation
        .get_or_init(|| excitation(recording, cycles.cycle_samples))
        .as_ref()
        .map_err(|e| SpectralError::Recording(e.clone()))?;
    check_all(
        recording,
        cycles.clone(),
        valid.stimulus(),
        excitation,
        options,
    )
}

/// An FRF whose checks have passed: the spectra and what its points, cycle
/// averages and warnings are made from, for the support stimulus and, for a
/// recording with a visual stimulus too, for that one.
pub struct CheckedFrf<'a> {
    support: CheckedStimulus<'a>,
    visual: Option<CheckedStimulus<'a>>,
}

/// The figures an FRF's checks give, final before its points are made:
/// what a stored recording's summary holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckFigures<'a> {
    pub cycles: &'a Cycles,
    /// Hz.
    pub fundamental_hz: f64,
    /// %, of the stimulus power on the checked harmonics.
    pub stimulus_even_harmonic_power_pct: f64,
    /// %, of the response power below the band's top.
    pub even_harmonic_power_pct: f64,
}

impl CheckedFrf<'_> {
    /// The checks' figures (the support stimulus', as [`Frf`] reports them).
    pub fn figures(&self) -> CheckFigures<'_> {
        let support = &self.support;
        CheckFigures {
            cycles: &support.cycles,
            fundamental_hz: support.spectra.fundamental_hz,
            stimulus_even_harmonic_power_pct: support.stimulus_even_pct,
            even_harmonic_power_pct: support.even_harmonic_power_pct,
        }
    }

    /// The FRF: the support stimulus' and, with a visual stimulus, each
    /// stimulus' own on its lines in `frfs`.
    pub fn finish(self) -> Frf {
        let Some(visual) = self.visual else {
            return self.support.finish();
        };
        let support = self.support.finish();
        let mut visual = visual.finish();
        // That check compares the cycle-averaged stimulus with the support
        // stimulus' ideal PRTS; the visual stimulus is another signal.
        visual
            .warnings
            .retain(|w| w.code != crate::quality::Code::StimulusNotIdeal);
        let mut frf = support.clone();
        frf.frfs = Some(Box::new(StimulusFrfs { support, visual }));
        frf
    }
}

impl Frf {
    /// The figures of its checks, the same as [`CheckedFrf::figures`] gave.
    pub fn check_figures(&self) -> CheckFigures<'_> {
        CheckFigures {
            cycles: &self.cycles,
            fundamental_hz: self.fundamental_hz,
            stimulus_even_harmonic_power_pct: self.stimulus_even_harmonic_power_pct,
            even_harmonic_power_pct: self.even_harmonic_power_pct,
        }
    }
}

/// Which harmonics of the cycle carry one stimulus' power.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Excited {
    /// The seed method's rule for a PRTS or an undeclared stimulus: the odd
    /// harmonics with measured stimulus power; `ideal` is the PRTS's own
    /// mask (which odd ones its ideal signal excites), when known.
    Odd { ideal: Option<Arc<[bool]>> },
    /// A designed stimulus' lines, as a mask over harmonics 0 … N/2.
    Lines(Vec<bool>),
}

impl Excited {
    /// Whether harmonic `k` carries stimulus power: one of the candidate
    /// lines (odd ones, or the design's) with power beyond rounding beside
    /// the `strongest` candidate's.
    fn carries(&self, k: usize, stimulus_psd: &[f64], strongest: f64) -> bool {
        let candidate = match self {
            Excited::Odd { .. } => k % 2 == 1,
            Excited::Lines(mask) => mask[k],
        };
        candidate && stimulus_psd[k] > ROUNDING_POWER_FRACTION * strongest
    }
}

/// The excited lines of a recording's stimuli: the support stimulus', and
/// for a second (visual) stimulus its own and both nominal line masks, each
/// left out of the other's non-excited share.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Excitation {
    support: Excited,
    visual: Option<VisualExcitation>,
}

#[derive(Debug, Clone, PartialEq)]
struct VisualExcitation {
    excited: Excited,
    support_lines: Vec<bool>,
    visual_lines: Vec<bool>,
}

/// The excitation of `recording`'s stimuli for a cycle of `n` samples.
pub(crate) fn excitation(recording: &Recording, n: usize) -> Result<Excitation, RecordingError> {
    let fs = recording.sample_rate_hz;
    let excited = |design: Option<NamedDesign>| -> Result<Excited, RecordingError> {
        Ok(match design {
            Some(design) if !design.is_prts() => Excited::Lines(line_mask(&design.lines(fs)?, n)),
            Some(design) => Excited::Odd {
                ideal: design
                    .prts()
                    .and_then(|spec| ideal_prts(spec, fs, n))
                    .map(|ideal| Arc::clone(&ideal.excited)),
            },
            None => Excited::Odd { ideal: None },
        })
    };
    let support = excited(recording.support_design())?;
    let visual = match recording.visual_design() {
        Some(design) => Some(VisualExcitation {
            excited: excited(Some(design))?,
            support_lines: line_mask(&recording.support_lines(n)?, n),
            visual_lines: line_mask(&design.lines(fs)?, n),
        }),
        None => None,
    };
    Ok(Excitation { support, visual })
}

/// The checks of the support stimulus and, for a recording with a visual
/// stimulus too, of that one, each on its own lines.
fn check_all<'a>(
    recording: &'a Recording,
    cycles: Cycles,
    stimulus: &[f64],
    excitation: &'a Excitation,
    options: &FrfOptions,
) -> Result<CheckedFrf<'a>, SpectralError> {
    let Some(visual) = &excitation.visual else {
        let support = check(
            recording,
            cycles,
            stimulus,
            &excitation.support,
            None,
            options,
        )?;
        return Ok(CheckedFrf {
            support,
            visual: None,
        });
    };
    let visual_series = recording
        .stimulus_visual
        .as_deref()
        .ok_or(RecordingError::VisualDesignWithoutSeries)?;
    let support = check(
        recording,
        cycles.clone(),
        stimulus,
        &excitation.support,
        Some(&visual.visual_lines),
        options,
    )?;
    let visual = check(
        recording,
        cycles,
        visual_series,
        &visual.excited,
        Some(&visual.support_lines),
        options,
    )?;
    Ok(CheckedFrf {
        support,
        visual: Some(visual),
    })
}

/// The FRF options' own checks, made before the recording's.
fn check_options(options: &FrfOptions) -> Result<(), SpectralError> {
    options.binning.validate()?;
    if let Some(f_max) = options.f_max_hz {
        if !(f_max.is_finite() && f_max > 0.0) {
            return Err(SpectralError::FMaxNotPositive { value: f_max });
        }
    }
    Ok(())
}

/// The checks of a validated recording with its resolved `cycles` and one
/// `stimulus` series with its `excited` lines; `other` marks the lines of a
/// second stimulus, which are left out of the non-excited share.
fn check<'a>(
    recording: &'a Recording,
    cycles: Cycles,
    stimulus: &[f64],
    excited: &'a Excited,
    other: Option<&[bool]>,
    options: &FrfOptions,
) -> Result<CheckedStimulus<'a>, SpectralError> {
    let fs = recording.sample_rate_hz;
    let n = cycles.cycle_samples;
    let (response, slope_per_sample) = analysed_response(recording, &cycles, options.detrend);
    let mut sums = WindowSums {
        stimulus: vec![0.0; n],
        response: vec![0.0; n],
    };
    let spectra = Spectra::of_windows_summing(stimulus, &response, &cycles, fs, Some(&mut sums));
    let f0 = spectra.fundamental_hz;

    // Harmonics strictly below Nyquist and up to f_max.
    let below_nyquist = (n - 1) / 2;
    let k_top = match options.f_max_hz {
        Some(f_max) => ((f_max / f0 * (1.0 + 1e-12)).floor() as usize).min(below_nyquist),
        None => below_nyquist,
    };
    if k_top == 0 {
        return Err(SpectralError::NoFrequencies {
            f_max_hz: options.f_max_hz.unwrap_or(0.0),
            lowest_hz: f0,
            nyquist_hz: fs / 2.0,
        });
    }

    // A stimulus constant over its windows has only rounding on the
    // harmonics; its even share would be noise, so say what is wrong.
    let harmonic_power: f64 = spectra.stimulus_psd[1..=k_top].iter().sum();
    let all_power: f64 = spectra.stimulus_psd.iter().sum();
    if harmonic_power <= ROUNDING_POWER_FRACTION * all_power || harmonic_power == 0.0 {
        return Err(SpectralError::StimulusWithoutPower);
    }
    let k_check = odd_check_top(k_top, f0, options.f_max_hz);
    let (candidates, stimulus_even_pct) = match excited {
        Excited::Odd { ideal } => {
            let pct = stimulus_even_share_pct(&spectra.stimulus_psd, k_check, ideal.as_deref())
                .ok_or(SpectralError::StimulusWithoutPower)?;
            if pct > MAX_STIMULUS_EVEN_POWER_PCT {
                return Err(SpectralError::NotOddHarmonic {
                    even_power_pct: pct,
                    limit_pct: MAX_STIMULUS_EVEN_POWER_PCT,
                    top_hz: k_check as f64 * f0,
                });
            }
            ((1..=k_top).step_by(2).collect::<Vec<usize>>(), pct)
        }
        Excited::Lines(mask) => {
            // The same check for any design: power off its lines (for a
            // PRTS the even harmonics) is a wrong period or window.
            let pct = share_pct(&spectra.stimulus_psd[1..=k_check], |i| !mask[i + 1]);
            if pct > MAX_STIMULUS_EVEN_POWER_PCT {
                return Err(SpectralError::OffDesignLines {
                    off_design_power_pct: pct,
                    limit_pct: MAX_STIMULUS_EVEN_POWER_PCT,
                    top_hz: k_check as f64 * f0,
                });
            }
            let lines: Vec<usize> = (1..=k_top).filter(|&k| mask[k]).collect();
            if lines.is_empty() {
                return Err(SpectralError::NoFrequencies {
                    f_max_hz: options.f_max_hz.unwrap_or(0.0),
                    lowest_hz: mask.iter().position(|&m| m).unwrap_or(1) as f64 * f0,
                    nyquist_hz: fs / 2.0,
                });
            }
            (lines, pct)
        }
    };
    let even_harmonic_power_pct =
        Spectra::even_share_pct(&spectra.response_psd, k_top).unwrap_or(0.0);

    let strongest = candidates
        .iter()
        .map(|&k| spectra.stimulus_psd[k])
        .fold(0.0, f64::max);
    let is_excited = |k: usize| excited.carries(k, &spectra.stimulus_psd, strongest);
    // Power on the other stimulus' lines is that stimulus' response, not
    // distortion.
    let other_line = |k: usize| other.is_some_and(|mask| mask.get(k).copied().unwrap_or(false));
    let own: Vec<f64> = (1..=k_top)
        .map(|k| {
            if other_line(k) {
                0.0
            } else {
                spectra.response_psd[k]
            }
        })
        .collect();
    let nonexcited_power_pct = share_pct(&own, |i| !is_excited(i + 1));
    let groups = options.binning.groups(&candidates, f0);
    if groups.is_empty() {
        return Err(SpectralError::PeterkaEmpty {
            f_max_hz: k_top as f64 * f0,
        });
    }

    Ok(CheckedStimulus {
        recording,
        options: *options,
        cycles,
        response,
        slope_per_sample,
        spectra,
        sums,
        excited,
        strongest,
        groups,
        k_top,
        nonexcited_power_pct,
        even_harmonic_power_pct,
        stimulus_even_pct,
    })
}

/// What [`check`] found, and what the rest of the FRF is made from.
struct CheckedStimulus<'a> {
    recording: &'a Recording,
    options: FrfOptions,
    cycles: Cycles,
    response: std::borrow::Cow<'a, [f64]>,
    slope_per_sample: Option<f64>,
    spectra: Spectra,
    sums: WindowSums,
    excited: &'a Excited,
    /// The strongest stimulus power on a candidate line.
    strongest: f64,
    /// The binning's groups of candidate harmonics.
    groups: Vec<Vec<usize>>,
    k_top: usize,
    nonexcited_power_pct: f64,
    even_harmonic_power_pct: f64,
    stimulus_even_pct: f64,
}

impl CheckedStimulus<'_> {
    /// The points on the excited harmonics, the cycle averages and the
    /// warnings.
    fn finish(mut self) -> Frf {
        let frequencies = self.points();
        let (recording, options) = (self.recording, self.options);
        let fs = recording.sample_rate_hz;
        let f0 = self.spectra.fundamental_hz;
        let (cycle_average, periodic_power, remnant_power) = cycle_average(
            recording,
            &self.response,
            self.sums,
            &self.cycles,
            options.detrend,
        );
        let mut frf = Frf {
            frequencies,
            cycles_analysed: self.cycles.cycles_analysed,
            warnings: Vec::new(),
            nonexcited_power_pct: self.nonexcited_power_pct,
            detrend: options.detrend,
            detrend_slope_per_s: self.slope_per_sample.map(|b| b * fs),
            even_harmonic_power_pct: self.even_harmonic_power_pct,
            periodic_power,
            remnant_power,
            binning: options.binning.name(),
            points_per_decade: match options.binning {
                Binning::Log { points_per_decade } => Some(points_per_decade),
                _ => None,
            },
            power_unit: match recording.stimulus_kind {
                StimulusKind::Angle => format!("{}^2", recording.unit.symbol()),
                StimulusKind::Torque => "rad^2".to_owned(),
            },
            stimulus_kind: recording.stimulus_kind,
            unit: match recording.stimulus_kind {
                StimulusKind::Angle => None,
                StimulusKind::Torque => Some(StimulusKind::Torque.frf_unit()),
            },
            sample_rate_hz: fs,
            cycle_samples: self.cycles.cycle_samples,
            fundamental_hz: f0,
            f_max_hz: self.k_top as f64 * f0,
            stimulus_even_harmonic_power_pct: self.stimulus_even_pct,
            cycles: self.cycles,
            input: recording.input.clone(),
            frfs: None,
            cycle_average,
        };
        frf.warnings = crate::quality::frf_warnings(recording, &frf, options.f_max_hz);
        frf
    }

    /// One point per binning group, on its excited harmonics (a group with
    /// none is left out), the phase unwrapped from the lowest up.
    fn points(&mut self) -> Vec<FrfPoint> {
        let groups = std::mem::take(&mut self.groups);
        let mut quantiles = FQuantiles::default();
        let mut frequencies = Vec::with_capacity(groups.len());
        for mut members in groups {
            members.retain(|&k| {
                self.excited
                    .carries(k, &self.spectra.stimulus_psd, self.strongest)
            });
            if members.is_empty() {
                continue;
            }
            frequencies.push(point(&self.spectra, members, &mut quantiles));
        }
        unwrap_phase_deg(&mut frequencies);
        frequencies
    }
}

/// Highest harmonic the odd-harmonic check looks at: the analysis band's,
/// `f_max_hz` or else the default fit band's upper end (2.05 Hz), and at
/// least the second harmonic when the cycle has one. Above it a
/// measured stimulus holds mostly sensor noise, which lands on even and odd
/// harmonics alike and would fail an ordinary recording.
fn odd_check_top(k_top: usize, f0: f64, f_max_hz: Option<f64>) -> usize {
    let top_hz = f_max_hz.unwrap_or(crate::fit::DEFAULT_BAND_HZ.1);
    let k = (top_hz / f0 * (1.0 + 1e-12)).floor() as usize;
    // At least harmonic 2, so that a short cycle is still checked at all.
    k.max(2).min(k_top)
}

/// The odd-harmonic check: share in % of the stimulus power on harmonics
/// 1 … `k_check` that lies on even harmonics, out of the even ones and the
/// odd ones where the ideal PRTS has power (every odd one when `ideal` is
/// unknown). Noise on odd lines the PRTS leaves empty is no evidence either
/// way and is left out. `None` when there is no power at all.
fn stimulus_even_share_pct(psd: &[f64], k_check: usize, ideal: Option<&[bool]>) -> Option<f64> {
    let mut even = 0.0;
    let mut total = 0.0;
    for (k, &p) in psd.iter().enumerate().take(k_check + 1).skip(1) {
        if k % 2 == 0 {
            even += p;
            total += p;
        } else if ideal.is_none_or(|mask| mask[k]) {
            total += p;
        }
    }
    (total > 0.0).then(|| 100.0 * even / total)
}

/// Share in % of the sum of `values` on the indices `pick` selects; 0 when
/// the sum is 0.
fn share_pct(values: &[f64], pick: impl Fn(usize) -> bool) -> f64 {
    let total: f64 = values.iter().sum();
    let picked: f64 = (0..values.len())
        .filter(|&i| pick(i))
        .map(|i| values[i])
        .sum();
    if total > 0.0 {
        100.0 * picked / total
    } else {
        0.0
    }
}

/// The response as its spectra are taken ([`detrended_response`]); over a
/// torque (N·m) the FRF is angle over torque in rad/(N·m), so the response
/// goes to radians here and the torque stays as it is. Over an angle both
/// stay in `unit`, whose factor cancels in H.
fn analysed_response<'a>(
    recording: &'a Recording,
    cycles: &Cycles,
    detrend: Detrend,
) -> (std::borrow::Cow<'a, [f64]>, Option<f64>) {
    let (response, slope_per_sample) = detrended_response(recording, cycles, detrend);
    let response = match recording.stimulus_kind {
        StimulusKind::Angle => response,
        StimulusKind::Torque => std::borrow::Cow::Owned(recording.unit.to_radians(&response)),
    };
    (response, slope_per_sample)
}

/// The response the spectra are taken of, and the slope removed (in the
/// recording's unit per sample) with `detrend = linear`: the line through
/// the analysed windows' means (see [`crate::quality::trend_slope_per_sample`]),
/// taken out of the whole series at once so that every window loses the
/// same line and the periodic part is untouched.
fn detrended_response<'a>(
    recording: &'a Recording,
    cycles: &Cycles,
    detrend: Detrend,
) -> (std::borrow::Cow<'a, [f64]>, Option<f64>) {
    let slope = match detrend {
        Detrend::Linear => crate::quality::trend_slope_per_sample(&recording.response, cycles),
        Detrend::None | Detrend::Mean => None,
    };
    match slope {
        Some(b) => {
            // About the first analysed sample, so that values stay near the
            // recorded ones (only the slope matters to the harmonics).
            let origin = cycles.response_starts.iter().copied().min().unwrap_or(0) as f64;
            let detrended = recording
                .response
                .iter()
                .enumerate()
                .map(|(i, v)| v - b * (i as f64 - origin))
                .collect();
            (std::borrow::Cow::Owned(detrended), Some(b))
        }
        None => (std::borrow::Cow::Borrowed(&recording.response), None),
    }
}

/// One FRF point from the spectra summed over `members` (averaging before
/// dividing, as Peterka's frequency averaging does).
fn point(spectra: &Spectra, members: Vec<usize>, quantiles: &mut FQuantiles) -> FrfPoint {
    let count = members.len() as f64;
    let mut sxx = 0.0;
    let mut syy = 0.0;
    let mut sxy = Complex64::new(0.0, 0.0);
    for &k in &members {
        sxx += spectra.stimulus_psd[k];
        syy += spectra.response_psd[k];
        sxy += spectra.cross_psd[k];
    }
    let h = sxy / sxx;
    let coherence = if syy > 0.0 {
        (sxy.norm_sqr() / (sxx * syy)).min(1.0)
    } else {
        0.0
    };
    let gain = h.norm();
    let phase_deg = h.arg().to_degrees();
    // Peterka 2002 (after Otnes & Enochson): ν = 2 × cycles × harmonics,
    // r = sqrt(2 (1 − γ²) F_0.95(2, ν − 2) / (ν − 2) · Φ_BS,BS / Φ_SS,SS).
    let nu = 2 * spectra.cycles * members.len();
    // A line whose stimulus power is so small beside the sway's that the
    // band's radius overflows has no band to give: left out, as for a
    // single cycle, rather than written with an infinite bound.
    let radius = quantiles
        .get(nu)
        .map(|f| {
            let dof = (nu - 2) as f64;
            (2.0 * (1.0 - coherence) * f / dof * syy / sxx).sqrt()
        })
        .filter(|r| (gain + r).is_finite());
    let (gain_ci95, phase_ci95_deg) = match radius {
        Some(r) => {
            let half_phase = if r < gain {
                (r / gain).asin().to_degrees()
            } else {
                180.0
            };
            (
                Some([(gain - r).max(0.0), gain + r]),
                Some([phase_deg - half_phase, phase_deg + half_phase]),
            )
        }
        None => (None, None),
    };
    let f_hz = members.iter().map(|&k| k as f64).sum::<f64>() / count * spectra.fundamental_hz;
    FrfPoint {
        f_hz,
        re: h.re,
        im: h.im,
        gain,
        phase_deg,
        coherence,
        gain_ci95,
        phase_ci95_deg,
        harmonics: members,
        stimulus_psd: sxx / count,
        response_psd: syy / count,
    }
}

/// F(2, ν − 2) quantiles at [`CONFIDENCE`], computed once per ν.
#[derive(Default)]
struct FQuantiles(Vec<(usize, f64)>);

impl FQuantiles {
    fn get(&mut self, nu: usize) -> Option<f64> {
        if nu <= 2 {
            return None;
        }
        if let Some(&(_, f)) = self.0.iter().find(|(n, _)| *n == nu) {
            return Some(f);
        }
        let f = FisherSnedecor::new(2.0, (nu - 2) as f64)
            .ok()?
            .inverse_cdf(CONFIDENCE);
        self.0.push((nu, f));
        Some(f)
    }
}

/// Makes the phase continuous from the lowest frequency up: each phase is
/// moved by whole turns to within ±180° of the one before; the confidence
/// band moves with it.
pub(crate) fn unwrap_phase_deg(points: &mut [FrfPoint]) {
    let mut previous: Option<f64> = None;
    for point in points {
        if let Some(prev) = previous {
            let turns = ((prev - point.phase_deg) / 360.0).round();
            let shift = 360.0 * turns;
            point.phase_deg += shift;
            if let Some(band) = point.phase_ci95_deg.as_mut() {
                band[0] += shift;
                band[1] += shift;
            }
        }
        previous = Some(point.phase_deg);
    }
}

/// Cycle-averaged windows (in radians) and the periodic and remnant power
/// of the response (in the recording's unit squared), from the window sums.
fn cycle_average(
    recording: &Recording,
    response: &[f64],
    sums: WindowSums,
    cycles: &Cycles,
    detrend: Detrend,
) -> (CycleAverage, f64, f64) {
    let n = cycles.cycle_samples;
    let m = cycles.cycles_analysed as f64;
    let WindowSums {
        stimulus: mut stimulus_mean,
        response: mut response_mean,
    } = sums;
    stimulus_mean.iter_mut().for_each(|v| *v /= m);
    response_mean.iter_mut().for_each(|v| *v /= m);

    let offset = response_mean.iter().sum::<f64>() / n as f64;
    let periodic_power = response_mean
        .iter()
        .map(|v| (v - offset).powi(2))
        .sum::<f64>()
        / n as f64;
    let mut remnant_sum = 0.0;
    for &r in &cycles.response_starts {
        for (v, mean) in response[r..r + n].iter().zip(&response_mean) {
            remnant_sum += (v - mean).powi(2);
        }
    }
    let remnant_power = remnant_sum / (n as f64 * m);
    if detrend != Detrend::None {
        response_mean.iter_mut().for_each(|v| *v -= offset);
    }
    let unit = recording.unit;
    recording
        .stimulus_kind
        .stimulus_to_si_in_place(unit, &mut stimulus_mean);
    // Over a torque the response was converted before the spectra.
    if recording.stimulus_kind == StimulusKind::Angle {
        unit.to_radians_in_place(&mut response_mean);
    }
    (
        CycleAverage {
            sample_rate_hz: recording.sample_rate_hz,
            stimulus_rad: stimulus_mean,
            response_rad: response_mean,
        },
        periodic_power,
        remnant_power,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// `cycles` periods of Σ a·cos(2πkn/N) over (k, a).
    fn cosines(n: usize, cycles: usize, terms: &[(usize, f64)]) -> Vec<f64> {
        (0..n * cycles)
            .map(|i| {
                terms
                    .iter()
                    .map(|&(k, a)| a * (2.0 * PI * (k * i) as f64 / n as f64).cos())
                    .sum()
            })
            .collect()
    }

    /// 20 s cycle at 20 Hz (f0 = 0.05 Hz), two cycles (the first skipped).
    /// Stimulus power only on k = 5 and 7 (Peterka's groups 3 and 4) with
    /// amplitudes 1 and 2; the response is 2× the k = 5 part and −1× the
    /// k = 7 part.
    const WORKED_CYCLE: usize = 400;

    fn worked_recording() -> Recording {
        let n = WORKED_CYCLE;
        let stimulus = cosines(n, 2, &[(5, 1.0), (7, 2.0)]);
        let response = cosines(n, 2, &[(5, 2.0), (7, -2.0)]);
        let mut recording = Recording::new(20.0, stimulus, response);
        recording.cycle_samples = Some(n);
        recording
    }

    #[test]
    fn peterka_averages_spectra_before_dividing_as_worked_by_hand() {
        let recording = worked_recording();
        let options = FrfOptions {
            binning: Binning::Peterka,
            f_max_hz: None,
            ..FrfOptions::default()
        };
        let frf = frequency_response(&recording, &options).unwrap();
        // Only two groups hold excited harmonics: 3–4 = {5, 7} and 4–5 = {7, 9}.
        assert_eq!(frf.frequencies.len(), 2);
        let p = &frf.frequencies[0];
        assert_eq!(p.harmonics, vec![5, 7]);
        assert!((p.f_hz - 0.30).abs() < 1e-12);
        // H = Σ|X|²H_k / Σ|X|² = (1·2 + 4·(−1)) / 5 = −0.4.
        assert!((p.re + 0.4).abs() < 1e-12 && p.im.abs() < 1e-12, "{p:?}");
        // γ² = |1·2 + 4·(−1)|² / ((1 + 4)(4 + 4)) = 4 / 40.
        assert!((p.coherence - 0.1).abs() < 1e-12);
        // ν = 2 × 1 cycle × 2 harmonics = 4; F_0.95(2, 2) = 19;
        // r² = 2 (1 − 0.1) 19 / 2 × 8/5 = 27.36.
        let r = 27.36f64.sqrt();
        let band = p.gain_ci95.unwrap();
        assert_eq!(band[0], 0.0);
        assert!((band[1] - (0.4 + r)).abs() < 1e-9);
        let phase = p.phase_ci95_deg.unwrap();
        assert!((phase[1] - phase[0] - 360.0).abs() < 1e-9);
        let q = &frf.frequencies[1];
        assert_eq!(q.harmonics, vec![7]);
        assert!((q.re + 1.0).abs() < 1e-12 && (q.coherence - 1.0).abs() < 1e-12);
        assert!((q.f_hz - 0.35).abs() < 1e-12);
    }

    #[test]
    fn the_checks_refuse_or_give_their_figures_before_the_points_are_made() {
        // The recording worked by hand above.
        let n = WORKED_CYCLE;
        let mut recording = worked_recording();
        let valid = ValidRecording::new(recording.clone()).unwrap();
        let options = FrfOptions::default();
        let checked = frequency_response_checked(&valid, &options).unwrap();
        let checks = checked.figures();
        assert_eq!(checks.cycles.cycles_analysed, 1);
        assert_eq!(checks.cycles.cycle_samples, n);
        assert!((checks.fundamental_hz - 0.05).abs() < 1e-15);
        // Odd harmonics only: the even shares are rounding.
        assert!(checks.stimulus_even_harmonic_power_pct < 1e-20);
        assert!(checks.even_harmonic_power_pct < 1e-20);
        let cycles = checks.cycles.clone();
        let figures = CheckFigures {
            cycles: &cycles,
            ..checks
        };
        // The FRF made from them reports the same figures: what a stored
        // summary holds agrees with the FRF served later.
        let frf = checked.finish();
        assert_eq!(frf.check_figures(), figures);
        assert_eq!(frf.frequencies.len(), 2, "harmonics 5 and 7, up to 2.05 Hz");

        // A stimulus repeating every half cycle has its power on even
        // harmonics: refused by the first step, nothing to finish.
        let half: Vec<f64> = (0..2 * n)
            .map(|i| ((i % (n / 2)) as f64 / (n / 2) as f64 * 2.0 * PI).sin())
            .collect();
        recording.stimulus = Some(half.into());
        let valid = ValidRecording::new(recording).unwrap();
        let refused = frequency_response_checked(&valid, &options).err();
        assert!(
            matches!(refused, Some(SpectralError::NotOddHarmonic { .. })),
            "{refused:?}"
        );
    }

    #[test]
    fn periodic_and_remnant_power_and_cycle_average_as_worked_by_hand() {
        // Square-wave stimulus of 6 samples; three cycles, the first skipped.
        let stimulus: Vec<f64> = (0..18)
            .map(|i| if i % 6 < 3 { 1.0 } else { -1.0 })
            .collect();
        let mut response = vec![0.0; 6];
        response.extend([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        response.extend([3.0, 2.0, 1.0, 6.0, 5.0, 4.0]);
        let mut recording = Recording::new(6.0, stimulus, response);
        recording.cycle_samples = Some(6);
        let frf = frequency_response(&recording, &FrfOptions::default()).unwrap();
        // Average [2,2,2,5,5,5]: variance 1.5² = 2.25; deviations ±1 on 8 of
        // 12 samples: remnant 8/12.
        assert!((frf.periodic_power - 2.25).abs() < 1e-12);
        assert!((frf.remnant_power - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(frf.power_unit, "deg^2");
        let deg = PI / 180.0;
        // `detrend = mean` (the default) takes the mean 3.5 out; `none` keeps it.
        let want = [-1.5, -1.5, -1.5, 1.5, 1.5, 1.5];
        for (got, want) in frf.cycle_average.response_rad.iter().zip(want) {
            assert!((got - want * deg).abs() < 1e-15);
        }
        let none = FrfOptions {
            detrend: Detrend::None,
            ..FrfOptions::default()
        };
        let kept = frequency_response(&recording, &none).unwrap();
        for (got, want) in kept.cycle_average.response_rad.iter().zip(want) {
            assert!((got - (want + 3.5) * deg).abs() < 1e-15);
        }
        assert_eq!(kept.frequencies, frf.frequencies);
        assert!((frf.cycle_average.stimulus_rad[0] - deg).abs() < 1e-15);
        assert_eq!(frf.cycle_average.sample_rate_hz, 6.0);
    }

    #[test]
    fn f_quantile_matches_its_closed_form() {
        // F(2, d) has the closed-form quantile d/2 · ((1 − p)^(−2/d) − 1).
        let mut q = FQuantiles::default();
        for d in [2usize, 8, 18, 98] {
            let want = d as f64 / 2.0 * ((1.0 - CONFIDENCE).powf(-2.0 / d as f64) - 1.0);
            let got = q.get(d + 2).unwrap();
            assert!((got - want).abs() < 1e-8 * want, "d = {d}: {got} vs {want}");
        }
        assert_eq!(q.get(2), None);
    }

    #[test]
    fn phase_is_unwrapped_from_the_lowest_frequency() {
        let mut points: Vec<FrfPoint> = [170.0, -170.0, 150.0, -60.0]
            .iter()
            .map(|&phase_deg| FrfPoint {
                f_hz: 0.0,
                re: 0.0,
                im: 0.0,
                gain: 1.0,
                phase_deg,
                coherence: 1.0,
                gain_ci95: None,
                phase_ci95_deg: Some([phase_deg - 1.0, phase_deg + 1.0]),
                harmonics: vec![],
                stimulus_psd: 1.0,
                response_psd: 1.0,
            })
            .collect();
        unwrap_phase_deg(&mut points);
        let phases: Vec<f64> = points.iter().map(|p| p.phase_deg).collect();
        assert_eq!(phases, vec![170.0, 190.0, 150.0, 300.0]);
        assert_eq!(points[1].phase_ci95_deg, Some([189.0, 191.0]));
    }
}
