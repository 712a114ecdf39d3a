//! Writes the input of the NumPy/SciPy reference's joint fit
//! (`bench/reference/joint_reference.py`): for each seed given, the
//! simulated twins' FRFs (`core/benches/support/twins.rs`: one subject at
//! 0.5°, 1°, 2°, 4°), the joint problem's coordinates (Wp per condition, the
//! rest shared), their default bounds and the multi-start points in physical
//! units (so the reference searches from the same places without
//! re-deriving the Halton design), and swayid's own joint optimum for the
//! reference to print beside its own. The committed output is
//! `bench/results/joint_twins.json`; `core/tests/joint_reference.rs` checks
//! that the twins still give these FRFs and that swayid's joint cost
//! equals the reference's.
//!
//! `cargo run --release -p swayid-bench --bin joint_twins -- 1 2 3 4 > bench/results/joint_twins.json`

#[path = "../../../core/benches/support/twins.rs"]
mod twins;

use anyhow::Context;
use serde_json::{json, Value};
use swayid_core::app::joint::{fit_joint_members, JointMember, MemberSource};
use swayid_core::cancel::Cancel;
use swayid_core::fit::{starts::halton, FitOptions, DEFAULT_STARTS};
use swayid_core::model::ic::Ic;
use swayid_core::model::Model;
use swayid_core::spectral::{frequency_response, FrfOptions};

/// Highest FRF frequency written, Hz: above the fit's 2.05 Hz band, so
/// that the reference chooses the band's points itself.
const WRITTEN_UP_TO_HZ: f64 = 2.5;

fn main() -> anyhow::Result<()> {
    let seeds: Vec<u64> = std::env::args()
        .skip(1)
        .map(|s| {
            s.parse()
                .with_context(|| format!("seed {s:?} is not a number"))
        })
        .collect::<Result<_, _>>()?;
    let body = twins::BODY;
    let specs = Ic.parameters();
    // The joint coordinates in swayid's order: each free parameter in model
    // order, a per-condition one once per condition.
    let mut coordinates = Vec::new();
    for (i, spec) in specs.iter().enumerate() {
        if spec.id == "Wp" {
            coordinates.extend(twins::CONDITIONS.iter().map(|c| (i, Some(*c))));
        } else {
            coordinates.push((i, None));
        }
    }
    let bounds: Vec<(f64, f64)> = coordinates
        .iter()
        .map(|&(i, _)| specs[i].bounds_for(&body))
        .collect();
    let mut starts = vec![coordinates
        .iter()
        .map(|&(i, _)| specs[i].initial_for(&body))
        .collect::<Vec<f64>>()];
    for point in halton(coordinates.len(), DEFAULT_STARTS - 1) {
        starts.push(
            point
                .iter()
                .zip(&bounds)
                .map(|(x, (lo, hi))| lo + x * (hi - lo))
                .collect(),
        );
    }
    let mut sets = Vec::new();
    for seed in seeds {
        let recordings = twins::twins(seed);
        let mut conditions = Vec::new();
        for (name, recording) in twins::CONDITIONS.iter().zip(&recordings) {
            let frf = frequency_response(recording, &FrfOptions::default())?;
            let points: Vec<_> = frf
                .frequencies
                .iter()
                .filter(|p| p.f_hz <= WRITTEN_UP_TO_HZ)
                .collect();
            conditions.push(json!({
                "name": name,
                "f_hz": points.iter().map(|p| p.f_hz).collect::<Vec<_>>(),
                "re": points.iter().map(|p| p.h().re).collect::<Vec<_>>(),
                "im": points.iter().map(|p| p.h().im).collect::<Vec<_>>(),
                "coherence": points.iter().map(|p| p.coherence).collect::<Vec<_>>(),
            }));
        }
        let members: Vec<JointMember<'_>> = twins::CONDITIONS
            .iter()
            .zip(&recordings)
            .map(|(name, recording)| JointMember {
                condition: name,
                source: MemberSource::Recording(recording),
            })
            .collect();
        let fit = fit_joint_members(
            &members,
            &FrfOptions::default(),
            &Ic,
            None,
            None,
            &FitOptions::default(),
            &Cancel::never(),
        )?;
        let values: Vec<f64> = coordinates
            .iter()
            .map(|&(i, condition)| {
                let id = specs[i].id;
                fit.report
                    .parameter(condition.unwrap_or(twins::CONDITIONS[0]), id)
                    .map_or(f64::NAN, |p| p.value)
            })
            .collect();
        sets.push(json!({
            "seed": seed,
            "conditions": conditions,
            "swayid": {"cost": fit.report.cost, "values": values, "best_start": fit.report.best_start},
        }));
    }
    let document: Value = json!({
        "about": "Input of bench/reference/joint_reference.py, written by bench/src/bin/joint_twins.rs (see BENCHMARKS.md, Joint fit)",
        "model": "ic",
        "band_hz": [0.05, 2.05],
        "body": {"m_kg": body.m_kg, "h_m": body.h_m, "J_kgm2": body.j_kgm2},
        "coordinates": coordinates
            .iter()
            .map(|&(i, condition)| json!({"id": specs[i].id, "condition": condition}))
            .collect::<Vec<_>>(),
        "lower": bounds.iter().map(|b| b.0).collect::<Vec<_>>(),
        "upper": bounds.iter().map(|b| b.1).collect::<Vec<_>>(),
        "starts": starts,
        "sets": sets,
    });
    println!("{}", serde_json::to_string_pretty(&document)?);
    Ok(())
}
