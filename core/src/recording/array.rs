//! Reading a recording from a numeric array as a program holds it: raw
//! little-endian float64 rows (`f64le`: the samples of every column of one
//! row, then the next row) and NumPy `.npy` files (an (n, k) float64 or
//! float32 array, C or Fortran order, either byte order). Neither carries
//! column names, so the option `columns` names the k columns in order
//! (`stimulus,response`, `time,stimulus,response`, `hip,shoulder`, …); from
//! there the columns go through the same table steps as CSV and MAT
//! ([`Table::into_recording`]): columns chosen by name or position, gaps,
//! time and marker units, the sample rate (from `sample_rate_hz` or a time
//! column), markers.
//!
//! Memory is bounded by the file: the array's declared size must equal the
//! bytes that follow its header exactly before anything is allocated, and
//! the columns are the only copy made of the samples.

use super::options::{ColumnChoice, InputOptions};
use super::table::{Locator, Series, StatedUnits, Table};
use super::{Recording, RecordingError};

/// Most columns an array may have (a recording uses at most four: time,
/// stimulus and a response or two markers; the rest are read and dropped).
pub const MAX_ARRAY_COLUMNS: usize = 64;

/// Longest `.npy` header accepted, in bytes: NumPy itself refuses headers
/// over 10 000 bytes by default (`max_header_size`); a plain (n, k) array's
/// is 118 bytes.
pub const MAX_NPY_HEADER_BYTES: usize = 10_000;

/// The binary layouts of a raw array body (`format`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ArrayFormat {
    /// Little-endian IEEE 754 float64, row after row.
    #[default]
    F64le,
}

impl std::str::FromStr for ArrayFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "f64le" => Ok(ArrayFormat::F64le),
            _ => Err(format!("format: {s:?} is not allowed; allowed: f64le")),
        }
    }
}

fn file_error(message: impl Into<String>) -> RecordingError {
    RecordingError::Array {
        field: "file",
        message: message.into(),
    }
}

/// The column names of `options.columns`: each non-empty, none twice, at
/// most [`MAX_ARRAY_COLUMNS`].
fn column_names(options: &InputOptions) -> Result<Vec<String>, RecordingError> {
    let error = |message: String| RecordingError::Array {
        field: "columns",
        message,
    };
    let given = options.columns.as_deref().ok_or_else(|| {
        error("an array has no column names: name its columns in order, comma-separated (e.g. columns=stimulus,response)".into())
    })?;
    let names: Vec<String> = given.split(',').map(|s| s.trim().to_string()).collect();
    if names.len() > MAX_ARRAY_COLUMNS {
        return Err(error(format!(
            "{} columns named; allowed: at most {MAX_ARRAY_COLUMNS}",
            names.len()
        )));
    }
    for (i, name) in names.iter().enumerate() {
        if name.is_empty() {
            return Err(error(format!(
                "column {} has an empty name; give one name per column, comma-separated",
                i + 1
            )));
        }
        if names[..i].iter().any(|n| n.eq_ignore_ascii_case(name)) {
            return Err(error(format!("column name {name:?} is given twice")));
        }
    }
    Ok(names)
}

/// The recording the named columns make under `options`.
fn into_recording(
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
    what: &str,
    options: &InputOptions,
) -> Result<Recording, RecordingError> {
    let markers = options.marker_geometry(None)?.is_some();
    let choices = options.columns(markers);
    let mut columns: Vec<Option<Vec<f64>>> = columns.into_iter().map(Some).collect();
    // Each column is moved out once; a column chosen twice (e.g. the same
    // position for stimulus and response) is copied.
    let mut pick = |choice: &ColumnChoice| -> Result<Option<Series>, RecordingError> {
        Ok(match choice.resolve(&names)? {
            None => None,
            Some(i) => {
                let values = match columns[i].take() {
                    Some(values) => values,
                    None => return Err(RecordingError::Array {
                        field: choice.option,
                        message: format!(
                            "column {:?} is already used for another series; each series needs its own column",
                            names[i]
                        ),
                    }),
                };
                Some(Series {
                    name: names[i].clone(),
                    values,
                })
            }
        })
    };
    let mut response = Vec::new();
    for choice in &choices.response {
        if let Some(series) = pick(choice)? {
            response.push(series);
        }
    }
    let table = Table {
        time: pick(&choices.time)?,
        stimulus: pick(&choices.stimulus)?,
        visual: match &choices.visual {
            Some(choice) => pick(choice)?,
            None => None,
        },
        response,
        stated: StatedUnits::default(),
        locator: Locator::Rows { what: what.into() },
    };
    table.into_recording(options)
}

