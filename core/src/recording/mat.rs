//! MATLAB level-5 MAT files (what MATLAB writes by default, v7 with zlib
//! compression, and what scipy.io.savemat writes): numeric arrays, char
//! arrays, cells and structs, read into [`MatValue`]s; and the recording in
//! one: a numeric matrix (samples × columns, picked by 1-based position),
//! equally long numeric vectors (one column per variable, picked by name),
//! or a struct with a numeric `data` matrix, `columnlabels` (cell of strings
//! or char matrix; padding spaces ignored) and an optional `info` struct
//! with the subject's `mass` (kg) and `height` (m), as the Freiburg COMTEST
//! exports are.
//!
//! The crate `matfile` was tried first: it reads numeric arrays only and
//! skips cells and structs, so it cannot read the labelled struct. This
//! reader is small and bounded: every length is checked against the bytes
//! that remain before anything is allocated, a numeric array allocates at
//! most 8 values per byte of its data, compressed elements inflate to at
//! most [`MAX_INFLATED_BYTES`], and nesting is at most [`MAX_DEPTH`] deep.
//! Format: MathWorks, "MAT-File Format" (level 5), ch. 1.

use super::options::{ColumnChoice, InputOptions};
use super::table::{Locator, Series, StatedUnits, Table};
use super::{Recording, RecordingError};
use crate::anthropometrics::{BodySize, Subject};
use std::io::Read;

/// Largest size a compressed element may inflate to (256 MiB: 30 minutes
/// of 16 channels at 1 kHz is 230 MB).
pub const MAX_INFLATED_BYTES: u64 = 256 << 20;

/// Deepest nesting of cells and structs read.
pub const MAX_DEPTH: usize = 8;

const HEADER_BYTES: usize = 128;

// Data types (table 1-1) and array classes (table 1-3).
const MI_INT8: u32 = 1;
const MI_UINT8: u32 = 2;
const MI_INT16: u32 = 3;
const MI_UINT16: u32 = 4;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_SINGLE: u32 = 7;
const MI_DOUBLE: u32 = 9;
const MI_INT64: u32 = 12;
const MI_UINT64: u32 = 13;
const MI_MATRIX: u32 = 14;
const MI_COMPRESSED: u32 = 15;
const MI_UTF8: u32 = 16;
const MI_UTF16: u32 = 17;
const MX_CELL: u8 = 1;
const MX_STRUCT: u8 = 2;
const MX_CHAR: u8 = 4;

/// One MATLAB value as far as a recording needs it.
#[derive(Debug, Clone, PartialEq)]
pub enum MatValue {
    /// Real part of a numeric or logical array, column-major.
    Numeric {
        dims: Vec<usize>,
        data: Vec<f64>,
    },
    /// A char array, one string per row.
    Char(Vec<String>),
    Cell(Vec<MatValue>),
    /// A struct (the first element of a struct array): field names and values.
    Struct(Vec<(String, MatValue)>),
    /// A class this reader does not interpret (sparse, object, function).
    Other(u8),
}

/// The variables of a MAT file, in file order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MatFile {
    pub variables: Vec<(String, MatValue)>,
}

fn mat_error(variable: &str, message: impl Into<String>) -> RecordingError {
    RecordingError::Mat {
        variable: variable.to_string(),
        message: message.into(),
    }
}

/// A little- or big-endian byte cursor over one element's bytes.
struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
    little: bool,
}

impl<'a> Cursor<'a> {
    fn remaining(&self) -> usize {
        self.bytes.len() - self.at
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        if n > self.remaining() {
            return Err(format!(
                "{what}: {n} bytes announced, {} left in the file (truncated?)",
                self.remaining()
            ));
        }
        let slice = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(slice)
    }

    fn u32(&mut self, what: &str) -> Result<u32, String> {
        let b: [u8; 4] = self
            .take(4, what)?
            .try_into()
            .map_err(|_| what.to_string())?;
        Ok(if self.little {
            u32::from_le_bytes(b)
        } else {
            u32::from_be_bytes(b)
        })
    }

