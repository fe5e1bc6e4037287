//! Acceleration units as they appear in `AccelBlock.unit` and in CSV column headers.
//!
//! This file owns the list of accepted spellings and the conversion factor to m/s². Standard
//! gravity is 9.80665 m/s² exactly (CGPM 1901).

use serde::Serialize;

/// Standard gravity, m/s² per g.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// An acceleration unit metrovib accepts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum AccelUnit {
    /// m/s² (SI, the internal unit).
    #[serde(rename = "m/s^2")]
    MetrePerSecondSquared,
    /// Multiples of standard gravity.
    #[serde(rename = "g")]
    StandardGravity,
    /// mm/s².
    #[serde(rename = "mm/s^2")]
    MillimetrePerSecondSquared,
}

impl AccelUnit {
    /// Parses a unit; accepts `m/s^2`, `m/s²`, `m/s2`, `m s-2`, `g`, `G`, `mm/s^2`, `mm/s²`.
    /// Surrounding whitespace is ignored. Returns `None` for anything else.
    pub fn parse(s: &str) -> Option<AccelUnit> {
        let t = s.trim();
        match t {
            "m/s^2" | "m/s²" | "m/s2" | "m s-2" | "m*s^-2" => {
                Some(AccelUnit::MetrePerSecondSquared)
            }
            "g" | "G" => Some(AccelUnit::StandardGravity),
            "mm/s^2" | "mm/s²" | "mm/s2" | "mm s-2" => Some(AccelUnit::MillimetrePerSecondSquared),
            _ => None,
        }
    }

    /// The canonical wire spelling (`"m/s^2"`, `"g"`, `"mm/s^2"`).
    pub const fn wire_name(self) -> &'static str {
        match self {
            AccelUnit::MetrePerSecondSquared => "m/s^2",
            AccelUnit::StandardGravity => "g",
            AccelUnit::MillimetrePerSecondSquared => "mm/s^2",
        }
    }

    /// Multiply a value in this unit by this factor to get m/s².
    pub const fn to_si_factor(self) -> f64 {
        match self {
            AccelUnit::MetrePerSecondSquared => 1.0,
            AccelUnit::StandardGravity => STANDARD_GRAVITY,
            AccelUnit::MillimetrePerSecondSquared => 1e-3,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spellings_and_factors() {
        assert_eq!(AccelUnit::parse(" m/s² "), Some(AccelUnit::MetrePerSecondSquared));
        assert_eq!(AccelUnit::parse("g"), Some(AccelUnit::StandardGravity));
        assert_eq!(AccelUnit::parse("mm/s^2"), Some(AccelUnit::MillimetrePerSecondSquared));
        assert_eq!(AccelUnit::parse("ft/s^2"), None);
        assert_eq!(AccelUnit::StandardGravity.to_si_factor(), 9.80665);
        for u in [
            AccelUnit::MetrePerSecondSquared,
            AccelUnit::StandardGravity,
            AccelUnit::MillimetrePerSecondSquared,
        ] {
            assert_eq!(AccelUnit::parse(u.wire_name()), Some(u));
        }
    }
}