/// Splits `data` (`rows` × `cols` elements of `N` bytes, row-major when
/// `row_major`) into columns, reading each element with `read`. Each column
/// is collected from an iterator of known length over fixed-size elements,
/// with no capacity or bounds check per value (half the time of pushing
/// each value in turn).
fn split_columns<const N: usize>(
    data: &[u8],
    rows: usize,
    cols: usize,
    row_major: bool,
    read: impl Fn([u8; N]) -> f64,
) -> Vec<Vec<f64>>
where
    [u8; N]: bytemuck::Pod,
{
    if cols == 0 {
        return Vec::new();
    }
    // The bytes as elements (alignment 1, so the cast cannot fail on a
    // whole number of them).
    let whole = &data[..data.len() / N * N];
    let elements: &[[u8; N]] = bytemuck::try_cast_slice(whole).unwrap_or_default();
    (0..cols)
        .map(|c| {
            if row_major {
                elements
                    .chunks_exact(cols)
                    .map(|row| read(row[c]))
                    .collect()
            } else {
                let column = elements.get(c * rows..(c + 1) * rows);
                column
                    .unwrap_or_default()
                    .iter()
                    .map(|&e| read(e))
                    .collect()
            }
        })
        .collect()
}

impl Recording {
    /// Reads raw little-endian float64 rows, the columns named by
    /// `options.columns`; `options.format` must be `f64le` when given.
    /// The cycle fields are left at their defaults; samples and sample rate
    /// are validated.
    pub fn from_f64le_bytes(
        bytes: &[u8],
        options: &InputOptions,
    ) -> Result<Recording, RecordingError> {
        let names = column_names(options)?;
        let cols = names.len();
        let row = 8 * cols;
        if bytes.is_empty() {
            return Err(file_error(
                "the body is empty; at least one row of samples is needed",
            ));
        }
        if bytes.len() % row != 0 {
            return Err(file_error(format!(
                "{} bytes is not a whole number of rows of {cols} float64 values ({row} bytes each; {} bytes left over)",
                bytes.len(),
                bytes.len() % row
            )));
        }
        let rows = bytes.len() / row;
        let columns = split_columns(bytes, rows, cols, true, f64::from_le_bytes);
        into_recording(names, columns, "the f64le array", options)
    }

    /// Reads a NumPy `.npy` file holding an (n, k) float64 or float32 array
    /// (C or Fortran order, either byte order), the columns named by
    /// `options.columns`; float32 is widened exactly. The cycle fields are
    /// left at their defaults; samples and sample rate are validated.
    pub fn from_npy_bytes(
        bytes: &[u8],
        options: &InputOptions,
    ) -> Result<Recording, RecordingError> {
        if options.format.is_some() {
            return Err(RecordingError::Array {
                field: "format",
                message:
                    "format is for raw array bodies; a .npy file states its dtype in its header"
                        .into(),
            });
        }
        let header = NpyHeader::parse(bytes)?;
        let names = column_names(options)?;
        if names.len() != header.cols {
            return Err(RecordingError::Array {
                field: "columns",
                message: format!(
                    "{} column names given for an array of {} columns (shape ({}, {}))",
                    names.len(),
                    header.cols,
                    header.rows,
                    header.cols
                ),
            });
        }
        let data = &bytes[header.data_offset..];
        let (rows, cols, row_major) = (header.rows, header.cols, !header.fortran_order);
        let columns = match (header.width, header.little_endian) {
            (8, true) => split_columns(data, rows, cols, row_major, f64::from_le_bytes),
            (8, false) => split_columns(data, rows, cols, row_major, f64::from_be_bytes),
            (4, true) => split_columns(data, rows, cols, row_major, |b| {
                f64::from(f32::from_le_bytes(b))
            }),
            _ => split_columns(data, rows, cols, row_major, |b| {
                f64::from(f32::from_be_bytes(b))
            }),
        };
        into_recording(names, columns, "the npy array", options)
    }
}

