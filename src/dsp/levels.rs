//! Scalar levels of a signal: RMS, peak, crest factor and decibel levels (reference §4).
//!
//! Owns the conversion of an RMS amplitude into a [`Decibel`] that carries its reference, so a
//! 20–34 dB reference mix-up cannot happen silently: acceleration level VAL is dB re 1e-6 m/s²
//! (GB 10070/10071, ISO 1683); velocity is dB re 1 nm/s (ISO 1683:2015) or VdB re 1 µin/s (FTA).
//! Velocity in µm/s is offered for display only. Frequency weighting and running averages live
//! elsewhere ([`super::weighting`], [`super::running`]).

use super::{check_finite, DspError};
use crate::units::{Decibel, LevelRef};

/// Acceleration level 20·lg(a_rms/1e-6 m/s²) ("VAL" when unweighted), from RMS m/s².
pub fn accel_level(a_rms: f64) -> Decibel {
    Decibel::from_rms(a_rms, LevelRef::Accel1um)
}

/// Velocity level dB re 1 nm/s (ISO 1683:2015), from RMS m/s.
pub fn velocity_level_nm(v_rms: f64) -> Decibel {
    Decibel::from_rms(v_rms, LevelRef::Velocity1nm)
}

/// Velocity level VdB re 1 µin/s = 2.54e-8 m/s (US FTA), from RMS m/s.
pub fn velocity_vdb(v_rms: f64) -> Decibel {
    Decibel::from_rms(v_rms, LevelRef::VelocityMicroInch)
}

/// Velocity in µm/s from m/s (display unit of VC curves).
pub fn velocity_um_per_s(v_m_per_s: f64) -> f64 {
    v_m_per_s * 1e6
}

/// Peak, RMS and crest factor of a signal.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Stats {
    /// Mean removed before the other figures (e.g. gravity), signal units.
    pub mean: f64,
    /// RMS about the mean, signal units.
    pub rms: f64,
    /// max |x − mean|, signal units.
    pub peak: f64,
    /// peak/rms (ISO 2631-1: additional methods when > 9); 0 for a zero signal.
    pub crest_factor: f64,
}

/// RMS of `x` (no mean removal), f64 accumulation.
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Mean, RMS, peak and crest factor about the mean. Errors on an empty or non-finite record.
pub fn stats(x: &[f32]) -> Result<Stats, DspError> {
    if x.is_empty() {
        return Err(DspError::RecordTooShort { record: 0, needed: 1, what: "signal statistics" });
    }
    check_finite(x)?;
    let n = x.len() as f64;
    let mean = x.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
    let (mut ss, mut peak) = (0.0f64, 0.0f64);
    for &v in x {
        let d = f64::from(v) - mean;
        ss += d * d;
        peak = peak.max(d.abs());
    }
    let rms = (ss / n).sqrt();
    let crest_factor = if rms > 0.0 { peak / rms } else { 0.0 };
    Ok(Stats { mean, rms, peak, crest_factor })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_stats_and_levels() {
        let x: Vec<f32> = (0..1024)
            .map(|i| 9.81 + (2.0 * std::f64::consts::PI * 8.0 * i as f64 / 1024.0).sin() as f32)
            .collect();
        let s = stats(&x).unwrap();
        assert!((s.mean - 9.81).abs() < 1e-5);
        assert!((s.rms - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-5, "{}", s.rms);
        assert!((s.peak - 1.0).abs() < 1e-5);
        assert!((s.crest_factor - std::f64::consts::SQRT_2).abs() < 1e-4);
        assert!((accel_level(s.rms).value - 116.990).abs() < 0.001);
        // 50 µm/s: 93.98 dB re 1 nm/s, 65.88 VdB
        assert!((velocity_level_nm(50e-6).value - 93.979).abs() < 0.001);
        assert!((velocity_vdb(50e-6).value - 65.882).abs() < 0.001);
        assert_eq!(velocity_vdb(1.0).reference, LevelRef::VelocityMicroInch);
        assert!((velocity_um_per_s(5e-5) - 50.0).abs() < 1e-12);
    }

    #[test]
    fn nan_is_an_error() {
        assert_eq!(stats(&[0.0, f32::INFINITY]), Err(DspError::NonFinite { index: 1 }));
    }
}
