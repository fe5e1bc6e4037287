//! Parsing the time column of DAQ CSV exports.
//!
//! This file owns the accepted time formats: a number of seconds (or milliseconds when the
//! column header says `[ms]`/`(ms)`), or a calendar date-time `YYYY-MM-DD HH:MM:SS[.fff…]`
//! (also with `T` between date and time). A date-time with a UTC offset (`Z`, `+08:00`) is
//! read at that offset; one without is read in the time zone given (`--tz`, IANA names, from
//! jiff's bundled time-zone database) or, by default, as UTC, an assumption the importer
//! reports.

use crate::units::TimestampNs;

/// How date-times without a UTC offset are read.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum LocalTime {
    /// As UTC (the default; reported as an assumption).
    #[default]
    Utc,
    /// As local time in this zone (daylight saving time included).
    Zone(jiff::tz::TimeZone),
}

impl LocalTime {
    /// The zone named `name` (IANA, e.g. `Asia/Shanghai`).
    pub fn zone(name: &str) -> Result<LocalTime, String> {
        jiff::tz::TimeZone::get(name).map(LocalTime::Zone).map_err(|e| {
            format!("unknown time zone {name:?} (an IANA name such as Asia/Shanghai): {e}")
        })
    }
}

/// How a time column's values are read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeFormat {
    /// Seconds (relative or epoch), times this factor to get ns.
    Number { ns_per_unit: i64 },
    /// A calendar date-time (with its offset, or in the given zone).
    DateTime,
}

/// Chooses the format from the header and the first value.
pub fn detect_format(header: &str, first_value: &str) -> TimeFormat {
    let h = header.to_ascii_lowercase();
    if first_value.trim().parse::<f64>().is_ok() {
        let ms = h.contains("[ms]") || h.contains("(ms)");
        TimeFormat::Number { ns_per_unit: if ms { 1_000_000 } else { 1_000_000_000 } }
    } else {
        TimeFormat::DateTime
    }
}

/// Parses one value; `None` if it does not match the format.
pub fn parse_time(s: &str, fmt: TimeFormat, local: &LocalTime) -> Option<TimestampNs> {
    let s = s.trim();
    match fmt {
        TimeFormat::Number { ns_per_unit } => {
            let v: f64 = s.parse().ok()?;
            v.is_finite().then(|| TimestampNs((v * ns_per_unit as f64).round() as i64))
        }
        TimeFormat::DateTime => parse_datetime(s, local),
    }
}

/// `YYYY-MM-DD[ T]HH:MM:SS[.f…]`, with an offset (`Z`, `+08:00`) honoured; a value without
/// one is read in `local`.
pub fn parse_datetime(s: &str, local: &LocalTime) -> Option<TimestampNs> {
    let ts = match s.parse::<jiff::Timestamp>() {
        Ok(ts) => ts,
        Err(_) => {
            let dt: jiff::civil::DateTime = s.parse().ok()?;
            match local {
                LocalTime::Utc => jiff::tz::TimeZone::UTC.to_timestamp(dt).ok()?,
                LocalTime::Zone(tz) => tz.to_timestamp(dt).ok()?,
            }
        }
    };
    i64::try_from(ts.as_nanosecond()).ok().map(TimestampNs)
}

/// Whether a date-time value carries its own UTC offset (`Z`, `+08:00`).
pub fn has_offset(s: &str) -> bool {
    s.trim().parse::<jiff::Timestamp>().is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats() {
        let utc = LocalTime::Utc;
        let t = parse_datetime("2022-11-04 08:36:24.897", &utc).unwrap();
        assert_eq!(t.to_utc_string(), "2022-11-04T08:36:24.897Z");
        assert_eq!(parse_datetime("1970-01-01T00:00:01Z", &utc), Some(TimestampNs(1_000_000_000)));
        assert_eq!(parse_datetime("2022-13-01 00:00:00", &utc), None);
        // An offset is honoured whatever the zone; a local time is read in the zone.
        let shanghai = LocalTime::zone("Asia/Shanghai").unwrap();
        let a = parse_datetime("2022-11-04 16:36:24.897+08:00", &utc).unwrap();
        assert_eq!(a, t);
        assert_eq!(parse_datetime("2022-11-04 16:36:24.897", &shanghai), Some(t));
        assert!(has_offset("2022-11-04T16:36:24+08:00") && !has_offset("2022-11-04 16:36:24"));
        // Daylight saving time: 12:00 in Berlin is 11:00 UTC in January, 10:00 UTC in July.
        let berlin = LocalTime::zone("Europe/Berlin").unwrap();
        let jan = parse_datetime("2026-01-15 12:00:00", &berlin).unwrap();
        let jul = parse_datetime("2026-07-15 12:00:00", &berlin).unwrap();
        assert_eq!(jan.to_utc_string(), "2026-01-15T11:00:00.000Z");
        assert_eq!(jul.to_utc_string(), "2026-07-15T10:00:00.000Z");
        assert!(LocalTime::zone("Mars/Olympus").unwrap_err().contains("Mars/Olympus"));
        assert_eq!(detect_format("Time (-)", "2022-11-04 08:36:24.897"), TimeFormat::DateTime);
        let f = detect_format("t [ms]", "12.5");
        assert_eq!(parse_time("12.5", f, &utc), Some(TimestampNs(12_500_000)));
        let f = detect_format("time", "0.01");
        assert_eq!(parse_time("0.01", f, &utc), Some(TimestampNs(10_000_000)));
        assert_eq!(parse_time("abc", f, &utc), None);
    }
}
