//! Reading a recording from CSV text: optional lines to skip, a header row,
//! optionally a units row, then one row per sample. Columns are chosen by
//! name or 1-based position ([`InputOptions`]); comment lines are skipped
//! when a comment character is given. Comma, semicolon and tab separators
//! are recognised from the header row; with semicolons, a decimal comma is
//! accepted too (and with `decimal_comma` for any separator). Blank and NaN
//! cells are gaps, handled by [`Table::into_recording`].

use super::options::{ColumnChoice, InputOptions, LengthUnit, TimeUnit};
use super::table::{Locator, Series, StatedUnits, Table};
use super::{Recording, RecordingError};
use crate::units::AngleUnit;

impl Recording {
    /// Reads the series of a recording from CSV text. The cycle fields are
    /// left at their defaults (set them before analysing); the samples and
    /// the sample rate are validated. A file without a stimulus column gives
    /// a recording without stimulus, to be completed with a PRTS spec.
    pub fn from_csv_str(text: &str, options: &InputOptions) -> Result<Recording, RecordingError> {
        read_table(text, options)?.into_recording(options)
    }
}

/// The columns `options` choose from CSV `text`, as read.
fn read_table(text: &str, options: &InputOptions) -> Result<Table, RecordingError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let skip = options.skip_rows.unwrap_or(0);
    let text = skip_lines(text, skip)?;
    let line_offset = skip as u64;
    let comment = comment_byte(options.comment.as_deref())?;
    let delimiter = detect_delimiter(text, comment);
    let mut reader = ::csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .comment(comment)
        .trim(::csv::Trim::All)
        .from_reader(text.as_bytes());
    let syntax = |error: ::csv::Error| csv_syntax(error, line_offset);
    let headers: Vec<String> = reader
        .headers()
        .map_err(syntax)?
        .iter()
        .map(|h| h.to_string())
        .collect();
    let markers = options.marker_geometry(None)?.is_some();
    let choices = options.columns(markers);
    let resolve = |choice: &ColumnChoice| -> Result<Option<(usize, String)>, RecordingError> {
        Ok(choice
            .resolve(&headers)?
            .map(|index| (index, headers[index].trim().to_string())))
    };
    let time_col = resolve(&choices.time)?;
    let stimulus_col = resolve(&choices.stimulus)?;
    let visual_col = match &choices.visual {
        Some(choice) => resolve(choice)?,
        None => None,
    };
    let mut response_cols = Vec::with_capacity(choices.response.len());
    for choice in &choices.response {
        // Required choices resolve to Some or fail.
        if let Some(col) = resolve(choice)? {
            response_cols.push(col);
        }
    }
    let decimal_comma = options.decimal_comma.unwrap_or(delimiter == b';');

    let mut record = ::csv::StringRecord::new();
    let mut stated = StatedUnits::default();
    if options.units_row == Some(true) {
        if !reader.read_record(&mut record).map_err(syntax)? {
            return Err(RecordingError::NoUnitsRow);
        }
        stated = stated_units(&record, &time_col, &stimulus_col, &response_cols, markers)?;
    }

    let mut lines = Vec::new();
    let mut time = time_col.as_ref().map(|_| Vec::new());
    let mut stimulus = stimulus_col.as_ref().map(|_| Vec::new());
    let mut visual = visual_col.as_ref().map(|_| Vec::new());
    let mut response: Vec<Vec<f64>> = vec![Vec::new(); response_cols.len()];
    while reader.read_record(&mut record).map_err(syntax)? {
        let line = record.position().map_or(0, |p| p.line()) + line_offset;
        let index = lines.len();
        let cell = |(col, name): &(usize, String)| {
            let text = record.get(*col).unwrap_or("");
            number(text, decimal_comma).ok_or_else(|| RecordingError::CsvNotNumber {
                column: name.clone(),
                index,
                line,
                text: text.to_string(),
            })
        };
        for (col, values) in response_cols.iter().zip(response.iter_mut()) {
            values.push(cell(col)?);
        }
        if let (Some(col), Some(values)) = (&stimulus_col, stimulus.as_mut()) {
            values.push(cell(col)?);
        }
        if let (Some(col), Some(values)) = (&visual_col, visual.as_mut()) {
            values.push(cell(col)?);
        }
        if let (Some(col), Some(values)) = (&time_col, time.as_mut()) {
            values.push(cell(col)?);
        }
        lines.push(line);
    }
    let series = |col: Option<(usize, String)>, values: Option<Vec<f64>>| {
        col.zip(values)
            .map(|((_, name), values)| Series { name, values })
    };
    Ok(Table {
        time: series(time_col, time),
        stimulus: series(stimulus_col, stimulus),
        visual: series(visual_col, visual),
        response: response_cols
            .into_iter()
            .zip(response)
            .map(|((_, name), values)| Series { name, values })
            .collect(),
        stated,
        locator: Locator::Lines(lines),
    })
}

/// A CSV table of numbers read with a recording's rules (a leading BOM
/// dropped, the separator taken from the header row, cells trimmed, a decimal
/// comma with semicolons), for other tables of numbers (FRF points): the
/// header and, per data row, its line and its cells (NaN where blank).
pub(crate) struct NumberTable {
    pub headers: Vec<String>,
    pub rows: Vec<(u64, Vec<f64>)>,
}

