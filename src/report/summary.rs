//! The terminal summaries the commands print: a few lines of text per document (`predict
//! track`, `predict ground`, `calibrate`) and the criteria catalogue. The replay and analyze
//! tables are `table`.

use crate::criteria::Criterion;
use crate::doc::calibrate::CalibrateDoc;
use crate::doc::predict_ground::PredictGroundDoc;
use crate::doc::predict_track::PredictTrackDoc;

/// The criteria catalogue, one line each: id, title, and whether the standard is withdrawn.
pub fn criteria_list(catalog: &[Criterion]) -> String {
    let mut txt = String::new();
    for c in catalog {
        txt +=
            &format!("{:<36} {}{}\n", c.id, c.title, if c.withdrawn { " [withdrawn]" } else { "" });
    }
    txt
}

/// The `predict track` summary: the natural frequency and, per band, the total support force
/// of the three tracks and the insertion losses of the floating slabs.
pub fn predict_track_summary(doc: &PredictTrackDoc) -> String {
    let mut txt = format!(
        "track {} at {:.2} m/s: natural frequency {}\n  band (Hz)  total force ordinary/cfst/sfst (dB re 1 N)  IL cfst  IL sfst\n",
        doc.track,
        doc.speed_m_s,
        doc.natural_frequency_hz.map_or("-".to_string(), |f| format!("{f:.2} Hz"))
    );
    for (i, il) in doc.insertion_loss_bands.iter().enumerate() {
        let l = |k: usize| doc.variants[k].total_force_bands[i].level_db;
        txt += &format!(
            "  {:>8} {:>8.1} {:>8.1} {:>8.1} {:>8.1} {:>8.1}\n",
            il.nominal_hz,
            l(0),
            l(1),
            l(2),
            il.cfst_db,
            il.sfst_db
        );
    }
    txt
}

/// A one-screen text summary.
pub fn predict_ground_summary(doc: &PredictGroundDoc) -> String {
    let mut t = format!(
        "receiver {} m (tube {}), table {}–{} Hz ({} pairs)\n  band (Hz)",
        doc.receiver_x_m, doc.tube, doc.table.band_lo_hz, doc.table.band_hi_hz, doc.table.pairs
    );
    let w: Vec<usize> = doc.scenarios.iter().map(|s| s.name.len().max(7)).collect();
    let il_names: Vec<String> = doc
        .insertion_loss
        .iter()
        .map(|il| format!("IL {}/{}", il.scenario, il.reference))
        .collect();
    let wil: Vec<usize> = il_names.iter().map(|n| n.len().max(11)).collect();
    for (s, w) in doc.scenarios.iter().zip(&w) {
        t += &format!(" {:>w$}", s.name);
    }
    for (n, w) in il_names.iter().zip(&wil) {
        t += &format!(" {n:>w$}");
    }
    t += "   (accel dB re 1e-6 m/s²; IL receiver / source dB)\n";
    let nb = doc.scenarios.first().map_or(0, |s| s.bands.len());
    for i in 0..nb {
        t += &format!("  {:>9}", doc.scenarios[0].bands[i].nominal_hz);
        for (s, w) in doc.scenarios.iter().zip(&w) {
            t += &format!(" {:>w$.1}", s.bands[i].accel_db);
        }
        for (il, w) in doc.insertion_loss.iter().zip(&wil) {
            let cell = format!("{:.1}/{:.1}", il.bands[i].receiver_db, il.bands[i].source_db);
            t += &format!(" {cell:>w$}");
        }
        t += "\n";
    }
    for s in &doc.scenarios {
        t += &format!(
            "  {}: f0 {}, rms {:.3e} m/s², peak {:.3e} m/s², VC class {}\n",
            s.name,
            s.natural_frequency_hz.map_or("-".into(), |f| format!("{f:.2} Hz")),
            s.rms_accel,
            s.peak_accel,
            s.vc_class.as_deref().unwrap_or("none (VC-A exceeded)")
        );
    }
    for b in &doc.barriers {
        t += &format!(
            "  barrier {}: {} rows at {:.2}–{:.2} m, {} m long, gaps: {}\n",
            b.pile,
            b.rows,
            b.strip_m[0],
            b.strip_m[1],
            b.pile_length_m,
            b.gaps_text()
        );
    }
    if let Some(s) = &doc.snapshot {
        t += &format!(
            "  calibrated with snapshot {} ({}, {}, variant {}, misfit {:.2} dB)\n",
            s.file,
            s.estimator,
            s.created_utc,
            s.variant.as_deref().unwrap_or("unknown"),
            s.misfit_db
        );
    }
    for n in &doc.notes {
        t += &format!("  note: {n}\n");
    }
    t
}

/// The terminal summary of a batch run.
pub fn calibrate_summary(d: &CalibrateDoc) -> String {
    let mut s = format!(
        "calibrate {} ({}): {} passages, misfit {:.2} → {:.2} dB, cond(JᵀWJ) {:.3e}, {}\n",
        d.site_id,
        d.variant,
        d.passages.len(),
        d.misfit_db_before,
        d.misfit_db_after,
        d.condition_number,
        if d.identifiable { "identifiable" } else { "NOT IDENTIFIABLE" }
    );
    for p in &d.parameters {
        s.push_str(&format!("  {:<24} {:>12.5} ± {:<10.5} {}\n", p.name, p.value, p.std, p.unit));
    }
    for w in &d.warnings {
        s.push_str(&format!("warning: {w}\n"));
    }
    if let Some(p) = &d.snapshot {
        s.push_str(&format!("snapshot: {p}\n"));
    }
    s
}
