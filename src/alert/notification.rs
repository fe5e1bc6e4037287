//! What the alert engine emits: one [`Notification`] per alert state change, with its
//! [`Severity`] and [`AlertStatus`]. The engine owns the type; every sink in `sink` delivers it
//! as it is, and the SQLite outbox stores it, so its serde form is the alert document of the
//! zenoh sink and the `/api/alerts` answers.

use super::health::HealthCondition;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;

/// How severe an alert is. Ordered: `Warning < Alarm`; `Health` is a system-health alert.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Severity {
    /// Level above `limit − margin` (an early warning).
    Warning,
    /// Level above the limit.
    Alarm,
    /// A system-health condition (sensor offline, gaps, clipping, disk, lag …).
    Health,
}

impl Severity {
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Warning => "warning",
            Severity::Alarm => "alarm",
            Severity::Health => "health",
        }
    }
}

/// The state an alert changed to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AlertStatus {
    Raised,
    Cleared,
}

/// What an alert is about. Written as one name: the criterion id (`vc-d`, `gb10070-…`), the
/// health condition (`offline`, `gap`, …) or `calibration_drift` / `calibration_misfit`. No
/// criterion of the catalogue has one of the other names (a test checks it), so a name reads
/// back as what was written.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(into = "String", from = "String")]
pub enum AlertSubject {
    /// A criterion of the catalogue, by id.
    Criterion(String),
    /// A system-health condition.
    Health(HealthCondition),
    /// The recovered irregularity of a band drifted (calibration, per band).
    CalibrationDrift,
    /// The calibrated model's misfit rose.
    CalibrationMisfit,
}

impl AlertSubject {
    /// Reads a name written by [`AlertSubject`]'s `Display`: a health condition or calibration
    /// name, else a criterion id.
    pub fn from_name(name: &str) -> AlertSubject {
        match name {
            "calibration_drift" => AlertSubject::CalibrationDrift,
            "calibration_misfit" => AlertSubject::CalibrationMisfit,
            other => match HealthCondition::from_name(other) {
                Some(c) => AlertSubject::Health(c),
                None => AlertSubject::Criterion(other.to_string()),
            },
        }
    }
}

impl AlertSubject {
    /// The name it is written as.
    pub fn name(&self) -> &str {
        match self {
            AlertSubject::Criterion(id) => id,
            AlertSubject::Health(c) => c.as_str(),
            AlertSubject::CalibrationDrift => "calibration_drift",
            AlertSubject::CalibrationMisfit => "calibration_misfit",
        }
    }
}

impl fmt::Display for AlertSubject {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl From<AlertSubject> for String {
    fn from(s: AlertSubject) -> String {
        s.to_string()
    }
}

impl From<String> for AlertSubject {
    fn from(s: String) -> AlertSubject {
        AlertSubject::from_name(&s)
    }
}

impl PartialEq<&str> for AlertSubject {
    fn eq(&self, other: &&str) -> bool {
        self.name() == *other
    }
}

/// One alert state change, as delivered to every sink.
///
/// `key` identifies the alert (site/sensor/criterion/band/severity): a `Raised` and its later
/// `Cleared` share it, so transports can pair them (Alertmanager: same label set; SQLite: same
/// row). `seq` increases by one per notification over the daemon's life (persisted across
/// restarts), so sinks can detect duplicates after a crash.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Notification {
    pub seq: u64,
    /// Stable identity of the alert, e.g. `tianjin-line3/p36/vc-d/8Hz/interval/alarm` (site,
    /// sensor, criterion, band, basis, severity) or `tianjin-line3/p36/health/gap`.
    pub key: String,
    pub site: String,
    pub sensor: String,
    /// What the alert is about: a criterion, a health condition or the calibration; written
    /// as its name (`vc-d`, `offline`, `calibration_drift`).
    pub criterion: AlertSubject,
    /// Nominal 1/3-octave band (`"8"` Hz) where the rule is per band; `None` otherwise.
    pub band: Option<String>,
    pub severity: Severity,
    pub status: AlertStatus,
    /// The value that triggered the change and its limit, in `unit`.
    pub value: f64,
    pub limit: f64,
    pub unit: String,
    /// One-line human summary, and a longer description.
    pub summary: String,
    pub description: String,
    /// When the alert was raised (ns since the Unix epoch, data time).
    pub starts_at_ns: i64,
    /// When it cleared (`Some` only for `Cleared`).
    pub ends_at_ns: Option<i64>,
    /// Extra labels (sorted, so every transport's output is deterministic).
    pub labels: BTreeMap<String, String>,
}

