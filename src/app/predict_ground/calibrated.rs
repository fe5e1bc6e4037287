//! `predict ground --snapshot latest|FILE`: a what-if prediction with the
//! calibrated θ of a snapshot. What carries over, and how:
//!
//! * **Irregularity** ΔL_R(λ) (nodes, or level + short-wave slope): a property of the site's
//!   rails, applied to every scenario's irregularity spectrum before the passage is simulated
//!   (`PassageOptions::roughness_correction`), so the dynamic forces follow it and the
//!   quasi-static axle loads do not.
//! * **Soil loss factor** η: a property of the ground, applied to every scenario as the
//!   forward model's path term ΔL_η = −27.29·f·(η − η0)·r/c on the receiver spectrum (the
//!   transfer cache itself is at the site's η; README "Calibration").
//! * **FST spring and fastener damping**: properties of the measured track. They are applied
//!   only to the scenario on the snapshot's own variant (its `variant`); a designed track
//!   (a softer slab) keeps its design damping. A snapshot without a variant applies none.
//!
//! App wiring (anyhow).

use crate::app::calibration_model::tables::path_constants;
use crate::calibrate::{ParamKind, Snapshot};
use crate::config::Site;
use crate::doc::predict_ground::SnapshotDoc;
use crate::model::irregularity::RoughnessCorrection;
use crate::model::passage::TrackVariant;
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// Which snapshot.
#[derive(Debug, Clone, PartialEq)]
pub enum SnapshotChoice {
    /// The newest readable one under `<site>/snapshots/`.
    Latest,
    File(PathBuf),
}

impl SnapshotChoice {
    pub fn parse(text: &str) -> SnapshotChoice {
        if text == "latest" {
            SnapshotChoice::Latest
        } else {
            SnapshotChoice::File(PathBuf::from(text))
        }
    }
}

/// The calibrated quantities a prediction uses.
#[derive(Debug, Clone)]
pub struct Calibrated {
    pub roughness: RoughnessCorrection,
    pub soil_loss_factor: Option<f64>,
    pub fst_spring_damping_n_s_m: Option<f64>,
    pub fastener_damping_n_s_m: Option<f64>,
    pub doc: SnapshotDoc,
}

/// Loads the snapshot `choice` of `site`.
pub fn load(site: &Site, choice: &SnapshotChoice) -> Result<(PathBuf, Snapshot)> {
    match choice {
        SnapshotChoice::Latest => crate::app::calibration_model::snapshot_files::latest(&site.dir)?
            .with_context(|| {
                format!(
                    "--snapshot latest: no readable snapshot under {} (run `metrovib calibrate` \
                     or the daemon with [calibration] first)",
                    site.dir.join("snapshots").display()
                )
            }),
        SnapshotChoice::File(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("--snapshot {}: reading", p.display()))?;
            let s = Snapshot::from_toml(&text)
                .with_context(|| format!("--snapshot {}", p.display()))?;
            Ok((p.clone(), s))
        }
    }
}

/// The calibrated quantities of `snap` for receiver `x_r_m` and tube lateral position
/// `tube_x_m` of `site`.
pub fn calibrated(
    site: &Site,
    path: &Path,
    snap: &Snapshot,
    tube_x_m: f64,
    x_r_m: f64,
) -> Result<Calibrated> {
    if snap.site_id != site.id {
        bail!(
            "--snapshot {}: it belongs to site {:?}, not {:?}",
            path.display(),
            snap.site_id,
            site.id
        );
    }
    let mut roughness = RoughnessCorrection::default();
    let (mut eta, mut fst, mut fastener) = (None, None, None);
    for p in &snap.parameters {
        match &p.kind {
            ParamKind::RoughnessNode { wavelength_m } => {
                roughness.nodes.push((*wavelength_m, p.value))
            }
            ParamKind::RoughnessLevel => roughness.level_db = p.value,
            ParamKind::RoughnessShortWave { switch_wavelength_m } => {
                roughness.short_wave = Some((*switch_wavelength_m, p.value))
            }
            ParamKind::SoilLossFactor => eta = Some(p.value),
            ParamKind::FstSpringDamping => fst = Some(p.value),
            ParamKind::FastenerDamping => fastener = Some(p.value),
        }
    }
    roughness.nodes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let depth = site.model()?.tunnel.axis_depth_m();
    let (c, eta0) = path_constants(site.model()?, depth);
    let r = ((x_r_m - tube_x_m).powi(2) + depth * depth).sqrt();
    Ok(Calibrated {
        roughness,
        soil_loss_factor: eta,
        fst_spring_damping_n_s_m: fst,
        fastener_damping_n_s_m: fastener,
        doc: SnapshotDoc {
            file: path.display().to_string(),
            created_utc: snap.created_utc.clone(),
            estimator: snap.estimator.clone(),
            variant: snap.variant.clone(),
            inputs_hash: snap.inputs_hash.clone(),
            misfit_db: snap.misfit_db,
            parameters: snap
                .parameters
                .iter()
                .map(|p| (p.name.clone(), p.value, p.std, p.unit.clone()))
                .collect(),
            eta0,
            c_m_s: c,
            r_m: r,
        },
    })
}

impl Calibrated {
    /// The site model a scenario on `track` runs with: the snapshot's damping when `track` is
    /// the snapshot's variant.
    pub fn model_for(
        &self,
        site: &crate::model::site::ModelSite,
        track: TrackVariant,
    ) -> crate::model::site::ModelSite {
        let mut m = site.clone();
        if self.doc.variant.as_deref() == Some(track.name()) {
            if let Some(c) = self.fastener_damping_n_s_m {
                m.track.fastener_damping_n_s_m = c;
            }
            if let (TrackVariant::Fst(id), Some(c)) = (track, self.fst_spring_damping_n_s_m) {
                if let Some(f) = m.fst.iter_mut().find(|f| f.id == id) {
                    f.isolator_damping_n_s_m = c;
                }
            }
        }
        m
    }

    /// The soil path term at `f_hz`, dB.
    pub fn path_db(&self, f_hz: f64) -> f64 {
        self.soil_loss_factor.map_or(0.0, |eta| {
            -27.29 * f_hz * (eta - self.doc.eta0) * self.doc.r_m / self.doc.c_m_s
        })
    }
}
