//! A synthetic calibration problem shared by the calibration tests and the bench: analytic
//! tables (a slab resonance whose damping is a parameter, a power-law irregularity, geometric
//! spreading), passages generated from the forward model with known θ, seeded noise.
#![allow(dead_code)]

use metrovib::calibrate::{
    default_params, BandInfo, ForwardModel, GridTable, Nominal, Obs, ParamSet, PassageObs,
    RoughnessSpec, SpeedSource, Tables,
};
use metrovib::dsp::octave::{band_range, bands};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub const ETA0: f64 = 0.06;
pub const C_FST0: f64 = 3.0e4;
pub const C_R0: f64 = 5.0e4;
pub const F_SLAB: f64 = 10.0;
pub const DEPTH_M: f64 = 15.0;
pub const C_M_S: f64 = 250.0;

pub fn band_infos() -> Vec<BandInfo> {
    let (lo, hi) = band_range(4.0, 80.0).expect("bands");
    bands(lo, hi)
        .iter()
        .map(|b| BandInfo { nominal_hz: b.nominal_hz, center_hz: b.center_hz })
        .collect()
}

/// T_b of the synthetic source: a damped slab resonance (ζ ∝ c_fst) and a high-frequency term
/// in ln c_r, plus a weak speed trend; dB re 1 N/µm.
pub fn source_db(f: f64, v: f64, c_fst: f64, c_r: f64) -> f64 {
    let zeta = 0.08 * c_fst / C_FST0;
    let x = f / F_SLAB;
    let amp = 1.0 / ((1.0 - x * x).powi(2) + (2.0 * zeta * x).powi(2));
    50.0 + 10.0 * amp.log10() + 4.0 * (c_r / C_R0).log10() * (f / 40.0) + 3.0 * (v / 15.0).log10()
}

/// The site irregularity's band level at λ, dB re 1 µm.
pub fn base_roughness_db(lambda_m: f64) -> f64 {
    20.0 + 25.0 * lambda_m.log10()
}

pub fn transfer_db(f: f64, r: f64) -> f64 {
    -40.0 - 20.0 * (r / 10.0).log10() + 2.0 * (f / 20.0).log10()
}

pub struct Setup {
    pub receivers_x_m: Vec<f64>,
    pub speeds: Vec<f64>,
}

/// The model for receivers at `xs` (m, lateral from tube 0's axis; tube 1 at +12 m further).
pub fn model(xs: &[f64], params: impl FnOnce(&[BandInfo]) -> ParamSet) -> ForwardModel {
    let bands = band_infos();
    let nb = bands.len();
    let speeds = vec![8.0, 12.0, 16.0, 20.0, 24.0];
    let lf: Vec<f64> = [C_FST0 / 3.0, C_FST0 * 0.6, C_FST0, C_FST0 * 1.6, C_FST0 * 3.0]
        .iter()
        .map(|c: &f64| c.ln())
        .collect();
    let lr: Vec<f64> = [C_R0 / 3.0, C_R0, C_R0 * 3.0].iter().map(|c: &f64| c.ln()).collect();
    let mut src = Vec::new();
    for &v in &speeds {
        for &a in &lf {
            for &b in &lr {
                for bd in &bands {
                    src.push(source_db(bd.center_hz, v, a.exp(), b.exp()));
                }
            }
        }
    }
    let source = GridTable::new(vec![speeds.clone(), lf, lr], nb, src).expect("source");
    let lv: Vec<f64> = (0..=200)
        .map(|i| (6.0f64).ln() + i as f64 * ((30.0f64).ln() - (6.0f64).ln()) / 200.0)
        .collect();
    let mut base = Vec::new();
    for &l in &lv {
        for bd in &bands {
            base.push(base_roughness_db(l.exp() / bd.center_hz));
        }
    }
    let base_roughness = GridTable::new(vec![lv], nb, base).expect("base");
    let tubes = [0.0, 12.0];
    let distance_m: Vec<Vec<f64>> = tubes
        .iter()
        .map(|t| xs.iter().map(|x| ((x - t).powi(2) + DEPTH_M * DEPTH_M).sqrt()).collect())
        .collect();
    let transfer = distance_m
        .iter()
        .map(|rs| {
            let mut vals = Vec::new();
            for _ in 0..2 {
                for &r in rs {
                    for bd in &bands {
                        vals.push(transfer_db(bd.center_hz, r));
                    }
                }
            }
            GridTable::new(vec![vec![5.0, 30.0]], rs.len() * nb, vals).expect("transfer")
        })
        .collect();
    let ps = params(&bands);
    ForwardModel::new(
        Tables {
            receiver_ids: (0..xs.len()).map(|j| format!("s{j}")).collect(),
            receivers_x_m: xs.to_vec(),
            bands,
            distance_m,
            c_m_s: C_M_S,
            eta0: ETA0,
            source,
            fst_damping0: C_FST0,
            fastener_damping0: C_R0,
            base_roughness,
            transfer,
        },
        ps,
    )
    .expect("model")
}

