//! Each analysed cycle's own cross and auto spectra on the harmonics an FRF
//! uses, kept so that the FRF of any multiset of those cycles (a bootstrap
//! resample) is one re-sum, with no FFT: eq. 1's spectra are means over
//! cycles of per-cycle products conj(X)·Y, |X|², |Y|² (module docs of
//! [`crate::spectral`]), so a resample's spectra are the same sums taken over
//! the cycles drawn, and its FRF points come from the one [`point`] rule.

use super::{analysed_response, for_each_window_dft, point, unwrap_phase_deg};
use super::{FQuantiles, Frf, FrfPoint, Spectra};
use crate::recording::Recording;
use num_complex::Complex64;

/// One cycle's |X|², |Y|² and conj(X)·Y at one harmonic (raw DFT products,
/// before the density scaling).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Products {
    xx: f64,
    yy: f64,
    xy: Complex64,
}

/// The per-cycle spectra of the cycles an [`Frf`] analysed, on the harmonics
/// of its points.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleSpectra {
    sample_rate_hz: f64,
    cycle_samples: usize,
    /// The harmonics of each FRF point, as the FRF grouped them.
    points: Vec<Vec<usize>>,
    /// The harmonics used by any point, ascending.
    harmonics: Vec<usize>,
    /// Per analysed cycle (in the FRF's order), the products at each of
    /// `harmonics`.
    cycles: Vec<Vec<Products>>,
}

impl CycleSpectra {
    /// The spectra of each cycle `frf` analysed of `recording`, whose
    /// stimulus series (recorded, or the ideal PRTS) is `stimulus`. The
    /// response is prepared as the FRF prepared it ([`Frf::detrend`], the
    /// slope of `detrend = linear` estimated once over the whole recording,
    /// radians over a torque), so that resampling every cycle once gives the
    /// FRF's own points.
    pub fn of_frf(recording: &Recording, stimulus: &[f64], frf: &Frf) -> CycleSpectra {
        let points: Vec<Vec<usize>> = frf
            .frequencies
            .iter()
            .map(|p| p.harmonics.clone())
            .collect();
        let mut harmonics: Vec<usize> = points.iter().flatten().copied().collect();
        harmonics.sort_unstable();
        harmonics.dedup();
        let (response, _) = analysed_response(recording, &frf.cycles, frf.detrend);
        let mut cycles = Vec::with_capacity(frf.cycles.cycles_analysed);
        for_each_window_dft(stimulus, &response, &frf.cycles, None, |x, y| {
            cycles.push(
                harmonics
                    .iter()
                    .map(|&k| Products {
                        xx: x[k].norm_sqr(),
                        yy: y[k].norm_sqr(),
                        xy: x[k].conj() * y[k],
                    })
                    .collect(),
            );
        });
        CycleSpectra {
            sample_rate_hz: frf.sample_rate_hz,
            cycle_samples: frf.cycle_samples,
            points,
            harmonics,
            cycles,
        }
    }

    /// Number of analysed cycles (what a resample draws from).
    pub fn cycles(&self) -> usize {
        self.cycles.len()
    }

