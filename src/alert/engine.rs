//! The per-key alert state machine and the notification builder (see the module docs of
//! `alert` and `rules` for the semantics).
//!
//! A key is `site/sensor/criterion[/bandHz]/basis/severity` for level alerts and
//! `site/sensor/health/condition` for health alerts. Only keys that are raised or have a pending
//! transition are kept, so the state stays small. Observations older than a key's last
//! observation are ignored (a replay resumed after a crash re-observes a few blocks; they change
//! nothing).

use super::health::HealthCondition;
use super::notification::{AlertStatus, AlertSubject, Notification, Severity};
use super::rules::{HealthRules, LevelRules};
use crate::units::TimestampNs;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// What a level observation was measured on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Basis {
    /// A continuous interval value (every N s).
    Interval,
    /// A detected pass-by event.
    Event,
}

impl Basis {
    pub fn as_str(self) -> &'static str {
        match self {
            Basis::Interval => "interval",
            Basis::Event => "event",
        }
    }
}

/// One assessed value: a band (or the single number) of a criterion.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelObservation<'a> {
    pub site: &'a str,
    pub sensor: &'a str,
    /// A criterion, or the calibration drift and misfit.
    pub criterion: &'a AlertSubject,
    /// Nominal band label (`"8"`) for per-band criteria.
    pub band: Option<&'a str>,
    pub basis: Basis,
    /// limit − level, dB (positive: below the limit).
    pub margin_db: f64,
    /// The criterion's warning margin, dB.
    pub warning_margin_db: f64,
    /// Measured value and limit in `unit`.
    pub value: f64,
    pub limit: f64,
    pub unit: &'a str,
    pub at: TimestampNs,
}

/// One health condition, present or absent at `at`.
#[derive(Debug, Clone, PartialEq)]
pub struct HealthObservation<'a> {
    pub site: &'a str,
    /// The sensor, or `daemon` for daemon-wide conditions (disk, lag).
    pub sensor: &'a str,
    /// `offline`, `gap`, `clock`, `clipping`, `non_finite`, `disk`, `lag`, `malformed`, `dropped`.
    pub condition: HealthCondition,
    pub active: bool,
    pub value: f64,
    pub limit: f64,
    pub unit: &'a str,
    pub detail: &'a str,
    pub at: TimestampNs,
}

/// The persisted state of one key.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KeyState {
    /// Raised (true) or not.
    pub active: bool,
    /// When it was raised (data time, ns), if active.
    pub since_ns: i64,
    /// Since when the observations contradict the state (a pending raise or clear), ns.
    pub pending_since_ns: Option<i64>,
    /// Time of the last observation, ns.
    pub last_at_ns: i64,
    /// The last notification sent for this key (what the API shows for active alerts).
    pub last: Option<Notification>,
}

/// Everything the engine must remember across restarts.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EngineState {
    /// The `seq` of the next notification (starts at 1).
    pub next_seq: u64,
    /// Raised or pending keys, sorted.
    pub keys: BTreeMap<String, KeyState>,
    /// Latest observation time per stream (`sensor` for data, `sensor|tick` for periodic
    /// checks), ns: older observations are ignored, so re-analysing data after a restart cannot
    /// raise again what was already raised and cleared.
    #[serde(default)]
    pub watermarks: BTreeMap<String, i64>,
}

/// The rule engine.
#[derive(Debug, Clone)]
pub struct AlertEngine {
    state: EngineState,
    level: LevelRules,
    health: HealthRules,
}

/// Hold times of one step, ns.
struct Holds {
    raise_ns: i64,
    clear_ns: i64,
}

