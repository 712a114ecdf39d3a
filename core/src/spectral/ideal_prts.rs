//! A PRTS's ideal period at a sample rate: its position signal at unit peak
//! to peak, and which harmonics of the period carry its power.
//!
//! Every recording of one PRTS design at one rate needs the same two: the
//! mask for the odd-harmonic check ([`super::excitation`]) and the signal
//! the cycle-averaged stimulus is compared with
//! ([`crate::quality`]'s stimulus check). Deriving them is a PRTS synthesis
//! and an FFT of one period, about as much work as a cycle's own spectra,
//! so they are kept per spec and rate ([`crate::memo`]).

use super::fft_plans;
use crate::memo::Memo;
use prts::{PrtsError, PrtsSpec, SignalOptions};
use std::sync::Arc;

/// One period of a PRTS's ideal signal and its excited harmonics.
#[derive(Debug, PartialEq)]
pub(crate) struct IdealPrts {
    /// The position signal of one period, 1 peak to peak (unitless: the
    /// checks that use it are scale-free).
    pub(crate) position: Vec<f64>,
    /// For harmonics k = 0 … N/2 of the N-sample period, whether the ideal
    /// signal has power there beyond rounding; shared, so that a recording
    /// keeps only this mask and not the whole period.
    pub(crate) excited: Arc<[bool]>,
}

/// Designs kept at most (a lab uses one or two PRTS at one or two rates).
const CACHED_DESIGNS: usize = 16;

/// Bytes kept at most: PRTS-242 at 1 kHz (60 500 samples) takes about
/// 0.5 MB, so this is 32 of them; a period longer than this is derived for
/// each use.
const CACHED_BYTES: usize = 16 << 20;

static IDEAL_PRTS: Memo<(PrtsSpec, u64), IdealPrts> =
    Memo::new(CACHED_DESIGNS, CACHED_BYTES, |ideal| {
        ideal.position.len() * size_of::<f64>() + ideal.excited.len()
    });

/// The ideal period of `spec` sampled at `sample_rate_hz`, when that period
/// is `n` samples long (the cycle of the recording at hand); `None` for
/// another length or a spec that makes no signal. The length is checked
/// before anything is derived.
pub(crate) fn ideal_prts(spec: &PrtsSpec, sample_rate_hz: f64, n: usize) -> Option<Arc<IdealPrts>> {
    if spec.cycle_samples(sample_rate_hz).ok()? != n {
        return None;
    }
    IDEAL_PRTS
        .get(&(spec.clone(), sample_rate_hz.to_bits()), || {
            let position = spec
                .signal(&SignalOptions::new(sample_rate_hz, 1.0, 1))?
                .position;
            let excited = excited_harmonics(&position);
            Ok::<_, PrtsError>(Arc::new(IdealPrts { position, excited }))
        })
        .ok()
        .filter(|ideal| ideal.position.len() == n)
}

/// For each harmonic of the period `position`, whether it has power there
/// beyond rounding (a share [`super::ROUNDING_POWER_FRACTION`] of the
/// strongest harmonic's).
fn excited_harmonics(position: &[f64]) -> Arc<[bool]> {
    let fft = fft_plans::forward(position.len());
    let mut input = position.to_vec();
    let mut spectrum = fft.make_output_vec();
    if fft.process(&mut input, &mut spectrum).is_err() {
        // Only a buffer of another length fails, and these are the plan's.
        return vec![true; spectrum.len()].into();
    }
    let power: Vec<f64> = spectrum.iter().map(|c| c.norm_sqr()).collect();
    let strongest = power.iter().skip(1).cloned().fold(0.0, f64::max);
    power
        .iter()
        .map(|&p| p > super::ROUNDING_POWER_FRACTION * strongest)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_prts_excites_its_odd_harmonics_and_no_even_one() {
        // Order 2 (8 states) held 1 s each at 4 Hz: a 32-sample period. A
        // PRTS's power lies on the odd harmonics only (paper 001, eq. 1),
        // and the hold of a state puts its spectral zeros on multiples of
        // 8, which are even: every odd harmonic up to N/2 = 16 carries power.
        let spec = PrtsSpec::new(2, 1.0);
        let ideal = ideal_prts(&spec, 4.0, 32).unwrap();
        assert_eq!(ideal.position.len(), 32);
        assert_eq!(ideal.excited.len(), 17);
        for k in 1..=16 {
            assert_eq!(ideal.excited[k], k % 2 == 1, "harmonic {k}");
        }
        // Another rate is another period, and a cycle of another length
        // has no ideal period of its own.
        assert_eq!(ideal_prts(&spec, 8.0, 64).unwrap().position.len(), 64);
        assert!(ideal_prts(&spec, 4.0, 31).is_none());
    }
}
