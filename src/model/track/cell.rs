//! The Floquet cell ("approach A", track-model §4): one slab with its fasteners and springs,
//! exact rails through the quasi-periodic lattice sums, the slab as free-plate modes. One dense
//! solve per (ω, β) gives every cell by the Floquet mapping F_n = e^{−iβnL_s}F_0 (Eq. 16).
//!
//! Moving (Floquet) load: unit line load e^{−iβy} on the left rail (phase referenced at y = 0,
//! the factor 1/v of Eqs. 4–5 is applied by the caller). To keep the β → 0, ω → 0 limit (the
//! moving static load) exact, the rail displacement is split into the n = 0 Floquet term and the
//! rest: u(y) = S·e^{−iβy} − Σ_a R_a G'_β(y − y_a)/EI*, with the bordered equation
//! S(EI*β⁴ − mω²) + (1/L_s)Σ_a R_a e^{iβy_a} = 1 (track-model §3.5 stable form, generalised to
//! many fasteners). S is the cell average of e^{iβy}u(y): its β-integral is the time-averaged
//! moving receptance. At ω = β = 0 the bordered row states Σ_a R_a = L_s exactly (impulse
//! balance).
//!
//! Unknowns (scaled by the static fastener stiffness k0 so that all are O(1)):
//! [S̃_L, S̃_R, R^L_1..N_r, R^R_1..N_r, q̃_1..N_m] with S̃ = k0·S, q̃ = k0·q; a rigid base keeps
//! [S̃, R_1..N_r] of one rail. Size 2 + 2N_r + N_m (CFST defaults: 2 + 84 + N_m).
//! Lateral layout symmetric about the track centre: left rail at x = −x_r, right at +x_r;
//! a load on the right rail is the mirror image of a load on the left one.

use super::dense_lu::lu_factor;
use super::error::TrackError;
use super::plate::PlateRitz;
use super::rail::{lattice, sgn, Rail};
use crate::model::C64;

/// Slab modal data for the cell.
#[derive(Debug, Clone)]
pub struct SlabModes {
    /// Free-plate modal angular frequencies ω_m, rad/s.
    pub omega: Vec<f64>,
    /// Modal mass (every mode), kg.
    pub modal_mass: f64,
    /// Slab loss factor η_s.
    pub eta: f64,
    /// Mode shapes at the left/right fasteners, [a·N_m + m].
    pub phi_fl: Vec<f64>,
    /// Right rail fasteners.
    pub phi_fr: Vec<f64>,
    /// Mode shapes at the left/right springs, [b·N_m + m].
    pub phi_sl: Vec<f64>,
    /// Right springs.
    pub phi_sr: Vec<f64>,
    /// Σ_b over both spring rows of φ(s_b)φ(s_b)ᵀ, [m·N_m + n] (β- and ω-independent).
    pub spring_gram: Vec<f64>,
    /// Spring stiffness k_s, N/m.
    pub ks: f64,
    /// Spring damping c_s, N·s/m.
    pub cs: f64,
}

/// Geometry and data of one cell.
#[derive(Debug, Clone)]
pub struct Cell {
    /// Rail.
    pub rail: Rail,
    /// Fastener stiffness k_r, N/m.
    pub kr: f64,
    /// Fastener damping c_r, N·s/m.
    pub cr: f64,
    /// Cell length L_s, m.
    pub period: f64,
    /// Fastener positions in the cell, m (uniform spacing).
    pub fastener_y: Vec<f64>,
    /// Fastener spacing, m.
    pub fastener_spacing: f64,
    /// Spring positions in the cell, m (one pair per entry).
    pub spring_y: Vec<f64>,
    /// Rail lateral half spacing, m.
    pub rail_x: f64,
    /// Spring lateral half spacing, m.
    pub spring_x: f64,
    /// Slab modes (None: rigid base).
    pub slab: Option<SlabModes>,
}

/// Cell-0 response to the unit moving Floquet load e^{−iβy} on the left rail at (ω, β).
#[derive(Debug, Clone, PartialEq)]
pub struct CellResponse {
    /// Response angular frequency ω, rad/s.
    pub omega: f64,
    /// Floquet wavenumber β, rad/m.
    pub beta: f64,
    /// Cell average of e^{iβy}u_L(y) (loaded rail), m/N·m: the n = 0 rail amplitude.
    pub s_loaded: C64,
    /// Same for the unloaded rail.
    pub s_other: C64,
    /// Fastener forces (positive compressing the fastener) under the loaded rail, N per (N/m).
    pub fastener_loaded: Vec<C64>,
    /// Fastener forces under the unloaded rail.
    pub fastener_other: Vec<C64>,
    /// Spring forces on the loaded rail's side (into the base), N per (N/m); empty on a rigid base.
    pub spring_loaded: Vec<C64>,
    /// Spring forces on the other side.
    pub spring_other: Vec<C64>,
}