/// What an alert is, whatever its severity: site, sensor, subject, band and basis.
type Identity<'a> = (&'a str, &'a str, &'a AlertSubject, Option<&'a str>, Option<&'a str>);

fn identity(n: &Notification) -> Identity<'_> {
    (
        n.site.as_str(),
        n.sensor.as_str(),
        &n.criterion,
        n.band.as_deref(),
        n.labels.get("basis").map(String::as_str),
    )
}

/// The active alerts with each alert shown once: a warning and an alarm of the same sensor,
/// subject, band and basis collapse to the one of highest severity (the alarm). Order: as in
/// `active`, at the first position of each alert.
pub fn strongest(active: &[Notification]) -> Vec<&Notification> {
    let mut out: Vec<&Notification> = Vec::new();
    for n in active {
        match out.iter_mut().find(|o| identity(o) == identity(n)) {
            Some(o) if n.severity > o.severity => *o = n,
            Some(_) => {}
            None => out.push(n),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn active(sensor: &str, band: &str, severity: Severity) -> Notification {
        Notification {
            seq: 0,
            key: format!("s/{sensor}/vc-d/{band}Hz/interval/{}", severity.as_str()),
            site: "s".into(),
            sensor: sensor.into(),
            criterion: AlertSubject::Criterion("vc-d".into()),
            band: Some(band.into()),
            severity,
            status: AlertStatus::Raised,
            value: 1.0,
            limit: 1.0,
            unit: "m/s".into(),
            summary: String::new(),
            description: String::new(),
            starts_at_ns: 0,
            ends_at_ns: None,
            labels: [("basis".to_string(), "interval".to_string())].into_iter().collect(),
        }
    }

    #[test]
    fn an_alert_shows_once_at_its_highest_severity() {
        use Severity::*;
        let a = [
            active("p1", "8", Warning),
            active("p2", "8", Warning),
            active("p1", "8", Alarm),
            active("p1", "10", Warning),
        ];
        let s = strongest(&a);
        let got: Vec<(&str, &str, Severity)> =
            s.iter().map(|n| (n.sensor.as_str(), n.band.as_deref().unwrap(), n.severity)).collect();
        assert_eq!(got, vec![("p1", "8", Alarm), ("p2", "8", Warning), ("p1", "10", Warning)]);
        // Another basis is another alert.
        let mut ev = active("p1", "8", Warning);
        ev.labels.insert("basis".into(), "event".into());
        assert_eq!(strongest(&[a[2].clone(), ev]).len(), 2);
    }

    #[test]
    fn subjects_round_trip_through_their_names() {
        for s in [
            AlertSubject::Criterion("vc-d".into()),
            AlertSubject::Criterion("gb10070-residential-day".into()),
            AlertSubject::Health(HealthCondition::NonFinite),
            AlertSubject::Health(HealthCondition::Offline),
            AlertSubject::CalibrationDrift,
            AlertSubject::CalibrationMisfit,
        ] {
            let js = serde_json::to_string(&s).unwrap();
            assert_eq!(js, format!("\"{s}\""));
            assert_eq!(serde_json::from_str::<AlertSubject>(&js).unwrap(), s);
        }
        for c in crate::criteria::catalog() {
            assert_eq!(AlertSubject::from_name(&c.id), AlertSubject::Criterion(c.id.clone()));
        }
    }
}
