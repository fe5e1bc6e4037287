//! A row-pile barrier in the full chain (`predict ground` scenarios `+piles`, `+hollow-piles`):
//! the transmission of the 2D
//! finite-row model ([`crate::model::bandgap::finite_rows`]) applied to the ground transfer of the
//! waves that cross the barrier. **A documented approximation of a 3D pile–soil interaction.**
//!
//! The 2.5D ground model already decomposes the field into wavenumbers k_y along the tunnel,
//! which is also along the rows; so each component G(x_r; x_p, k_y, ω) of a receiver behind
//! the barrier is scaled by the barrier's amplitude transmission for a plane wave of the same
//! frequency and along-row wavenumber:
//!
//! * **Vertical component** (G_z, what the criteria use) ← the out-of-plane (anti-plane, u_z)
//!   family of the horizontal cross-section, the family of the design gap (ground-and-piles
//!   §4.1), at the angle of incidence sin θ = k_y / k_s, k_s = ω / Vs of the lattice matrix.
//!   The factor is tabulated on `sin_theta` and interpolated linearly; components beyond the
//!   last tabulated angle (grazing waves, and k_y > k_s: waves slower than the matrix's shear
//!   wave along the row, i.e. the top layer's surface waves and near fields) take the last
//!   angle's factor (`BeyondCone::Clamp`, default) or pass unchanged (`Transparent`).
//! * **Lateral component** (G_x, across the rows) ← in-plane P at normal incidence (the 2D
//!   model has no oblique in-plane incidence; mode conversion is neglected).
//! * **Band averaging.** The chain evaluates H at `n_omega` solve frequencies per band and
//!   uses each for the bins nearest to it (log scale); the barrier's transmission varies much
//!   faster than that (a 34 dB peak in a 1.7 Hz gap). So each solve frequency gets
//!   √⟨|T|²⟩, the energy mean over `sub_frequencies` log-spaced frequencies of the sub-band it
//!   represents: the band level of a spectrum that is flat across the sub-band is then exact.
//!   The phase of T is dropped (the coherent sum over supports keeps the unbarriered phase).
//! * **Which waves cross.** A receiver behind the strip [x_front, x_back] from a load in front
//!   of it (or the reverse) is scaled; same-side pairs are unchanged (reflection from the rows
//!   back towards the tunnel is neglected); a receiver or load inside the strip is refused.
//!
//! What it neglects (quantified below where possible): k_z = 0 (infinitely long piles:
//! waves passing under the 24 m piles and the free surface's Rayleigh character are not in the
//! 2D model), the layering (the matrix is one layer), multiple scattering between the barrier
//! and the tunnel, and in-plane mode conversion. Pure: no IO.
//!
//! # Placement and settings
//!
//! The rows lie parallel to the tunnels. `distance_from_centreline_m` (20 m, not in the paper) is
//! read as the first row's pile axes; the rows occupy the strip from first − a/2 to
//! first + (N − 1)·a + a/2, i.e. **19.25–23.75 m**. A receiver inside the strip (20 m) is refused
//! with an error naming it. The factor is tabulated at sin θ = 0, 0.2, 0.4, 0.6, 0.8, 0.95.
//! Band averaging uses 6 log-spaced sub-frequencies (`--barrier-sub-frequencies`). Loss factor:
//! 2ζ = 0.06 of the matrix layer (silty clay) for every material (the paper gives no rubber
//! damping; `--barrier-loss-factor`). A pile scenario reuses its track's passage (the source is
//! unchanged; only the path is); the document gains `barriers[]` (geometry, gaps, per-band 2D
//! insertion loss, the under-the-tips estimate) and per pile scenario an `insertion_loss[]` entry
//! against its own track (`reference`). The report puts the scenarios on one plot against the VC
//! curves with each lattice's band diagram beside it (the paper's Figs. 12, 16, 17).
//!
//! Waves passing under the 24 m piles: the fraction of a Rayleigh wave's energy below the tips
//! in a half-space of the matrix soil (closed form, tested against quadrature) is 30 % at 5 Hz,
//! **11.6 % at 8 Hz**, 5.8 % at 10 Hz and < 1 % above 16 Hz. If that fraction passes
//! unattenuated, the 2D band IL at normal incidence falls from 6.4 to **4.9 dB in the 8 Hz band**
//! and from 1.15 to 0.92 dB at 6.3 Hz (`barriers[].bands[].il_with_leak_db`;
//! `--barrier-depth-leak` applies it). The free surface's effect on the pile modes is not
//! estimated.
//!
//! # Results at 36 m
//!
//! Default site, tube 0, 1 line per band, committed 1–50 Hz cache (`tests/it/predict_ground.rs`
//! prints them); levels dB re 1e-6 m/s², IL = level without − with:
//!
//! | band (Hz) | 1–4 | 5 | 6.3 | 8 | 10 | 12.5 | 16 | 20 | 31.5 | 40 | 50 |
//! |---|---|---|---|---|---|---|---|---|---|---|---|
//! | ordinary | | 31.3 | 23.0 | 24.2 | 25.2 | 26.8 | 26.9 | 36.1 | 34.5 | 47.3 | 50.0 |
//! | SFST | | 23.6 | 29.6 | 29.6 | 25.2 | 21.8 | 17.6 | 23.3 | 15.2 | 25.5 | 25.8 |
//! | SFST + piles | | 23.5 | 27.5 | 22.7 | 22.8 | 20.0 | 16.0 | 22.3 | 14.4 | 21.8 | 22.6 |
//! | IL, piles | −0.1…0.1 | 0.1 | 2.1 | 6.9 | 2.4 | 1.8 | 1.6 | 1.1 | 0.8 | 3.7 | 3.2 |
//! | IL, hollow piles | 0.0…0.4 | 0.6 | 0.3 | 0.5 | 0.3 | 0.2 | 0.2 | 0.0 | 0.0 | −0.3 | −0.3 |
//!
//! * Local-resonance piles (out-of-plane gap 7.31–9.01 Hz): the level near the SFST resonance
//!   falls by 2.1 / 6.9 / 2.4 dB in the 6.3 / 8 / 10 Hz bands, against the paper's "≈ 3–5 dB at
//!   6–12 Hz". In the 8 Hz band SFST + piles (22.7 dB) is below ordinary track (24.2 dB), as the
//!   paper reports; in the 6.3 Hz band it is still 4.5 dB above. RMS acceleration 6.12e-5 →
//!   4.48e-5 m/s² (−1.6e-5; the paper: −0.2e-4), peak 3.20e-4 → 2.19e-4 m/s² (−31 %; the paper:
//!   ≈ −10 %). The 40–50 Hz effect is the second out-of-plane gap (45.8–46.4 Hz). The test
//!   asserts 3 < IL(8 Hz) < 20 dB, |IL| < 0.5 dB at 1–4 Hz and a lower RMS.
//! * Hollow pipe piles: the paper's result is not reproduced. The paper finds 4–10 dB more
//!   reduction than the local-resonance piles near 7 Hz. In the 2D model the hollow concrete tube
//!   has no out-of-plane gap below 50 Hz (its first gaps are in-plane, ≈ 248 Hz), its 2D IL at
//!   normal incidence is −0.02…0.03 dB up to 25 Hz, and the receiver level changes by ≤ 0.6 dB
//!   (test: |IL| < 1 dB). At 7 Hz the shear wavelength (41 m) is 27 lattice constants, with no
//!   resonator and the Bragg range at c_s/2a ≈ 97 Hz, so a 2D lattice of thin tubes is nearly
//!   transparent. Whatever makes them work in the paper's 3D FE model (the finite length in a
//!   layered half-space, surface-wave scattering) is outside this approximation.
//!
//! Cost (dev build, the 2-core VM, idle): the barrier factors of one pile kind on the 1–50 Hz
//! table are 18 bands × 2 solve frequencies × 6 sub-frequencies × 7 waves = 1 512 2D solves,
//! 12.5 s wall / 19 CPU-s (`predict ground --scenarios sfst` 19.2 s vs `sfst,sfst+piles` 31.6 s,
//! `--no-band-diagram`). The 4-scenario command `predict ground --band-hi 50 --scenarios
//! ordinary,sfst,sfst+piles,sfst+hollow-piles` takes 78 s wall in the dev build.
//!
//! Tests: `tests/it/model_chain.rs` (`barrier_scales_exactly_the_waves_that_cross_it`: rows of the
//! matrix itself change the 36 m level by < 0.05 dB; hand-set factors scale exactly the crossing
//! receiver (1e-12) and leave the one in front bit-identical; the angle table interpolates and
//! clamps; a receiver inside the strip and factors of another table are errors;
//! `rayleigh_energy_below_the_tips_matches_quadrature`: the Rayleigh speed for ν = ¼ against
//! ξ² = 2 − 2/√3, the energy fraction against an independent quadrature, 1e-4);
//! `tests/it/predict_ground.rs` (the four scenarios end to end).

