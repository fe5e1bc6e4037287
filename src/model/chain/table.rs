//! The transfer table: samples of the 2.5D ground transfer G(x_r; x_p, k_y, ω) (m²/N, the
//! ground model's transformed displacement for a unit vertical point load, z down) from the
//! support load points of every tube to the surface receivers, per 1/3-octave band on that
//! band's own mesh, at `n_omega` solve frequencies per band and k_y ≥ 0 (G_zz, G_xz even in
//! k_y, G_yz odd). Also the specification that produced it and the hash of every input
//! ([`input_hash`]), so a cache of it can be checked against the current site.

use super::grid::GridRules;
use super::ChainError;
use crate::model::ground::{GroundOptions, Section, SparseSolver};
use crate::model::site::ModelSite;
use crate::model::C64;

/// Version of the table's content rules (grid rules, load layout, ground-model revision):
/// part of the input hash, bump it when the builder changes what it computes.
pub const TABLE_REVISION: u32 = 1;

/// What to build.
#[derive(Debug, Clone, PartialEq)]
pub struct TableSpec {
    /// Nominal band range, Hz (e.g. 1 and 100).
    pub band_lo_hz: f64,
    pub band_hi_hz: f64,
    /// Solve frequencies per band (geometric midpoints of `n_omega` equal sub-bands).
    pub n_omega: usize,
    /// Each band's mesh resolves f_max = this × the band's upper edge
    /// ([`crate::model::ground::CONVERGED_MESH_FACTOR`] by default; 1.0 = band-edge meshes).
    pub mesh_factor: f64,
    /// Surface receivers, lateral from the line centreline, m.
    pub receivers_x_m: Vec<f64>,
    /// The k_y grid rules.
    pub rules: GridRules,
}

impl TableSpec {
    /// The default: the given band range, 2 solve frequencies per band, converged meshes,
    /// the default receivers (10–60 m every 5 m and 36 m).
    pub fn new(band_lo_hz: f64, band_hi_hz: f64) -> TableSpec {
        TableSpec {
            band_lo_hz,
            band_hi_hz,
            n_omega: 2,
            mesh_factor: crate::model::ground::CONVERGED_MESH_FACTOR,
            receivers_x_m: crate::model::ground::default_receivers()
                .iter()
                .map(|r| r.x_m)
                .collect(),
            rules: GridRules::default(),
        }
    }

    /// Band numbers (n_lo, n_hi) of the range.
    pub fn band_numbers(&self) -> Result<(i32, i32), ChainError> {
        crate::dsp::octave::band_range(self.band_lo_hz, self.band_hi_hz)
            .filter(|(a, b)| a <= b)
            .ok_or_else(|| ChainError::BadSpec {
                field: "band range",
                value: format!("{}–{} Hz", self.band_lo_hz, self.band_hi_hz),
                expected: "nominal 1/3-octave bands, low ≤ high".into(),
            })
    }

    /// The ground options of band `n`'s mesh.
    pub fn band_options(&self, site: &ModelSite, n: i32) -> GroundOptions {
        let b = crate::dsp::octave::Band::new(n);
        GroundOptions::for_site(site, self.mesh_factor * b.upper_hz)
    }

    /// Checks the values.
    pub fn validate(&self) -> Result<(), ChainError> {
        self.band_numbers()?;
        let bad = |field: &'static str, value: String, expected: &str| {
            Err(ChainError::BadSpec { field, value, expected: expected.into() })
        };
        if self.n_omega == 0 || self.n_omega > 16 {
            return bad("n_omega", self.n_omega.to_string(), "1..=16");
        }
        if !(self.mesh_factor >= 0.5 && self.mesh_factor <= 4.0) {
            return bad("mesh_factor", self.mesh_factor.to_string(), "in [0.5, 4]");
        }
        if self.receivers_x_m.is_empty() || self.receivers_x_m.iter().any(|x| !x.is_finite()) {
            return bad("receivers_x_m", format!("{:?}", self.receivers_x_m), "finite, ≥ 1");
        }
        self.rules.validate()
    }

    /// A file-name stem, e.g. `ground_1-100hz_n2`.
    pub fn file_stem(&self) -> String {
        let f = |x: f64| format!("{x}").replace('.', "p");
        format!("ground_{}-{}hz_n{}", f(self.band_lo_hz), f(self.band_hi_hz), self.n_omega)
    }
}

