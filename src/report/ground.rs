//! The HTML report of `metrovib predict ground`: time histories at the receiver, the
//! scenarios' 1/3-octave acceleration levels on one plot, the insertion loss at the receiver
//! and at the source, and the velocity band levels against the VC curves (as the paper's §4.1
//! figures show them), plus the tables.

use super::plot::{line_chart_svg, PlotError, Scale, Series};
use crate::app::predict_ground::PredictGroundDoc;
use crate::criteria::vc::{vc_limit_m_per_s, VC_LETTERS};
use std::fmt::Write as _;

/// Renders the document.
pub fn render(doc: &PredictGroundDoc) -> Result<String, PlotError> {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>metrovib ground \
         prediction</title><style>body{{font-family:sans-serif;margin:2em;max-width:1000px}}\
         table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:.2em .5em;\
         text-align:right}}</style></head><body><h1>Full-chain prediction at {} m, site {}</h1>\
         <p>Train in tube {} (0 = near side); {} excitation line(s) per band; support window \
         ±{:.0} m. Transfer table {}–{} Hz ({} (ω, k_y) solves, {} per band, mesh factor {}, \
         hash <code>{}</code>). Levels and RMS are record mean squares over {:.0} s. \
         metrovib {} (schema {}).</p>",
        doc.receiver_x_m,
        super::html::esc(&doc.site_id),
        doc.tube,
        doc.lines_per_band,
        doc.window_half_length_m,
        doc.table.band_lo_hz,
        doc.table.band_hi_hz,
        doc.table.pairs,
        doc.table.n_omega,
        doc.table.mesh_factor,
        doc.table.input_hash,
        doc.record_s,
        doc.metrovib_version,
        doc.schema
    );
    let hist: Vec<Series> = doc
        .scenarios
        .iter()
        .map(|s| Series {
            label: s.name.to_string(),
            points: s
                .accel_history
                .iter()
                .enumerate()
                .map(|(i, a)| (i as f64 * s.dt_s, *a))
                .collect(),
        })
        .collect();
    h += &line_chart_svg(
        "Vertical acceleration at the receiver",
        "time (s)",
        "acceleration (m/s²)",
        &hist,
        Scale::Linear,
        Scale::Linear,
    )?;
    let lv: Vec<Series> = doc
        .scenarios
        .iter()
        .map(|s| Series {
            label: s.name.to_string(),
            points: s.bands.iter().map(|b| (b.nominal_hz, b.accel_db)).collect(),
        })
        .collect();
    h += &line_chart_svg(
        "Vertical acceleration level, 1/3-octave bands",
        "band (Hz)",
        "level (dB re 1e-6 m/s²)",
        &lv,
        Scale::Log,
        Scale::Linear,
    )?;
    if !doc.insertion_loss.is_empty() {
        let mut il = Vec::new();
        for d in &doc.insertion_loss {
            il.push(Series {
                label: format!("{} at receiver", d.scenario),
                points: d.bands.iter().map(|b| (b.nominal_hz, b.receiver_db)).collect(),
            });
            il.push(Series {
                label: format!("{} source (total support force)", d.scenario),
                points: d.bands.iter().map(|b| (b.nominal_hz, b.source_db)).collect(),
            });
        }
        h += &line_chart_svg(
            "Insertion loss against ordinary track (positive = quieter)",
            "band (Hz)",
            "insertion loss (dB)",
            &il,
            Scale::Log,
            Scale::Linear,
        )?;
    }
    let mut vc: Vec<Series> = doc
        .scenarios
        .iter()
        .map(|s| Series {
            label: s.name.to_string(),
            points: s
                .bands
                .iter()
                .filter(|b| b.nominal_hz <= 80.0)
                .map(|b| (b.nominal_hz, b.velocity_rms * 1e6))
                .collect(),
        })
        .collect();
    for (i, l) in VC_LETTERS.iter().enumerate().take(7) {
        let v = vc_limit_m_per_s(i) * 1e6;
        vc.push(Series {
            label: format!("VC-{}", l.to_ascii_uppercase()),
            points: vec![(1.0, v), (80.0, v)],
        });
    }
    h += &line_chart_svg(
        "Vertical velocity per 1/3-octave band against the VC curves",
        "band (Hz)",
        "velocity RMS (µm/s)",
        &vc,
        Scale::Log,
        Scale::Log,
    )?;
    h += "<h2>Scenarios</h2><table><tr><th>scenario</th><th>f0 (Hz)</th><th>RMS accel (m/s²)</th>\
          <th>peak (m/s²)</th><th>RMS lateral (m/s²)</th><th>VC class</th></tr>";
    for s in &doc.scenarios {
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{:.3e}</td><td>{:.3e}</td><td>{:.3e}</td><td>{}</td></tr>",
            s.name,
            s.natural_frequency_hz.map_or("–".into(), |f| format!("{f:.2}")),
            s.rms_accel,
            s.peak_accel,
            s.rms_accel_x,
            s.vc_class.as_deref().unwrap_or("above VC-A")
        );
    }
    h +=
        "</table><h2>Band levels (dB re 1e-6 m/s²) and insertion loss (dB, receiver / source)</h2>\
          <table><tr><th>band (Hz)</th>";
    for s in &doc.scenarios {
        let _ = write!(h, "<th>{}</th>", s.name);
    }
    for d in &doc.insertion_loss {
        let _ = write!(h, "<th>IL {}</th>", d.scenario);
    }
    h += "</tr>";
    let nb = doc.scenarios.first().map_or(0, |s| s.bands.len());
    for i in 0..nb {
        let _ = write!(h, "<tr><td>{}</td>", doc.scenarios[0].bands[i].nominal_hz);
        for s in &doc.scenarios {
            let _ = write!(h, "<td>{:.1}</td>", s.bands[i].accel_db);
        }
        for d in &doc.insertion_loss {
            let _ =
                write!(h, "<td>{:.1} / {:.1}</td>", d.bands[i].receiver_db, d.bands[i].source_db);
        }
        h += "</tr>";
    }
    h += "</table></body></html>";
    Ok(h)
}
