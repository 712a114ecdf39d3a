//! The canonical JSON recording read quickly: nearly all of a recording's
//! text is its two number arrays, and serde_json's exact float parser
//! (`float_roundtrip`) is slower on them than `fast_float2`, which is also
//! correctly rounded (Eisel–Lemire with an exact big-decimal fallback), so
//! both give every number the same bits. `fast_float2` reads a number and
//! says where it ends in one pass (2.4× the standard library's
//! `str::parse` after a separate scan, on a recording's numbers); its
//! grammar is wider than JSON's, so what it read is checked against
//! JSON's ([`is_json_number`]).
//!
//! The document's top level is walked here, once: the keys by their text,
//! the values of every other member skipped by serde's own lexer, and the
//! arrays of `stimulus`, `response` and `stimulus_visual` (a second,
//! visual stimulus) parsed where they stand, their end
//! found while parsing (so the 2 × 120 000 numbers of a 2-minute 1 kHz
//! trial are lexed once, not once by serde to find the array's end and
//! again here). The rest of the document, the same text with those
//! arrays replaced by `[]`, is then read by serde as before, which checks
//! everything else (fields, types, repeated keys, nesting, trailing text)
//! exactly as the ordinary path does.
//!
//! This is only the path of a document that is well-formed: on anything it
//! does not accept (a token that is not a plain JSON number, a number out of
//! range, a repeated key, any serde error), [`parse`] gives up and the
//! caller reads the document the ordinary way, which gives the error (with
//! its field and position) exactly as before.

use super::Recording;
use serde::de::IgnoredAny;

/// The recording in `text`, or `None` when the fast path does not accept
/// it (the ordinary path then decides).
pub(super) fn parse(text: &str) -> Option<Recording> {
    let bytes = text.as_bytes();
    // The series found at the top level, with the byte range of each
    // array in `text`, in the order they appear.
    let mut stimulus: Option<Vec<f64>> = None;
    let mut response: Option<Vec<f64>> = None;
    let mut stimulus_visual: Option<Vec<f64>> = None;
    let mut cuts: Vec<(usize, usize)> = Vec::with_capacity(3);
    let mut at = skip_space(bytes, 0);
    if bytes.get(at) != Some(&b'{') {
        return None;
    }
    at = skip_space(bytes, at + 1);
    if bytes.get(at) != Some(&b'}') {
        loop {
            let (key, end) = plain_key(bytes, at)?;
            at = skip_space(bytes, end);
            if bytes.get(at) != Some(&b':') {
                return None;
            }
            at = skip_space(bytes, at + 1);
            let slot = match key {
                b"stimulus" => Some(&mut stimulus),
                b"response" => Some(&mut response),
                b"stimulus_visual" => Some(&mut stimulus_visual),
                _ => None,
            };
            match slot {
                // A repeated series is left to serde, which names it.
                Some(slot) if slot.is_none() && bytes.get(at) == Some(&b'[') => {
                    let (values, end) = numbers(text, at)?;
                    *slot = Some(values);
                    cuts.push((at, end));
                    at = end;
                }
                _ => at = skip_value(text, at)?,
            }
            at = skip_space(bytes, at);
            match bytes.get(at) {
                Some(b',') => at = skip_space(bytes, at + 1),
                Some(b'}') => break,
                _ => return None,
            }
        }
    }
    if cuts.is_empty() {
        return None;
    }
    // The document without the two arrays: everything else, as posted.
    let mut rest =
        String::with_capacity(text.len() - cuts.iter().map(|(a, b)| b - a).sum::<usize>() + 4);
    let mut from = 0;
    for (start, end) in cuts {
        rest.push_str(&text[from..start]);
        rest.push_str("[]");
        from = end;
    }
    rest.push_str(&text[from..]);
    let mut recording: Recording = serde_json::from_str(&rest).ok()?;
    if let Some(values) = stimulus {
        recording.stimulus = Some(values.into());
    }
    if let Some(values) = response {
        recording.response = values.into();
    }
    if let Some(values) = stimulus_visual {
        recording.stimulus_visual = Some(values.into());
    }
    Some(recording)
}

/// The text of the object key starting at `at` and where it ends, when it
/// is a string without escapes (`stimulus` and `response` are compared by
/// their text; a key written with escapes is left to serde, the value
/// skipped here and read there).
fn plain_key(bytes: &[u8], at: usize) -> Option<(&[u8], usize)> {
    if bytes.get(at) != Some(&b'"') {
        return None;
    }
    let mut end = at + 1;
    loop {
        match bytes.get(end)? {
            b'"' => return Some((&bytes[at + 1..end], end + 1)),
            // An escape: the key is not one of the series by its
            // text; its next byte cannot end it.
            b'\\' => end += 2,
            _ => end += 1,
        }
    }
}

