//! The statistics against values worked out by hand: every relabelling of
//! 2 + 2 subjects enumerated, a 2 × 2 covariance inverted on paper, Holm
//! and Benjamini–Hochberg adjustments by their definitions.

use super::*;
use crate::fit::FrfSample;

/// A member whose ln H at each frequency is `logs[k]` = (log gain, phase rad).
fn member(name: &str, f_hz: &[f64], logs: &[(f64, f64)]) -> FrfMember {
    FrfMember {
        name: name.into(),
        data: FrfData {
            points: f_hz
                .iter()
                .zip(logs)
                .map(|(&f_hz, &(x, phi))| FrfSample {
                    f_hz,
                    h: Complex64::new(x, phi).exp(),
                    coherence: 1.0,
                })
                .collect(),
        },
    }
}

const F: [f64; 2] = [0.1, 0.2];

/// Four subjects, (log gain, phase) at 0.1 Hz with phase 0 and at 0.2 Hz
/// with gain 1: P (0, 0), Q (0.2, 0.1), R (1, 0.3), S (1.2, 0.2).
fn subjects() -> [FrfMember; 4] {
    [
        member("P", &F, &[(0.0, 0.0), (0.0, 0.0)]),
        member("Q", &F, &[(0.2, 0.0), (0.0, 0.1)]),
        member("R", &F, &[(1.0, 0.0), (0.0, 0.3)]),
        member("S", &F, &[(1.2, 0.0), (0.0, 0.2)]),
    ]
}

fn exact_options() -> ComparisonOptions {
    // C(4, 2) = 6 splits ≤ 100: enumerated.
    ComparisonOptions {
        permutations: 100,
        ..ComparisonOptions::default()
    }
}

