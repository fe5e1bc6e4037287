//! Criterion benches of the calibration estimators (issue 6 performance targets): a batch
//! MAP-LM fit over 100 passages (target ≤ 10 s) and one recursive (EKF) update (≤ 200 ms), on
//! the synthetic problem of `tests/calibrate_common` with 4 receivers × 14 bands (4–80 Hz) per
//! passage, three speeds, per-band irregularity nodes + soil η + FST spring and fastener
//! damping free (25 parameters). The forward model is table-based in both cases, as in the
//! daemon and the CLI (the tables are built once per site and cache).

#[path = "../it/calibrate_common/mod.rs"]
mod calibrate_common;
use calibrate_common as c;
use criterion::{criterion_group, criterion_main, Criterion};
use metrovib::calibrate::{fit_batch, FitOptions, Kalman, KalmanOptions, NoiseModel};
use std::hint::black_box;

fn bench(cr: &mut Criterion) {
    let speeds = [12.0, 15.0, 18.0];
    let m = c::model(&[5.0, 20.0, 35.0, 50.0], c::band_params(&speeds, true, true, true));
    let truth = c::truth(&m, 0.09, 4.5e4, 7.0e4);
    let data = c::passages(&m, &truth, 100, &speeds, 2.0, 1.5, 1);
    let noise = NoiseModel::uniform(m.tables.bands.len(), 2.0, 1.5);
    eprintln!("{} parameters, {} observations per passage", m.n_params(), data[0].obs.len());
    let mut g = cr.benchmark_group("calibrate");
    g.sample_size(10);
    g.bench_function("batch_fit_100_passages", |b| {
        b.iter(|| {
            black_box(fit_batch(&m, &data, &noise, None, &FitOptions::default()).expect("fit"))
        })
    });
    let mut kf = Kalman::new(&m, None, KalmanOptions::default());
    for p in &data[..50] {
        kf.update(&m, p, &noise).expect("update");
    }
    g.bench_function("recursive_update", |b| {
        b.iter_batched(
            || kf.clone(),
            |mut k| black_box(k.update(&m, &data[50], &noise).expect("update")),
            criterion::BatchSize::SmallInput,
        )
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
