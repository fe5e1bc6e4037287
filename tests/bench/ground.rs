//! Benchmark of the 2.5D ground model (issue 5) at the default site (tianjin-line3): mesh +
//! assembly + symbolic analysis at f_max = 100 Hz, one numeric factorisation + solve (4
//! support loads, 12 default receivers) with the default solver, and a scaling table over
//! solvers and f_max (DOFs, nnz, build and solve times, peak RSS, the growth exponent). The
//! whole 1–100 Hz transfer cache is timed by `metrovib transfer build` (README).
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

/// One line per (solver, f_max): DOFs, nnz, build, one pair (sequential, after a warm-up pair
/// that also allocates the solver's reusable buffers), and the wall time per pair of 4 pairs
/// on the 2-core rayon pool (the transfer builder's situation).
fn scaling_table(site: &Site) {
    println!("\nground scaling (default site; one pair = numeric factorisation + 4-RHS solve):");
    println!(
        "solver  f_max_hz  nodes  elements  dofs  nnz  build_s  pair_s  pair_s_2par  factor_mb  peak_rss_mb"
    );
    let mut fits = Vec::new();
    let full = [
        (SparseSolver::Lu, 25.0),
        (SparseSolver::Lu, 50.0),
        (SparseSolver::SymmetricLblt, 50.0),
        (SparseSolver::SymmetricLblt, 100.0),
        (SparseSolver::ComplexLdlt, 12.5),
        (SparseSolver::ComplexLdlt, 25.0),
        (SparseSolver::ComplexLdlt, 50.0),
        (SparseSolver::ComplexLdlt, 100.0),
        // The mesh of the 100 Hz band (1.25 × its 112 Hz upper edge).
        (SparseSolver::ComplexLdlt, 140.25),
    ];
    let quick = [
        (SparseSolver::Lu, 12.5),
        (SparseSolver::SymmetricLblt, 12.5),
        (SparseSolver::ComplexLdlt, 12.5),
        (SparseSolver::ComplexLdlt, 25.0),
    ];
    let runs: &[(SparseSolver, f64)] = if common::bench_mode() { &full } else { &quick };
    for &(solver, f) in runs {
        let t0 = Instant::now();
        let opts = GroundOptions {
            solver,
            ..GroundOptions::for_site(site.model().expect("a model site"), f)
        };
        let m = GroundModel::new(site.model().expect("a model site"), &opts).expect("model");
        let build = t0.elapsed().as_secs_f64();
        let loads = support_loads(&m);
        let rec = default_receivers();
        let w = 2.0 * PI * f / 1.25;
        m.solve(w, 0.3 * w / 290.0, &loads, &rec).expect("warm-up solve");
        let t0 = Instant::now();
        m.solve(w, 0.5 * w / 290.0, &loads, &rec).expect("solve");
        let one = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        m.solve_grid(&[(w, 0.2), (w, 0.4), (w, 0.6), (w, 0.8)], &loads, &rec).expect("solve_grid");
        let par = t0.elapsed().as_secs_f64() / 4.0;
        println!(
            "{solver:?} {f:>7} {:>6} {:>9} {:>6} {:>9} {build:>7.2} {one:>7.2} {par:>11.2} {:>10.0} {:>11.0}",
            m.mesh.nodes.len(),
            m.mesh.elements.len(),
            m.n_dofs(),
            m.nnz(),
            m.factor_bytes().map_or(f64::NAN, |b| b as f64 / 1e6),
            peak_rss_mb()
        );
        if solver == SparseSolver::ComplexLdlt {
            fits.push((f, m.n_dofs() as f64, par));
        }
    }
    // How the per-pair cost grows, from the two largest meshes of the default solver.
    let (f_a, n_a, t_a) = fits[fits.len() - 2];
    let (f_b, n_b, t_b) = fits[fits.len() - 1];
    println!(
        "per-pair cost (2 in parallel) ∝ f_max^{:.2} ∝ DOFs^{:.2} between f_max {f_a} and {f_b} Hz",
        (t_b / t_a).ln() / (f_b / f_a).ln(),
        (t_b / t_a).ln() / (n_b / n_a).ln()
    );
}

fn bench(c: &mut Criterion) {
    let site = site();
    scaling_table(&site);
    // the benches' f_max (100 Hz; 25 Hz in test mode)
    let f_max = if common::bench_mode() { 100.0 } else { 25.0 };
    let opts = GroundOptions::for_site(site.model().expect("a model site"), f_max);
    let mut g = c.benchmark_group("ground");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("mesh_assembly_symbolic_f100", |b| {
        b.iter(|| GroundModel::new(site.model().expect("a model site"), &opts).expect("model"))
    });
    let m = GroundModel::new(site.model().expect("a model site"), &opts).expect("model");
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
