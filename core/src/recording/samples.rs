//! The sample series of a recording ([`Samples`]): either owned (a
//! `Vec<f64>`, what every parser produces) or shared with a buffer someone
//! else owns (a caller's array, kept alive by an `Arc` for as long as the
//! recording lives), so that a shell handing the core a large array it
//! already holds (the Python bindings' NumPy arrays) need not copy it.
//!
//! Both read as `&[f64]` through `Deref`, so the analysis has one code path
//! for both. Writing (`DerefMut`, [`Samples::to_mut`]) copies a shared
//! buffer first, as `Cow` does: a recording never changes a buffer it does
//! not own. Serialised as a plain array of numbers, like the `Vec<f64>` it
//! replaces, so the JSON contract is unchanged.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::ops::{Deref, DerefMut};
use std::sync::Arc;

/// A buffer of samples owned outside the recording.
pub type SharedSamples = Arc<dyn AsRef<[f64]> + Send + Sync>;

/// One sample series (see the module documentation).
#[derive(Clone)]
pub struct Samples(Repr);

#[derive(Clone)]
enum Repr {
    Owned(Vec<f64>),
    Shared(SharedSamples),
}

impl Samples {
    /// Samples read from `buffer` where it is, without copying them.
    pub fn shared(buffer: SharedSamples) -> Self {
        Samples(Repr::Shared(buffer))
    }

    /// The same samples made shareable: an owned vector is moved (not
    /// copied) behind an `Arc`, so that clones of the series (the service
    /// hands its store the series its cache keeps) share one buffer
    /// instead of copying 8 bytes per sample each.
    pub fn into_shared(self) -> Self {
        match self.0 {
            Repr::Owned(values) => Samples(Repr::Shared(Arc::new(values))),
            shared @ Repr::Shared(_) => Samples(shared),
        }
    }

    /// The samples as an owned vector, copying a shared buffer first.
    pub fn to_mut(&mut self) -> &mut Vec<f64> {
        if let Repr::Shared(buffer) = &self.0 {
            self.0 = Repr::Owned(buffer.as_ref().as_ref().to_vec());
        }
        match &mut self.0 {
            Repr::Owned(values) => values,
            // Made owned just above.
            Repr::Shared(_) => unreachable!("shared samples were copied"),
        }
    }

    /// The samples as a vector (a copy only when they are shared).
    pub fn into_vec(self) -> Vec<f64> {
        match self.0 {
            Repr::Owned(values) => values,
            Repr::Shared(buffer) => buffer.as_ref().as_ref().to_vec(),
        }
    }

    /// Whether the samples live in a buffer the recording does not own
    /// (and so add nothing to its own heap size).
    pub fn is_shared(&self) -> bool {
        matches!(self.0, Repr::Shared(_))
    }
}

impl Default for Samples {
    fn default() -> Self {
        Samples(Repr::Owned(Vec::new()))
    }
}

impl Deref for Samples {
    type Target = [f64];

    fn deref(&self) -> &[f64] {
        match &self.0 {
            Repr::Owned(values) => values,
            Repr::Shared(buffer) => buffer.as_ref().as_ref(),
        }
    }
}

impl DerefMut for Samples {
    /// Copies a shared buffer first ([`Samples::to_mut`]).
    fn deref_mut(&mut self) -> &mut [f64] {
        self.to_mut()
    }
}

impl From<Vec<f64>> for Samples {
    fn from(values: Vec<f64>) -> Self {
        Samples(Repr::Owned(values))
    }
}

impl FromIterator<f64> for Samples {
    fn from_iter<I: IntoIterator<Item = f64>>(values: I) -> Self {
        Samples(Repr::Owned(values.into_iter().collect()))
    }
}

impl<'a> IntoIterator for &'a Samples {
    type Item = &'a f64;
    type IntoIter = std::slice::Iter<'a, f64>;

    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

impl From<Samples> for Vec<f64> {
    fn from(samples: Samples) -> Self {
        samples.into_vec()
    }
}

impl PartialEq for Samples {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl PartialEq<Vec<f64>> for Samples {
    fn eq(&self, other: &Vec<f64>) -> bool {
        **self == other[..]
    }
}

impl fmt::Debug for Samples {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(&**self, f)
    }
}

impl Serialize for Samples {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        (**self).serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Samples {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        Vec::<f64>::deserialize(deserializer).map(Samples::from)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shared_samples_read_in_place_and_are_copied_before_a_write() {
        let buffer: Arc<Vec<f64>> = Arc::new(vec![1.0, 2.5, -3.0]);
        let mut samples = Samples::shared(buffer.clone());
        assert!(samples.is_shared());
        // Read where they are: the same memory, not a copy.
        assert_eq!(samples.as_ptr(), buffer.as_ptr());
        assert_eq!(&samples[..], &[1.0, 2.5, -3.0]);
        assert_eq!(samples, Samples::from(vec![1.0, 2.5, -3.0]));
        assert_eq!(serde_json::to_string(&samples).unwrap(), "[1.0,2.5,-3.0]");

        // A write goes to a copy; the caller's buffer is untouched.
        samples[0] = 7.0;
        assert!(!samples.is_shared());
        assert_eq!(&samples[..], &[7.0, 2.5, -3.0]);
        assert_eq!(&buffer[..], &[1.0, 2.5, -3.0]);

        // Made shareable in place: the same memory, and clones share it.
        let owned = Samples::from(vec![0.25, -1.0]);
        let at = owned.as_ptr();
        let shared = owned.into_shared();
        assert!(shared.is_shared());
        assert_eq!(shared.as_ptr(), at);
        assert_eq!(shared.clone().as_ptr(), at);
        assert_eq!(&shared[..], &[0.25, -1.0]);

        let parsed: Samples = serde_json::from_str("[0.5, 4]").unwrap();
        assert_eq!(parsed.into_vec(), vec![0.5, 4.0]);
    }
}