    /// One data element's type and bytes (the small format packs up to
    /// four bytes into the tag); the cursor moves past its padding.
    fn element(&mut self, what: &str) -> Result<(u32, &'a [u8]), String> {
        let first = self.u32(what)?;
        if first >> 16 != 0 {
            let (kind, n) = (first & 0xffff, (first >> 16) as usize);
            if n > 4 {
                return Err(format!("{what}: small element of {n} bytes (at most 4)"));
            }
            let data = self.take(4, what)?;
            return Ok((kind, &data[..n]));
        }
        let n = self.u32(what)? as usize;
        let data = self.take(n, what)?;
        // Compressed elements are not padded; all others to 8 bytes.
        if first != MI_COMPRESSED {
            let pad = (8 - n % 8) % 8;
            self.take(pad.min(self.remaining()), what)?;
        }
        Ok((first, data))
    }
}

impl MatFile {
    /// Parses a level-5 MAT file.
    pub fn parse(bytes: &[u8]) -> Result<MatFile, RecordingError> {
        if bytes.len() < HEADER_BYTES {
            return Err(mat_error(
                "file",
                "shorter than the 128-byte MAT header; not a MAT file",
            ));
        }
        if bytes.starts_with(b"\x89HDF") || bytes.get(512..516) == Some(b"\x89HDF") {
            return Err(mat_error(
                "file",
                "a MAT v7.3 (HDF5) file; save it with -v7 (or scipy.io.savemat) instead",
            ));
        }
        let little = match &bytes[126..128] {
            b"IM" => true,
            b"MI" => false,
            _ => {
                return Err(mat_error(
                    "file",
                    "no level-5 MAT header (endian indicator IM/MI missing)",
                ))
            }
        };
        let mut cursor = Cursor {
            bytes,
            at: HEADER_BYTES,
            little,
        };
        let mut file = MatFile::default();
        while cursor.remaining() >= 8 {
            let index = file.variables.len();
            let (kind, data) = cursor
                .element("element")
                .map_err(|m| mat_error(&format!("variable {}", index + 1), m))?;
            let (name, value) = match kind {
                MI_COMPRESSED => {
                    let inflated = inflate(data)
                        .map_err(|m| mat_error(&format!("variable {}", index + 1), m))?;
                    let mut inner = Cursor {
                        bytes: &inflated,
                        at: 0,
                        little,
                    };
                    let (kind, data) = inner
                        .element("compressed element")
                        .map_err(|m| mat_error(&format!("variable {}", index + 1), m))?;
                    if kind != MI_MATRIX {
                        continue;
                    }
                    matrix(data, little, 0)?
                }
                MI_MATRIX => matrix(data, little, 0)?,
                // Other top-level elements (e.g. subsystem data) hold no variable.
                _ => continue,
            };
            file.variables.push((name, value));
        }
        Ok(file)
    }

    fn get(&self, name: &str) -> Option<&MatValue> {
        self.variables
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v)
    }

    fn names(&self) -> Vec<String> {
        self.variables.iter().map(|(n, _)| n.clone()).collect()
    }
}

fn inflate(data: &[u8]) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    flate2::read::ZlibDecoder::new(data)
        .take(MAX_INFLATED_BYTES + 1)
        .read_to_end(&mut out)
        .map_err(|e| format!("compressed data is corrupt: {e}"))?;
    if out.len() as u64 > MAX_INFLATED_BYTES {
        return Err(format!(
            "compressed data inflates to more than {MAX_INFLATED_BYTES} bytes"
        ));
    }
    Ok(out)
}

