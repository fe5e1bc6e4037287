//! Validation of the 2.5D ground model (issue 5): analytical full space, semi-analytical
//! half-space, PML reflection, reciprocity, mesh convergence, the default site, bad input.

use metrovib::config::Site;
use metrovib::model::ground::analytic::{fullspace_green, halfspace_surface_25d};
use metrovib::model::ground::*;
use metrovib::model::C64;
use std::f64::consts::PI;
use std::path::PathBuf;

fn site() -> Site {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    Site::load(&root.join("calibration/tianjin-line3")).unwrap_or_else(|e| panic!("{e}"))
}

/// c_s = 200 m/s, ν = 0.3, ρ = 2000 kg/m³, ζ = 0.02.
fn soil() -> Medium {
    let (cs, nu, rho) = (200.0, 0.3, 2000.0);
    let mu = rho * cs * cs;
    Medium {
        youngs_modulus_pa: 2.0 * mu * (1.0 + nu),
        poisson_ratio: nu,
        density_kg_m3: rho,
        damping_ratio: 0.02,
    }
}

fn max_norm(v: &[[C64; 3]]) -> f64 {
    v.iter().flatten().map(|z| z.norm()).fold(0.0, f64::max)
}

/// Relative error of `fe` against `reference` over all components, normalised by the
/// largest reference value (so near-zero components do not dominate).
fn rel_err(fe: &[[C64; 3]], reference: &[[C64; 3]]) -> f64 {
    let scale = max_norm(reference);
    fe.iter()
        .zip(reference)
        .flat_map(|(a, b)| (0..3).map(move |c| (a[c] - b[c]).norm()))
        .fold(0.0, f64::max)
        / scale
}

