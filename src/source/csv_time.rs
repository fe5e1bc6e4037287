//! Parsing the time column of DAQ CSV exports.
//!
//! This file owns the accepted time formats: a number of seconds (or milliseconds when the
//! column header says `[ms]`/`(ms)`), or a calendar date-time `YYYY-MM-DD HH:MM:SS[.fff…]`
//! (also with `T` between date and time and an optional trailing `Z`), read as **UTC** (the
//! exports carry no zone; the importer reports this assumption).

use crate::units::TimestampNs;

/// How a time column's values are read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeFormat {
    /// Seconds (relative or epoch), times this factor to get ns.
    Number { ns_per_unit: i64 },
    /// A calendar date-time in UTC.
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
pub fn parse_time(s: &str, fmt: TimeFormat) -> Option<TimestampNs> {
    let s = s.trim();
    match fmt {
        TimeFormat::Number { ns_per_unit } => {
            let v: f64 = s.parse().ok()?;
            v.is_finite().then(|| TimestampNs((v * ns_per_unit as f64).round() as i64))
        }
        TimeFormat::DateTime => parse_datetime(s),
    }
}

fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// `YYYY-MM-DD[ T]HH:MM:SS[.f…][Z]` as UTC.
pub fn parse_datetime(s: &str) -> Option<TimestampNs> {
    let s = s.strip_suffix('Z').unwrap_or(s);
    let (date, time) = s.split_once([' ', 'T'])?;
    let mut d = date.split('-');
    let (y, mo, da): (i64, i64, i64) =
        (d.next()?.parse().ok()?, d.next()?.parse().ok()?, d.next()?.parse().ok()?);
    if d.next().is_some() || !(1..=12).contains(&mo) || !(1..=31).contains(&da) {
        return None;
    }
    let mut t = time.split(':');
    let (h, mi): (i64, i64) = (t.next()?.parse().ok()?, t.next()?.parse().ok()?);
    let sec_str = t.next()?;
    if t.next().is_some() || h > 23 || mi > 59 {
        return None;
    }
    let (whole, frac) = sec_str.split_once('.').unwrap_or((sec_str, ""));
    let sec: i64 = whole.parse().ok()?;
    if sec > 60 || !frac.chars().all(|c| c.is_ascii_digit()) {
        return None;
    }
    let mut frac_ns = 0i64;
    for (i, c) in frac.chars().take(9).enumerate() {
        frac_ns += i64::from(c as u8 - b'0') * 10i64.pow(8 - i as u32);
    }
    let days = days_from_civil(y, mo, da);
    Some(TimestampNs(((days * 86_400 + h * 3600 + mi * 60 + sec) * 1_000_000_000) + frac_ns))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats() {
        let t = parse_datetime("2022-11-04 08:36:24.897").unwrap();
        assert_eq!(t.to_utc_string(), "2022-11-04T08:36:24.897Z");
        assert_eq!(parse_datetime("1970-01-01T00:00:01Z"), Some(TimestampNs(1_000_000_000)));
        assert_eq!(parse_datetime("2022-13-01 00:00:00"), None);
        assert_eq!(detect_format("Time (-)", "2022-11-04 08:36:24.897"), TimeFormat::DateTime);
        let f = detect_format("t [ms]", "12.5");
        assert_eq!(parse_time("12.5", f), Some(TimestampNs(12_500_000)));
        let f = detect_format("time", "0.01");
        assert_eq!(parse_time("0.01", f), Some(TimestampNs(10_000_000)));
        assert_eq!(parse_time("abc", f), None);
    }
}
