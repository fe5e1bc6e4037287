//! Benchmark of the pile-lattice band structure (issue 7): the paper's local-resonance cell
//! (a = 1.5 m, r1 = 0.4 m, r2 = 0.5 m, rubber reading A, silty-clay matrix), 40 points along
//! Γ–X–M–Γ plus the 3-point zone scan, 10 bands, both polarisations, default mesh.
//! Run: `cargo bench --bench bandgap`.

use criterion::{criterion_group, criterion_main, Criterion};
use metrovib::model::bandgap::{self, BandOptions, Elastic, Polarisation, UnitCell};
use std::time::Duration;

fn paper_cell() -> UnitCell {
    UnitCell::coated(
        1.5,
        0.4,
        0.5,
        Elastic::from_e_nu(35e9, 0.25, 2500.0),
        Elastic::from_e_nu(0.3e6, 0.463, 1300.0),
        Elastic::from_e_nu(458e6, 0.45, 1880.0),
    )
}

fn bench(c: &mut Criterion) {
    let cell = paper_cell();
    let opts = BandOptions::default();
    let mut g = c.benchmark_group("bandgap");
    g.sample_size(10).measurement_time(Duration::from_secs(30));
    g.bench_function("paper_cell_40k_both_polarisations", |b| {
        b.iter(|| {
            bandgap::band_structure(
                &cell,
                &[Polarisation::OutOfPlane, Polarisation::InPlane],
                &opts,
            )
            .expect("bands")
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
