//! The calibration forward model (ground-and-piles §1 "Recommendation", §5): the band-wise
//! level at each sensor, in dB re 1 µm/s², for a passage of known speed and tube,
//!
//! ```text
//! L_pred(b, j, p) = T_b(v_p; c_fst, c_r) + L_R,site(b; v_p) + ΔL_R(λ = v_p/f_b; θ_R)
//!                 + Tr(b, j; tube_p, v_p) + ΔL_η(b, j; η) + C_T,p   (+ o_p, marginalised)
//! ```
//! * T_b: the source term (total dynamic support force per unit irregularity, dB re 1 N/µm,
//!   `model::source_term_swept`), tabulated over speed and ln(damping);
//! * L_R,site: the site irregularity spectrum's band level at λ = v/f_b (dB re 1 µm),
//!   tabulated over ln v; ΔL_R: the correction θ_R (per wavelength node, or parametric);
//! * Tr: receiver acceleration per total support force (dB re (1 µm/s²)/N,
//!   `model::chain::band_transfer_db`) at the site's nominal soil damping, over speed;
//! * ΔL_η = −27.29·f_b·(η − η0)·r_j/c (§3.3), r_j the distance from the tube axis to receiver j
//!   and c the shear-wave speed the table's builder states;
//! * C_T,p = 10·lg(T_record/T_event): the tables are record means (32 s), the measurement is
//!   the event window's mean square (the same energy over a shorter time);
//! * o_p: the per-passage nuisance offset (axle load, speed effects), N(0, σ_o²), not a state:
//!   the estimators integrate it out (`normal`).
//!
//! **Background in the model.** An observation that carries the background level L_bg of its
//! band (the quiet stretch before the event, same window length) is predicted as
//! 10·lg(10^{L_pred/10} + 10^{L_bg/10}): the measured mean square is the train's plus the
//! background's. Its Jacobian row and its offset loading are then scaled by the train's share
//! w = 10^{L_pred/10} / (10^{L_pred/10} + 10^{L_bg/10}) ([`Obs::offset_loading`]). This
//! replaces subtracting the background and dropping the bands below a margin, which keeps
//! only the bands whose passage happened to be loud and so biased the recovered irregularity
//! high where the signal is near the background (the `calibrate` documentation, "Measured data").
//!
//! Jacobians are analytic: ∂/∂ΔL_R node = its interpolation weight; ∂/∂ln η = −27.29·f·η·r/c;
//! ∂/∂ln c = the table's slope along that axis. Pure.

use super::grid::GridTable;
use super::params::{ParamKind, ParamSet};
use super::{invalid, CalibError};
use serde::{Deserialize, Serialize};

/// 20·π/ln 10 = 8.686·π: dB per neper times π (ground-and-piles §3.3).
pub const ATTENUATION_DB: f64 = 20.0 * std::f64::consts::PI / std::f64::consts::LN_10;

/// ΔL_η = −27.29·f·(η − η0)·r/c, dB.
pub fn eta_attenuation_db(f_hz: f64, eta: f64, eta0: f64, r_m: f64, c_m_s: f64) -> f64 {
    -ATTENUATION_DB * f_hz * (eta - eta0) * r_m / c_m_s
}

/// One 1/3-octave band of the model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BandInfo {
    /// Nominal label, Hz (8, 31.5, …).
    pub nominal_hz: f64,
    /// Exact mid-band frequency, Hz.
    pub center_hz: f64,
}

/// Where a passage's speed came from (stated in outputs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedSource {
    /// The operator's log (the recording's trains topic).
    TrainsTopic,
    /// The site's nominal train speed (no log entry).
    Site,
}

/// One measured band level of a passage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Obs {
    pub receiver: usize,
    pub band: usize,
    /// Event-window acceleration level, dB re 1 µm/s² (with the background in it when
    /// `background_db` is given; background-subtracted otherwise).
    pub level_db: f64,
    /// The band's background level over an equally long quiet stretch before the event, in
    /// the same convention as `level_db`, dB re 1 µm/s² (None: the level is the train's own).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub background_db: Option<f64>,
}

impl Obs {
    /// ∂(predicted level)/∂(train level) at the predicted level `predicted_db` (which includes
    /// the background): the train's share of the mean square, 1 without a background.
    pub fn offset_loading(&self, predicted_db: f64) -> f64 {
        match self.background_db {
            Some(b) => (1.0 - 10f64.powf((b - predicted_db) / 10.0)).clamp(0.0, 1.0),
            None => 1.0,
        }
    }
}

