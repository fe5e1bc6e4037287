//! The HTML report of a batch calibration: measured against predicted 1/3-octave spectra before
//! and after the fit (per receiver, the mean over passages of the event levels against the
//! model's mean prediction with each passage's C_T), the estimates with their uncertainty, the
//! identifiability diagnostics, and the recovered irregularity against the site spectrum and FRA
//! class 6. Self-contained (inline SVG).

use super::CalibrateOutcome;
use crate::doc::calibrate::RoughnessDoc;
use crate::report::html::esc;
use crate::report::plot::{line_chart_svg, Scale, Series};
use anyhow::Result;

/// Measured, model-before and model-after series of one receiver.
type Spectra = (String, [Vec<(f64, f64)>; 3]);

/// Mean measured, predicted-before and predicted-after level per (receiver, band).
fn spectra(out: &CalibrateOutcome) -> Result<Vec<Spectra>> {
    let m = &out.model;
    let nb = m.tables.bands.len();
    let nr = m.tables.receiver_ids.len();
    let u0 = m.params.prior_internal();
    let mut acc = vec![vec![[0.0f64; 3]; nb]; nr];
    let mut cnt = vec![vec![0usize; nb]; nr];
    for (p, off) in out.passages.iter().zip(&out.fit.offsets_db) {
        let before = m.predict(&u0, p, None)?;
        let after = m.predict(&out.fit.u, p, None)?;
        for ((o, b), a) in p.obs.iter().zip(before).zip(after) {
            let e = &mut acc[o.receiver][o.band];
            e[0] += o.level_db;
            e[1] += b;
            e[2] += a + off;
            cnt[o.receiver][o.band] += 1;
        }
    }
    let mut res = Vec::new();
    for j in 0..nr {
        if cnt[j].iter().all(|&c| c == 0) {
            continue;
        }
        let mut s: [Vec<(f64, f64)>; 3] = Default::default();
        for b in 0..nb {
            if cnt[j][b] > 0 {
                for (k, series) in s.iter_mut().enumerate() {
                    series.push((m.tables.bands[b].nominal_hz, acc[j][b][k] / cnt[j][b] as f64));
                }
            }
        }
        res.push((m.tables.receiver_ids[j].clone(), s));
    }
    Ok(res)
}

/// Renders the report.
pub fn render(out: &CalibrateOutcome) -> Result<String> {
    let d = &out.doc;
    let mut h = String::new();
    h.push_str("<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>metrovib calibrate</title><style>body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}.warn{color:#a40}</style></head><body>");
    h.push_str(&format!("<h1>Calibration of {} ({})</h1>", esc(&d.site_id), esc(&d.variant)));
    h.push_str(&format!("<p>{} passages from {} recording(s); misfit {:.2} dB before, {:.2} dB after; cond(JᵀWJ) = {:.3e}; {} iterations{}.</p>", d.passages.len(), d.recordings.len(), d.misfit_db_before, d.misfit_db_after, d.condition_number, d.iterations, if d.converged { "" } else { " (not converged)" }));
    h.push_str("<h2>Identifiability</h2>");
    if d.identifiable && d.warnings.is_empty() {
        h.push_str("<p>No confounded parameters (cond below limit, all |ρ| ≤ 0.95, every parameter informed by the data).</p>");
    } else {
        h.push_str(&format!("<p class=\"warn\"><b>{}</b></p><ul>", if d.identifiable { "Identifiable, with remarks:" } else { "NOT IDENTIFIABLE: the confounded parameters below are not determined by these data; their estimates are the priors' choice." }));
        for w in &d.warnings {
            h.push_str(&format!("<li class=\"warn\">{}</li>", esc(w)));
        }
        h.push_str("</ul>");
    }
    h.push_str("<h2>Estimates</h2><table><tr><th>parameter</th><th>value</th><th>± std</th><th>unit</th><th>prior</th></tr>");
    for p in &d.parameters {
        h.push_str(&format!("<tr><td style=\"text-align:left\">{}</td><td>{:.4}</td><td>{:.4}</td><td>{}</td><td>{:.4}</td></tr>", esc(&p.name), p.value, p.std, esc(&p.unit), p.prior));
    }
    h.push_str("</table>");
    h.push_str("<h2>Measured and predicted spectra (mean over passages)</h2>");
    for (rid, [meas, before, after]) in spectra(out)? {
        let svg = line_chart_svg(
            &format!("receiver {rid}"),
            "band, Hz",
            "acceleration level, dB re 1 µm/s²",
            &[
                Series { label: "measured".into(), points: meas },
                Series { label: "model before".into(), points: before },
                Series { label: "model after (+ offsets)".into(), points: after },
            ],
            Scale::Log,
            Scale::Linear,
        )
        .unwrap_or_default();
        h.push_str(&svg);
    }
    h.push_str(&format!("<h2>Irregularity at {:.2} m/s</h2>", d.reference_speed_m_s));
    let pts = |f: &dyn Fn(&RoughnessDoc) -> f64| {
        d.roughness.iter().map(|r| (r.wavelength_m, f(r))).collect::<Vec<_>>()
    };
    h.push_str(
        &line_chart_svg(
            "irregularity band levels",
            "wavelength, m",
            "dB re 1 µm",
            &[
                Series { label: "recovered".into(), points: pts(&|r| r.recovered_db) },
                Series { label: "site spectrum (prior)".into(), points: pts(&|r| r.site_db) },
                Series { label: "FRA class 6".into(), points: pts(&|r| r.fra_class6_db) },
            ],
            Scale::Log,
            Scale::Linear,
        )
        .unwrap_or_default(),
    );
    h.push_str("<h2>Passages</h2><table><tr><th>id</th><th>time (UTC)</th><th>speed m/s</th><th>source</th><th>tube</th><th>obs</th><th>offset dB</th></tr>");
    for p in &d.passages {
        h.push_str(&format!("<tr><td style=\"text-align:left\">{}</td><td>{}</td><td>{:.2}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{:+.2}</td></tr>", esc(&p.id), esc(&p.time_utc), p.speed_m_s, p.speed_source, p.tube, p.observations, p.offset_db));
    }
    h.push_str("</table>");
    if !d.notes.is_empty() {
        h.push_str("<h2>Notes</h2><ul>");
        for n in &d.notes {
            h.push_str(&format!("<li>{}</li>", esc(n)));
        }
        h.push_str("</ul>");
    }
    h.push_str("</body></html>");
    Ok(h)
}
