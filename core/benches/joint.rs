//! Benchmarks of the joint fit over conditions of one subject: 4 conditions
//! × 40 frequencies of noisy synthetic IC FRFs (Wp falling across the
//! conditions, the rest shared) with the default starts, and the simulated
//! twins of the joint-fit checks (4 × 21 frequencies, with SEM and VAF).

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use swayid_core::app::joint::{fit_joint_members, JointMember, MemberSource};
use swayid_core::cancel::Cancel;
use swayid_core::fit::{fit_joint, FitOptions, FrfData, JointCondition};
use swayid_core::model::ic::Ic;
use swayid_core::model::REFERENCE_BODY;
use swayid_core::spectral::{frequency_response, FrfOptions};

#[path = "support/synthetic.rs"]
mod synthetic;
#[path = "support/twins.rs"]
mod twins;

fn joint_synthetic(c: &mut Criterion) {
    let names = ["a", "b", "c", "d"];
    let data: Vec<FrfData> = [0.95, 0.85, 0.75, 0.65]
        .iter()
        .enumerate()
        .map(|(k, &wp)| {
            let mut p = synthetic::PASMA;
            p[0] = wp;
            // 40 frequencies 0.05–2.0 Hz, coherence falling from 0.89 to 0.5.
            let points = (1..=40).map(|i| (0.05 * i as f64, 0.9 - 0.01 * i as f64));
            synthetic::noisy_ic_frf_at(&p, 20 + k as u64, points)
        })
        .collect();
    let conditions: Vec<JointCondition<'_>> = names
        .iter()
        .zip(&data)
        .map(|(name, data)| JointCondition::frf(name, data))
        .collect();
    let options = FitOptions::default();
    c.bench_function(
        "joint fit ic, 4 conditions × 40 frequencies, default multi-start",
        |b| {
            b.iter(|| {
                fit_joint(
                    &Ic,
                    &REFERENCE_BODY,
                    black_box(&conditions),
                    None,
                    &options,
                    &Cancel::never(),
                )
                .unwrap()
            })
        },
    );
}

fn joint_twins(c: &mut Criterion) {
    let recordings = twins::twins(1);
    let frfs: Vec<_> = recordings
        .iter()
        .map(|r| frequency_response(r, &FrfOptions::default()).unwrap())
        .collect();
    let members: Vec<JointMember<'_>> = twins::CONDITIONS
        .iter()
        .zip(&frfs)
        .zip(&recordings)
        .map(|((name, frf), recording)| JointMember {
            condition: name,
            source: MemberSource::Analysed {
                frf,
                subject: recording.subject.as_ref(),
            },
        })
        .collect();
    let options = FitOptions::default();
    c.bench_function(
        "joint fit ic, simulated twins 4 × 21 frequencies, default (SEM, VAF)",
        |b| {
            b.iter(|| {
                fit_joint_members(
                    black_box(&members),
                    &FrfOptions::default(),
                    &Ic,
                    None,
                    None,
                    &options,
                    &Cancel::never(),
                )
                .unwrap()
            })
        },
    );
}

criterion_group!(benches, joint_synthetic, joint_twins);
criterion_main!(benches);
