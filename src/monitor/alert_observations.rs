//! From assessments to alert observations: the one place that reads both the criteria results
//! (`criteria::Assessment` for interval values, the report form `doc::Assessment` for
//! events) and the alert engine's input, so that intervals and events are alerted the same way.
//! Per-band criteria give one observation per band (or only the worst band when
//! `per_band = false`); single-number criteria give one. The calibration's drift statuses
//! enter the same way (criterion `calibration_drift` per band, or `calibration_misfit`).

use crate::alert::{AlertEngine, Basis, LevelObservation};
use crate::alert::{AlertSubject, Notification};
use crate::calibrate::{DriftAlert, DriftKind};
use crate::criteria::Assessment;
use crate::doc;
use crate::units::TimestampNs;

/// One band (or the single number) of an assessment, in the engine's terms.
struct Item {
    band: Option<String>,
    margin_db: f64,
    value: f64,
    limit: f64,
}

/// The common view of both assessment forms.
struct View {
    criterion: AlertSubject,
    unit: String,
    warning_margin_db: f64,
    worst_band_hz: Option<f64>,
    items: Vec<Item>,
}

fn label(hz: f64) -> String {
    format!("{hz}")
}

fn from_assessment(a: &Assessment) -> Option<View> {
    let mut items: Vec<Item> = a
        .bands
        .iter()
        .filter_map(|b| {
            b.margin_db.filter(|m| m.is_finite()).map(|m| Item {
                band: Some(label(b.nominal_hz)),
                margin_db: m,
                value: b.measured,
                limit: b.limit,
            })
        })
        .collect();
    if let (Some(l), Some(m)) = (&a.level, a.worst_margin_db) {
        items.push(Item { band: None, margin_db: m, value: l.level_db, limit: l.limit_db });
    }
    (!items.is_empty()).then(|| View {
        criterion: AlertSubject::Criterion(a.criterion_id.clone()),
        unit: a.unit.clone(),
        warning_margin_db: a.warning_margin_db,
        worst_band_hz: a.worst_band_nominal_hz,
        items,
    })
}

fn from_doc(a: &doc::Assessment) -> Option<View> {
    let mut items: Vec<Item> = a
        .bands
        .iter()
        .filter(|b| b.margin_db.is_finite())
        .map(|b| Item {
            band: Some(label(b.nominal_hz)),
            margin_db: b.margin_db,
            value: b.level,
            limit: b.limit,
        })
        .collect();
    if items.is_empty() {
        if let Some(m) = a.worst_margin_db.filter(|m| m.is_finite()) {
            // The report form keeps only the margin of a single-number criterion: report the
            // excess over the limit in dB.
            items.push(Item { band: None, margin_db: m, value: -m, limit: 0.0 });
        }
    }
    (!items.is_empty()).then(|| View {
        criterion: AlertSubject::Criterion(a.criterion_id.clone()),
        unit: if a.bands.is_empty() { "dB over limit".into() } else { a.unit.clone() },
        warning_margin_db: a.warning_margin_db,
        worst_band_hz: a.worst_band_hz,
        items,
    })
}

fn observe(
    engine: &mut AlertEngine,
    site: &str,
    sensor: &str,
    basis: Basis,
    at: TimestampNs,
    views: Vec<View>,
) -> Vec<Notification> {
    let per_band = engine.level_rules().per_band;
    let mut out = Vec::new();
    for v in views {
        let worst = v.worst_band_hz.map(label);
        for it in &v.items {
            // Without per-band alerts, only the worst band is observed, under no band label.
            let band = match (&it.band, per_band) {
                (Some(_), false) if it.band != worst => continue,
                (Some(_), false) => None,
                (b, _) => b.clone(),
            };
            out.extend(engine.observe_level(&LevelObservation {
                site,
                sensor,
                criterion: &v.criterion,
                band: band.as_deref(),
                basis,
                margin_db: it.margin_db,
                warning_margin_db: v.warning_margin_db,
                value: it.value,
                limit: it.limit,
                unit: &v.unit,
                at,
            }));
        }
    }
    out
}

/// Alerts on an interval value's assessments.
pub fn on_interval(
    engine: &mut AlertEngine,
    site: &str,
    sensor: &str,
    at: TimestampNs,
    assessments: &[Assessment],
) -> Vec<Notification> {
    let views = assessments.iter().filter_map(from_assessment).collect();
    observe(engine, site, sensor, Basis::Interval, at, views)
}

/// Alerts on a pass-by event's assessments.
pub fn on_event(
    engine: &mut AlertEngine,
    site: &str,
    sensor: &str,
    at: TimestampNs,
    assessments: &[doc::Assessment],
) -> Vec<Notification> {
    let views = assessments.iter().filter_map(from_doc).collect();
    observe(engine, site, sensor, Basis::Event, at, views)
}

/// The alert subject and band of a drift status.
pub fn drift_key(d: &DriftAlert) -> (AlertSubject, Option<String>) {
    match d.kind {
        DriftKind::Roughness { band_hz } => {
            (AlertSubject::CalibrationDrift, Some(format!("{band_hz}")))
        }
        DriftKind::Misfit => (AlertSubject::CalibrationMisfit, None),
    }
}

/// Drift statuses into the alert engine: criterion `calibration_drift` (band) or
/// `calibration_misfit`, sensor `calibration`, margin = threshold − rise.
pub fn observe_drift(
    engine: &mut AlertEngine,
    site: &str,
    drift: &[DriftAlert],
    warning_margin_db: f64,
) -> Vec<Notification> {
    let mut out = Vec::new();
    for d in drift {
        let (criterion, band) = drift_key(d);
        out.extend(engine.observe_level(&LevelObservation {
            site,
            sensor: "calibration",
            criterion: &criterion,
            band: band.as_deref(),
            basis: Basis::Event,
            margin_db: d.limit_db - d.rise_db,
            warning_margin_db,
            value: d.rise_db,
            limit: d.limit_db,
            unit: "dB",
            at: TimestampNs(d.at_ns),
        }));
    }
    out
}
