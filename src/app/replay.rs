//! `metrovib replay`: a recorded MCAP file through the whole analysis chain.
//!
//! Reads the file (partial reads are kept, errors listed), checks data quality per sensor,
//! splits each sensor's analysed axis into clean contiguous segments (gaps, NaN/Inf and flagged
//! blocks are never analysed), runs the pass-by detector on each segment, analyses each event
//! window (Hann FFT over the window, hybrid with the filter bank for unresolved bands; VLz,max,
//! JGJ/T 170 VLmax, FTA VdB, VC class) and assesses it against the sensor's criteria. The result
//! is a `metrovib.replay/1` document, a terminal table and an HTML report.

use super::convert::{self, profile_criteria};
use super::segments::{axis_segments, quality_issues, AxisSegment};
use crate::config::{Axis as SiteAxis, Site};
use crate::criteria::{self, Measured};
use crate::detect::{Detection, Detector};
use crate::dsp::{self, running};
use crate::report::html::{Figures, Trace};
use crate::report::model::{self as doc, ReplayDoc, SensorReplay};
use crate::sample::Axis;
use crate::source::mcap_read::Recording;
use crate::units::TimestampNs;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// Options of one replay run.
#[derive(Debug, Clone)]
pub struct ReplayOptions {
    pub file: PathBuf,
    pub site: PathBuf,
    /// Axis to analyse; default: the first vertical axis the site's profile lists, else z, else
    /// the first axis present.
    pub axis: Option<Axis>,
    pub progress: bool,
}

/// The outcome: the document and the figures for the HTML report.
pub struct ReplayOutcome {
    pub doc: ReplayDoc,
    pub figures: Figures,
}

fn pick_axis(requested: Option<Axis>, profile_axes: &[SiteAxis], present: &[Axis]) -> Option<Axis> {
    if let Some(a) = requested {
        return present.contains(&a).then_some(a);
    }
    let vertical = profile_axes.contains(&SiteAxis::Z) || profile_axes.is_empty();
    if vertical && present.contains(&Axis::Z) {
        return Some(Axis::Z);
    }
    present.first().copied()
}

/// Runs a replay.
pub fn run(opts: &ReplayOptions) -> Result<ReplayOutcome> {
    let site =
        Site::load(&opts.site).with_context(|| format!("loading site {}", opts.site.display()))?;
    let (rec, errors) = super::read::read_with_progress(&opts.file, opts.progress)?;
    Ok(replay_recording(
        &site,
        &rec,
        &errors.iter().map(|e| e.to_string()).collect::<Vec<_>>(),
        &opts.file,
        opts.axis,
    ))
}

/// The analysis part of a replay, on a recording already read (used by tests and benches too).
pub fn replay_recording(
    site: &Site,
    rec: &Recording,
    reader_errors: &[String],
    file: &Path,
    axis: Option<Axis>,
) -> ReplayOutcome {
    let mut errors: Vec<String> = reader_errors.to_vec();
    let t_start = rec.sensors.iter().filter_map(|s| s.blocks.first().map(|b| b.t0)).min();
    let t_end = rec
        .sensors
        .iter()
        .filter_map(|s| s.blocks.last().map(|b| b.t0.add_seconds(b.duration_s())))
        .max();
    let origin = t_start.unwrap_or(TimestampNs(0));
    let duration_s = match (t_start, t_end) {
        (Some(a), Some(b)) => b.seconds_since(a),
        _ => 0.0,
    };
    let acfg_event = convert::analysis_config(&site.analysis, None);
    let dcfg = convert::detector_config(&site.detection);
    let mut sensors = Vec::new();
    let mut figures = Figures::default();
    for series in &rec.sensors {
        let m = site.sensor_for_topic(&series.channel);
        let sensor_id = m.sensor.map(|s| s.id.clone()).unwrap_or_else(|| series.sensor_id.clone());
        let crit = profile_criteria(m.profile);
        let present: Vec<Axis> =
            series.blocks.first().map(|b| b.present_axes()).unwrap_or_default();
        let Some(ax) = pick_axis(axis, &m.profile.axes, &present) else {
            errors.push(format!("sensor {sensor_id}: no usable axis (present: {present:?})"));
            continue;
        };
        let scale = m.profile.scale_to_si;
        let (quality, excluded_s) = quality_issues(series, origin);
        let segs = axis_segments(series, ax, scale);
        let fs = segs
            .first()
            .map(|s| s.fs)
            .or(series.blocks.first().map(|b| b.sample_rate_hz))
            .unwrap_or(0.0);
        let mut trace = Trace::default();
        let mut events = Vec::new();
        let mut overall_parts = Vec::new();
        for seg in &segs {
            let seg_t0_s = seg.t0.seconds_since(origin);
            trace.extend(Trace::envelope(
                &seg.x,
                seg.fs,
                seg_t0_s,
                1000 * seg.x.len() / total_len(&segs).max(1) + 1,
            ));
            match dsp::analyze_axis(
                &seg.x,
                seg.fs,
                &convert::analysis_config(&site.analysis, Some(8.0)),
            ) {
                Ok(a) => overall_parts.push((seg.x.len(), a.overall)),
                Err(e) => errors.push(format!(
                    "sensor {sensor_id}: segment at {seg_t0_s:.1} s not analysed: {e}"
                )),
            }
            let mut det = Detector::new(dcfg.clone(), seg.fs);
            let mut found = det.push(&seg.x);
            found.extend(det.finish());
            for d in found {
                let id = events.len() as u32 + 1;
                match event_doc(id, &d, seg, origin, &acfg_event, &crit) {
                    Ok(e) => events.push(e),
                    Err(e) => errors.push(format!(
                        "sensor {sensor_id}: event at {:.1} s not analysed: {e}",
                        seg_t0_s + d.trigger as f64 / seg.fs
                    )),
                }
            }
        }
        figures.traces.push(trace);
        figures.curves.push(convert::velocity_curves(&crit));
        sensors.push(SensorReplay {
            sensor_id,
            profile: match m.sensor {
                Some(s) => format!("configured sensor {}", s.id),
                None => "default profile".to_string(),
            },
            topic: series.channel.clone(),
            axis: ax.name().to_string(),
            sample_rate_hz: fs,
            duration_s: segs.iter().map(|s| s.x.len() as f64 / s.fs).sum(),
            overall: super::combine::combine_overall(&overall_parts),
            quality,
            excluded_s,
            events,
        });
    }
    let (site_id, site_name) = convert::site_ids(site);
    let doc = ReplayDoc {
        schema: doc::REPLAY_SCHEMA,
        metrovib_version: env!("CARGO_PKG_VERSION"),
        file: file.display().to_string(),
        synthetic: rec
            .channels
            .iter()
            .any(|c| c.metadata.get("synthetic").is_some_and(|v| v == "true")),
        start_utc: origin.to_utc_string(),
        duration_s,
        site_id,
        site_name,
        analysis: convert::analysis_echo(&site.analysis, site.analysis.window_s),
        detection: site.detection.clone(),
        sensors,
        errors,
    };
    ReplayOutcome { doc, figures }
}

