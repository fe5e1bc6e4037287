//! The pure alert rule engine: thresholds, hysteresis, hold time, deduplication, `seq`,
//! health rules and persistence (serde round trip without duplicate notifications).
#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use metrovib::alert::{
    rules, AlertEngine, Basis, EngineState, HealthObservation, HealthRules, LevelObservation,
    LevelRules,
};
use metrovib::alert::{AlertStatus, HealthCondition, Notification, Severity};
use metrovib::units::TimestampNs;

fn s(t: f64) -> TimestampNs {
    TimestampNs((t * 1e9) as i64)
}

static VC_D: std::sync::LazyLock<metrovib::alert::AlertSubject> =
    std::sync::LazyLock::new(|| metrovib::alert::AlertSubject::Criterion("vc-d".into()));

fn obs(margin_db: f64, t: f64, basis: Basis) -> LevelObservation<'static> {
    LevelObservation {
        site: "site",
        sensor: "p36",
        criterion: &VC_D,
        band: Some("8"),
        basis,
        margin_db,
        warning_margin_db: 3.0,
        value: 1.0,
        limit: 2.0,
        unit: "m/s",
        at: s(t),
    }
}

fn engine(hold_s: f64) -> AlertEngine {
    AlertEngine::new(
        EngineState::default(),
        LevelRules { hysteresis_db: 1.0, hold_s, ..LevelRules::default() },
        HealthRules { clear_after_s: 5.0, ..HealthRules::default() },
    )
}

fn summary(ns: &[Notification]) -> Vec<(u64, Severity, AlertStatus)> {
    ns.iter().map(|n| (n.seq, n.severity, n.status)).collect()
}

#[test]
fn warning_then_alarm_then_clear_with_hysteresis_one_notification_per_change() {
    let mut e = engine(0.0);
    let mut all = Vec::new();
    // margin 5 dB: nothing; 2 dB: warning; −1 dB: alarm; repeated: nothing new.
    for (m, t) in [(5.0, 0.0), (2.0, 10.0), (2.5, 20.0), (-1.0, 30.0), (-2.0, 40.0)] {
        all.extend(e.observe_level(&obs(m, t, Basis::Interval)));
    }
    assert_eq!(
        summary(&all),
        vec![
            (1, Severity::Warning, AlertStatus::Raised),
            (2, Severity::Alarm, AlertStatus::Raised)
        ]
    );
    // 0.5 dB: above the alarm threshold but inside its hysteresis: still raised.
    assert!(e.observe_level(&obs(0.5, 50.0, Basis::Interval)).is_empty());
    // 1.5 dB ≥ 0 + 1: the alarm clears, the warning stays (1.5 < 3 + 1).
    let n = e.observe_level(&obs(1.5, 60.0, Basis::Interval));
    assert_eq!(summary(&n), vec![(3, Severity::Alarm, AlertStatus::Cleared)]);
    assert_eq!(n[0].starts_at_ns, s(30.0).0, "the cleared alarm keeps its raise time");
    assert_eq!(n[0].ends_at_ns, Some(s(60.0).0));
    assert_eq!(n[0].key, "site/p36/vc-d/8Hz/interval/alarm");
    assert_eq!(n[0].band.as_deref(), Some("8"));
    assert_eq!(n[0].labels.get("basis").map(String::as_str), Some("interval"));
    // 3.5 dB < 3 + 1: warning still raised; 4.0 clears it.
    assert!(e.observe_level(&obs(3.5, 70.0, Basis::Interval)).is_empty());
    let n = e.observe_level(&obs(4.0, 80.0, Basis::Interval));
    assert_eq!(summary(&n), vec![(4, Severity::Warning, AlertStatus::Cleared)]);
    assert!(e.active().is_empty());
    assert!(e.state().keys.is_empty(), "idle keys are not kept");
}

#[test]
fn hold_time_requires_persistence_for_raise_and_clear() {
    let mut e = engine(20.0);
    // exceeding at 0 and 10 s: pending, not yet 20 s.
    assert!(e.observe_level(&obs(-1.0, 0.0, Basis::Interval)).is_empty());
    assert!(e.observe_level(&obs(-1.0, 10.0, Basis::Interval)).is_empty());
    // a compliant value resets the pending raise
    assert!(e.observe_level(&obs(5.0, 15.0, Basis::Interval)).is_empty());
    assert!(e.observe_level(&obs(-1.0, 20.0, Basis::Interval)).is_empty());
    assert!(e.observe_level(&obs(-1.0, 30.0, Basis::Interval)).is_empty());
    let n = e.observe_level(&obs(-1.0, 40.0, Basis::Interval));
    assert_eq!(n.len(), 2, "warning and alarm both held 20 s: {n:?}");
    assert_eq!(n[1].starts_at_ns, s(20.0).0, "raised at the start of the held exceedance");
    // clearing needs 20 s too
    assert!(e.observe_level(&obs(10.0, 50.0, Basis::Interval)).is_empty());
    assert!(e.observe_level(&obs(10.0, 60.0, Basis::Interval)).is_empty());
    let n = e.observe_level(&obs(10.0, 70.0, Basis::Interval));
    assert_eq!(n.iter().filter(|n| n.status == AlertStatus::Cleared).count(), 2);
}