/// One unit vertical load point on a tube's support level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadPoint {
    /// Tube index in the ground section (sorted by x).
    pub tube: usize,
    /// Lateral offset from the tube axis (= track centre), m.
    pub offset_m: f64,
    /// Position in the cross-section, m (x lateral, z depth).
    pub x_m: f64,
    pub z_m: f64,
}

/// One solve frequency: the k_y samples and G at each.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyBlock {
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// The k_max of the rule (the taper ends there), rad/m.
    pub k_max: f64,
    /// Sorted k_y samples from 0 to k_max, rad/m (non-uniform after adaptive refinement).
    pub k_y: Vec<f64>,
    /// g[(k·n_loads + load)·n_receivers + receiver] = [G_x, G_y, G_z], m²/N.
    pub g: Vec<[C64; 3]>,
}

/// One band: its mesh and solve frequencies.
#[derive(Debug, Clone, PartialEq)]
pub struct BandBlock {
    /// Band number n (f_m = 10^{n/10} Hz).
    pub band_n: i32,
    /// The mesh's f_max, Hz, and its DOFs.
    pub mesh_f_max_hz: f64,
    pub n_dofs: usize,
    pub freqs: Vec<FrequencyBlock>,
}

/// The table.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferTable {
    pub spec: TableSpec,
    /// Lateral positions of the section's tube axes (sorted), m.
    pub tube_x_m: Vec<f64>,
    pub loads: Vec<LoadPoint>,
    pub bands: Vec<BandBlock>,
    /// Hash of every input (see [`input_hash`]).
    pub hash: String,
}

impl TransferTable {
    /// Surface receivers, lateral from the line centreline, m.
    pub fn receivers_x_m(&self) -> &[f64] {
        &self.spec.receivers_x_m
    }
    /// Nominal band range covered, Hz.
    pub fn band_range(&self) -> (f64, f64) {
        (self.spec.band_lo_hz, self.spec.band_hi_hz)
    }
    /// Hash of every input that produced it.
    pub fn input_hash(&self) -> &str {
        &self.hash
    }
    /// Number of (ω, k_y) solves stored.
    pub fn n_pairs(&self) -> usize {
        self.bands.iter().flat_map(|b| &b.freqs).map(|f| f.k_y.len()).sum()
    }
    /// The index of the receiver at `x_m` (within 1 mm).
    pub fn receiver_index(&self, x_m: f64) -> Option<usize> {
        self.spec.receivers_x_m.iter().position(|x| (x - x_m).abs() < 1e-3)
    }

    /// Structural consistency (sizes, sorted grids, finite values).
    pub fn check(&self) -> Result<(), ChainError> {
        let nl = self.loads.len();
        let nr = self.spec.receivers_x_m.len();
        let (n_lo, n_hi) = self.spec.band_numbers()?;
        if self.bands.len() != (n_hi - n_lo + 1) as usize {
            return Err(ChainError::BadTable(format!(
                "{} bands for the range {}–{} Hz",
                self.bands.len(),
                self.spec.band_lo_hz,
                self.spec.band_hi_hz
            )));
        }
        for (i, b) in self.bands.iter().enumerate() {
            if b.band_n != n_lo + i as i32 || b.freqs.len() != self.spec.n_omega {
                return Err(ChainError::BadTable(format!("band {} malformed", b.band_n)));
            }
            for f in &b.freqs {
                let sorted = f.k_y.windows(2).all(|w| w[1] > w[0]);
                if f.k_y.len() < 2 || !sorted || f.g.len() != f.k_y.len() * nl * nr {
                    return Err(ChainError::BadTable(format!(
                        "band {} ω = {}: {} k_y samples, {} values",
                        b.band_n,
                        f.omega,
                        f.k_y.len(),
                        f.g.len()
                    )));
                }
                if f.g.iter().flatten().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
                    return Err(ChainError::BadTable(format!("band {}: non-finite G", b.band_n)));
                }
            }
        }
        Ok(())
    }
}

