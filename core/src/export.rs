//! Lossless CSV for columns of numbers, shared by the command line (stdout)
//! and the HTTP service (response bodies) so that numbers are written one way
//! everywhere.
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
}