/// What a `.npy` header says about the array after it.
#[derive(Debug, Clone, PartialEq)]
struct NpyHeader {
    /// Bytes per element: 8 (float64) or 4 (float32).
    width: usize,
    little_endian: bool,
    fortran_order: bool,
    rows: usize,
    cols: usize,
    /// Where the elements start.
    data_offset: usize,
}

/// The magic string every `.npy` file starts with.
pub const NPY_MAGIC: &[u8] = b"\x93NUMPY";

impl NpyHeader {
    /// The header of `bytes`, checked against the bytes that follow it.
    fn parse(bytes: &[u8]) -> Result<NpyHeader, RecordingError> {
        if !bytes.starts_with(NPY_MAGIC) {
            return Err(file_error(
                "not a NumPy .npy file: it does not start with \\x93NUMPY",
            ));
        }
        let (major, minor) = match bytes.get(6..8) {
            Some(v) => (v[0], v[1]),
            None => return Err(file_error("the .npy file ends inside its header")),
        };
        let (length_bytes, utf8) = match major {
            1 => (2, false),
            2 => (4, false),
            3 => (4, true),
            _ => {
                return Err(file_error(format!(
                    ".npy format version {major}.{minor} is not supported; allowed: 1.0, 2.0, 3.0"
                )))
            }
        };
        let start = 8 + length_bytes;
        let length = match bytes.get(8..start) {
            Some([a, b]) => u16::from_le_bytes([*a, *b]) as usize,
            Some([a, b, c, d]) => u32::from_le_bytes([*a, *b, *c, *d]) as usize,
            _ => return Err(file_error("the .npy file ends inside its header")),
        };
        if length > MAX_NPY_HEADER_BYTES {
            return Err(file_error(format!(
                "the .npy header is {length} bytes; allowed: at most {MAX_NPY_HEADER_BYTES}"
            )));
        }
        let text = bytes
            .get(start..start + length)
            .ok_or_else(|| file_error("the .npy file ends inside its header"))?;
        let text = if utf8 {
            std::str::from_utf8(text).ok()
        } else {
            text.is_ascii()
                .then(|| std::str::from_utf8(text).ok())
                .flatten()
        }
        .ok_or_else(|| file_error("the .npy header is not text"))?;
        let dict = parse_dict(text).map_err(|m| file_error(format!("the .npy header {m}")))?;
        let mut descr = None;
        let mut fortran_order = None;
        let mut shape = None;
        for (key, value) in dict {
            match (key.as_str(), value) {
                ("descr", Literal::Text(v)) => descr = Some(v),
                ("fortran_order", Literal::Bool(v)) => fortran_order = Some(v),
                ("shape", Literal::Tuple(v)) => shape = Some(v),
                (key @ ("descr" | "fortran_order" | "shape"), _) => {
                    return Err(file_error(format!(
                        "the .npy header's {key:?} has the wrong type"
                    )))
                }
                (other, _) => {
                    return Err(file_error(format!(
                        "the .npy header has an unknown key {other:?}; allowed: descr, fortran_order, shape"
                    )))
                }
            }
        }
        let missing = |key: &str| file_error(format!("the .npy header has no {key:?}"));
        let descr = descr.ok_or_else(|| missing("descr"))?;
        let fortran_order = fortran_order.ok_or_else(|| missing("fortran_order"))?;
        let shape = shape.ok_or_else(|| missing("shape"))?;
        let (width, little_endian) = match descr.as_str() {
            "<f8" => (8, true),
            ">f8" => (8, false),
            "<f4" => (4, true),
            ">f4" => (4, false),
            other => {
                return Err(file_error(format!(
                    "the array's dtype {other:?} is not supported; allowed: float64 or float32 ('<f8', '>f8', '<f4', '>f4')"
                )))
            }
        };
        let (rows, cols) = match shape[..] {
            [rows, cols] => (rows, cols),
            _ => {
                return Err(file_error(format!(
                    "the array has shape {shape:?}; a recording is a 2-D array (samples, columns)"
                )))
            }
        };
        if rows == 0 || cols == 0 {
            return Err(file_error(format!(
                "the array has shape ({rows}, {cols}); at least one row and one column are needed"
            )));
        }
        let data_offset = start + length;
        let available = bytes.len() - data_offset;
        let declared = rows
            .checked_mul(cols)
            .and_then(|n| n.checked_mul(width))
            .filter(|&d| d == available)
            .ok_or_else(|| {
                file_error(format!(
                    "the array's shape ({rows}, {cols}) of {width}-byte values does not match the {available} bytes after the header"
                ))
            })?;
        debug_assert_eq!(declared, available);
        Ok(NpyHeader {
            width,
            little_endian,
            fortran_order,
            rows,
            cols,
            data_offset,
        })
    }
}

