//! `metrovib predict track`: the train–track model of the reference paper on a site — the FST
//! natural frequency, rail receptances, wheel–rail forces, support-force time histories and
//! 1/3-octave levels, and the insertion loss of CFST and SFST against ordinary track — as a
//! `metrovib.predict-track/1` document and an HTML report.

use crate::config::Site;
use crate::doc::predict_track::{
    BandLevel, InsertionLoss, PredictTrackDoc, ReceptanceEntry, TimeHistory, VariantSummary,
    WheelForceLine, PREDICT_TRACK_SCHEMA,
};
use crate::model::passage::{simulate, track_model, Passage, PassageOptions, TrackVariant};
use crate::report::plot::{line_chart_svg, Scale, Series};
use anyhow::{Context, Result};
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Debug, Clone)]
pub struct PredictOptions {
    pub site: PathBuf,
    pub track: TrackVariant,
    pub passage: PassageOptions,
    /// Frequencies of the reported point and moving receptances, Hz.
    pub receptance_freqs_hz: Vec<f64>,
}

fn levels(v: &[(crate::dsp::Band, f64)]) -> Vec<BandLevel> {
    v.iter().map(|(b, l)| BandLevel { nominal_hz: b.nominal_hz, level_db: *l }).collect()
}

fn summary(p: &Passage) -> VariantSummary {
    VariantSummary {
        track: p.variant.name(),
        natural_frequency_hz: p.natural_frequency_hz,
        support_force_bands: levels(&p.support_force_bands),
        total_force_bands: levels(&p.total_force_bands),
    }
}

/// Runs the three variants (the chosen one in detail) and builds the document.
pub fn run(opts: &PredictOptions) -> Result<(PredictTrackDoc, String)> {
    let site =
        Site::load(&opts.site).with_context(|| format!("loading site {}", opts.site.display()))?;
    let variants = [TrackVariant::Ordinary, TrackVariant::Fst("cfst"), TrackVariant::Fst("sfst")];
    // Check every variant's critical speed before any expensive run, so bad input fails fast.
    let speed = opts.passage.speed_m_s.unwrap_or(site.model()?.train.speed_m_s());
    for v in variants {
        let (vc, which) = track_model(site.model()?, v)?.critical_speed();
        if speed >= vc {
            anyhow::bail!(
                "--speed {speed} m/s is above the critical speed {vc:.1} m/s of the {} track ({which})",
                v.name()
            );
        }
    }
    let mut runs = Vec::new();
    for v in variants {
        runs.push(
            simulate(site.model()?, v, &opts.passage)
                .with_context(|| format!("track {}", v.name()))?,
        );
    }
    let main = runs.iter().find(|p| p.variant == opts.track).unwrap_or(&runs[0]);
    let tm = track_model(site.model()?, opts.track)?;
    let v = main.speed_m_s;
    let mut receptance = Vec::new();
    for &f in &opts.receptance_freqs_hz {
        let w = 2.0 * PI * f;
        let p = tm.rail_receptance_point(w)?;
        receptance.push(ReceptanceEntry {
            freq_hz: f,
            kind: "point",
            offset_m: 0.0,
            re: p.re,
            im: p.im,
        });
        let m = tm.moving_receptance(w, v, &[0.0])?;
        let a = m.same_rail[0];
        receptance.push(ReceptanceEntry {
            freq_hz: f,
            kind: "moving",
            offset_m: 0.0,
            re: a.re,
            im: a.im,
        });
    }
    let wheel_forces = main
        .wheel_forces
        .omega_f
        .iter()
        .zip(&main.wheel_forces.forces)
        .zip(&main.roughness_m)
        .map(|((w, f), r)| WheelForceLine {
            freq_hz: w / (2.0 * PI),
            roughness_m: *r,
            force_n: f.first().map_or(0.0, |z| z.norm()),
            force_rms_wheels_n: (f.iter().map(|z| z.norm_sqr()).sum::<f64>()
                / f.len().max(1) as f64)
                .sqrt(),
        })
        .collect();
    let total = |i: usize| &runs[i].total_force_bands;
    let insertion_loss_bands = total(0)
        .iter()
        .zip(total(1))
        .zip(total(2))
        .map(|(((b, o), (_, c)), (_, s))| InsertionLoss {
            nominal_hz: b.nominal_hz,
            cfst_db: o - c,
            sfst_db: o - s,
        })
        .collect();
    let time_history = main
        .support
        .points
        .iter()
        .enumerate()
        .filter(|(_, p)| matches!(p.side, crate::model::track::RailSide::Left))
        .min_by(|a, b| a.1.y_m.abs().total_cmp(&b.1.y_m.abs()))
        .map(|(i, p)| TimeHistory {
            y_m: p.y_m,
            side: "left".into(),
            dt_s: main.support.dt_s,
            force_n: main.support.histories[i].clone(),
        });
    let doc = PredictTrackDoc {
        schema: PREDICT_TRACK_SCHEMA,
        metrovib_version: env!("CARGO_PKG_VERSION"),
        site_id: site.id.clone(),
        track: opts.track.name(),
        speed_m_s: v,
        critical_speed_m_s: tm.critical_speed().0,
        natural_frequency_hz: main.natural_frequency_hz,
        lines_per_band: opts.passage.lines_per_band,
        window_half_length_m: opts.passage.window_half_length_m,
        receptance,
        wheel_forces,
        support_force_bands: levels(&main.support_force_bands),
        total_force_bands: levels(&main.total_force_bands),
        insertion_loss_bands,
        variants: runs.iter().map(summary).collect(),
        time_history,
    };
    let html = render(&doc)?;
    Ok((doc, html))
}