use super::table::TransferTable;
use super::ChainError;
use crate::dsp::octave::Band;
use crate::model::bandgap::finite_rows::{Barrier, BarrierOptions, Incident};
use crate::model::bandgap::{Mesh, UnitCell};
use rayon::prelude::*;

/// What components beyond the last tabulated angle of incidence get.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BeyondCone {
    /// The last tabulated angle's factor (default).
    Clamp,
    /// No barrier effect (factor 1).
    Transparent,
}

/// The half-space whose Rayleigh wave estimates how much energy passes under the piles
/// ([`rayleigh_energy_below`]): what the 2D model's infinitely long piles neglect.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthLeak {
    /// Pile length (depth of the tips below the surface), m.
    pub pile_length_m: f64,
    /// Wave speeds of the homogeneous half-space used for the estimate, m/s.
    pub vs_m_s: f64,
    pub vp_m_s: f64,
    /// Whether the leak is applied to the factors (|T|²_eff = f_below + (1 − f_below)·|T|²)
    /// or only reported.
    pub apply: bool,
}

/// The barrier's position and the model settings.
#[derive(Debug, Clone, PartialEq)]
pub struct BarrierSpec {
    /// The strip the rows occupy across the section, m (x lateral from the line centreline).
    pub x_front_m: f64,
    pub x_back_m: f64,
    pub rows: usize,
    /// Sorted angles of incidence (as sin θ, from 0, each < 1) of the out-of-plane table.
    pub sin_theta: Vec<f64>,
    /// Frequencies per solve-frequency sub-band of the energy mean.
    pub sub_frequencies: usize,
    pub beyond_cone: BeyondCone,
    /// The under-the-tips estimate (reported per band; applied when `apply`).
    pub depth_leak: DepthLeak,
    /// The 2D barrier model (mesh, PML, loss factor); `incidence_deg` is set per angle.
    pub options: BarrierOptions,
}