/// A value in a `.npy` header: the Python literals NumPy writes there.
#[derive(Debug, Clone, PartialEq)]
enum Literal {
    Text(String),
    Bool(bool),
    Tuple(Vec<usize>),
}

/// The `{'key': value, …}` dictionary of a `.npy` header (Python literal
/// syntax as `numpy.lib.format` writes it: quoted keys, strings, booleans
/// and tuples of integers; padded with spaces and ending in a newline).
fn parse_dict(text: &str) -> Result<Vec<(String, Literal)>, String> {
    let mut p = Parser {
        rest: text.trim_end(),
    };
    p.expect('{')?;
    let mut entries = Vec::new();
    loop {
        p.skip_space();
        if p.eat('}') {
            break;
        }
        let key = p.string()?;
        p.skip_space();
        p.expect(':')?;
        p.skip_space();
        let value = p.literal()?;
        entries.push((key, value));
        p.skip_space();
        if p.eat(',') {
            continue;
        }
        p.skip_space();
        p.expect('}')?;
        break;
    }
    if !p.rest.trim().is_empty() {
        return Err("has text after its dictionary".into());
    }
    Ok(entries)
}

struct Parser<'a> {
    rest: &'a str,
}

impl Parser<'_> {
    fn skip_space(&mut self) {
        self.rest = self.rest.trim_start();
    }

    fn eat(&mut self, c: char) -> bool {
        match self.rest.strip_prefix(c) {
            Some(rest) => {
                self.rest = rest;
                true
            }
            None => false,
        }
    }

    fn expect(&mut self, c: char) -> Result<(), String> {
        if self.eat(c) {
            Ok(())
        } else {
            Err(format!(
                "is not a Python dictionary literal: expected {c:?}"
            ))
        }
    }

    /// A string in single or double quotes, without escapes (NumPy writes
    /// none in the keys and dtypes accepted here).
    fn string(&mut self) -> Result<String, String> {
        let quote = match self.rest.chars().next() {
            Some(q @ ('\'' | '"')) => q,
            _ => return Err("is not a Python dictionary literal: expected a quoted key".into()),
        };
        let body = &self.rest[1..];
        let end = body
            .find(quote)
            .ok_or("is not a Python dictionary literal: a string is not closed")?;
        let value = body[..end].to_string();
        if value.contains('\\') {
            return Err("has an escaped string, which a float array's header never has".into());
        }
        self.rest = &body[end + 1..];
        Ok(value)
    }

    fn literal(&mut self) -> Result<Literal, String> {
        if let Some(rest) = self.rest.strip_prefix("True") {
            self.rest = rest;
            return Ok(Literal::Bool(true));
        }
        if let Some(rest) = self.rest.strip_prefix("False") {
            self.rest = rest;
            return Ok(Literal::Bool(false));
        }
        if self.eat('(') {
            let mut items = Vec::new();
            loop {
                self.skip_space();
                if self.eat(')') {
                    break;
                }
                let digits = self.rest.len()
                    - self
                        .rest
                        .trim_start_matches(|c: char| c.is_ascii_digit())
                        .len();
                if digits == 0 {
                    return Err("has a shape that is not a tuple of integers".into());
                }
                let number = self.rest[..digits]
                    .parse::<usize>()
                    .map_err(|_| "has a dimension too large for this machine".to_string())?;
                items.push(number);
                self.rest = &self.rest[digits..];
                self.skip_space();
                if self.eat(',') {
                    continue;
                }
                self.skip_space();
                self.expect(')')?;
                break;
            }
            return Ok(Literal::Tuple(items));
        }
        self.string().map(Literal::Text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `.npy` file as NumPy 2 writes one with `np.save` (version 1.0,
    /// header padded with spaces to a multiple of 64 bytes, ending in '\n').
    fn npy(descr: &str, fortran: bool, shape: (usize, usize), data: &[u8]) -> Vec<u8> {
        let mut header = format!(
            "{{'descr': '{descr}', 'fortran_order': {}, 'shape': ({}, {}), }}",
            if fortran { "True" } else { "False" },
            shape.0,
            shape.1
        );
        while (10 + header.len() + 1) % 64 != 0 {
            header.push(' ');
        }
        header.push('\n');
        let mut bytes = NPY_MAGIC.to_vec();
        bytes.extend_from_slice(&[1, 0]);
        bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
        bytes.extend_from_slice(header.as_bytes());
        bytes.extend_from_slice(data);
        bytes
    }

    fn options(columns: &str) -> InputOptions {
        InputOptions {
            columns: Some(columns.into()),
            sample_rate_hz: Some(100.0),
            ..InputOptions::default()
        }
    }

    #[test]
    fn numpy_header_as_numpy_writes_it() {
        // The 128 bytes `np.save` wrote for np.zeros((3, 2)) (numpy 2.x):
        // magic, version 1.0, header length 118, the dictionary, spaces, '\n'.
        let mut file =
            b"\x93NUMPY\x01\x00\x76\x00{'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), }"
                .to_vec();
        file.resize(127, b' ');
        file.push(b'\n');
        file.extend_from_slice(&[0u8; 48]);
        let header = NpyHeader::parse(&file).unwrap();
        assert_eq!(
            header,
            NpyHeader {
                width: 8,
                little_endian: true,
                fortran_order: false,
                rows: 3,
                cols: 2,
                data_offset: 128
            }
        );
    }

    #[test]
    fn every_layout_gives_the_same_columns() {
        // Rows (s, r) = (k/4, −k) for k = 0..5: exact in float32 as well.
        let rows: Vec<[f64; 2]> = (0..5).map(|k| [k as f64 / 4.0, -(k as f64)]).collect();
        let stimulus: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        let response: Vec<f64> = rows.iter().map(|r| r[1]).collect();
        let c_le: Vec<u8> = rows
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let f_be: Vec<u8> = stimulus
            .iter()
            .chain(&response)
            .flat_map(|v| v.to_be_bytes())
            .collect();
        let c_f32: Vec<u8> = rows
            .iter()
            .flatten()
            .flat_map(|v| (*v as f32).to_le_bytes())
            .collect();
        let f_f32_be: Vec<u8> = stimulus
            .iter()
            .chain(&response)
            .flat_map(|v| (*v as f32).to_be_bytes())
            .collect();
        let o = options("stimulus,response");
        let files = [
            npy("<f8", false, (5, 2), &c_le),
            npy(">f8", true, (5, 2), &f_be),
            npy("<f4", false, (5, 2), &c_f32),
            npy(">f4", true, (5, 2), &f_f32_be),
        ];
        let mut read = vec![Recording::from_f64le_bytes(&c_le, &o).unwrap()];
        for file in &files {
            read.push(Recording::from_npy_bytes(file, &o).unwrap());
        }
        for recording in read {
            assert_eq!(recording.stimulus.as_deref(), Some(&stimulus[..]));
            assert_eq!(recording.response, response);
            assert_eq!(recording.sample_rate_hz, 100.0);
        }
    }

    #[test]
    fn columns_by_name_with_a_time_column() {
        // time at 50 Hz gives the rate; the extra column is dropped.
        let data: Vec<u8> = (0..4)
            .flat_map(|k| [9.0, k as f64 * 0.02, k as f64, 2.0 * k as f64])
            .flat_map(|v: f64| v.to_le_bytes())
            .collect();
        let o = InputOptions {
            columns: Some("extra, time ,Response,stimulus".into()),
            ..InputOptions::default()
        };
        let recording = Recording::from_f64le_bytes(&data, &o).unwrap();
        assert_eq!(recording.sample_rate_hz, 50.0);
        assert_eq!(recording.response, vec![0.0, 1.0, 2.0, 3.0]);
        assert_eq!(
            recording.stimulus.clone().map(Vec::from),
            Some(vec![0.0, 2.0, 4.0, 6.0])
        );
    }

    #[test]
    fn errors_name_what_is_wrong() {
        let message = |r: Result<Recording, RecordingError>| {
            let e = r.unwrap_err();
            (crate::InputError::field(&e).into_owned(), e.to_string())
        };
        let row: Vec<u8> = [1.0f64, 2.0].iter().flat_map(|v| v.to_le_bytes()).collect();
        let (field, text) = message(Recording::from_f64le_bytes(&row, &InputOptions::default()));
        assert_eq!(field, "columns");
        assert!(text.contains("columns=stimulus,response"), "{text}");
        let (field, text) = message(Recording::from_f64le_bytes(
            &row[..12],
            &options("stimulus,response"),
        ));
        assert_eq!(field, "file");
        assert_eq!(text, "file: 12 bytes is not a whole number of rows of 2 float64 values (16 bytes each; 12 bytes left over)");
        let (field, _) = message(Recording::from_f64le_bytes(&row, &options("stimulus,")));
        assert_eq!(field, "columns");
        let (field, _) = message(Recording::from_f64le_bytes(&row, &options("a,A")));
        assert_eq!(field, "columns");
        let (field, text) = message(Recording::from_f64le_bytes(&row, &options("stimulus,sway")));
        assert_eq!(field, "response_column");
        assert!(text.contains("\"sway\""), "{text}");
        // A non-finite sample is refused as in every other format.
        let bad: Vec<u8> = [1.0f64, f64::INFINITY]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let (field, _) = message(Recording::from_f64le_bytes(
            &bad,
            &options("stimulus,response"),
        ));
        assert_eq!(field, "response[0]");

        let o = options("stimulus,response");
        let (field, text) = message(Recording::from_npy_bytes(
            &npy("<f8", false, (3, 2), &row),
            &o,
        ));
        assert_eq!(field, "file");
        assert_eq!(text, "file: the array's shape (3, 2) of 8-byte values does not match the 16 bytes after the header");
        let (_, text) = message(Recording::from_npy_bytes(
            &npy("<i8", false, (1, 2), &row),
            &o,
        ));
        assert!(text.contains("dtype \"<i8\" is not supported"), "{text}");
        let (field, text) = message(Recording::from_npy_bytes(
            &npy("<f8", false, (1, 2), &row),
            &options("stimulus,response,time"),
        ));
        assert_eq!(field, "columns");
        assert!(
            text.contains("3 column names given for an array of 2 columns"),
            "{text}"
        );
        let huge = npy("<f8", false, (usize::MAX, 3), &row);
        let (field, _) = message(Recording::from_npy_bytes(&huge, &o));
        assert_eq!(field, "file");
        let (_, text) = message(Recording::from_npy_bytes(b"\x93NUMPY\x01", &o));
        assert_eq!(text, "file: the .npy file ends inside its header");
        let (_, text) = message(Recording::from_npy_bytes(b"PK\x03\x04", &o));
        assert!(text.contains("not a NumPy .npy file"), "{text}");
    }
}

/// The fixtures NumPy wrote (`fixtures/make_npy.py`, `np.save`): 24
/// samples at 100 Hz of a square wave of 8 samples, and half of it plus
/// i/1000 as the sway.
#[cfg(test)]
mod numpy_fixtures {
    use super::*;

    fn fixture(name: &str) -> Vec<u8> {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../fixtures/npy")
            .join(name);
        std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    }

    fn square(i: usize) -> f64 {
        if i % 8 < 4 {
            1.0
        } else {
            -1.0
        }
    }

    #[test]
    fn float64_c_order_with_a_time_column() {
        let options = InputOptions {
            columns: Some("time,stimulus,response".into()),
            ..InputOptions::default()
        };
        let recording = Recording::from_npy_bytes(&fixture("trial_f8_c.npy"), &options).unwrap();
        // The rate from the time column i/100 s.
        assert_eq!(recording.sample_rate_hz, 100.0);
        let stimulus: Vec<f64> = (0..24).map(square).collect();
        let response: Vec<f64> = (0..24)
            .map(|i| 0.5 * square(i) + i as f64 / 1000.0)
            .collect();
        assert_eq!(recording.stimulus.clone().map(Vec::from), Some(stimulus));
        assert_eq!(recording.response, response);
    }

    #[test]
    fn float32_fortran_order_is_widened_exactly() {
        let options = InputOptions {
            columns: Some("stimulus,response".into()),
            sample_rate_hz: Some(100.0),
            ..InputOptions::default()
        };
        let recording =
            Recording::from_npy_bytes(&fixture("trial_f4_fortran.npy"), &options).unwrap();
        let response: Vec<f64> = (0..24)
            .map(|i| (0.5 * square(i) + i as f64 / 1000.0) as f32 as f64)
            .collect();
        assert_eq!(
            recording.stimulus.clone().map(Vec::from),
            Some((0..24).map(square).collect())
        );
        assert_eq!(recording.response, response);
    }
}
