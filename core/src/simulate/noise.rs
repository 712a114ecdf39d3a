//! Pink (1/f) noise for the simulator's torque and sensor noise sources:
//! white Gaussian samples from a seeded ChaCha8 generator (one stream per
//! noise source), shaped in the frequency domain by 1/sqrt(f) (a 1/f power
//! spectrum) with the DC bin removed, then scaled to unit RMS over the whole
//! series.

use num_complex::Complex64;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use realfft::RealFftPlanner;

/// `len` samples of unit-RMS pink (1/f) noise from stream `stream` of `seed`.
pub fn pink_noise(len: usize, seed: u64, stream: u64) -> Vec<f64> {
    if len < 2 {
        return vec![0.0; len];
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    let mut white: Vec<f64> = (0..len).map(|_| StandardNormal.sample(&mut rng)).collect();
    let mut planner = RealFftPlanner::<f64>::new();
    let forward = planner.plan_fft_forward(len);
    let inverse = planner.plan_fft_inverse(len);
    let mut spectrum = forward.make_output_vec();
    // Lengths match the plan, so the transforms cannot fail.
    let _ = forward.process(&mut white, &mut spectrum);
    let last = spectrum.len() - 1;
    for (k, x) in spectrum.iter_mut().enumerate() {
        *x = if k == 0 {
            Complex64::new(0.0, 0.0)
        } else {
            *x / (k as f64).sqrt()
        };
        if k == last && len % 2 == 0 {
            x.im = 0.0;
        }
    }
    let mut pink = inverse.make_output_vec();
    let _ = inverse.process(&mut spectrum, &mut pink);
    let rms = (pink.iter().map(|v| v * v).sum::<f64>() / len as f64).sqrt();
    if rms > 0.0 {
        for v in &mut pink {
            *v /= rms;
        }
    }
    pink
}