#[test]
fn two_plus_two_enumerated_by_hand() {
    // The six splits of {P, Q, R, S} into two pairs, three distinct up to
    // swapping the sets. With n_A = n_B = 2, 1/n_A + 1/n_B = 1 and the pooled
    // variance is SS_within/2, so T_k = d²/(SS_within/2):
    // at 0.1 Hz (log gains 0, 0.2, 1, 1.2)
    //   {P,Q}|{R,S}: d = 0.1 − 1.1 = −1,  SS = 4·0.01 = 0.04  → T₁ = 1/0.02 = 50
    //   {P,R}|{Q,S}: d = 0.5 − 0.7 = −0.2, SS = 4·0.25 = 1    → T₁ = 0.04/0.5 = 0.08
    //   {P,S}|{Q,R}: d = 0.6 − 0.6 = 0                        → T₁ = 0
    // at 0.2 Hz (phases 0, 0.1, 0.3, 0.2 rad)
    //   {P,Q}|{R,S}: d = 0.05 − 0.25 = −0.2, SS = 4·0.0025 = 0.01 → T₂ = 0.04/0.005 = 8
    //   {P,R}|{Q,S}: d = 0.15 − 0.15 = 0                           → T₂ = 0
    //   {P,S}|{Q,R}: d = 0.1 − 0.2 = −0.1, SS = 4·0.01 = 0.04      → T₂ = 0.01/0.02 = 0.5
    // and T = T₁ + T₂ = 58, 0.08, 0.5.
    // The level statistic is T_k's formula on each member's band mean
    // w = (z₁ + z₂)/2: P (0, 0), Q (0.1, 0.05), R (0.5, 0.15), S (0.6, 0.1):
    //   {P,Q}|{R,S}: d = (0.05, 0.025) − (0.55, 0.125) = (−0.5, −0.1), |d|² = 0.26,
    //     SS = 2·(0.05² + 0.025²)·2 = 0.0125 → T_level = 0.26/0.00625 = 41.6
    //   {P,R}|{Q,S}: d = (−0.1, 0), |d|² = 0.01,
    //     SS = 2·(0.25² + 0.075²) + 2·(0.25² + 0.025²) = 0.2625 → 0.01/0.13125 = 8/105
    //   {P,S}|{Q,R}: d = (0, −0.05), |d|² = 0.0025,
    //     SS = 2·(0.3² + 0.05²) + 2·(0.2² + 0.05²) = 0.27 → 0.0025/0.135 = 1/54
    let [p, q, r, s] = subjects();
    let c = compare_frfs(
        &[p.clone(), q.clone()],
        &[r.clone(), s.clone()],
        &exact_options(),
        &Cancel::never(),
    )
    .unwrap();
    assert!(c.exact);
    assert_eq!(c.permutations, 6);
    let (omnibus, level) = (&c.band.omnibus, &c.band.level);
    assert!((omnibus.statistic - 58.0).abs() < 1e-9, "{omnibus:?}");
    assert!((level.statistic - 41.6).abs() < 1e-9, "{level:?}");
    // T* ≥ 58 (and T*_level ≥ 41.6) for the split and its mirror: 2/6 each;
    // Holm over the two: 2 · 1/3 = 2/3 each, so no rejection.
    assert!((omnibus.p_value - 2.0 / 6.0).abs() < 1e-15);
    assert!((level.p_value - 2.0 / 6.0).abs() < 1e-15);
    assert!((omnibus.p_holm - 2.0 / 3.0).abs() < 1e-15);
    assert!((level.p_holm - 2.0 / 3.0).abs() < 1e-15);
    assert!(!c.band.reject);
    let (f1, f2) = (&c.frequencies[0], &c.frequencies[1]);
    assert!((f1.statistic - 50.0).abs() < 1e-9 && (f2.statistic - 8.0).abs() < 1e-9);
    assert!((f1.p_value - 2.0 / 6.0).abs() < 1e-15);
    assert!((f2.p_value - 2.0 / 6.0).abs() < 1e-15);
    // Gain ratio e^{−1}, phase −0.2 rad = −11.459°.
    assert!((f1.gain_ratio - (-1.0f64).exp()).abs() < 1e-12);
    assert!((f2.phase_difference_deg - (-0.2f64).to_degrees()).abs() < 1e-9);
    // Holm over two p of 1/3: 2 · 1/3 = 2/3 each.
    assert!((f1.p_holm - 2.0 / 3.0).abs() < 1e-15);

    // {P,R} against {Q,S}: T = 0.08, reached by all six (58, 58, 0.5, 0.5,
    // 0.08, 0.08): p = 1; at 0.1 Hz T₁ = 0.08 by 50, 50, 0.08, 0.08: 4/6; at
    // 0.2 Hz T₂ = 0 by all six: 1. T_level = 8/105 by 41.6, 41.6, 8/105,
    // 8/105 (not 1/54): 4/6; Holm over (1, 4/6): min(1, 2·4/6) = 1, then 1.
    let c = compare_frfs(&[p, r], &[q, s], &exact_options(), &Cancel::never()).unwrap();
    assert!((c.band.omnibus.statistic - 0.08).abs() < 1e-9);
    assert!((c.band.omnibus.p_value - 1.0).abs() < 1e-15);
    assert!((c.band.level.statistic - 8.0 / 105.0).abs() < 1e-9);
    assert!((c.band.level.p_value - 4.0 / 6.0).abs() < 1e-15);
    assert!((c.band.level.p_holm - 1.0).abs() < 1e-15);
    assert!((c.frequencies[0].p_value - 4.0 / 6.0).abs() < 1e-15);
    assert!((c.frequencies[1].p_value - 1.0).abs() < 1e-15);
}

