//! Validation of the pile-lattice band-structure solver (`model::bandgap`) against analytic
//! cases: the empty lattice, the 1D bilayer (Rytov), the lumped local-resonance estimate, mesh
//! convergence, Hermitian structure and symmetry; and the paper's cell (computed, not pinned).

use metrovib::model::bandgap::{
    self, cell_material::CONSISTENCY_TOLERANCE, lumped::lumped_gap, BandOptions, BlochSystem,
    Elastic, Fill, Lattice, MaterialSpec, Mesh, MeshOptions, Polarisation, UnitCell,
};
use metrovib::model::site::MaterialReading;
use std::f64::consts::PI;

fn soil() -> Elastic {
    // Table 1, silty clay (layer 2): the layer the 24 m piles mostly stand in.
    Elastic::from_e_nu(458e6, 0.45, 1880.0)
}
fn concrete() -> Elastic {
    Elastic::from_e_nu(35e9, 0.25, 2500.0)
}
fn rubber_a() -> Elastic {
    // Reading A of the paper's rubber (E = 0.3 MPa, ν = 0.463, ρ = 1300).
    Elastic::from_e_nu(0.3e6, 0.463, 1300.0)
}
fn paper_cell() -> UnitCell {
    UnitCell::coated(1.5, 0.4, 0.5, concrete(), rubber_a(), soil())
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn mesh_is_periodic_and_fills_the_cell() {
    let cell = paper_cell();
    let mesh = Mesh::o_grid(&cell, &MeshOptions::default()).expect("mesh");
    assert!(rel(mesh.area(), 1.5 * 1.5) < 1e-6, "area {}", mesh.area());
    let map = mesh.periodic_map().expect("periodic");
    let slaves = map.iter().enumerate().filter(|(i, m)| m.0 != *i).count();
    // 2·n_theta/4·2 nodes per side (Q9), one side of each pair slave, corners counted once.
    let per_side = 2 * (MeshOptions::default().n_theta / 4) + 1;
    assert_eq!(slaves, 2 * per_side - 1);
    // A hollow pile removes the hole's area.
    let pipe = UnitCell::pipe(1.5, 0.3, 0.4, Fill::Void, concrete(), soil());
    let m2 = Mesh::o_grid(&pipe, &MeshOptions::default()).expect("mesh");
    assert!(rel(m2.area(), 2.25 - PI * 0.09) < 1e-3, "pipe area {}", m2.area());
}

#[test]
fn hermitian_and_zero_mode_at_gamma() {
    let mesh =
        Mesh::o_grid(&paper_cell(), &MeshOptions { n_theta: 8, radial_size_m: 0.2 }).expect("mesh");
    for pol in [Polarisation::OutOfPlane, Polarisation::InPlane] {
        let sys = BlochSystem::new(&mesh, pol).expect("system");
        let (k, m) = sys.matrices([0.7, 1.3]);
        let n = sys.n_dofs();
        let mut asym: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for i in 0..n {
            for j in 0..n {
                asym = asym.max((k[(i, j)] - k[(j, i)].conj()).norm());
                asym = asym.max((m[(i, j)] - m[(j, i)].conj()).norm() * 1e6);
                scale = scale.max(k[(i, j)].norm());
            }
        }
        assert!(asym <= 1e-12 * scale, "{pol:?}: non-Hermitian by {asym:e} of {scale:e}");
        let f = sys.frequencies([0.0, 0.0], 3).expect("eig");
        let rigid = if pol == Polarisation::InPlane { 2 } else { 1 };
        for &fi in &f[..rigid] {
            assert!(fi < 1e-3 * f[rigid], "{pol:?}: rigid mode at {fi} Hz, next {}", f[rigid]);
        }
    }
}

/// Free-wave frequencies c·|k + G|/2π folded into the first zone, lowest `n`, for speeds `cs`
/// (square lattice).
fn folded(k: [f64; 2], a: f64, speeds: &[f64], n: usize) -> Vec<f64> {
    let g = 2.0 * PI / a;
    folded_by(k, [[g, 0.0], [0.0, g]], speeds, n)
}

/// The same for reciprocal vectors b₁, b₂.
fn folded_by(k: [f64; 2], b: [[f64; 2]; 2], speeds: &[f64], n: usize) -> Vec<f64> {
    let mut f = Vec::new();
    for i in -4i32..=4 {
        for j in -4i32..=4 {
            let (fi, fj) = (f64::from(i), f64::from(j));
            let q = [k[0] + fi * b[0][0] + fj * b[1][0], k[1] + fi * b[0][1] + fj * b[1][1]];
            for c in speeds {
                f.push(c * (q[0] * q[0] + q[1] * q[1]).sqrt() / (2.0 * PI));
            }
        }
    }
    f.sort_by(f64::total_cmp);
    f.truncate(n);
    f
}

#[test]
fn empty_lattice_folds_free_waves() {
    let m = soil();
    let a = 1.5;
    let cell = UnitCell::homogeneous(a, m);
    let mesh = Mesh::o_grid(&cell, &MeshOptions { n_theta: 16, radial_size_m: 0.1 }).expect("mesh");
    let (cs, cp) = (m.vs(), m.vp());
    let p = PI / a;
    // At X the lowest pair is degenerate at c/(2a), at M four-fold at c√2/(2a) (ground-and-piles
    // §4.5); the comparison covers the lowest 6 folded waves at Γ, X, M and a general point.
    let sys_o = BlochSystem::new(&mesh, Polarisation::OutOfPlane).expect("sys");
    let sys_i = BlochSystem::new(&mesh, Polarisation::InPlane).expect("sys");
    for k in [[0.0, 0.0], [p, 0.0], [p, p], [0.6 * p, 0.3 * p]] {
        for (sys, speeds) in [(&sys_o, vec![cs]), (&sys_i, vec![cs, cp])] {
            let fe = sys.frequencies(k, 6).expect("eig");
            let want = folded(k, a, &speeds, 6);
            for (f, w) in fe.iter().zip(&want) {
                let ok = if *w < 1e-9 { *f < 1e-3 * cs / a } else { rel(*f, *w) < 0.005 };
                assert!(ok, "{:?} k = {k:?}: FE {fe:?} vs {want:?}", sys.polarisation());
            }
        }
    }
    assert!(rel(folded([p, 0.0], a, &[cs], 2)[1], cs / (2.0 * a)) < 1e-12);
    assert!(rel(folded([p, p], a, &[cs], 4)[3], cs * 2f64.sqrt() / (2.0 * a)) < 1e-12);
}

/// Free-wave frequencies of the triangular lattice (a₁ = (a, 0), a₂ = (a/2, a√3/2)): reciprocal
/// b₁ = (2π/a)(1, −1/√3), b₂ = (2π/a)(0, 2/√3).
fn folded_triangular(k: [f64; 2], a: f64, speeds: &[f64], n: usize) -> Vec<f64> {
    let g = 2.0 * PI / a;
    folded_by(k, [[g, -g / 3f64.sqrt()], [0.0, 2.0 * g / 3f64.sqrt()]], speeds, n)
}

#[test]
fn triangular_empty_lattice_at_gamma_m_k() {
    let m = soil();
    let a = 1.5;
    let cell = UnitCell::homogeneous(a, m).with_lattice(Lattice::Triangular);
    let mesh = Mesh::o_grid(&cell, &MeshOptions { n_theta: 18, radial_size_m: 0.1 }).expect("mesh");
    // The hexagonal cell has the primitive-cell area a²√3/2.
    assert!(rel(mesh.area(), a * a * 3f64.sqrt() / 2.0) < 1e-6, "area {}", mesh.area());
    let (cs, cp) = (m.vs(), m.vp());
    let gm = [PI / a, PI / (3f64.sqrt() * a)];
    let kk = [4.0 * PI / (3.0 * a), 0.0];
    let sys_o = BlochSystem::new(&mesh, Polarisation::OutOfPlane).expect("sys");
    let sys_i = BlochSystem::new(&mesh, Polarisation::InPlane).expect("sys");
    for k in [[0.0, 0.0], gm, kk, [0.5 * gm[0], 0.2 * gm[1]]] {
        for (sys, speeds) in [(&sys_o, vec![cs]), (&sys_i, vec![cs, cp])] {
            let fe = sys.frequencies(k, 7).expect("eig");
            let want = folded_triangular(k, a, &speeds, 7);
            for (f, w) in fe.iter().zip(&want) {
                let ok = if *w < 1e-9 { *f < 1e-3 * cs / a } else { rel(*f, *w) < 0.005 };
                assert!(ok, "{:?} k = {k:?}: FE {fe:?} vs {want:?}", sys.polarisation());
            }
        }
    }
    // The analytic values themselves: M at c/(√3a) (two-fold), K at 2c/(3a) (three-fold),
    // Γ's first folded ring at 2c/(√3a) (six-fold).
    let f_m = folded_triangular(gm, a, &[cs], 2);
    assert!(rel(f_m[0], cs / (3f64.sqrt() * a)) < 1e-12 && rel(f_m[1], f_m[0]) < 1e-12);
    let f_k = folded_triangular(kk, a, &[cs], 3);
    assert!(rel(f_k[2], 2.0 * cs / (3.0 * a)) < 1e-12);
    let f_g = folded_triangular([0.0, 0.0], a, &[cs], 7);
    assert!(rel(f_g[6], 2.0 * cs / (3f64.sqrt() * a)) < 1e-12);
}

#[test]
fn triangular_paper_cell_has_a_local_resonance_gap() {
    // The same pile on a triangular lattice of the same spacing: the resonator is unchanged,
    // the matrix mass per pile drops by √3/2, so the lumped upper edge rises.
    let cell = paper_cell().with_lattice(Lattice::Triangular);
    let opts = BandOptions { n_path: 16, n_scan: 3, n_bands: 6, ..BandOptions::default() };
    let bs = bandgap::band_structure(&cell, &[Polarisation::OutOfPlane], &opts).expect("bands");
    let oop = bs.out_of_plane.expect("oop");
    assert_eq!(oop.k_points[0].label, Some("Γ"));
    assert!(oop.k_points.iter().any(|k| k.label == Some("K")));
    let g = oop.gaps.first().copied().expect("a gap");
    let mm = soil().rho_kg_m3 * cell.matrix_area_m2();
    let mc = 2500.0 * PI * 0.16;
    let k = 2.0 * PI * rubber_a().mu_pa / 1.25f64.ln();
    let f0 = (k / mc).sqrt() / (2.0 * PI);
    let f_up = f0 * (1.0 + mc / mm).sqrt();
    eprintln!(
        "triangular paper cell gap {:.3}–{:.3} Hz (lumped {f0:.3}–{f_up:.3})",
        g.lower_hz, g.upper_hz
    );
    assert!(g.lower_hz > 0.93 * f0 && g.lower_hz < 1.05 * f0, "{g:?} vs {f0}");
    assert!(g.upper_hz > 0.93 * f_up && g.upper_hz < 1.05 * f_up, "{g:?} vs {f_up}");
}

#[test]
fn materials_given_either_way_and_the_paper_inconsistencies() {
    let tol = CONSISTENCY_TOLERANCE;
    // The paper's rubber: E = 0.3 MPa, ν = 0.463, ρ = 1300 with Vs = 39, Vp = 969 m/s.
    let rubber = MaterialSpec::new(0.3e6, 0.463, 1300.0, Some(39.0), Some(969.0));
    let r = rubber.resolve(MaterialReading::ENu, "sleeve", tol).expect("resolve");
    assert_eq!(r.used, MaterialReading::ENu);
    assert_eq!(r.warnings.len(), 2, "{:?}", r.warnings);
    let w = r.warnings[0].to_string();
    assert!(w.contains("sleeve.shear_wave_velocity_m_s") && w.contains("given 39"), "{w}");
    assert!(w.contains("8.88") && w.contains("using (E, ν, ρ)"), "{w}");
    assert!(rel(r.elastic.mu_pa, 1.0253e5) < 1e-3);
    // The other reading: G = ρVs² = 1.977 MPa (19.3 × reading A), still warned.
    let r = rubber.resolve(MaterialReading::Velocities, "sleeve", tol).expect("resolve");
    assert_eq!(r.used, MaterialReading::Velocities);
    assert!(rel(r.elastic.mu_pa, 1300.0 * 39.0 * 39.0) < 1e-12 && r.warnings.len() == 2);
    assert!(r.warnings[1].to_string().contains("using (Vs, Vp, ρ)"));
    // Soil layer 3 (silt): Vs = 360 m/s printed, (E, ν, ρ) imply 345.0 m/s (4.3 % > 2 %).
    let silt = MaterialSpec::new(680e6, 0.36, 2100.0, Some(360.0), None);
    let r = silt.resolve(MaterialReading::ENu, "model.soil.layers[2]", tol).expect("silt");
    assert_eq!(r.warnings.len(), 1);
    assert!(rel(r.warnings[0].implied, 345.03) < 1e-4, "{}", r.warnings[0]);
    // Velocities with Vs only: Vp from ν, and Vs = 360 used.
    let r = silt.resolve(MaterialReading::Velocities, "silt", tol).expect("silt");
    assert!(rel(r.elastic.vs(), 360.0) < 1e-12);
    let nu_back = {
        let (vs, vp) = (r.elastic.vs(), r.elastic.vp());
        let q = (vp / vs).powi(2);
        (q - 2.0) / (2.0 * (q - 1.0))
    };
    assert!((nu_back - 0.36).abs() < 1e-12);
    // Layer 2 (silty clay, Vs 290 vs 289.8 implied) is consistent: no warning.
    let clay = MaterialSpec::new(458e6, 0.45, 1880.0, Some(290.0), None);
    assert!(clay.resolve(MaterialReading::ENu, "clay", tol).expect("clay").warnings.is_empty());
    // A material given only as (Vs, Vp, ρ) works under either reading, without warnings.
    let only_v = MaterialSpec::velocities(290.0, 961.8, 1880.0);
    for reading in [MaterialReading::ENu, MaterialReading::Velocities] {
        let r = only_v.resolve(reading, "v", tol).expect("velocities only");
        assert_eq!(r.used, MaterialReading::Velocities);
        assert!(r.warnings.is_empty() && rel(r.elastic.vp(), 961.8) < 1e-12);
    }
    // Neither reading complete: an error naming the key.
    let none = MaterialSpec { density_kg_m3: 1000.0, ..MaterialSpec::default() };
    let e = none.resolve(MaterialReading::ENu, "rings[0].material", tol).expect_err("incomplete");
    assert!(e.to_string().contains("rings[0].material"), "{e}");
}

#[test]
fn site_material_checks_flag_the_rubber_and_soil_layer_3() {
    let site = metrovib::config::Site::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/calibration/tianjin-line3"
    )))
    .expect("site");
    let checks =
        bandgap::from_site::site_material_checks(site.model().unwrap(), MaterialReading::ENu)
            .expect("checks");
    let keys: Vec<&str> = checks.iter().map(|c| c.key.as_str()).collect();
    for k in [
        "model.piles.local_resonance.sleeve.shear_wave_velocity_m_s",
        "model.piles.local_resonance.sleeve.p_wave_velocity_m_s",
        "model.soil.layers[2].shear_wave_velocity_m_s",
    ] {
        assert!(keys.contains(&k), "{k} not in {keys:?}");
    }
    // Layers 1 and 2 print consistent Vs.
    assert!(!keys.iter().any(|k| k.starts_with("model.soil.layers[0]") || k.starts_with("model.soil.layers[1]")), "{keys:?}");
}

