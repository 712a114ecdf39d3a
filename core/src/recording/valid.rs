//! A recording checked once: [`ValidRecording`] holds a [`Recording`] that
//! passed every check, with what the checks resolved (the analysed windows)
//! and the stimulus the analysis uses (the recorded one, or the ideal PRTS
//! generated once when only the sway was recorded). The spectral analysis
//! and the fit take it as it is, so that a shell holding one (the service's
//! cache, a batch) neither re-validates 10⁵ samples nor regenerates the PRTS
//! on each FRF or fit.
//!
//! The recording cannot be changed through it: what was checked is what is
//! analysed.

use super::{Cycles, Recording, RecordingError};
use std::borrow::Cow;
use std::sync::OnceLock;

/// A recording that passed [`Recording::cycles`], with its cycles and
/// stimulus resolved.
#[derive(Debug)]
pub struct ValidRecording {
    recording: Recording,
    cycles: Cycles,
    /// The ideal PRTS stimulus when the recording has none.
    generated_stimulus: Option<Vec<f64>>,
    /// Which harmonics of one cycle the recording's stimuli excite (for a
    /// PRTS from its ideal signal's spectrum), computed by the spectral
    /// analysis the first time it asks (`crate::spectral`), then kept: it
    /// depends on the designs and the sample rate only.
    pub(crate) excitation: OnceLock<Result<crate::spectral::Excitation, RecordingError>>,
}

impl ValidRecording {
    /// Checks `recording` ([`Recording::cycles`]) and resolves its stimulus.
    pub fn new(recording: Recording) -> Result<ValidRecording, RecordingError> {
        let cycles = recording.cycles()?;
        let generated_stimulus = match recording.stimulus_series()? {
            Cow::Borrowed(_) => None,
            Cow::Owned(series) => Some(series),
        };
        Ok(ValidRecording {
            recording,
            cycles,
            generated_stimulus,
            excitation: OnceLock::new(),
        })
    }

    pub fn recording(&self) -> &Recording {
        &self.recording
    }

    /// The analysed windows, as [`Recording::cycles`] resolved them.
    pub fn cycles(&self) -> &Cycles {
        &self.cycles
    }

    /// The stimulus series the analysis uses ([`Recording::stimulus_series`]).
    pub fn stimulus(&self) -> &[f64] {
        match (&self.recording.stimulus, &self.generated_stimulus) {
            (Some(recorded), _) => recorded,
            (None, Some(generated)) => generated,
            // `new` generates the stimulus whenever none was recorded.
            (None, None) => &[],
        }
    }

    /// The recording back, for a caller that changes it (and validates it
    /// again).
    pub fn into_recording(self) -> Recording {
        self.recording
    }

    /// Bytes held on the heap by the series (recorded, generated and the
    /// cycle lists), the part of the size that grows with the recording;
    /// what a cache bounded in bytes counts.
    pub fn heap_bytes(&self) -> usize {
        let f64s = self.recording.response.len()
            + self.recording.stimulus.as_ref().map_or(0, |s| s.len())
            + self
                .recording
                .stimulus_visual
                .as_ref()
                .map_or(0, |s| s.len())
            + self.generated_stimulus.as_ref().map_or(0, Vec::len);
        let indices = self.cycles.response_starts.len()
            + self.cycles.stimulus_starts.len()
            + self.recording.cycle_starts.as_ref().map_or(0, Vec::len);
        f64s * size_of::<f64>() + indices * size_of::<usize>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use prts::PrtsSpec;

    #[test]
    fn holds_the_checked_cycles_and_the_stimulus_it_analyses() {
        // 3 cycles of 6 samples and 2 more: the first cycle skipped.
        let mut recording = Recording::new(6.0, vec![1.0; 20], vec![0.5; 20]);
        recording.cycle_samples = Some(6);
        let valid = ValidRecording::new(recording.clone()).unwrap();
        assert_eq!(valid.cycles().response_starts, vec![6, 12]);
        assert_eq!(valid.cycles().ignored_trailing_samples, 2);
        assert_eq!(valid.stimulus(), &[1.0; 20][..]);
        assert_eq!(valid.heap_bytes(), 40 * 8 + 4 * 8);

        // Without a recorded stimulus: the ideal PRTS, one period of
        // prts-80 at 4 Hz (80 samples), repeated.
        let spec = PrtsSpec::preset("prts-80").unwrap();
        let mut sway_only = Recording::new(4.0, Vec::new(), vec![0.0; 160]);
        sway_only.stimulus = None;
        sway_only.prts = Some(spec.clone());
        sway_only.stimulus_amplitude_pp = Some(2.0);
        let valid = ValidRecording::new(sway_only).unwrap();
        let period = spec
            .signal(&prts::SignalOptions::new(4.0, 2.0, 1))
            .unwrap()
            .position;
        assert_eq!(valid.stimulus().len(), 160);
        assert_eq!(&valid.stimulus()[..80], &period[..]);
        assert_eq!(&valid.stimulus()[80..], &period[..]);

        // What fails the checks is refused with the same error.
        recording.cycle_samples = Some(3);
        recording.response[4] = f64::NAN;
        // (Compared as text: the error holds the NaN, which is not equal to itself.)
        assert_eq!(
            ValidRecording::new(recording.clone())
                .unwrap_err()
                .to_string(),
            recording.cycles().unwrap_err().to_string()
        );
    }
}
