//! The subject's fixed mechanical quantities for the inverted-pendulum model:
//! m (body mass without the feet), h (height of that mass's centre above the
//! ankle axis) and J (its moment of inertia about the ankle axis).
//!
//! They are either given directly or derived from body mass and height with
//! Winter's anthropometric tables (Winter, D. A. (1990). *Biomechanics and
//! Motor Control of Human Movement*, 2nd ed., Wiley; Table 4.1 for segment
//! masses, centre-of-mass locations and radii of gyration, Fig. 4.1 after
//! Drillis & Contini (1966) for segment lengths as fractions of body height),
//! as the seed paper does ("calculated using the method of Winter et al.
//! (1990)").
//!
//! The body above the feet is modelled, as in the seed paper, as one rigid
//! segment chain standing straight: both shanks, both thighs and HAT (head,
//! arms and trunk). Fractions used (M = body mass, H = body height):
//!
//! | segment (per side) | mass / M | proximal → distal end | CoM from proximal | radius of gyration about CoM |
//! |---|---|---|---|---|
//! | leg (shank)        | 0.0465 | knee → ankle                      | 0.433 | 0.302 |
//! | thigh              | 0.100  | greater trochanter → knee         | 0.433 | 0.323 |
//! | HAT (one segment)  | 0.678  | greater trochanter → glenohumeral | 0.626 | 0.496 |
//! | foot (excluded)    | 0.0145 | — | — | — |
//!
//! Joint heights above the floor (Winter Fig. 4.1): ankle 0.039 H, knee
//! 0.285 H, greater trochanter 0.530 H, glenohumeral joint (shoulder) 0.818 H.
//! Segment lengths and CoM radii of gyration scale with those lengths; J is the
//! parallel-axis sum Σ mᵢ (kᵢ² + dᵢ²) with dᵢ the CoM height above the ankle.

use serde::{Deserialize, Serialize};

/// Gravitational acceleration, m/s². 9.81 as in the published lab code, so
/// that m·g·h (the gravitational stiffness) matches it.
pub const GRAVITY_M_PER_S2: f64 = 9.81;

/// The fixed quantities of the inverted pendulum (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Body mass without the feet, kg.
    pub m_kg: f64,
    /// Height of the centre of mass above the ankle axis, m.
    pub h_m: f64,
    /// Moment of inertia about the ankle axis, kg·m².
    #[serde(rename = "J_kgm2")]
    pub j_kgm2: f64,
}

/// Overall body size, from which [`Body`] is derived with Winter's tables.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySize {
    /// Total body mass, kg.
    pub mass_kg: f64,
    /// Standing height, m.
    pub height_m: f64,
}

/// The subject as recordings and requests describe it: either body size
/// (`{mass_kg, height_m}`) or the pendulum quantities directly
/// (`{m_kg, h_m, J_kgm2}`). Read by its keys (not as an untagged enum), so
/// that a misspelt key is named along with the key sets allowed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Subject {
    Size(BodySize),
    Body(Body),
}

/// The two key sets a subject may have, as error messages list them.
pub const SUBJECT_KEY_SETS: &str = r#"{"mass_kg", "height_m"} (body mass in kg, height in m) or {"m_kg", "h_m", "J_kgm2"} (mass without feet in kg, CoM height above the ankle in m, moment of inertia about the ankle in kg·m²)"#;

const SUBJECT_KEYS: [&str; 5] = ["mass_kg", "height_m", "m_kg", "h_m", "J_kgm2"];

impl<'de> Deserialize<'de> for Subject {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_map(SubjectVisitor)
    }
}

struct SubjectVisitor;

impl<'de> serde::de::Visitor<'de> for SubjectVisitor {
    type Value = Subject;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "a subject: {SUBJECT_KEY_SETS}")
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Subject, A::Error> {
        use serde::de::Error;
        let mut values: [Option<f64>; 5] = [None; 5];
        while let Some(key) = map.next_key::<String>()? {
            let Some(slot) = SUBJECT_KEYS.iter().position(|k| *k == key) else {
                return Err(A::Error::custom(format_args!(
                    "unknown key {key:?}; a subject is {SUBJECT_KEY_SETS}"
                )));
            };
            if values[slot].is_some() {
                return Err(A::Error::custom(format_args!("duplicate key {key:?}")));
            }
            values[slot] = Some(map.next_value()?);
        }
        match values {
            [Some(mass_kg), Some(height_m), None, None, None] => {
                Ok(Subject::Size(BodySize { mass_kg, height_m }))
            }
            [None, None, Some(m_kg), Some(h_m), Some(j_kgm2)] => {
                Ok(Subject::Body(Body { m_kg, h_m, j_kgm2 }))
            }
            _ => {
                let given: Vec<&str> = SUBJECT_KEYS
                    .iter()
                    .zip(&values)
                    .filter_map(|(k, v)| v.map(|_| *k))
                    .collect();
                Err(A::Error::custom(format_args!(
                    "the keys {given:?} are not a subject; a subject is {SUBJECT_KEY_SETS}"
                )))
            }
        }
    }
}

