//! The daemon's calibration worker on the synthetic problem: events of several sensors form
//! passages, the filter runs per passage, a rising short-wave irregularity raises a drift alert
//! through the alert engine (criterion `calibration_drift`), the misfit of a changed model
//! raises `calibration_misfit`, the operator's train log gives each passage its speed and tube, and
//! snapshots are written atomically and reloaded.

use crate::calibrate_common;
use calibrate_common as c;
use metrovib::alert::{AlertEngine, EngineState, HealthRules, LevelRules};
use metrovib::app::calibration_model::snapshot_files;
use metrovib::app::serve::calibration::{CalibrationStatus, EventMsg, Worker, WorkerSettings};
use metrovib::calibrate::*;
use metrovib::monitor::alert_observations::observe_drift;
use metrovib::monitor::calibration_passages::{BackgroundMode, BandReading};
use metrovib::source::trains::TrainLog;
use std::sync::{Arc, Mutex};
use std::time::Duration;

fn settings(dir: &std::path::Path, nb: usize) -> WorkerSettings {
    WorkerSettings {
        site_id: "test".into(),
        variant: "cfst".into(),
        snapshot_dir: dir.join("snapshots"),
        inputs_hash: "h".into(),
        receiver_of: vec![("s0".into(), 0), ("s1".into(), 1), ("s2".into(), 2)],
        site_speed_m_s: 15.0,
        record_s: 32.0,
        background: BackgroundMode::Model,
        margin_db: 6.0,
        noise: NoiseModel::uniform(nb, 2.0, 1.5),
        kalman: KalmanOptions::default(),
        drift: DriftOptions {
            window_s: 6.0 * 3600.0,
            rise_db: 3.0,
            misfit_rise_db: 2.0,
            baseline_passages: 10,
            recent_passages: 5,
        },
        time_limit: Duration::from_millis(200),
        snapshot_every: 25,
        queue: 16,
    }
}

/// Events of one passage (one per sensor, 8 s windows, C_T = 10·lg(32/8)).
fn events(m: &ForwardModel, p: &PassageObs) -> Vec<EventMsg> {
    (0..3)
        .map(|r| EventMsg {
            sensor: format!("s{r}"),
            start_ns: p.time_ns + r as i64 * 100_000_000,
            end_ns: p.time_ns + 8_000_000_000 + r as i64 * 100_000_000,
            bands: m
                .tables
                .bands
                .iter()
                .enumerate()
                .map(|(b, band)| {
                    let o = p.obs.iter().find(|o| o.receiver == r && o.band == b).expect("obs");
                    BandReading {
                        nominal_hz: band.nominal_hz,
                        level_db: o.level_db - p.event_correction_db
                            + 10.0 * (32.0f64 / 8.0).log10(),
                        background_db: None,
                        usable: true,
                    }
                })
                .collect(),
        })
        .collect()
}

#[test]
fn worker_tracks_passages_raises_drift_through_the_engine_and_writes_snapshots() {
    let dir = tempfile::tempdir().expect("tmp");
    let speeds = [15.0];
    let m = c::model(&[5.0, 25.0, 45.0], c::band_params(&speeds, false, false, false));
    let nb = m.tables.bands.len();
    let status = Arc::new(Mutex::new(CalibrationStatus::default()));
    let mut w = Worker::new(m.clone(), None, settings(dir.path(), nb), status.clone());
    let mut engine =
        AlertEngine::new(EngineState::default(), LevelRules::default(), HealthRules::default());
    let truth = c::truth(&m, c::ETA0, c::C_FST0, c::C_R0);
    let short = c::short_wave_nodes(&m);
    let mut raised_at = None;
    // 80 passages, one every 5 min; from passage 40 the short-wave irregularity grows 0.25 dB
    // per passage (a corrugation trend)
    for i in 0..80usize {
        let mut th = truth.clone();
        let grow = 0.25 * i.saturating_sub(40) as f64;
        for &k in &short {
            th[k] += grow;
        }
        let mut p = c::passages(&m, &th, 1, &speeds, 2.0, 1.5, 1000 + i as u64).remove(0);
        p.time_ns = i as i64 * 300_000_000_000;
        p.tube = 0;
        for e in events(&m, &p) {
            let d = w.on_event(e);
            let ns = observe_drift(&mut engine, "test", &d, 1.0);
            if raised_at.is_none()
                && ns.iter().any(|n| {
                    n.criterion == "calibration_drift"
                        && n.severity == metrovib::alert::Severity::Alarm
                })
            {
                raised_at = Some(i);
            }
        }
    }
    let d = w.flush();
    observe_drift(&mut engine, "test", &d, 1.0);
    let at = raised_at.expect("no drift alarm");
    eprintln!("drift alarm at passage {at} (trend from 40: +{:.2} dB)", 0.25 * (at as f64 - 40.0));
    // the trend crosses 3 dB at passage 52; the filter lags a few passages
    assert!((50..=62).contains(&at), "alarm at passage {at}");
    let st = status.lock().unwrap().clone();
    assert!(st.accepted >= 75, "{st:?}");
    assert!(st.snapshots >= 3, "{st:?}");
    assert!(engine.active().iter().any(|n| n.criterion == "calibration_drift"));
    // snapshots load back, the newest is the daemon's start state
    let (path, snap) = snapshot_files::latest(dir.path()).expect("list").expect("a snapshot");
    assert!(path.to_string_lossy().ends_with(".toml"));
    assert_eq!(snap.estimator, "recursive");
    let w2 = Worker::new(
        m.clone(),
        Some((path.display().to_string(), snap.clone())),
        settings(dir.path(), nb),
        Arc::new(Mutex::new(CalibrationStatus::default())),
    );
    let (u, _) = snap.state_for(&m).expect("state");
    assert_eq!(w2.kf.state, u);
    let (table, svg) = snapshot_files::history(dir.path()).expect("history");
    assert!(table.lines().count() >= 4, "{table}");
    assert!(svg.contains("<svg"));
}

