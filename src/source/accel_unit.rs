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
    /// µm/s².
    #[serde(rename = "um/s^2")]
    MicrometrePerSecondSquared,
    /// Gal = cm/s² (the unit of strong-motion networks).
    #[serde(rename = "gal")]
    Gal,
    /// Thousandths of standard gravity.
    #[serde(rename = "mg")]
    MilliG,
}

impl AccelUnit {
    /// Parses a unit; accepts `m/s^2`, `m/s²`, `m/s2`, `m s-2`, `g`, `G`, `mm/s^2`, `mm/s²`,
    /// `um/s^2` (`µm/s^2`, `μm/s²`), `gal` (`Gal`, `cm/s^2`) and `mg` (`mG`).
    /// Surrounding whitespace is ignored. Returns `None` for anything else.
    pub fn parse(s: &str) -> Option<AccelUnit> {
        let t = s.trim();
        match t {
            "m/s^2" | "m/s²" | "m/s2" | "m s-2" | "m*s^-2" => {
                Some(AccelUnit::MetrePerSecondSquared)
            }
            "g" | "G" => Some(AccelUnit::StandardGravity),
            "mm/s^2" | "mm/s²" | "mm/s2" | "mm s-2" => Some(AccelUnit::MillimetrePerSecondSquared),
            "um/s^2" | "um/s²" | "um/s2" | "µm/s^2" | "µm/s²" | "μm/s^2" | "μm/s²" => {
                Some(AccelUnit::MicrometrePerSecondSquared)
            }
            "gal" | "Gal" | "GAL" | "cm/s^2" | "cm/s²" | "cm/s2" => Some(AccelUnit::Gal),
            "mg" | "mG" => Some(AccelUnit::MilliG),
            _ => None,
        }
    }

    /// Every unit, for listings in messages.
    pub const ALL: [AccelUnit; 6] = [
        AccelUnit::StandardGravity,
        AccelUnit::Gal,
        AccelUnit::MilliG,
        AccelUnit::MetrePerSecondSquared,
        AccelUnit::MillimetrePerSecondSquared,
        AccelUnit::MicrometrePerSecondSquared,
    ];

    /// The accepted canonical spellings, for messages: `g, gal, mg, m/s^2, mm/s^2, um/s^2`.
    pub fn names() -> String {
        AccelUnit::ALL.iter().map(|u| u.wire_name()).collect::<Vec<_>>().join(", ")
    }

    /// The canonical wire spelling (`"m/s^2"`, `"g"`, `"mm/s^2"`, `"um/s^2"`, `"gal"`, `"mg"`).
    pub const fn wire_name(self) -> &'static str {
        match self {
            AccelUnit::MetrePerSecondSquared => "m/s^2",
            AccelUnit::StandardGravity => "g",
            AccelUnit::MillimetrePerSecondSquared => "mm/s^2",
            AccelUnit::MicrometrePerSecondSquared => "um/s^2",
            AccelUnit::Gal => "gal",
            AccelUnit::MilliG => "mg",
        }
    }

    /// Multiply a value in this unit by this factor to get m/s².
    pub const fn to_si_factor(self) -> f64 {
        match self {
            AccelUnit::MetrePerSecondSquared => 1.0,
            AccelUnit::StandardGravity => STANDARD_GRAVITY,
            AccelUnit::MillimetrePerSecondSquared => 1e-3,
            AccelUnit::MicrometrePerSecondSquared => 1e-6,
            AccelUnit::Gal => 1e-2,
            AccelUnit::MilliG => 1e-3 * STANDARD_GRAVITY,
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
        assert_eq!(AccelUnit::parse("Gal"), Some(AccelUnit::Gal));
        assert_eq!(AccelUnit::parse("cm/s^2").map(|u| u.to_si_factor()), Some(0.01));
        assert_eq!(AccelUnit::parse("µm/s²"), Some(AccelUnit::MicrometrePerSecondSquared));
        assert!((AccelUnit::MilliG.to_si_factor() - 9.80665e-3).abs() < 1e-18);
        assert_eq!(AccelUnit::names(), "g, gal, mg, m/s^2, mm/s^2, um/s^2");
        for u in AccelUnit::ALL {
            assert_eq!(AccelUnit::parse(u.wire_name()), Some(u));
        }
    }
}
