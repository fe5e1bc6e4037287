//! The terminal event table of `metrovib replay` and the band table of `metrovib analyze`:
//! fixed-width plain text (no colours, so it is readable in logs and journald).

use crate::doc::{AnalyzeDoc, ReplayDoc};
use std::fmt::Write as _;

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.1}")).unwrap_or_else(|| "-".into())
}

/// One line per event, all sensors, plus a per-sensor header with quality notes.
pub fn replay_table(doc: &ReplayDoc) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}  start {}  {:.1} s  site {}",
        doc.file, doc.start_utc, doc.duration_s, doc.site_id
    );
    if doc.synthetic {
        let _ = writeln!(
            s,
            "  SYNTHETIC recording (written by a simulator: model output, not measurements)"
        );
    }
    for e in &doc.errors {
        let _ = writeln!(s, "  reader error: {e}");
    }
    for sen in &doc.sensors {
        let _ = writeln!(
            s,
            "\nsensor {} ({}, axis {}, {:.2} Hz, {:.1} s, {}): {} event(s), {} quality issue(s), {:.2} s excluded",
            sen.sensor_id,
            sen.topic,
            sen.axis,
            sen.sample_rate_hz,
            sen.duration_s,
            sen.profile,
            sen.events.len(),
            sen.quality.len(),
            sen.excluded_s
        );
        if sen.events.is_empty() {
            continue;
        }
        let _ = writeln!(
            s,
            "  {:>3}  {:<24} {:>8} {:>7} {:<10} {:>9} {:>6} {:>7} {:>7} {:<15} {:<8} {:>7}",
            "#",
            "start (UTC)",
            "t (s)",
            "dur (s)",
            "class",
            "peak m/s2",
            "VAL",
            "VLzmax",
            "VLmax",
            "VC",
            "worst",
            "margin"
        );
        for e in &sen.events {
            let worst = e
                .assessments
                .iter()
                .filter_map(|a| a.worst_margin_db.map(|m| (m, a)))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            let (status, margin) = match worst {
                Some((m, a)) => (a.status.as_str(), format!("{m:.1}")),
                None => ("-", "-".to_string()),
            };
            let _ = writeln!(
                s,
                "  {:>3}  {:<24} {:>8.1} {:>7.1} {:<10} {:>9.5} {:>6.1} {:>7} {:>7} {:<15} {:<8} {:>7}",
                e.id,
                e.start_utc,
                e.start_s,
                e.duration_s,
                e.class,
                e.overall.peak,
                e.overall.val_db,
                opt(e.overall.vlz_db),
                opt(e.jgj_vlmax_db),
                e.vc_class.as_deref().unwrap_or("none"),
                status,
                margin
            );
        }
    }
    s
}

/// Band levels per channel and axis.
pub fn analyze_table(doc: &AnalyzeDoc) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: method {}, window {:.1} s, VLz weighting {}",
        doc.file, doc.analysis.method, doc.analysis.window_s, doc.analysis.vlz_weighting
    );
    for e in &doc.errors {
        let _ = writeln!(s, "  reader error: {e}");
    }
    for ch in &doc.channels {
        for ax in &ch.axes {
            let o = &ax.overall;
            let _ = writeln!(
                s,
                "\n{} [{}] axis {}: {:.2} Hz, {:.1} s; RMS {:.5} m/s2, VAL {:.1} dB, VLz {} dB ({}), aw(Wk) {:.5}, MTVV {:.5}",
                ch.topic,
                ch.sensor_id,
                ax.axis,
                ax.sample_rate_hz,
                ax.duration_s,
                o.accel_rms,
                o.val_db,
                opt(o.vlz_db),
                o.vlz_weighting,
                o.aw_wk,
                o.mtvv
            );
            let _ = writeln!(
                s,
                "  {:>7} {:>9} {:>11} {:>7} {:>11} {:>7} {:>8} resolved",
                "nominal", "centre", "a rms", "a dB", "v um/s", "v dB", "method"
            );
            for b in &ax.bands {
                let _ = writeln!(
                    s,
                    "  {:>7} {:>9.3} {:>11.4e} {:>7.1} {:>11.4} {:>7.1} {:>8} {}",
                    b.nominal_hz,
                    b.center_hz,
                    b.accel_rms,
                    b.accel_db,
                    b.velocity_rms * 1e6,
                    b.velocity_db,
                    b.method,
                    if b.resolved { "yes" } else { "NO" }
                );
            }
        }
    }
    s
}
