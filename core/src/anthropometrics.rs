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

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnthropometricsError {
    #[error("{field}: {value} is not allowed; {allowed}")]
    OutOfRange {
        field: &'static str,
        value: f64,
        allowed: &'static str,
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

fn positive(
    field: &'static str,
    value: f64,
    allowed: &'static str,
) -> Result<f64, AnthropometricsError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(AnthropometricsError::OutOfRange {
            field,
            value,
            allowed,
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
        let mass = positive(
            "mass_kg",
            self.mass_kg,
            "body mass must be a positive number of kg",
        )?;
        let height = positive(
            "height_m",
            self.height_m,
            "height must be a positive number of m",
        )?;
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
    /// Checks that every quantity is a positive finite number.
    pub fn validated(self) -> Result<Body, AnthropometricsError> {
        positive(
            "m_kg",
            self.m_kg,
            "mass without feet must be a positive number of kg",
        )?;
        positive(
            "h_m",
            self.h_m,
            "CoM height above the ankle must be a positive number of m",
        )?;
        positive(
            "J_kgm2",
            self.j_kgm2,
            "moment of inertia must be a positive number of kg·m²",
        )?;
        Ok(self)
    }

    /// The gravitational stiffness m·g·h, N·m/rad: the scale of every
    /// stiffness-like parameter.
    pub fn gravity_stiffness(&self) -> f64 {
        self.m_kg * GRAVITY_M_PER_S2 * self.h_m
    }
}

impl Subject {
    /// The pendulum quantities, derived or checked.
    pub fn body(&self) -> Result<Body, AnthropometricsError> {
        match self {
            Subject::Size(size) => size.body(),
            Subject::Body(body) => body.validated(),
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
        assert!(bad.to_string().starts_with("mass_kg: -1"));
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
}
