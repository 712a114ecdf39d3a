//! Body sway from marker kinematics: the preprocessing step of the seed paper
//! ("leg and hip angles were calculated using the potentiometer data and the
//! attachment height of the potentiometers … BS … the angular displacement
//! of the whole body CoM without feet relative to the vertical, calculated
//! using the leg and hip angles and body anthropometrics obtained from Winter
//! et al. (1990)").
//!
//! Geometry (sagittal plane, ankle axis at the origin, x anterior, z up; the
//! platform tilts about the ankle axis, so the ankle does not translate):
//!
//! - The body above the feet is two rigid segments: the legs (both shanks and
//!   thighs, knees locked) pivoting at the ankle, and HAT pivoting at the hip
//!   joint (greater trochanter), Winter's chain that
//!   [`crate::anthropometrics`] uses for m, h and J.
//! - The hip marker is on the legs at `hip_height_m` above the ankle (upright),
//!   the shoulder marker on HAT at `shoulder_height_m`; the markers report
//!   their anterior–posterior displacement in m.
//! - Leg angle θ_L = asin(x_hip / z_hip). The hip joint sits at Winter's
//!   (0.530 − 0.039)·H above the ankle along the legs; trunk-in-space angle
//!   θ_T = asin((x_sh − L_hip·sin θ_L) / (z_sh − L_hip)); hip angle θ_T − θ_L.
//! - The CoM without feet is the mass-weighted mean of the legs' CoM (at
//!   Winter's mean CoM distance of shanks and thighs along the legs) and
//!   HAT's CoM (0.626 of HAT's length above the hip joint); BS = atan2(x_CoM,
//!   z_CoM). Segment fractions come from the same Winter (1990) table as
//!   [`crate::anthropometrics`] (Table 4.1, Fig. 4.1), so the CoM whose angle
//!   is the response is the one whose height h the model is fitted with.
//!
//! The angles are exact (asin, atan2), not small-angle: that costs nothing,
//! is exact for rigid segments at any lean, and turns a marker displacement
//! longer than its lever arm into a precise error instead of a silent NaN.
//! At typical sway (< 5°) the two differ by less than 0.13 %.
//!
//! Body mass cancels from the CoM angle (only mass fractions enter); the
//! subject's height sets the joint and CoM positions.

use crate::anthropometrics::{winter_segments, ANKLE, GREATER_TROCHANTER};
use serde::{Deserialize, Serialize};

/// Which angle becomes the recording's response.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SwayAngle {
    /// Whole-body CoM (without feet) about the ankle: the seed's BS.
    #[default]
    Com,
    /// Leg segment in space.
    Leg,
    /// Trunk (HAT) segment in space.
    Trunk,
}

/// Marker series and their geometry, as the recording JSON's
/// `response_from_markers` object carries them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerSway {
    /// Anterior–posterior displacement of the hip marker from the ankle
    /// vertical, m, one value per sample.
    pub hip_ap_m: Vec<f64>,
    /// Anterior–posterior displacement of the shoulder marker, m.
    pub shoulder_ap_m: Vec<f64>,
    // The geometry's fields, spelled out (not flattened) so that unknown
    // fields are still refused.
    pub hip_height_m: f64,
    pub shoulder_height_m: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_m: Option<f64>,
    #[serde(default)]
    pub angle: SwayAngle,
}

/// Where the markers are and what to compute (in a recording JSON these are
/// fields of `response_from_markers`; in a batch config, of `markers`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerGeometry {
    /// Height of the hip marker above the ankle axis when upright, m.
    pub hip_height_m: f64,
    /// Height of the shoulder marker above the ankle axis when upright, m.
    pub shoulder_height_m: f64,
    /// Body height, m; when left out, the recording's `subject.height_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_m: Option<f64>,
    /// `com` (default), `leg` or `trunk`.
    #[serde(default)]
    pub angle: SwayAngle,
}