/// The human range of one subject quantity, and the unit slips a value
/// outside it most likely comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SubjectBound {
    /// The JSON field (`mass_kg`, …).
    pub field: &'static str,
    pub min: f64,
    pub max: f64,
    /// The SI unit the field is in.
    pub unit: &'static str,
    /// (factor, unit name): a value v outside the range for which v / factor
    /// lies within it was probably given in that unit.
    pub slips: &'static [(f64, &'static str)],
}

/// Body mass, 10–300 kg (a value in g or lb is recognised).
pub const MASS_KG: SubjectBound = SubjectBound {
    field: "mass_kg",
    min: 10.0,
    max: 300.0,
    unit: "kg",
    slips: &[(1000.0, "g"), (2.204_622_621_8, "lb")],
};
/// Standing height, 0.5–2.5 m (cm, mm, ft recognised).
pub const HEIGHT_M: SubjectBound = SubjectBound {
    field: "height_m",
    min: 0.5,
    max: 2.5,
    unit: "m",
    slips: &[(100.0, "cm"), (1000.0, "mm"), (3.280_839_895, "ft")],
};
/// Body mass without the feet, 5–300 kg.
pub const M_KG: SubjectBound = SubjectBound {
    field: "m_kg",
    min: 5.0,
    max: 300.0,
    unit: "kg",
    slips: &[(1000.0, "g"), (2.204_622_621_8, "lb")],
};
/// CoM height above the ankle, 0.2–1.5 m.
pub const H_M: SubjectBound = SubjectBound {
    field: "h_m",
    min: 0.2,
    max: 1.5,
    unit: "m",
    slips: &[(100.0, "cm"), (1000.0, "mm")],
};
/// Moment of inertia about the ankle, 1–500 kg·m².
pub const J_KGM2: SubjectBound = SubjectBound {
    field: "J_kgm2",
    min: 1.0,
    max: 500.0,
    unit: "kg·m²",
    slips: &[(1000.0, "g·m²"), (10_000.0, "kg·cm²")],
};

impl SubjectBound {
    /// The value, or an error saying the range and the likely unit slip.
    pub fn check(&self, value: f64) -> Result<f64, AnthropometricsError> {
        if value.is_finite() && (self.min..=self.max).contains(&value) {
            return Ok(value);
        }
        let slip = self
            .slips
            .iter()
            .find(|(factor, _)| (self.min..=self.max).contains(&(value / factor)))
            .map(|&(_, unit)| unit);
        Err(AnthropometricsError::OutOfRange {
            field: self.field,
            value,
            bound: *self,
            slip,
        })
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnthropometricsError {
    #[error("{field}: {value} {} is outside the human range {} to {} {}{}", bound.unit, bound.min, bound.max, bound.unit, slip.map(|u| format!("; did you give {u}?")).unwrap_or_default())]
    OutOfRange {
        field: &'static str,
        value: f64,
        bound: SubjectBound,
        /// The unit the value was probably given in, if one fits.
        slip: Option<&'static str>,
    },
}

impl crate::error::InputError for AnthropometricsError {
    /// The offending field (`mass_kg`, `height_m`, `m_kg`, `h_m`, `J_kgm2`).
    fn field(&self) -> std::borrow::Cow<'_, str> {
        match self {
            AnthropometricsError::OutOfRange { field, .. } => (*field).into(),
        }
    }
}

/// A positive finite quantity, for pendulums derived or built inside the
/// code (input is checked against the human ranges instead).
fn positive(bound: &SubjectBound, value: f64) -> Result<f64, AnthropometricsError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(AnthropometricsError::OutOfRange {
            field: bound.field,
            value,
            bound: *bound,
            slip: None,
        })
    }
}

/// One segment of the Winter chain: mass fraction of M, and CoM height above
/// the ankle and radius of gyration about the CoM as fractions of H.
pub(crate) struct Segment {
    pub(crate) mass_fraction: f64,
    pub(crate) com_above_ankle: f64,
    gyration_radius: f64,
}

// Joint heights above the floor as fractions of body height (Winter 1990, Fig. 4.1).
pub(crate) const ANKLE: f64 = 0.039;
const KNEE: f64 = 0.285;
pub(crate) const GREATER_TROCHANTER: f64 = 0.530;
const GLENOHUMERAL: f64 = 0.818;

