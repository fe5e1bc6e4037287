//! Calibration passage assembly, batch and daemon alike: from recordings to measured passages: each sensor's events are detected as in `replay` and
//! read as the exact band energy of the event window ([`event_bands`]), events of
//! different sensors that overlap in time form one passage, and each passage takes its speed
//! and tube from the operator's trains log when the recording carries one (else the site's
//! speed and tube 0, stated as `speed_source = site`).
//!
//! Background ([`BackgroundMode`]): the background is the band spectrum of the equally long
//! stretch just before the event. By default (`model`) every band the reading resolves is
//! used, with its background level attached: the forward model adds the background to the
//! train (`calibrate::forward`), so a band near the background is neither dropped nor
//! corrected by a noisy subtraction. With `subtract` (the earlier reading, kept as an option)
//! a band is used only when it exceeds the background by `margin_db`, and its level is
//! corrected to 10·lg(10^{L/10} − 10^{L_bg/10}); that selection keeps the passages that
//! happened to be loud in a band near the background and so biases the fit high there
//! (`calibrate`). Without a background stretch a band is used on resolution alone.

use super::clean_segments::axis_segments;
use super::settings::{analysis_config, detector_config};
use crate::calibrate::{BandInfo, Obs, PassageObs, SpeedSource};
use crate::config::Site;
use crate::detect::Detector;
use crate::dsp;
use crate::sample::Axis;
use crate::source::mcap_read::Recording;
use crate::source::trains::match_passage;
pub use crate::source::trains::TrainLog;

/// A train log entry matches a passage when it lies within this time of the passage's event
/// window, s (batch and daemon): wider than the detector's pre-roll and a clock offset between
/// the signalling system and the sensors, narrower than half a headway.
pub const TRAIN_MATCH_S: f64 = 20.0;

/// One analysed event of one sensor.
#[derive(Debug, Clone)]
struct SensorEvent {
    receiver: usize,
    start_ns: i64,
    end_ns: i64,
    duration_s: f64,
    bands: Vec<BandReading>,
}

/// How the background before an event enters the calibration.
#[derive(
    Debug,
    Clone,
    Copy,
    Default,
    PartialEq,
    Eq,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "snake_case")]
pub enum BackgroundMode {
    /// Every resolved band is used and the forward model adds the background to the train
    /// (unbiased near the background; the default).
    #[default]
    Model,
    /// Bands less than `margin_db` above the background are dropped and the others
    /// background-subtracted (biased high near the background).
    Subtract,
}

/// One band of an event as the calibration reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandReading {
    pub nominal_hz: f64,
    /// Event-window level, dB re 1 µm/s² (background-subtracted in `subtract` mode).
    pub level_db: f64,
    /// The background's level in the band (`model` mode, when there is a background stretch).
    pub background_db: Option<f64>,
    pub usable: bool,
}

/// What was read from one recording.
#[derive(Debug, Default)]
pub struct Ingested {
    pub passages: Vec<PassageObs>,
    pub notes: Vec<String>,
}

/// Settings of the ingest.
#[derive(Debug, Clone)]
pub struct IngestOptions {
    /// How the background enters ([`BackgroundMode`]).
    pub background: BackgroundMode,
    /// `subtract` mode: a band counts when it is this far above the background, dB.
    pub margin_db: f64,
    /// Record length of the model tables, s (C_T = 10·lg(T_record/T_event)).
    pub record_s: f64,
    /// A log entry matches a passage within this time of its event window, s.
    pub match_s: f64,
    pub site_speed_m_s: f64,
}

/// FFT bins a band needs inside it for its level to count (`dsp::band_energy`).
pub const MIN_BAND_BINS: usize = 3;