/// The segment angles of one sample, in radians.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SegmentAngles {
    pub leg_rad: f64,
    pub trunk_rad: f64,
    /// Trunk relative to the legs (θ_T − θ_L).
    pub hip_rad: f64,
    /// Whole-body CoM without feet about the ankle.
    pub com_rad: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MarkerError {
    #[error("{field}: {value} is not allowed; it must be a finite number of m greater than zero")]
    NotPositive { field: &'static str, value: f64 },
    #[error("shoulder_height_m: {shoulder_height_m} m must lie above the hip joint, which for a body height of {height_m} m is {hip_joint_m} m above the ankle (Winter 1990), and above hip_height_m {hip_height_m} m")]
    ShoulderBelowHip {
        shoulder_height_m: f64,
        hip_height_m: f64,
        hip_joint_m: f64,
        height_m: f64,
    },
    #[error("height_m: missing; give response_from_markers.height_m or the subject as {{\"mass_kg\", \"height_m\"}} (the joint and CoM positions scale with body height)")]
    MissingHeight,
    #[error("shoulder_ap_m: has {shoulder} samples but hip_ap_m has {hip}; the two series must be equally long")]
    LengthMismatch { hip: usize, shoulder: usize },
    #[error("hip_ap_m: is empty; at least one sample is needed")]
    Empty,
    #[error("{series}[{index}]: {value} is not a finite number")]
    NotFinite {
        series: &'static str,
        index: usize,
        value: f64,
    },
    #[error("{series}[{index}]: a displacement of {value} m needs a lever arm of at least that length, but the marker's segment reaches {lever_m} m there; check the marker heights and that the series are in m")]
    BeyondLever {
        series: &'static str,
        index: usize,
        value: f64,
        lever_m: f64,
    },
}

impl crate::error::InputError for MarkerError {
    /// The offending field inside `response_from_markers`.
    fn field(&self) -> std::borrow::Cow<'_, str> {
        match self {
            MarkerError::NotPositive { field, .. } => (*field).into(),
            MarkerError::ShoulderBelowHip { .. } => "shoulder_height_m".into(),
            MarkerError::MissingHeight => "height_m".into(),
            MarkerError::LengthMismatch { .. } => "shoulder_ap_m".into(),
            MarkerError::Empty => "hip_ap_m".into(),
            MarkerError::NotFinite { series, index, .. }
            | MarkerError::BeyondLever { series, index, .. } => format!("{series}[{index}]").into(),
        }
    }
}

/// The Winter chain for one body height, in m.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Chain {
    /// Hip joint above the ankle along the legs.
    hip_joint_m: f64,
    /// Legs' CoM (shanks and thighs together) from the ankle along the legs.
    leg_com_m: f64,
    /// HAT's CoM from the hip joint along the trunk.
    trunk_com_m: f64,
    /// Mass fractions of the legs and of HAT (of total body mass).
    leg_mass: f64,
    trunk_mass: f64,
}

impl Chain {
    fn winter(height_m: f64) -> Chain {
        let [shanks, thighs, hat] = winter_segments();
        let leg_mass = shanks.mass_fraction + thighs.mass_fraction;
        let leg_com = (shanks.mass_fraction * shanks.com_above_ankle
            + thighs.mass_fraction * thighs.com_above_ankle)
            / leg_mass;
        let hip_joint = GREATER_TROCHANTER - ANKLE;
        Chain {
            hip_joint_m: hip_joint * height_m,
            leg_com_m: leg_com * height_m,
            trunk_com_m: (hat.com_above_ankle - hip_joint) * height_m,
            leg_mass,
            trunk_mass: hat.mass_fraction,
        }
    }
}

fn positive(field: &'static str, value: f64) -> Result<f64, MarkerError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(MarkerError::NotPositive { field, value })
    }
}

/// asin(x / lever), or the error naming the sample when |x| > lever.
fn segment_angle(
    series: &'static str,
    index: usize,
    x: f64,
    lever_m: f64,
) -> Result<f64, MarkerError> {
    if !x.is_finite() {
        return Err(MarkerError::NotFinite {
            series,
            index,
            value: x,
        });
    }
    if x.abs() > lever_m {
        return Err(MarkerError::BeyondLever {
            series,
            index,
            value: x,
            lever_m,
        });
    }
    Ok((x / lever_m).asin())
}

