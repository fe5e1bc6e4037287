//! The full chain: the support forces of the train–track model
//! (`model::passage`) carried through the 2.5D ground model (`model::ground`) to surface
//! receivers. Pure (no IO, no clock); the on-disk cache of the transfer table lives in
//! `app::transfer_cache`.
//!
//! * `table`: [`TransferTable`] (G(x_r; x_p, k_y, ω) samples per band) and its [`TableSpec`].
//! * `grid`: the (ω, k_y) grid rules (solve frequencies per band, k_max(ω), Δk_y(ω)).
//! * `build`: the table builder (adaptive k_y refinement, rayon over pairs via the ground
//!   model, progress callback).
//! * `synth`: k_y → Δy synthesis H(x_r, Δy; x_p, ω) (exact integral of the piecewise-linear
//!   k_y interpolant, cosine taper at k_max, even/odd symmetry).
//! * `pile_transmission`: a row-pile barrier's transmission applied to the waves crossing it
//!   ([`pile_transmission::BarrierFactors`], a documented 2D approximation).
//! * `couple`: [`predict_passage`], [`band_transfer_db`]: U_r(ω) = Σ_p H_p(ω)·F_p(ω).
//!
//! Conventions: the ground model's (x lateral from the line centreline, z depth down,
//! û(k_y) = ∫u e^{+ik_y y}dy); support forces push down on the invert (+z); outputs are
//! vertical **up** positive and lateral towards the receivers (+x) positive.
//!
//! # Coupling
//!
//! The support forces act at points fixed in the tunnel, so the receiver response is exactly
//! U_r(ω) = Σ_p H(x_r, −y_p; x_p, ω)·F_p(ω), summed over every spring (FST) or fastener (ordinary
//! track) in the ±50 m window. The 3D point-load transfer H = (1/2π)∫G(k_y)e^{−ik_yΔy}dk_y is
//! built from G at k_y ≥ 0 (G_zz and G_xz are even in k_y, G_yz is odd): G is interpolated
//! piecewise-linearly and each segment is integrated exactly against e^{−ik_yΔy} (a Filon rule).
//! A cosine taper runs from the last sample whose response is still ≥ 10 % of its peak up to
//! k_max. Each frequency bin uses H at the nearer of its band's two solve frequencies: the phase
//! of H turns by 2–4π between two solve frequencies of a top band (group delay ≈ 0.1–0.3 s), so
//! interpolating it would need phase unwrapping that the samples cannot support. Bins outside
//! the table's bands get H = 0. A = −ω²U and V = iωU, with time histories by inverse FFT over the
//! passage record (32 s). Band levels and RMS are record mean squares, the same basis as the
//! support-force levels; `band_transfer_db` (for calibration) is the receiver level minus the
//! total-force level of the same record.
//!
//! # Transfer table and k_y grid
//!
//! Every 1/3-octave band gets its own mesh, built for 1.25 × its upper edge (the convergence rule
//! of `model::ground`), with 2 solve frequencies per band (the geometric midpoints of the
//! half-bands). Unit vertical loads sit at every support position of both tubes (the rails at
//! ±0.7465 m and the FST springs at ±1.0 m, read from the site): 8 right-hand sides per
//! factorisation, so direct solves beat reciprocity (3 × 12 receivers). Receivers are on the
//! surface at 10–60 m every 5 m and at 36 m, with components x, y, z.
//!
//! The k_y grid (`grid`):
//!
//! * k_max(ω) = √(k_s² + κ²): every wave crosses the source layer (layer 2, c_s = 290 m/s) from
//!   the invert to its top, d = 16.7 m, and components with k_y > k_s decay there at least as
//!   exp(−√(k_y² − k_s²)·d); a 40 dB target gives κ = 0.276 rad/m, so k_max = 0.28 rad/m at 1 Hz
//!   and 1.18 rad/m at 56 Hz.
//! * No Rayleigh cap by default: a cap of 1.2·ω/c_R of layer 1 would cut the quasi-static tail
//!   below 5 Hz, which is still at e^{−1} there (`GridRules::rayleigh_cap` is the option).
//! * Δk_y = 2π/(W + R_a): sampling at Δk makes the synthesis periodic in Δy with period 2π/Δk;
//!   the supports lie within W = 50 m, and R_a is the distance at which a surface wave,
//!   √(r0/R)·exp(−ζk_sR), has dropped by 30 dB (≈ 2 km at 1 Hz, ≈ 90 m at 50 Hz).
//! * Adaptive refinement: start at 2Δk, always add the midpoints, then bisect once more every
//!   interval whose midpoint differs from linear interpolation by more than 5 % of the series'
//!   maximum. The samples are densest at the branch points and poles near ω/c.
//!
//! # Cache
//!
//! `calibration/<site>/transfer/ground_<lo>-<hi>hz_n<n>.bin` (written by `app::transfer_cache`)
//! holds a magic number, a format version and a 128-bit FNV-1a hash of every input that affects
//! G (the site's soil, tunnel and fe sections, the spec and grid rules, every band's
//! `GroundOptions`, the load points, the receivers and a table revision). A CRC-32 covers the
//! payload; G is stored as f32 (7 digits, far below the model's ≥ 1 % error); a `.json` sidecar
//! records the build statistics. `load` refuses a missing, truncated, corrupt (CRC, magic, sizes),
//! old or stale file and names the reason ("stale: built from inputs with hash …; rebuild the
//! cache with `metrovib transfer build`"); `load_or_build` (`predict ground --build`) prints the
//! same reason and rebuilds. Two caches are committed: 1–100 Hz (21 bands, 2 248 (ω, k_y) solves,
//! 5.2 MB; the default of `predict ground`) and 1–50 Hz (18 bands, 1 866 solves, 4.3 MB; the
//! calibration, the simulated recordings and most tests use it). Every band is built on its own
//! mesh, so the two agree exactly where they overlap (`predict ground --band-hi 50
//! --table-band-hi 100`: 0.00 dB difference). The committed files were built with the
//! `SymmetricLblt` solver; a rebuild with the default solver differs in 120 (1–100 Hz) and ≈ 100
//! (1–50 Hz) float32 values by one unit in the last place, and in the CRC.
//!
//! Build cost (release, `/usr/bin/time -v target/release/metrovib transfer build --site SITE
//! --band-hi 100` into a copy of the site without its `.bin` files, idle, default solver; hosts
//! as in `model::ground`):
//!
//! * 1–100 Hz, host B: 2 248 solves in **11 min 47 s wall** (707 s; 1 319 s user + 28 s system,
//!   190 % CPU), peak RSS 2.55 GB; per band 1–63 Hz 245 s, 80 Hz 196 s, 100 Hz 266 s (1.85 s per
//!   solve). Target ≤ 15 min.
//! * 1–100 Hz, host A: 4 min 18 s wall (469 s user + 30 s system), peak RSS 2.5 GB, 5.2 MB file.
//!   Per band: 1–8 Hz bands 5 427–10 791 DOFs, 80–184 solves, ≈ 1 s each (7–14 ms per solve);
//!   16 Hz 17 031 DOFs, 86, 2.2 s; 31.5 Hz 37 776, 88, 6.7 s; 50 Hz 73 281, 106, 17.4 s; 63 Hz
//!   107 328, 112, 32.2 s (0.29 s per solve); 80 Hz 158 685, 126, 66.3 s (0.53 s); 100 Hz
//!   235 443, 144, 101.9 s (0.71 s). The two top bands are 65 % of the build. The low bands need
//!   many solves because of the long alias distance, but their pairs are cheap.
//! * 1–50 Hz, host A: 1 866 solves in 58 s wall (107 s user + 4.5 s system), peak RSS 0.74 GB.
//! * Growth: the solves stay at 80–144 per band and the per-solve cost grows as DOFs^1.3 ≈
//!   f_max^2.2; one more band (to 125 Hz) would add ≈ 144 × 0.71 × 1.25^2.2 s ≈ 3 min (host A).
//!   Cheaper options: band-edge meshes (`--mesh-factor 1.0`, ×0.65 per pair, +0.6 dB error in a
//!   band's top third), `--n-omega 1`, or a Rayleigh cap in the low bands.
//!
//! # Validation (`tests/it/model_chain.rs`, `tests/it/model_chain_100hz.rs`, `tests/it/predict_ground.rs`)
//!
//! * Synthesis against the closed-form 3D full space: analytic 2.5D Green's function samples go
//!   through the builder's own grid rule and refinement, then the synthesis, against Stokes'
//!   harmonic point-load solution at Δy = 0–50 m (c_s = 200 m/s, ζ = 0.03): largest error
//!   **0.3 / 2.0 / 1.5 %** of max |G| for x / y / z at 20 Hz (37 samples), **0.5 / 1.6 / 1.4 %**
//!   at 5 Hz (tolerance 3 %). A taper over the top 20 % of the k range, reaching into the
//!   branch-point peak, gave 6 % (hence the 10 % rule); uniform sampling at Δk gave 4–5 % (hence
//!   the adaptive refinement).
//! * A single stationary unit support force reproduces H(Δy) to 1e-12 in every bin of its band
//!   and gives exactly 0 outside it; two supports superpose.
//! * Convergence: the 10 Hz band at 36 m for a CFST passage with Δk/2, 1.5·k_max and two bisection
//!   levels (97 solves instead of 43) changes by **0.01 dB** (33.75 → 33.76 dB; test < 0.5 dB).
//! * Golden: the CFST band levels at 36 m from the committed cache, default seed, one line per
//!   band, are pinned to ±0.05 dB, after checking the cache's hash against the current inputs.
//! * Cache: a soil change makes it stale; truncated, CRC-corrupt and garbage files are refused by
//!   `load` and rebuilt by `load_or_build`; bad input (a receiver or tube not in the table, a
//!   support without a load point, bad specs) is refused. `predict ground` writes
//!   `metrovib.predict-ground/1` and the report, and refuses `--receiver 37` and a missing cache.
//!
//! # Against the paper (§4.1, Fig. 10)
//!
//! `full_chain_reproduces_the_paper_comparison`: receiver at 36 m, default seed, 1 line per band,
//! levels in dB re 1e-6 m/s², IL = ordinary minus FST at the receiver and at the source (the
//! total support force):
//!
//! | band (Hz) | 5 | 6.3 | 8 | 10 | 12.5 | 16 | 20 | 25 | 31.5 | 40 | 50 |
//! |---|---|---|---|---|---|---|---|---|---|---|---|
//! | ordinary | 31.3 | 23.0 | 24.2 | 25.2 | 26.8 | 26.9 | 36.1 | 33.8 | 34.5 | 47.3 | 50.0 |
//! | CFST | 22.1 | 28.1 | 32.1 | 33.2 | 27.8 | 21.6 | 25.8 | 19.3 | 16.1 | 25.0 | 24.2 |
//! | SFST | 23.6 | 29.6 | 29.6 | 25.2 | 21.8 | 17.6 | 23.3 | 18.2 | 15.2 | 25.5 | 25.8 |
//! | IL CFST, receiver | 9.3 | −5.0 | −8.0 | −8.0 | −1.0 | 5.3 | 10.3 | 14.5 | 18.4 | 22.2 | 25.8 |
//! | IL CFST, source | 10.3 | −4.6 | −8.5 | −8.1 | 0.2 | 6.3 | 9.7 | 14.1 | 19.5 | 22.6 | 27.9 |
//! | IL SFST, receiver | 7.7 | −6.5 | −5.4 | 0.0 | 5.0 | 9.3 | 12.8 | 15.6 | 19.3 | 21.7 | 24.2 |
//! | IL SFST, source | 8.6 | −6.3 | −5.7 | 0.2 | 5.8 | 9.8 | 12.8 | 15.8 | 19.8 | 22.3 | 26.4 |
//!
//! * CFST amplifies the receiver level by **8.0 dB in the 10 Hz band** (f0 = 9.85 Hz); the paper
//!   gives ≈ 8 dB.
//! * The SFST peak moves down to the 6.3–8 Hz bands (+6.5 / +5.4 dB, f0 = 7.57 Hz on the edge
//!   between them); in the 10 Hz band the SFST is **8.0 dB below the CFST**, against the paper's
//!   5–8 dB.
//! * The reduction grows from 10 dB at 20 Hz to 26 dB at 50 Hz; the receiver IL follows the
//!   source IL within 2.1 dB, because the ground transfer is nearly the same for both tracks. The
//!   difference comes from the support geometry (springs at ±1.0 m every 1.2 m against fasteners
//!   at ±0.75 m every 0.6 m).
//!
//! 63–100 Hz (`full_chain_to_100_hz_reduces_most_in_the_top_bands`: the committed 1–100 Hz
//! cache, the reduced solver, the same seed and one line per band; its 1–50 Hz levels equal the
//! table above within 0.02 dB, and its CFST levels over all 21 bands are pinned to ±0.05 dB):
//!
//! | band (Hz) | 63 | 80 | 100 |
//! |---|---|---|---|
//! | ordinary | 56.6 | 45.7 | 35.7 |
//! | CFST | 26.7 | 20.3 | 8.0 |
//! | SFST | 29.8 | 21.5 | 9.2 |
//! | IL CFST, receiver / source | 29.8 / 31.9 | 25.4 / 24.7 | 27.7 / 28.4 |
//! | IL SFST, receiver / source | 26.8 / 27.4 | 24.2 / 25.6 | 26.5 / 28.0 |
//!
//! The reduction is largest here; the test asserts > 20 dB in each top band for both slabs, the
//! receiver within 3 dB of the source, and a peak above the 50 Hz value. The dip at 80 Hz is a
//! slab bending mode. The 2-line default of `predict ground` (another realisation) gives
//! 27.9 / 24.7 / 28.5 dB, and its 36 m levels differ from the 1-line table by up to ≈ 2 dB
//! (ordinary 34.5 against 36.1 dB at 20 Hz) while the CFST amplification and the insertion losses
//! keep their pattern (CFST IL −8.8 dB at 10 Hz and 26.0 dB at 50 Hz).
//!
//! **Why 25–30 dB and not the paper's "up to 40 dB".** The isolators' viscous damping (Table 3:
//! 0.03 MN·s/m per CFST isolator) carries the transmitted force above k/(2πc) =
//! 6.9e6/(2π·3e4) = 37 Hz, so the transmissibility falls at 20 dB/decade there instead of the
//! undamped 40 dB/decade. A single-degree-of-freedom estimate with f0 = 9.85 Hz gives 26 dB at
//! 63 Hz and 31 dB at 100 Hz with that damping and 40 dB at 100 Hz without it. With the CFST
//! isolator damping set to ≈ 0 (an in-memory site change in the same test) the IL at
//! 63/80/100 Hz becomes **35.2 / 32.8 / 36.8 dB**, close to the paper's 40 dB, but the 10 Hz
//! amplification becomes 26.5 dB instead of the paper's ≈ 8 dB, which the damped model reproduces
//! (8.0 dB). The paper's two statements are not consistent under a linear model with Table 3's
//! damping; this model keeps the damping.
//!
//! Absolute levels are record means over 32 s; over the ≈ 11 s of the paper's FE run they would
//! be ≈ 4.6 dB higher.
//!
//! # Cost and limits
//!
//! The default `metrovib predict ground --json out/ground.json --report out/ground.html` (three
//! scenarios, 1–100 Hz, 2 lines, the report) takes 9.6 s wall / 18 CPU-s in the dev build (peak
//! RSS 222 MB); the per-passage figures are in `model::passage::reduced`.
//!
//! Limits: the 2.5D ground is invariant along the track, so tunnel joints and discrete pile rows
//! cannot be represented in it (the pile scenarios use the 2D barrier model of `pile_transmission`); the
//! coupling assumes the track's support forces are not changed by the ground's compliance (the
//! invert is rigid in the track model, paper §2, one-way coupling); the quasi-static moving axle
//! load enters the 1–5 Hz bands.

pub mod build;
pub mod couple;
pub mod error;
pub mod grid;
pub mod pile_transmission;
pub mod synth;
pub mod table;

pub use build::{build_table, BuildProgress};
pub use couple::{
    band_transfer_db, predict_passage, predict_through, predict_with_passage, receiver_spectra,
    receiver_spectra_through, BandLevel, PathGainDb, ReceiverPrediction, ReceiverSpectra,
    ScenarioPrediction,
};
pub use error::ChainError;
pub use grid::{GridRules, KyGrid};
pub use table::{BandBlock, FrequencyBlock, LoadPoint, TableSpec, TransferTable};