impl BarrierSpec {
    /// Rows of period `a_m` whose first row's pile axes lie `first_row_x_m` from the line
    /// centreline, rows further out every `a_m`: the strip is
    /// [first − a/2, first + (rows − 1)·a + a/2]. Default angles sin θ = 0, 0.2, …, 0.8, 0.95,
    /// 6 sub-frequencies, clamp beyond the cone, the loss factor given.
    pub fn behind_first_row(
        first_row_x_m: f64,
        a_m: f64,
        rows: usize,
        loss_factor: f64,
        depth_leak: DepthLeak,
    ) -> Self {
        BarrierSpec {
            x_front_m: first_row_x_m - a_m / 2.0,
            x_back_m: first_row_x_m + (rows as f64 - 0.5) * a_m,
            rows,
            sin_theta: vec![0.0, 0.2, 0.4, 0.6, 0.8, 0.95],
            sub_frequencies: 6,
            beyond_cone: BeyondCone::Clamp,
            depth_leak,
            options: BarrierOptions { loss_factor, ..BarrierOptions::default() },
        }
    }

    fn validate(&self) -> Result<(), ChainError> {
        let bad = |field: &'static str, value: String, expected: &str| ChainError::BadSpec {
            field,
            value,
            expected: expected.into(),
        };
        if !(self.x_front_m.is_finite() && self.x_back_m > self.x_front_m) {
            return Err(bad(
                "barrier strip",
                format!("{}–{} m", self.x_front_m, self.x_back_m),
                "finite, front < back",
            ));
        }
        let s = &self.sin_theta;
        let sorted = s.windows(2).all(|w| w[1] > w[0]);
        if s.first() != Some(&0.0) || !sorted || s.iter().any(|v| v.is_nan() || *v >= 1.0) {
            return Err(bad("barrier sin_theta", format!("{s:?}"), "increasing from 0, each < 1"));
        }
        if self.sub_frequencies == 0 || self.rows == 0 {
            return Err(bad(
                "barrier rows / sub_frequencies",
                format!("{} / {}", self.rows, self.sub_frequencies),
                "≥ 1",
            ));
        }
        Ok(())
    }
}

