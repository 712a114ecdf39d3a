//! A fit report's model FRF (`frf_model`: the fitted model at every
//! measured frequency, thousands of points at 1 kHz) kept as float64 bytes
//! beside the rest of the report instead of as JSON text: 24 bytes a point
//! instead of about 75, which is most of a stored fit. The report reads back
//! byte for byte as it was given: the array is taken out only when writing
//! its values back gives exactly its text, and it goes back in at the same
//! place. The service, which has the points, hands them over apart
//! ([`model_values`]), so that a new fit's points are neither written as
//! text for the store nor read back from it.

use super::{f64_bytes, f64_values, NewFit, StoreError};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use swayid_core::fit::FrfPoint;

/// The key whose array is taken out, as it appears in the report's text.
const KEY: &str = "\"frf_model\":[";

/// One point, in the report's field order.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Point {
    f_hz: f64,
    re: f64,
    im: f64,
}

/// The report with its first `frf_model` array emptied, and that array's
/// values (f_hz, re, im per point, little-endian float64); `None` when
/// there is no such array, or it is empty, or its text is not exactly what
/// its values write (the report is then kept whole).
pub fn split_report(report: &str) -> Option<(String, Vec<u8>)> {
    let start = report.find(KEY)? + KEY.len() - 1;
    // The points hold numbers only, so the first ']' closes the array.
    let end = start + report[start..].find(']')?;
    let text = &report[start..=end];
    let points: Vec<Point> = serde_json::from_str(text).ok()?;
    if points.is_empty() || serde_json::to_string(&points).ok()? != text {
        return None;
    }
    let values: Vec<f64> = points.iter().flat_map(|p| [p.f_hz, p.re, p.im]).collect();
    let rest = format!("{}[]{}", &report[..start], &report[end + 1..]);
    Some((rest, f64_bytes(&values).into_owned()))
}

/// The values [`split_report`] takes out of a report whose `frf_model` is
/// `points` (f_hz, re, im per point), read off the points instead of their
/// text. A report written with its `frf_model` emptied, with these beside
/// it, reads back through [`join_report`] as the report written whole: the
/// points are written back as [`FrfPoint`] writes them.
pub fn model_values(points: &[FrfPoint]) -> Vec<f64> {
    points.iter().flat_map(|p| [p.f_hz, p.re, p.im]).collect()
}

/// What a store keeps of `new`'s report: the text without the model FRF
/// and the points' bytes, or the text whole when it has no points to take
/// out.
pub fn stored_report(new: &NewFit) -> (Cow<'_, str>, Option<Cow<'_, [u8]>>) {
    match &new.frf_model {
        Some(values) => (Cow::Borrowed(new.report.as_str()), Some(f64_bytes(values))),
        None => match split_report(&new.report) {
            Some((rest, model)) => (Cow::Owned(rest), Some(Cow::Owned(model))),
            None => (Cow::Borrowed(new.report.as_str()), None),
        },
    }
}

