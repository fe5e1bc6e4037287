//! The `metrovib.calibrate/1` document of a batch run (estimates, diagnostics, passages,
//! recovered irregularity against the site spectrum and FRA class 6) and its terminal summary.

use super::{CalibrateOptions, SiteModel};
use crate::calibrate::{FitResult, ForwardModel, NoiseModel, PassageObs};
use crate::doc::calibrate::{CalibrateDoc, ParamDoc, PassageDoc, RoughnessDoc, CALIBRATE_SCHEMA};
use crate::units::TimestampNs;
use anyhow::{anyhow, Result};

fn utc(ns: i64) -> String {
    TimestampNs(ns).to_utc_string()
}

#[allow(clippy::too_many_arguments)]
pub(super) fn document(
    sm: &SiteModel,
    o: &CalibrateOptions,
    model: &ForwardModel,
    fit: &FitResult,
    noise: &NoiseModel,
    passages: &[PassageObs],
    inputs_hash: &str,
    notes: Vec<String>,
) -> Result<CalibrateDoc> {
    let v_ref = sm.site.model()?.train.speed_m_s();
    let recovered = model.recovered_roughness_db(&fit.u, v_ref);
    let prior = model.recovered_roughness_db(&model.params.prior_internal(), v_ref);
    let fra = crate::model::irregularity::FraVertical::class(6)
        .map_err(|e| anyhow!("FRA class 6: {e}"))?;
    let (n_lo, n_hi) = crate::dsp::octave::band_range(sm.band_lo_hz, sm.band_hi_hz)
        .ok_or_else(|| anyhow!("bands"))?;
    let fra_rms = crate::model::irregularity::frequency_band_rms(&fra, v_ref, n_lo, n_hi)
        .map_err(|e| anyhow!("FRA band levels: {e}"))?;
    Ok(CalibrateDoc {
        schema: CALIBRATE_SCHEMA,
        metrovib_version: env!("CARGO_PKG_VERSION"),
        site_id: sm.site.id.clone(),
        variant: o.variant.clone(),
        recordings: o.recordings.iter().map(|p| p.display().to_string()).collect(),
        transfer_cache_hash: sm.transfer.hash(),
        inputs_hash: inputs_hash.to_string(),
        c_m_s: model.tables.c_m_s,
        eta0: model.tables.eta0,
        reference_speed_m_s: v_ref,
        parameters: model
            .params
            .params
            .iter()
            .enumerate()
            .map(|(k, p)| ParamDoc {
                name: p.name.clone(),
                value: fit.values[k],
                std: fit.std[k],
                unit: p.unit.clone(),
                prior: p.prior,
                prior_std_internal: p.prior_std,
            })
            .collect(),
        misfit_db_before: fit.misfit_db_before,
        misfit_db_after: fit.misfit_db_after,
        condition_number: fit.diagnostics.condition_number,
        identifiable: fit.diagnostics.identifiable,
        confounded: fit.diagnostics.confounded.clone(),
        warnings: fit.diagnostics.warnings.clone(),
        iterations: fit.iterations,
        converged: fit.converged,
        sigma_db: model
            .tables
            .bands
            .iter()
            .zip(&noise.sigma_db)
            .map(|(b, s)| (b.nominal_hz, *s))
            .collect(),
        passages: passages
            .iter()
            .zip(&fit.offsets_db)
            .map(|(p, off)| PassageDoc {
                id: p.id.clone(),
                time_utc: utc(p.time_ns),
                speed_m_s: p.speed_m_s,
                speed_source: p.speed_source,
                tube: p.tube,
                observations: p.obs.len(),
                event_correction_db: p.event_correction_db,
                offset_db: *off,
            })
            .collect(),
        roughness: model
            .tables
            .bands
            .iter()
            .enumerate()
            .map(|(b, band)| RoughnessDoc {
                nominal_hz: band.nominal_hz,
                wavelength_m: v_ref / band.center_hz,
                site_db: prior[b],
                recovered_db: recovered[b],
                fra_class6_db: fra_rms
                    .get(b)
                    .map(|(_, r)| 20.0 * (r / 1e-6).max(1e-30).log10())
                    .unwrap_or(f64::NAN),
            })
            .collect(),
        notes,
        snapshot: None,
    })
}