#[test]
fn worker_takes_speed_and_tube_from_the_train_log() {
    // passages at 12 and 18 m/s in both tubes (tube 1 is 12 m further away); worker A hears the
    // operator's train log, worker B does not and must assume the site's 15 m/s in tube 0
    let dir = tempfile::tempdir().expect("tmp");
    let speeds = [12.0, 18.0];
    let m = c::model(&[5.0, 25.0, 45.0], c::band_params(&speeds, false, false, false));
    let nb = m.tables.bands.len();
    let st_a = Arc::new(Mutex::new(CalibrationStatus::default()));
    let st_b = Arc::new(Mutex::new(CalibrationStatus::default()));
    let mut a = Worker::new(m.clone(), None, settings(dir.path(), nb), st_a.clone());
    let mut b = Worker::new(m.clone(), None, settings(dir.path(), nb), st_b.clone());
    let truth = c::truth(&m, c::ETA0, c::C_FST0, c::C_R0);
    let n = 40;
    let ps = c::passages(&m, &truth, n, &speeds, 1.0, 1.0, 77);
    assert!(ps.iter().any(|p| p.tube == 1) && ps.iter().any(|p| p.speed_m_s == 18.0));
    for p in &ps {
        // the log entry carries the pass time, a few seconds into the event windows
        a.on_train(TrainLog {
            time_ns: p.time_ns + 4_000_000_000,
            tube: p.tube,
            speed_m_s: p.speed_m_s,
        });
        for e in events(&m, p) {
            a.on_event(e.clone());
            b.on_event(e);
        }
    }
    a.flush();
    b.flush();
    let (sa, sb) = (st_a.lock().unwrap().clone(), st_b.lock().unwrap().clone());
    eprintln!(
        "with log: {} accepted, {} rejected, misfit {:.2} dB; without: {} accepted, {} rejected, misfit {:.2} dB",
        sa.accepted, sa.rejected, sa.misfit_db, sb.accepted, sb.rejected, sb.misfit_db
    );
    let node_error = |w: &Worker| {
        w.model
            .params
            .params
            .iter()
            .enumerate()
            .filter(|(_, p)| matches!(p.kind, metrovib::calibrate::ParamKind::RoughnessNode { .. }))
            .map(|(k, _)| (w.kf.state[k] - truth[k]).abs())
            .fold(0.0, f64::max)
    };
    let (ea, eb) = (node_error(&a), node_error(&b));
    eprintln!("max |roughness node error|: {ea:.2} dB with the log, {eb:.2} dB without");
    assert_eq!((sa.accepted, sa.rejected), (n as u64, 0), "{sa:?}");
    // the band noise is 1 dB: the misfit with the right speed and tube is about that
    assert!(sa.misfit_db < 1.5, "{sa:?}");
    assert!(sb.misfit_db > sa.misfit_db + 0.5, "{sb:?}");
    // the log-fed estimate recovers the irregularity correction; the site-speed one does not
    assert!(ea < 1.0, "{ea}");
    assert!(eb > 2.0 * ea, "{eb} vs {ea}");
}