/// The report as it was given to [`split_report`]: `rest` with the points
/// in `model` written back into its first (empty) `frf_model` array; `rest`
/// itself when there is no `model`.
pub fn join_report(rest: String, model: Option<&[u8]>, id: &str) -> Result<String, StoreError> {
    let Some(model) = model else {
        return Ok(rest);
    };
    let corrupt = |reason: String| StoreError::Corrupt {
        entity: "fit",
        id: id.to_string(),
        reason,
    };
    let values = f64_values(model, "fit", id, "frf_model")?;
    if values.len() % 3 != 0 {
        return Err(corrupt(format!(
            "frf_model holds {} values, not whole points of three",
            values.len()
        )));
    }
    let points: Vec<Point> = values
        .chunks_exact(3)
        .map(|v| Point {
            f_hz: v[0],
            re: v[1],
            im: v[2],
        })
        .collect();
    let text = serde_json::to_string(&points).map_err(|e| corrupt(e.to_string()))?;
    let at = rest
        .find(KEY)
        .map(|i| i + KEY.len() - 1)
        .filter(|&i| rest[i..].starts_with("[]"))
        .ok_or_else(|| corrupt("the report has no empty frf_model array for its points".into()))?;
    Ok(format!("{}{text}{}", &rest[..at], &rest[at + 2..]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_model_frf_leaves_as_bytes_and_comes_back_in_place() {
        let report = r#"{"cost":0.5,"frf_model":[{"f_hz":0.05,"re":-1.25e-7,"im":3.0},{"f_hz":0.15,"re":0.1,"im":-0.0}],"warnings":[]}"#;
        let (rest, model) = split_report(report).unwrap();
        assert_eq!(rest, r#"{"cost":0.5,"frf_model":[],"warnings":[]}"#);
        // Six values of 8 bytes; 0.05 is 0x3FA999999999999A, -0.0 only
        // the sign bit.
        assert_eq!(model.len(), 48);
        assert_eq!(&model[..8], &0x3FA9_9999_9999_999Au64.to_le_bytes());
        assert_eq!(&model[40..], &[0, 0, 0, 0, 0, 0, 0, 0x80]);
        assert_eq!(join_report(rest, Some(&model), "f").unwrap(), report);
    }

    #[test]
    fn extreme_values_come_back_with_their_bits() {
        let report = r#"{"frf_model":[{"f_hz":0.05,"re":0.1,"im":-0.30000000000000004},{"f_hz":0.15,"re":-2.5e-310,"im":1e+300}]}"#;
        let (rest, model) = split_report(report).unwrap();
        assert_eq!(join_report(rest, Some(&model), "f").unwrap(), report);
    }

    #[test]
    fn points_handed_over_apart_read_back_as_the_report_written_whole() {
        #[derive(Serialize)]
        struct Report {
            cost: f64,
            frf_model: Vec<FrfPoint>,
            warnings: Vec<String>,
        }
        let points = vec![
            FrfPoint {
                f_hz: 0.05,
                re: -1.25e-7,
                im: 3.0,
            },
            FrfPoint {
                f_hz: 0.15,
                re: -0.0,
                im: 0.30000000000000004,
            },
            FrfPoint {
                f_hz: 499.95,
                re: -2.5e-310,
                im: 1e300,
            },
        ];
        let mut report = Report {
            cost: 0.5,
            frf_model: points.clone(),
            warnings: vec!["x".into()],
        };
        let whole = serde_json::to_string(&report).unwrap();
        report.frf_model.clear();
        let new = NewFit {
            target: super::super::FitTarget::Frf("f".into()),
            model: "ic".into(),
            request: "{}".into(),
            report: serde_json::to_string(&report).unwrap(),
            frf_model: Some(model_values(&points)),
            created_by_token: None,
        };
        let (rest, model) = stored_report(&new);
        assert_eq!(rest, r#"{"cost":0.5,"frf_model":[],"warnings":["x"]}"#);
        // What the store would have taken out of the whole text itself.
        let (split_rest, split_model) = split_report(&whole).unwrap();
        assert_eq!(rest, split_rest);
        assert_eq!(model.as_deref(), Some(split_model.as_slice()));
        assert_eq!(
            join_report(rest.into_owned(), model.as_deref(), "f").unwrap(),
            whole
        );
    }

    #[test]
    fn a_report_whose_points_do_not_write_back_the_same_is_kept_whole() {
        for report in [
            // Not the shortest text of 0.1, exponents written otherwise
            // than serde_json writes them (it writes 1e-7 and 1e+300),
            // another field, spaces, an empty array, no array at all.
            r#"{"frf_model":[{"f_hz":0.10,"re":1.0,"im":2.0}]}"#,
            r#"{"frf_model":[{"f_hz":1E-7,"re":1.0,"im":2.0}]}"#,
            r#"{"frf_model":[{"f_hz":0.1,"re":1e300,"im":2.0}]}"#,
            r#"{"frf_model":[{"f_hz":0.1,"re":1.0,"im":2.0,"x":1.0}]}"#,
            r#"{"frf_model": [{"f_hz":0.1,"re":1.0,"im":2.0}]}"#,
            r#"{"frf_model":[]}"#,
            r#"{"cost":1.0}"#,
            r#"{"frf_model":[{"f_hz":0.1,"re":1.0,"im":null}]}"#,
        ] {
            assert!(split_report(report).is_none(), "{report}");
        }
        assert_eq!(
            join_report("{\"cost\":1.0}".into(), None, "f").unwrap(),
            "{\"cost\":1.0}"
        );
    }

    #[test]
    fn points_without_their_place_are_corrupt() {
        let model = f64_bytes(&[0.05, 1.0, 2.0]);
        assert!(matches!(
            join_report("{\"cost\":1.0}".into(), Some(&model), "f"),
            Err(StoreError::Corrupt { entity: "fit", .. })
        ));
        assert!(matches!(
            join_report("{\"frf_model\":[]}".into(), Some(&model[..16]), "f"),
            Err(StoreError::Corrupt { entity: "fit", .. })
        ));
    }
}
