//! The 2.5D finite-element model of the track bed–tunnel–soil cross-section (paper §2.2, §3):
//! the geometry is invariant along the track (y), so the cross-section (x lateral,
//! z depth) is meshed with 8-node quads carrying three displacement components, and the
//! response is computed per along-track wavenumber k_y and angular frequency ω.
//!
//! Conventions (as everywhere in `model`): time factor e^{+iωt}; along-track transform
//! û(k_y) = ∫u(y)·e^{+ik_y y}dy, u(y) = (1/2π)∫û(k_y)·e^{−ik_y y}dk_y, so ∂/∂y → −ik_y and a
//! point load δ(y) has the flat spectrum 1. A unit load is 1 N at y = 0 (a 3D point force);
//! its transfer û(x, z; ω, k_y) is in m²/N, and u(y) = (1/2π)∫û dk_y in m/N. z is depth
//! (positive downward), x lateral from the line centreline.
//!
//! * `section`: the physical cross-section (layers, tubes, media) from a `model::site::ModelSite`.
//! * `options`: resolution, domain, PML or Liu boundary, damping model.
//! * `section_mesh`, `builder`, `ogrid`, `shape`: the body-fitted Q8 mesh.
//! * `element`, `pml`, `assembly`: 2.5D element matrices, PML stretching, the fixed sparse
//!   pattern and Z(ω, k_y) values.
//! * `factor`, `ldlt`: the sparse direct solvers (by default the project's complex-symmetric
//!   supernodal LDLᵀ of D·Z·D⁻¹ with a backward-error check; faer's LBLᵀ of its real
//!   equivalent and complex LU as options), symbolic once, numeric per pair.
//! * `locate`, `solve`: loads and receivers in the mesh, `GroundModel` (rayon over pairs,
//!   reciprocity).
//! * `analytic`, `bessel`: independent reference solutions for validation (full-space 2.5D
//!   Green's function, half-space wavenumber integral).
//!
//! # Geometry
//!
//! From `model::site::ModelSite`. The three Table 1 layers (3 / 20 m, then silt); the site's "layer 3
//! truncated at the model bottom" is read as silt continuing below the 40 m physical box into the
//! bottom PML, i.e. a half-space of silt below 23 m. Twin shield tubes: outer diameter 6 m, lining
//! 0.3 m, crown at 15 m (axis 18 m, the site's `buried_depth_to = "crown"` reading), at
//! ±`tube_spacing_m`/2 (±6 m). The invert fill / track bed is the circular segment below a
//! horizontal chord of the inner circle, **1.0 m deep at the tube centreline**
//! (`GroundOptions::fill_depth_m`; not in the paper). Its flat top (z = 19.7 m, 4.2 m wide) is
//! the support level (`GroundModel::support_point(tube, offset)`). Concrete gets the paper's
//! ζ = 0.03 as a hysteretic ratio, because the site gives it no damping.
//!
//! # Mesh
//!
//! 8-node serendipity quads, body-fitted and structured: a graded tensor block mesh with rows per
//! layer; a square block per tube (half-side R + 1.5 m) whose O-grid blends the block's perimeter
//! nodes into the lining circle; 2 element rings through the lining, and the fill as a Coons
//! patch between the inner arc and the chord (the two rays nearest the chord ends are moved onto
//! them, so the fill depth is exact); mid-side nodes on the arcs of the lining faces.
//!
//! Element size follows the shortest shear wavelength at f_max: h ≤ 2λ_s/8 (8 nodes per λ_s),
//! per layer. The slow top layer (Vs 130 m/s, against 290 m/s below) gets columns 3× finer than
//! the rest, joined by one row of conforming 3:1 transition templates (4 quads), instead of
//! forcing its spacing on the whole depth. At 100 Hz, h = 0.242 m in layer 1 and 0.725 m below.
//! Domain defaults: x from −30 to 70 m (the receivers are on the +x side), z from 0 to 40 m, plus
//! 8 PML element layers (5.8 m at the sides and 6.9 m at the bottom at 100 Hz). Every element has
//! its Jacobian checked at 7 points. Counts for the default site:
//!
//! | f_max | nodes | elements (PML) | DOFs | non-zeros of Z |
//! |---|---|---|---|---|
//! | 12.5 Hz | 3 767 | 1 180 | 11 301 | 0.51 M |
//! | 25 Hz | 6 101 | 1 936 (848) | 18 303 | 0.83 M |
//! | 50 Hz | 14 971 | 4 830 | 44 913 | 2.06 M |
//! | 100 Hz | 44 575 | 14 574 (2 568) | 133 725 | 6.20 M |
//!
//! # Elements, boundary, solvers
//!
//! Z(ω, k_y) = K0 + i·k_y·K1 + k_y²·K2 − ω²M; K1 is antisymmetric, so Z(k)ᵀ = Z(−k). Every block
//! is a combination of seven scalar 8×8 integrals per element, stored once (3.6 kB per element).
//! Damping is hysteretic by default (λ(1 + iη), μ(1 + iη), η = 2ζ); `Damping::Rayleigh` (the
//! paper's α = 0.373, β = 9.454e-5 via `GroundOptions::with_site_rayleigh`) gives
//! Z = K(1 + iωβ) + (iωα − ω²)M.
//!
//! The default absorbing boundary is a PML of complex coordinate stretching, s = 1 − iσ(ξ)/ω with
//! σ = σ0(ξ/L)², σ0 = 3·c_s·ln(1/R)/(2L) and R = 1e-3, at the sides and the bottom (and the top
//! for the full-space case). PML elements are re-integrated per ω (18 % of the elements at
//! 100 Hz). Liu's viscous-spring boundary is the alternative (`BoundaryKind::LiuViscousSpring`,
//! K = αG/R, C = ρc_p / ρc_s, lumped on the edge nodes of the box).
//!
//! The symbolic analysis runs once per model; each (ω, k_y) pair gets one numeric factorisation
//! with several right-hand sides. `solve_grid` runs the pairs in parallel with rayon, faer
//! sequential inside. With D = diag(1, i, 1) per node, D·Z·D⁻¹ = B + iC is complex symmetric:
//!
//! * `SparseSolver::ComplexLdlt` (default, `ldlt.rs`): a complex-symmetric supernodal LDLᵀ of
//!   D·Z·D⁻¹ without pivoting. faer's sparse Cholesky family is Hermitian only, so the module
//!   takes faer's symbolic analysis (AMD ordering, supernodes, row patterns) and does the numeric
//!   work itself: left-looking supernodal updates (the CHOLMOD scheme, dense GEMMs through faer)
//!   and a blocked dense LDLᵀ per supernode (48-column panels). Its buffers are pooled and reused
//!   by the next pair. Every solve is checked: the normwise backward error
//!   ‖b − Zx‖∞ / (‖Z‖∞‖x‖∞ + ‖b‖∞) against the original Z; a solve above 1e-12 is refined (up to
//!   3 steps), one that stays above 1e-9 is an error; a zero pivot is an error naming the column.
//!   Measured on the site's matrices: 0.5e-16 to 2.3e-16 without refinement, at 234k DOFs.
//! * `SparseSolver::SymmetricLblt`: the equivalent real system `[[B, C], [C, −B]]` is symmetric
//!   indefinite; faer factorises it by supernodal Bunch–Kaufman LBLᵀ with an AMD ordering. Twice
//!   the flops and memory of the complex factor; kept as the pivoting cross-check.
//! * `SparseSolver::Lu`: faer's complex LU with partial pivoting. Its COLAMD-ordered AᵀA
//!   structure bound fills heavily (9.6 GB peak RSS for two concurrent factorisations at 134k
//!   DOFs).
//!
//! The three agree to 1e-8 (`lu_lblt_and_complex_ldlt_solvers_agree`, at 12.5 Hz and at 50 Hz,
//! where supernodes span several dense panels; measured 3e-13 to 1e-12 at 50–100 Hz). The solver
//! is not part of the transfer cache's input hash, since it does not change the values: a
//! 1–100 Hz cache built with `ComplexLdlt` differs from one built with `SymmetricLblt` in 120 of
//! 1.3 M float32 values, by one unit in the last place (and in its CRC). A nested-dissection
//! ordering by BFS level-set separators took 21.3 s per 100 Hz pair against 4.45 s with AMD.
//!
//! Loads are unit point forces (1 N at y = 0) distributed with the shape functions of the element
//! that contains them; receivers are interpolated the same way.
//!
//! Reciprocity: from Z(k)ᵀ = Z(−k) and P·Z(k)·P = Z(−k) (P flips u_y),
//! **G_ij(B ← A; k_y) = s_i·s_j·G_ji(A ← B; k_y)** with s = (1, −1, 1): swapping source and
//! receiver keeps k_y and flips the sign when exactly one of the two directions is y.
//! `solve_grid_reciprocal` puts 3 unit loads at each receiver instead of one per support, and is
//! cheaper when 3 × receivers < loads.
//!
//! # Validation (`tests/it/model_ground.rs`)
//!
//! * Full space: the FE response to a 2.5D point load against the analytical Green's function of
//!   Tadeu & Kausel (2000) (Hankel functions of √(k_α² − k_y²)·r with complex wavenumbers,
//!   `analytic::fullspace_green`, the Hankel functions tested against tables). c_s = 200 m/s,
//!   ν = 0.3, ζ = 0.02, 25 Hz, 10 nodes per λ_s, 3 × 3 components at 4 receivers 5–12 m from the
//!   load: largest error **1.4 %, 1.2 %, 0.5 %, 1.3 %** of max |G| at k_y/k_s = 0, 0.5, 0.95,
//!   1.2 (tolerance 3 %). At k_y = 1.5 k_s the evanescent decay length (1.1 m) is below the
//!   element size and the error reaches 11 %: the mesh resolves k_y up to about 1.2 ω/c_s.
//! * Half-space: surface response to a surface point load against an independent
//!   semi-analytical solution (`analytic::halfspace_surface_25d`: one P and two S partial waves
//!   per (k_x, k_y) meeting the surface traction, the k_x integral numerically). At 20 Hz,
//!   receivers 8 and 16 m: **3.7 %, 3.0 %, 1.6 %** at k_y/k_s = 0, 0.4, 1.2 with 12 nodes per λ
//!   (tolerance 4 %). The error is Rayleigh-wave dispersion: 5.2 % with 10 nodes per λ and 1.5 %
//!   with 16.
//! * PML reflection: the same half-space with the PML at 20 m and at 60 m from the source differs
//!   at the receivers by **−46 to −48 dB** re max |u| (test < −30 dB).
//! * Liu boundary and Rayleigh option: the Liu box gives 7.6 % error on the same half-space
//!   (against 3.7 % with the PML; test < 12 %). Rayleigh damping (ζ(20 Hz) = 0.0077) leaves more
//!   amplitude at 16 m than ζ = 0.02 hysteretic.
//! * Reciprocity holds to 1e-8 between a support point and the 36 m receiver at k_y = 0, 0.3 and
//!   −0.45, and `solve_grid_reciprocal` equals `solve_grid`.
//! * Mesh convergence: the default site meshed for f_max = 25 Hz with 8 and with 12 nodes per λ;
//!   band averages of |u_z|² at 36 m (5 frequencies × 3 k_y) differ by **0.02 dB (12.5 Hz band)
//!   and 0.17 dB (16 Hz band)**, and by **0.58 dB** in the 20 Hz band, whose upper edge is
//!   0.9 f_max. So the < 0.5 dB rule needs each band's mesh built for f_max ≥ 1.25 × its upper
//!   edge (`CONVERGED_MESH_FACTOR`, `GroundOptions::for_band`).
//! * The default site builds at 100 Hz, every element is within λ_s/4 of its medium, the support
//!   point lies in the fill, and a solve is finite. Clear errors for ν ≥ 0.5 (naming the layer),
//!   a zero-thickness layer, overlapping tubes, a forced element size too coarse for f_max, a
//!   receiver inside a tunnel or in the PML, and ω ≤ 0.
//!
//! # Benchmark
//!
//! `cargo bench --bench ground`, release, idle. One pair = numeric factorisation + 4 support
//! loads × 12 default receivers, timed after a warm-up pair; "2 par" = 4 pairs on the 2-core
//! rayon pool, wall time per pair (the transfer builder's situation). 140.25 Hz is the mesh of the
//! 100 Hz band (1.25 × its 112 Hz upper edge). The project's VM is not always the same hardware:
//! host A did not have its CPU model recorded; host B is an AMD EPYC of family 23 (Zen/Zen 2) at
//! 2.25 GHz with AVX2 and FMA but no AVX-512. "One factor" is the numeric factor's storage
//! (`GroundModel::factor_bytes`); each pair in flight needs one, plus the update buffers. The
//! peak RSS is the process high-water mark, cumulative down the table.
//!
//! | solver | f_max | DOFs | build, A / B | 1 pair, A / B | 2 par, A / B | one factor | peak RSS |
//! |---|---|---|---|---|---|---|---|
//! | LU | 25 Hz | 18 303 | 0.04 / 0.09 s | 0.25 / 0.58 s | 0.13 / 0.31 s | – | 0.69 GB |
//! | LU | 50 Hz | 44 913 | 0.12 / 0.24 s | 0.97 / 2.07 s | 0.46 / 1.11 s | – | 2.2 GB |
//! | LBLᵀ | 50 Hz | 44 913 | 0.24 / 0.35 s | 0.49 / 1.04 s | 0.24 / 0.45 s | 197 MB | – |
//! | LBLᵀ | 100 Hz | 133 725 | 0.77 / 1.13 s | 1.72 / 3.53 s | 1.12 / 1.97 s | 658 MB | 3.3 GB |
//! | LDLᵀ | 12.5 Hz | 11 301 | 0.02 s (A) | 0.02 s (A) | 0.01 s (A) | 17 MB | – |
//! | LDLᵀ | 25 Hz | 18 303 | 0.03 s (A) | 0.04 s (A) | 0.02 s (A) | 29 MB | – |
//! | LDLᵀ | 50 Hz | 44 913 | 0.11 / 0.20 s | 0.17 / 0.40 s | 0.10 / 0.21 s | 100 MB | – |
//! | LDLᵀ | 100 Hz | 133 725 | 0.42 / 0.71 s | 0.63 / 1.61 s | 0.36 / 0.86 s | 330 MB | – |
//! | LDLᵀ | 140.25 Hz | 235 443 | 0.74 / 1.28 s | 1.30 / 3.27 s | 0.75 / 2.00 s | 620 MB | – |
//!
//! Criterion at 100 Hz, default solver: host A build 0.43 s (0.41–0.44), one pair 0.66 s
//! (0.65–0.67); host B build 0.72 s (0.71–0.73), one pair 1.51 s (1.50–1.53). Host B is 1.8–2.7×
//! slower per pair (even the scalar mesh and assembly code is 1.7× slower; the dense kernels lose
//! more without 512-bit SIMD). The LDLᵀ's gain over the LBLᵀ at 100 Hz is 2.2–2.3× on host B
//! (2.7–3.1× on host A; 2.9× / 2.4× at 50 Hz). On one core, a profile at 234k DOFs splits a pair
//! into 1.24 s of factorisation, 0.22 s of triangular solves (8 right-hand sides), 0.16 s of
//! backward-error check and 0.14 s of assembly. The per-pair cost (2 par) grows as
//! f_max^2.2–2.5, or DOFs^1.3–1.5, between the 100 Hz and 140 Hz meshes (DOFs grow as f_max², the
//! factor's storage as DOFs^1.1). The whole transfer cache is timed in `model::chain`.
//!
//! 3D comparison: the paper's 103k linear tetrahedra are ≈ 55–60k DOFs; with faer's LU (47k DOFs
//! in 80–100 s per frequency on a 2-core VM, ground-and-piles §6.1) one 3D frequency costs
//! 2–3 min, and its resolution is only adequate to ≈ 35–55 Hz in the fill. A 2.5D spectrum needs
//! ≈ 10² k_y per ω, and the whole 1–100 Hz cache (2 248 pairs, 21 bands) costs about two 3D
//! frequencies; a 3D model at 100 Hz (h ≈ 0.15 m in the fill) would have millions of DOFs.
//!
//! # Limits
//!
//! A 2.5D model is invariant along the track, so it cannot represent discrete pile rows (they
//! need the 3D model, or a periodic 2.5D Floquet FE), tunnel joints or finite track sections. The
//! PML needs ω > 0; evanescent components with k_y ≫ ω/c_s are not absorbed better than by their
//! own decay (harmless at 36 m). Q8 elements lose accuracy on the strongly distorted corner
//! elements of the fill, which is stiff concrete (λ_s ≈ 25 m at 100 Hz), so this is harmless.
//! Tubes must share depth and radius and sit inside one layer; the O-grid block may not cross an
//! interface.

pub mod analytic;
mod assembly;
pub mod bessel;
mod builder;
pub mod element;
pub mod error;
pub mod factor;
mod ldlt;
pub mod locate;
mod ogrid;
pub mod options;
pub mod pml;
pub mod section;
pub mod section_mesh;
pub mod shape;
pub mod solve;
pub mod solver_error;

pub use error::GroundError;
pub use factor::SparseSolver;
pub use options::{
    BoundaryKind, Damping, GroundOptions, PmlOptions, PmlSpeed, CONVERGED_MESH_FACTOR,
};
pub use section::{Layer, Medium, Section, Tube};
pub use section_mesh::{build_mesh, DomainBox, Element, Mesh};
pub use solve::{default_receivers, Direction, GroundModel, Load, Receiver, Transfer};
