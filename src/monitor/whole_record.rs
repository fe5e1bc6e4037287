//! Combining the analyses of several clean segments of one channel into whole-record figures:
//! band mean squares weighted by segment length (what one Welch average over all segments
//! would give), energy-weighted RMS, maxima of peak/VLz/MTVV, fourth-power sum of VDV.

use super::doc_forms;
use crate::doc;
use crate::dsp::{self, BandSpectrum};
use crate::units::{Decibel, LevelRef};

/// Combines the overall figures of several clean segments of one sensor: energy-weighted RMS,
/// maxima of peak/VLz/MTVV, fourth-power sum of VDV.
pub fn combine_overall(parts: &[(usize, dsp::Overall)]) -> Option<doc::Overall> {
    let (first_n, first) = parts.first()?;
    if parts.len() == 1 {
        return Some(doc_forms::overall_doc(first));
    }
    let n: usize = parts.iter().map(|p| p.0).sum::<usize>().max(*first_n);
    let ms = |f: fn(&dsp::Overall) -> f64| {
        (parts.iter().map(|(k, o)| *k as f64 * f(o).powi(2)).sum::<f64>() / n as f64).sqrt()
    };
    let mut o = doc_forms::overall_doc(first);
    o.accel_rms = ms(|o| o.accel_rms);
    o.aw_wk = ms(|o| o.aw_wk);
    o.peak = parts.iter().map(|p| p.1.peak).fold(0.0, f64::max);
    o.crest_factor = o.peak / o.accel_rms;
    o.val_db = Decibel::from_rms(o.accel_rms, LevelRef::Accel1um).value;
    o.mtvv = parts.iter().map(|p| p.1.mtvv).fold(0.0, f64::max);
    o.vdv = parts.iter().map(|p| p.1.vdv.powi(4)).sum::<f64>().powf(0.25);
    o.vlz_db = parts.iter().filter_map(|p| p.1.vlz_db.map(|d| d.value)).reduce(f64::max);
    Some(o)
}

/// Length-weighted mean-square combination of band spectra with identical bands; a band is
/// resolved only if it is resolved in every part. `None` for no parts or mismatched bands.
pub fn combine_spectra(parts: &[(usize, BandSpectrum)]) -> Option<BandSpectrum> {
    let (_, first) = parts.first()?;
    if parts.iter().any(|(_, s)| s.bands != first.bands) {
        return None;
    }
    let n: f64 = parts.iter().map(|p| p.0 as f64).sum();
    let nb = first.bands.len();
    let mut out = first.clone();
    for i in 0..nb {
        let ms = |f: fn(&BandSpectrum, usize) -> f64| {
            (parts.iter().map(|(k, s)| *k as f64 * f(s, i).powi(2)).sum::<f64>() / n).sqrt()
        };
        out.accel_rms[i] = ms(|s, i| s.accel_rms[i]);
        out.velocity_rms[i] = ms(|s, i| s.velocity_rms[i]);
        out.resolved[i] = parts.iter().all(|(_, s)| s.resolved[i]);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dsp::{Band, BandMethod};

    #[test]
    fn spectra_combine_by_energy() {
        let s = |a: f64, r: bool| BandSpectrum {
            bands: vec![Band::new(10)],
            accel_rms: vec![a],
            velocity_rms: vec![a / 10.0],
            resolved: vec![r],
            method: vec![BandMethod::Fft],
        };
        // 1 part of RMS 1 and 3 parts of RMS 3 (lengths 1 and 3): sqrt((1 + 27)/4).
        let c = combine_spectra(&[(1, s(1.0, true)), (3, s(3.0, false))]).unwrap();
        assert!((c.accel_rms[0] - 7f64.sqrt()).abs() < 1e-12);
        assert!((c.velocity_rms[0] - 0.7f64.sqrt() / 10f64.sqrt() * 1.0).abs() < 1e-12);
        assert!(!c.resolved[0]);
    }
}
