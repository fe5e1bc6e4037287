//! Multi-core forms of the Welch 1/3-octave hot path: the same numbers as
//! [`WelchBandAnalyzer`], spread over threads with `std::thread::scope` (no thread pool, no new
//! dependency, no IO, no clock).
//!
//! Two shapes, for the two ways a record arrives:
//! * [`TriaxialParallel`]: a whole triaxial record in memory. The Welch segments of the three
//!   axes are laid end to end and cut into `threads` contiguous runs of (almost) equal segment
//!   count, so 3 axes on 2 cores split 1.5 : 1.5 instead of 2 : 1. Each run is analysed by its
//!   own [`WelchBandAnalyzer`] (plan, window, scratch and bin→band weights built once in
//!   [`TriaxialParallel::new`] and reused by every call); the band mean squares of the runs of
//!   one axis are combined weighted by their segment counts, which is exact because the band
//!   mean square is linear in the summed |X|². An axis analysed by a single run (always with
//!   `threads = 1`, and with `threads = 3` for three axes of equal length) gives a bit-identical
//!   result to [`WelchBandAnalyzer::record_mean_square_into`]; a split axis agrees to rounding
//!   (~1e-15 relative, the order of the segment sum). Errors are those of the single-thread path,
//!   in the same order (first axis first, [`DspError::NonFinite`] indices relative to the axis).
//! * [`pipeline_triaxial`]: a stream of blocks (e.g. decoded from an MCAP file). The source
//!   iterator runs on the calling thread (decoding) and the three streaming analysers on a
//!   second thread, connected by a bounded `std::sync::mpsc::sync_channel` that carries batches
//!   of blocks (one hand-over per batch: a hand-over per 1 s block costs more in wake-ups than
//!   it saves). **Full policy: blocks** — when `capacity` blocks are waiting the producer waits,
//!   so the decoder never runs more than about `capacity` blocks ahead and memory stays bounded;
//!   nothing is dropped. The first
//!   source error stops the producer (the blocks already queued are still analysed) and is
//!   returned; the first analysis error stops the consumer, which makes the producer stop at its
//!   next send. The results equal feeding the same blocks to [`WelchBandAnalyzer::push`] on one
//!   thread, bit for bit (same samples, same order, same arithmetic).

use super::analyze::WelchBandAnalyzer;
use super::spectrum::{WelchAnalyzer, WelchOptions};
use super::{Band, DspError};
use std::sync::mpsc::sync_channel;

/// Band mean squares of three axes (one entry per band; an absent axis has empty vectors and
/// 0 segments).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriaxialMeanSquare {
    /// Acceleration band mean squares, (m/s²)².
    pub accel: [Vec<f64>; 3],
    /// Velocity band mean squares, (m/s)².
    pub velocity: [Vec<f64>; 3],
    /// Welch segments averaged per axis.
    pub segments: [usize; 3],
}

/// A run of consecutive Welch segments of one axis, as a sample range of that axis.
#[derive(Debug, Clone, Copy)]
struct Piece {
    axis: usize,
    start: usize,
    end: usize,
}

/// Acceleration and velocity band mean squares of a run, and its segment count.
type RunMeanSquare = (Vec<f64>, Vec<f64>, usize);
type PieceResult = Result<RunMeanSquare, DspError>;

/// Whole-record triaxial Welch band analysis on several threads; see the file documentation.
#[derive(Debug)]
pub struct TriaxialParallel {
    workers: Vec<WelchBandAnalyzer>,
    nfft: usize,
    hop: usize,
    n_bands: usize,
}

impl TriaxialParallel {
    /// Analyser for windows of `window_s` seconds, `overlap` in [0, 1) and `bands` at `fs` Hz,
    /// on `threads` threads (0 is taken as 1; the calling thread is one of them).
    pub fn new(
        fs: f64,
        window_s: f64,
        overlap: f64,
        bands: &[Band],
        threads: usize,
    ) -> Result<TriaxialParallel, DspError> {
        let threads = threads.max(1);
        let workers = (0..threads)
            .map(|_| WelchBandAnalyzer::new(fs, window_s, overlap, bands))
            .collect::<Result<Vec<_>, _>>()?;
        let nfft = workers[0].nfft();
        // the hop exactly as the analysers compute it
        let hop =
            WelchAnalyzer::with_options(fs, nfft, WelchOptions { overlap, ..Default::default() })?
                .hop();
        Ok(TriaxialParallel { workers, nfft, hop, n_bands: bands.len() })
    }

