//! Lossless CSV, shared by the command line (stdout, batch result tables)
//! and the HTTP service (response bodies) so that numbers are written one way
//! everywhere: columns of numbers, and rows of cells built with [`number`].
//!
//! Floats are written with the shortest representation that reads back to the
//! same f64 (ryu), so nothing is lost in a round trip.

use std::io::Write;

/// Writes equally long columns under a header row as CSV. Rows stop at the
/// shortest column.
pub fn write_csv_columns<W: Write>(
    writer: W,
    headers: &[&str],
    columns: &[&[f64]],
) -> csv::Result<()> {
    debug_assert_eq!(headers.len(), columns.len());
    let rows = columns.iter().map(|c| c.len()).min().unwrap_or(0);
    let mut writer = csv::Writer::from_writer(writer);
    writer.write_record(headers)?;
    let mut buffer = ryu::Buffer::new();
    for row in 0..rows {
        for column in columns {
            writer.write_field(buffer.format(column[row]))?;
        }
        writer.write_record(None::<&[u8]>)?;
    }
    writer.flush()?;
    Ok(())
}

/// A float as the shortest text that reads back to it.
pub fn number(value: f64) -> String {
    ryu::Buffer::new().format(value).to_owned()
}

/// An optional float; empty when absent.
pub fn optional_number(value: Option<f64>) -> String {
    value.map_or_else(String::new, number)
}

/// Writes rows of cells under a header row as CSV.
pub fn write_csv_records<W: Write>(
    writer: W,
    headers: &[&str],
    records: impl Iterator<Item = Vec<String>>,
) -> csv::Result<()> {
    let mut writer = csv::Writer::from_writer(writer);
    writer.write_record(headers)?;
    for record in records {
        writer.write_record(&record)?;
    }
    writer.flush()?;
    Ok(())
}

/// Columns of the tidy parameter table of a fit: one row per parameter.
pub const PARAMETER_TABLE_HEADERS: [&str; 8] = [
    "id",
    "value",
    "unit",
    "sem",
    "sem_residual",
    "rel_sem",
    "at_bound",
    "fixed",
];

/// The tidy parameter table of a fit (`swayid fit --format csv`): id, value
/// and its unit, both SEMs (eq. 7 and the residual one) in that unit, the
/// relative eq. 7 SEM, and whether it is on a bound or fixed. Empty cells
/// where the JSON has null; a unitless parameter's unit is `1`.
pub fn write_parameter_table<W: Write>(
    writer: W,
    report: &crate::fit::FitReport,
) -> csv::Result<()> {
    let rows = report.parameters.0.iter().map(|p| {
        vec![
            p.id.to_string(),
            number(p.value),
            if p.unit.is_empty() { "1" } else { &p.unit }.to_string(),
            optional_number(p.sem),
            optional_number(p.sem_residual),
            optional_number(p.rel_sem),
            p.at_bound.to_string(),
            p.fixed.to_string(),
        ]
    });
    write_csv_records(writer, &PARAMETER_TABLE_HEADERS, rows)
}

/// Columns of the long FRF table: one row per FRF point. Gain is linear
/// (sway angle over platform angle, unitless), phases in degrees, the 95 %
/// bands (Peterka's, empty when one cycle was analysed), the cross- and
/// auto-spectra (the FRF's `power_unit` per Hz) and how many odd harmonics the point merges.
pub const FRF_TABLE_HEADERS: [&str; 13] = [
    "f_hz",
    "re",
    "im",
    "gain",
    "phase_deg",
    "coherence",
    "gain_ci95_lo",
    "gain_ci95_hi",
    "phase_ci95_lo_deg",
    "phase_ci95_hi_deg",
    "stimulus_psd",
    "response_psd",
    "harmonics_merged",
];

/// Columns the group FRF table adds to [`FRF_TABLE_HEADERS`]: the spread
/// across the members (sample SDs of gain, of phase in degrees, of
/// coherence; empty for a group of one).
pub const GROUP_SPREAD_HEADERS: [&str; 3] = ["gain_sd", "phase_sd_deg", "coherence_sd"];

