//! Deterministic starting points for the multi-start search: the Halton
//! low-discrepancy sequence (one prime base per dimension, radical inverse)
//! over the unit box of normalised parameters.
//!
//! Hand-written because it is a dozen lines; the first points of a Halton
//! sequence in high prime bases move in lock-step, so the sequence is entered
//! at index [`HALTON_SKIP`] (a common remedy; Kocis & Whiten 1997).

/// Index of the first Halton point used.
pub const HALTON_SKIP: u64 = 20;

/// The radical inverse of `index` in `base`: its base-`base` digits
/// mirrored about the radix point.
fn radical_inverse(mut index: u64, base: u64) -> f64 {
    let mut result = 0.0;
    let mut scale = 1.0 / base as f64;
    while index > 0 {
        result += (index % base) as f64 * scale;
        index /= base;
        scale /= base as f64;
    }
    result
}

fn first_primes(count: usize) -> Vec<u64> {
    let mut primes = Vec::with_capacity(count);
    let mut candidate = 2u64;
    while primes.len() < count {
        if primes.iter().all(|p| candidate % p != 0) {
            primes.push(candidate);
        }
        candidate += 1;
    }
    primes
}

/// The points of the `dimension`-dimensional Halton sequence in [0, 1)ᵈ,
/// one at a time: a fit takes as many as it runs starts, and nothing is
/// allocated for the ones it does not reach.
pub fn halton_points(dimension: usize) -> impl Iterator<Item = Vec<f64>> {
    let bases = first_primes(dimension);
    (0..).map(move |i| {
        bases
            .iter()
            .map(|&b| radical_inverse(HALTON_SKIP + i, b))
            .collect()
    })
}

/// The first `count` points of [`halton_points`], collected.
pub fn halton(dimension: usize, count: usize) -> Vec<Vec<f64>> {
    halton_points(dimension).take(count).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radical_inverse_by_hand() {
        // 6 = 110₂ → 0.011₂ = 0.375; 5 = 12₃ → 0.21₃ = 2/3 + 1/9.
        assert_eq!(radical_inverse(6, 2), 0.375);
        assert!((radical_inverse(5, 3) - (2.0 / 3.0 + 1.0 / 9.0)).abs() < 1e-15);
        assert_eq!(first_primes(8), vec![2, 3, 5, 7, 11, 13, 17, 19]);
        let points = halton(3, 4);
        assert_eq!(points[0][0], radical_inverse(20, 2));
        assert_eq!(points[3][2], radical_inverse(23, 5));
        assert_eq!(halton_points(3).nth(3), Some(points[3].clone()));
    }
}