fn total_len(segs: &[AxisSegment]) -> usize {
    segs.iter().map(|s| s.x.len()).sum()
}

/// Analyses one detected event window (also used by the daemon, `app::serve::analysis`).
pub fn event_doc(
    id: u32,
    d: &Detection,
    seg: &AxisSegment,
    origin: TimestampNs,
    acfg: &dsp::AnalysisConfig,
    crit: &[(criteria::Criterion, f64)],
) -> Result<doc::EventDoc, dsp::DspError> {
    event_analysis(id, d, seg, origin, acfg, crit).map(|(doc, _)| doc)
}

/// [`event_doc`] plus the event window's band spectrum it was computed from (the daemon's event
/// recordings plot it; computing it once saves a second whole-window analysis per event).
pub fn event_analysis(
    id: u32,
    d: &Detection,
    seg: &AxisSegment,
    origin: TimestampNs,
    acfg: &dsp::AnalysisConfig,
    crit: &[(criteria::Criterion, f64)],
) -> Result<(doc::EventDoc, dsp::BandSpectrum), dsp::DspError> {
    let fs = seg.fs;
    let w = &seg.x[d.window_start as usize..d.window_end as usize];
    // The paper's method: one Hann window over the whole event window (§3.1), hybrid with the
    // filter bank for the bands that window cannot resolve.
    let cfg = dsp::AnalysisConfig { window_s: w.len() as f64 / fs, ..*acfg };
    let a = dsp::analyze_axis(w, fs, &cfg)?;
    let jgj = if w.len() as f64 >= fs { Some(running::jgj_vlmax(w, fs, 1.0, 0.25)?) } else { None };
    let vdb = if w.len() as f64 >= fs { Some(running::vdb_max(w, fs, 1.0, 0.25)?) } else { None };
    let vlz = a.overall.vlz_db.map(|x| x.value);
    let weighting = a.overall.vlz_weighting.name();
    let measured = Measured {
        spectrum: &a.spectrum,
        vlz_max_db: vlz,
        vlz_weighting: Some(weighting),
        jgj_vlmax_db: jgj.as_ref().map(|j| j.level.value),
        vdb_max: vdb.map(|v| v.value),
        z_level_db: None,
    };
    let assessments = crit
        .iter()
        .map(|(c, wm)| convert::assessment_doc(c, &criteria::assess(c, &measured, *wm)))
        .collect();
    let t = |i: u64| seg.t0.seconds_since(origin) + i as f64 / fs;
    let start = seg.t0.add_seconds(d.window_start as f64 / fs);
    let event = doc::EventDoc {
        id,
        class: convert::class_name(d.class).to_string(),
        start_utc: start.to_utc_string(),
        start_s: t(d.window_start),
        end_s: t(d.window_end),
        duration_s: (d.window_end - d.window_start) as f64 / fs,
        trigger_s: t(d.trigger),
        release_s: t(d.release),
        max_level_db: d.max_level_db,
        background_db: d.background_db,
        overall: convert::overall_doc(&a.overall),
        bands: convert::band_rows(&a.spectrum),
        jgj_vlmax_db: jgj.map(|j| j.level.value),
        vdb_max: vdb.map(|v| v.value),
        vc_class: convert::vc_class_label(&a.spectrum),
        assessments,
    };
    Ok((event, a.spectrum))
}