/// Where the JSON value starting at `at` ends, by serde's lexer (which
/// allocates nothing for a skipped value).
fn skip_value(text: &str, at: usize) -> Option<usize> {
    let mut values = serde_json::Deserializer::from_str(text.get(at..)?).into_iter::<IgnoredAny>();
    values.next()?.ok()?;
    Some(at + values.byte_offset())
}

/// The JSON array of finite numbers starting at `at` (each by the JSON
/// number grammar, `-? (0 | [1-9][0-9]*) (. [0-9]+)? ([eE] [+-]? [0-9]+)?`)
/// and the position just after its `]`.
fn numbers(text: &str, at: usize) -> Option<(Vec<f64>, usize)> {
    let bytes = text.as_bytes();
    // The first `]` ends the array if it is one of numbers: about 20 bytes
    // per number in shortest round-trip text, so its length bounds the
    // count well enough to allocate once (the excess is given back below).
    let span = text.get(at..)?.find(']')?;
    let mut values = Vec::with_capacity(span / 16 + 1);
    let mut at = skip_space(bytes, at + 1);
    if bytes.get(at) == Some(&b']') {
        return Some((values, at + 1));
    }
    loop {
        let (value, len): (f64, usize) = fast_float2::parse_partial(&bytes[at..]).ok()?;
        if !value.is_finite() || !is_json_number(&bytes[at..at + len]) {
            return None;
        }
        values.push(value);
        at = skip_space(bytes, at + len);
        match bytes.get(at) {
            Some(b',') => at = skip_space(bytes, at + 1),
            Some(b']') => break,
            _ => return None,
        }
    }
    values.shrink_to_fit();
    Some((values, at + 1))
}

fn skip_space(bytes: &[u8], mut at: usize) -> usize {
    while matches!(bytes.get(at), Some(b' ' | b'\t' | b'\n' | b'\r')) {
        at += 1;
    }
    at
}

