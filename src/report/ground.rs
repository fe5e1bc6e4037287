//! The HTML report of `metrovib predict ground`: time histories at the receiver, the
//! scenarios' 1/3-octave acceleration levels on one plot, the insertion loss at the receiver
//! and at the source, and the velocity band levels against the VC curves (as the paper's §4.1
//! figures show them) with the pile lattice's band diagrams beside them (Figs. 12, 16, 17),
//! the barrier's own insertion loss and the statement of its approximation, plus the tables.

use super::plot::{line_chart_svg, PlotError, Scale, Series};
use crate::criteria::vc::{vc_limit_m_per_s, VC_LETTERS};
use crate::doc::predict_ground::PredictGroundDoc;
use std::fmt::Write as _;

/// Renders the document.
/// `diagrams`: band-diagram SVGs of the barriers, drawn beside the VC plot.
pub fn render(doc: &PredictGroundDoc, diagrams: &[&str]) -> Result<String, PlotError> {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>metrovib ground \
         prediction</title><style>body{{font-family:sans-serif;margin:2em;max-width:1450px}}\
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
    match &doc.snapshot {
        None => h += "<p>Model: the site's nominal parameters (no calibration snapshot).</p>",
        Some(sn) => {
            let _ = write!(
                h,
                "<p><b>Calibrated model:</b> snapshot <code>{}</code> ({} estimator, created {}, \
                 measured on {} track, misfit {:.2} dB, inputs hash <code>{}</code>). Applied: \
                 the irregularity correction to every scenario, the soil loss factor as the path \
                 term −27.29·f·(η − η0)·r/c (η0 = {:.3}, r = {:.1} m, c = {:.0} m/s), the track \
                 damping only to the scenario on the measured track.</p><table><tr>\
                 <th>parameter</th><th>value</th><th>std</th><th>unit</th></tr>",
                super::html::esc(&sn.file),
                super::html::esc(&sn.estimator),
                super::html::esc(&sn.created_utc),
                super::html::esc(sn.variant.as_deref().unwrap_or("an unrecorded")),
                sn.misfit_db,
                super::html::esc(&sn.inputs_hash),
                sn.eta0,
                sn.r_m,
                sn.c_m_s
            );
            for (name, v, sd, unit) in &sn.parameters {
                let _ = write!(
                    h,
                    "<tr><td>{}</td><td>{v:.4}</td><td>{sd:.4}</td><td>{}</td></tr>",
                    super::html::esc(name),
                    super::html::esc(unit)
                );
            }
            h += "</table>";
        }
    }
    let hist: Vec<Series> = doc
        .scenarios
        .iter()
        .map(|s| Series {
            label: s.name.clone(),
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
            label: s.name.clone(),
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
                label: format!("{} vs {} at receiver", d.scenario, d.reference),
                points: d.bands.iter().map(|b| (b.nominal_hz, b.receiver_db)).collect(),
            });
            // A pile scenario against its own track has no source IL (the barrier is on the
            // path): leave that line out.
            if d.bands.iter().any(|b| b.source_db != 0.0) {
                il.push(Series {
                    label: format!(
                        "{} vs {} source (total support force)",
                        d.scenario, d.reference
                    ),
                    points: d.bands.iter().map(|b| (b.nominal_hz, b.source_db)).collect(),
                });
            }
        }
        h += &line_chart_svg(
            "Insertion loss (positive = quieter)",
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
            label: s.name.clone(),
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
    h += "<div style=\"display:flex;flex-wrap:wrap;gap:1em;align-items:flex-start\"><div>";
    h += &line_chart_svg(
        "Vertical velocity per 1/3-octave band against the VC curves",
        "band (Hz)",
        "velocity RMS (µm/s)",
        &vc,
        Scale::Log,
        Scale::Log,
    )?;
    h += "</div>";
    for d in diagrams {
        let _ = write!(h, "<div>{d}</div>");
    }
    h += "</div>";
    if !doc.barriers.is_empty() {
        h += &barrier_section(doc);
    }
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
        let _ = write!(h, "<th>IL {} vs {}</th>", d.scenario, d.reference);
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
    h += "</table>";
    if !doc.notes.is_empty() {
        h += "<h2>Notes</h2><ul>";
        for n in &doc.notes {
            let _ = write!(h, "<li>{}</li>", super::html::esc(n));
        }
        h += "</ul>";
    }
    h += "</body></html>";
    Ok(h)
}

/// The barriers: their geometry, gaps, 2D insertion loss with and without the energy passing
/// under the tips, and the plain statement of the approximation.
fn barrier_section(doc: &PredictGroundDoc) -> String {
    let mut h = String::from(
        "<h2>Row-pile barriers</h2><p><b>This is an approximation of a 3D pile–soil \
         interaction.</b> Each wavenumber component (along the rows) of the ground transfer from \
         the tunnel to a receiver behind the rows is scaled by the transmission of a 2D model: \
         infinitely long piles in one soil layer, a plane wave crossing N rows (finite-element \
         supercell with absorbing ends). Vertical motion takes the out-of-plane family at the \
         wave's angle of incidence, lateral motion in-plane P at normal incidence; the \
         transmission is energy-averaged over each solve frequency's part of the band and its \
         phase dropped. Neglected: waves passing under the finite piles (estimated below from \
         the Rayleigh wave of a half-space of the matrix soil: the fraction of its energy below the tips, and the \
         insertion loss if that fraction passes unattenuated), the layering at the rows, \
         reflection back towards the tunnel and in-plane mode conversion.</p>",
    );
    for b in &doc.barriers {
        let _ = write!(
            h,
            "<h3>{}</h3><p>{} rows, a = {} m, first row {} m from the centreline (strip \
             {:.2}–{:.2} m), piles {} m long; matrix soil layer {} (Vs {:.0} m/s), loss factor \
             {:.3}; angles sin θ = {:?} ({} beyond); {} sub-frequencies; under-the-tips leak {}. \
             Band gaps: {}.</p><table><tr><th>band (Hz)</th><th>IL 2D, normal incidence \
             (dB)</th><th>energy below tips</th><th>IL with the leak (dB)</th></tr>",
            super::html::esc(b.pile),
            b.rows,
            b.lattice_constant_m,
            b.first_row_x_m,
            b.strip_m[0],
            b.strip_m[1],
            b.pile_length_m,
            b.matrix_layer,
            b.matrix_vs_m_s,
            b.loss_factor,
            b.sin_theta,
            b.beyond_cone,
            b.sub_frequencies,
            if b.depth_leak_applied { "applied" } else { "reported only" },
            b.gaps_text()
        );
        for r in &b.bands {
            let _ = write!(
                h,
                "<tr><td>{}</td><td>{:.1}</td><td>{:.3}</td><td>{:.1}</td></tr>",
                r.nominal_hz, r.il_2d_db, r.fraction_below_tips, r.il_with_leak_db
            );
        }
        h += "</table>";
    }
    h
}
