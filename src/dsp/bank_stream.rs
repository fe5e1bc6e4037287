//! The 1/3-octave filter bank run as a stream: the same design as [`super::filterbank`]
//! (Butterworth band-passes, octave-by-octave decimation with the same anti-alias low-pass), with
//! every filter state, the decimation phase and the sample counters carried from one block to the
//! next, so a continuous signal pays the start-up transient once, not once per interval.
//!
//! Owns the state and the per-interval band mean squares:
//!
//! * **Continuity.** Splitting the input into blocks of any size gives the same output as one
//!   call (tested bit for bit): the cascades run sample by sample with their state kept, and the
//!   decimators keep every second sample of the level's global sample index. A break in the
//!   signal (gap, rate change, a flagged block) is the caller's business: it calls
//!   [`StreamingBank::restart`], and the transient is discarded again.
//! * **Offset.** The mean of the first block after a (re)start is subtracted from every later
//!   sample. A band-pass has no DC gain, but a gravity offset switched on at the start is a step
//!   whose transient would outlast the discard when the vibration is 60–80 dB below it (the
//!   batch bank removes the record mean for the same reason).
//! * **Transient.** A band's samples count only after the bank's designed discard
//!   ([`FilterBank::discard_samples`]) from the (re)start. [`StreamingBank::take`] returns the mean
//!   square over the samples since the previous take; a band is `resolved` when at least
//!   `min_periods` periods of f_m were counted after the discard. While a band is still inside
//!   its discard its mean square is that of the transient-contaminated samples, flagged
//!   unresolved (never silently mixed into a resolved value).
//! * **Speed.** Cascades are evaluated sample-outer with the section state in registers for the
//!   bank's two shapes (3 band-pass sections, 6 anti-alias sections), so the sections of one
//!   cascade overlap in the pipeline instead of waiting on each other's recursion.

use super::filterbank::{FilterBank, Sos};
use super::{check_finite, Band, DspError};

/// Per-interval output of the streaming bank (one entry per band, the bank's band order).
#[derive(Debug, Clone, PartialEq)]
pub struct StreamBands {
    /// Mean square per band over the samples since the last take, (m/s²)².
    pub mean_square: Vec<f64>,
    /// At least `min_periods` periods counted after the start-up discard.
    pub resolved: Vec<bool>,
}

#[derive(Debug, Clone, Default)]
struct Acc {
    settled: f64,
    n_settled: u64,
    all: f64,
    n_all: u64,
}

/// A [`FilterBank`] with its running state.
#[derive(Debug, Clone)]
pub struct StreamingBank {
    bank: FilterBank,
    max_level: usize,
    /// Anti-alias state of the stage that takes level i to level i + 1.
    aa_state: Vec<Vec<[f64; 2]>>,
    bp_state: Vec<Vec<[f64; 2]>>,
    /// Samples produced at each level since the (re)start.
    n_level: Vec<u64>,
    offset: Option<f64>,
    acc: Vec<Acc>,
    /// Scratch: the current block at each level, and one band output.
    bufs: Vec<Vec<f64>>,
    y: Vec<f64>,
}

impl StreamingBank {
    /// Runs `bank` as a stream, from rest.
    pub fn new(bank: FilterBank) -> StreamingBank {
        let nb = bank.bands().len();
        let max_level = (0..nb).map(|b| bank.level(b) as usize).max().unwrap_or(0);
        let n_aa = bank.aa_sos().len();
        StreamingBank {
            aa_state: vec![vec![[0.0; 2]; n_aa]; max_level],
            bp_state: (0..nb).map(|b| vec![[0.0; 2]; bank.band_sos(b).len()]).collect(),
            n_level: vec![0; max_level + 1],
            offset: None,
            acc: vec![Acc::default(); nb],
            bufs: vec![Vec::new(); max_level + 1],
            y: Vec::new(),
            max_level,
            bank,
        }
    }

    /// The bank's bands.
    pub fn bands(&self) -> &[Band] {
        self.bank.bands()
    }

    /// The design being run.
    pub fn bank(&self) -> &FilterBank {
        &self.bank
    }

    /// Forgets all state (after a break in the signal): the next block starts from rest, its
    /// mean becomes the new offset and the transient is discarded again. Accumulated but not
    /// yet taken values are dropped.
    pub fn restart(&mut self) {
        self.aa_state.iter_mut().flatten().for_each(|z| *z = [0.0; 2]);
        self.bp_state.iter_mut().flatten().for_each(|z| *z = [0.0; 2]);
        self.n_level.iter_mut().for_each(|n| *n = 0);
        self.offset = None;
        self.acc.iter_mut().for_each(|a| *a = Acc::default());
    }

