//! The simulator's passage model: the full chain (`model::chain::predict_passage`: the
//! train–track passage with a fresh irregularity realisation, its support forces through the
//! transfer table to the receivers) for each planned passage, and the model-side truth (soil
//! damping, track damping, irregularity, the cache's input hash).
//!
//! Per passage: speed, seed and FRA k = k_site·10^(offset/10) (the roughness trend: the
//! irregularity PSD scales with k) go into `PassageOptions`; the static axle loads stay in
//! (a real passage has them). Direction: the model's train runs towards +y; a train in the
//! other direction is its mirror image about the receivers' section y = 0, which leaves the
//! vertical and lateral responses there unchanged, so the direction is a label (and the
//! tube, which the chain does model, is what differs).

use super::engine::{PassageModel, ReceiverRecord};
use super::truth::{FstTruth, ModelTruth, SoilTruth};
use crate::model::chain::{predict_passage, TransferTable};
use crate::model::passage::{PassageOptions, PassageSolver, TrackVariant};
use crate::model::sim::timetable::PlannedPassage;
use crate::model::site::ModelSite;
use crate::model::vehicle::TrainModel;
use anyhow::{anyhow, Context, Result};

/// The full chain as a [`PassageModel`].
pub struct ChainModel<'a> {
    site: &'a ModelSite,
    table: &'a TransferTable,
    variant: TrackVariant,
    base: PassageOptions,
    /// Position of the train midpoint at t = 0 (absolute y), m.
    y_mid0_m: f64,
}

impl<'a> ChainModel<'a> {
    /// `band` is the passage band range, Hz (within the table's).
    pub fn new(
        site: &'a ModelSite,
        table: &'a TransferTable,
        variant: TrackVariant,
        band: (f64, f64),
        lines_per_band: usize,
        solver: PassageSolver,
    ) -> Result<ChainModel<'a>> {
        let base = PassageOptions {
            band_lo_hz: band.0,
            band_hi_hz: band.1,
            lines_per_band,
            solver,
            ..PassageOptions::default()
        };
        let train = TrainModel::from_site(&site.train, &site.track).context("train")?;
        let ys: Vec<f64> = train.wheels().iter().map(|w| w.y_m).collect();
        let (lo, hi) =
            ys.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| (a.min(y), b.max(y)));
        if !lo.is_finite() {
            return Err(anyhow!("the train has no wheels"));
        }
        // `model::passage::prepare` starts the leading car's centre one window half-length plus
        // 20 m before the section: y_start = −(half window + 20 m). Checked against the
        // energy centroid of simulated passages in tests/it/simulate.rs.
        let y_start = -base.window_half_length_m - 20.0;
        Ok(ChainModel { site, table, variant, base, y_mid0_m: y_start + 0.5 * (lo + hi) })
    }
}

impl PassageModel for ChainModel<'_> {
    fn record_s(&self) -> f64 {
        1.0 / self.base.df_hz
    }

    fn pass_time_in_record_s(&self, speed_m_s: f64) -> f64 {
        -self.y_mid0_m / speed_m_s
    }

    fn simulate(&self, p: &PlannedPassage, receivers: &[usize]) -> Result<Vec<ReceiverRecord>> {
        let k_site = self.site.irregularity.k;
        let opts = PassageOptions {
            speed_m_s: Some(p.speed_m_s),
            seed: Some(p.seed),
            fra_k: Some(k_site * 10f64.powf(p.roughness_offset_db / 10.0)),
            ..self.base.clone()
        };
        let s = predict_passage(self.site, self.table, self.variant, p.tube, &opts, receivers)
            .with_context(|| format!("full-chain prediction of passage {}", p.index))?;
        Ok(s.receivers
            .into_iter()
            .map(|r| ReceiverRecord { dt_s: r.dt_s, z_m_s2: r.accel_m_s2, x_m_s2: r.accel_x_m_s2 })
            .collect())
    }
}

/// The model-side truth of a run.
pub fn model_truth(site: &ModelSite, table: &TransferTable, record_s: f64) -> ModelTruth {
    let (lo, hi) = table.band_range();
    ModelTruth {
        soil_layers: site
            .soil
            .layers
            .iter()
            .map(|l| SoilTruth {
                name: l.name.clone(),
                damping_ratio: l.damping_ratio,
                loss_factor: 2.0 * l.damping_ratio,
            })
            .collect(),
        fastener_damping_n_s_m: site.track.fastener_damping_n_s_m,
        rail_loss_factor: site.track.rail_loss_factor,
        fst: site
            .fst
            .iter()
            .map(|f| FstTruth {
                id: f.id.clone(),
                isolator_damping_n_s_m: f.isolator_damping_n_s_m,
                slab_loss_factor: f.slab_loss_factor,
            })
            .collect(),
        irregularity_spectrum: site.irregularity.spectrum.clone(),
        fra_class: site.irregularity.fra_class,
        fra_k_site: site.irregularity.k,
        transfer_cache_input_hash: table.input_hash().to_string(),
        transfer_cache_band_range_hz: [lo, hi],
        record_s,
    }
}