/// One miMATRIX element's name and value.
fn matrix(data: &[u8], little: bool, depth: usize) -> Result<(String, MatValue), RecordingError> {
    let mut c = Cursor {
        bytes: data,
        at: 0,
        little,
    };
    let fail = |m: String| mat_error("matrix", m);
    if data.is_empty() {
        // An empty cell or field is written as an empty miMATRIX.
        return Ok((
            String::new(),
            MatValue::Numeric {
                dims: vec![0, 0],
                data: Vec::new(),
            },
        ));
    }
    if depth > MAX_DEPTH {
        return Err(mat_error(
            "matrix",
            format!("cells and structs nested more than {MAX_DEPTH} deep"),
        ));
    }
    let (_, flags) = c.element("array flags").map_err(fail)?;
    let flags: [u8; 4] = flags
        .get(..4)
        .and_then(|b| b.try_into().ok())
        .ok_or_else(|| fail("array flags: fewer than 4 bytes".into()))?;
    // The class is the low byte of the first flags word.
    let class = if little { flags[0] } else { flags[3] };
    let (dims_kind, dims_bytes) = c.element("dimensions").map_err(fail)?;
    let dims: Vec<usize> = numbers(dims_kind, dims_bytes, little)
        .map_err(fail)?
        .into_iter()
        .map(|d| if d >= 0.0 { d as usize } else { 0 })
        .collect();
    let (_, name_bytes) = c.element("array name").map_err(fail)?;
    let name = String::from_utf8_lossy(name_bytes).into_owned();
    let at = |m: String| mat_error(&name, m);
    let count = dims
        .iter()
        .try_fold(1usize, |n, &d| n.checked_mul(d))
        .ok_or_else(|| at("dimensions overflow".into()))?;
    let value = match class {
        MX_CELL => {
            let mut items = Vec::new();
            for _ in 0..count {
                let (kind, data) = c.element("cell").map_err(at)?;
                if kind != MI_MATRIX {
                    return Err(at(format!(
                        "cell element of type {kind}, expected a matrix"
                    )));
                }
                items.push(matrix(data, little, depth + 1)?.1);
            }
            MatValue::Cell(items)
        }
        MX_STRUCT => {
            let (kind, len_bytes) = c.element("field name length").map_err(at)?;
            let len = numbers(kind, len_bytes, little)
                .map_err(at)?
                .first()
                .copied()
                .unwrap_or(0.0) as usize;
            let (_, names) = c.element("field names").map_err(at)?;
            if len == 0 || names.len() % len != 0 {
                return Err(at(
                    "field names do not divide into the field name length".into()
                ));
            }
            let field_names: Vec<String> = names
                .chunks(len)
                .map(|n| {
                    let end = n.iter().position(|&b| b == 0).unwrap_or(n.len());
                    String::from_utf8_lossy(&n[..end]).into_owned()
                })
                .collect();
            let mut fields = Vec::with_capacity(field_names.len());
            // Only the first element of a struct array is kept.
            if count >= 1 {
                for field in &field_names {
                    let (kind, data) = c.element(field).map_err(at)?;
                    if kind != MI_MATRIX {
                        return Err(at(format!("field {field}: type {kind}, expected a matrix")));
                    }
                    fields.push((field.clone(), matrix(data, little, depth + 1)?.1));
                }
            }
            MatValue::Struct(fields)
        }
        MX_CHAR => {
            let (kind, bytes) = if count == 0 {
                (MI_UINT16, &[][..])
            } else {
                c.element("characters").map_err(at)?
            };
            let units: Vec<u32> = match kind {
                MI_UTF8 | MI_UINT8 | MI_INT8 => bytes.iter().map(|&b| u32::from(b)).collect(),
                _ => numbers(kind, bytes, little)
                    .map_err(at)?
                    .into_iter()
                    .map(|v| v as u32)
                    .collect(),
            };
            let rows = dims.first().copied().unwrap_or(0);
            // Each row becomes a string: a row count beyond the element's
            // own size is a lie that would allocate without bound.
            if rows > data.len() {
                return Err(at(format!(
                    "char array of {rows} rows in an element of {} bytes",
                    data.len()
                )));
            }
            let cols = units.len().checked_div(rows).unwrap_or(0);
            let strings = (0..rows)
                .map(|i| {
                    (0..cols)
                        .filter_map(|j| units.get(i + j * rows))
                        .map(|&u| char::from_u32(u).unwrap_or('\u{fffd}'))
                        .collect::<String>()
                })
                .collect();
            MatValue::Char(strings)
        }
        6..=15 => {
            let (kind, bytes) = if count == 0 {
                (MI_DOUBLE, &[][..])
            } else {
                c.element("real part").map_err(at)?
            };
            let data = numbers(kind, bytes, little).map_err(at)?;
            if data.len() != count {
                return Err(at(format!(
                    "{} values for dimensions {dims:?} ({count} expected)",
                    data.len()
                )));
            }
            MatValue::Numeric { dims, data }
        }
        other => MatValue::Other(other),
    };
    Ok((name, value))
}