#[test]
fn misfit_drift_raises_when_the_site_stops_matching_the_model() {
    let dir = tempfile::tempdir().expect("tmp");
    let speeds = [15.0];
    let m = c::model(&[5.0, 25.0, 45.0], c::band_params(&speeds, false, false, false));
    let nb = m.tables.bands.len();
    let mut w = Worker::new(
        m.clone(),
        None,
        settings(dir.path(), nb),
        Arc::new(Mutex::new(CalibrationStatus::default())),
    );
    let mut engine =
        AlertEngine::new(EngineState::default(), LevelRules::default(), HealthRules::default());
    let truth = c::truth(&m, c::ETA0, c::C_FST0, c::C_R0);
    let mut raised = false;
    for i in 0..60usize {
        let mut p = c::passages(&m, &truth, 1, &speeds, 2.0, 1.5, 2000 + i as u64).remove(0);
        p.time_ns = i as i64 * 300_000_000_000;
        p.tube = 0;
        if i >= 30 {
            // the far receiver's transfer changed (e.g. a new building): ±8 dB alternating by
            // band, which no irregularity change explains
            for o in p.obs.iter_mut().filter(|o| o.receiver == 2) {
                o.level_db += if o.band % 2 == 0 { 8.0 } else { -8.0 };
            }
        }
        for e in events(&m, &p) {
            let d = w.on_event(e);
            raised |= observe_drift(&mut engine, "test", &d, 1.0)
                .iter()
                .any(|n| n.criterion == "calibration_misfit");
        }
    }
    assert!(raised, "no misfit alert");
}

#[test]
fn calibration_section_of_the_serve_config_parses_and_names_bad_keys() {
    use metrovib::app::serve::config::ServeConfig;
    let p = std::path::Path::new("serve.toml");
    let c = ServeConfig::parse(
        "[calibration]\nenabled = true\nvariant = \"sfst\"\ndrift_rise_db = 4.0\n",
        p,
    )
    .expect("valid");
    assert!(c.calibration.enabled);
    assert_eq!(c.calibration.variant, "sfst");
    assert_eq!(c.calibration.drift_rise_db, 4.0);
    assert!(!ServeConfig::parse("", p).expect("empty").calibration.enabled, "off by default");
    let e =
        ServeConfig::parse("[calibration]\nqueue = 0\ngate_probability = 1.5\nsigma_db = -1\n", p)
            .expect_err("invalid");
    let msg = e.to_string();
    for key in ["calibration.queue", "calibration.gate_probability", "calibration.sigma_db"] {
        assert!(msg.contains(key), "{key} missing in: {msg}");
    }
    assert!(ServeConfig::parse("[calibration]\nunknown_key = 1\n", p).is_err());
}

#[test]
fn an_update_over_its_time_limit_is_rolled_back_and_counted() {
    let dir = tempfile::tempdir().expect("tmp");
    let speeds = [15.0];
    let m = c::model(&[5.0, 25.0, 45.0], c::band_params(&speeds, false, false, false));
    let nb = m.tables.bands.len();
    let status = Arc::new(Mutex::new(CalibrationStatus::default()));
    // A zero limit: every update takes longer, so every one is discarded.
    let s = WorkerSettings { time_limit: Duration::ZERO, ..settings(dir.path(), nb) };
    let mut w = Worker::new(m.clone(), None, s, status.clone());
    let (state0, cov0) = (w.kf.state.clone(), w.kf.covariance.clone());
    let truth = c::truth(&m, c::ETA0, c::C_FST0, c::C_R0);
    for i in 0..3usize {
        let mut p = c::passages(&m, &truth, 1, &speeds, 2.0, 1.5, 7 + i as u64).remove(0);
        p.time_ns = i as i64 * 300_000_000_000;
        for e in events(&m, &p) {
            w.on_event(e);
        }
    }
    w.flush();
    let st = status.lock().unwrap().clone();
    assert_eq!(st.overruns, 3, "{st:?}");
    assert_eq!((st.accepted, st.rejected), (0, 0), "{st:?}");
    assert!(st.last_rejection.as_deref().is_some_and(|r| r.contains("discarded")), "{st:?}");
    assert_eq!(w.kf.state, state0, "the state before the update is kept");
    assert_eq!(w.kf.covariance, cov0);
    assert_eq!((w.kf.accepted, w.kf.rejected), (0, 0));
}