/// The cells of one FRF point, in [`FRF_TABLE_HEADERS`] order.
fn frf_cells(point: &crate::spectral::FrfPoint) -> Vec<String> {
    let band = |b: Option<[f64; 2]>, i: usize| optional_number(b.map(|b| b[i]));
    vec![
        number(point.f_hz),
        number(point.re),
        number(point.im),
        number(point.gain),
        number(point.phase_deg),
        number(point.coherence),
        band(point.gain_ci95, 0),
        band(point.gain_ci95, 1),
        band(point.phase_ci95_deg, 0),
        band(point.phase_ci95_deg, 1),
        number(point.stimulus_psd),
        number(point.response_psd),
        // As a float, as the table has always written it ("1.0").
        number(point.harmonics.len() as f64),
    ]
}

/// The long FRF table of a recording (`swayid frf --format csv`, `GET
/// /v1/recordings/{id}/frf` with `Accept: text/csv`): one row per point,
/// columns [`FRF_TABLE_HEADERS`], empty cells where the JSON has null.
pub fn write_frf_table<W: Write>(writer: W, frf: &crate::spectral::Frf) -> csv::Result<()> {
    write_csv_records(
        writer,
        &FRF_TABLE_HEADERS,
        frf.frequencies.iter().map(frf_cells),
    )
}

/// The long FRF table of a group average (`swayid group --format csv`,
/// `GET /v1/groups/{id}` with `Accept: text/csv`): the mean FRF's columns
/// ([`FRF_TABLE_HEADERS`]) and then the members' spread
/// ([`GROUP_SPREAD_HEADERS`]).
pub fn write_group_frf_table<W: Write>(
    writer: W,
    group: &crate::group::GroupFrf,
) -> csv::Result<()> {
    let headers: Vec<&str> = FRF_TABLE_HEADERS
        .iter()
        .chain(GROUP_SPREAD_HEADERS.iter())
        .copied()
        .collect();
    let rows = group.frequencies.iter().map(|point| {
        let mut cells = frf_cells(&point.mean);
        cells.extend([
            optional_number(point.gain_sd),
            optional_number(point.phase_sd_deg),
            optional_number(point.coherence_sd),
        ]);
        cells
    });
    write_csv_records(writer, &headers, rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_round_trip_exactly() {
        let a = [0.1, -1.0 / 3.0, 1e-300];
        let b = [2.0, f64::MAX, 5e-324];
        let mut out = Vec::new();
        write_csv_columns(&mut out, &["a", "b"], &[&a, &b]).unwrap();
        let text = String::from_utf8(out).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("a,b"));
        for (i, line) in lines.enumerate() {
            let (x, y) = line.split_once(',').unwrap();
            assert_eq!(x.parse::<f64>().unwrap().to_bits(), a[i].to_bits());
            assert_eq!(y.parse::<f64>().unwrap().to_bits(), b[i].to_bits());
        }
    }

    #[test]
    fn an_frf_point_is_one_row_with_empty_cells_for_absent_bands() {
        let point = crate::spectral::FrfPoint {
            f_hz: 0.15000000000000002,
            re: 0.1,
            im: -1.0 / 3.0,
            gain: 0.5,
            phase_deg: -45.0,
            coherence: 0.99,
            gain_ci95: Some([0.25, 0.75]),
            phase_ci95_deg: None,
            harmonics: vec![3, 5],
            stimulus_psd: 1e-300,
            response_psd: 2.0,
        };
        assert_eq!(frf_cells(&point).len(), FRF_TABLE_HEADERS.len());
        assert_eq!(
            frf_cells(&point).join(","),
            "0.15000000000000002,0.1,-0.3333333333333333,0.5,-45.0,0.99,0.25,0.75,,,1e-300,2.0,2.0"
        );
    }

    #[test]
    fn records_quote_cells_and_keep_numbers_exact() {
        let rows = vec![
            vec!["a,b".to_string(), number(0.1), optional_number(None)],
            vec![
                "c".to_string(),
                number(-1.0 / 3.0),
                optional_number(Some(2.5)),
            ],
        ];
        let mut out = Vec::new();
        write_csv_records(&mut out, &["name", "x", "y"], rows.into_iter()).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "name,x,y\n\"a,b\",0.1,\nc,-0.3333333333333333,2.5\n"
        );
    }
}
