//! C3D motion-capture files (read by the `c3dio` crate, which applies the
//! C3D standard's analog conversion (raw − OFFSET) × SCALE × GEN_SCALE and
//! the point scale factor): the stimulus or response from an analog channel
//! by label (`stimulus_column`/`response_column`), the platform angle from
//! two platform markers (`platform_markers = "A,B"`), the body sway from hip
//! and shoulder markers through [`crate::recording::markers`].
//!
//! Geometry: `ap_axis` (x, y or z; default x) is the anterior–posterior
//! axis, the vertical is z (y when the AP axis is z). The platform angle is
//! atan(Δvertical / ΔAP) between the two markers (either order gives the
//! same angle; positive when the AP-forward marker is higher). Marker sway
//! uses each marker's AP position minus its mean over the trial.
//!
//! Rate: the analog rate when both signals are analog channels, else the
//! point (frame) rate, with analog channels averaged over the samples of
//! each frame. Invalid points (negative residual) are gaps.

use super::options::{InputOptions, LengthUnit};
use super::table::{Locator, Series, StatedUnits, Table};
use super::{Recording, RecordingError};
use serde::Deserialize;

/// The anterior–posterior axis of a C3D file's marker coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    #[default]
    X,
    Y,
    Z,
}

impl std::str::FromStr for Axis {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "x" => Ok(Axis::X),
            "y" => Ok(Axis::Y),
            "z" => Ok(Axis::Z),
            _ => Err(format!("ap_axis: {s:?} is not allowed; allowed: x, y, z")),
        }
    }
}

impl Axis {
    /// Indices of the AP and the vertical coordinate.
    fn ap_and_vertical(self) -> (usize, usize) {
        match self {
            Axis::X => (0, 2),
            Axis::Y => (1, 2),
            Axis::Z => (2, 1),
        }
    }
}

fn c3d_error(what: impl Into<String>, message: impl Into<String>) -> RecordingError {
    RecordingError::C3d {
        what: what.into(),
        message: message.into(),
    }
}

/// Checks that the frames the header announces fit in the file before the
/// parser allocates for them (2 bytes per value is the smallest storage).
fn check_header(bytes: &[u8]) -> Result<(), RecordingError> {
    if bytes.len() < 512 || bytes[1] != 0x50 {
        return Err(c3d_error(
            "file",
            "no C3D header (the second byte of a C3D file is 0x50)",
        ));
    }
    let fits = |word: fn([u8; 2]) -> u16| {
        let w = |i: usize| header_word(bytes, i, word);
        let (points, analog, first, last, data_block) = (w(2), w(3), w(4), w(5), w(9));
        let frames = (last + 1).saturating_sub(first);
        let needed = data_block.saturating_sub(1) * 512 + frames * (points * 4 + analog) * 2;
        needed <= bytes.len() as u64
    };
    if fits(u16::from_le_bytes) || fits(u16::from_be_bytes) {
        Ok(())
    } else {
        Err(c3d_error(
            "file",
            "the header announces more frames than the file holds (truncated?)",
        ))
    }
}

/// Checks that the analog channels the parameter section declares
/// (`ANALOG:USED`) times the samples per channel per frame (header word 10)
/// are the analog samples per frame the header announces (word 3). The
/// parser allocates frames × samples per channel × channels before it makes
/// this same check, so a file that declares thousands of channels would
/// have it allocate gigabytes first; with the check, the analog grid holds
/// at most the values the data section has room for. Conservative: every
/// `USED` parameter of a group named `ANALOG` counts, the largest decides,
/// and a parameter section that cannot be walked to its end is refused.
fn check_analog_size(bytes: &[u8]) -> Result<(), RecordingError> {
    let refuse = |message: &str| Err(c3d_error("file", message));
    let Some(parameters) = usize::from(bytes[0])
        .checked_sub(1)
        .and_then(|block| bytes.get(block * 512..))
        .filter(|section| section.len() >= 4)
    else {
        return refuse("the header points at no parameter section");
    };
    // Processor type 86 (MIPS) stores integers big-endian; 84 (Intel) and 85
    // (DEC) little-endian (the C3D standard, §2.3).
    let big_endian = parameters[3] == 86;
    let word = |pair: [u8; 2]| {
        if big_endian {
            u16::from_be_bytes(pair)
        } else {
            u16::from_le_bytes(pair)
        }
    };
    let Some(used) = analog_used(parameters, word) else {
        return refuse("its parameter section cannot be read to its end");
    };
    let (per_frame, per_channel) = (header_word(bytes, 3, word), header_word(bytes, 10, word));
    if u64::from(used) * per_channel > per_frame {
        return refuse(&format!(
            "the parameter ANALOG:USED ({used} channels) times the header's {per_channel} samples per channel is more than the {per_frame} analog samples per frame the header announces"
        ));
    }
    Ok(())
}