    /// Number of threads used.
    pub fn threads(&self) -> usize {
        self.workers.len()
    }
    /// FFT window, samples.
    pub fn nfft(&self) -> usize {
        self.nfft
    }

    fn segment_count(&self, len: usize) -> usize {
        if len < self.nfft {
            0
        } else {
            1 + (len - self.nfft) / self.hop
        }
    }

    /// Cuts the segments of the three axes into runs, one list per worker.
    fn plan(&self, axes: [&[f32]; 3]) -> Vec<Vec<(usize, Piece)>> {
        let w = self.workers.len();
        let counts = axes.map(|x| self.segment_count(x.len()));
        let total: usize = counts.iter().sum();
        let mut lists: Vec<Vec<(usize, Piece)>> = vec![Vec::new(); w];
        let mut id = 0;
        let mut offset = 0; // global index of the first segment of the current axis
        for (axis, (x, &count)) in axes.iter().zip(&counts).enumerate() {
            if x.is_empty() {
                continue;
            }
            if count == 0 {
                // shorter than the window: the analyser reports the error with the axis length
                lists[0].push((id, Piece { axis, start: 0, end: x.len() }));
                id += 1;
                continue;
            }
            for (j, list) in lists.iter_mut().enumerate() {
                let (g0, g1) = (j * total / w, (j + 1) * total / w);
                let s0 = g0.max(offset) - offset;
                let s1 = g1.min(offset + count).saturating_sub(offset);
                if s0 >= s1 {
                    continue;
                }
                let start = s0 * self.hop;
                // the last run takes the tail too, so every sample is checked as in one piece
                let end = if s1 == count { x.len() } else { (s1 - 1) * self.hop + self.nfft };
                list.push((id, Piece { axis, start, end }));
                id += 1;
            }
            offset += count;
        }
        lists
    }

    /// Band mean squares (acceleration and velocity) of the three axes; an empty axis gives
    /// empty vectors. Errors as [`WelchBandAnalyzer::record_mean_square_into`] on the first
    /// failing axis.
    pub fn analyze(&mut self, axes: [&[f32]; 3]) -> Result<TriaxialMeanSquare, DspError> {
        let lists = self.plan(axes);
        let n_pieces: usize = lists.iter().map(Vec::len).sum();
        let nb = self.n_bands;
        let run = |an: &mut WelchBandAnalyzer, list: &[(usize, Piece)]| {
            list.iter()
                .map(|&(id, p)| {
                    let (mut a, mut v) = (vec![0.0; nb], vec![0.0; nb]);
                    let r = an
                        .record_mean_square_into(&axes[p.axis][p.start..p.end], &mut a, &mut v)
                        .map(|n| (a, v, n))
                        .map_err(|e| match e {
                            DspError::NonFinite { index } => {
                                DspError::NonFinite { index: index + p.start }
                            }
                            e => e,
                        });
                    (id, p, r)
                })
                .collect::<Vec<(usize, Piece, PieceResult)>>()
        };
        let mut results: Vec<Option<(Piece, PieceResult)>> = (0..n_pieces).map(|_| None).collect();
        let (first, rest) = self.workers.split_at_mut(1);
        let outputs = std::thread::scope(|s| {
            let handles: Vec<_> = rest
                .iter_mut()
                .zip(&lists[1..])
                .filter(|(_, l)| !l.is_empty())
                .map(|(an, l)| s.spawn(move || run(an, l)))
                .collect();
            let mut out = vec![run(&mut first[0], &lists[0])];
            for h in handles {
                match h.join() {
                    Ok(o) => out.push(o),
                    Err(panic) => std::panic::resume_unwind(panic),
                }
            }
            out
        });
        for (id, p, r) in outputs.into_iter().flatten() {
            results[id] = Some((p, r));
        }
        let mut out = TriaxialMeanSquare::default();
        let mut split: [Vec<RunMeanSquare>; 3] = Default::default();
        // pieces are numbered in (axis, segment) order: the first error is the one the
        // single-thread path would report
        for (p, r) in results.into_iter().flatten() {
            split[p.axis].push(r?);
        }
        for (axis, runs) in split.into_iter().enumerate() {
            let total: usize = runs.iter().map(|r| r.2).sum();
            if runs.len() == 1 {
                let (a, v, n) = runs.into_iter().next().unwrap_or_default();
                (out.accel[axis], out.velocity[axis], out.segments[axis]) = (a, v, n);
            } else if !runs.is_empty() {
                let (mut a, mut v) = (vec![0.0; nb], vec![0.0; nb]);
                for (ra, rv, n) in &runs {
                    let w = *n as f64 / total as f64;
                    a.iter_mut().zip(ra).for_each(|(o, x)| *o += x * w);
                    v.iter_mut().zip(rv).for_each(|(o, x)| *o += x * w);
                }
                (out.accel[axis], out.velocity[axis], out.segments[axis]) = (a, v, total);
            }
        }
        Ok(out)
    }