fn fullspace_model(half_width: f64) -> GroundModel {
    let opts = GroundOptions {
        f_max_hz: 25.0,
        nodes_per_wavelength: 10.0,
        x_min_m: -half_width,
        x_max_m: half_width,
        depth_m: 2.0 * half_width,
        free_surface: false,
        ..GroundOptions::default()
    };
    GroundModel::from_section(Section::homogeneous(soil()), opts).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn fullspace_matches_tadeu_kausel_green_function() {
    let half = 20.0;
    let m = fullspace_model(half);
    let f = 25.0;
    let omega = 2.0 * PI * f;
    let ks = omega / 200.0;
    let src = [0.0, half];
    let recs = [[6.0, half], [12.0, half], [4.0, half + 9.0], [-8.0, half - 5.0]];
    let receivers: Vec<Receiver> = recs.iter().map(|p| Receiver { x_m: p[0], z_m: p[1] }).collect();
    let loads: Vec<Load> =
        Direction::ALL.iter().map(|&d| Load { x_m: src[0], z_m: src[1], direction: d }).collect();
    let pairs: Vec<(f64, f64)> =
        [0.0, 0.5 * ks, 0.95 * ks, 1.2 * ks].iter().map(|&k| (omega, k)).collect();
    let out = m.solve_grid(&pairs, &loads, &receivers).unwrap_or_else(|e| panic!("{e}"));
    for t in &out {
        let mut fe = Vec::new();
        let mut an = Vec::new();
        for (l, _) in loads.iter().enumerate() {
            for (r, p) in recs.iter().enumerate() {
                fe.push(t.get(l, r));
                let g = fullspace_green(&soil(), omega, t.k_y, p[0] - src[0], p[1] - src[1]);
                an.push([g[0][l], g[1][l], g[2][l]]);
            }
        }
        let e = rel_err(&fe, &an);
        println!("full space k_y/k_s = {:.2}: max error {:.2} % of max |G|", t.k_y / ks, 100.0 * e);
        assert!(e < 0.03, "k_y = {}: error {e}", t.k_y);
    }
}

/// The 20 Hz half-space case: 12 nodes per λ_s at the test frequency (the Rayleigh wave's
/// numerical dispersion at 8–10 is a few % of phase over two wavelengths: 10 → 5.2 %,
/// 16 → 1.5 % error), box 60 m × 30 m.
fn halfspace_opts() -> GroundOptions {
    GroundOptions {
        f_max_hz: 20.0,
        nodes_per_wavelength: 12.0,
        x_min_m: -30.0,
        x_max_m: 30.0,
        depth_m: 30.0,
        ..GroundOptions::default()
    }
}

#[test]
fn halfspace_surface_matches_wavenumber_integral() {
    let opts = halfspace_opts();
    let m = GroundModel::from_section(Section::homogeneous(soil()), opts)
        .unwrap_or_else(|e| panic!("{e}"));
    let omega = 2.0 * PI * 20.0;
    let ks = omega / 200.0;
    let xs = [8.0, 16.0];
    let receivers: Vec<Receiver> = xs.iter().map(|&x| Receiver { x_m: x, z_m: 0.0 }).collect();
    let loads: Vec<Load> =
        Direction::ALL.iter().map(|&d| Load { x_m: 0.0, z_m: 0.0, direction: d }).collect();
    let pairs: Vec<(f64, f64)> = [0.0, 0.4 * ks, 1.2 * ks].iter().map(|&k| (omega, k)).collect();
    let out = m.solve_grid(&pairs, &loads, &receivers).unwrap_or_else(|e| panic!("{e}"));
    for t in &out {
        let mut fe = Vec::new();
        let mut an = Vec::new();
        for l in 0..3 {
            for (r, &x) in xs.iter().enumerate() {
                fe.push(t.get(l, r));
                an.push(halfspace_surface_25d(&soil(), omega, t.k_y, x, l, 40.0 * ks, 400_000));
            }
        }
        let e = rel_err(&fe, &an);
        if e > 0.04 {
            for (a, b) in fe.iter().zip(&an) {
                println!(
                    "  fe {:?}\n  an {:?}",
                    a.map(|z| (z.norm(), z.arg())),
                    b.map(|z| (z.norm(), z.arg()))
                );
            }
        }
        println!("half-space k_y/k_s = {:.2}: max error {:.2} % of max |u|", t.k_y / ks, 100.0 * e);
        assert!(e < 0.04, "k_y = {}: error {e}", t.k_y);
    }
}

/// Half-space responses at two surface receivers for a domain of half-width `half` and depth
/// `depth`, vertical and lateral unit loads at the origin.
fn halfspace_response(half: f64, depth: f64, omega: f64, k_y: &[f64]) -> Vec<Vec<[C64; 3]>> {
    let opts = GroundOptions {
        f_max_hz: 20.0,
        nodes_per_wavelength: 10.0,
        x_min_m: -half,
        x_max_m: half,
        depth_m: depth,
        ..GroundOptions::default()
    };
    let m = GroundModel::from_section(Section::homogeneous(soil()), opts)
        .unwrap_or_else(|e| panic!("{e}"));
    let receivers = [Receiver { x_m: 5.0, z_m: 0.0 }, Receiver { x_m: 12.0, z_m: 0.0 }];
    let loads = [
        Load { x_m: 0.0, z_m: 0.0, direction: Direction::Z },
        Load { x_m: 0.0, z_m: 0.0, direction: Direction::X },
    ];
    let pairs: Vec<(f64, f64)> = k_y.iter().map(|&k| (omega, k)).collect();
    m.solve_grid(&pairs, &loads, &receivers)
        .unwrap_or_else(|e| panic!("{e}"))
        .into_iter()
        .map(|t| t.u)
        .collect()
}

#[test]
fn pml_reflection_below_minus_30_db() {
    // Same mesh density, the PML moved from 20 m to 60 m from the source: the difference at
    // the receivers is what the near PML reflects (the far one's reflection is attenuated by
    // the extra 2 × 40 m of damped soil).
    let omega = 2.0 * PI * 20.0;
    let ks = omega / 200.0;
    let k_y = [0.0, 0.5 * ks, 0.9 * ks];
    let near = halfspace_response(20.0, 20.0, omega, &k_y);
    let far = halfspace_response(60.0, 60.0, omega, &k_y);
    for (i, (a, b)) in near.iter().zip(&far).enumerate() {
        let db = 20.0 * rel_err(a, b).log10();
        println!("PML reflection, k_y/k_s = {:.2}: {db:.1} dB re max |u|", k_y[i] / ks);
        assert!(db < -30.0, "k_y = {}: {db} dB", k_y[i]);
    }
}

fn small_site_model(f_max: f64, npw: f64) -> GroundModel {
    let s = site();
    let opts = GroundOptions {
        nodes_per_wavelength: npw,
        ..GroundOptions::for_site(s.model().unwrap(), f_max)
    };
    GroundModel::new(s.model().unwrap(), &opts).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn reciprocity_with_the_ky_sign_convention() {
    let m = small_site_model(12.5, 8.0);
    let a = m.support_point(0, 0.7).expect("support point");
    let b = [36.0, 0.0];
    let omega = 2.0 * PI * 10.0;
    for k_y in [0.0, 0.3, -0.45] {
        let la: Vec<Load> =
            Direction::ALL.iter().map(|&d| Load { x_m: a[0], z_m: a[1], direction: d }).collect();
        let lb: Vec<Load> =
            Direction::ALL.iter().map(|&d| Load { x_m: b[0], z_m: b[1], direction: d }).collect();
        let ab = m.solve(omega, k_y, &la, &[Receiver { x_m: b[0], z_m: b[1] }]).expect("A→B");
        let ba = m.solve(omega, k_y, &lb, &[Receiver { x_m: a[0], z_m: a[1] }]).expect("B→A");
        let scale = (0..3).flat_map(|j| ab.get(j, 0)).map(|z| z.norm()).fold(0.0, f64::max);
        for (j, dj) in Direction::ALL.iter().enumerate() {
            for (i, di) in Direction::ALL.iter().enumerate() {
                let g_ab = ab.get(j, 0)[i]; // u_i(B) for load j at A
                let g_ba = ba.get(i, 0)[j] * (di.sign() * dj.sign()); // s_i s_j u_j(A) for load i at B
                assert!(
                    (g_ab - g_ba).norm() < 1e-8 * scale,
                    "k_y {k_y}, i {i}, j {j}: {g_ab} vs {g_ba}"
                );
            }
        }
        // The batch form using it gives the same transfers as the direct one.
        let direct = m
            .solve_grid(&[(omega, k_y)], &la, &[Receiver { x_m: b[0], z_m: b[1] }])
            .expect("direct");
        let recip = m
            .solve_grid_reciprocal(&[(omega, k_y)], &la, &[Receiver { x_m: b[0], z_m: b[1] }])
            .expect("reciprocal");
        assert!(rel_err(&recip[0].u, &direct[0].u) < 1e-8);
    }
}

/// Band-average of |u_z|² at the 36 m receiver over 5 frequencies of the 1/3-octave band at
/// `fc` and k_y ∈ {0, 0.5, 1}·ω/c_s2, vertical load at a support point of tube 1 (the one on
/// the receiver side), in dB.
fn band_level(m: &GroundModel, fc: f64) -> f64 {
    let p = m.support_point(1, 0.7).expect("support point");
    let loads = [Load { x_m: p[0], z_m: p[1], direction: Direction::Z }];
    let mut pairs = Vec::new();
    for j in 0..5 {
        let f = fc * 2f64.powf((j as f64 - 2.0) / 15.0);
        let w = 2.0 * PI * f;
        for q in [0.0, 0.5, 1.0] {
            pairs.push((w, q * w / 290.0));
        }
    }
    let out = m.solve_grid(&pairs, &loads, &[Receiver { x_m: 36.0, z_m: 0.0 }]).expect("solve");
    let mean = out.iter().map(|t| t.get(0, 0)[2].norm_sqr()).sum::<f64>() / out.len() as f64;
    10.0 * mean.log10()
}

#[test]
fn mesh_convergence_band_levels_within_half_db() {
    let coarse = small_site_model(25.0, 8.0);
    let fine = small_site_model(25.0, 12.0);
    println!("convergence: DOFs {} (8 per λ) vs {} (12 per λ)", coarse.n_dofs(), fine.n_dofs());
    // Bands whose upper edge is ≤ 0.75 f_max (12.5 Hz: 14.1 Hz; 16 Hz: 17.8 Hz) are asserted;
    // the 20 Hz band (upper edge 22.4 Hz = 0.9 f_max) is reported: 0.58 dB when measured, so
    // the transfer grid builds each band's mesh with f_max = 1.25 × its upper edge.
    for fc in [12.5, 16.0, 20.0] {
        let (a, b) = (band_level(&coarse, fc), band_level(&fine, fc));
        println!("band {fc} Hz: {a:.2} dB vs {b:.2} dB (Δ {:.2} dB)", a - b);
        if fc < 20.0 {
            assert!((a - b).abs() < 0.5, "band {fc}: {a} vs {b}");
        }
    }
}

#[test]
fn default_site_builds_at_100_hz_and_solves() {
    let s = site();
    let m =
        GroundModel::new(s.model().unwrap(), &GroundOptions::for_site(s.model().unwrap(), 100.0))
            .unwrap_or_else(|e| panic!("{e}"));
    println!(
        "default site, f_max 100 Hz: {} nodes, {} elements, {} DOFs, {} non-zeros; h = {:.3} m (layer 1) / {:.3} m",
        m.mesh.nodes.len(),
        m.mesh.elements.len(),
        m.n_dofs(),
        m.nnz(),
        m.mesh.h_fine_m,
        m.mesh.h_coarse_m
    );
    // Every element resolves its medium: longest corner-to-corner edge ≤ λ_s/4 (+2 %).
    for e in &m.mesh.elements {
        let md = &m.mesh.media[e.material];
        let h = metrovib::model::ground::section_mesh::required_size_m(md, 100.0, 8.0);
        let c: Vec<[f64; 2]> = e.nodes[..4].iter().map(|&i| m.mesh.nodes[i]).collect();
        let longest = (0..4)
            .map(|k| (c[k][0] - c[(k + 1) % 4][0]).hypot(c[k][1] - c[(k + 1) % 4][1]))
            .fold(0.0, f64::max);
        assert!(
            longest <= 1.02 * h,
            "element of {} has edge {longest} > {h}",
            m.mesh.material_names[e.material]
        );
    }
    // The support point is on the fill, the fill top at axis + R_in − d = 18 + 2.7 − 1.0 m.
    let p = m.support_point(0, 0.0).expect("support");
    assert!((p[1] - 19.7).abs() < 1e-9);
    match metrovib::model::ground::locate::locate(&m.mesh, p) {
        metrovib::model::ground::locate::Location::Inside(w) => {
            assert_eq!(
                m.mesh.material_names[m.mesh.elements[w.element].material],
                "track bed (invert fill)"
            )
        }
        other => panic!("support point not in the fill: {other:?}"),
    }
    let loads = [Load { x_m: p[0], z_m: p[1], direction: Direction::Z }];
    let t = m
        .solve(2.0 * PI * 63.0, 0.5, &loads, &default_receivers())
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(t.u.iter().flatten().all(|z| z.re.is_finite() && z.im.is_finite()));
    assert!(t.u.iter().all(|u| u[2].norm() > 0.0));
}

#[test]
fn bad_input_gets_clear_errors() {
    let s = site();
    let opts = GroundOptions::for_site(s.model().unwrap(), 12.5);
    let base = Section::from_site(s.model().unwrap(), opts.fill_depth_m).expect("section");
    let err =
        |sec: Section, o: GroundOptions| GroundModel::from_section(sec, o).map(|_| ()).unwrap_err();

    let mut sec = base.clone();
    sec.layers[1].medium.poisson_ratio = 0.5;
    let e = err(sec, opts);
    assert!(matches!(e, GroundError::BadMaterial { field: "poisson_ratio", .. }), "{e}");
    assert!(e.to_string().contains("layer 2 (silty clay)"), "{e}");

    let mut sec = base.clone();
    sec.layers[0].thickness_m = 0.0;
    assert!(matches!(err(sec, opts), GroundError::LayerThickness { layer: 1, .. }));

    let mut sec = base.clone();
    sec.tubes[0].x_m = -2.5;
    sec.tubes[1].x_m = 2.5;
    let e = err(sec, opts);
    assert!(matches!(e, GroundError::TubesOverlap { .. }), "{e}");

    let e = err(
        base.clone(),
        GroundOptions {
            element_size_m: Some(1.0),
            ..GroundOptions::for_site(s.model().unwrap(), 100.0)
        },
    );
    assert!(matches!(e, GroundError::MeshTooCoarse { .. }), "{e}");
    println!("{e}");

    let m = GroundModel::from_section(base, opts).expect("model");
    let e = m
        .solve(
            50.0,
            0.0,
            &[Load { x_m: 36.0, z_m: 0.0, direction: Direction::Z }],
            &[Receiver { x_m: -6.0, z_m: 17.0 }],
        )
        .unwrap_err();
    assert!(e.to_string().contains("inside tunnel 1"), "{e}");
    let e = m
        .solve(
            50.0,
            0.0,
            &[Load { x_m: 36.0, z_m: 0.0, direction: Direction::Z }],
            &[Receiver { x_m: 75.0, z_m: 0.0 }],
        )
        .unwrap_err();
    assert!(e.to_string().contains("PML"), "{e}");
    let e = m.solve(-1.0, 0.0, &[], &[]).unwrap_err();
    assert!(matches!(e, GroundError::BadPair { field: "omega", .. }), "{e}");
}

#[test]
fn lu_lblt_and_complex_ldlt_solvers_agree() {
    // Three independent factorisations of the same Z(ω, k_y): faer's complex LU with partial
    // pivoting, faer's real 2n Bunch–Kaufman LBLᵀ, and the project's complex-symmetric
    // supernodal LDLᵀ (the default), at 12.5 Hz (small supernodes) and 50 Hz (supernodes
    // wider than one dense block, so the blocked path runs).
    let s = site();
    for (f_max, solvers) in [
        (12.5, vec![SparseSolver::Lu, SparseSolver::SymmetricLblt, SparseSolver::ComplexLdlt]),
        (50.0, vec![SparseSolver::SymmetricLblt, SparseSolver::ComplexLdlt]),
    ] {
        let models: Vec<GroundModel> = solvers
            .iter()
            .map(|&solver| {
                let opts =
                    GroundOptions { solver, ..GroundOptions::for_site(s.model().unwrap(), f_max) };
                GroundModel::new(s.model().unwrap(), &opts).unwrap_or_else(|e| panic!("{e}"))
            })
            .collect();
        let p = models[0].support_point(1, -0.7).expect("support point");
        let loads: Vec<Load> =
            Direction::ALL.iter().map(|&d| Load { x_m: p[0], z_m: p[1], direction: d }).collect();
        let rec = default_receivers();
        let w = 2.0 * PI * f_max;
        let pairs = [(0.64 * w, 0.0), (0.96 * w, 0.2), (0.4 * w, -0.1), (0.8 * w, 0.8)];
        let reference = models[0].solve_grid(&pairs, &loads, &rec).expect("reference");
        for (m, solver) in models.iter().zip(&solvers).skip(1) {
            let t = m.solve_grid(&pairs, &loads, &rec).expect("solver");
            for (x, y) in reference.iter().zip(&t) {
                let e = rel_err(&y.u, &x.u);
                assert!(e < 1e-8, "{solver:?} at f_max {f_max}: ω {} k {}: {e}", x.omega, x.k_y);
            }
        }
    }
}

#[test]
fn liu_boundary_and_rayleigh_damping_options_run() {
    // The Liu viscous-spring box (no PML) on the half-space against the wavenumber-integral
    // reference: 7.6 % when measured (the PML model of the same mesh density: 3.7 %, mostly
    // discretisation), so the springs and dashpots reflect a few % of the surface wave.
    let omega = 2.0 * PI * 20.0;
    let opts = GroundOptions {
        boundary: BoundaryKind::LiuViscousSpring {
            alpha_normal: 1.33,
            alpha_tangential: 0.67,
            source: [0.0, 0.0],
        },
        ..halfspace_opts()
    };
    let m = GroundModel::from_section(Section::homogeneous(soil()), opts)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.mesh.elements.iter().filter(|e| e.pml).count(), 0);
    let rec = [Receiver { x_m: 8.0, z_m: 0.0 }, Receiver { x_m: 16.0, z_m: 0.0 }];
    let load = [Load { x_m: 0.0, z_m: 0.0, direction: Direction::Z }];
    let t = m.solve(omega, 0.0, &load, &rec).expect("liu");
    let an: Vec<[C64; 3]> = [8.0, 16.0]
        .iter()
        .map(|&x| halfspace_surface_25d(&soil(), omega, 0.0, x, 2, 40.0 * omega / 200.0, 400_000))
        .collect();
    let e = rel_err(&t.u, &an);
    println!("Liu boundary, half-space 20 Hz: max error {:.1} % (PML: 3.7 %)", 100.0 * e);
    assert!(e.is_finite() && e < 0.12, "{e}");
    // Rayleigh damping: ζ(20 Hz) = α/2ω + βω/2 = 0.0077 < 0.02: less attenuation at 16 m.
    let ray = GroundOptions {
        damping: Damping::Rayleigh { alpha_per_s: 0.373, beta_s: 9.454e-5 },
        ..opts
    };
    let m = GroundModel::from_section(Section::homogeneous(soil()), ray).expect("rayleigh");
    let r = m.solve(omega, 0.0, &load, &rec).expect("rayleigh");
    assert!(r.get(0, 1)[2].norm() > t.get(0, 1)[2].norm());
}

#[test]
fn mesh_is_valid_over_resolutions_and_geometries() {
    // build_mesh checks every Jacobian; it must succeed (or fail with a clear geometry error)
    // for a range of f_max, fill depths and tube spacings.
    let s = site();
    for f in [5.0, 10.0, 30.0, 70.0, 140.0] {
        for fill in [0.6, 1.0, 1.6] {
            for spacing in [8.0, 12.0, 20.0] {
                let opts = GroundOptions {
                    fill_depth_m: fill,
                    ..GroundOptions::for_site(s.model().unwrap(), f)
                };
                let mut sec = Section::from_site(s.model().unwrap(), fill).expect("section");
                sec.tubes[0].x_m = -spacing / 2.0;
                sec.tubes[1].x_m = spacing / 2.0;
                match build_mesh(&sec, &opts) {
                    Ok(m) => {
                        assert!(m
                            .elements
                            .iter()
                            .any(|e| m.material_names[e.material] == "track bed (invert fill)"));
                        if spacing == 12.0 && fill == 1.0 {
                            println!("f_max {f}: {} nodes", m.nodes.len());
                        }
                    }
                    Err(GroundError::Geometry(msg)) => {
                        println!("f {f}, fill {fill}, spacing {spacing}: {msg}")
                    }
                    Err(e) => panic!("f {f}, fill {fill}, spacing {spacing}: {e}"),
                }
            }
        }
    }
}

#[test]
fn mesh_cli_prints_counts_and_writes_svg() {
    let dir = tempfile::tempdir().expect("tempdir");
    let svg = dir.path().join("mesh.svg");
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_metrovib"))
        .args(["mesh", "--site"])
        .arg(root.join("calibration/tianjin-line3"))
        .args(["--f-max", "10", "--svg"])
        .arg(&svg)
        .output()
        .expect("run metrovib mesh");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("DOFs") && text.contains("track bed (invert fill)"), "{text}");
    let body = std::fs::read_to_string(&svg).expect("svg");
    assert!(body.starts_with("<svg") && body.matches("<path").count() > 500);
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_metrovib"))
        .args(["mesh", "--site"])
        .arg(root.join("calibration/tianjin-line3"))
        .args(["--f-max", "100", "--element-size", "1.0"])
        .output()
        .expect("run metrovib mesh");
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("cannot resolve 100 Hz"));
}
