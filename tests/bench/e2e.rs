//! End-to-end throughput: MCAP replay with decoding and Welch 1/3-octave analysis (issue
//! "Performance"; figures in the README).
//!
//! Setup (outside the timing): a seeded random triaxial 1024 Hz recording (one hour by
//! default) of `metrovib_msgs/msg/AccelBlock` messages, 1 s blocks, written once per
//! compression (zstd, lz4) into a temporary directory by `RecordingWriter`.
//!
//! Each iteration opens the file (`BlockStream::open`, mmap), decodes every block and feeds the
//! three axes to streaming [`WelchBandAnalyzer`]s (16 s windows, 50 % overlap, bands n = 0..=24),
//! ending with the band mean squares. Variants, group `e2e_mcap`:
//! * `<comp>/1thread`: everything on the calling thread;
//! * `<comp>/pipeline`: `dsp::parallel::pipeline_triaxial`, decoding on the calling thread and
//!   analysis on a second one, at most 64 blocks queued in batches of 32 (full policy: blocks);
//! * `<comp>/decode_then_2threads`: decode the whole file into three axis vectors, then
//!   `dsp::parallel::TriaxialParallel` on two threads;
//! * `<comp>/decode_only`: decoding alone, for the split of the cost.
//!
//! Throughput is in samples (3 axes × n). Run: `cargo bench --bench e2e`. Under
//! `cargo test --all-targets` each bench runs once on a 3-minute recording;
//! `METROVIB_BENCH_HOURS` overrides the length in both modes.

mod common;

use common::{hours, signal};
use criterion::{criterion_group, criterion_main, Criterion, SamplingMode, Throughput};
use metrovib::dsp::octave::bands;
use metrovib::dsp::parallel::{pipeline_triaxial, TriaxialParallel};
use metrovib::dsp::{Band, WelchBandAnalyzer};
use metrovib::sample::SampleBlock;
use metrovib::source::mcap_read::BlockStream;
use metrovib::source::mcap_write::{
    CompressionChoice, RecordingWriter, SensorConstants, WriterOptions,
};
use metrovib::units::TimestampNs;
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

const FS: f64 = 1024.0;
const BLOCK: usize = 1024;
const WINDOW_S: f64 = 16.0;

fn write_recording(path: &Path, x: &[Vec<f32>; 3], compression: CompressionChoice) {
    let opts = WriterOptions { compression, ..Default::default() };
    let mut w = RecordingWriter::create(path, &opts).expect("create recording");
    let ch = w.add_sensor("bench", "acc1", &SensorConstants::default()).expect("add sensor");
    let t_start: i64 = 1_700_000_000_000_000_000;
    for (i, start) in (0..x[0].len()).step_by(BLOCK).enumerate() {
        let end = (start + BLOCK).min(x[0].len());
        let b = SampleBlock {
            sensor_id: "bench/acc1".into(),
            channel: String::new(),
            t0: TimestampNs(t_start + i as i64 * 1_000_000_000),
            sample_rate_hz: FS,
            first_sample_index: start as u64,
            x: x[0][start..end].to_vec(),
            y: x[1][start..end].to_vec(),
            z: x[2][start..end].to_vec(),
            flags: 0,
        };
        w.write_sample_block(ch, &b).expect("write block");
    }
    w.finish().expect("finish recording");
}

fn analyzers(bl: &[Band]) -> [WelchBandAnalyzer; 3] {
    [(); 3].map(|_| WelchBandAnalyzer::new(FS, WINDOW_S, 0.5, bl).expect("analyser"))
}

fn take(an: &mut [WelchBandAnalyzer; 3], nb: usize) -> [Vec<f64>; 3] {
    an.each_mut().map(|a| {
        let (mut m, mut v) = (vec![0.0; nb], vec![0.0; nb]);
        a.take_mean_square_into(&mut m, &mut v);
        m
    })
}

/// Open, decode, analyse on one thread.
fn single(path: &Path, bl: &[Band]) -> [Vec<f64>; 3] {
    let mut an = analyzers(bl);
    for b in BlockStream::open(path).expect("open") {
        let b = b.expect("block");
        for (a, x) in an.iter_mut().zip([&b.x, &b.y, &b.z]) {
            a.push(x).expect("push");
        }
    }
    take(&mut an, bl.len())
}

/// Decoding on this thread, analysis on another.
fn pipelined(path: &Path, bl: &[Band]) -> [Vec<f64>; 3] {
    let mut an = analyzers(bl);
    let stream = BlockStream::open(path).expect("open");
    pipeline_triaxial(stream, 64, &mut an).expect("pipeline");
    take(&mut an, bl.len())
}

fn decode_all(path: &Path) -> [Vec<f32>; 3] {
    let mut out: [Vec<f32>; 3] = Default::default();
    for b in BlockStream::open(path).expect("open") {
        let b = b.expect("block");
        for (o, x) in out.iter_mut().zip([&b.x, &b.y, &b.z]) {
            o.extend_from_slice(x);
        }
    }
    out
}

fn e2e(c: &mut Criterion) {
    let n = (hours() * 3600.0 * FS) as usize;
    let x = signal(n);
    let dir = tempfile::tempdir().expect("temp dir");
    let bl = bands(0, 24);

    // the reference: whole-record analysis of the signal that was written
    let mut whole = WelchBandAnalyzer::new(FS, WINDOW_S, 0.5, &bl).expect("analyser");
    let want = whole.triaxial([&x[0], &x[1], &x[2]]).expect("reference");

    let mut g = c.benchmark_group("e2e_mcap");
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4))
        .throughput(Throughput::Elements(3 * n as u64));
    for (name, comp) in [("zstd", CompressionChoice::Zstd), ("lz4", CompressionChoice::Lz4)] {
        let path = dir.path().join(format!("bench-{name}.mcap"));
        write_recording(&path, &x, comp);
        // every variant computes the same band mean squares (checked once, outside the timing)
        let check = |got: [Vec<f64>; 3], what: &str| {
            for (g, w) in got.iter().zip(&want) {
                assert_eq!(g.len(), w.len(), "{what}");
                for (a, b) in g.iter().zip(w) {
                    assert!(((a - b) / b).abs() < 1e-12, "{what}: {a} vs {b}");
                }
            }
        };
        check(single(&path, &bl), "1thread");
        check(pipelined(&path, &bl), "pipeline");
        let mut par = TriaxialParallel::new(FS, WINDOW_S, 0.5, &bl, 2).expect("analyser");
        let d = decode_all(&path);
        assert_eq!(d, x, "{name}: decoded samples");
        check(par.triaxial([&d[0], &d[1], &d[2]]).expect("parallel"), "decode_then_2threads");

        g.bench_function(format!("{name}/1thread"), |b| b.iter(|| single(black_box(&path), &bl)));
        g.bench_function(format!("{name}/pipeline"), |b| {
            b.iter(|| pipelined(black_box(&path), &bl))
        });
        g.bench_function(format!("{name}/decode_then_2threads"), |b| {
            b.iter(|| {
                let d = decode_all(black_box(&path));
                par.triaxial([&d[0], &d[1], &d[2]]).expect("parallel")
            })
        });
        g.bench_function(format!("{name}/decode_only"), |b| {
            b.iter(|| decode_all(black_box(&path)))
        });
    }
    g.finish();
}

criterion_group!(benches, e2e);
criterion_main!(benches);