/// Reads `text` as a [`NumberTable`], skipping lines that start with
/// `comment`; stops after `max_rows + 1` rows so that a caller can refuse
/// more than `max_rows` without holding them all.
pub(crate) fn read_numbers(
    text: &str,
    comment: Option<u8>,
    max_rows: usize,
) -> Result<NumberTable, RecordingError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let delimiter = detect_delimiter(text, comment);
    let mut reader = ::csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .comment(comment)
        .trim(::csv::Trim::All)
        .from_reader(text.as_bytes());
    let syntax = |error: ::csv::Error| csv_syntax(error, 0);
    let headers: Vec<String> = reader
        .headers()
        .map_err(syntax)?
        .iter()
        .map(|h| h.to_string())
        .collect();
    let decimal_comma = delimiter == b';';
    let mut record = ::csv::StringRecord::new();
    let mut rows = Vec::new();
    while rows.len() <= max_rows && reader.read_record(&mut record).map_err(syntax)? {
        let line = record.position().map_or(0, |p| p.line());
        let index = rows.len();
        let cells = record
            .iter()
            .zip(&headers)
            .map(|(text, column)| {
                number(text, decimal_comma).ok_or_else(|| RecordingError::CsvNotNumber {
                    column: column.clone(),
                    index,
                    line,
                    text: text.to_string(),
                })
            })
            .collect::<Result<Vec<f64>, _>>()?;
        rows.push((line, cells));
    }
    Ok(NumberTable { headers, rows })
}

/// `text` after its first `skip` lines.
fn skip_lines(text: &str, skip: usize) -> Result<&str, RecordingError> {
    let mut rest = text;
    for skipped in 0..skip {
        match rest.find('\n') {
            Some(end) => rest = &rest[end + 1..],
            None => {
                return Err(RecordingError::SkipRowsPastEnd {
                    skip,
                    lines: skipped + usize::from(!rest.is_empty()),
                })
            }
        }
    }
    Ok(rest)
}

/// The comment character: one ASCII character, or none.
fn comment_byte(comment: Option<&str>) -> Result<Option<u8>, RecordingError> {
    match comment {
        None => Ok(None),
        Some(text) if text.len() == 1 && text.is_ascii() => Ok(Some(text.as_bytes()[0])),
        Some(text) => Err(RecordingError::CommentPrefix {
            value: text.to_string(),
        }),
    }
}

/// The units a units row states for the chosen columns.
fn stated_units(
    record: &::csv::StringRecord,
    time_col: &Option<(usize, String)>,
    stimulus_col: &Option<(usize, String)>,
    response_cols: &[(usize, String)],
    markers: bool,
) -> Result<StatedUnits, RecordingError> {
    fn parse<T: std::str::FromStr>(
        record: &::csv::StringRecord,
        (col, name): &(usize, String),
        allowed: &'static str,
    ) -> Result<Option<T>, RecordingError> {
        let text = record.get(*col).unwrap_or("").trim();
        if text.is_empty() {
            return Ok(None);
        }
        text.parse()
            .map(Some)
            .map_err(|_| RecordingError::UnitsRow {
                column: name.clone(),
                text: text.to_string(),
                allowed,
            })
    }
    let mut stated = StatedUnits::default();
    if let Some(col) = time_col {
        stated.time = parse::<TimeUnit>(record, col, "s, ms")?;
    }
    let stimulus = match stimulus_col {
        Some(col) => parse::<AngleUnit>(record, col, "deg, rad")?,
        None => None,
    };
    if markers {
        for col in response_cols {
            if let Some(unit) = parse::<LengthUnit>(record, col, "m, mm")? {
                stated.marker = Some(unit);
            }
        }
        stated.angle = stimulus;
    } else {
        let response = match response_cols.first() {
            Some(col) => parse::<AngleUnit>(record, col, "deg, rad")?,
            None => None,
        };
        stated.angle = match (stimulus, response) {
            (Some(s), Some(r)) if s != r => {
                return Err(RecordingError::UnitsDisagree {
                    stimulus: s.symbol(),
                    response: r.symbol(),
                })
            }
            (s, r) => s.or(r),
        };
    }
    Ok(stated)
}

/// The separator that occurs most often in the first non-comment line
/// (comma on a tie).
fn detect_delimiter(text: &str, comment: Option<u8>) -> u8 {
    let header = text
        .lines()
        .find(|line| comment.is_none_or(|c| !line.as_bytes().starts_with(&[c])))
        .unwrap_or("");
    let count = |c: char| header.matches(c).count();
    [(b'\t', count('\t')), (b';', count(';')), (b',', count(','))]
        .into_iter()
        .max_by_key(|&(_, n)| n)
        .filter(|&(_, n)| n > 0)
        .map_or(b',', |(d, _)| d)
}

/// The number in a cell; NaN for a blank or NaN cell (a gap).
fn number(text: &str, decimal_comma: bool) -> Option<f64> {
    let text = text.trim();
    if text.is_empty() {
        return Some(f64::NAN);
    }
    text.parse().ok().or_else(|| {
        decimal_comma
            .then(|| text.replace(',', "."))
            .and_then(|t| t.parse().ok())
    })
}

fn csv_syntax(error: ::csv::Error, line_offset: u64) -> RecordingError {
    let line = error.position().map_or(0, |p| p.line()) + line_offset;
    RecordingError::CsvSyntax {
        line,
        message: error.to_string(),
    }
}
