//! Benchmark of the full-chain prediction from the committed transfer cache (issue 5 item 5):
//! per passage = the train–track passage (`model::passage::simulate`) + the coupling to one
//! receiver (`predict_with_passage`: k_y → Δy synthesis for every support at every solve
//! frequency, the coherent sum per bin, inverse FFTs, band levels). Criterion measures
//! `passage_reduced_*` (the whole per-passage prediction with the reduced track solver, what
//! `predict ground` runs by default) and `coupling_only_*`; the reference passage
//! (`PassageSolver::Full`, tens of seconds) is timed once and printed, as is the cache load.
//! Run: `cargo bench --bench chain`. Under `cargo test --all-targets` (test mode, unoptimised)
//! a reduced passage runs once instead: the 8–12.5 Hz bands, one line per band, a ±10 m
//! window (the full passage takes ≈ 50 s per variant there and measures nothing).

mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use metrovib::app::transfer_cache;
use metrovib::config::Site;
use metrovib::model::chain::{predict_with_passage, TableSpec};
use metrovib::model::passage::{
    simulate, PassageOptions, PassageSolver, ReducedOptions, TrackVariant,
};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The committed cache's band range (kept in step with `calibration/tianjin-line3/transfer/`).
const TABLE_HI_HZ: f64 = 100.0;

fn bench(c: &mut Criterion) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("calibration/tianjin-line3");
    let site = Site::load(&dir).expect("default site");
    let spec = TableSpec::new(1.0, TABLE_HI_HZ);
    let t0 = Instant::now();
    let table = transfer_cache::load(&dir, &site, &spec).expect("committed cache is current");
    println!(
        "cache load: {:.3} s ({} pairs, {} bands)",
        t0.elapsed().as_secs_f64(),
        table.n_pairs(),
        table.bands.len()
    );
    let ri = table.receiver_index(36.0).expect("36 m receiver");
    let opts = common::passage_options(PassageOptions {
        band_hi_hz: TABLE_HI_HZ,
        lines_per_band: 2,
        ..PassageOptions::default()
    });
    let mut g = c.benchmark_group("chain");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    for v in [TrackVariant::Ordinary, TrackVariant::Fst("cfst")] {
        // The passage is timed once (tens of seconds: too long for criterion's repetitions).
        let t0 = Instant::now();
        let p = simulate(site.model().expect("a model site"), v, &opts).expect("passage");
        let ts = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        predict_with_passage(&table, &p, 0, &[ri]).expect("coupling");
        println!(
            "{}: passage (simulate) {ts:.2} s, coupling {:.3} s, {} supports, {} bins",
            v.name(),
            t1.elapsed().as_secs_f64(),
            p.support.points.len(),
            p.support.omega.len()
        );
        g.bench_function(format!("coupling_only_{}", v.name()), |b| {
            b.iter(|| predict_with_passage(&table, &p, 0, &[ri]).expect("coupling"))
        });
        let reduced = PassageOptions {
            solver: PassageSolver::Reduced(ReducedOptions::default()),
            ..opts.clone()
        };
        g.bench_function(format!("passage_reduced_{}", v.name()), |b| {
            b.iter(|| {
                let p = simulate(site.model().expect("a model site"), v, &reduced)
                    .expect("reduced passage");
                predict_with_passage(&table, &p, 0, &[ri]).expect("coupling")
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
