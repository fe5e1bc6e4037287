//! The status page `/`: one self-contained HTML document with inline SVG (drawn by
//! `report::plot::band_spectrum_svg`, the replay report's spectrum figure): each sensor's latest
//! interval spectrum against its criteria curves, the active alerts (each alert once, at its
//! highest severity: `alert::notification::strongest`) and the recent events. It refreshes
//! itself every 10 s.

use super::status::DaemonStatus;
use crate::report::html::esc;
use crate::report::plot::band_spectrum_svg;
use crate::sink::sqlite::query::EventListItem;
use crate::units::TimestampNs;
use std::fmt::Write as _;

fn utc(ns: i64) -> String {
    TimestampNs(ns).to_utc_string()
}

fn num(v: Option<f64>, digits: usize) -> String {
    v.map(|x| format!("{x:.digits$}")).unwrap_or_else(|| "–".into())
}

/// Renders the page.
pub fn render(shared: &DaemonStatus, recent: &[EventListItem]) -> String {
    let (sensors, alerts, counters) = {
        let st = shared.lock();
        (
            st.sensors.values().cloned().collect::<Vec<_>>(),
            st.active_alerts.clone(),
            st.counters.clone(),
        )
    };
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta http-equiv=\"refresh\" content=\"10\"><title>metrovib · {site}</title>\
         <style>body{{font-family:sans-serif;margin:1.5em;color:#222}}\
         table{{border-collapse:collapse;margin:.5em 0}}td,th{{border:1px solid #bbb;padding:.2em .5em;font-size:90%}}\
         th{{background:#eef}}.alarm{{background:#fcc}}.warning{{background:#ffe8b0}}.health{{background:#dde}}\
         .sensor{{border-top:2px solid #88a;margin-top:1em}}</style></head><body>\
         <h1>metrovib serve · {site}</h1>\
         <p>{blocks} blocks, {intervals} intervals, {events} events, {notes} notifications, \
         {gaps} gaps, {malformed} malformed, {dropped} samples dropped.</p>",
        site = esc(&shared.site_id),
        blocks = counters.blocks,
        intervals = counters.intervals,
        events = counters.events,
        notes = counters.notifications,
        gaps = counters.gaps,
        malformed = counters.malformed,
        dropped = counters.dropped,
    );
    // One row per alert, at its highest severity (a warning under an alarm is not repeated).
    let alerts = crate::alert::notification::strongest(&alerts);
    let _ = write!(h, "<h2>Active alerts ({})</h2>", alerts.len());
    if alerts.is_empty() {
        h.push_str("<p>None.</p>");
    } else {
        h.push_str("<table><tr><th>since (UTC)</th><th>severity</th><th>sensor</th><th>criterion</th><th>band (Hz)</th><th>summary</th></tr>");
        for a in &alerts {
            let _ = write!(
                h,
                "<tr class=\"{sev}\"><td>{}</td><td>{sev}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                utc(a.starts_at_ns),
                esc(&a.sensor),
                esc(&a.criterion.to_string()),
                esc(a.band.as_deref().unwrap_or("")),
                esc(&a.summary),
                sev = a.severity.as_str(),
            );
        }
        h.push_str("</table>");
    }
    h.push_str("<h2>Sensors</h2>");
    for s in &sensors {
        let _ = write!(
            h,
            "<div class=\"sensor\"><h3>{}</h3><p>topic {} · {} blocks · {} gaps · {} events · RMS {} m/s² · peak {} m/s² · VLz {} dB</p>",
            esc(&s.sensor),
            esc(&s.topic),
            s.blocks,
            s.gaps,
            s.events,
            num(s.rms, 5),
            num(s.peak, 5),
            num(s.vlz_db, 1)
        );
        if !s.margins.is_empty() {
            h.push_str("<table><tr><th>criterion</th><th>status</th><th>worst margin (dB)</th><th>worst band (Hz)</th></tr>");
            for m in &s.margins {
                let _ = write!(
                    h,
                    "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                    esc(&m.criterion),
                    esc(&m.status),
                    num(m.worst_margin_db, 1),
                    num(m.worst_band_hz, 2)
                );
            }
            h.push_str("</table>");
        }
        if s.bands.is_empty() {
            h.push_str("<p>No interval value yet.</p>");
        } else {
            let centers: Vec<f64> = s.bands.iter().map(|b| b.center_hz).collect();
            let vel: Vec<f64> = s.bands.iter().map(|b| b.velocity_rms * 1e6).collect();
            let unres: Vec<bool> = s.bands.iter().map(|b| !b.resolved).collect();
            let title = format!("{}: latest interval", s.sensor);
            match band_spectrum_svg(&title, &centers, &vel, &unres, &s.curves) {
                Ok(svg) => h.push_str(&svg),
                Err(e) => {
                    let _ = write!(h, "<p>plot failed: {}</p>", esc(&e.to_string()));
                }
            }
        }
        h.push_str("</div>");
    }
    let _ = write!(h, "<h2>Recent events ({})</h2>", recent.len());
    if !recent.is_empty() {
        h.push_str("<table><tr><th>start (UTC)</th><th>sensor</th><th>class</th><th>max level (dB)</th><th>status</th><th>worst margin (dB)</th><th>recording</th></tr>");
        for e in recent {
            let _ = write!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                utc(e.start_ns),
                esc(&e.sensor),
                esc(&e.class),
                num(e.max_level_db, 1),
                esc(e.worst_status.as_deref().unwrap_or("")),
                num(e.worst_margin_db, 1),
                esc(e.mcap_file.as_deref().unwrap_or(""))
            );
        }
        h.push_str("</table>");
    }
    h.push_str("</body></html>\n");
    h
}