impl MarkerGeometry {
    /// The segment angles of every sample; `subject_height_m` is used when
    /// the geometry does not give the body height itself.
    pub fn angles(
        &self,
        hip_ap_m: &[f64],
        shoulder_ap_m: &[f64],
        subject_height_m: Option<f64>,
    ) -> Result<Vec<SegmentAngles>, MarkerError> {
        let height_m = positive(
            "height_m",
            self.height_m
                .or(subject_height_m)
                .ok_or(MarkerError::MissingHeight)?,
        )?;
        let hip_height = positive("hip_height_m", self.hip_height_m)?;
        let shoulder_height = positive("shoulder_height_m", self.shoulder_height_m)?;
        let chain = Chain::winter(height_m);
        if shoulder_height <= chain.hip_joint_m || shoulder_height <= hip_height {
            return Err(MarkerError::ShoulderBelowHip {
                shoulder_height_m: shoulder_height,
                hip_height_m: hip_height,
                hip_joint_m: chain.hip_joint_m,
                height_m,
            });
        }
        if hip_ap_m.len() != shoulder_ap_m.len() {
            return Err(MarkerError::LengthMismatch {
                hip: hip_ap_m.len(),
                shoulder: shoulder_ap_m.len(),
            });
        }
        if hip_ap_m.is_empty() {
            return Err(MarkerError::Empty);
        }
        let trunk_lever = shoulder_height - chain.hip_joint_m;
        let total_mass = chain.leg_mass + chain.trunk_mass;
        hip_ap_m
            .iter()
            .zip(shoulder_ap_m)
            .enumerate()
            .map(|(i, (&x_hip, &x_shoulder))| {
                let leg = segment_angle("hip_ap_m", i, x_hip, hip_height)?;
                if !x_shoulder.is_finite() {
                    return Err(MarkerError::NotFinite {
                        series: "shoulder_ap_m",
                        index: i,
                        value: x_shoulder,
                    });
                }
                let (leg_sin, leg_cos) = leg.sin_cos();
                let trunk = segment_angle(
                    "shoulder_ap_m",
                    i,
                    x_shoulder - chain.hip_joint_m * leg_sin,
                    trunk_lever,
                )?;
                let (trunk_sin, trunk_cos) = trunk.sin_cos();
                let x = chain.leg_mass * chain.leg_com_m * leg_sin
                    + chain.trunk_mass
                        * (chain.hip_joint_m * leg_sin + chain.trunk_com_m * trunk_sin);
                let z = chain.leg_mass * chain.leg_com_m * leg_cos
                    + chain.trunk_mass
                        * (chain.hip_joint_m * leg_cos + chain.trunk_com_m * trunk_cos);
                Ok(SegmentAngles {
                    leg_rad: leg,
                    trunk_rad: trunk,
                    hip_rad: trunk - leg,
                    com_rad: (x / total_mass).atan2(z / total_mass),
                })
            })
            .collect()
    }
}

impl MarkerSway {
    pub fn new(geometry: MarkerGeometry, hip_ap_m: Vec<f64>, shoulder_ap_m: Vec<f64>) -> Self {
        MarkerSway {
            hip_ap_m,
            shoulder_ap_m,
            hip_height_m: geometry.hip_height_m,
            shoulder_height_m: geometry.shoulder_height_m,
            height_m: geometry.height_m,
            angle: geometry.angle,
        }
    }

    pub fn geometry(&self) -> MarkerGeometry {
        MarkerGeometry {
            hip_height_m: self.hip_height_m,
            shoulder_height_m: self.shoulder_height_m,
            height_m: self.height_m,
            angle: self.angle,
        }
    }