/// The largest `USED` parameter (read as the parser reads it: one 16-bit
/// integer, as unsigned) of any group named `ANALOG` in the parameter
/// section `section` (its first four bytes the section's header), 0 when
/// there is none; `None` when the records cannot be walked to the last one
/// (C3D standard, §3: each record is a signed name length, a signed group
/// id, the name, a 16-bit offset to the next record from that offset's own
/// position, 0 for the last; a parameter's data follows as its type, its
/// dimensions and its values).
fn analog_used(section: &[u8], word: impl Fn([u8; 2]) -> u16) -> Option<u16> {
    let mut groups: Vec<(u8, String)> = Vec::new();
    let mut used: Vec<(u8, u16)> = Vec::new();
    let mut at = 4usize;
    loop {
        let name_length = usize::from((*section.get(at)? as i8).unsigned_abs());
        if name_length == 0 {
            break;
        }
        let id = *section.get(at + 1)? as i8;
        let name = std::str::from_utf8(section.get(at + 2..at + 2 + name_length)?)
            .unwrap_or("")
            .trim()
            .to_ascii_uppercase();
        let offset_at = at + 2 + name_length;
        let next = usize::from(word([
            *section.get(offset_at)?,
            *section.get(offset_at + 1)?,
        ]));
        if id < 0 {
            groups.push((id.unsigned_abs(), name));
        } else if name == "USED" {
            let kind = *section.get(offset_at + 2)? as i8;
            let dimensions = usize::from(*section.get(offset_at + 3)?);
            let data = offset_at + 4 + dimensions;
            if kind == 2 {
                let value = word([*section.get(data)?, *section.get(data + 1)?]);
                used.push((id.unsigned_abs(), value));
            }
        }
        if next == 0 {
            break;
        }
        at = offset_at + next;
    }
    let analog: Vec<u8> = groups
        .iter()
        .filter(|(_, name)| name == "ANALOG")
        .map(|(id, _)| *id)
        .collect();
    Some(
        used.iter()
            .filter(|(group, _)| analog.contains(group))
            .map(|&(_, value)| value)
            .max()
            .unwrap_or(0),
    )
}

/// The header's 16-bit word `i` (numbered from 1, as the C3D standard
/// numbers them) read with `word`'s byte order; the header is 512 bytes.
fn header_word(bytes: &[u8], i: usize, word: impl Fn([u8; 2]) -> u16) -> u64 {
    u64::from(word([bytes[2 * i - 2], bytes[2 * i - 1]]))
}

fn position(labels: &[String], wanted: &str) -> Option<usize> {
    labels
        .iter()
        .position(|l| l.trim().eq_ignore_ascii_case(wanted.trim()))
}

impl Recording {
    /// Reads a recording from the bytes of a C3D file with `options`.
    pub fn from_c3d_bytes(
        bytes: &[u8],
        options: &InputOptions,
    ) -> Result<Recording, RecordingError> {
        check_header(bytes)?;
        check_analog_size(bytes)?;
        // The parser indexes into the file by its own header; a file that
        // contradicts itself is refused here rather than panicking.
        let parsed = std::panic::catch_unwind(|| {
            c3dio::C3d::from_bytes(bytes).map_err(|e| format!("not a readable C3D file: {e}"))
        })
        .map_err(|_| c3d_error("file", "the file contradicts its own header"))?
        .map_err(|message| c3d_error("file", message))?;
        let analog_labels: Vec<String> = parsed
            .analog
            .labels
            .iter()
            .map(|l| l.trim().to_string())
            .collect();
        let point_labels: Vec<String> = parsed
            .points
            .labels
            .iter()
            .map(|l| l.trim().to_string())
            .collect();
        let (ap, vertical) = options.ap_axis.unwrap_or_default().ap_and_vertical();
        let frames = parsed.points.points.rows();
        let per_frame = usize::from(parsed.analog.samples_per_channel_per_frame).max(1);

        let marker = |label: &str, option: &'static str| -> Result<usize, RecordingError> {
            position(&point_labels, label).ok_or_else(|| RecordingError::MissingColumn {
                option,
                column: label.to_string(),
                available: point_labels.clone(),
            })
        };
        let coordinate = |index: usize, axis: usize| -> Vec<f64> {
            (0..frames)
                .map(|f| match parsed.points.points.get(f, index) {
                    Some(p) if p.residual >= 0.0 => f64::from(p.point[axis]),
                    _ => f64::NAN,
                })
                .collect()
        };
        let analog = |label: &str| position(&analog_labels, label);
        let analog_series = |index: usize, average: bool| -> Result<Vec<f64>, RecordingError> {
            // The labels come from the parameters, the channels from the
            // header: a file may name more channels than it stores.
            let stored = parsed.analog.analog.cols();
            if index >= stored {
                return Err(c3d_error(
                    format!("analog channel {:?}", analog_labels[index]),
                    format!(
                        "labelled as channel {} but the file stores {stored} analog channels",
                        index + 1
                    ),
                ));
            }
            let column: Vec<f64> = parsed.analog.analog.iter_col(index).copied().collect();
            Ok(if average {
                column
                    .chunks(per_frame)
                    .map(|c| c.iter().sum::<f64>() / c.len() as f64)
                    .collect()
            } else {
                column
            })
        };

