//! `metrovib predict ground`: the full chain on a site — the train–track passage of each
//! scenario's track (ordinary, CFST, SFST), its support forces carried through the cached 2.5D
//! ground transfer table to a surface receiver, optionally through a row-pile barrier
//! (`sfst+piles`, `sfst+hollow-piles`: [`pile_scenarios`]) — as a `metrovib.predict-ground/1`
//! document (band levels, RMS/peak acceleration, VC class, insertion loss at the receiver
//! against ordinary track and at the source, the barrier's own insertion loss) and an HTML
//! report (`report::ground`).

pub mod calibrated;
pub mod pile_scenarios;

use super::transfer_cache;
use crate::config::Site;
use crate::criteria::assess::vc_class_coverage;
use crate::doc::predict_ground::{
    GroundBand, GroundScenario, IlBand, InsertionLossDoc, PredictGroundDoc, TableInfo,
    PREDICT_GROUND_SCHEMA,
};
use crate::dsp::{BandMethod, BandSpectrum};
use crate::model::chain::{predict_through, ScenarioPrediction, TableSpec};
use crate::model::passage::{simulate, track_model, Passage, PassageOptions, TrackVariant};
use anyhow::{bail, Context, Result};
use pile_scenarios::{site_barrier, BarrierSettings, Scenario, SiteBarrier};
use std::path::PathBuf;

/// Options of a run.
#[derive(Debug, Clone)]
pub struct GroundPredictOptions {
    pub site: PathBuf,
    pub scenarios: Vec<Scenario>,
    /// Receiver lateral position, m (must be a table receiver).
    pub receiver_x_m: f64,
    /// Tube the train runs in (0 = near side).
    pub tube: usize,
    pub passage: PassageOptions,
    pub spec: TableSpec,
    /// Build a missing or stale cache (otherwise refuse it).
    pub build: bool,
    /// The barrier model of the pile scenarios.
    pub barrier: BarrierSettings,
    /// A calibration snapshot whose θ the prediction uses.
    pub snapshot: Option<calibrated::SnapshotChoice>,
}

/// The strictest VC class of velocity band levels.
pub fn vc_class(bands: &[crate::model::chain::BandLevel]) -> Option<String> {
    let spectrum = BandSpectrum {
        bands: bands
            .iter()
            .filter_map(|b| crate::dsp::octave::Band::from_nominal(b.nominal_hz))
            .collect(),
        accel_rms: vec![0.0; bands.len()],
        velocity_rms: bands.iter().map(|b| b.velocity_rms_m_s).collect(),
        resolved: vec![true; bands.len()],
        method: vec![BandMethod::Fft; bands.len()],
    };
    vc_class_coverage(&spectrum).map(|(c, _)| c)
}

fn scenario_doc(sc: &Scenario, s: &ScenarioPrediction) -> Result<GroundScenario> {
    let r = s.receivers.first().context("no receiver in the prediction")?;
    let rms_x = (r.accel_x_m_s2.iter().map(|a| a * a).sum::<f64>()
        / r.accel_x_m_s2.len().max(1) as f64)
        .sqrt();
    Ok(GroundScenario {
        name: sc.name(),
        track: sc.track.name(),
        piles: sc.piles.map(|k| k.name()),
        natural_frequency_hz: s.natural_frequency_hz,
        speed_m_s: s.speed_m_s,
        receiver_x_m: r.receiver_x_m,
        tube: s.tube,
        rms_accel: r.rms_accel_m_s2,
        peak_accel: r.peak_accel_m_s2,
        rms_accel_x: rms_x,
        vc_class: vc_class(&r.bands),
        bands: r
            .bands
            .iter()
            .zip(&s.total_force_bands)
            .map(|(b, (_, f))| GroundBand {
                nominal_hz: b.nominal_hz,
                accel_db: b.accel_db,
                velocity_rms: b.velocity_rms_m_s,
                total_force_db: *f,
            })
            .collect(),
        dt_s: r.dt_s,
        accel_history: r.accel_m_s2.clone(),
    })
}

fn il_doc(reference: &GroundScenario, s: &GroundScenario) -> InsertionLossDoc {
    InsertionLossDoc {
        scenario: s.name.clone(),
        reference: reference.name.clone(),
        bands: reference
            .bands
            .iter()
            .zip(&s.bands)
            .map(|(a, b)| IlBand {
                nominal_hz: a.nominal_hz,
                receiver_db: a.accel_db - b.accel_db,
                source_db: a.total_force_db - b.total_force_db,
            })
            .collect(),
    }
}

