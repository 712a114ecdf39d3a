//! Real FFT plans, kept per transform length for every transform the science
//! core runs again and again (the per-cycle spectra, the VAF's periodic
//! response), so that each length is planned once per process.
//!
//! Planning a transform (its twiddle factors and algorithm choice) costs
//! about as much as running it. A fresh planner makes the same plan for the
//! same length, so a cached plan gives the same numbers to the bit. A lab or
//! a service sees few cycle lengths; the bounds ([`crate::memo`]: lengths and
//! bytes) keep one that sees many, or a very long one, from holding memory
//! without limit.

use crate::memo::Memo;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use std::sync::Arc;

/// Plans kept for this many lengths, per direction.
const CACHED_LENGTHS: usize = 8;

/// Bytes of plans kept at most, per direction: a length of about 4 M points
/// by [`plan_bytes`].
const CACHED_BYTES: usize = 64 << 20;

/// About the bytes a plan holds: 16 per point, the real transform's twiddle
/// factors and the inner complex transform's. An estimate: a length with a
/// large prime factor (Bluestein's algorithm) holds several times more.
fn plan_bytes(len: usize) -> usize {
    16 * len
}

static FORWARD: Memo<usize, dyn RealToComplex<f64>> =
    Memo::new(CACHED_LENGTHS, CACHED_BYTES, |plan| plan_bytes(plan.len()));
static INVERSE: Memo<usize, dyn ComplexToReal<f64>> =
    Memo::new(CACHED_LENGTHS, CACHED_BYTES, |plan| plan_bytes(plan.len()));

/// The real-to-complex plan of length `n`.
pub fn forward(n: usize) -> Arc<dyn RealToComplex<f64>> {
    FORWARD.get_infallible(&n, || RealFftPlanner::<f64>::new().plan_fft_forward(n))
}

/// The complex-to-real plan of length `n`.
pub fn inverse(n: usize) -> Arc<dyn ComplexToReal<f64>> {
    INVERSE.get_infallible(&n, || RealFftPlanner::<f64>::new().plan_fft_inverse(n))
}