/// 10·lg(10^{a/10} + 10^{b/10}) and the share of the first term, without overflow.
fn power_sum_db(a: f64, b: f64) -> (f64, f64) {
    let (hi, lo) = if a >= b { (a, b) } else { (b, a) };
    let r = 10f64.powf((lo - hi) / 10.0);
    let total = hi + 10.0 * (1.0 + r).log10();
    let share_a = if a >= b { 1.0 / (1.0 + r) } else { r / (1.0 + r) };
    (total, share_a)
}

/// A measured passage: what the estimators consume.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PassageObs {
    pub id: String,
    /// Data time of the passage (event start), ns since the Unix epoch.
    pub time_ns: i64,
    pub speed_m_s: f64,
    pub speed_source: SpeedSource,
    pub tube: usize,
    /// C_T = 10·lg(T_record/T_event), dB.
    pub event_correction_db: f64,
    pub obs: Vec<Obs>,
}

#[derive(Debug, Clone, PartialEq)]
enum RoughLayout {
    None,
    Nodes { start: usize, ln_lambda: Vec<f64> },
    Parametric { level: usize, slope: usize, switch_m: f64 },
}

/// The table-based forward model.
#[derive(Debug, Clone, PartialEq)]
pub struct ForwardModel {
    pub tables: Tables,
    pub params: ParamSet,
    layout: RoughLayout,
    eta_idx: Option<usize>,
    fst_idx: Option<usize>,
    fastener_idx: Option<usize>,
}

/// The precomputed parts of the forward model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tables {
    pub bands: Vec<BandInfo>,
    pub receiver_ids: Vec<String>,
    /// Lateral receiver positions from the line centreline, m (sensors are matched by their
    /// distance from the centreline).
    pub receivers_x_m: Vec<f64>,
    /// Distance tube axis → receiver, m, \[tube\]\[receiver\].
    pub distance_m: Vec<Vec<f64>>,
    /// Shear-wave speed of the attenuation term, m/s.
    pub c_m_s: f64,
    /// Nominal (table) soil loss factor η0.
    pub eta0: f64,
    /// T_b, dB re 1 N/µm; axes [speed m/s, ln c_fst, ln c_r]; width = bands.
    pub source: GridTable,
    /// Nominal damping values, N·s/m (used when not free).
    pub fst_damping0: f64,
    pub fastener_damping0: f64,
    /// L_R,site, dB re 1 µm; axis [ln speed]; width = bands.
    pub base_roughness: GridTable,
    /// Tr, dB re (1 µm/s²)/N; per tube, axis \[speed\]; width = receivers × bands (receiver-major).
    pub transfer: Vec<GridTable>,
}