#[test]
fn random_relabellings_approach_the_exact_p() {
    // Eight against eight on one frequency: C(16, 8) = 12 870 splits. The
    // exact p is k/12 870; 12 000 random relabellings (fewer, so drawn)
    // estimate it within 3·sqrt(p(1 − p)/B) ≤ 0.0137.
    let set = |shift: f64, names: &str| -> Vec<FrfMember> {
        names
            .chars()
            .enumerate()
            .map(|(i, n)| {
                let i = i as f64;
                member(
                    &n.to_string(),
                    &F[..1],
                    &[(shift + 0.1 * i, 0.05 * (i % 3.0))],
                )
            })
            .collect()
    };
    let (a, b) = (set(0.0, "abcdefgh"), set(0.15, "ijklmnop"));
    let exact = compare_frfs(
        &a,
        &b,
        &ComparisonOptions {
            permutations: 12_870,
            ..ComparisonOptions::default()
        },
        &Cancel::never(),
    )
    .unwrap();
    assert!(exact.exact && exact.permutations == 12_870);
    // An exact p is a multiple of 1/12 870, here a moderate one.
    let k = exact.band.omnibus.p_value * 12_870.0;
    assert!((k - k.round()).abs() < 1e-6, "{k}");
    assert!(
        exact.band.omnibus.p_value > 0.05 && exact.band.omnibus.p_value < 0.5,
        "{}",
        exact.band.omnibus.p_value
    );
    let options = ComparisonOptions {
        permutations: 12_000,
        seed: 7,
        alpha: 0.05,
    };
    let random = compare_frfs(&a, &b, &options, &Cancel::never()).unwrap();
    assert!(!random.exact);
    assert!(
        (random.band.omnibus.p_value - exact.band.omnibus.p_value).abs() < 0.0137,
        "{} vs {}",
        random.band.omnibus.p_value,
        exact.band.omnibus.p_value
    );
    // The same seed gives the same p bit for bit; another seed another one.
    assert_eq!(
        compare_frfs(&a, &b, &options, &Cancel::never()).unwrap(),
        random
    );
    let other = ComparisonOptions { seed: 8, ..options };
    assert_ne!(
        compare_frfs(&a, &b, &other, &Cancel::never())
            .unwrap()
            .band
            .omnibus
            .p_value,
        random.band.omnibus.p_value
    );
}

#[test]
fn a_clear_difference_is_rejected() {
    // Six against six, B's gain 1.5 times A's (0.405 nepers) with a spread
    // of 0.05 within each set: of the C(12, 6) = 924 splits only the
    // observed one and its mirror (A and B swapped, the same T) reach T:
    // p = 2/924 when enumerated. The same holds for the band means (gain
    // shift + 0.005·i, phase 0.005·i: the same separation), so Holm over
    // the two gives 2 · 2/924 each, below 0.05.
    let set = |shift: f64| -> Vec<FrfMember> {
        (0..6)
            .map(|i| {
                member(
                    &format!("{shift}-{i}"),
                    &F,
                    &[(shift + 0.01 * i as f64, 0.0), (shift, 0.01 * i as f64)],
                )
            })
            .collect()
    };
    let c = compare_frfs(
        &set(0.0),
        &set(1.5f64.ln()),
        &ComparisonOptions {
            permutations: 1000,
            ..ComparisonOptions::default()
        },
        &Cancel::never(),
    )
    .unwrap();
    assert!(c.exact);
    assert!((c.band.omnibus.p_value - 2.0 / 924.0).abs() < 1e-15);
    assert!((c.band.level.p_value - 2.0 / 924.0).abs() < 1e-15);
    assert!((c.band.level.p_holm - 4.0 / 924.0).abs() < 1e-15);
    assert!(c.band.reject && c.frequencies.iter().all(|f| f.reject));
    assert!((c.frequencies[0].gain_ratio - 1.0 / 1.5).abs() < 1e-12);
}