/// The factors of one solve frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveFactors {
    /// rad/s (the table's solve frequency).
    pub omega: f64,
    /// Shear wavenumber of the lattice matrix, rad/m.
    pub k_s: f64,
    /// √⟨|T|²⟩ of the out-of-plane wave at each `sin_theta`.
    pub vertical: Vec<f64>,
    /// √⟨|T|²⟩ of the in-plane P wave at normal incidence.
    pub lateral: f64,
}

/// The barrier's factors on a table's solve frequencies.
#[derive(Debug, Clone, PartialEq)]
pub struct BarrierFactors {
    pub spec: BarrierSpec,
    /// Parallel to `table.bands[b].freqs[i]`.
    pub bands: Vec<Vec<SolveFactors>>,
    /// Per band at normal incidence, out of plane.
    pub band_normal: Vec<BandBarrierIl>,
}

/// A band's out-of-plane insertion loss at normal incidence, with and without the energy that
/// passes under the pile tips.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandBarrierIl {
    pub nominal_hz: f64,
    /// −10·log₁₀ of the band's energy-mean |T|² of the 2D model, dB.
    pub il_2d_db: f64,
    /// Rayleigh-wave energy fraction below the tips at the band's centre frequency.
    pub fraction_below_tips: f64,
    /// The same IL with that fraction passing unattenuated, dB (what `apply` uses).
    pub il_with_leak_db: f64,
}

impl BarrierFactors {
    /// The vertical factor of band `b`, solve frequency `i`, at along-row wavenumber `k_y`.
    pub fn vertical(&self, b: usize, i: usize, k_y: f64) -> f64 {
        let f = &self.bands[b][i];
        let s = (k_y.abs() / f.k_s).max(0.0);
        let grid = &self.spec.sin_theta;
        let last = grid.len() - 1;
        if s >= grid[last] {
            return match self.spec.beyond_cone {
                BeyondCone::Clamp => f.vertical[last],
                BeyondCone::Transparent => 1.0,
            };
        }
        let j = grid.partition_point(|g| *g <= s).saturating_sub(1).min(last - 1);
        let t = (s - grid[j]) / (grid[j + 1] - grid[j]);
        f.vertical[j] * (1.0 - t) + f.vertical[j + 1] * t
    }

    /// Whether a wave from lateral position `x_load` to `x_receiver` crosses the strip; an
    /// error when either lies inside it.
    pub fn crosses(&self, x_load: f64, x_receiver: f64) -> Result<bool, ChainError> {
        let (a, b) = (self.spec.x_front_m, self.spec.x_back_m);
        for (what, x) in [("receiver", x_receiver), ("load", x_load)] {
            if x > a && x < b {
                return Err(ChainError::BadSpec {
                    field: "barrier strip",
                    value: format!("{a}–{b} m"),
                    expected: format!(
                        "a {what} at x = {x} m lies inside the pile rows; the model applies \
                         only behind them"
                    ),
                });
            }
        }
        Ok((x_load <= a && x_receiver >= b) || (x_load >= b && x_receiver <= a))
    }
}