pub fn nominal() -> Nominal {
    Nominal { eta0: ETA0, fst_damping_n_s_m: C_FST0, fastener_damping_n_s_m: C_R0 }
}

/// Per-band roughness nodes covering the speeds' wavelengths, plus the selected physics.
pub fn band_params(
    speeds: &[f64],
    eta: bool,
    fst: bool,
    fastener: bool,
) -> impl FnOnce(&[BandInfo]) -> ParamSet + '_ {
    move |bands| {
        let vmin = speeds.iter().cloned().fold(f64::INFINITY, f64::min);
        let vmax = speeds.iter().cloned().fold(0.0, f64::max);
        let lmin = vmin / bands[bands.len() - 1].center_hz;
        let lmax = vmax / bands[0].center_hz;
        let spec = RoughnessSpec::bands_covering(lmin, lmax, 3.0, 10.0).expect("nodes");
        default_params(&spec, &nominal(), eta, fst, fastener)
    }
}

pub fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.gen::<f64>().max(1e-300);
    let u2: f64 = rng.gen();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// `n` passages at the given speeds (cycled), tubes alternating, levels from `truth`
/// (internal θ) plus offset N(0, σ_o²) and band noise N(0, σ²).
pub fn passages(
    m: &ForwardModel,
    truth: &[f64],
    n: usize,
    speeds: &[f64],
    sigma: f64,
    sigma_o: f64,
    seed: u64,
) -> Vec<PassageObs> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|i| {
            let v = speeds[i % speeds.len()];
            let tube = (i / speeds.len()) % 2;
            let spec = m.spectrum(truth, v, tube, None).expect("spectrum");
            let o = sigma_o * normal(&mut rng);
            let c_t = 4.0;
            let mut obs = Vec::new();
            for (j, row) in spec.iter().enumerate() {
                for (b, l) in row.iter().enumerate() {
                    obs.push(Obs {
                        receiver: j,
                        band: b,
                        level_db: l + c_t + o + sigma * normal(&mut rng),
                        background_db: None,
                    });
                }
            }
            PassageObs {
                id: format!("p{i}"),
                time_ns: i as i64 * 600_000_000_000,
                speed_m_s: v,
                speed_source: SpeedSource::TrainsTopic,
                tube,
                event_correction_db: c_t,
                obs,
            }
        })
        .collect()
}

/// A truth: roughness correction a smooth curve in ln λ (+3 dB at short waves), η and damping
/// off nominal.
pub fn truth(m: &ForwardModel, eta: f64, c_fst: f64, c_r: f64) -> Vec<f64> {
    m.params
        .params
        .iter()
        .map(|p| match p.kind {
            metrovib::calibrate::ParamKind::RoughnessNode { wavelength_m } => {
                3.0 - 2.0 * (wavelength_m / 0.5).log2().clamp(-2.0, 3.0)
            }
            metrovib::calibrate::ParamKind::RoughnessLevel => 2.0,
            metrovib::calibrate::ParamKind::RoughnessShortWave { .. } => 1.5,
            metrovib::calibrate::ParamKind::SoilLossFactor => eta.ln(),
            metrovib::calibrate::ParamKind::FstSpringDamping => c_fst.ln(),
            metrovib::calibrate::ParamKind::FastenerDamping => c_r.ln(),
        })
        .collect()
}

/// Indices of the roughness nodes at wavelengths below 0.5 m (the short-wave bands a step or
/// trend is applied to in the tracking tests).
pub fn short_wave_nodes(m: &ForwardModel) -> Vec<usize> {
    m.params
        .params
        .iter()
        .enumerate()
        .filter_map(|(k, p)| match p.kind {
            metrovib::calibrate::ParamKind::RoughnessNode { wavelength_m }
                if wavelength_m < 0.5 =>
            {
                Some(k)
            }
            _ => None,
        })
        .collect()
}