impl SlabModes {
    /// Build the slab modes for a cell layout.
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        plate: &PlateRitz,
        eta: f64,
        cutoff_hz: f64,
        fastener_y: &[f64],
        rail_x: f64,
        spring_y: &[f64],
        spring_x: f64,
        ks: f64,
        cs: f64,
    ) -> Result<Self, TrackError> {
        let (om, shapes) = plate.modes(&[])?;
        let n = plate.size();
        let keep: Vec<usize> =
            (0..n).filter(|&m| om[m] <= 2.0 * std::f64::consts::PI * cutoff_hz).collect();
        let nm = keep.len();
        let eval = |x: f64, y: f64| -> Vec<f64> {
            let psi = plate.basis_at(x, y);
            keep.iter().map(|&m| (0..n).map(|a| psi[a] * shapes[a * n + m]).sum()).collect()
        };
        let mut phi_fl = Vec::with_capacity(fastener_y.len() * nm);
        let mut phi_fr = Vec::with_capacity(fastener_y.len() * nm);
        for &y in fastener_y {
            phi_fl.extend(eval(-rail_x, y));
            phi_fr.extend(eval(rail_x, y));
        }
        let mut phi_sl = Vec::with_capacity(spring_y.len() * nm);
        let mut phi_sr = Vec::with_capacity(spring_y.len() * nm);
        for &y in spring_y {
            phi_sl.extend(eval(-spring_x, y));
            phi_sr.extend(eval(spring_x, y));
        }
        let mut spring_gram = vec![0.0; nm * nm];
        for phis in [&phi_sl, &phi_sr] {
            for b in 0..spring_y.len() {
                let pb = &phis[b * nm..(b + 1) * nm];
                for m in 0..nm {
                    for k in 0..nm {
                        spring_gram[m * nm + k] += pb[m] * pb[k];
                    }
                }
            }
        }
        Ok(SlabModes {
            spring_gram,
            omega: keep.iter().map(|&m| om[m]).collect(),
            modal_mass: plate.rho_h * plate.length * plate.width,
            eta,
            phi_fl,
            phi_fr,
            phi_sl,
            phi_sr,
            ks,
            cs,
        })
    }

    /// Number of modes kept.
    pub fn len(&self) -> usize {
        self.omega.len()
    }
    /// True if no mode is kept.
    pub fn is_empty(&self) -> bool {
        self.omega.is_empty()
    }
}

impl Cell {
    fn nr(&self) -> usize {
        self.fastener_y.len()
    }

    /// Toeplitz table of the fastener–fastener kernel k0·K(mL)/EI*, index m + N_r − 1; `prime`
    /// selects G' (moving, bordered) or G (point load).
    fn kernel_table(
        &self,
        omega: f64,
        beta: f64,
        prime: bool,
        k0: f64,
    ) -> Result<Vec<C64>, TrackError> {
        let nr = self.nr();
        let lam = self.rail.lambda(omega);
        let ei = self.rail.ei_star(omega);
        let mut t = Vec::with_capacity(2 * nr - 1);
        for m in -(nr as i64 - 1)..=(nr as i64 - 1) {
            let (g, gp) = lattice(m as f64 * self.fastener_spacing, beta, lam, self.period);
            let v = if prime { gp } else { g } * k0 / ei;
            if !v.re.is_finite() || !v.im.is_finite() {
                return Err(TrackError::NonFinite { context: "rail lattice sum", omega, beta });
            }
            t.push(v);
        }
        Ok(t)
    }

