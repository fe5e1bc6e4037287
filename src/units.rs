//! The unit-carrying types shared by every stage: timestamps (`TimestampNs`, i64 ns since the
//! Unix epoch) and levels (`Decibel` with its `LevelRef`), the two kinds of number whose
//! mix-ups do not show in the value: a timestamp in another epoch or unit, and a level against
//! another reference (a 20–34 dB mix-up between acceleration references, signal-and-criteria
//! §4). Every time that crosses a module boundary is a `TimestampNs`, and every level that
//! leaves a function carries its reference. Other quantities (frequencies, durations, lengths)
//! are `f64`s with the unit in the name (`_hz`, `_s`, `_m`, `_m_s`). No IO, no clock.

use serde::{Deserialize, Serialize};
use std::fmt;

/// A point in time as nanoseconds since the Unix epoch (UTC). MCAP log times are `u64` ns; we use
/// `i64` so that differences are signed (an out-of-order stamp is a negative delta, not a wrap).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct TimestampNs(pub i64);

impl TimestampNs {
    /// Seconds elapsed from `earlier` to `self` (negative if `self` is earlier).
    pub fn seconds_since(self, earlier: TimestampNs) -> f64 {
        (self.0 - earlier.0) as f64 * 1e-9
    }
    /// This time shifted by `s` seconds (rounded to the nearest nanosecond).
    pub fn add_seconds(self, s: f64) -> TimestampNs {
        TimestampNs(self.0 + (s * 1e9).round() as i64)
    }
    /// RFC 3339-like UTC rendering (`YYYY-MM-DDTHH:MM:SS.mmmZ`) without a date-time crate.
    pub fn to_utc_string(self) -> String {
        let secs = self.0.div_euclid(1_000_000_000);
        let ms = self.0.rem_euclid(1_000_000_000) / 1_000_000;
        let days = secs.div_euclid(86_400);
        let sod = secs.rem_euclid(86_400);
        let (y, m, d) = civil_from_days(days);
        format!(
            "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}.{ms:03}Z",
            sod / 3600,
            (sod / 60) % 60,
            sod % 60
        )
    }
}

/// Howard Hinnant's days-to-civil algorithm (proleptic Gregorian calendar).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (if m <= 2 { y + 1 } else { y }, m, d)
}

/// The reference quantity of a level in decibels. Every stored or published level carries one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LevelRef {
    /// Acceleration, dB re 1e-6 m/s² (GB 10070/10071, JGJ/T 170, ISO 1683). "VAL", "VLz".
    Accel1um,
    /// Velocity, dB re 1e-9 m/s = 1 nm/s (ISO 1683:2015).
    Velocity1nm,
    /// Velocity, VdB re 1 µin/s = 2.54e-8 m/s (US FTA).
    VelocityMicroInch,
}

impl LevelRef {
    /// The reference value in SI units (m/s² or m/s).
    pub const fn reference_si(self) -> f64 {
        match self {
            LevelRef::Accel1um => 1e-6,
            LevelRef::Velocity1nm => 1e-9,
            LevelRef::VelocityMicroInch => 2.54e-8,
        }
    }
    /// Short human label, e.g. `dB re 1e-6 m/s²`.
    pub const fn label(self) -> &'static str {
        match self {
            LevelRef::Accel1um => "dB re 1e-6 m/s²",
            LevelRef::Velocity1nm => "dB re 1e-9 m/s",
            LevelRef::VelocityMicroInch => "VdB re 1 µin/s",
        }
    }
}

/// A level in decibels together with its reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Decibel {
    /// 20·lg(rms / reference), dB.
    pub value: f64,
    /// What 0 dB means.
    pub reference: LevelRef,
}

impl Decibel {
    /// Level of an RMS amplitude (SI units) against `reference`. Zero amplitude gives −∞.
    pub fn from_rms(rms: f64, reference: LevelRef) -> Decibel {
        Decibel { value: 20.0 * (rms / reference.reference_si()).log10(), reference }
    }
    /// The RMS amplitude (SI units) this level stands for.
    pub fn to_rms(self) -> f64 {
        self.reference.reference_si() * 10f64.powf(self.value / 20.0)
    }
}

impl fmt::Display for Decibel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:.1} {}", self.value, self.reference.label())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_rendering() {
        assert_eq!(TimestampNs(0).to_utc_string(), "1970-01-01T00:00:00.000Z");
        // 2023-12-06T12:34:56.789Z
        assert_eq!(
            TimestampNs(1_701_866_096_789_000_000).to_utc_string(),
            "2023-12-06T12:34:56.789Z"
        );
    }

    #[test]
    fn decibel_round_trip_and_references() {
        let d = Decibel::from_rms(1.0, LevelRef::Accel1um);
        assert!((d.value - 120.0).abs() < 1e-12);
        assert!((d.to_rms() - 1.0).abs() < 1e-12);
        // VdB = dB re 1 nm/s − 28.1 dB (signal-and-criteria §4)
        let v = 50e-6;
        let a = Decibel::from_rms(v, LevelRef::Velocity1nm).value;
        let b = Decibel::from_rms(v, LevelRef::VelocityMicroInch).value;
        assert!((a - b - 28.097).abs() < 0.01, "{a} {b}");
    }
}