    /// The FRF points (eqs. 1–2, Peterka's bands with ν from the number of
    /// cycles drawn) of the cycles `picks` (indices into the analysed cycles,
    /// repeats allowed), summed in the order given: what the FRF of a
    /// recording made of those cycles, one after another, gives. Phases are
    /// unwrapped as the FRF's are. Indices past the last cycle are skipped.
    pub fn frf_points(&self, picks: &[usize]) -> Vec<FrfPoint> {
        let bins = self.cycle_samples / 2 + 1;
        let mut sxx = vec![0.0; bins];
        let mut syy = vec![0.0; bins];
        let mut sxy = vec![Complex64::new(0.0, 0.0); bins];
        let mut drawn = 0;
        for cycle in picks.iter().filter_map(|&i| self.cycles.get(i)) {
            drawn += 1;
            for (&k, products) in self.harmonics.iter().zip(cycle) {
                sxx[k] += products.xx;
                syy[k] += products.yy;
                sxy[k] += products.xy;
            }
        }
        let spectra = Spectra::scaled(
            sxx,
            syy,
            sxy,
            self.sample_rate_hz,
            self.cycle_samples,
            drawn,
        );
        let mut quantiles = FQuantiles::default();
        let mut points: Vec<FrfPoint> = self
            .points
            .iter()
            .map(|members| point(&spectra, members.clone(), &mut quantiles))
            .collect();
        unwrap_phase_deg(&mut points);
        points
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::{frequency_response, Binning, Detrend, FrfOptions};

    /// A recording of 5 cycles of 64 samples, the first skipped: stimulus
    /// on harmonics 1, 3, 5, 7, a response with a different noise in every
    /// cycle, and a one-sample lag between the two.
    fn noisy_recording() -> Recording {
        let n = 64;
        let cycles = 5;
        let two_pi = 2.0 * std::f64::consts::PI;
        let stimulus: Vec<f64> = (0..n * cycles + 1)
            .map(|i| {
                [1usize, 3, 5, 7]
                    .iter()
                    .map(|&k| (two_pi * (k * i) as f64 / n as f64 + k as f64).cos())
                    .sum()
            })
            .collect();
        // A fixed pseudo-random sequence (no generator: the test needs only
        // windows that differ).
        let response: Vec<f64> = (0..n * cycles + 1)
            .map(|i| {
                let x = i as f64;
                0.5 * stimulus[i.saturating_sub(1)] + 0.3 * (x * 1.7).sin() * (x * 0.31).cos()
            })
            .collect();
        let mut recording = Recording::new(16.0, stimulus, response);
        recording.cycle_samples = Some(n);
        recording.stimulus_lag_samples = 1;
        recording
    }

    /// The recording made of the cycles `picks` of `recording`, one after
    /// another, each pair of windows as the FRF cut it, and none skipped.
    fn recording_of(recording: &Recording, frf: &Frf, picks: &[usize]) -> Recording {
        let n = frf.cycle_samples;
        let stimulus = recording.stimulus_series().unwrap();
        let mut s = Vec::new();
        let mut r = Vec::new();
        for &i in picks {
            let start = frf.cycles.stimulus_starts[i];
            s.extend_from_slice(&stimulus[start..start + n]);
            let start = frf.cycles.response_starts[i];
            r.extend_from_slice(&recording.response[start..start + n]);
        }
        let mut made = Recording::new(recording.sample_rate_hz, s, r);
        made.cycle_samples = Some(n);
        made.skip_cycles = 0;
        made
    }

    #[test]
    fn a_resample_gives_the_frf_of_a_recording_made_of_its_cycles() {
        let recording = noisy_recording();
        for binning in [Binning::None, Binning::Peterka] {
            let options = FrfOptions {
                binning,
                detrend: Detrend::Mean,
                ..FrfOptions::default()
            };
            let frf = frequency_response(&recording, &options).unwrap();
            assert_eq!(frf.cycles_analysed, 4);
            let stimulus = recording.stimulus_series().unwrap();
            let spectra = CycleSpectra::of_frf(&recording, &stimulus, &frf);
            assert_eq!(spectra.cycles(), 4);
            for picks in [vec![0, 1, 2, 3], vec![3, 1, 1, 0], vec![2, 2, 2, 2]] {
                let want = frequency_response(&recording_of(&recording, &frf, &picks), &options)
                    .unwrap()
                    .frequencies;
                let got = spectra.frf_points(&picks);
                assert_eq!(got.len(), want.len(), "{picks:?}");
                for (g, w) in got.iter().zip(&want) {
                    assert_eq!(g.harmonics, w.harmonics);
                    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
                    assert!(
                        close(g.re, w.re) && close(g.im, w.im) && close(g.coherence, w.coherence),
                        "{picks:?}: {g:?} vs {w:?}"
                    );
                    assert!(close(g.stimulus_psd, w.stimulus_psd));
                    assert!(close(g.response_psd, w.response_psd));
                    assert_eq!(g.gain_ci95.is_some(), w.gain_ci95.is_some());
                }
            }
            // Drawing every cycle once, in order, is the FRF itself.
            let all = spectra.frf_points(&[0, 1, 2, 3]);
            assert_eq!(all, frf.frequencies);
        }
    }

    #[test]
    fn one_cycle_drawn_four_times_has_that_cycles_ratio_and_full_coherence() {
        let recording = noisy_recording();
        let frf = frequency_response(&recording, &FrfOptions::default()).unwrap();
        let stimulus = recording.stimulus_series().unwrap();
        let spectra = CycleSpectra::of_frf(&recording, &stimulus, &frf);
        // By hand: one window's H = Y/X at each harmonic, γ² = 1.
        let n = frf.cycle_samples;
        let fft = crate::spectral::fft_plans::forward(n);
        let dft = |start: usize, series: &[f64]| {
            let mut input = series[start..start + n].to_vec();
            let mut out = fft.make_output_vec();
            fft.process(&mut input, &mut out).unwrap();
            out
        };
        let x = dft(frf.cycles.stimulus_starts[2], &stimulus);
        let y = dft(frf.cycles.response_starts[2], &recording.response);
        for p in spectra.frf_points(&[2, 2, 2, 2]) {
            let k = p.harmonics[0];
            let h = y[k] / x[k];
            assert!((p.h() - h).norm() < 1e-12 * h.norm(), "{k}");
            assert!((p.coherence - 1.0).abs() < 1e-12);
        }
    }
}