#[test]
fn events_raise_at_once_and_clear_on_a_compliant_event_despite_hold() {
    let mut e = engine(60.0);
    let n = e.observe_level(&obs(-3.0, 0.0, Basis::Event));
    assert_eq!(n.len(), 2);
    assert_eq!(n[0].key, "site/p36/vc-d/8Hz/event/warning");
    let n = e.observe_level(&obs(10.0, 100.0, Basis::Event));
    assert_eq!(n.len(), 2);
    assert!(n.iter().all(|n| n.status == AlertStatus::Cleared));
}

#[test]
fn state_round_trip_gives_no_duplicates_and_seq_continues() {
    let mut e = engine(0.0);
    let first = e.observe_level(&obs(-1.0, 10.0, Basis::Interval));
    assert_eq!(first.len(), 2);
    let json = serde_json::to_string(e.state()).unwrap();
    let restored: EngineState = serde_json::from_str(&json).unwrap();
    let mut e2 = AlertEngine::new(restored, e.level_rules().clone(), e.health_rules().clone());
    assert_eq!(e2.active().len(), 2, "raised alerts survive the restart");
    // The same exceedance re-observed after the restart (a resumed replay) raises nothing.
    assert!(e2.observe_level(&obs(-1.0, 10.0, Basis::Interval)).is_empty());
    assert!(e2.observe_level(&obs(-1.0, 20.0, Basis::Interval)).is_empty());
    // An older observation (before the watermark) is ignored entirely.
    assert!(e2.observe_level(&obs(10.0, 5.0, Basis::Interval)).is_empty());
    let n = e2.observe_level(&obs(10.0, 30.0, Basis::Interval));
    assert_eq!(n.iter().map(|n| n.seq).collect::<Vec<_>>(), vec![3, 4]);
}

#[test]
fn raised_and_cleared_before_a_crash_is_not_raised_again_on_replayed_data() {
    let mut e = engine(0.0);
    assert_eq!(e.observe_level(&obs(-1.0, 10.0, Basis::Interval)).len(), 2);
    assert_eq!(e.observe_level(&obs(10.0, 20.0, Basis::Interval)).len(), 2);
    let st: EngineState = serde_json::from_str(&serde_json::to_string(e.state()).unwrap()).unwrap();
    let mut e2 = AlertEngine::new(st, LevelRules::default(), HealthRules::default());
    assert!(e2.observe_level(&obs(-1.0, 10.0, Basis::Interval)).is_empty());
    assert!(e2.observe_level(&obs(10.0, 20.0, Basis::Interval)).is_empty());
}

fn health(cond: HealthCondition, active: bool, t: f64) -> HealthObservation<'static> {
    HealthObservation {
        site: "site",
        sensor: "p36",
        condition: cond,
        active,
        value: 1.0,
        limit: 0.0,
        unit: "samples",
        detail: "test",
        at: s(t),
    }
}

#[test]
fn health_alerts_raise_at_once_and_clear_after_the_quiet_time() {
    let mut e = engine(0.0);
    let n = e.observe_health(&health(HealthCondition::Gap, true, 0.0)).unwrap();
    assert_eq!(
        (n.severity, n.status, n.key.as_str()),
        (Severity::Health, AlertStatus::Raised, "site/p36/health/gap")
    );
    assert!(e.observe_health(&health(HealthCondition::Gap, true, 1.0)).is_none(), "deduplicated");
    assert!(e.observe_health(&health(HealthCondition::Gap, false, 2.0)).is_none());
    assert!(
        e.observe_health(&health(HealthCondition::Gap, false, 6.0)).is_none(),
        "4 s quiet < 5 s"
    );
    let n = e.observe_health(&health(HealthCondition::Gap, false, 7.5)).unwrap();
    assert_eq!(n.status, AlertStatus::Cleared);
    // a gap-free sensor never raises or stores anything
    assert!(e.observe_health(&health(HealthCondition::Clipping, false, 8.0)).is_none());
    assert!(e.state().keys.is_empty());
}

#[test]
fn offline_disk_and_lag_predicates() {
    let r = HealthRules {
        offline_s: 10.0,
        disk_min_free_bytes: 1000,
        lag_max_s: 2.0,
        ..HealthRules::default()
    };
    assert_eq!(rules::offline(Some(s(0.0)), None, None, s(5.0), r.offline_s), (false, 5.0));
    assert!(rules::offline(Some(s(0.0)), None, None, s(11.0), r.offline_s).0);
    assert!(!rules::offline(None, None, None, s(100.0), r.offline_s).0, "never seen: not offline");
    // token gone 10 s ago
    assert!(rules::offline(Some(s(95.0)), Some(false), Some(s(90.0)), s(100.0), r.offline_s).0);
    assert!(!rules::offline(Some(s(95.0)), Some(false), Some(s(95.0)), s(100.0), r.offline_s).0);
    assert!(rules::disk_low(999, &r) && !rules::disk_low(1000, &r));
    assert!(rules::lag_high(2.5, &r) && !rules::lag_high(2.0, &r));
}

#[test]
fn per_band_keys_are_independent() {
    let mut e = engine(0.0);
    let mut o8 = obs(-1.0, 0.0, Basis::Interval);
    let n8 = e.observe_level(&o8);
    let mut o10 = obs(-1.0, 0.0, Basis::Interval);
    o10.band = Some("10");
    let n10 = e.observe_level(&o10);
    assert_eq!(n8.len() + n10.len(), 4);
    o8.margin_db = 10.0;
    o8.at = s(10.0);
    assert_eq!(e.observe_level(&o8).len(), 2);
    assert_eq!(e.active().len(), 2, "the 10 Hz alerts stay raised");
    assert!(e.active().iter().all(|n| n.band.as_deref() == Some("10")));
}