    /// Acceleration band mean squares of three axes, as [`WelchBandAnalyzer::triaxial`].
    pub fn triaxial(&mut self, axes: [&[f32]; 3]) -> Result<[Vec<f64>; 3], DspError> {
        Ok(self.analyze(axes)?.accel)
    }
}

/// One-shot [`TriaxialParallel`]: acceleration band mean squares of three axes on `threads`
/// threads (builds the plans; reuse a [`TriaxialParallel`] for repeated calls).
pub fn triaxial_parallel(
    fs: f64,
    window_s: f64,
    overlap: f64,
    bands: &[Band],
    axes: [&[f32]; 3],
    threads: usize,
) -> Result<[Vec<f64>; 3], DspError> {
    TriaxialParallel::new(fs, window_s, overlap, bands, threads)?.triaxial(axes)
}

/// A block of three axes of samples (an absent axis is empty).
pub trait TriaxialBlock {
    fn axes(&self) -> [&[f32]; 3];
}

impl TriaxialBlock for crate::sample::SampleBlock {
    fn axes(&self) -> [&[f32]; 3] {
        [&self.x, &self.y, &self.z]
    }
}

impl TriaxialBlock for [Vec<f32>; 3] {
    fn axes(&self) -> [&[f32]; 3] {
        [&self[0], &self[1], &self[2]]
    }
}

/// Why [`pipeline_triaxial`] stopped early.
#[derive(Debug, Clone, PartialEq)]
pub enum PipelineError<E> {
    /// The source yielded an error (the blocks before it were analysed).
    Source(E),
    /// An analyser refused a block (e.g. a non-finite sample).
    Dsp(DspError),
}

impl<E: std::fmt::Display> std::fmt::Display for PipelineError<E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PipelineError::Source(e) => write!(f, "block source: {e}"),
            PipelineError::Dsp(e) => write!(f, "analysis: {e}"),
        }
    }
}

impl<E: std::error::Error + 'static> std::error::Error for PipelineError<E> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            PipelineError::Source(e) => Some(e),
            PipelineError::Dsp(e) => Some(e),
        }
    }
}

/// What [`pipeline_triaxial`] fed to the analysers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PipelineStats {
    pub blocks: u64,
    /// Samples pushed, summed over the three axes.
    pub samples: u64,
    /// Welch segments completed, summed over the three axes.
    pub segments: usize,
}