    /// Assemble and solve; `point` = Some(x_F) for a stationary quasi-periodic point-load array
    /// at x_F + jL_s (returns the response in `s_loaded` = u(x_F)), None for the moving load.
    fn solve_inner(
        &self,
        omega: f64,
        beta: f64,
        point: Option<f64>,
    ) -> Result<CellResponse, TrackError> {
        let nr = self.nr();
        let k0 = self.kr;
        let krs = C64::new(self.kr, omega * self.cr);
        let ei = self.rail.ei_star(omega);
        let lam = self.rail.lambda(omega);
        let bordered = point.is_none();
        let kt = self.kernel_table(omega, beta, bordered, k0)?;
        let nb = if bordered {
            if self.slab.is_some() {
                2
            } else {
                1
            }
        } else {
            0
        };
        let nrails = if self.slab.is_some() { 2 } else { 1 };
        let nm = self.slab.as_ref().map_or(0, |s| s.len());
        let n = nb + nrails * nr + nm;
        let mut a = vec![C64::new(0.0, 0.0); n * n];
        let mut rhs = vec![C64::new(0.0, 0.0); n];
        let lsp = self.fastener_spacing;
        let i = C64::i();
        let ph_in: Vec<C64> = self.fastener_y.iter().map(|&y| (i * beta * y).exp()).collect();
        for rho in 0..nrails {
            let r0 = nb + rho * nr;
            if bordered {
                a[rho * n + rho] =
                    (ei * beta.powi(4) - self.rail.mass * omega * omega) * (lsp / k0);
                for aa in 0..nr {
                    a[rho * n + r0 + aa] = ph_in[aa] / nr as f64;
                }
                if rho == 0 {
                    rhs[0] = C64::new(lsp, 0.0);
                }
            }
            for aa in 0..nr {
                let row = r0 + aa;
                for bb in 0..nr {
                    a[row * n + r0 + bb] = kt[aa + nr - 1 - bb];
                }
                a[row * n + row] += k0 / krs;
                if bordered {
                    a[row * n + rho] = -ph_in[aa].conj();
                } else if rho == 0 {
                    if let Some(xf) = point {
                        let (g, _) = lattice(self.fastener_y[aa] - xf, beta, lam, self.period);
                        rhs[row] = g * k0 / ei;
                    }
                }
            }
        }
        if let Some(s) = &self.slab {
            let q0 = nb + 2 * nr;
            let ksst = C64::new(s.ks, omega * s.cs) / k0;
            let sg = sgn(omega);
            for m in 0..nm {
                let row = q0 + m;
                let km =
                    C64::new(s.omega[m].powi(2), s.omega[m].powi(2) * s.eta * sg) - omega * omega;
                a[row * n + row] += km * s.modal_mass / k0;
                for nn in 0..nm {
                    a[row * n + q0 + nn] += ksst * s.spring_gram[m * nm + nn];
                }
                for aa in 0..nr {
                    a[row * n + nb + aa] = C64::new(-s.phi_fl[aa * nm + m], 0.0);
                    a[row * n + nb + nr + aa] = C64::new(-s.phi_fr[aa * nm + m], 0.0);
                    a[(nb + aa) * n + row] = C64::new(s.phi_fl[aa * nm + m], 0.0);
                    a[(nb + nr + aa) * n + row] = C64::new(s.phi_fr[aa * nm + m], 0.0);
                }
            }
        }
        let lu = lu_factor(n, a, "track cell", omega, beta)?;
        let x = lu.solve(&rhs);
        if x.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
            return Err(TrackError::NonFinite { context: "track cell", omega, beta });
        }
        let fl: Vec<C64> = x[nb..nb + nr].to_vec();
        let fo: Vec<C64> = if nrails == 2 { x[nb + nr..nb + 2 * nr].to_vec() } else { Vec::new() };
        let (sl, so) = match point {
            None => (x[0] / k0, if nb == 2 { x[1] / k0 } else { C64::new(0.0, 0.0) }),
            Some(xf) => {
                let (g0, _) = lattice(0.0, beta, lam, self.period);
                let mut u = g0 / ei;
                for (bb, r) in fl.iter().enumerate() {
                    let (g, _) = lattice(xf - self.fastener_y[bb], beta, lam, self.period);
                    u -= *r * g / ei;
                }
                let mut uo = C64::new(0.0, 0.0);
                for (bb, r) in fo.iter().enumerate() {
                    let (g, _) = lattice(xf - self.fastener_y[bb], beta, lam, self.period);
                    uo -= *r * g / ei;
                }
                (u, uo)
            }
        };
        let (mut spl, mut spo) = (Vec::new(), Vec::new());
        if let Some(s) = &self.slab {
            let q0 = nb + 2 * nr;
            let q = &x[q0..q0 + nm];
            let ksst = C64::new(s.ks, omega * s.cs) / k0;
            for b in 0..self.spring_y.len() {
                let wl: C64 = (0..nm).map(|m| q[m] * s.phi_sl[b * nm + m]).sum();
                let wr: C64 = (0..nm).map(|m| q[m] * s.phi_sr[b * nm + m]).sum();
                spl.push(ksst * wl);
                spo.push(ksst * wr);
            }
        }
        Ok(CellResponse {
            omega,
            beta,
            s_loaded: sl,
            s_other: so,
            fastener_loaded: fl,
            fastener_other: fo,
            spring_loaded: spl,
            spring_other: spo,
        })
    }

    /// Cell-0 response to the moving Floquet load e^{−iβy} on the left rail.
    pub fn solve_moving(&self, omega: f64, beta: f64) -> Result<CellResponse, TrackError> {
        self.solve_inner(omega, beta, None)
    }

    /// Stationary quasi-periodic point loads e^{−iβjL_s}δ(y − x_F − jL_s) on the left rail:
    /// `s_loaded` is the rail displacement at x_F (m/N), `s_other` the other rail's displacement
    /// at the same y; forces as in [`CellResponse`].
    pub fn solve_point(&self, omega: f64, beta: f64, x_f: f64) -> Result<CellResponse, TrackError> {
        self.solve_inner(omega, beta, Some(x_f))
    }
}
