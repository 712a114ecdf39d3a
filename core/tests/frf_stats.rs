//! The permutation test of two sets of FRFs ([`swayid_core::frf_stats`]) on
//! subjects simulated through the real pipeline: each subject's parameters
//! drawn from one population, the closed loop simulated with pink torque
//! and sensor noise (`app::simulation`, the simulator `swayid simulate`
//! runs), its FRF computed from the recording (`spectral::frequency_response`).
//! Under the null both sets come from the same population and the test must
//! reject at about α; with Wp shifted by 0.2 in one set it must detect the
//! shift. The default run does a few repetitions; the full study (1000
//! repetitions each, release build) is `#[ignore]`d and its results are in
//! docs/frf-statistics.md:
//!
//! `cargo test --release -p swayid-core --test tests frf_stats -- --ignored --nocapture`

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use swayid_core::anthropometrics::{BodySize, Subject};
use swayid_core::app::simulation::SimulationRequest;
use swayid_core::cancel::Cancel;
use swayid_core::frf_stats::{compare_frfs, BandTest, ComparisonOptions, FrfMember};
use swayid_core::spectral::{frequency_response, FrfOptions};

/// Subjects per set.
const SUBJECTS: usize = 10;

/// Relabellings per comparison: p to about ±0.007 at 0.05.
const PERMUTATIONS: usize = 1000;

const ALPHA: f64 = 0.05;

/// PRTS cycles per recording, the first skipped as the transient: the seed
/// paper's trials are six complete repetitions of the prts-80 (2 min).
/// (With 4 the power was 72.5 % over 80 repetitions, with 6 84 % over
/// 100: docs/frf-statistics.md.)
const CYCLES: usize = 6;

/// The population, mean and between-subject SD of each parameter drawn:
/// about Pasma et al. (2017)'s group values (Kp 944 N·m/rad, Kd
/// 314 N·m·s/rad, τD 0.097 s; τF 17.4 s and KF 0.0018 rad/(N·m) kept
/// fixed, as they are poorly identified), with Wp 0.6 so that 0.8 stays
/// within the usual range, and spreads of about 10 % (Wp ± 0.1, τD ± 10 ms).
const POPULATION: [(&str, f64, f64); 4] = [
    ("Wp", 0.6, 0.1),
    ("Kp", 944.0, 94.0),
    ("Kd", 314.0, 31.0),
    ("tau_d", 0.097, 0.01),
];

/// One simulated subject's FRF: parameters drawn from [`POPULATION`] (Wp
/// moved by `wp_shift`), prts-80 at 1° peak to peak, [`CYCLES`] at 100 Hz
/// (the first skipped), pink noise of 3 N·m on the torque and 0.03° on the
/// sensed angle (as docs/sem-calibration.md's study), every odd harmonic up
/// to 2.05 Hz (the fit band: 21 points).
fn subject_frf(rng: &mut ChaCha8Rng, wp_shift: f64, name: String, seed: u64) -> FrfMember {
    // A draw whose closed loop is unstable (or out of bounds) is drawn
    // again: such a subject would fall over, not stand in a study.
    loop {
        let mut request = SimulationRequest::new(Subject::Size(BodySize {
            mass_kg: 75.0,
            height_m: 1.8,
        }));
        request.cycles = CYCLES;
        request.sample_rate_hz = 100.0;
        request.noise_torque_rms_nm = 3.0;
        request.noise_sensor_rms = 0.03;
        request.seed = seed;
        for (id, mean, sd) in POPULATION {
            let value = Normal::new(mean, sd).unwrap().sample(rng);
            let shift = if id == "Wp" { wp_shift } else { 0.0 };
            request.parameters.insert(id.into(), value + shift);
        }
        let Ok(simulated) = request.run(&Cancel::never()) else {
            continue;
        };
        let options = FrfOptions {
            f_max_hz: Some(2.05),
            ..FrfOptions::default()
        };
        let frf = frequency_response(&simulated.recording, &options).unwrap();
        return FrfMember::from_frf(name, &frf);
    }
}

/// Repetition `rep`: two sets of [`SUBJECTS`], the second with Wp moved by
/// `wp_shift`; whether the band test rejects at [`ALPHA`]. Its subjects and
/// relabellings are seeded by `rep` (and the shift), so any repetition can
/// be rerun on its own.
fn rejects(rep: u64, wp_shift: f64) -> bool {
    band_test(rep, wp_shift).0.reject
}

/// The band test of repetition `rep` (see [`rejects`]), with the time the
/// comparison itself took (not the simulations).
fn band_test(rep: u64, wp_shift: f64) -> (BandTest, std::time::Duration) {
    let stream = if wp_shift == 0.0 { 0 } else { 1 };
    let mut rng = ChaCha8Rng::seed_from_u64(rep);
    rng.set_stream(stream);
    let mut set = |label: &str, shift: f64, first_seed: u64| -> Vec<FrfMember> {
        (0..SUBJECTS as u64)
            .map(|i| subject_frf(&mut rng, shift, format!("{label}{i}"), first_seed + i))
            .collect()
    };
    let base = (rep * 2 * SUBJECTS as u64 + 1) * 2 + stream;
    let a = set("a", 0.0, base);
    let b = set("b", wp_shift, base + SUBJECTS as u64);
    let options = ComparisonOptions {
        permutations: PERMUTATIONS,
        seed: rep,
        alpha: ALPHA,
    };
    let started = std::time::Instant::now();
    let comparison = compare_frfs(&a, &b, &options, &Cancel::never()).unwrap();
    let took = started.elapsed();
    // C(20, 10) = 184 756 splits: drawn, not enumerated.
    assert!(!comparison.exact);
    (comparison.band, took)
}