    /// The chosen sway angle of every sample, in radians.
    pub fn sway_rad(&self, subject_height_m: Option<f64>) -> Result<Vec<f64>, MarkerError> {
        let geometry = self.geometry();
        let angles = geometry.angles(&self.hip_ap_m, &self.shoulder_ap_m, subject_height_m)?;
        Ok(angles
            .iter()
            .map(|a| match geometry.angle {
                SwayAngle::Com => a.com_rad,
                SwayAngle::Leg => a.leg_rad,
                SwayAngle::Trunk => a.trunk_rad,
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::InputError;

    fn geometry(hip: f64, shoulder: f64, height: f64) -> MarkerGeometry {
        MarkerGeometry {
            hip_height_m: hip,
            shoulder_height_m: shoulder,
            height_m: Some(height),
            angle: SwayAngle::Com,
        }
    }

    #[test]
    fn two_segment_example_by_hand() {
        // H = 2 m: hip joint (0.530 − 0.039)·2 = 0.982 m above the ankle.
        // Legs' CoM: (0.093·0.139482 + 0.2·0.384915)/0.293 · 2 = 0.614026 m
        // along the legs; HAT's CoM 0.626·0.288·2 = 0.360576 m above the hip.
        // Hip marker at the joint displaced 0.491 m: θ_L = asin(0.5) = 30°.
        // Shoulder marker 0.5 m above the joint, at x = 0.491 + 0.5·sin(−10°)
        // = 0.404176 m: θ_T = −10°.
        // x_CoM·0.971 = 0.293·0.614026·0.5 + 0.678·(0.491 − 0.360576·0.173648)
        //             = 0.089955 + 0.678·0.428386 = 0.380400
        // z_CoM·0.971 = 0.293·0.614026·0.866025 + 0.678·(0.850437 + 0.360576·0.984808)
        //             = 0.155806 + 0.678·1.205535 = 0.973159
        // θ_CoM = atan2(0.380401, 0.973159) = 21.3502°.
        let x_shoulder = 0.491 + 0.5 * (-10f64).to_radians().sin();
        let angles = geometry(0.982, 1.482, 2.0)
            .angles(&[0.491, 0.0], &[x_shoulder, 0.0], None)
            .unwrap();
        let a = angles[0];
        assert!((a.leg_rad.to_degrees() - 30.0).abs() < 1e-9);
        assert!((a.trunk_rad.to_degrees() + 10.0).abs() < 1e-9);
        assert!((a.hip_rad.to_degrees() + 40.0).abs() < 1e-9);
        assert!(
            (a.com_rad.to_degrees() - 21.3502).abs() < 1e-3,
            "{}",
            a.com_rad.to_degrees()
        );
        // Upright: every angle is zero.
        assert_eq!(angles[1].com_rad, 0.0);
        assert_eq!(angles[1].trunk_rad, 0.0);
    }

    #[test]
    fn rigid_body_sways_as_one_segment() {
        // With θ_L = θ_T the whole body is one segment: the CoM angle equals it,
        // wherever the markers sit (hip marker below the joint here).
        let theta = 0.03f64;
        let hip_height = 0.9;
        let shoulder_height = 1.45;
        let geometry = geometry(hip_height, shoulder_height, 1.8);
        let angles = geometry
            .angles(
                &[hip_height * theta.sin()],
                &[shoulder_height * theta.sin()],
                None,
            )
            .unwrap();
        assert!((angles[0].leg_rad - theta).abs() < 1e-12);
        assert!((angles[0].trunk_rad - theta).abs() < 1e-12);
        assert!((angles[0].com_rad - theta).abs() < 1e-12);
    }

    #[test]
    fn errors_name_the_field() {
        let g = geometry(0.9, 1.45, 1.8);
        let e = g.angles(&[0.0, 1.2], &[0.0, 0.0], None).unwrap_err();
        assert_eq!(e.field(), "hip_ap_m[1]");
        assert!(e.to_string().contains("0.9 m"), "{e}");
        let e = g.angles(&[0.0], &[0.0, 0.0], None).unwrap_err();
        assert_eq!(e.field(), "shoulder_ap_m");
        let e = g.angles(&[f64::NAN], &[0.0], None).unwrap_err();
        assert_eq!(e.field(), "hip_ap_m[0]");
        let mut no_height = g;
        no_height.height_m = None;
        assert_eq!(
            no_height.angles(&[0.0], &[0.0], None).unwrap_err(),
            MarkerError::MissingHeight
        );
        assert!(no_height.angles(&[0.0], &[0.0], Some(1.8)).is_ok());
        // Shoulder marker below Winter's hip joint (0.491·1.8 = 0.8838 m).
        let low = geometry(0.5, 0.8, 1.8);
        let e = low.angles(&[0.0], &[0.0], None).unwrap_err();
        assert_eq!(e.field(), "shoulder_height_m");
        assert!(e.to_string().contains("0.8838"), "{e}");
    }
}