/// Advances one key; returns the transition, if any.
fn step(
    ks: &mut KeyState,
    exceeding: bool,
    clear_ok: bool,
    at: i64,
    h: &Holds,
) -> Option<AlertStatus> {
    if at < ks.last_at_ns {
        return None;
    }
    ks.last_at_ns = at;
    let (wants_change, hold) =
        if ks.active { (clear_ok, h.clear_ns) } else { (exceeding, h.raise_ns) };
    if !wants_change {
        ks.pending_since_ns = None;
        return None;
    }
    let since = *ks.pending_since_ns.get_or_insert(at);
    if at - since < hold {
        return None;
    }
    ks.pending_since_ns = None;
    ks.active = !ks.active;
    if ks.active {
        ks.since_ns = since;
        Some(AlertStatus::Raised)
    } else {
        Some(AlertStatus::Cleared)
    }
}

fn secs_ns(s: f64) -> i64 {
    (s.max(0.0) * 1e9).round() as i64
}

/// The identity and text of a notification, before `seq` and times are filled in.
struct Draft {
    key: String,
    site: String,
    sensor: String,
    criterion: AlertSubject,
    band: Option<String>,
    severity: Severity,
    value: f64,
    limit: f64,
    unit: String,
    summary: String,
    description: String,
    labels: BTreeMap<String, String>,
}

impl AlertEngine {
    /// A fresh engine (or one resumed from `state`).
    pub fn new(state: EngineState, level: LevelRules, health: HealthRules) -> AlertEngine {
        let mut state = state;
        state.next_seq = state.next_seq.max(1);
        AlertEngine { state, level, health }
    }

    /// Replaces the thresholds (a reloaded config); the state is kept.
    pub fn set_rules(&mut self, level: LevelRules, health: HealthRules) {
        self.level = level;
        self.health = health;
    }

    pub fn level_rules(&self) -> &LevelRules {
        &self.level
    }

    pub fn health_rules(&self) -> &HealthRules {
        &self.health
    }

    /// The state to persist.
    pub fn state(&self) -> &EngineState {
        &self.state
    }

    /// The raised alerts (last notification of each), sorted by key.
    pub fn active(&self) -> Vec<&Notification> {
        self.state.keys.values().filter(|k| k.active).filter_map(|k| k.last.as_ref()).collect()
    }

    /// Evaluates one level observation for both severities; 0, 1 or 2 notifications.
    pub fn observe_level(&mut self, o: &LevelObservation<'_>) -> Vec<Notification> {
        let hold = match o.basis {
            Basis::Interval => secs_ns(self.level.hold_s),
            Basis::Event => 0,
        };
        let holds = Holds { raise_ns: hold, clear_ns: hold };
        let hyst = self.level.hysteresis_db.max(0.0);
        let mut out = Vec::new();
        for (severity, threshold) in
            [(Severity::Warning, o.warning_margin_db.max(0.0)), (Severity::Alarm, 0.0)]
        {
            let band_part = o.band.map(|b| format!("/{b}Hz")).unwrap_or_default();
            let key = format!(
                "{}/{}/{}{band_part}/{}/{}",
                o.site,
                o.sensor,
                o.criterion,
                o.basis.as_str(),
                severity.as_str()
            );
            let exceeding = o.margin_db < threshold;
            let clear_ok = o.margin_db >= threshold + hyst;
            if !exceeding && !self.state.keys.contains_key(&key) {
                // nothing to raise and nothing to clear: only the watermark moves (what
                // `apply` would do), without building the notification texts
                self.current(o.sensor, o.at);
                continue;
            }
            let band_txt = o.band.map(|b| format!(" in the {b} Hz band")).unwrap_or_default();
            let mut labels = BTreeMap::new();
            labels.insert("basis".to_string(), o.basis.as_str().to_string());
            let draft = Draft {
                key,
                site: o.site.to_string(),
                sensor: o.sensor.to_string(),
                criterion: o.criterion.clone(),
                band: o.band.map(str::to_string),
                severity,
                value: o.value,
                limit: o.limit,
                unit: o.unit.to_string(),
                summary: format!(
                    "{} {} {}{band_txt}: margin {:.1} dB",
                    o.sensor,
                    o.criterion,
                    severity.as_str(),
                    o.margin_db
                ),
                description: format!(
                    "{} value {:.4e} {} against limit {:.4e} {}{band_txt} ({} basis); {} at \
                     margin < {threshold:.1} dB, clears at ≥ {:.1} dB",
                    o.sensor,
                    o.value,
                    o.unit,
                    o.limit,
                    o.unit,
                    o.basis.as_str(),
                    severity.as_str(),
                    threshold + hyst
                ),
                labels,
            };
            out.extend(self.apply(draft, o.sensor, exceeding, clear_ok, o.at, &holds));
        }
        out
    }