fn render(doc: &PredictTrackDoc) -> Result<String> {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>metrovib track \
         prediction</title><style>body{{font-family:sans-serif;margin:2em;max-width:1000px}}\
         table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:.2em .5em;\
         text-align:right}}</style></head><body><h1>Train–track prediction: {} track, site {}</h1>\
         <p>Speed {:.2} m/s (critical speed {:.0} m/s); FST natural frequency {}; {} excitation \
         line(s) per 1/3-octave band; support window ±{:.0} m around the receiver. Model: \
         6-car train (17 DOF per car), rails on discrete fasteners (closed-form Floquet kernels), \
         Kirchhoff slab (Ritz, free edges) on steel springs, FRA irregularity (paper §2.1). \
         metrovib {} (schema {}).</p>",
        doc.track,
        doc.site_id,
        doc.speed_m_s,
        doc.critical_speed_m_s,
        doc.natural_frequency_hz
            .map_or("– (ordinary track)".to_string(), |f| format!("{f:.2} Hz")),
        doc.lines_per_band,
        doc.window_half_length_m,
        doc.metrovib_version,
        doc.schema
    );
    let wf: Vec<(f64, f64)> =
        doc.wheel_forces.iter().map(|l| (l.freq_hz, l.force_rms_wheels_n)).collect();
    h += &line_chart_svg(
        "Wheel–rail force (RMS over wheels) per excitation line",
        "frequency (Hz)",
        "force amplitude (N)",
        &[Series { label: doc.track.to_string(), points: wf }],
        Scale::Log,
        Scale::Log,
    )?;
    if let Some(t) = &doc.time_history {
        let pts: Vec<(f64, f64)> =
            t.force_n.iter().enumerate().map(|(i, f)| (i as f64 * t.dt_s, *f / 1e3)).collect();
        h += &line_chart_svg(
            &format!("Support force at y = {:.2} m ({} rail)", t.y_m, t.side),
            "time (s)",
            "force (kN)",
            &[Series { label: doc.track.to_string(), points: pts }],
            Scale::Linear,
            Scale::Linear,
        )?;
    }
    let series: Vec<Series> = doc
        .variants
        .iter()
        .map(|v| Series {
            label: v.track.to_string(),
            points: v.total_force_bands.iter().map(|b| (b.nominal_hz, b.level_db)).collect(),
        })
        .collect();
    h += &line_chart_svg(
        "Total support force on the base, 1/3-octave bands",
        "band (Hz)",
        "level (dB re 1 N)",
        &series,
        Scale::Log,
        Scale::Linear,
    )?;
    let il = vec![
        Series {
            label: "CFST".into(),
            points: doc.insertion_loss_bands.iter().map(|b| (b.nominal_hz, b.cfst_db)).collect(),
        },
        Series {
            label: "SFST".into(),
            points: doc.insertion_loss_bands.iter().map(|b| (b.nominal_hz, b.sfst_db)).collect(),
        },
    ];
    h += &line_chart_svg(
        "Insertion loss against ordinary track (positive = less force)",
        "band (Hz)",
        "insertion loss (dB)",
        &il,
        Scale::Log,
        Scale::Linear,
    )?;
    h += "<h2>Insertion loss (dB)</h2><table><tr><th>band (Hz)</th><th>CFST</th><th>SFST</th></tr>";
    for b in &doc.insertion_loss_bands {
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{:.1}</td><td>{:.1}</td></tr>",
            b.nominal_hz, b.cfst_db, b.sfst_db
        );
    }
    h += "</table><h2>Rail receptances (m/N)</h2><table><tr><th>f (Hz)</th><th>kind</th><th>Re</th><th>Im</th></tr>";
    for r in &doc.receptance {
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{:.3e}</td><td>{:.3e}</td></tr>",
            r.freq_hz, r.kind, r.re, r.im
        );
    }
    h += "</table></body></html>";
    Ok(h)
}
