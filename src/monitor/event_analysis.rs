//! The analysis of one detected pass-by window, shared by the replay and the daemon: the
//! paper's one-window method (a Hann FFT over the whole event window, hybrid with the filter
//! bank for the bands that window cannot resolve), the JGJ/T 170 VLmax and FTA VdB running
//! maxima, the VC class, and the assessment against the sensor's criteria, as the event
//! document of `metrovib.replay/1`.

use super::clean_segments::AxisSegment;
use super::doc_forms;
use crate::criteria::{self, Measured};
use crate::detect::Detection;
use crate::doc;
use crate::dsp::{self, running};
use crate::units::TimestampNs;

/// Analyses one detected event window (the replay and the daemon's `sensor_analysis`).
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
        .map(|(c, wm)| doc_forms::assessment_doc(c, &criteria::assess(c, &measured, *wm)))
        .collect();
    let t = |i: u64| seg.t0.seconds_since(origin) + i as f64 / fs;
    let start = seg.t0.add_seconds(d.window_start as f64 / fs);
    let event = doc::EventDoc {
        id,
        class: doc_forms::class_name(d.class).to_string(),
        start_utc: start.to_utc_string(),
        start_s: t(d.window_start),
        end_s: t(d.window_end),
        duration_s: (d.window_end - d.window_start) as f64 / fs,
        trigger_s: t(d.trigger),
        release_s: t(d.release),
        max_level_db: d.max_level_db,
        background_db: d.background_db,
        overall: doc_forms::overall_doc(&a.overall),
        bands: doc_forms::band_rows(&a.spectrum),
        jgj_vlmax_db: jgj.map(|j| j.level.value),
        vdb_max: vdb.map(|v| v.value),
        vc_class: doc_forms::vc_class_label(&a.spectrum),
        assessments,
    };
    Ok((event, a.spectrum))
}