/// Streams `blocks` (one sensor, in order) into `analyzers` (x, y, z) with the iterator on the
/// calling thread and the analysis on a second thread; see the file documentation for the full
/// and error policies. Blocks cross the channel in batches of `capacity / 2` blocks (1 to 64),
/// so that the two threads meet once per batch rather than once per block, and at most
/// `capacity` blocks (0 is taken as 1) wait in the channel, besides the batch being filled and
/// the one being analysed. Meant for replay: a live stream should call
/// [`WelchBandAnalyzer::push`] per block instead. Read the results with
/// [`WelchBandAnalyzer::take_mean_square_into`] afterwards; after an error the analysers hold a
/// partial average.
pub fn pipeline_triaxial<T, E, I>(
    blocks: I,
    capacity: usize,
    analyzers: &mut [WelchBandAnalyzer; 3],
) -> Result<PipelineStats, PipelineError<E>>
where
    T: TriaxialBlock + Send,
    I: IntoIterator<Item = Result<T, E>>,
{
    let capacity = capacity.max(1);
    let batch = (capacity / 2).clamp(1, 64);
    let (tx, rx) = sync_channel::<Vec<T>>((capacity / batch).max(1));
    std::thread::scope(|s| {
        let consumer = s.spawn(move || -> Result<PipelineStats, DspError> {
            let mut st = PipelineStats::default();
            for bs in rx {
                for b in bs {
                    for (an, x) in analyzers.iter_mut().zip(b.axes()) {
                        st.segments += an.push(x)?;
                        st.samples += x.len() as u64;
                    }
                    st.blocks += 1;
                }
            }
            Ok(st)
        });
        let mut source_err = None;
        let mut pending = Vec::with_capacity(batch);
        let mut consumer_stopped = false;
        for item in blocks {
            match item {
                Ok(b) => {
                    pending.push(b);
                    if pending.len() == batch {
                        let full = std::mem::replace(&mut pending, Vec::with_capacity(batch));
                        // a send error means the consumer stopped on an error it will report
                        if tx.send(full).is_err() {
                            consumer_stopped = true;
                            break;
                        }
                    }
                }
                Err(e) => {
                    source_err = Some(e);
                    break;
                }
            }
        }
        if !consumer_stopped && !pending.is_empty() {
            // the blocks before a source error are analysed too; an error here is reported below
            let _ = tx.send(pending);
        }
        drop(tx);
        let analysed = match consumer.join() {
            Ok(r) => r,
            Err(panic) => std::panic::resume_unwind(panic),
        };
        match (analysed, source_err) {
            (Err(e), _) => Err(PipelineError::Dsp(e)),
            (Ok(_), Some(e)) => Err(PipelineError::Source(e)),
            (Ok(st), None) => Ok(st),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dsp::octave::bands;
    use rand::{Rng, SeedableRng};

    const FS: f64 = 1024.0;

    fn noise(n: usize, seed: u64) -> Vec<f32> {
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n).map(|_| r.gen_range(-1.0f32..1.0)).collect()
    }

    /// The single-thread reference: one analyser, axis after axis.
    fn reference(axes: [&[f32]; 3], window_s: f64) -> TriaxialMeanSquare {
        let bl = bands(0, 24);
        let mut an = WelchBandAnalyzer::new(FS, window_s, 0.5, &bl).unwrap();
        let mut out = TriaxialMeanSquare::default();
        for (i, x) in axes.iter().enumerate() {
            if !x.is_empty() {
                let (mut a, mut v) = (vec![0.0; 25], vec![0.0; 25]);
                out.segments[i] = an.record_mean_square_into(x, &mut a, &mut v).unwrap();
                (out.accel[i], out.velocity[i]) = (a, v);
            }
        }
        out
    }

    fn close(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| ((x - y) / y).abs() < 1e-12)
    }

    #[test]
    fn one_and_three_threads_are_bit_identical() {
        let x = [noise(30_000, 1), noise(30_000, 2), noise(30_000, 3)];
        let axes = [&x[0][..], &x[1][..], &x[2][..]];
        let want = reference(axes, 2.0);
        for threads in [1, 3] {
            let mut p = TriaxialParallel::new(FS, 2.0, 0.5, &bands(0, 24), threads).unwrap();
            assert_eq!(p.threads(), threads);
            assert_eq!(p.analyze(axes).unwrap(), want, "threads = {threads}");
            // reused plans give the same again
            assert_eq!(p.analyze(axes).unwrap(), want, "threads = {threads}, second call");
        }
        let bl = bands(0, 24);
        let mut single = WelchBandAnalyzer::new(FS, 2.0, 0.5, &bl).unwrap();
        assert_eq!(
            triaxial_parallel(FS, 2.0, 0.5, &bl, axes, 1).unwrap(),
            single.triaxial(axes).unwrap()
        );
    }

    #[test]
    fn split_axes_agree_to_rounding() {
        // unequal lengths, an absent axis, a tail that fills no segment
        let x = [noise(50_001, 4), Vec::new(), noise(23_456, 5)];
        let axes = [&x[0][..], &x[1][..], &x[2][..]];
        let want = reference(axes, 2.0);
        for threads in [2, 3, 4, 7, 64] {
            let got = TriaxialParallel::new(FS, 2.0, 0.5, &bands(0, 24), threads)
                .unwrap()
                .analyze(axes)
                .unwrap();
            assert_eq!(got.segments, want.segments, "threads = {threads}");
            assert!(got.accel[1].is_empty() && got.velocity[1].is_empty());
            for i in [0, 2] {
                assert!(close(&got.accel[i], &want.accel[i]), "threads = {threads}, axis {i}");
                assert!(close(&got.velocity[i], &want.velocity[i]), "threads = {threads}");
            }
        }
    }

    #[test]
    fn errors_are_those_of_the_single_thread_path() {
        let bl = bands(0, 24);
        let mut single = WelchBandAnalyzer::new(FS, 2.0, 0.5, &bl).unwrap();
        let mut par = TriaxialParallel::new(FS, 2.0, 0.5, &bl, 2).unwrap();
        let good = noise(40_000, 6);
        // NaN late in the middle axis (in the second thread's run), and in its unused tail
        for at in [35_000, 39_999, 10] {
            let mut bad = good.clone();
            bad[at] = f32::NAN;
            let axes = [&good[..], &bad[..], &good[..]];
            let want = single.triaxial(axes).unwrap_err();
            assert_eq!(want, DspError::NonFinite { index: at });
            assert_eq!(par.triaxial(axes).unwrap_err(), want);
        }
        // a short axis after a good one; a NaN in an earlier axis wins over a later short one
        let short = noise(1000, 7);
        let axes = [&good[..], &short[..], &good[..]];
        let want = single.triaxial(axes).unwrap_err();
        assert_eq!(want, DspError::WindowLongerThanRecord { window: 2048, record: 1000 });
        assert_eq!(par.triaxial(axes).unwrap_err(), want);
        let mut bad = good.clone();
        bad[20_000] = f32::INFINITY;
        let axes = [&bad[..], &short[..], &good[..]];
        assert_eq!(par.triaxial(axes).unwrap_err(), single.triaxial(axes).unwrap_err());
    }

    fn blocks(x: &[Vec<f32>; 3], sizes: &[usize]) -> Vec<[Vec<f32>; 3]> {
        let mut out = Vec::new();
        let mut pos = 0;
        for size in sizes.iter().cycle() {
            if pos >= x[0].len() {
                break;
            }
            let end = (pos + size).min(x[0].len());
            out.push([x[0][pos..end].to_vec(), x[1][pos..end].to_vec(), x[2][pos..end].to_vec()]);
            pos = end;
        }
        out
    }

    fn analyzers() -> [WelchBandAnalyzer; 3] {
        let bl = bands(0, 24);
        [(); 3].map(|_| WelchBandAnalyzer::new(FS, 2.0, 0.5, &bl).unwrap())
    }

    fn take(an: &mut [WelchBandAnalyzer; 3]) -> [Vec<f64>; 3] {
        an.each_mut().map(|a| {
            let (mut m, mut v) = (vec![0.0; 25], vec![0.0; 25]);
            a.take_mean_square_into(&mut m, &mut v);
            m
        })
    }

    #[test]
    fn pipeline_equals_single_thread_push() {
        let x = [noise(40_000, 8), noise(40_000, 9), noise(40_000, 10)];
        let bl = blocks(&x, &[1024, 1, 5000, 333]);
        let mut seq = analyzers();
        for b in &bl {
            for (an, ax) in seq.iter_mut().zip(b.axes()) {
                an.push(ax).unwrap();
            }
        }
        let want = take(&mut seq);
        for capacity in [0, 1, 2, 5, 64, 1000] {
            let mut par = analyzers();
            let items = bl.iter().cloned().map(Ok::<_, String>);
            let st = pipeline_triaxial(items, capacity, &mut par).unwrap();
            assert_eq!(st.blocks, bl.len() as u64);
            assert_eq!(st.samples, 120_000);
            assert_eq!(st.segments, 3 * (1 + (40_000 - 2048) / 1024));
            assert_eq!(take(&mut par), want, "capacity {capacity}");
        }
        // and the stream equals the whole record to rounding
        let axes = [&x[0][..], &x[1][..], &x[2][..]];
        let rec = reference(axes, 2.0);
        for (w, r) in want.iter().zip(&rec.accel) {
            assert!(close(w, r));
        }
    }

    #[test]
    fn pipeline_stops_at_the_first_error() {
        let x = [noise(20_000, 11), noise(20_000, 12), noise(20_000, 13)];
        let bl = blocks(&x, &[1024]);
        let mut items: Vec<Result<[Vec<f32>; 3], String>> = bl.iter().cloned().map(Ok).collect();
        items.insert(5, Err("bad chunk".into()));
        for capacity in [2, 64] {
            let mut an = analyzers();
            let e = pipeline_triaxial(items.clone(), capacity, &mut an).unwrap_err();
            assert_eq!(e, PipelineError::Source("bad chunk".to_string()));
            assert_eq!(e.to_string(), "block source: bad chunk");
            // the five blocks before the error were analysed (also from a part-filled batch)
            let (mut m, mut v) = (vec![0.0; 25], vec![0.0; 25]);
            assert_eq!(an[0].take_mean_square_into(&mut m, &mut v), 1 + (5120 - 2048) / 1024);
        }

        let mut bad = bl.clone();
        bad[3][2][100] = f32::NAN;
        let mut an = analyzers();
        let e = pipeline_triaxial(bad.into_iter().map(Ok::<_, String>), 1, &mut an).unwrap_err();
        assert_eq!(e, PipelineError::Dsp(DspError::NonFinite { index: 100 }));
    }
}
