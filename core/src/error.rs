//! The one error contract of the core: every error an input can cause names
//! the field at fault, in the JSON vocabulary of the documents and requests
//! (`cycle_samples`, `subject.mass_kg`, `parameters.Kp`), and says whether the
//! input could not be read at all or was read but cannot be used. Shells map
//! these to their own words: the HTTP service to a status and a problem body,
//! the command line to its flags. No shell type appears here.

use std::borrow::Cow;

/// Whether an input could not be parsed, or parsed but is not usable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// Cannot be parsed at all: JSON or CSV syntax, a truncated document
    /// (HTTP 400).
    Malformed,
    /// Parses, but has wrong types, unknown or missing fields, or values out
    /// of range (HTTP 422).
    Invalid,
}

/// An error caused by an input, as every error type of the core reports it.
pub trait InputError: std::error::Error {
    /// The field at fault, as a path into the request or document
    /// (`response[17]`, `subject.mass_kg`); empty when no single field is.
    fn field(&self) -> Cow<'_, str>;

    /// Malformed or invalid.
    fn kind(&self) -> ErrorKind {
        ErrorKind::Invalid
    }
}

/// The PRTS crate knows no field paths of its own beyond its parameter
/// names, which are the JSON names of [`prts::PrtsSpec`] and of the signal
/// options.
impl InputError for prts::PrtsError {
    fn field(&self) -> Cow<'_, str> {
        Cow::Borrowed(prts::PrtsError::field(self))
    }
}

/// The field a serde error points at, from the path serde_path_to_error
/// tracked (`"."` or empty at the top level) and the error's message.
///
/// serde's path stops at the parent for a missing field, so the missing name
/// (between backticks in the message) is appended; for an unknown field the
/// path already ends at the key, except at the top level, where the key is
/// taken from the message. `None` when nothing names a field.
pub fn serde_field(path: &str, message: &str) -> Option<String> {
    let parent = (path != "." && !path.is_empty()).then_some(path);
    let named = |prefix: &str| {
        message
            .starts_with(prefix)
            .then(|| backticked(message))
            .flatten()
    };
    let missing = named("missing field");
    let unknown = named("unknown field");
    match (parent, missing, unknown) {
        (Some(p), Some(m), _) => Some(format!("{p}.{m}")),
        (Some(p), None, _) => Some(p.to_string()),
        (None, Some(n), _) | (None, None, Some(n)) => Some(n.to_string()),
        (None, None, None) => None,
    }
}

/// Prefixes a field path with its parent member (`subject` + `mass_kg` →
/// `subject.mass_kg`); an empty path is the member itself.
pub fn nested(parent: &str, path: &str) -> String {
    if path.is_empty() || path == "." {
        parent.to_string()
    } else {
        format!("{parent}.{path}")
    }
}

/// The first name between backticks in a serde message such as
/// "missing field `stimulus`".
fn backticked(message: &str) -> Option<&str> {
    let start = message.find('`')? + 1;
    let len = message[start..].find('`')?;
    Some(&message[start..start + len])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serde_paths_become_field_names() {
        assert_eq!(
            serde_field("stimulus[1]", "invalid type: string \"x\", expected f64"),
            Some("stimulus[1]".into())
        );
        assert_eq!(
            serde_field(".", "missing field `sample_rate_hz`"),
            Some("sample_rate_hz".into())
        );
        assert_eq!(
            serde_field("subject", "missing field `height_m`"),
            Some("subject.height_m".into())
        );
        assert_eq!(
            serde_field("subject.mass", "unknown field `mass`, expected one of"),
            Some("subject.mass".into())
        );
        assert_eq!(
            serde_field(".", "unknown field `smaple_rate_hz`, expected `order`"),
            Some("smaple_rate_hz".into())
        );
        assert_eq!(serde_field(".", "expected value"), None);
        assert_eq!(nested("subject", "."), "subject");
        assert_eq!(nested("fixed", "Kp"), "fixed.Kp");
    }

    #[test]
    fn prts_errors_name_their_parameter() {
        let e = prts::PrtsError::UnknownPreset {
            name: "prts80".into(),
        };
        assert_eq!(
            (InputError::field(&e), e.kind()),
            ("preset".into(), ErrorKind::Invalid)
        );
        let e = prts::PrtsError::NotPositive {
            name: "sample_rate_hz",
            value: 0.0,
        };
        assert_eq!(InputError::field(&e), "sample_rate_hz");
        assert_eq!(
            InputError::field(&prts::PrtsError::TooLong { samples: 9, max: 1 }),
            "cycles"
        );
    }
}