impl ForwardModel {
    /// Checks the table shapes against the bands and receivers and lays out the parameters.
    pub fn new(t: Tables, params: ParamSet) -> Result<ForwardModel, CalibError> {
        params.validate()?;
        let nb = t.bands.len();
        let nr = t.receiver_ids.len();
        if t.source.width != nb || t.source.axes.len() != 3 {
            return Err(invalid(
                "source table",
                format!(
                    "width {} for {nb} bands, {} axes (3 needed)",
                    t.source.width,
                    t.source.axes.len()
                ),
            ));
        }
        if t.base_roughness.width != nb || t.base_roughness.axes.len() != 1 {
            return Err(invalid(
                "base roughness table",
                format!("width {} for {nb} bands", t.base_roughness.width),
            ));
        }
        if t.transfer.is_empty() || t.distance_m.len() != t.transfer.len() {
            return Err(invalid(
                "transfer",
                format!("{} tables for {} tubes", t.transfer.len(), t.distance_m.len()),
            ));
        }
        for (k, tr) in t.transfer.iter().enumerate() {
            if tr.width != nb * nr || tr.axes.len() != 1 || t.distance_m[k].len() != nr {
                return Err(invalid(
                    format!("transfer[{k}]"),
                    format!("width {} for {nr} receivers × {nb} bands", tr.width),
                ));
            }
        }
        if !(t.c_m_s > 0.0 && t.eta0 >= 0.0) {
            return Err(invalid("attenuation", format!("c = {} m/s, η0 = {}", t.c_m_s, t.eta0)));
        }
        let mut nodes = Vec::new();
        let mut start = None;
        for (i, p) in params.params.iter().enumerate() {
            if let ParamKind::RoughnessNode { wavelength_m } = p.kind {
                if start.is_none() {
                    start = Some(i);
                } else if start.map(|s| s + nodes.len()) != Some(i) {
                    return Err(invalid("parameters", "roughness nodes must be contiguous"));
                }
                nodes.push(wavelength_m.ln());
            }
        }
        if nodes.windows(2).any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater)) {
            return Err(invalid("parameters", "roughness nodes must ascend in wavelength"));
        }
        let level = params.index_of(|k| matches!(k, ParamKind::RoughnessLevel));
        let slope = params.index_of(|k| matches!(k, ParamKind::RoughnessShortWave { .. }));
        let layout = match (start, level, slope) {
            (Some(s), None, None) => RoughLayout::Nodes { start: s, ln_lambda: nodes },
            (None, Some(l), Some(s)) => {
                let switch_m = match params.params[s].kind {
                    ParamKind::RoughnessShortWave { switch_wavelength_m } => switch_wavelength_m,
                    _ => 1.0,
                };
                RoughLayout::Parametric { level: l, slope: s, switch_m }
            }
            (None, None, None) => RoughLayout::None,
            _ => {
                return Err(invalid(
                    "parameters",
                    "use either roughness nodes or level + short-wave term",
                ))
            }
        };
        Ok(ForwardModel {
            tables: t,
            eta_idx: params.index_of(|k| matches!(k, ParamKind::SoilLossFactor)),
            fst_idx: params.index_of(|k| matches!(k, ParamKind::FstSpringDamping)),
            fastener_idx: params.index_of(|k| matches!(k, ParamKind::FastenerDamping)),
            params,
            layout,
        })
    }

    pub fn n_params(&self) -> usize {
        self.params.len()
    }

    /// Soil loss factor at `u`.
    pub fn eta(&self, u: &[f64]) -> f64 {
        self.eta_idx.map(|i| u[i].exp()).unwrap_or(self.tables.eta0)
    }

    /// (FST spring, fastener) damping at `u`, N·s/m.
    pub fn damping(&self, u: &[f64]) -> (f64, f64) {
        (
            self.fst_idx.map(|i| u[i].exp()).unwrap_or(self.tables.fst_damping0),
            self.fastener_idx.map(|i| u[i].exp()).unwrap_or(self.tables.fastener_damping0),
        )
    }

    /// ΔL_R(λ) at `u`, dB, and its nonzero derivatives (parameter index, ∂ΔL/∂u).
    pub fn roughness_correction(&self, u: &[f64], lambda_m: f64) -> (f64, [(usize, f64); 2]) {
        let none = (usize::MAX, 0.0);
        match &self.layout {
            RoughLayout::None => (0.0, [none, none]),
            RoughLayout::Nodes { start, ln_lambda } => {
                let x = lambda_m.ln();
                let n = ln_lambda.len();
                if n == 1 || x <= ln_lambda[0] {
                    return (u[*start], [(*start, 1.0), none]);
                }
                if x >= ln_lambda[n - 1] {
                    return (u[start + n - 1], [(start + n - 1, 1.0), none]);
                }
                let i = ln_lambda.partition_point(|&l| l <= x).saturating_sub(1).min(n - 2);
                let f = (x - ln_lambda[i]) / (ln_lambda[i + 1] - ln_lambda[i]);
                let (a, b) = (start + i, start + i + 1);
                ((1.0 - f) * u[a] + f * u[b], [(a, 1.0 - f), (b, f)])
            }
            RoughLayout::Parametric { level, slope, switch_m } => {
                let oct = (switch_m / lambda_m).log2().max(0.0);
                (u[*level] + u[*slope] * oct, [(*level, 1.0), (*slope, oct)])
            }
        }
    }

    /// Recovered irregularity band levels L_R,site + ΔL_R at speed v, dB re 1 µm, per band.
    pub fn recovered_roughness_db(&self, u: &[f64], speed_m_s: f64) -> Vec<f64> {
        let mut base = vec![0.0; self.tables.bands.len()];
        self.tables.base_roughness.eval(&[speed_m_s.ln()], &mut base, None);
        self.tables
            .bands
            .iter()
            .zip(base)
            .map(|(b, l)| l + self.roughness_correction(u, speed_m_s / b.center_hz).0)
            .collect()
    }

    /// Record-mean levels at every receiver and band, \[receiver\]\[band\], dB re 1 µm/s²
    /// (without C_T and o_p), and if `jac` is given its Jacobian, `jac[(j·nb + b)·n + k]`.
    pub fn spectrum(
        &self,
        u: &[f64],
        speed_m_s: f64,
        tube: usize,
        jac: Option<&mut Vec<f64>>,
    ) -> Result<Vec<Vec<f64>>, CalibError> {
        let nb = self.tables.bands.len();
        let nr = self.tables.receiver_ids.len();
        let n = self.n_params();
        let tr_table = self.tables.transfer.get(tube).ok_or_else(|| {
            invalid("tube", format!("{tube} (the model has {} tubes)", self.tables.transfer.len()))
        })?;
        let (cf, cr) = self.damping(u);
        let mut src = vec![0.0; nb];
        let mut grad = vec![vec![0.0; nb]; 3];
        self.tables.source.eval(&[speed_m_s, cf.ln(), cr.ln()], &mut src, Some(&mut grad));
        let mut base = vec![0.0; nb];
        self.tables.base_roughness.eval(&[speed_m_s.ln()], &mut base, None);
        let mut tr = vec![0.0; nb * nr];
        tr_table.eval(&[speed_m_s], &mut tr, None);
        let eta = self.eta(u);
        let want_jac = jac.is_some();
        let mut jrows = if want_jac { vec![0.0; nr * nb * n] } else { Vec::new() };
        let mut out = vec![vec![0.0; nb]; nr];
        for (b, band) in self.tables.bands.iter().enumerate() {
            let (dr, parts) = self.roughness_correction(u, speed_m_s / band.center_hz);
            for j in 0..nr {
                let r = self.tables.distance_m[tube][j];
                let att =
                    eta_attenuation_db(band.center_hz, eta, self.tables.eta0, r, self.tables.c_m_s);
                out[j][b] = src[b] + base[b] + dr + tr[j * nb + b] + att;
                if want_jac {
                    let row = &mut jrows[(j * nb + b) * n..(j * nb + b + 1) * n];
                    for &(k, w) in &parts {
                        if k < n {
                            row[k] += w;
                        }
                    }
                    if let Some(k) = self.eta_idx {
                        row[k] = -ATTENUATION_DB * band.center_hz * eta * r / self.tables.c_m_s;
                    }
                    if let Some(k) = self.fst_idx {
                        row[k] = grad[1][b];
                    }
                    if let Some(k) = self.fastener_idx {
                        row[k] = grad[2][b];
                    }
                }
            }
        }
        if let Some(j) = jac {
            *j = jrows;
        }
        Ok(out)
    }

    /// Predicted levels of the passage's observations (event window, without o_p, with the
    /// observation's background when it carries one), and if `jac` is given the Jacobian rows
    /// (obs × params, row-major).
    pub fn predict(
        &self,
        u: &[f64],
        p: &PassageObs,
        jac: Option<&mut Vec<f64>>,
    ) -> Result<Vec<f64>, CalibError> {
        let nb = self.tables.bands.len();
        let n = self.n_params();
        let mut full = Vec::new();
        let want = jac.is_some();
        let spec = self.spectrum(u, p.speed_m_s, p.tube, want.then_some(&mut full))?;
        let mut rows = Vec::with_capacity(if want { p.obs.len() * n } else { 0 });
        let mut pred = Vec::with_capacity(p.obs.len());
        for o in &p.obs {
            let level = spec.get(o.receiver).and_then(|r| r.get(o.band)).ok_or_else(|| {
                invalid(
                    format!("passage {}", p.id),
                    format!("receiver {} band {} outside the model", o.receiver, o.band),
                )
            })?;
            let train = level + p.event_correction_db;
            let (total, share) = match o.background_db {
                Some(b) => power_sum_db(train, b),
                None => (train, 1.0),
            };
            pred.push(total);
            if want {
                let k = o.receiver * nb + o.band;
                rows.extend(full[k * n..(k + 1) * n].iter().map(|x| x * share));
            }
        }
        if let Some(j) = jac {
            *j = rows;
        }
        Ok(pred)
    }
}