    /// Evaluates one health observation.
    pub fn observe_health(&mut self, o: &HealthObservation<'_>) -> Option<Notification> {
        let holds = Holds { raise_ns: 0, clear_ns: secs_ns(self.health.clear_after_s) };
        let key = format!("{}/{}/health/{}", o.site, o.sensor, o.condition);
        let stream =
            if o.condition.is_tick() { format!("{}|tick", o.sensor) } else { o.sensor.to_string() };
        if !o.active && !self.state.keys.contains_key(&key) {
            // the common case (a clean block): only the watermark moves, as in `apply`
            self.current(&stream, o.at);
            return None;
        }
        let draft = Draft {
            key,
            site: o.site.to_string(),
            sensor: o.sensor.to_string(),
            criterion: AlertSubject::Health(o.condition),
            band: None,
            severity: Severity::Health,
            value: o.value,
            limit: o.limit,
            unit: o.unit.to_string(),
            summary: format!("{} {}", o.sensor, o.condition),
            description: o.detail.to_string(),
            labels: BTreeMap::new(),
        };
        self.apply(draft, &stream, o.active, !o.active, o.at, &holds)
    }

    /// Whether an observation at `at` on `stream` is current (and advances the watermark).
    fn current(&mut self, stream: &str, at: TimestampNs) -> bool {
        match self.state.watermarks.get_mut(stream) {
            Some(w) if at.0 < *w => false,
            Some(w) => {
                *w = at.0;
                true
            }
            None => {
                self.state.watermarks.insert(stream.to_string(), at.0);
                true
            }
        }
    }

    fn apply(
        &mut self,
        d: Draft,
        stream: &str,
        exceeding: bool,
        clear_ok: bool,
        at: TimestampNs,
        holds: &Holds,
    ) -> Option<Notification> {
        let is_new = !self.state.keys.contains_key(&d.key);
        if !self.current(stream, at) || (is_new && !exceeding) {
            return None;
        }
        let ks = self.state.keys.entry(d.key.clone()).or_insert(KeyState {
            active: false,
            since_ns: at.0,
            pending_since_ns: None,
            last_at_ns: at.0,
            last: None,
        });
        let change = step(ks, exceeding, clear_ok, at.0, holds);
        let out = change.map(|status| {
            let seq = self.state.next_seq;
            self.state.next_seq += 1;
            let (summary, ends) = match status {
                AlertStatus::Raised => (format!("{} raised", d.summary), None),
                AlertStatus::Cleared => (format!("{} cleared", d.summary), Some(at.0)),
            };
            let mut labels = d.labels;
            labels.insert("site".into(), d.site.clone());
            labels.insert("sensor".into(), d.sensor.clone());
            labels.insert("criterion".into(), d.criterion.to_string());
            labels.insert("severity".into(), d.severity.as_str().into());
            if let Some(b) = &d.band {
                labels.insert("band".into(), b.clone());
            }
            Notification {
                seq,
                key: d.key.clone(),
                site: d.site,
                sensor: d.sensor,
                criterion: d.criterion,
                band: d.band,
                severity: d.severity,
                status,
                value: d.value,
                limit: d.limit,
                unit: d.unit,
                summary,
                description: d.description,
                starts_at_ns: ks.since_ns,
                ends_at_ns: ends,
                labels,
            }
        });
        if let Some(n) = &out {
            ks.last = Some(n.clone());
        }
        if !ks.active && ks.pending_since_ns.is_none() {
            self.state.keys.remove(&d.key);
        }
        out
    }
}