/// The calibration reading of a record (an event window or the background stretch before
/// it), batch and daemon: the exact band mean square of the record (`dsp::band_energy`: one
/// unwindowed FFT, rectangular band edges, the model's band definition), as (nominal Hz, level
/// dB re 1 µm/s², resolved) for the site analysis's bands n_lo..=n_hi. README "Calibration"
/// gives the bias of the alternatives (Hann window ≈ +1.1 dB, filter bank +0.44 dB on average).
pub fn event_bands(x: &[f32], fs: f64, acfg: &dsp::AnalysisConfig) -> Vec<(f64, f64, bool)> {
    let bands = dsp::octave::bands(acfg.n_lo, acfg.n_hi);
    dsp::band_energy::band_mean_squares(x, fs, &bands)
        .into_iter()
        .filter(|e| e.band.upper_hz < fs / 2.0)
        .map(|e| {
            let level = 10.0 * (e.mean_square / 1e-12).log10();
            (e.band.nominal_hz, level, e.bins >= MIN_BAND_BINS && level.is_finite())
        })
        .collect()
}

/// Band selection of one event (batch and daemon): `measured` is (nominal Hz, level dB re
/// 1 µm/s², resolved) per band of the event window, `background` (nominal Hz, level dB) of a
/// quiet stretch before it (None: no stretch). `model`: a band is usable when resolved and
/// finite, and carries the background's level of the same nominal band. `subtract`: a band is
/// usable when resolved, finite and more than `margin_db` above the background (a band the
/// background lacks is used on resolution alone), and its level is the train's own mean square
/// 10·lg(10^{L/10} − 10^{L_bg/10}) (with the margin ≥ 6 dB at most −1.26 dB).
pub fn select_bands(
    measured: &[(f64, f64, bool)],
    background: Option<&[(f64, f64)]>,
    margin_db: f64,
    mode: BackgroundMode,
) -> Vec<BandReading> {
    measured
        .iter()
        .map(|&(nominal, level, resolved)| {
            let bg = background.and_then(|g| {
                g.iter()
                    .find(|(n, _)| (n - nominal).abs() < 1e-6 * nominal.max(1.0))
                    .map(|(_, l)| *l)
                    .filter(|l| l.is_finite())
            });
            let ok = resolved && level.is_finite();
            let reading = |level_db: f64, background_db: Option<f64>, usable: bool| BandReading {
                nominal_hz: nominal,
                level_db,
                background_db,
                usable,
            };
            match (mode, bg) {
                (BackgroundMode::Model, g) => reading(level, g, ok),
                (BackgroundMode::Subtract, Some(g)) if level > g + margin_db => {
                    let e = 10f64.powf(level / 10.0) - 10f64.powf(g / 10.0);
                    let l = 10.0 * e.log10();
                    reading(l, None, ok && l.is_finite())
                }
                (BackgroundMode::Subtract, Some(_)) => reading(level, None, false),
                (BackgroundMode::Subtract, None) => reading(level, None, ok),
            }
        })
        .collect()
}