/// Rejections over repetitions `reps`.
fn rejections(reps: std::ops::Range<u64>, wp_shift: f64) -> usize {
    reps.filter(|&rep| rejects(rep, wp_shift)).count()
}

#[test]
fn a_few_repetitions_keep_the_size_and_find_the_shift() {
    // Four repetitions each (a debug build simulates 80 subjects in about
    // two minutes). Under the null the count of rejections is
    // Binomial(4, 0.05): P(≥ 2) = 0.014, so at most one; with the shift the
    // test must reject far more often than α: at least two of four, which a
    // test rejecting at 0.05 does with probability 0.014. (Whether the power
    // reaches 80 % is the full study's question, docs/frf-statistics.md.)
    let null = rejections(0..4, 0.0);
    assert!(null <= 1, "{null} of 4 null comparisons rejected");
    let power = rejections(0..4, 0.2);
    assert!(power >= 2, "{power} of 4 shifted comparisons rejected");
}

#[test]
#[ignore = "the full study: 2 × 1000 comparisons of 20 simulated subjects (release build, minutes)"]
fn size_and_power_over_1000_repetitions() {
    // SWAYID_FRF_STUDY_REPS runs fewer repetitions (a partial study; the
    // bounds below are for 1000).
    let reps: u64 = std::env::var("SWAYID_FRF_STUDY_REPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000);
    let started = std::time::Instant::now();
    let (null, null_comparing) = count_rejections(reps, 0.0);
    let (power, power_comparing) = count_rejections(reps, 0.2);
    let comparing = null_comparing + power_comparing;
    println!(
        "compare_frfs alone: {:.2} ms per comparison (10 + 10 FRFs, 21 frequencies, {PERMUTATIONS} relabellings)",
        comparing.as_secs_f64() * 1e3 / (2 * reps) as f64
    );
    let n = reps as f64;
    let se = |count: usize| {
        let p = count as f64 / n;
        (p * (1.0 - p) / n).sqrt()
    };
    for (i, what) in ["decision (Holm over both)", "omnibus alone", "level alone"]
        .iter()
        .enumerate()
    {
        println!(
            "{what}: null {}/{reps} rejected = {:.2} % ± {:.2} % (binomial SE); Wp + 0.2: {}/{reps} = {:.2} % ± {:.2} %",
            null[i],
            100.0 * null[i] as f64 / n,
            100.0 * se(null[i]),
            power[i],
            100.0 * power[i] as f64 / n,
            100.0 * se(power[i]),
        );
    }
    println!(
        "{SUBJECTS} subjects per set, {CYCLES} cycles, {PERMUTATIONS} relabellings, α = {ALPHA}, seeds 0..{reps}; {:.0} s",
        started.elapsed().as_secs_f64()
    );
    let (size, detected) = (null[0] as f64 / n, power[0] as f64 / n);
    // 5 ± 2.1 %: three binomial SEs of 1000 tests at α = 0.05 (of n tests:
    // 3·sqrt(0.05·0.95/n)).
    let bound = 3.0 * (ALPHA * (1.0 - ALPHA) / n).sqrt();
    assert!((size - ALPHA).abs() <= bound, "size {size}");
    assert!(detected >= 0.8, "power {detected}");
}

/// Rejections over repetitions 0..`reps` by the decision and by each band
/// statistic alone at α (reported, not the decision: the decision is Holm
/// over the two), with the time the comparisons took. Each repetition is
/// seeded by its index alone, so the repetitions are spread over the
/// machine's cores, in interleaved shares, without changing any count.
fn count_rejections(reps: u64, shift: f64) -> ([usize; 3], std::time::Duration) {
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get()) as u64;
    std::thread::scope(|scope| {
        let shares: Vec<_> = (0..workers)
            .map(|worker| {
                scope.spawn(move || {
                    let mut rejected = [0usize; 3];
                    let mut comparing = std::time::Duration::ZERO;
                    for rep in (worker..reps).step_by(workers as usize) {
                        let (band, took) = band_test(rep, shift);
                        comparing += took;
                        for (r, reject) in rejected.iter_mut().zip([
                            band.reject,
                            band.omnibus.p_value <= ALPHA,
                            band.level.p_value <= ALPHA,
                        ]) {
                            *r += usize::from(reject);
                        }
                    }
                    (rejected, comparing)
                })
            })
            .collect();
        shares.into_iter().fold(
            ([0usize; 3], std::time::Duration::ZERO),
            |(mut total, time), share| {
                let (rejected, comparing) = share.join().unwrap();
                total.iter_mut().zip(rejected).for_each(|(t, r)| *t += r);
                (total, time + comparing)
            },
        )
    })
}