/// Both shanks, both thighs, HAT, in that order (the legs first: the marker
/// geometry treats the first two as one rigid leg segment).
pub(crate) fn winter_segments() -> [Segment; 3] {
    let shank = KNEE - ANKLE;
    let thigh = GREATER_TROCHANTER - KNEE;
    let hat = GLENOHUMERAL - GREATER_TROCHANTER;
    [
        // Both shanks; CoM 0.433 of the length below the knee (Winter Table 4.1, "leg").
        Segment {
            mass_fraction: 2.0 * 0.0465,
            com_above_ankle: KNEE - 0.433 * shank - ANKLE,
            gyration_radius: 0.302 * shank,
        },
        // Both thighs; CoM 0.433 of the length below the greater trochanter.
        Segment {
            mass_fraction: 2.0 * 0.100,
            com_above_ankle: GREATER_TROCHANTER - 0.433 * thigh - ANKLE,
            gyration_radius: 0.323 * thigh,
        },
        // HAT; CoM 0.626 of the length above the greater trochanter.
        Segment {
            mass_fraction: 0.678,
            com_above_ankle: GREATER_TROCHANTER + 0.626 * hat - ANKLE,
            gyration_radius: 0.496 * hat,
        },
    ]
}

impl BodySize {
    /// m, h and J from Winter's (1990) tables (see the module documentation).
    pub fn body(&self) -> Result<Body, AnthropometricsError> {
        let mass = MASS_KG.check(self.mass_kg)?;
        let height = HEIGHT_M.check(self.height_m)?;
        let segments = winter_segments();
        let mass_fraction: f64 = segments.iter().map(|s| s.mass_fraction).sum();
        let first_moment: f64 = segments
            .iter()
            .map(|s| s.mass_fraction * s.com_above_ankle)
            .sum();
        let second_moment: f64 = segments
            .iter()
            .map(|s| s.mass_fraction * (s.com_above_ankle.powi(2) + s.gyration_radius.powi(2)))
            .sum();
        Ok(Body {
            m_kg: mass * mass_fraction,
            h_m: height * first_moment / mass_fraction,
            j_kgm2: mass * height * height * second_moment,
        })
    }
}

impl Body {
    /// Checks that every quantity is a positive finite number (a pendulum
    /// derived from a body size in range may lie slightly outside the ranges
    /// for given pendulums, e.g. J of 300 kg at 2.5 m is 661 kg·m²).
    pub fn validated(self) -> Result<Body, AnthropometricsError> {
        positive(&M_KG, self.m_kg)?;
        positive(&H_M, self.h_m)?;
        positive(&J_KGM2, self.j_kgm2)?;
        Ok(self)
    }

    /// Checks given pendulum quantities against their human ranges.
    pub fn within_bounds(self) -> Result<Body, AnthropometricsError> {
        M_KG.check(self.m_kg)?;
        H_M.check(self.h_m)?;
        J_KGM2.check(self.j_kgm2)?;
        Ok(self)
    }

    /// The gravitational stiffness m·g·h, N·m/rad: the scale of every
    /// stiffness-like parameter.
    pub fn gravity_stiffness(&self) -> f64 {
        self.m_kg * GRAVITY_M_PER_S2 * self.h_m
    }
}