/// The values of a numeric data element, as f64.
fn numbers(kind: u32, bytes: &[u8], little: bool) -> Result<Vec<f64>, String> {
    macro_rules! read {
        ($t:ty) => {{
            const N: usize = std::mem::size_of::<$t>();
            if !bytes.chunks_exact(N).remainder().is_empty() {
                return Err(format!(
                    "{} bytes are not a whole number of values",
                    bytes.len()
                ));
            }
            bytes
                .chunks_exact(N)
                .map(|b| {
                    let a: [u8; N] = b.try_into().unwrap_or([0; N]);
                    (if little {
                        <$t>::from_le_bytes(a)
                    } else {
                        <$t>::from_be_bytes(a)
                    }) as f64
                })
                .collect()
        }};
    }
    Ok(match kind {
        MI_INT8 => read!(i8),
        MI_UINT8 => read!(u8),
        MI_INT16 => read!(i16),
        MI_UINT16 | MI_UTF16 => read!(u16),
        MI_INT32 => read!(i32),
        MI_UINT32 => read!(u32),
        MI_SINGLE => read!(f32),
        MI_DOUBLE => read!(f64),
        MI_INT64 => read!(i64),
        MI_UINT64 => read!(u64),
        other => return Err(format!("data type {other} is not numeric")),
    })
}

/// A numeric matrix as columns (samples down the rows; a matrix with more
/// columns than rows is read transposed, as channels × samples). `Err` when
/// the dimensions the file states do not hold exactly its elements.
fn matrix_columns(
    dims: &[usize],
    data: &[f64],
    channels: Option<usize>,
) -> Result<Vec<Vec<f64>>, String> {
    let rows = dims.first().copied().unwrap_or(0);
    let cols = dims.get(1).copied().unwrap_or(1).max(1);
    if rows.checked_mul(cols) != Some(data.len()) {
        return Err(format!(
            "the matrix is declared {rows} × {cols} but holds {} values",
            data.len()
        ));
    }
    let transposed = match channels {
        Some(k) => k == rows && k != cols,
        None => cols > rows,
    };
    Ok(if transposed {
        (0..rows)
            .map(|i| (0..cols).map(|j| data[i + j * rows]).collect())
            .collect()
    } else {
        data.chunks(rows.max(1)).map(<[f64]>::to_vec).collect()
    })
}

fn labels(value: &MatValue) -> Option<Vec<String>> {
    match value {
        MatValue::Char(rows) => Some(rows.iter().map(|s| s.trim().to_string()).collect()),
        MatValue::Cell(items) => items
            .iter()
            .map(|item| match item {
                MatValue::Char(rows) => Some(rows.concat().trim().to_string()),
                _ => None,
            })
            .collect(),
        _ => None,
    }
}

fn scalar(value: &MatValue) -> Option<f64> {
    match value {
        MatValue::Numeric { data, .. } if data.len() == 1 => Some(data[0]),
        _ => None,
    }
}

/// The subject in a COMTEST-style `info` struct: `mass` (kg) and `height` (m).
fn info_subject(info: &MatValue) -> Option<Subject> {
    let MatValue::Struct(fields) = info else {
        return None;
    };
    let field = |names: &[&str]| {
        fields
            .iter()
            .find(|(n, _)| names.iter().any(|w| n.eq_ignore_ascii_case(w)))
            .and_then(|(_, v)| scalar(v))
    };
    Some(Subject::Size(BodySize {
        mass_kg: field(&["mass", "mass_kg", "weight"])?,
        height_m: field(&["height", "height_m"])?,
    }))
}