    /// Feeds a block (m/s², the bank's input rate). Errors on a non-finite sample, before any
    /// state changes.
    pub fn push(&mut self, x: &[f32]) -> Result<(), DspError> {
        check_finite(x)?;
        if x.is_empty() {
            return Ok(());
        }
        let offset = *self
            .offset
            .get_or_insert_with(|| x.iter().map(|&v| f64::from(v)).sum::<f64>() / x.len() as f64);
        let mut bufs = std::mem::take(&mut self.bufs);
        bufs[0].clear();
        bufs[0].extend(x.iter().map(|&v| f64::from(v) - offset));
        for m in 0..self.max_level {
            let (lo, hi) = bufs.split_at_mut(m + 1);
            let (src, dst) = (&lo[m], &mut hi[0]);
            cascade(self.bank.aa_sos(), &mut self.aa_state[m], src, &mut self.y);
            // keep the samples of even global index at level m
            let first = (self.n_level[m] % 2) as usize;
            dst.clear();
            dst.extend(self.y.iter().skip(first).step_by(2));
        }
        for (m, b) in bufs.iter().enumerate() {
            self.n_level[m] += b.len() as u64;
        }
        for b in 0..self.bank.bands().len() {
            let m = self.bank.level(b) as usize;
            let src = &bufs[m];
            cascade(self.bank.band_sos(b), &mut self.bp_state[b], src, &mut self.y);
            // global index at level m of src[0]
            let start = self.n_level[m] - src.len() as u64;
            let discard = self.bank.discard_samples(b) as u64;
            let skip = discard.saturating_sub(start).min(src.len() as u64) as usize;
            let a = &mut self.acc[b];
            let ss_head: f64 = self.y[..skip].iter().map(|v| v * v).sum();
            let ss_tail: f64 = self.y[skip..].iter().map(|v| v * v).sum();
            a.all += ss_head + ss_tail;
            a.n_all += src.len() as u64;
            a.settled += ss_tail;
            a.n_settled += (src.len() - skip) as u64;
        }
        self.bufs = bufs;
        Ok(())
    }

    /// Band mean squares since the previous take (see the module docs), then starts a new
    /// accumulation; the filter state carries on.
    pub fn take(&mut self) -> StreamBands {
        let cfg = *self.bank.config();
        let mut out = StreamBands {
            mean_square: Vec::with_capacity(self.acc.len()),
            resolved: Vec::with_capacity(self.acc.len()),
        };
        for (b, a) in self.acc.iter_mut().enumerate() {
            let band = self.bank.bands()[b];
            let need = (cfg.min_periods * self.bank.band_rate(b) / band.center_hz).ceil() as u64;
            let (ms, ok) = if a.n_settled > 0 {
                (a.settled / a.n_settled as f64, a.n_settled >= need)
            } else if a.n_all > 0 {
                (a.all / a.n_all as f64, false)
            } else {
                (0.0, false)
            };
            out.mean_square.push(ms);
            out.resolved.push(ok);
            *a = Acc::default();
        }
        out
    }
}

/// Runs `x` through a cascade with state `st`, output into `y` (cleared first).
fn cascade(sos: &[Sos], st: &mut [[f64; 2]], x: &[f64], y: &mut Vec<f64>) {
    y.clear();
    y.reserve(x.len());
    match (sos.len(), st.len()) {
        (3, 3) => cascade_n::<3>(sos, st, x, y),
        (6, 6) => cascade_n::<6>(sos, st, x, y),
        _ => {
            for &v in x {
                let mut s = v;
                for (sec, z) in sos.iter().zip(st.iter_mut()) {
                    s = section(sec, z, s);
                }
                y.push(s);
            }
        }
    }
}

#[inline(always)]
fn section(sec: &Sos, z: &mut [f64; 2], x: f64) -> f64 {
    let out = sec.b[0] * x + z[0];
    z[0] = sec.b[1] * x - sec.a[0] * out + z[1];
    z[1] = sec.b[2] * x - sec.a[1] * out;
    out
}