/// Rytov: cos(k a) = cos(k1 d1)cos(k2 d2) − ½(Z1/Z2 + Z2/Z1) sin(k1 d1) sin(k2 d2).
fn rytov(f: f64, k: f64, layers: &[(f64, Elastic); 2]) -> f64 {
    let w = 2.0 * PI * f;
    let [(d1, m1), (d2, m2)] = *layers;
    let (k1, k2) = (w / m1.vs(), w / m2.vs());
    let (z1, z2) = (m1.rho_kg_m3 * m1.vs(), m2.rho_kg_m3 * m2.vs());
    (k1 * d1).cos() * (k2 * d2).cos()
        - 0.5 * (z1 / z2 + z2 / z1) * (k1 * d1).sin() * (k2 * d2).sin()
        - (k * (d1 + d2)).cos()
}

#[test]
fn bilayer_matches_rytov() {
    let layers = [(0.6, Elastic::from_e_nu(35e9, 0.25, 2500.0)), (0.9, soil())];
    let a = 1.5;
    let mesh = Mesh::striped(&layers, 2, 0.05).expect("mesh");
    let sys = BlochSystem::new(&mesh, Polarisation::OutOfPlane).expect("sys");
    let f_cut = soil().vs() / a; // first branch with y-variation (|G_y| = 2π/a) starts here
    for frac in [0.25, 0.6, 1.0] {
        let k = frac * PI / a;
        let fe = sys.frequencies([k, 0.0], 6).expect("eig");
        // Roots of the Rytov function below f_cut by bracketing on a fine grid.
        let mut roots = Vec::new();
        let n = 20000;
        let df = f_cut / n as f64;
        for i in 0..n {
            let (f0, f1) = (i as f64 * df + 1e-9, (i + 1) as f64 * df);
            let (g0, g1) = (rytov(f0, k, &layers), rytov(f1, k, &layers));
            if g0 == 0.0 || g0.signum() != g1.signum() {
                let (mut lo, mut hi) = (f0, f1);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if rytov(mid, k, &layers).signum() == rytov(lo, k, &layers).signum() {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                roots.push(0.5 * (lo + hi));
            }
        }
        assert!(!roots.is_empty(), "no Rytov root below {f_cut} Hz at k = {k}");
        // At the zone edge the branches touch the tangent (double roots of cos ka = −1 may
        // not bracket); compare every bracketed root to the nearest FE frequency.
        for r in &roots {
            let near = fe.iter().map(|f| rel(*f, *r)).fold(f64::INFINITY, f64::min);
            assert!(near < 0.005, "k = {k}: Rytov root {r} Hz, FE {fe:?}");
        }
    }
}

#[test]
fn paper_cell_gap_against_lumped_estimate_and_paper() {
    let opts = BandOptions { n_path: 16, n_scan: 3, n_bands: 6, ..BandOptions::default() };
    let bs =
        bandgap::band_structure(&paper_cell(), &[Polarisation::OutOfPlane], &opts).expect("bands");
    let oop = bs.out_of_plane.as_ref().expect("oop");
    let g = oop.gaps.first().copied().expect("an out-of-plane gap");
    let lg = lumped_gap(1.5, 0.4, 0.5, rubber_a().mu_pa, 2500.0, 1300.0, 1880.0);
    eprintln!(
        "paper cell out-of-plane gap {:.3}–{:.3} Hz; lumped {:.3} ({:.3} with ⅓ sleeve) – {:.3} ({:.3})",
        g.lower_hz, g.upper_hz, lg.lower_hz, lg.lower_with_sleeve_hz, lg.upper_hz, lg.upper_with_sleeve_hz
    );
    assert!((lg.lower_hz - 7.63).abs() < 0.01 && (lg.upper_hz - 9.21).abs() < 0.01, "{lg:?}");
    // The FE edges lie within 5 % of the lumped bracket.
    assert!(
        g.lower_hz > 0.95 * lg.lower_with_sleeve_hz && g.lower_hz < 1.05 * lg.lower_hz,
        "lower edge {} vs lumped {}–{}",
        g.lower_hz,
        lg.lower_with_sleeve_hz,
        lg.lower_hz
    );
    assert!(
        g.upper_hz > 0.95 * lg.upper_with_sleeve_hz && g.upper_hz < 1.05 * lg.upper_hz,
        "upper edge {} vs lumped {}–{}",
        g.upper_hz,
        lg.upper_with_sleeve_hz,
        lg.upper_hz
    );
    // The paper reports a gap near 7–9 Hz (§4.2).
    assert!(g.lower_hz > 6.0 && g.lower_hz < 8.5 && g.upper_hz > 8.0 && g.upper_hz < 10.0, "{g:?}");
    // The gap is purely local resonance: far below the Bragg frequency c_s/(2a) at X.
    assert!(g.upper_hz < 0.2 * soil().vs() / 3.0);
}

#[test]
fn gap_edges_converge_with_the_mesh() {
    let cell = paper_cell();
    let opts = |n_theta, h| BandOptions {
        mesh: MeshOptions { n_theta, radial_size_m: h },
        n_path: 10,
        n_scan: 0,
        n_bands: 4,
        ..BandOptions::default()
    };
    let mut edges = Vec::new();
    for (nt, h) in [(12, 0.15), (16, 0.12), (24, 0.08)] {
        let bs = bandgap::band_structure(&cell, &[Polarisation::OutOfPlane], &opts(nt, h))
            .expect("bands");
        let g = bs.out_of_plane.expect("oop").gaps[0];
        edges.push((g.lower_hz, g.upper_hz));
    }
    eprintln!("gap edges by mesh: {edges:?}");
    let (a, b) = (edges[1], edges[2]);
    assert!(rel(a.0, b.0) < 0.01 && rel(a.1, b.1) < 0.01, "{edges:?}");
    // The default mesh (the first) is within 0.1 % of the finest.
    assert!(rel(edges[0].0, b.0) < 1e-3 && rel(edges[0].1, b.1) < 1e-3, "{edges:?}");
}

#[test]
fn bands_are_symmetric_under_the_lattice_mirror() {
    let mesh = Mesh::o_grid(&paper_cell(), &MeshOptions { n_theta: 12, radial_size_m: 0.2 })
        .expect("mesh");
    let sys = BlochSystem::new(&mesh, Polarisation::InPlane).expect("sys");
    let f1 = sys.frequencies([1.1, 0.4], 6).expect("eig");
    let f2 = sys.frequencies([0.4, 1.1], 6).expect("eig");
    let f3 = sys.frequencies([-1.1, 0.4], 6).expect("eig");
    for ((a, b), c) in f1.iter().zip(&f2).zip(&f3) {
        assert!(rel(*a, *b) < 1e-6 && rel(*a, *c) < 1e-6, "{f1:?} {f2:?} {f3:?}");
    }
}

#[test]
fn hollow_pipe_pile_runs_and_reports_its_gaps() {
    let cell = UnitCell::pipe(1.5, 0.3, 0.4, Fill::Void, concrete(), soil());
    let opts = BandOptions { n_path: 12, n_scan: 0, n_bands: 8, ..BandOptions::default() };
    let bs =
        bandgap::band_structure(&cell, &[Polarisation::OutOfPlane, Polarisation::InPlane], &opts)
            .expect("bands");
    let oop = bs.out_of_plane.as_ref().expect("oop");
    eprintln!(
        "pipe pile gaps: oop {:?}, in-plane {:?}",
        oop.gaps,
        bs.in_plane.as_ref().map(|b| &b.gaps)
    );
    assert!(oop.frequencies_hz.iter().flatten().all(|f| f.is_finite() && *f >= 0.0));
    // A hollow pile has no local resonator: no out-of-plane gap below the Bragg range.
    let bragg = soil().vs() / (2.0 * 1.5);
    assert!(oop.gaps.iter().all(|g| g.upper_hz > 0.5 * bragg), "{:?}", oop.gaps);
}

#[test]
fn invalid_cells_are_rejected_with_the_key() {
    let bad = UnitCell::coated(1.5, 0.5, 0.4, concrete(), rubber_a(), soil());
    let e = Mesh::o_grid(&bad, &MeshOptions::default()).expect_err("r2 < r1");
    assert!(e.to_string().contains("rings[1] (sleeve)"), "{e}");
    let big = UnitCell::coated(1.0, 0.4, 0.5, concrete(), rubber_a(), soil());
    assert!(Mesh::o_grid(&big, &MeshOptions::default()).is_err());
    let e = Mesh::o_grid(&paper_cell(), &MeshOptions { n_theta: 10, radial_size_m: 0.1 })
        .expect_err("n_theta");
    assert!(e.to_string().contains("n_theta"), "{e}");
}

fn run_cli(args: &[&str]) -> (bool, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_metrovib"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run metrovib");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn cli_bandgap_on_the_default_site_with_both_readings() {
    let dir = tempfile::tempdir().expect("tmp");
    let json = dir.path().join("bands.json");
    let svg = dir.path().join("bands.svg");
    let common = ["bandgap", "--pile", "local-resonance", "--polarisation", "out-of-plane"];
    let small = ["--k-points", "10", "--bands", "4", "--n-theta", "12", "--radial-size", "0.2"];
    let mut args: Vec<&str> = common.iter().chain(&small).copied().collect();
    let (j, s) = (json.to_str().expect("utf8"), svg.to_str().expect("utf8"));
    args.extend(["--json", j, "--svg", s]);
    let (ok, stdout, stderr) = run_cli(&args);
    assert!(ok, "{stdout}\n{stderr}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("json")).expect("parse");
    assert_eq!(doc["schema"], "metrovib.bandgap/1");
    assert_eq!(doc["material_reading"], "e_nu");
    let g = &doc["gaps"][0];
    assert_eq!(g["polarisation"], "out-of-plane");
    let (lo, hi) = (g["lower_hz"].as_f64().expect("lo"), g["upper_hz"].as_f64().expect("hi"));
    assert!(lo > 6.5 && lo < 8.0 && hi > 8.5 && hi < 9.5, "{g}");
    assert_eq!(doc["bands"].as_array().expect("bands").len(), 11 + 3);
    // The paper's rubber and soil layer 3 are reported, naming the numbers.
    let w = doc["warnings"].to_string();
    assert!(w.contains("sleeve.shear_wave_velocity_m_s") && w.contains("given 39"), "{w}");
    assert!(w.contains("layers[2].shear_wave_velocity_m_s") && w.contains("given 360"), "{w}");
    assert!(doc["pile_length"]["one_point_six_lambda_m"].as_f64().expect("rule") > 25.9);
    let svg_text = std::fs::read_to_string(&svg).expect("svg");
    assert!(svg_text.contains("<svg") && svg_text.contains("out-of-plane"));
    // Reading B (Vs, Vp): the sleeve is 19× stiffer in shear, the gap moves to ≈ 32–40 Hz
    // (ground-and-piles §4.3), so the paper's 7–9 Hz gap cannot come from it.
    let mut args: Vec<&str> = common.iter().chain(&small).copied().collect();
    args.extend(["--reading", "velocities", "--json", j]);
    let (ok, stdout, stderr) = run_cli(&args);
    assert!(ok, "{stdout}\n{stderr}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("json")).expect("parse");
    assert_eq!(doc["material_reading"], "velocities");
    let lo_b = doc["gaps"][0]["lower_hz"].as_f64().expect("lo");
    assert!(lo_b > 25.0 && lo_b < 40.0, "{}", doc["gaps"]);
}

#[test]
fn cli_bandgap_cell_file_errors_name_the_key() {
    let dir = tempfile::tempdir().expect("tmp");
    let cell = dir.path().join("cell.toml");
    std::fs::write(
        &cell,
        "lattice_constant_m = 1.5\n[matrix]\nyoungs_modulus_pa = 458e6\npoisson_ratio = 0.45\n\
         density_kg_m3 = 1880\n[[rings]]\nouter_radius_m = 0.4\nvoid = true\n[[rings]]\n\
         outer_radius_m = 0.5\n[rings.material]\nyoungs_modulus_pa = 35e9\npoisson_ratio = 0.25\n\
         density_kg_m3 = 2500\nshear_wave_velocity_m_s = 2688\n",
    )
    .expect("write");
    let c = cell.to_str().expect("utf8");
    let args = ["bandgap", "--cell", c, "--k-points", "6", "--bands", "4", "--n-theta", "8"];
    let (ok, stdout, stderr) = run_cli(&args);
    assert!(ok, "{stdout}\n{stderr}");
    assert!(stdout.contains("rings[1].material.shear_wave_velocity_m_s"), "{stdout}");
    std::fs::write(&cell, "lattice_constant_m = 1.5\nrings = []\n[matrix]\nyoungs_modulus_pa = 1e6\npoisson_ratio = 0.3\ndensity_kg_m3 = 1800\ncolour = 1\n")
        .expect("write");
    let (ok, _, stderr) = run_cli(&args);
    assert!(!ok);
    assert!(stderr.contains("cell.toml") && stderr.contains("colour"), "{stderr}");
}

#[test]
fn cli_bandgap_cell_file_with_velocities_only_and_a_triangular_lattice() {
    let dir = tempfile::tempdir().expect("tmp");
    let cell = dir.path().join("tri.toml");
    let json = dir.path().join("tri.json");
    // The matrix given only as (Vs, Vp, ρ) (silty clay), the sleeve only as (E, ν, ρ).
    std::fs::write(
        &cell,
        "lattice_constant_m = 1.5\nlattice = \"triangular\"\n[matrix]\n\
         shear_wave_velocity_m_s = 289.8\np_wave_velocity_m_s = 961.8\ndensity_kg_m3 = 1880\n\
         [[rings]]\nouter_radius_m = 0.4\n[rings.material]\nyoungs_modulus_pa = 35e9\n\
         poisson_ratio = 0.25\ndensity_kg_m3 = 2500\n[[rings]]\nouter_radius_m = 0.5\n\
         [rings.material]\nyoungs_modulus_pa = 0.3e6\npoisson_ratio = 0.463\ndensity_kg_m3 = 1300\n",
    )
    .expect("write");
    let (c, j) = (cell.to_str().expect("utf8"), json.to_str().expect("utf8"));
    let args = [
        "bandgap",
        "--cell",
        c,
        "--polarisation",
        "out-of-plane",
        "--k-points",
        "10",
        "--bands",
        "4",
        "--n-theta",
        "12",
        "--json",
        j,
    ];
    let (ok, stdout, stderr) = run_cli(&args);
    assert!(ok, "{stdout}\n{stderr}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("json")).expect("parse");
    let labels: Vec<String> = doc["bands"]
        .as_array()
        .expect("bands")
        .iter()
        .filter_map(|b| b["label"].as_str().map(String::from))
        .collect();
    assert_eq!(labels, ["Γ", "M", "K", "Γ"]);
    let m = &doc["cells"][0]["matrix"];
    assert!(rel(m["vs_m_s"].as_f64().expect("vs"), 289.8) < 1e-9, "{m}");
    let g = &doc["gaps"][0];
    assert!(
        g["lower_hz"].as_f64().expect("lo") > 6.5 && g["upper_hz"].as_f64().expect("hi") > 9.0,
        "{g}"
    );
    // n_theta must suit the hexagon.
    let bad = ["bandgap", "--cell", c, "--k-points", "6", "--n-theta", "8"];
    let (ok, _, stderr) = run_cli(&bad);
    assert!(!ok && stderr.contains("multiple of 6"), "{stderr}");
}