/// Log-spaced midpoints of `n` equal sub-intervals of [lo, hi], Hz.
fn log_midpoints(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let r = (hi / lo).ln();
    (0..n).map(|i| lo * (r * (i as f64 + 0.5) / n as f64).exp()).collect()
}

/// The sub-band each solve frequency of a band represents (bins nearest to it on a log scale).
fn sub_bands(band: Band, solve_hz: &[f64]) -> Vec<(f64, f64)> {
    (0..solve_hz.len())
        .map(|i| {
            let lo = if i == 0 { band.lower_hz } else { (solve_hz[i - 1] * solve_hz[i]).sqrt() };
            let hi = if i + 1 == solve_hz.len() {
                band.upper_hz
            } else {
                (solve_hz[i] * solve_hz[i + 1]).sqrt()
            };
            (lo, hi)
        })
        .collect()
}

/// Computes the factors of `rows` rows of `cell` on the solve frequencies of `table` (every
/// 2D solve in parallel on rayon).
pub fn barrier_factors(
    table: &TransferTable,
    cell: &UnitCell,
    spec: &BarrierSpec,
) -> Result<BarrierFactors, ChainError> {
    spec.validate()?;
    let mesh = Mesh::o_grid(cell, &spec.options.mesh)?;
    let top = table.bands.last().map_or(1.0, |b| Band::new(b.band_n).upper_hz);
    let barrier = Barrier::new(&mesh, cell.matrix, spec.rows, top, &spec.options)?;
    let vs = cell.matrix.vs();
    let na = spec.sin_theta.len();
    let ns = spec.sub_frequencies;
    // Jobs: (band, solve, sub-frequency Hz, angle index or None for in-plane P).
    let mut jobs: Vec<(usize, usize, f64, Option<usize>)> = Vec::new();
    for (bi, b) in table.bands.iter().enumerate() {
        let solve_hz: Vec<f64> =
            b.freqs.iter().map(|f| f.omega / (2.0 * std::f64::consts::PI)).collect();
        for (fi, (lo, hi)) in sub_bands(Band::new(b.band_n), &solve_hz).into_iter().enumerate() {
            for f in log_midpoints(lo, hi, ns) {
                jobs.extend((0..na).map(|a| (bi, fi, f, Some(a))));
                jobs.push((bi, fi, f, None));
            }
        }
    }
    let t2: Vec<f64> = jobs
        .par_iter()
        .map(|&(_, _, f, angle)| {
            let (inc, deg) = match angle {
                Some(a) => (Incident::Sh, spec.sin_theta[a].asin().to_degrees()),
                None => (Incident::P, 0.0),
            };
            let opts = BarrierOptions { incidence_deg: deg, ..spec.options };
            barrier.solve(inc, f, &opts).map(|p| p.transmission)
        })
        .collect::<Result<_, _>>()?;
    let mut bands: Vec<Vec<SolveFactors>> = table
        .bands
        .iter()
        .map(|b| {
            b.freqs
                .iter()
                .map(|f| SolveFactors {
                    omega: f.omega,
                    k_s: f.omega / vs,
                    vertical: vec![0.0; na],
                    lateral: 0.0,
                })
                .collect()
        })
        .collect();
    let leak = spec.depth_leak;
    let below = |f: f64| rayleigh_energy_below(leak.vs_m_s, leak.vp_m_s, f, leak.pile_length_m);
    // (Σ|T|² 2D, Σ|T|² with the leak, count) of each band at normal incidence.
    let mut normal = vec![(0.0, 0.0, 0usize); table.bands.len()];
    for (&(bi, fi, f, angle), &t_2d) in jobs.iter().zip(&t2) {
        let fb = below(f);
        let t_leak = fb + (1.0 - fb) * t_2d;
        let t = if leak.apply { t_leak } else { t_2d };
        let sf = &mut bands[bi][fi];
        match angle {
            Some(a) => {
                sf.vertical[a] += t / ns as f64;
                if a == 0 {
                    normal[bi].0 += t_2d;
                    normal[bi].1 += t_leak;
                    normal[bi].2 += 1;
                }
            }
            None => sf.lateral += t / ns as f64,
        }
    }
    for sf in bands.iter_mut().flatten() {
        sf.vertical.iter_mut().for_each(|v| *v = v.sqrt());
        sf.lateral = sf.lateral.sqrt();
    }
    let band_normal = table
        .bands
        .iter()
        .zip(&normal)
        .map(|(b, (s2d, sleak, n))| {
            let band = Band::new(b.band_n);
            let n = (*n).max(1) as f64;
            BandBarrierIl {
                nominal_hz: band.nominal_hz,
                il_2d_db: -10.0 * (s2d / n).log10(),
                fraction_below_tips: below(band.center_hz),
                il_with_leak_db: -10.0 * (sleak / n).log10(),
            }
        })
        .collect();
    Ok(BarrierFactors { spec: spec.clone(), bands, band_normal })
}