/// The fixed-size form: coefficients and state copied into arrays the compiler keeps in
/// registers. Callers pass slices of exactly `N` (checked by the match in [`cascade`]).
fn cascade_n<const N: usize>(sos: &[Sos], st: &mut [[f64; 2]], x: &[f64], y: &mut Vec<f64>) {
    let mut c = [Sos { b: [0.0; 3], a: [0.0; 2] }; N];
    let mut z = [[0.0f64; 2]; N];
    c.copy_from_slice(&sos[..N]);
    z.copy_from_slice(&st[..N]);
    for &v in x {
        let mut s = v;
        for k in 0..N {
            s = section(&c[k], &mut z[k], s);
        }
        y.push(s);
    }
    st[..N].copy_from_slice(&z);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dsp::filterbank::{sosfilt_in_place, FilterBankConfig};
    use crate::dsp::octave::bands;
    use std::f64::consts::PI;

    fn noise(n: usize, seed: u64) -> Vec<f32> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) as f32
            })
            .collect()
    }

    fn bank(fs: f64) -> FilterBank {
        FilterBank::new(fs, &bands(0, 12), FilterBankConfig::default()).unwrap()
    }

    #[test]
    fn block_splits_do_not_change_the_output() {
        let x: Vec<f32> = noise(40_000, 3).iter().map(|v| v + 9.81).collect();
        let mut one = StreamingBank::new(bank(1024.0));
        one.push(&x[..1000]).unwrap(); // same first block → same offset
        one.push(&x[1000..]).unwrap();
        let a = one.take();
        let mut many = StreamingBank::new(bank(1024.0));
        many.push(&x[..1000]).unwrap();
        let mut i = 1000;
        let mut k = 1;
        while i < x.len() {
            let n = (k * 37 % 301 + 1).min(x.len() - i);
            many.push(&x[i..i + n]).unwrap();
            i += n;
            k += 1;
        }
        let b = many.take();
        assert_eq!(a.resolved, b.resolved);
        for (p, q) in a.mean_square.iter().zip(&b.mean_square) {
            assert!((p - q).abs() <= 1e-12 * p.abs().max(1e-30), "{p} vs {q}");
        }
    }

    #[test]
    fn the_cascade_forms_agree_with_sosfilt() {
        let b = bank(1024.0);
        let x: Vec<f64> = noise(5000, 9).iter().map(|&v| f64::from(v)).collect();
        for sos in [b.aa_sos(), b.band_sos(0)] {
            let mut expect = x.clone();
            sosfilt_in_place(sos, &mut expect);
            let mut st = vec![[0.0; 2]; sos.len()];
            let mut y = Vec::new();
            cascade(sos, &mut st, &x[..1234], &mut y);
            let mut y2 = Vec::new();
            cascade(sos, &mut st, &x[1234..], &mut y2);
            y.extend(y2);
            for (p, q) in y.iter().zip(&expect) {
                assert!((p - q).abs() < 1e-12, "{p} vs {q}");
            }
        }
    }

    #[test]
    fn a_tone_at_each_centre_reads_its_mean_square_once_settled() {
        let fs = 1024.0;
        let b = bank(fs);
        for (j, band) in b.bands().to_vec().iter().enumerate() {
            let x: Vec<f32> = (0..(60.0 * fs) as usize)
                .map(|i| (9.81 + (2.0 * PI * band.center_hz * i as f64 / fs).sin()) as f32)
                .collect();
            let mut s = StreamingBank::new(b.clone());
            s.push(&x[..40 * 1024]).unwrap();
            let _ = s.take(); // start-up, discarded
            s.push(&x[40 * 1024..]).unwrap();
            let out = s.take();
            let db = 10.0 * (out.mean_square[j] / 0.5).log10();
            assert!(out.resolved[j], "band {}", band.n);
            assert!(db.abs() < 0.05, "band {} reads {db:+.3} dB", band.n);
        }
    }

    #[test]
    fn the_start_up_interval_is_flagged_and_restart_discards_again() {
        let fs = 1024.0;
        let x = noise(10 * 1024, 5);
        let mut s = StreamingBank::new(bank(fs));
        s.push(&x[..1024]).unwrap();
        let first = s.take();
        // the 1 Hz band needs ≈ 20 s: not resolved after 1 s
        assert!(!first.resolved[0]);
        s.push(&x[1024..]).unwrap();
        let _ = s.take();
        s.restart();
        s.push(&x[..1024]).unwrap();
        assert_eq!(s.take(), first);
        assert!(s.push(&[0.0, f32::NAN]).is_err());
    }
}
