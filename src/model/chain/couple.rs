//! Coupling of the train–track model with the transfer table: the support forces act at
//! points fixed in the tunnel, so the receiver response is exactly
//! **U_r(ω_k) = Σ_p H(x_r, y_r − y_p; x_p, ω_k)·F_p(ω_k)** (receivers at y_r = 0, the window
//! centre), with H from [`super::synth`].
//!
//! Between solve frequencies: a bin ω_k of band b uses H at the solve frequency of band b
//! nearest to it (log scale). The transfer's group delay (≈ 0.1–0.3 s to 36 m) is short
//! against the record, and its phase changes by 2π·Δf_s·τ ≈ 2–4π between two solve
//! frequencies of a top band, so interpolating the phase would need unwrapping that the samples
//! cannot support; the nearest rule keeps |H| and the support-to-support phase pattern (what
//! the coherent sum over supports depends on) exact at the solve frequency. Bins outside the
//! table's bands get H = 0: receiver spectra are band-limited to the table range.
//!
//! Signs: F_p pushes down on the invert (+z of the ground model, the unit load's direction),
//! so u_z = G_zz·F; the outputs are vertical up (−u_z) and lateral +x (towards the
//! receivers). Acceleration A = −ω²U, velocity V = iωU; time histories by inverse FFT on the
//! passage's own grid (period 1/Δf). Band levels are record mean squares
//! 2·Σ_{k∈band}|Δf·X_k|² (as the support-force levels of `model::passage`), accel in dB re
//! 1e-6 m/s².

use super::build::load_index;
use super::pile_transmission::BarrierFactors;
use super::synth::{taper_knee, taper_start, weights};
use super::table::TransferTable;
use super::ChainError;
use crate::dsp::octave::{band_range, Band};
use crate::model::passage::{band_levels_of, simulate, Passage, PassageOptions, TrackVariant};
use crate::model::site::ModelSite;
use crate::model::track::support::time_history;
use crate::model::track::{FrequencyGrid, SupportForces};
use crate::model::C64;
use std::f64::consts::PI;

/// One 1/3-octave band level at a receiver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandLevel {
    pub nominal_hz: f64,
    /// Vertical acceleration level, dB re 1e-6 m/s² (record mean square).
    pub accel_db: f64,
    /// Vertical velocity RMS in the band over the record, m/s.
    pub velocity_rms_m_s: f64,
}

/// One scenario at one receiver.
#[derive(Debug, Clone, PartialEq)]
pub struct ReceiverPrediction {
    pub receiver_x_m: f64,
    /// Time step of the histories, s.
    pub dt_s: f64,
    /// Vertical (up +), whole record, m/s².
    pub accel_m_s2: Vec<f64>,
    /// Vertical velocity, m/s.
    pub velocity_m_s: Vec<f64>,
    /// Lateral (towards the receivers +), m/s².
    pub accel_x_m_s2: Vec<f64>,
    /// 1/3-octave, over the record.
    pub bands: Vec<BandLevel>,
    /// RMS over the record and peak |a|, m/s².
    pub rms_accel_m_s2: f64,
    pub peak_accel_m_s2: f64,
}

/// One scenario (track variant, speed, tube) at the chosen receivers.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioPrediction {
    pub variant: TrackVariant,
    pub speed_m_s: f64,
    pub natural_frequency_hz: Option<f64>,
    /// Which tunnel the train runs in (0 = near side, +x).
    pub tube: usize,
    pub receivers: Vec<ReceiverPrediction>,
    /// Band levels of the total support force, from the passage, dB re 1 N.
    pub total_force_bands: Vec<(Band, f64)>,
}

/// Simulates the passage and carries it to the receivers (indices into the table's).
pub fn predict_passage(
    site: &ModelSite,
    table: &TransferTable,
    variant: TrackVariant,
    tube: usize,
    opts: &PassageOptions,
    receivers: &[usize],
) -> Result<ScenarioPrediction, ChainError> {
    check_request(table, tube, opts, receivers)?;
    let p = simulate(site, variant, opts)?;
    predict_with_passage(table, &p, tube, receivers)
}

