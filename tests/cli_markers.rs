//! `swayid frf` on a CSV of hip and shoulder markers instead of a response.

use crate::common::cli::{assert_success, csv_table, swayid};
use crate::common::fixtures::rigid_sway_markers_csv;

#[test]
fn frf_from_hip_and_shoulder_columns_of_a_rigid_sway() {
    // H = 0.01 at both harmonics of the 8-sample square wave (see the fixture).
    let text = rigid_sway_markers_csv("hip", "shoulder");
    let path = std::env::temp_dir().join(format!("swayid-markers-{}.csv", std::process::id()));
    std::fs::write(&path, text).unwrap();
    let out = swayid(&[
        "frf",
        path.to_str().unwrap(),
        "--cycle-samples",
        "8",
        "--unit",
        "rad",
        "--hip-height",
        "0.9",
        "--shoulder-height",
        "1.45",
        "--marker-body-height",
        "1.8",
    ]);
    std::fs::remove_file(&path).unwrap();
    assert_success(&out);
    let text = String::from_utf8(out.stdout).unwrap();
    let (_, rows) = csv_table(&text);
    assert_eq!(rows.len(), 2);
    for row in rows {
        assert!(
            (row[1] - 0.01).abs() < 1e-12 && row[2].abs() < 1e-12,
            "{row:?}"
        );
    }
}
