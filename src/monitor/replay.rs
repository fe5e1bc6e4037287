//! The analysis of a whole recording already in memory: per sensor, data quality, the clean
//! contiguous segments of the analysed axis (gaps, NaN/Inf and flagged blocks are never
//! analysed), whole-record figures, the pass-by detector on each segment, and each event's
//! analysis and assessment. The result is the `metrovib.replay/1` document and the figure data
//! of the HTML report. `app::replay` reads the file and the site; this does no IO.

use super::clean_segments::{axis_segments, quality_issues, AxisSegment};
use super::doc_forms;
use super::event_analysis::event_doc;
use super::settings::{analysis_config, detector_config, profile_criteria};
use super::whole_record::combine_overall;
use crate::config::{Axis as SiteAxis, Site};
use crate::detect::Detector;
use crate::doc::figures::{Figures, Trace};
use crate::doc::{self, ReplayDoc, SensorReplay};
use crate::dsp;
use crate::sample::Axis;
use crate::source::mcap_read::Recording;
use crate::units::TimestampNs;
use std::path::Path;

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

/// The analysis of a recording already read (the CLI's replay, tests and benches).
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
    let acfg_event = analysis_config(&site.analysis, None);
    let dcfg = detector_config(&site.detection);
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
            match dsp::analyze_axis(&seg.x, seg.fs, &analysis_config(&site.analysis, Some(8.0))) {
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
        figures.curves.push(doc_forms::velocity_curves(&crit));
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
            overall: combine_overall(&overall_parts),
            quality,
            excluded_s,
            events,
        });
    }
    let (site_id, site_name) = doc_forms::site_ids(site);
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
        analysis: doc_forms::analysis_echo(&site.analysis, site.analysis.window_s),
        detection: doc_forms::detection_echo(&site.detection),
        sensors,
        errors,
    };
    ReplayOutcome { doc, figures }
}

fn total_len(segs: &[AxisSegment]) -> usize {
    segs.iter().map(|s| s.x.len()).sum()
}