/// Whether `token`, a number as `fast_float2` reads one (`[+-]? digits*
/// (. digits*)? ([eE] [+-]? digits+)?`, or `inf`, `nan`), is one by JSON's
/// grammar too: `-? (0 | [1-9][0-9]*) (. [0-9]+)? ([eE] [+-]? [0-9]+)?`.
/// What it leaves out are a leading `+`, `inf` and `nan`, no digit before
/// the point, leading zeros, and no digit after the point.
fn is_json_number(token: &[u8]) -> bool {
    let digits = token.strip_prefix(b"-").unwrap_or(token);
    match digits {
        [b'0', next, ..] if next.is_ascii_digit() => return false,
        [first, ..] if first.is_ascii_digit() => {}
        _ => return false,
    }
    match digits.iter().position(|&c| c == b'.') {
        Some(point) => digits.get(point + 1).is_some_and(u8::is_ascii_digit),
        None => true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::RecordingError;

    /// The ordinary serde path, for comparison.
    fn by_serde(text: &str) -> Option<Recording> {
        serde_json::from_str(text).ok()
    }

    #[test]
    fn numbers_get_the_bits_serde_gives_them() {
        // Shortest round-trip texts, long decimals, integers (also beyond
        // u64), exponents, signed zeros, subnormals, the largest finite.
        let tokens = [
            "0",
            "-0",
            "1",
            "-1",
            "0.1",
            "0.30000000000000004",
            "1e-7",
            "1E+3",
            "-2.5e-3",
            "5e-324",
            "2.2250738585072014e-308",
            "1.7976931348623157e308",
            "123456789012345678901234567890",
            "18446744073709551615",
            "-9223372036854775808",
            "3.141592653589793238462643383279",
            "0.000001",
            "1.00000000000000011102230246251565404236316680908203125",
            "7.0e0",
        ];
        let list = tokens.join(" ,\n\t");
        let text = format!(
            r#"{{"sample_rate_hz": 100, "response": [{list}], "stimulus": [ {list} ], "cycle_samples": 4, "label": "x"}}"#
        );
        let fast = parse(&text).expect("the fast path takes it");
        let slow = by_serde(&text).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&fast.response), bits(&slow.response));
        assert_eq!(
            bits(fast.stimulus.as_deref().unwrap()),
            bits(slow.stimulus.as_deref().unwrap())
        );
        assert_eq!(fast.response[1].to_bits(), (-0.0f64).to_bits());
        assert_eq!(fast, slow);
    }

    /// Random finite doubles (every exponent, subnormals included) written
    /// three ways, shortest round-trip, 17 significant digits and 25 (past
    /// what fits a u64 mantissa, so the exact fallback runs), read back to
    /// the bits the standard library's correctly rounded parser gives.
    #[test]
    fn random_numbers_get_the_bits_the_standard_parser_gives() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut tokens = Vec::new();
        while tokens.len() < 30_000 {
            let x = f64::from_bits(rng.random::<u64>());
            if x.is_finite() {
                tokens.push(ryu::Buffer::new().format_finite(x).to_string());
                tokens.push(format!("{x:.16e}"));
                tokens.push(format!("{x:.24e}"));
            }
        }
        let text = format!("[{}]", tokens.join(","));
        let (values, end) = numbers(&text, 0).expect("all are JSON numbers");
        assert_eq!(end, text.len());
        assert_eq!(values.len(), tokens.len());
        for (token, value) in tokens.iter().zip(&values) {
            let expected: f64 = token.parse().unwrap();
            assert_eq!(value.to_bits(), expected.to_bits(), "{token}");
        }
    }

    #[test]
    fn what_serde_would_refuse_is_left_to_it() {
        let ok = r#"{"sample_rate_hz": 1, "response": [1, 2]}"#;
        assert!(parse(ok).is_some());
        for bad in [
            r#"{"sample_rate_hz": 1, "response": [1, 2,]}"#,
            r#"{"sample_rate_hz": 1, "response": [01]}"#,
            r#"{"sample_rate_hz": 1, "response": [1.]}"#,
            r#"{"sample_rate_hz": 1, "response": [.5]}"#,
            r#"{"sample_rate_hz": 1, "response": [+1]}"#,
            r#"{"sample_rate_hz": 1, "response": [1e]}"#,
            r#"{"sample_rate_hz": 1, "response": [NaN]}"#,
            r#"{"sample_rate_hz": 1, "response": [-.5]}"#,
            r#"{"sample_rate_hz": 1, "response": [1.e5]}"#,
            r#"{"sample_rate_hz": 1, "response": [-01]}"#,
            r#"{"sample_rate_hz": 1, "response": [00.5]}"#,
            r#"{"sample_rate_hz": 1, "response": [inf]}"#,
            r#"{"sample_rate_hz": 1, "response": [-infinity]}"#,
            r#"{"sample_rate_hz": 1, "response": [nan]}"#,
            r#"{"sample_rate_hz": 1, "response": [1.5e+]}"#,
            r#"{"sample_rate_hz": 1, "response": [--1]}"#,
            r#"{"sample_rate_hz": 1, "response": [1e999]}"#,
            r#"{"sample_rate_hz": 1, "response": ["1"]}"#,
            r#"{"sample_rate_hz": 1, "response": [null]}"#,
            r#"{"sample_rate_hz": 1, "response": 1}"#,
            r#"{"sample_rate_hz": 1, "response": [1], "response": [2]}"#,
            r#"{"sample_rate_hz": 1, "label": "a", "label": "b", "response": [1]}"#,
            r#"{"sample_rate_hz": 1, "response": [1], "sway": 2}"#,
            r#"{"sample_rate_hz": 1, "response": [1]"#,
            // Cut off inside the array, a member without its comma, text
            // after the object, an unterminated key, a key that is no
            // string, a missing colon.
            r#"{"sample_rate_hz": 1, "response": [1, 2"#,
            r#"{"sample_rate_hz": 1, "response": [1] "label": "x"}"#,
            r#"{"sample_rate_hz": 1, "response": [1]} x"#,
            r#"{"sample_rate_hz": 1, "response": [1]}}"#,
            r#"{"sample_rate_hz": 1, "response": [1], "label"#,
            r#"{"sample_rate_hz": 1, 7: 2, "response": [1]}"#,
            r#"{"sample_rate_hz": 1, "response" [1]}"#,
            // Repeated, once written with an escape.
            r#"{"sample_rate_hz": 1, "response": [1], "respon\u0073e": [2]}"#,
            r#"{"stimulus": [1], "sample_rate_hz": 1, "response": [1], "stimulus": [3]}"#,
            // Nested arrays are not numbers; an array closes too early.
            r#"{"sample_rate_hz": 1, "response": [[1], 2]}"#,
            r#"{"sample_rate_hz": 1, "response": [1]], "label": "x"}"#,
            // Wrong things elsewhere are still serde's to refuse.
            r#"{"sample_rate_hz": "fast", "response": [1]}"#,
            r#"{"sample_rate_hz": 1, "response": [1], "metadata": [1, 2]}"#,
            r#"{"sample_rate_hz": 1, "response": [1], "label": "\x"}"#,
        ] {
            assert!(parse(bad).is_none(), "{bad}");
            // Nothing the fast path refuses is accepted by serde with a
            // different value: either serde refuses it too, or the text is
            // outside the JSON grammar serde accepts.
            if let Some(slow) = by_serde(bad) {
                panic!("serde takes {bad} as {slow:?}");
            }
        }
        // An empty array and a missing stimulus are as serde reads them.
        let empty = r#"{"sample_rate_hz": 1, "response": [ ]}"#;
        assert_eq!(parse(empty), by_serde(empty));
    }

    /// What the top-level walk must get right: series anywhere among the
    /// members, nested arrays and objects elsewhere (even holding a
    /// `response` of their own), keys written with escapes, numbers with
    /// exponents and whitespace everywhere JSON allows it.
    #[test]
    fn the_series_are_found_at_the_top_level_only() {
        let text =
            "\n { \"cycle_starts\" : [ 0 , 4 ] ,\r\n \"response\"\t:\t[ 1.5e2 , -2E-3,\n3 ] ,"
                .to_string()
                + r#" "metadata": {"response": [9, [8, {"stimulus": [7]}]], "note": "] [ \" ,"},"#
                + r#" "label": "a \"response\": [1]", "sample_rate_hz": 1e2, "#
                + r#""stimulus": [4e-1, 5.25, -6], "cycle_samples": 2, "subj\u0065ct": {"m_kg": 70, "h_m": 1, "J_kgm2": 80}} "#;
        let fast = parse(&text).expect("the fast path takes it");
        let slow = by_serde(&text).unwrap();
        assert_eq!(fast, slow);
        assert_eq!(&*fast.response, &[150.0, -0.002, 3.0]);
        assert_eq!(fast.stimulus.as_deref(), Some(&[0.4, 5.25, -6.0][..]));
        assert_eq!(fast.cycle_starts, Some(vec![0, 4]));
        assert_eq!(fast.label.as_deref(), Some(r#"a "response": [1]"#));
        let metadata = fast.metadata.as_ref().unwrap();
        assert_eq!(
            metadata["response"],
            serde_json::json!([9, [8, {"stimulus": [7]}]])
        );
        assert!(fast.subject.is_some());
        // A series written under an escaped key is serde's to read, with
        // the same value.
        let escaped = r#"{"sample_rate_hz": 1, "respon\u0073e": [1, 2e0]}"#;
        assert!(parse(escaped).is_none());
        let read = Recording::parse_json_str(escaped).unwrap();
        assert_eq!(&*read.response, &[1.0, 2.0]);
    }

    /// A malformed document reads as it did before this path existed:
    /// the ordinary reader's error (serde with the field's path), with its
    /// field and position.
    #[test]
    fn malformed_documents_give_the_ordinary_errors() {
        let ordinary = |text: &str| {
            let mut deserializer = serde_json::Deserializer::from_str(text);
            let read: Result<Recording, _> = serde_path_to_error::deserialize(&mut deserializer);
            read.map_err(|e| RecordingError::from_json(e.path().to_string(), e.inner()))
                .map(drop)
                .unwrap_err()
                .to_string()
        };
        for (text, shown) in [
            (
                r#"{"sample_rate_hz": 1, "response": [1, 2,]}"#,
                "response: malformed JSON: trailing comma at line 1 column 41",
            ),
            (
                r#"{"sample_rate_hz": 1, "response": [1, "2"]}"#,
                "response[1]: invalid type: string \"2\", expected f64 at line 1 column 41",
            ),
            (
                r#"{"sample_rate_hz": 1, "response": [1e999]}"#,
                "response[0]: malformed JSON: number out of range at line 1 column 40",
            ),
            (
                r#"{"sample_rate_hz": 1, "response": [1], "response": [2]}"#,
                "recording: duplicate field `response` at line 1 column 49",
            ),
            (
                r#"{"sample_rate_hz": 1, "response": [1] "label": "x"}"#,
                "?: malformed JSON: expected `,` or `}` at line 1 column 39",
            ),
        ] {
            assert!(parse(text).is_none(), "{text}");
            let error = Recording::parse_json_str(text).unwrap_err().to_string();
            assert_eq!(error, ordinary(text), "{text}");
            assert_eq!(error, shown, "{text}");
        }
    }
}