/// The Rayleigh-wave speed of a homogeneous half-space, m/s: the root ξ = c/Vs in (0.5, 1) of
/// (2 − ξ²)² = 4·√(1 − ξ²·Vs²/Vp²)·√(1 − ξ²), by bisection to 1e-12.
pub fn rayleigh_speed(vs_m_s: f64, vp_m_s: f64) -> f64 {
    let k2 = (vs_m_s / vp_m_s).powi(2);
    let r = |x: f64| {
        let x2 = x * x;
        (2.0 - x2).powi(2) - 4.0 * (1.0 - x2 * k2).sqrt() * (1.0 - x2).sqrt()
    };
    let (mut lo, mut hi) = (0.5, 1.0);
    while hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        if r(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi) * vs_m_s
}

/// The fraction of a Rayleigh wave's energy, ∫(|u_x|² + |u_z|²)dz, below depth `depth_m` in a
/// homogeneous half-space at `f_hz`: with k = ω/c_R, q = k√(1 − c_R²/Vp²),
/// s = k√(1 − c_R²/Vs²), u_x ∝ k(e^{−qz} − (2qs/(k² + s²))·e^{−sz}) and
/// u_z ∝ q(e^{−qz} − (2k²/(k² + s²))·e^{−sz}) (Achenbach, *Wave propagation in elastic
/// solids*, §5.11), integrated in closed form. A 1D estimate of what passes under the piles.
pub fn rayleigh_energy_below(vs_m_s: f64, vp_m_s: f64, f_hz: f64, depth_m: f64) -> f64 {
    let c = rayleigh_speed(vs_m_s, vp_m_s);
    let k = 2.0 * std::f64::consts::PI * f_hz / c;
    let q = k * (1.0 - (c / vp_m_s).powi(2)).sqrt();
    let s = k * (1.0 - (c / vs_m_s).powi(2)).sqrt();
    let d = k * k + s * s;
    // Each component is amp·(e^{−qz} + b·e^{−sz}).
    let comps = [(k, -2.0 * q * s / d), (q, -2.0 * k * k / d)];
    let energy = |l: f64| -> f64 {
        comps
            .iter()
            .map(|&(amp, b)| {
                amp * amp
                    * ((-2.0 * q * l).exp() / (2.0 * q)
                        + 2.0 * b * (-(q + s) * l).exp() / (q + s)
                        + b * b * (-2.0 * s * l).exp() / (2.0 * s))
            })
            .sum()
    };
    (energy(depth_m.max(0.0)) / energy(0.0)).clamp(0.0, 1.0)
}