/// Receiver accel band level minus total support-force band level (same record), dB re
/// (1e-6 m/s²)/N, \[receiver\]\[band\] for every receiver of the table.
pub fn band_transfer_db(
    site: &ModelSite,
    table: &TransferTable,
    variant: TrackVariant,
    tube: usize,
    opts: &PassageOptions,
) -> Result<Vec<Vec<f64>>, ChainError> {
    let all: Vec<usize> = (0..table.receivers_x_m().len()).collect();
    let s = predict_passage(site, table, variant, tube, opts, &all)?;
    Ok(s.receivers
        .iter()
        .map(|r| {
            r.bands.iter().zip(&s.total_force_bands).map(|(b, (_, f))| b.accel_db - f).collect()
        })
        .collect())
}

/// Receiver indices within the table, tube within the section.
fn check_indices(
    table: &TransferTable,
    tube: usize,
    receivers: &[usize],
) -> Result<(), ChainError> {
    let nr_table = table.receivers_x_m().len();
    if let Some(&bad) = receivers.iter().find(|&&r| r >= nr_table) {
        return Err(ChainError::UnknownReceiver {
            index: bad,
            n: nr_table,
            available: format!("{:?} m", table.receivers_x_m()),
        });
    }
    if tube >= table.tube_x_m.len() {
        return Err(ChainError::BadSpec {
            field: "tube",
            value: tube.to_string(),
            expected: format!("< {} (the section's tubes)", table.tube_x_m.len()),
        });
    }
    Ok(())
}

fn check_request(
    table: &TransferTable,
    tube: usize,
    opts: &PassageOptions,
    receivers: &[usize],
) -> Result<(), ChainError> {
    check_indices(table, tube, receivers)?;
    let (t_lo, t_hi) = table.spec.band_numbers()?;
    let (p_lo, p_hi) =
        band_range(opts.band_lo_hz, opts.band_hi_hz).ok_or_else(|| ChainError::BadSpec {
            field: "passage band range",
            value: format!("{}–{} Hz", opts.band_lo_hz, opts.band_hi_hz),
            expected: "nominal 1/3-octave bands".into(),
        })?;
    if p_lo < t_lo || p_hi > t_hi {
        return Err(ChainError::BandsNotCovered {
            lo: opts.band_lo_hz,
            hi: opts.band_hi_hz,
            table_lo: table.spec.band_lo_hz,
            table_hi: table.spec.band_hi_hz,
        });
    }
    Ok(())
}

/// Per band, per solve frequency, per support: H at each requested receiver, [x, y, z] (m/N).
type HTable = Vec<Vec<Vec<Vec<[C64; 3]>>>>;

fn transfer_at_supports(
    table: &TransferTable,
    support: &SupportForces,
    tube: usize,
    receivers: &[usize],
    barrier: Option<&BarrierFactors>,
) -> Result<HTable, ChainError> {
    let sec = table.tube_x_m.len() - 1 - tube;
    let nl = table.loads.len();
    let nr = table.receivers_x_m().len();
    let load_of: Vec<usize> = support
        .points
        .iter()
        .map(|pt| {
            load_index(&table.loads, sec, pt.x_m).ok_or_else(|| ChainError::NoLoadPoint {
                tube,
                x_m: pt.x_m,
                available: format!(
                    "{:?} m",
                    table
                        .loads
                        .iter()
                        .filter(|l| l.tube == sec)
                        .map(|l| l.offset_m)
                        .collect::<Vec<_>>()
                ),
            })
        })
        .collect::<Result<_, _>>()?;
    // crossing[l][r]: whether the wave from load l to table receiver r crosses the barrier.
    let crossing: Vec<Vec<bool>> = match barrier {
        None => vec![vec![false; nr]; nl],
        Some(bf) => {
            if bf.bands.len() != table.bands.len()
                || bf.bands.iter().zip(&table.bands).any(|(a, b)| a.len() != b.freqs.len())
            {
                return Err(ChainError::BadSpec {
                    field: "barrier factors",
                    value: format!("{} bands", bf.bands.len()),
                    expected: "computed on this transfer table".into(),
                });
            }
            let mut c = vec![vec![false; nr]; nl];
            for &l in &load_of {
                for &r in receivers {
                    c[l][r] = bf.crosses(table.loads[l].x_m, table.receivers_x_m()[r])?;
                }
            }
            c
        }
    };
    let taper = table.spec.rules.taper_fraction;
    use rayon::prelude::*;
    Ok(table
        .bands
        .par_iter()
        .enumerate()
        .map(|(bi, b)| {
            b.freqs
                .iter()
                .enumerate()
                .map(|(fi, f)| {
                    let k0 = taper_start(f.k_max, taper, taper_knee(&f.k_y, &f.g, nl * nr));
                    // The barrier's factors on this frequency's k_y samples (none: 1).
                    let fac: Option<(Vec<f64>, f64)> = barrier.map(|bf| {
                        (
                            f.k_y.iter().map(|&k| bf.vertical(bi, fi, k)).collect(),
                            bf.bands[bi][fi].lateral,
                        )
                    });
                    support
                        .points
                        .iter()
                        .zip(&load_of)
                        .map(|(pt, &l)| {
                            let dy = -pt.y_m;
                            let we = weights(&f.k_y, k0, f.k_max, dy, false);
                            let wo = weights(&f.k_y, k0, f.k_max, dy, true);
                            receivers
                                .iter()
                                .map(|&r| {
                                    let mut h = [C64::new(0.0, 0.0); 3];
                                    let scale = fac.as_ref().filter(|_| crossing[l][r]);
                                    for (j, (ce, co)) in we.iter().zip(&wo).enumerate() {
                                        let g = f.g[(j * nl + l) * nr + r];
                                        // Only the pairs crossing the barrier are scaled
                                        // (G_y, along the rows, is left unscaled: unused).
                                        let (fx, fz) =
                                            scale.map_or((1.0, 1.0), |(z, x)| (*x, z[j]));
                                        h[0] += ce * g[0] * fx;
                                        h[1] += co * g[1];
                                        h[2] += ce * g[2] * fz;
                                    }
                                    h
                                })
                                .collect()
                        })
                        .collect()
                })
                .collect()
        })
        .collect())
}