#[test]
fn holm_and_benjamini_hochberg_by_hand() {
    // Ascending: 0.005, 0.01, 0.03, 0.04 (m = 4).
    // Holm: 4·0.005 = 0.02, 3·0.01 = 0.03, 2·0.03 = 0.06, max(1·0.04, 0.06) = 0.06.
    // BH: 4·0.005/1 = 0.02, 4·0.01/2 = 0.02, 4·0.03/3 = 0.04, 4·0.04/4 = 0.04,
    // then the running minimum from the top changes nothing.
    let p = [0.01, 0.04, 0.03, 0.005];
    let close = |got: Vec<f64>, want: [f64; 4]| {
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-15, "{got:?} vs {want:?}");
        }
    };
    close(holm(&p), [0.03, 0.06, 0.06, 0.02]);
    close(benjamini_hochberg(&p), [0.02, 0.04, 0.04, 0.02]);
    // Capped at 1, and BH's running minimum: 0.5·2/1 = 1 → min(1, 0.6) = 0.6.
    close2(holm(&[0.6, 0.5]), [1.0, 1.0]);
    close2(benjamini_hochberg(&[0.6, 0.5]), [0.6, 0.6]);
}

fn close2(got: Vec<f64>, want: [f64; 2]) {
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() < 1e-15, "{got:?} vs {want:?}");
    }
}

#[test]
fn mahalanobis_against_a_hand_inverse() {
    // Reference (log gain, phase) at 0.1 Hz: (0, 0), (1, 0), (0, 1).
    // μ = (1/3, 1/3); deviations (−1/3, −1/3), (2/3, −1/3), (−1/3, 2/3);
    // S = Σddᵀ/2 = [[1/3, −1/6], [−1/6, 1/3]], det = 1/12,
    // S⁻¹ = [[4, 2], [2, 4]]. The FRF (1, 1): d = (2/3, 2/3),
    // D² = (4 + 2 + 2 + 4)·4/9 = 16/3, D = 4/√3.
    // At 0.2 Hz the same group and the FRF at the mean: D = 0.
    // Over the band √((16/3 + 0)/2) = √(8/3).
    let logs = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)];
    let reference: Vec<FrfMember> = logs
        .iter()
        .enumerate()
        .map(|(i, &l)| member(&format!("h{i}"), &F, &[l, l]))
        .collect();
    let frf = member("robot", &F, &[(1.0, 1.0), (1.0 / 3.0, 1.0 / 3.0)]);
    let d = frf_distance(&frf, &reference).unwrap();
    assert!((d.frequencies[0].distance - 4.0 / 3f64.sqrt()).abs() < 1e-12);
    assert!(d.frequencies[1].distance < 1e-7);
    assert!((d.distance - (8.0f64 / 3.0).sqrt()).abs() < 1e-12);
    // Gain over the geometric mean gain: e^{2/3}; phase 2/3 rad.
    assert!((d.frequencies[0].gain_ratio - (2.0f64 / 3.0).exp()).abs() < 1e-12);
    assert!((d.frequencies[0].phase_difference_deg - (2.0f64 / 3.0).to_degrees()).abs() < 1e-9);
    assert_eq!(d.reference, vec!["h0", "h1", "h2"]);
}

#[test]
fn phases_either_side_of_180_degrees_are_one_branch() {
    // Phases 179° and −179° are 2° apart, not 358°: the mean difference of
    // {179°, 179°} against {−179°, −179°} is −2°.
    let deg = |d: f64| d.to_radians();
    let a = [
        member("a1", &F[..1], &[(0.0, deg(179.0))]),
        member("a2", &F[..1], &[(0.0, deg(179.0))]),
    ];
    let b = [
        member("b1", &F[..1], &[(0.0, deg(-179.0))]),
        member("b2", &F[..1], &[(0.0, deg(-179.0))]),
    ];
    let c = compare_frfs(&a, &b, &exact_options(), &Cancel::never()).unwrap();
    assert!((c.frequencies[0].phase_difference_deg + 2.0).abs() < 1e-9);
}

