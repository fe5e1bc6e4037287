//! Benchmark of the 2.5D ground model (issue 5) at the default site (tianjin-line3): mesh +
//! assembly + symbolic LU at f_max = 100 Hz, one numeric factorisation + solve (4 support
//! loads, 12 default receivers), and a scaling table over f_max (DOFs, nnz, build and solve
//! times, peak RSS) with the extrapolated cost of a full 1–100 Hz × k_y transfer grid.
//! Run: `cargo bench --bench ground`. Under `cargo test --all-targets` (test mode,
//! unoptimised) the same code runs once on small meshes (f_max 12.5 and 25 Hz), to check it
//! without the ≈ 40 s of the 100 Hz solves.

mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use metrovib::config::Site;
use metrovib::model::ground::{
    default_receivers, Direction, GroundModel, GroundOptions, Load, SparseSolver,
};
use std::f64::consts::PI;
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn site() -> Site {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    Site::load(&root.join("calibration/tianjin-line3")).expect("default site")
}

fn support_loads(m: &GroundModel) -> Vec<Load> {
    let mut loads = Vec::new();
    for tube in 0..2 {
        for off in [-0.7465, 0.7465] {
            let p = m.support_point(tube, off).expect("support point");
            loads.push(Load { x_m: p[0], z_m: p[1], direction: Direction::Z });
        }
    }
    loads
}

fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("VmHWM")).map(|l| l.to_string()))
        .and_then(|l| l.split_whitespace().nth(1).and_then(|v| v.parse::<f64>().ok()))
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// One line per f_max: DOFs, nnz, build, one pair (sequential), two pairs on the rayon pool.
fn scaling_table(site: &Site) {
    println!(
        "\nground scaling (default site; one pair = numeric LU + 4-RHS solve, faer sequential):"
    );
    println!(
        "solver  f_max_hz  nodes  elements  dofs  nnz  build_s  pair_s  pair_s_2par  peak_rss_mb"
    );
    let mut fits = Vec::new();
    let full = [
        (SparseSolver::Lu, 25.0),
        (SparseSolver::Lu, 50.0),
        (SparseSolver::SymmetricLblt, 12.5),
        (SparseSolver::SymmetricLblt, 25.0),
        (SparseSolver::SymmetricLblt, 50.0),
        (SparseSolver::SymmetricLblt, 100.0),
    ];
    let quick = [
        (SparseSolver::Lu, 12.5),
        (SparseSolver::SymmetricLblt, 12.5),
        (SparseSolver::SymmetricLblt, 25.0),
    ];
    let runs: &[(SparseSolver, f64)] = if common::bench_mode() { &full } else { &quick };
    for &(solver, f) in runs {
        let t0 = Instant::now();
        let opts = GroundOptions { solver, ..GroundOptions::for_site(site, f) };
        let m = GroundModel::new(site, &opts).expect("model");
        let build = t0.elapsed().as_secs_f64();
        let loads = support_loads(&m);
        let rec = default_receivers();
        let w = 2.0 * PI * f;
        let t0 = Instant::now();
        m.solve(w, 0.5 * w / 290.0, &loads, &rec).expect("solve");
        let one = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        m.solve_grid(&[(w, 0.2), (w, 0.4)], &loads, &rec).expect("solve_grid");
        let two = t0.elapsed().as_secs_f64() / 2.0;
        println!(
            "{solver:?} {f:>7} {:>6} {:>9} {:>6} {:>9} {build:>7.2} {one:>7.2} {two:>11.2} {:>11.0}",
            m.mesh.nodes.len(),
            m.mesh.elements.len(),
            m.n_dofs(),
            m.nnz(),
            peak_rss_mb()
        );
        if solver == SparseSolver::SymmetricLblt {
            fits.push((f, two));
        }
    }
    // Cost of the transfer grid with a mesh per 1/3-octave band (f_max = 1.25 × the upper band
    // edge, the mesh-convergence rule): 21 bands 1–100 Hz × 3 (or 2) frequencies, k_y ∈ [0,
    // 1.2·ω/c_R,min] with Δk = 0.03 (0.06) rad/m (y-period 2π/Δk ≈ 210 (105) m), c_R,min ≈
    // 121 m/s (layer 1); per-pair cost from the power law fitted to the two largest meshes.
    let (f_a, t_a) = fits[fits.len() - 2];
    let (f_b, t_b) = fits[fits.len() - 1];
    let p = (t_b / t_a).ln() / (f_b / f_a).ln();
    let cost = |f: f64| t_b * (f / f_b).powf(p);
    println!("per-pair cost (2 in parallel) ∝ f_max^{p:.2} between {f_a} and {f_b} Hz");
    for (label, dk, per_band) in [("full", 0.03, 3usize), ("reduced", 0.06, 2usize)] {
        let mut total = 0.0;
        let mut pairs = 0usize;
        for b in 0..21 {
            let fc = 10f64.powf(b as f64 / 10.0);
            let f_mesh = 1.25 * fc * 2f64.powf(1.0 / 6.0);
            for j in 0..per_band {
                let f = fc
                    * 2f64
                        .powf((j as f64 - (per_band as f64 - 1.0) / 2.0) / (3.0 * per_band as f64));
                let nk = ((1.2 * 2.0 * PI * f / 121.0) / dk).ceil() as usize + 1;
                pairs += nk;
                total += nk as f64 * cost(f_mesh.max(12.5));
            }
        }
        println!(
            "{label} grid (Δk_y = {dk} rad/m, {per_band} ω per band, mesh f_max = 1.25 × band edge): \
             {pairs} pairs, ≈ {:.0} min wall on 2 cores",
            total / 60.0
        );
    }
}

fn bench(c: &mut Criterion) {
    let site = site();
    scaling_table(&site);
    // the benches' f_max (100 Hz; 25 Hz in test mode)
    let f_max = if common::bench_mode() { 100.0 } else { 25.0 };
    let opts = GroundOptions::for_site(&site, f_max);
    let mut g = c.benchmark_group("ground");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("mesh_assembly_symbolic_f100", |b| {
        b.iter(|| GroundModel::new(&site, &opts).expect("model"))
    });
    let m = GroundModel::new(&site, &opts).expect("model");
    let loads = support_loads(&m);
    let rec = default_receivers();
    g.measurement_time(Duration::from_secs(60));
    g.bench_function("one_pair_factor_solve_f100", |b| {
        b.iter(|| m.solve(2.0 * PI * f_max, 1.0, &loads, &rec).expect("solve"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