/// Receiver displacement spectra on the support forces' grid: vertical up and lateral +x,
/// m·s (continuous transform), per requested receiver.
#[derive(Debug, Clone, PartialEq)]
pub struct ReceiverSpectra {
    /// Index into the table's receivers.
    pub receiver: usize,
    pub up: Vec<C64>,
    pub x: Vec<C64>,
}

/// U_r(ω_k) = Σ_p H_p(ω_k)·F_p(ω_k) for the supports of `support` in tube `tube`
/// (0 = near side) at the requested receivers.
pub fn receiver_spectra(
    table: &TransferTable,
    support: &SupportForces,
    tube: usize,
    receivers: &[usize],
) -> Result<Vec<ReceiverSpectra>, ChainError> {
    receiver_spectra_through(table, support, tube, receivers, None)
}

/// As [`receiver_spectra`], with a pile barrier between the tunnel and (some of) the
/// receivers ([`super::pile_transmission`]).
pub fn receiver_spectra_through(
    table: &TransferTable,
    support: &SupportForces,
    tube: usize,
    receivers: &[usize],
    barrier: Option<&BarrierFactors>,
) -> Result<Vec<ReceiverSpectra>, ChainError> {
    check_indices(table, tube, receivers)?;
    let h = transfer_at_supports(table, support, tube, receivers, barrier)?;
    let omega = &support.omega;
    let nk = omega.len();
    // Which (band, solve frequency) each bin uses.
    let bands: Vec<Band> = table.bands.iter().map(|b| Band::new(b.band_n)).collect();
    let pick: Vec<Option<(usize, usize)>> = omega
        .iter()
        .map(|&w| {
            let f = w / (2.0 * PI);
            let bi = bands.iter().position(|b| f > b.lower_hz && f <= b.upper_hz)?;
            let fi = table.bands[bi]
                .freqs
                .iter()
                .enumerate()
                .min_by(|a, b| {
                    let da = (a.1.omega.ln() - w.ln()).abs();
                    let db = (b.1.omega.ln() - w.ln()).abs();
                    da.total_cmp(&db)
                })
                .map(|(i, _)| i)?;
            Some((bi, fi))
        })
        .collect();
    Ok(receivers
        .iter()
        .enumerate()
        .map(|(ri, &r)| {
            let mut up = vec![C64::new(0.0, 0.0); nk];
            let mut x = vec![C64::new(0.0, 0.0); nk];
            for k in 0..nk {
                let Some((bi, fi)) = pick[k] else { continue };
                let hs = &h[bi][fi];
                for (pi, spec) in support.spectra.iter().enumerate() {
                    let hh = hs[pi][ri];
                    up[k] -= hh[2] * spec[k];
                    x[k] += hh[0] * spec[k];
                }
            }
            ReceiverSpectra { receiver: r, up, x }
        })
        .collect())
}

