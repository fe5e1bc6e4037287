//! IEC 61260-1:2014 base-10 one-third-octave band table.
//!
//! Owns the band definitions only: exact mid-band frequency f_m = 10^(n/10) Hz (band number n,
//! n = 0 is 1 Hz, n = 30 is 1 kHz), edges f1,f2 = f_m·10^(∓1/20), and the nominal label, which is
//! kept separately and never used for computation (nominal "3.15" is 3.1623 Hz exact). Base 2 is
//! deliberately not offered (signal-and-criteria §1.1). Pure; no IO.

use serde::Serialize;

/// One one-third-octave band.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Band {
    /// Band number n: f_m = 10^(n/10) Hz.
    pub n: i32,
    /// Nominal (label) frequency, Hz, e.g. 3.15; for display and matching only.
    pub nominal_hz: f64,
    /// Exact mid-band frequency f_m, Hz.
    pub center_hz: f64,
    /// Lower edge f1 = f_m·10^(−1/20), Hz.
    pub lower_hz: f64,
    /// Upper edge f2 = f_m·10^(+1/20), Hz.
    pub upper_hz: f64,
}

/// The R10 decade of nominal values, repeated across decades (IEC 61260-1 Annex E above 25 Hz;
/// GB/JGJ practice below, see signal-and-criteria §1.2).
const R10: [f64; 10] = [1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0];

impl Band {
    /// The band with number `n`.
    pub fn new(n: i32) -> Band {
        let center_hz = 10f64.powf(n as f64 / 10.0);
        let half = 10f64.powf(1.0 / 20.0);
        let decade = n.div_euclid(10);
        let nominal_hz = R10[n.rem_euclid(10) as usize] * 10f64.powi(decade);
        Band { n, nominal_hz, center_hz, lower_hz: center_hz / half, upper_hz: center_hz * half }
    }
    /// The band whose nominal label is `nominal_hz` (e.g. 3.15 or 31.5), if any in n ∈ [−20, 45].
    pub fn from_nominal(nominal_hz: f64) -> Option<Band> {
        (-20..=45).map(Band::new).find(|b| ((b.nominal_hz - nominal_hz) / nominal_hz).abs() < 1e-3)
    }
    /// Nominal label as printed in standards: "3.15", "12.5", "80", "0.8".
    pub fn label(&self) -> String {
        let s = format!("{:.3}", self.nominal_hz);
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
    /// Bandwidth f2 − f1, Hz.
    pub fn width_hz(&self) -> f64 {
        self.upper_hz - self.lower_hz
    }
}

/// Bands n_lo..=n_hi in ascending order.
pub fn bands(n_lo: i32, n_hi: i32) -> Vec<Band> {
    (n_lo..=n_hi).map(Band::new).collect()
}

/// Band numbers for the nominal range `lo_hz..=hi_hz` (e.g. 1–80 Hz gives n = 0..=19).
pub fn band_range(lo_hz: f64, hi_hz: f64) -> Option<(i32, i32)> {
    Some((Band::from_nominal(lo_hz)?.n, Band::from_nominal(hi_hz)?.n))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// signal-and-criteria §1.2 table, to 1e-6 relative.
    #[test]
    fn band_table_matches_reference() {
        let table: &[(i32, f64, f64, f64, f64)] = &[
            (-1, 0.8, 0.794328, 0.707946, 0.891251),
            (0, 1.0, 1.000000, 0.891251, 1.122018),
            (1, 1.25, 1.258925, 1.122018, 1.412538),
            (5, 3.15, 3.162278, 2.818383, 3.548134),
            (9, 8.0, 7.943282, 7.079458, 8.912509),
            (10, 10.0, 10.0, 8.912509, 11.220185),
            (15, 31.5, 31.622777, 28.183829, 35.481339),
            (19, 80.0, 79.432823, 70.794578, 89.125094),
            (20, 100.0, 100.0, 89.125094, 112.201845),
            (24, 250.0, 251.188643, 223.872114, 281.838293),
        ];
        for &(n, nom, fm, f1, f2) in table {
            let b = Band::new(n);
            assert_eq!(b.nominal_hz, nom, "n={n}");
            for (got, want) in [(b.center_hz, fm), (b.lower_hz, f1), (b.upper_hz, f2)] {
                assert!(((got - want) / want).abs() < 1e-6, "n={n}: {got} vs {want}");
            }
        }
        assert_eq!(Band::new(5).label(), "3.15");
        assert_eq!(Band::new(11).label(), "12.5");
        assert_eq!(Band::new(-1).label(), "0.8");
        assert_eq!(Band::from_nominal(63.0).map(|b| b.n), Some(18));
        assert_eq!(band_range(1.0, 80.0), Some((0, 19)));
    }
}