impl Subject {
    /// The pendulum quantities, derived or checked, each in its human range
    /// ([`MASS_KG`], [`HEIGHT_M`], [`M_KG`], [`H_M`], [`J_KGM2`]).
    pub fn body(&self) -> Result<Body, AnthropometricsError> {
        match self {
            Subject::Size(size) => size.body(),
            Subject::Body(body) => body.within_bounds(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    #[test]
    fn winter_example_by_hand() {
        // M = 75 kg, H = 1.8 m, computed by hand from the table:
        // lengths (×H): shank 0.246, thigh 0.245, HAT 0.288.
        // CoM above ankle (×H): shanks 0.285 − 0.433·0.246 − 0.039 = 0.139482,
        //   thighs 0.530 − 0.433·0.245 − 0.039 = 0.384915,
        //   HAT 0.530 + 0.626·0.288 − 0.039 = 0.671288.
        // m = 0.971·75 = 72.825 kg.
        // h = (0.093·0.139482 + 0.2·0.384915 + 0.678·0.671288)/0.971 · 1.8
        //   = 0.54508809/0.971 · 1.8 = 1.0104620 m.
        // J = 75·1.8²·[0.093(0.139482² + (0.302·0.246)²) + 0.2(0.384915² + (0.323·0.245)²)
        //   + 0.678(0.671288² + (0.496·0.288)²)] = 85.673896 kg·m².
        let body = BodySize {
            mass_kg: 75.0,
            height_m: 1.8,
        }
        .body()
        .unwrap();
        assert!((body.m_kg - 72.825).abs() < 1e-9);
        assert!((body.h_m - 1.010462).abs() < 1e-6);
        assert!((body.j_kgm2 - 85.673896).abs() < 1e-5);
    }

    #[test]
    fn subject_json_shapes() {
        let size: Subject = serde_json::from_str(r#"{"mass_kg": 75, "height_m": 1.8}"#).unwrap();
        assert_eq!(
            size,
            Subject::Size(BodySize {
                mass_kg: 75.0,
                height_m: 1.8
            })
        );
        let direct: Subject =
            serde_json::from_str(r#"{"m_kg": 75, "h_m": 0.83, "J_kgm2": 66}"#).unwrap();
        let body = direct.body().unwrap();
        assert_eq!((body.m_kg, body.h_m, body.j_kgm2), (75.0, 0.83, 66.0));
        assert!((body.gravity_stiffness() - 610.6725).abs() < 1e-9);
        assert!(serde_json::from_str::<Subject>(r#"{"mass_kg": 75}"#).is_err());
        let bad = Subject::Size(BodySize {
            mass_kg: -1.0,
            height_m: 1.8,
        })
        .body()
        .unwrap_err();
        assert_eq!(
            bad.to_string(),
            "mass_kg: -1 kg is outside the human range 10 to 300 kg"
        );
        use crate::error::{ErrorKind, InputError};
        assert_eq!(
            (bad.field(), bad.kind()),
            ("mass_kg".into(), ErrorKind::Invalid)
        );
    }

    #[test]
    fn subject_keys_are_named_when_wrong() {
        let message = |json: &str| {
            serde_json::from_str::<Subject>(json)
                .unwrap_err()
                .to_string()
        };
        let misspelt = message(r#"{"mass": 75}"#);
        assert!(
            misspelt.starts_with(&format!(
                "unknown key \"mass\"; a subject is {SUBJECT_KEY_SETS}"
            )),
            "{misspelt}"
        );
        let partial = message(r#"{"mass_kg": 75}"#);
        assert!(
            partial.starts_with(r#"the keys ["mass_kg"] are not a subject"#),
            "{partial}"
        );
        let mixed = message(r#"{"mass_kg": 75, "height_m": 1.8, "m_kg": 70}"#);
        assert!(
            mixed.starts_with(r#"the keys ["mass_kg", "height_m", "m_kg"] are not a subject"#),
            "{mixed}"
        );
        let twice = message(r#"{"mass_kg": 75, "mass_kg": 76, "height_m": 1.8}"#);
        assert!(twice.starts_with(r#"duplicate key "mass_kg""#), "{twice}");
        let typed = message(r#"{"mass_kg": "heavy", "height_m": 1.8}"#);
        assert!(typed.starts_with("invalid type: string"), "{typed}");
        // A batch config writes the subject as a TOML inline table.
        let toml: Subject =
            toml::from_str::<BTreeMap<String, Subject>>("s = { mass_kg = 75, height_m = 1.8 }")
                .unwrap()["s"];
        assert_eq!(
            toml,
            Subject::Size(BodySize {
                mass_kg: 75.0,
                height_m: 1.8
            })
        );
    }

    #[test]
    fn out_of_range_sizes_name_the_likely_unit() {
        use crate::error::InputError;
        let size = |mass_kg, height_m| Subject::Size(BodySize { mass_kg, height_m }).body();
        let body = |m_kg, h_m, j_kgm2| Subject::Body(Body { m_kg, h_m, j_kgm2 }).body();
        let message = |r: Result<Body, AnthropometricsError>| r.unwrap_err().to_string();
        assert_eq!(
            message(size(75.0, 175.0)),
            "height_m: 175 m is outside the human range 0.5 to 2.5 m; did you give cm?"
        );
        assert!(message(size(75.0, 1750.0)).ends_with("did you give mm?"));
        assert!(message(size(75_000.0, 1.8)).ends_with("did you give g?"));
        assert!(message(size(1e308, 1.8)).ends_with("10 to 300 kg"));
        assert!(message(size(f64::NAN, 1.8)).starts_with("mass_kg: NaN kg"));
        assert!(message(body(72.0, 101.0, 85.0)).ends_with("did you give cm?"));
        assert!(message(body(72.0, 1.0, 600.0)).starts_with("J_kgm2: 600 kg·m² is outside"));
        // The ends of each range are in it.
        assert!(size(10.0, 0.5).is_ok() && size(300.0, 2.5).is_ok());
        assert!(body(5.0, 0.2, 1.0).is_ok() && body(300.0, 1.5, 500.0).is_ok());
        assert_eq!(size(9.99, 1.8).unwrap_err().field(), "mass_kg");
        assert_eq!(body(72.0, 1.0, 0.5).unwrap_err().field(), "J_kgm2");
    }
}