/// Analyses one recording into passages. `receiver_of_sensor(id)` maps a sensor to the
/// model's receiver index (None: not modelled, skipped with a note).
pub fn passages_of(
    site: &Site,
    rec: &Recording,
    bands: &[BandInfo],
    receiver_of_sensor: &dyn Fn(&str) -> Option<usize>,
    trains: &[TrainLog],
    o: &IngestOptions,
) -> Ingested {
    let mut out = Ingested::default();
    let acfg = analysis_config(&site.analysis, None);
    let dcfg = detector_config(&site.detection);
    let mut events: Vec<SensorEvent> = Vec::new();
    for series in &rec.sensors {
        let m = site.sensor_for_topic(&series.channel);
        let id = m.sensor.map(|s| s.id.clone()).unwrap_or_else(|| series.sensor_id.clone());
        let Some(receiver) = receiver_of_sensor(&id) else {
            out.notes.push(format!(
                "sensor {id}: no receiver of the transfer cache at its distance; not used"
            ));
            continue;
        };
        for seg in axis_segments(series, Axis::Z, m.profile.scale_to_si) {
            let mut det = Detector::new(dcfg.clone(), seg.fs);
            let mut found = det.push(&seg.x);
            found.extend(det.finish());
            for d in found {
                let (ws, we) = (d.window_start as usize, d.window_end as usize);
                let w = &seg.x[ws..we];
                let measured = event_bands(w, seg.fs, &acfg);
                let bg_lv: Option<Vec<(f64, f64)>> = (ws >= w.len()).then(|| {
                    event_bands(&seg.x[ws - w.len()..ws], seg.fs, &acfg)
                        .into_iter()
                        .map(|(n, l, _)| (n, l))
                        .collect()
                });
                let bands_out =
                    select_bands(&measured, bg_lv.as_deref(), o.margin_db, o.background);
                let start = seg.t0.add_seconds(ws as f64 / seg.fs);
                let end = seg.t0.add_seconds(we as f64 / seg.fs);
                events.push(SensorEvent {
                    receiver,
                    start_ns: start.0,
                    end_ns: end.0,
                    duration_s: w.len() as f64 / seg.fs,
                    bands: bands_out,
                });
            }
        }
    }
    events.sort_by_key(|e| e.start_ns);
    // cluster overlapping events into passages
    let mut clusters: Vec<Vec<SensorEvent>> = Vec::new();
    for e in events {
        match clusters.last_mut() {
            Some(c) if c.iter().map(|x| x.end_ns).max().unwrap_or(i64::MIN) >= e.start_ns => {
                c.push(e)
            }
            _ => clusters.push(vec![e]),
        }
    }
    for (k, c) in clusters.into_iter().enumerate() {
        let start = c.iter().map(|e| e.start_ns).min().unwrap_or(0);
        let end = c.iter().map(|e| e.end_ns).max().unwrap_or(0);
        let log = match_passage(trains, start, end, o.match_s);
        let (speed, tube, source) = match log {
            Some(t) => (t.speed_m_s, t.tube, SpeedSource::TrainsTopic),
            None => (o.site_speed_m_s, 0, SpeedSource::Site),
        };
        // One event per receiver (the first). C_T is the passage's (from the mean event
        // duration); each receiver's own window differs, so its levels carry the difference
        // C_T,j − C_T (the measured energy over the record is what the model predicts).
        let mut used: Vec<(usize, f64)> = Vec::new();
        for e in &c {
            if !used.iter().any(|(r, _)| *r == e.receiver) {
                used.push((e.receiver, e.duration_s));
            }
        }
        let t_event = used.iter().map(|(_, d)| d).sum::<f64>() / used.len().max(1) as f64;
        let ct = |d: f64| 10.0 * (o.record_s / d.max(1e-3)).log10();
        let mut obs = Vec::new();
        for (r, d) in &used {
            let Some(e) = c.iter().find(|e| e.receiver == *r) else { continue };
            let adjust = ct(*d) - ct(t_event);
            obs.extend(observations(&e.bands, bands, *r, adjust));
        }
        out.passages.push(PassageObs {
            id: format!("{}#{}", rec.file, k + 1),
            time_ns: start,
            speed_m_s: speed,
            speed_source: source,
            tube,
            event_correction_db: ct(t_event),
            obs,
        });
    }
    if out.passages.iter().any(|p| p.speed_source == SpeedSource::Site) {
        out.notes.push(format!(
            "{}: passages without a trains-log entry use the site speed {:.2} m/s and tube 0",
            rec.file, o.site_speed_m_s
        ));
    }
    out
}

/// The observations of one receiver's event: its usable bands that the model has, levels and
/// background shifted by −`adjust` dB (C_T,j − C_T, batch and daemon).
pub fn observations(
    readings: &[BandReading],
    bands: &[BandInfo],
    receiver: usize,
    adjust: f64,
) -> Vec<Obs> {
    readings
        .iter()
        .filter(|r| r.usable && r.level_db.is_finite())
        .filter_map(|r| {
            let nominal = r.nominal_hz;
            let b = bands
                .iter()
                .position(|b| (b.nominal_hz - nominal).abs() < 1e-6 * nominal.max(1.0))?;
            Some(Obs {
                receiver,
                band: b,
                level_db: r.level_db - adjust,
                background_db: r.background_db.map(|g| g - adjust),
            })
        })
        .collect()
}
