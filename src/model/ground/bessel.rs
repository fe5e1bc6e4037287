//! Hankel functions of the second kind H0^(2)(z), H1^(2)(z) for complex z in the closed lower
//! right half plane (the decaying outgoing waves of the e^{+iωt} convention, damped media),
//! for the analytical 2.5D Green's function. Power series for |z| ≤ 8, the Hankel asymptotic
//! expansion (summed to its smallest term) beyond; both ≈ 1e-9 relative at the seam.

use crate::model::C64;
use std::f64::consts::PI;

const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;
const SERIES_RADIUS: f64 = 8.0;

/// (H0^(2)(z), H1^(2)(z)), for −π < arg z ≤ π/2 with |z| > 0.
pub fn hankel2_01(z: C64) -> (C64, C64) {
    if z.norm() <= SERIES_RADIUS {
        let (j0, j1, y0, y1) = series(z);
        let i = C64::new(0.0, 1.0);
        (j0 - i * y0, j1 - i * y1)
    } else {
        (asymptotic(z, 0.0), asymptotic(z, 1.0))
    }
}

fn series(z: C64) -> (C64, C64, C64, C64) {
    let q = -z * z / 4.0; // (−z²/4)
    let half = z / 2.0;
    let ln = half.ln() + EULER_GAMMA;
    let (mut j0, mut j1s) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
    let (mut y0s, mut y1s) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
    let mut t = C64::new(1.0, 0.0); // q^k/(k!)²
    let mut harm = 0.0; // H_k
    for k in 0..80 {
        let kf = k as f64;
        if k > 0 {
            t *= q / (kf * kf);
            harm += 1.0 / kf;
        }
        j0 += t;
        // J1/(z/2) = Σ q^k/(k!(k+1)!)
        let t1 = t / (kf + 1.0);
        j1s += t1;
        // Y0 sum: Σ_{k≥1} (−1)^{k+1} H_k (z²/4)^k/(k!)² = −Σ H_k q^k/(k!)²
        y0s -= t * harm;
        // Y1 sum: Σ (H_k + H_{k+1}) q^k/(k!(k+1)!)
        y1s += t1 * (2.0 * harm + 1.0 / (kf + 1.0));
        if t.norm() < 1e-18 * j0.norm().max(1.0) && k > 4 {
            break;
        }
    }
    let j1 = half * j1s;
    let y0 = (2.0 / PI) * (ln * j0 + y0s);
    // Y1 = (2/π)(ln(z/2) + γ)J1 − 2/(πz) − (1/π)(z/2)Σ(H_k + H_{k+1} − 2γ + 2γ…): with
    // ψ(k+1) + ψ(k+2) = H_k + H_{k+1} − 2γ, the γ terms fold into the logarithm.
    let y1 = (2.0 / PI) * (ln * j1) - 2.0 / (PI * z) - (1.0 / PI) * half * y1s;
    (j0, j1, y0, y1)
}

fn asymptotic(z: C64, nu: f64) -> C64 {
    let mu = 4.0 * nu * nu;
    let mi = C64::new(0.0, -1.0);
    let mut sum = C64::new(1.0, 0.0);
    let mut term = C64::new(1.0, 0.0);
    let mut last = f64::INFINITY;
    for k in 1..60 {
        let kf = k as f64;
        let odd = 2.0 * kf - 1.0;
        term *= mi * (mu - odd * odd) / (kf * 8.0 * z);
        let m = term.norm();
        if m > last {
            break;
        }
        sum += term;
        last = m;
        if m < 1e-17 {
            break;
        }
    }
    let phase = z - nu * PI / 2.0 - PI / 4.0;
    (2.0 / (PI * z)).sqrt() * (C64::new(0.0, -1.0) * phase).exp() * sum
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: C64, b: C64, tol: f64) -> bool {
        (a - b).norm() <= tol * b.norm()
    }

    #[test]
    fn reference_values() {
        // Abramowitz & Stegun tables: J0(1), Y0(1), J1(1), Y1(1); J0(10), Y0(10), J1(10), Y1(10).
        let (h0, h1) = hankel2_01(C64::new(1.0, 0.0));
        assert!(
            close(h0, C64::new(0.765_197_686_557_966_6, -0.088_256_964_215_676_96), 1e-12),
            "{h0}"
        );
        assert!(
            close(h1, C64::new(0.440_050_585_744_933_5, 0.781_212_821_300_288_7), 1e-12),
            "{h1}"
        );
        let (h0, h1) = hankel2_01(C64::new(10.0, 0.0));
        assert!(
            close(h0, C64::new(-0.245_935_764_451_348_3, -0.055_671_167_283_599_39), 1e-9),
            "{h0}"
        );
        assert!(
            close(h1, C64::new(0.043_472_746_168_861_44, -0.249_015_424_206_953_9), 1e-9),
            "{h1}"
        );
        // H0^(2)(−ia) = (2i/π)K0(a): K0(1) = 0.42102443824, K0(10) = 1.778006231616e-5.
        let (h, _) = hankel2_01(C64::new(0.0, -1.0));
        assert!(close(h, C64::new(0.0, 2.0 / PI * 0.421_024_438_240_708_3), 1e-11), "{h}");
        let (h, _) = hankel2_01(C64::new(0.0, -10.0));
        assert!(close(h, C64::new(0.0, 2.0 / PI * 1.778_006_231_616_9e-5), 1e-7), "{h}");
        // Continuity at the seam, complex argument.
        let z = C64::new(7.0, -3.0) * (SERIES_RADIUS / C64::new(7.0, -3.0).norm());
        let (a0, a1) = (series(z), (asymptotic(z, 0.0), asymptotic(z, 1.0)));
        let i = C64::new(0.0, 1.0);
        assert!(close(a0.0 - i * a0.2, a1.0, 1e-7));
        assert!(close(a0.1 - i * a0.3, a1.1, 1e-7));
    }
}