/// The lateral offsets (from the track centre) of every support the site's track variants
/// have: ± the rail (fastener) half spacing and ± each FST's isolator offset, sorted, distinct.
pub fn load_offsets(site: &ModelSite) -> Vec<f64> {
    let mut v = vec![site.track.contact_half_spacing_m];
    for f in &site.fst {
        v.push(f.isolator_lateral_offset_m);
    }
    let mut out: Vec<f64> = v.iter().flat_map(|x| [-x.abs(), x.abs()]).collect();
    out.sort_by(f64::total_cmp);
    out.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    out
}

/// The canonical description of every input that affects G (the ground-relevant site
/// sections, the spec, each band's ground options, the load points, the revision).
pub fn hash_input(site: &ModelSite, spec: &TableSpec, loads: &[LoadPoint]) -> String {
    let mut s = format!(
        "metrovib transfer table rev {TABLE_REVISION}\nsoil {:?}\ntunnel {:?}\nfe {:?}\nspec {:?}\nloads {:?}\n",
        site.soil, site.tunnel, site.fe, spec, loads
    );
    if let Ok((a, b)) = spec.band_numbers() {
        for n in a..=b {
            // The sparse solver is not an input of the values: all three solve the same
            // system (they agree to 1e-12, `tests/it/model_ground.rs`), so the hash names one
            // canonical solver, the one the committed tables were built with.
            let opts =
                GroundOptions { solver: SparseSolver::SymmetricLblt, ..spec.band_options(site, n) };
            s.push_str(&format!("band {n} {opts:?}\n"));
        }
    }
    s
}

/// 128-bit FNV-1a (two 64-bit lanes with different offset bases) of `text`, as 32 hex digits.
/// An invalidation hash, not a cryptographic one.
pub fn fnv128_hex(text: &str) -> String {
    const P: u64 = 0x0000_0100_0000_01b3;
    let (mut a, mut b) = (0xcbf2_9ce4_8422_2325_u64, 0x6c62_272e_07bb_0142_u64);
    for &byte in text.as_bytes() {
        a = (a ^ byte as u64).wrapping_mul(P);
        b = (b ^ (byte as u64).rotate_left(3)).wrapping_mul(P);
    }
    format!("{a:016x}{b:016x}")
}

/// The input hash of a table built from `site` with `spec`.
pub fn input_hash(site: &ModelSite, spec: &TableSpec) -> Result<String, ChainError> {
    let loads = load_points(site, spec)?;
    Ok(fnv128_hex(&hash_input(site, spec, &loads)))
}

/// The unit-load points: every tube × every [`load_offsets`] offset, on the support level (the
/// flat top of the invert fill), in tube-then-offset order.
pub fn load_points(site: &ModelSite, spec: &TableSpec) -> Result<Vec<LoadPoint>, ChainError> {
    let (n_lo, _) = spec.band_numbers()?;
    let fill = spec.band_options(site, n_lo).fill_depth_m;
    let section = Section::from_site(site, fill)?;
    let mut out = Vec::new();
    for (ti, t) in section.tubes.iter().enumerate() {
        for off in load_offsets(site) {
            if off.abs() > t.support_half_width_m() {
                return Err(ChainError::BadSpec {
                    field: "support lateral offset",
                    value: format!("{off} m"),
                    expected: format!(
                        "within the fill's flat top, |offset| ≤ {:.3} m",
                        t.support_half_width_m()
                    ),
                });
            }
            out.push(LoadPoint {
                tube: ti,
                offset_m: off,
                x_m: t.x_m + off,
                z_m: t.support_depth_m(),
            });
        }
    }
    Ok(out)
}