impl Recording {
    /// Reads a recording from the bytes of a MAT file with `options`
    /// (`variable`, the column options by label or 1-based position).
    pub fn from_mat_bytes(
        bytes: &[u8],
        options: &InputOptions,
    ) -> Result<Recording, RecordingError> {
        let file = MatFile::parse(bytes)?;
        let (what, headers, columns, subject) = mat_columns(&file, options.variable.as_deref())?;
        let pick = |choice: &ColumnChoice| -> Result<Option<Series>, RecordingError> {
            Ok(choice.resolve(&headers)?.map(|i| Series {
                name: headers[i].clone(),
                values: columns[i].clone(),
            }))
        };
        let markers = options.marker_geometry(None)?.is_some();
        let choices = options.columns(markers);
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
            locator: Locator::Rows { what },
        };
        let mut recording = table.into_recording(options)?;
        recording.subject = subject;
        Ok(recording)
    }
}

type Columns = (String, Vec<String>, Vec<Vec<f64>>, Option<Subject>);

/// The labelled columns of the chosen variable (or of the file's vectors).
fn mat_columns(file: &MatFile, variable: Option<&str>) -> Result<Columns, RecordingError> {
    let names = file.names();
    let name = match variable {
        Some(name) => name.to_string(),
        None if file.variables.len() == 1 => names[0].clone(),
        None => return vectors_as_columns(file),
    };
    let value = file.get(&name).ok_or_else(|| RecordingError::MatVariable {
        variable: name.clone(),
        available: names.clone(),
    })?;
    let what = format!("variable {name}");
    match value {
        MatValue::Numeric { dims, data } => {
            let columns =
                matrix_columns(dims, data, None).map_err(|message| mat_error(&name, message))?;
            let headers = (1..=columns.len()).map(|k| k.to_string()).collect();
            Ok((what, headers, columns, None))
        }
        MatValue::Struct(fields) => {
            let field = |f: &str| fields.iter().find(|(n, _)| n == f).map(|(_, v)| v);
            let Some(MatValue::Numeric { dims, data }) = field("data") else {
                return Err(mat_error(
                    &name,
                    format!(
                        "a struct needs a numeric `data` matrix; fields found: {:?}",
                        fields.iter().map(|(n, _)| n).collect::<Vec<_>>()
                    ),
                ));
            };
            let labels = match field("columnlabels") {
                Some(value) => Some(labels(value).ok_or_else(|| {
                    mat_error(
                        &name,
                        "columnlabels: expected a cell of strings or a char matrix",
                    )
                })?),
                None => None,
            };
            let columns = matrix_columns(dims, data, labels.as_ref().map(Vec::len))
                .map_err(|message| mat_error(&name, format!("data: {message}")))?;
            let headers = match labels {
                Some(labels) if labels.len() == columns.len() => labels,
                Some(labels) => {
                    return Err(mat_error(
                        &name,
                        format!(
                            "columnlabels has {} labels but data has {} columns",
                            labels.len(),
                            columns.len()
                        ),
                    ))
                }
                None => (1..=columns.len()).map(|k| k.to_string()).collect(),
            };
            let subject = field("info").and_then(info_subject);
            Ok((format!("{name}.data"), headers, columns, subject))
        }
        _ => Err(mat_error(
            &name,
            "expected a numeric matrix or a struct with data and columnlabels",
        )),
    }
}

/// Several variables, each a numeric vector of the same length: one column each.
fn vectors_as_columns(file: &MatFile) -> Result<Columns, RecordingError> {
    let mut headers = Vec::new();
    let mut columns = Vec::new();
    for (name, value) in &file.variables {
        match value {
            MatValue::Numeric { dims, data } if dims.iter().filter(|&&d| d > 1).count() <= 1 => {
                headers.push(name.clone());
                columns.push(data.clone());
            }
            _ => {
                return Err(RecordingError::MatVariable {
                    variable: String::new(),
                    available: file.names(),
                })
            }
        }
    }
    if let Some(len) = columns.first().map(Vec::len) {
        if let Some(k) = columns.iter().position(|c| c.len() != len) {
            return Err(mat_error(
                &headers[k],
                format!("has {} values, {} has {len}", columns[k].len(), headers[0]),
            ));
        }
    }
    Ok(("the file's vectors".into(), headers, columns, None))
}