/// Carries a simulated passage to the receivers (indices into the table's) of tube `tube`.
pub fn predict_with_passage(
    table: &TransferTable,
    p: &Passage,
    tube: usize,
    receivers: &[usize],
) -> Result<ScenarioPrediction, ChainError> {
    predict_through(table, p, tube, receivers, None, None)
}

/// A path correction in dB as a function of frequency (Hz), applied to the receiver spectra
/// (e.g. the calibrated soil-damping term −27.29·f·(η − η0)·r/c).
pub type PathGainDb<'a> = &'a (dyn Fn(f64) -> f64 + Sync);

/// As [`predict_with_passage`], through a pile barrier ([`super::pile_transmission`]) and with a path
/// correction `gain_db` (both optional).
pub fn predict_through(
    table: &TransferTable,
    p: &Passage,
    tube: usize,
    receivers: &[usize],
    barrier: Option<&BarrierFactors>,
    gain_db: Option<PathGainDb>,
) -> Result<ScenarioPrediction, ChainError> {
    let mut spectra = receiver_spectra_through(table, &p.support, tube, receivers, barrier)?;
    if let Some(g) = gain_db {
        let gains: Vec<f64> =
            p.support.omega.iter().map(|w| 10f64.powf(g(w / (2.0 * PI)) / 20.0)).collect();
        for sp in &mut spectra {
            for (u, a) in sp.up.iter_mut().zip(&gains) {
                *u *= *a;
            }
            for (u, a) in sp.x.iter_mut().zip(&gains) {
                *u *= *a;
            }
        }
    }
    let omega = &p.support.omega;
    let nk = omega.len();
    let df = if nk > 1 { omega[1] / (2.0 * PI) } else { 1.0 };
    if nk < 2 {
        return Err(ChainError::BadSpec {
            field: "support spectra",
            value: nk.to_string(),
            expected: "≥ 2 frequency bins".into(),
        });
    }
    let (p_lo, p_hi) = p
        .total_force_bands
        .first()
        .zip(p.total_force_bands.last())
        .map(|(a, b)| (a.0.n, b.0.n))
        .ok_or_else(|| ChainError::BadSpec {
            field: "passage bands",
            value: "none".into(),
            expected: "≥ 1 band".into(),
        })?;
    let grid = FrequencyGrid { df_hz: df, n_time: 2 * (nk - 1) };
    let mut out = Vec::with_capacity(receivers.len());
    for sp in &spectra {
        let (uz, ux) = (&sp.up, &sp.x);
        let acc: Vec<C64> = uz.iter().zip(omega).map(|(u, w)| -u * w * w).collect();
        let vel: Vec<C64> = uz.iter().zip(omega).map(|(u, w)| u * C64::new(0.0, *w)).collect();
        let acc_x: Vec<C64> = ux.iter().zip(omega).map(|(u, w)| -u * w * w).collect();
        let la = band_levels_of(std::slice::from_ref(&acc), omega, df, p_lo, p_hi);
        let lv = band_levels_of(std::slice::from_ref(&vel), omega, df, p_lo, p_hi);
        let bands = la
            .iter()
            .zip(&lv)
            .map(|((b, a), (_, v))| BandLevel {
                nominal_hz: b.nominal_hz,
                accel_db: a + 120.0,
                velocity_rms_m_s: 10f64.powf(v / 20.0),
            })
            .collect();
        let accel = time_history(&acc, &grid);
        let rms = (accel.iter().map(|a| a * a).sum::<f64>() / accel.len().max(1) as f64).sqrt();
        let peak = accel.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        out.push(ReceiverPrediction {
            receiver_x_m: table.receivers_x_m()[sp.receiver],
            dt_s: p.support.dt_s,
            velocity_m_s: time_history(&vel, &grid),
            accel_x_m_s2: time_history(&acc_x, &grid),
            accel_m_s2: accel,
            bands,
            rms_accel_m_s2: rms,
            peak_accel_m_s2: peak,
        });
    }
    Ok(ScenarioPrediction {
        variant: p.variant,
        speed_m_s: p.speed_m_s,
        natural_frequency_hz: p.natural_frequency_hz,
        tube,
        receivers: out,
        total_force_bands: p.total_force_bands.clone(),
    })
}
