//! The canonical JSON recording read quickly: nearly all of a recording's
//! text is its two number arrays, and serde_json's exact float parser
//! (`float_roundtrip`) is slower on them than the standard library's
//! `str::parse::<f64>`, which is also correctly rounded (Eisel–Lemire with
//! an exact fallback), so both give every number the same bits. The arrays
//! (and a visual stimulus, when there is one) are taken as raw text and parsed here; everything else goes through
//! serde as before.
//!
//! This is only the path of a document that is well-formed: on anything it
//! does not accept (a token that is not a plain JSON number, a number out of
//! range, a repeated key, any serde error), [`parse`] gives up and the
//! caller reads the document the ordinary way, which gives the error (with
//! its field and position) exactly as before.

use super::Recording;
use serde::de::{Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use serde_json::value::RawValue;
use serde_json::{Map, Value};

/// The document split into its two series, as text, and the rest.
#[derive(Deserialize)]
struct Split<'a> {
    #[serde(borrow, default)]
    stimulus: Option<&'a RawValue>,
    #[serde(borrow, default)]
    response: Option<&'a RawValue>,
    #[serde(borrow, default)]
    stimulus_visual: Option<&'a RawValue>,
    #[serde(flatten)]
    rest: UniqueKeys,
}

/// The other members, a repeated key refused (as the derived
/// deserializer of [`Recording`] refuses a repeated field).
struct UniqueKeys(Map<String, Value>);

impl<'de> Deserialize<'de> for UniqueKeys {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Members;
        impl<'de> Visitor<'de> for Members {
            type Value = UniqueKeys;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut access: A) -> Result<UniqueKeys, A::Error> {
                let mut map = Map::new();
                while let Some((key, value)) = access.next_entry::<String, Value>()? {
                    if map.insert(key, value).is_some() {
                        return Err(serde::de::Error::custom("repeated key"));
                    }
                }
                Ok(UniqueKeys(map))
            }
        }
        deserializer.deserialize_map(Members)
    }
}

/// The recording in `text`, or `None` when the fast path does not accept
/// it (the ordinary path then decides).
pub(super) fn parse(text: &str) -> Option<Recording> {
    let split: Split = serde_json::from_str(text).ok()?;
    let mut recording: Recording = serde_json::from_value(Value::Object(split.rest.0)).ok()?;
    if let Some(raw) = split.stimulus {
        recording.stimulus = Some(numbers(raw.get())?.into());
    }
    if let Some(raw) = split.response {
        recording.response = numbers(raw.get())?.into();
    }
    if let Some(raw) = split.stimulus_visual {
        recording.stimulus_visual = Some(numbers(raw.get())?.into());
    }
    Some(recording)
}

/// A JSON array of finite numbers, each by the JSON number grammar
/// (`-? (0 | [1-9][0-9]*) (. [0-9]+)? ([eE] [+-]? [0-9]+)?`).
fn numbers(text: &str) -> Option<Vec<f64>> {
    let bytes = text.as_bytes();
    let mut at = skip_space(bytes, 0);
    if bytes.get(at) != Some(&b'[') {
        return None;
    }
    // About 20 bytes per number in shortest round-trip text.
    let mut values = Vec::with_capacity(bytes.len() / 16);
    at = skip_space(bytes, at + 1);
    if bytes.get(at) == Some(&b']') {
        return (skip_space(bytes, at + 1) == bytes.len()).then_some(values);
    }
    loop {
        let end = number_end(bytes, at)?;
        // The slice is ASCII digits, signs, '.', 'e': valid UTF-8.
        let value: f64 = text[at..end].parse().ok()?;
        if !value.is_finite() {
            return None;
        }
        values.push(value);
        at = skip_space(bytes, end);
        match bytes.get(at) {
            Some(b',') => at = skip_space(bytes, at + 1),
            Some(b']') => break,
            _ => return None,
        }
    }
    (skip_space(bytes, at + 1) == bytes.len()).then_some(values)
}

fn skip_space(bytes: &[u8], mut at: usize) -> usize {
    while matches!(bytes.get(at), Some(b' ' | b'\t' | b'\n' | b'\r')) {
        at += 1;
    }
    at
}

/// Where the JSON number starting at `at` ends, if one starts there.
fn number_end(bytes: &[u8], mut at: usize) -> Option<usize> {
    let digits = |bytes: &[u8], from: usize| {
        let mut end = from;
        while bytes.get(end).is_some_and(u8::is_ascii_digit) {
            end += 1;
        }
        end
    };
    if bytes.get(at) == Some(&b'-') {
        at += 1;
    }
    match bytes.get(at) {
        Some(b'0') => at += 1,
        Some(b'1'..=b'9') => at = digits(bytes, at),
        _ => return None,
    }
    if bytes.get(at) == Some(&b'.') {
        let end = digits(bytes, at + 1);
        if end == at + 1 {
            return None;
        }
        at = end;
    }
    if matches!(bytes.get(at), Some(b'e' | b'E')) {
        at += 1;
        if matches!(bytes.get(at), Some(b'+' | b'-')) {
            at += 1;
        }
        let end = digits(bytes, at);
        if end == at {
            return None;
        }
        at = end;
    }
    Some(at)
}

#[cfg(test)]
mod tests {
    use super::*;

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
            r#"{"sample_rate_hz": 1, "response": [1e999]}"#,
            r#"{"sample_rate_hz": 1, "response": ["1"]}"#,
            r#"{"sample_rate_hz": 1, "response": [null]}"#,
            r#"{"sample_rate_hz": 1, "response": 1}"#,
            r#"{"sample_rate_hz": 1, "response": [1], "response": [2]}"#,
            r#"{"sample_rate_hz": 1, "label": "a", "label": "b", "response": [1]}"#,
            r#"{"sample_rate_hz": 1, "response": [1], "sway": 2}"#,
            r#"{"sample_rate_hz": 1, "response": [1]"#,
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
}