        // Which signals come from markers.
        let platform_markers = match &options.platform_markers {
            Some(text) => {
                let names: Vec<&str> = text.split(',').map(str::trim).collect();
                if names.len() != 2 || names.iter().any(|n| n.is_empty()) {
                    return Err(c3d_error(
                        "platform_markers",
                        format!("{text:?}: give two marker labels, A,B"),
                    ));
                }
                Some((
                    marker(names[0], "platform_markers")?,
                    marker(names[1], "platform_markers")?,
                ))
            }
            None => None,
        };
        let geometry = options.marker_geometry(None)?;
        let choices = options.columns(geometry.is_some());
        let stimulus_analog = match platform_markers {
            Some(_) => None,
            None => match analog(&choices.stimulus.reference) {
                Some(index) => Some(index),
                None if choices.stimulus.optional => None,
                None => {
                    return Err(RecordingError::MissingColumn {
                        option: "stimulus_column",
                        column: choices.stimulus.reference.clone(),
                        available: analog_labels.clone(),
                    })
                }
            },
        };
        let response_analog = match geometry {
            Some(_) => None,
            None => Some(analog(&choices.response[0].reference).ok_or_else(|| {
                RecordingError::MissingColumn {
                    option: "response_column",
                    column: choices.response[0].reference.clone(),
                    available: analog_labels.clone(),
                }
            })?),
        };
        let all_analog = platform_markers.is_none() && geometry.is_none();
        let rate = if all_analog {
            f64::from(parsed.analog.rate)
        } else {
            f64::from(parsed.points.frame_rate)
        };
        let (what, samples) = if all_analog {
            ("analog sample", frames * per_frame)
        } else {
            ("frame", frames)
        };

        let stimulus = match (platform_markers, stimulus_analog) {
            (Some((a, b)), _) => {
                let (ap_a, ap_b) = (coordinate(a, ap), coordinate(b, ap));
                let (v_a, v_b) = (coordinate(a, vertical), coordinate(b, vertical));
                let unit = options.unit.unwrap_or_default();
                let radians: Vec<f64> = (0..frames)
                    .map(|f| ((v_a[f] - v_b[f]) / (ap_a[f] - ap_b[f])).atan())
                    .collect();
                Some(Series {
                    name: "platform_markers".into(),
                    values: unit.from_radians(&radians),
                })
            }
            (None, Some(index)) => Some(Series {
                name: analog_labels[index].clone(),
                values: analog_series(index, !all_analog)?,
            }),
            (None, None) => None,
        };
        let response = match response_analog {
            Some(index) => vec![Series {
                name: analog_labels[index].clone(),
                values: analog_series(index, !all_analog)?,
            }],
            None => {
                let mut series = Vec::new();
                for (choice, option) in choices
                    .response
                    .iter()
                    .zip(["hip_column", "shoulder_column"])
                {
                    let index = marker(&choice.reference, option)?;
                    let mut values = coordinate(index, ap);
                    let valid: Vec<f64> = values.iter().copied().filter(|v| !v.is_nan()).collect();
                    let mean = valid.iter().sum::<f64>() / valid.len().max(1) as f64;
                    values.iter_mut().for_each(|v| *v -= mean);
                    series.push(Series {
                        name: point_labels[index].clone(),
                        values,
                    });
                }
                series
            }
        };
        if let Some(given) = options.sample_rate_hz {
            if ((given - rate) / rate).abs() > super::table::MAX_RATE_MISMATCH {
                return Err(c3d_error(
                    "sample_rate_hz",
                    format!(
                        "{given} Hz is given, but the file's rate for these signals is {rate} Hz"
                    ),
                ));
            }
        }
        if response.iter().any(|s| s.values.len() != samples) {
            return Err(c3d_error("file", "signals of different lengths"));
        }
        let units: String = parsed.points.units.iter().collect();
        let stated = StatedUnits {
            angle: None,
            time: None,
            marker: match units.trim() {
                "mm" => Some(LengthUnit::Mm),
                "m" => Some(LengthUnit::M),
                _ => None,
            },
        };
        if options.visual_stimulus_column.is_some() {
            return Err(RecordingError::C3d {
                what: "visual_stimulus_column".into(),
                message: "a C3D file is read without a visual stimulus; give it in a CSV, MAT or array file".into(),
            });
        }
        let table = Table {
            time: None,
            stimulus,
            visual: None,
            response,
            stated,
            locator: Locator::Rows {
                what: format!("the {what}s"),
            },
        };
        let options = InputOptions {
            sample_rate_hz: Some(rate),
            ..options.clone()
        };
        table.into_recording(&options)
    }
}
