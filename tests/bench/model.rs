//! Criterion benches of the train–track model: one full passage (support forces over the
//! requested window for the whole 6-car train), the band-wise source term (reference: one full
//! dynamic-only passage) and the fast source term of `model::source_term_swept`.
//!
//! Under `cargo bench` the settings are the README's default prediction: 15 m/s, 1–100 Hz, one
//! excitation line per 1/3-octave band, a ±50 m window. Under `cargo test --all-targets` (test
//! mode, unoptimised) a reduced case runs once: the 8–12.5 Hz bands and a ±10 m window.

mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use metrovib::config::Site;
use metrovib::model::passage::{simulate, PassageOptions, TrackVariant};
use metrovib::model::source_term::source_term;
use metrovib::model::source_term_swept::{source_term_swept, SweptOptions};
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

fn options() -> PassageOptions {
    common::passage_options(PassageOptions::default())
}

fn model(c: &mut Criterion) {
    let site = Site::load(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("calibration/tianjin-line3").as_path(),
    )
    .expect("default site");
    let opts = PassageOptions { lines_per_band: 1, ..options() };
    let mut g = c.benchmark_group("train_track");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(1))
        .warm_up_time(Duration::from_millis(1));
    g.bench_function("passage_cfst", |b| {
        b.iter(|| {
            black_box(
                simulate(site.model().expect("a model site"), TrackVariant::Fst("cfst"), &opts)
                    .expect("passage"),
            )
        })
    });
    g.bench_function("source_term_cfst", |b| {
        b.iter(|| {
            black_box(
                source_term(site.model().expect("a model site"), TrackVariant::Fst("cfst"), &opts)
                    .expect("source term"),
            )
        })
    });
    g.finish();
    // The fast (calibration) source term: many samples, it is what a calibration loop repeats.
    let mut g = c.benchmark_group("train_track_fast");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(5))
        .warm_up_time(Duration::from_millis(500));
    let fast = SweptOptions::default();
    for (name, variant) in [
        ("source_term_swept_cfst", TrackVariant::Fst("cfst")),
        ("source_term_swept_ordinary", TrackVariant::Ordinary),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                black_box(
                    source_term_swept(site.model().expect("a model site"), variant, &opts, &fast)
                        .expect("fast source term"),
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, model);
criterion_main!(benches);
