//! Angle units at the edges of the system.
//!
//! Everything inside swayid is SI with angles in radians. Labs record and read
//! degrees, so recordings and signals may be given in either; this module is
//! the one place that converts.

use serde::{Deserialize, Serialize};

/// The unit of the angle series in a recording or signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AngleUnit {
    #[default]
    Deg,
    Rad,
}

impl AngleUnit {
    /// Multiply a value in this unit by this factor to get radians.
    pub fn to_radians_factor(self) -> f64 {
        match self {
            AngleUnit::Deg => std::f64::consts::PI / 180.0,
            AngleUnit::Rad => 1.0,
        }
    }

    /// Values in this unit, in radians.
    pub fn to_radians(self, values: &[f64]) -> Vec<f64> {
        let mut radians = values.to_vec();
        self.to_radians_in_place(&mut radians);
        radians
    }

    /// Converts values in this unit to radians where they are (no copy).
    pub fn to_radians_in_place(self, values: &mut [f64]) {
        let k = self.to_radians_factor();
        values.iter_mut().for_each(|v| *v *= k);
    }

    /// Values in radians, in this unit.
    pub fn from_radians(self, values: &[f64]) -> Vec<f64> {
        let k = self.to_radians_factor();
        values.iter().map(|v| v / k).collect()
    }

    /// The symbol used in field names and tables.
    pub fn symbol(self) -> &'static str {
        match self {
            AngleUnit::Deg => "deg",
            AngleUnit::Rad => "rad",
        }
    }
}

/// What a recording's stimulus is: an angle (support-surface or
/// visual-scene tilt, in the recording's angle `unit`) or a torque applied
/// to the joint, in N·m. A torque is never converted: `unit` is then the
/// response's angle unit only, and the FRF is angle over torque in rad/(N·m).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StimulusKind {
    #[default]
    Angle,
    Torque,
}

impl StimulusKind {
    /// The unit of an FRF of a sway angle (rad) over this stimulus.
    pub fn frf_unit(self) -> &'static str {
        match self {
            StimulusKind::Angle => "1",
            StimulusKind::Torque => "rad/(N·m)",
        }
    }

    /// The stimulus is an angle (the default, left out of documents).
    pub fn is_angle(&self) -> bool {
        *self == StimulusKind::Angle
    }

    /// The stimulus series' samples in radians (angle, in `unit`) or as
    /// they are (torque, N·m): the one rule for what `unit` converts.
    pub fn stimulus_to_si_in_place(self, unit: AngleUnit, values: &mut [f64]) {
        if self == StimulusKind::Angle {
            unit.to_radians_in_place(values);
        }
    }
}

impl std::fmt::Display for StimulusKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StimulusKind::Angle => "angle",
            StimulusKind::Torque => "torque",
        })
    }
}

impl std::str::FromStr for StimulusKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "angle" => Ok(StimulusKind::Angle),
            "torque" => Ok(StimulusKind::Torque),
            other => Err(format!(
                "stimulus_kind: {other:?} is not a stimulus kind; allowed: angle, torque"
            )),
        }
    }
}

impl std::str::FromStr for AngleUnit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "deg" | "degree" | "degrees" => Ok(AngleUnit::Deg),
            "rad" | "radian" | "radians" => Ok(AngleUnit::Rad),
            other => Err(format!(
                "unit: {other:?} is not an angle unit; allowed: deg, rad"
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degrees_round_trip_through_radians() {
        let deg = [0.0, 90.0, -180.0, 1.0];
        let rad = AngleUnit::Deg.to_radians(&deg);
        assert!((rad[1] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((rad[2] + std::f64::consts::PI).abs() < 1e-15);
        let back = AngleUnit::Deg.from_radians(&rad);
        for (a, b) in deg.iter().zip(&back) {
            assert!((a - b).abs() < 1e-12);
        }
        assert_eq!("Radians".parse::<AngleUnit>(), Ok(AngleUnit::Rad));
        assert!("grad"
            .parse::<AngleUnit>()
            .unwrap_err()
            .starts_with("unit:"));
    }
}