/// Runs the scenarios and builds the document and the report.
pub fn run(opts: &GroundPredictOptions) -> Result<(PredictGroundDoc, String)> {
    let site =
        Site::load(&opts.site).with_context(|| format!("loading site {}", opts.site.display()))?;
    site.model()?;
    let dir = transfer_cache::site_dir(&opts.site);
    if opts.scenarios.is_empty() {
        bail!("--scenarios: at least one of ordinary, cfst, sfst (each optionally +piles or +hollow-piles)");
    }
    let table = if opts.build {
        transfer_cache::load_or_build(&dir, &site, &opts.spec, true)?
    } else {
        transfer_cache::load(&dir, &site, &opts.spec)?
    };
    let ri = table.receiver_index(opts.receiver_x_m).with_context(|| {
        format!(
            "--receiver {} m is not in the transfer table (receivers {:?} m); rebuild the table \
             with it or pick one of those",
            opts.receiver_x_m,
            table.receivers_x_m()
        )
    })?;
    let speed = opts.passage.speed_m_s.unwrap_or(site.model()?.train.speed_m_s());
    // One passage per distinct track, one barrier per distinct pile kind.
    let mut tracks: Vec<TrackVariant> = Vec::new();
    let mut kinds = Vec::new();
    for sc in &opts.scenarios {
        if !tracks.contains(&sc.track) {
            tracks.push(sc.track);
        }
        if let Some(k) = sc.piles.filter(|k| !kinds.contains(k)) {
            kinds.push(k);
        }
    }
    for &v in &tracks {
        let (vc, which) = track_model(site.model()?, v)?.critical_speed();
        if speed >= vc {
            bail!(
                "speed {speed} m/s is above the critical speed {vc:.1} m/s of {} ({which})",
                v.name()
            );
        }
    }
    let barriers: Vec<SiteBarrier> = kinds
        .iter()
        .map(|&k| site_barrier(&site, &table, k, &opts.barrier))
        .collect::<Result<_>>()?;
    let mut notes = Vec::new();
    if let Some(b) = barriers.first() {
        let [front, back] = b.doc.strip_m;
        let x = table.receivers_x_m()[ri];
        if x <= front {
            notes.push(format!(
                "the receiver at {x} m is in front of the pile rows ({front}–{back} m): the pile \
                 scenarios equal their tracks there (reflection from the rows is neglected)"
            ));
        }
    }
    let cal = match &opts.snapshot {
        None => None,
        Some(choice) => {
            let (path, snap) = calibrated::load(&site, choice)?;
            let sec = table.tube_x_m.len().checked_sub(1 + opts.tube).context("--tube")?;
            let c = calibrated::calibrated(
                &site,
                &path,
                &snap,
                table.tube_x_m[sec],
                table.receivers_x_m()[ri],
            )?;
            if c.doc.variant.is_none() {
                notes.push(format!(
                    "snapshot {} records no track variant: its damping is not applied",
                    c.doc.file
                ));
            }
            Some(c)
        }
    };
    let mut passages: Vec<(TrackVariant, Passage)> = Vec::new();
    for &v in &tracks {
        let p = match &cal {
            None => simulate(site.model()?, v, &opts.passage),
            Some(c) => {
                let po = PassageOptions {
                    roughness_correction: Some(c.roughness.clone()),
                    ..opts.passage.clone()
                };
                simulate(&c.model_for(site.model()?, v), v, &po)
            }
        }
        .with_context(|| format!("passage on {} track", v.name()))?;
        passages.push((v, p));
    }
    let path_db = |f: f64| cal.as_ref().map_or(0.0, |c| c.path_db(f));
    let gain: Option<crate::model::chain::PathGainDb> =
        if cal.as_ref().is_some_and(|c| c.soil_loss_factor.is_some()) {
            Some(&path_db)
        } else {
            None
        };
    let mut scenarios = Vec::new();
    for sc in &opts.scenarios {
        let p = passages
            .iter()
            .find(|(v, _)| *v == sc.track)
            .map(|(_, p)| p)
            .context("a scenario's passage is missing")?;
        let bf = match sc.piles {
            None => None,
            Some(k) => Some(
                &barriers
                    .iter()
                    .find(|b| b.kind == k)
                    .context("a scenario's barrier is missing")?
                    .factors,
            ),
        };
        let pred = predict_through(&table, p, opts.tube, &[ri], bf, gain)?;
        scenarios.push(scenario_doc(sc, &pred)?);
    }
    let mut insertion_loss: Vec<InsertionLossDoc> =
        match scenarios.iter().find(|s| s.name == "ordinary") {
            None => Vec::new(),
            Some(o) => {
                scenarios.iter().filter(|s| s.name != "ordinary").map(|s| il_doc(o, s)).collect()
            }
        };
    for s in scenarios.iter().filter(|s| s.piles.is_some()) {
        if let Some(r) = scenarios.iter().find(|r| r.piles.is_none() && r.track == s.track) {
            insertion_loss.push(il_doc(r, s));
        }
    }
    let doc = PredictGroundDoc {
        schema: PREDICT_GROUND_SCHEMA,
        metrovib_version: env!("CARGO_PKG_VERSION"),
        site_id: site.id.clone(),
        receiver_x_m: table.receivers_x_m()[ri],
        tube: opts.tube,
        lines_per_band: opts.passage.lines_per_band,
        solver: opts.passage.solver.name(),
        window_half_length_m: opts.passage.window_half_length_m,
        record_s: 1.0 / opts.passage.df_hz,
        table: TableInfo {
            file: transfer_cache::cache_path(&dir, &opts.spec).display().to_string(),
            input_hash: table.input_hash().to_string(),
            band_lo_hz: table.spec.band_lo_hz,
            band_hi_hz: table.spec.band_hi_hz,
            n_omega: table.spec.n_omega,
            mesh_factor: table.spec.mesh_factor,
            pairs: table.n_pairs(),
        },
        scenarios,
        insertion_loss,
        barriers: barriers.iter().map(|b| b.doc.clone()).collect(),
        notes,
        snapshot: cal.map(|c| c.doc),
    };
    let diagrams: Vec<&str> = barriers.iter().filter_map(|b| b.diagram_svg.as_deref()).collect();
    let html = crate::report::ground::render(&doc, &diagrams)?;
    Ok((doc, html))
}
