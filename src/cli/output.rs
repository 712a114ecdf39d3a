//! Writing results to stdout: CSV columns and JSON documents, shared by every
//! subcommand so that numbers are printed one way everywhere.
//!
//! Floats are written with the shortest representation that reads back to the
//! same f64 (ryu), so a CSV written here loses nothing.

use anyhow::Context;
use std::io::{BufWriter, Write};

/// Writes equally long columns under a header row as CSV to stdout.
pub fn write_csv_columns(headers: &[&str], columns: &[&[f64]]) -> anyhow::Result<()> {
    let stdout = std::io::stdout();
    swayid_core::export::write_csv_columns(BufWriter::new(stdout.lock()), headers, columns)
        .context("writing CSV to stdout")
}

/// Writes a CSV table made by one of `swayid_core::export`'s writers to stdout.
pub fn write_stdout(
    write: impl FnOnce(&mut BufWriter<std::io::StdoutLock<'static>>) -> csv::Result<()>,
) -> anyhow::Result<()> {
    let mut out = BufWriter::new(std::io::stdout().lock());
    write(&mut out).context("writing CSV to stdout")?;
    out.flush().context("writing CSV to stdout")
}

/// Writes `contents` to the file at `path` (a plot, a result document).
pub fn write_file(path: &std::path::Path, contents: &[u8]) -> anyhow::Result<()> {
    std::fs::write(path, contents).with_context(|| format!("writing {}", path.display()))
}

/// A value as one line of JSON, newline-terminated.
pub fn json_line<T: serde::Serialize>(value: &T) -> anyhow::Result<Vec<u8>> {
    let mut out = serde_json::to_vec(value)?;
    out.push(b'\n');
    Ok(out)
}

/// Writes a value as one line of JSON to stdout.
pub fn write_json<T: serde::Serialize>(value: &T) -> anyhow::Result<()> {
    let stdout = std::io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    out.write_all(&json_line(value)?)?;
    out.flush().context("writing JSON to stdout")?;
    Ok(())
}

/// The file name of `path`, for plot titles and result rows.
pub fn file_label(path: &std::path::Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}