#[test]
fn errors_name_the_field() {
    let [p, q, r, s] = subjects();
    let never = Cancel::never();
    let options = exact_options();
    let e = compare_frfs(
        &[p.clone(), q.clone()],
        std::slice::from_ref(&r),
        &options,
        &never,
    )
    .unwrap_err();
    assert_eq!(e.field(), "b");
    assert_eq!(e.to_string(), "b: 1 FRFs is too few; allowed: at least 2");

    let mut other = s.clone();
    other.data.points[1].f_hz = 0.25;
    let e = compare_frfs(
        &[p.clone(), q.clone()],
        &[r.clone(), other],
        &options,
        &never,
    )
    .unwrap_err();
    assert_eq!(e.field(), "b[1]");
    assert!(
        e.to_string()
            .starts_with("b[1] (S): 0.25 Hz against 0.2 Hz of a[0] (P); the FRFs compared must share their frequencies"),
        "{e}"
    );
    let mut short = q.clone();
    short.data.points.pop();
    let e = compare_frfs(
        &[p.clone(), short],
        &[r.clone(), s.clone()],
        &options,
        &never,
    )
    .unwrap_err();
    assert_eq!(e.field(), "a[1]");
    assert!(
        e.to_string()
            .starts_with("a[1] (Q): 1 frequency points against 2 of a[0] (P)"),
        "{e}"
    );

    let mut zero = r.clone();
    zero.data.points[0].h = Complex64::new(0.0, 0.0);
    let e = compare_frfs(
        &[p.clone(), q.clone()],
        &[zero, s.clone()],
        &options,
        &never,
    )
    .unwrap_err();
    assert_eq!(e.field(), "b[0]");
    assert!(e.to_string().contains("at 0.1 Hz has no logarithm"), "{e}");

    for (permutations, alpha, field) in [
        (0, 0.05, "permutations"),
        (100_001, 0.05, "permutations"),
        (10, 1.0, "alpha"),
        (10, f64::NAN, "alpha"),
    ] {
        let options = ComparisonOptions {
            permutations,
            seed: 1,
            alpha,
        };
        let e = compare_frfs(
            &[p.clone(), q.clone()],
            &[r.clone(), s.clone()],
            &options,
            &never,
        )
        .unwrap_err();
        assert_eq!(e.field(), field, "{e}");
    }
    assert_eq!(
        limits::check_permutation_work(100_000, 1000, 20).unwrap_err().to_string(),
        "permutations: 2000000000 (100000 relabellings × 1000 FRFs × 20 frequencies) is too much work; allowed: at most 1000000000, so fewer permutations, FRFs or frequencies"
    );

    let e = frf_distance(&p, &[q.clone(), r.clone()]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "reference: 2 FRFs is too few; allowed: at least 3"
    );
    // Three members on one line (gain and phase moving together): singular.
    let line: Vec<FrfMember> = (0..3)
        .map(|i| {
            member(
                &format!("l{i}"),
                &F[..1],
                &[(0.1 * i as f64, 0.2 * i as f64)],
            )
        })
        .collect();
    let e = frf_distance(&member("x", &F[..1], &[(0.0, 0.0)]), &line).unwrap_err();
    assert_eq!(e.field(), "reference");
    assert!(
        e.to_string().starts_with(
            "reference: the members' log gain and phase at 0.1 Hz do not spread in two dimensions"
        ),
        "{e}"
    );
    let mut off = p.clone();
    off.data.points[0].f_hz = 0.3;
    let e = frf_distance(&off, &[p, q, r]).unwrap_err();
    assert_eq!(e.field(), "frf");
}

#[test]
fn a_set_cancel_stops_the_relabellings() {
    let [p, q, r, s] = subjects();
    let cancel = Cancel::new();
    cancel.cancel();
    let e = compare_frfs(&[p, q], &[r, s], &exact_options(), &cancel).unwrap_err();
    assert_eq!(e, FrfStatsError::Cancelled(Cancelled));
}

#[test]
fn binomial_counts_and_saturates() {
    assert_eq!(binomial(4, 2), 6);
    assert_eq!(binomial(12, 6), 924);
    assert_eq!(binomial(20, 10), 184_756);
    assert_eq!(binomial(2000, 1000), u128::MAX);
}
