//! Wheel–rail coupling, the paper's Eq. 14 for all wheels at each excitation frequency ω_F:
//! F = −[A_wheel + A_rail + k_C⁻¹]⁻¹·U_rough (track-model §1, §6.2). Contact force positive in
//! compression, wheel displacement positive down (U_w = −A_wheel·F), rail displacement
//! +A_rail·F, positive roughness a dip. A_rail(j, k) = ᾱ(y_j − y_k) (receiver j, source k), the
//! time-averaged (n = 0) moving receptance, same-rail or other-rail form; it is not symmetric.
//! ω_F = 0 is rejected (the free vehicle is singular there; the static axle load is applied as
//! a moving constant load in the support forces instead).
//!
//! The vehicle enters only through [`WheelReceptance`], so this module does not depend on the
//! vehicle model. Cost per ω_F: one β sweep of cell solves (shared by all wheel pairs) plus one
//! N×N complex solve (N = 48 for the six-car train).

use super::cell::Cell;
use super::dense_lu::lu_factor;
use super::error::TrackError;
use super::moving::{moving_receptance, BetaQuadrature, MovingReceptance};
use crate::model::C64;
use faer::Mat;

/// Which rail a wheel runs on (left rail at x = −x_r).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RailSide {
    /// Left rail.
    Left,
    /// Right rail.
    Right,
}

/// A wheel: its position along the track at t = 0 (m, train moving towards +y) and its rail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wheel {
    /// y_k at t = 0, m.
    pub y_m: f64,
    /// Rail.
    pub side: RailSide,
}

/// Receptance matrix of the vehicle at the wheel contacts, A_wheel(ω_F) (m/N), N×N in the
/// order of the `wheels` slice given to [`couple`]. Any `Fn(f64) -> Mat<C64> + Sync` is one.
pub trait WheelReceptance: Sync {
    /// A_wheel at excitation angular frequency ω_F > 0 (rad/s).
    fn wheel_receptance(&self, omega_f: f64) -> Mat<C64>;
}

impl<F: Fn(f64) -> Mat<C64> + Sync> WheelReceptance for F {
    fn wheel_receptance(&self, omega_f: f64) -> Mat<C64> {
        self(omega_f)
    }
}

/// Dynamic wheel–rail forces (amplitudes at +ω_F; the −ω_F line is the complex conjugate).
#[derive(Debug, Clone, PartialEq)]
pub struct WheelForces {
    /// Excitation frequencies ω_F > 0, rad/s.
    pub omega_f: Vec<f64>,
    /// forces\[f\]\[k\]: complex amplitude of wheel k at ω_F\[f\], N.
    pub forces: Vec<Vec<C64>>,
}

/// The distinct receiver-minus-source offsets y_j − y_k of a wheel set, ascending.
pub fn wheel_offsets(wheels: &[Wheel]) -> Vec<f64> {
    let mut uniq: Vec<f64> = Vec::with_capacity(wheels.len() * wheels.len());
    for j in wheels {
        for k in wheels {
            uniq.push(j.y_m - k.y_m);
        }
    }
    uniq.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    uniq.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    uniq
}

/// A_rail (row-major N×N) from moving receptances evaluated at [`wheel_offsets`].
pub fn rail_matrix_from(wheels: &[Wheel], mr: &MovingReceptance) -> Vec<C64> {
    let n = wheels.len();
    let uniq = &mr.offsets_m;
    let mut a = vec![C64::new(0.0, 0.0); n * n];
    if uniq.is_empty() {
        return a;
    }
    for (jj, j) in wheels.iter().enumerate() {
        for (kk, k) in wheels.iter().enumerate() {
            let s = j.y_m - k.y_m;
            let idx = uniq.partition_point(|u| *u < s - 1e-9);
            let idx = idx.min(uniq.len() - 1);
            a[jj * n + kk] = if j.side == k.side { mr.same_rail[idx] } else { mr.other_rail[idx] };
        }
    }
    a
}

/// A_rail for the wheel set at ω_F (row-major N×N).
pub fn rail_matrix(
    cell: &Cell,
    wheels: &[Wheel],
    omega_f: f64,
    v: f64,
    quad: &BetaQuadrature,
) -> Result<Vec<C64>, TrackError> {
    let uniq = wheel_offsets(wheels);
    let mr = moving_receptance(cell, omega_f, v, &uniq, quad)?;
    Ok(rail_matrix_from(wheels, &mr))
}

/// Eq. 14 for one line: F = −[A_wheel + A_rail + K_H⁻¹]⁻¹·r, with `a_rail` row-major N×N.
pub fn solve_line(
    omega_f: f64,
    mut a_rail: Vec<C64>,
    a_wheel: &Mat<C64>,
    hertz_n_m: &[f64],
    roughness: &[C64],
) -> Result<Vec<C64>, TrackError> {
    let n = hertz_n_m.len();
    if roughness.len() != n {
        return Err(TrackError::Dimension {
            what: "roughness amplitudes per wheel",
            expected: n,
            got: roughness.len(),
        });
    }
    if a_wheel.nrows() != n || a_wheel.ncols() != n || a_rail.len() != n * n {
        return Err(TrackError::Dimension {
            what: "wheel receptance matrix",
            expected: n,
            got: a_wheel.nrows(),
        });
    }
    for j in 0..n {
        for k in 0..n {
            a_rail[j * n + k] += a_wheel[(j, k)];
        }
        a_rail[j * n + j] += 1.0 / hertz_n_m[j];
    }
    let lu = lu_factor(n, a_rail, "Eq. 14 wheel-rail coupling", omega_f, 0.0)?;
    let rhs: Vec<C64> = roughness.iter().map(|z| -z).collect();
    let x = lu.solve(&rhs);
    if x.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
        return Err(TrackError::NonFinite { context: "Eq. 14", omega: omega_f, beta: 0.0 });
    }
    Ok(x)
}

/// Every linearised Hertz stiffness k_H must be positive (N/m).
pub(crate) fn check_hertz(hertz_n_m: &[f64]) -> Result<(), TrackError> {
    for (i, k) in hertz_n_m.iter().enumerate() {
        super::error::positive(&format!("hertz_n_m[{i}]"), *k, "linearised Hertz stiffness")?;
    }
    Ok(())
}

/// An excitation line of Eq. 14 needs ω_F finite and > 0 (rad/s): the free vehicle is
/// singular at 0.
pub(crate) fn check_excitation(omega_f: f64) -> Result<(), TrackError> {
    if omega_f.is_finite() && omega_f > 0.0 {
        Ok(())
    } else {
        Err(TrackError::ZeroExcitationFrequency { omega_f })
    }
}

/// Eq. 14 at each ω_F. `roughness[f][k]` is the complex roughness amplitude of wheel k at
/// ω_F\[f\] (m; positive = dip); `hertz_n_m[k]` the linearised contact stiffness k_H of wheel k.
#[allow(clippy::too_many_arguments)]
pub fn couple(
    cell: &Cell,
    v: f64,
    wheels: &[Wheel],
    omega_f: &[f64],
    wheel_receptance: &dyn WheelReceptance,
    hertz_n_m: &[f64],
    roughness: &[Vec<C64>],
    quad: &BetaQuadrature,
) -> Result<WheelForces, TrackError> {
    let n = wheels.len();
    if hertz_n_m.len() != n {
        return Err(TrackError::Dimension {
            what: "hertz stiffness per wheel",
            expected: n,
            got: hertz_n_m.len(),
        });
    }
    if roughness.len() != omega_f.len() {
        return Err(TrackError::Dimension {
            what: "roughness lines",
            expected: omega_f.len(),
            got: roughness.len(),
        });
    }
    check_hertz(hertz_n_m)?;
    let mut out = Vec::with_capacity(omega_f.len());
    if n == 0 {
        return Ok(WheelForces {
            omega_f: omega_f.to_vec(),
            forces: vec![Vec::new(); omega_f.len()],
        });
    }
    for (f, &wf) in omega_f.iter().enumerate() {
        check_excitation(wf)?;
        let aw = wheel_receptance.wheel_receptance(wf);
        let a = rail_matrix(cell, wheels, wf, v, quad)?;
        let x = solve_line(wf, a, &aw, hertz_n_m, &roughness[f])?;
        out.push(x);
    }
    Ok(WheelForces { omega_f: omega_f.to_vec(), forces: out })
}
