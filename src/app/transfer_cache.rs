//! The on-disk cache of the ground transfer table (`model::chain::TransferTable`):
//! `<site dir>/transfer/<spec stem>.bin`, a versioned little-endian binary file, plus a
//! `<stem>.json` sidecar with the build statistics (wall time, pairs, DOFs per band, peak RSS).
//!
//! Layout: magic `MVGTRANS`, u32 format version, u32 length + the input hash (ASCII hex),
//! u64 payload length, u32 CRC-32 of the payload, then the payload: tube axes (f64), load
//! points (u32 tube, f64 offset, x, z), receivers (f64), bands (i32 n, f64 mesh f_max, u64
//! DOFs, per solve frequency f64 ω, f64 k_max, u32 n_k, f64 k_y\[n_k\], then G as **f32**
//! (re, im) pairs: [k][load][receiver][x, y, z]). f32 keeps 7 significant digits, far below the
//! model's own error (≥ 1 % against the analytical cases), and halves the file.
//!
//! A missing, truncated, corrupt (CRC, magic, inconsistent sizes), old-format or stale
//! (input hash ≠ the current inputs') file is rebuilt by [`load_or_build`] with a message
//! naming the reason; [`load`] refuses it instead.

use crate::config::Site;
use crate::model::chain::table::{input_hash, LoadPoint, TableSpec, TransferTable};
use crate::model::chain::{build_table, BandBlock, BuildProgress, FrequencyBlock};
use crate::model::C64;
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;

const MAGIC: &[u8; 8] = b"MVGTRANS";
/// Bump on any change of the byte layout.
pub const FORMAT_VERSION: u32 = 1;

/// The cache path of `spec` under a site directory.
pub fn cache_path(site_dir: &Path, spec: &TableSpec) -> PathBuf {
    site_dir.join("transfer").join(format!("{}.bin", spec.file_stem()))
}

/// Serialises a table.
pub fn encode(t: &TransferTable) -> Vec<u8> {
    let mut p = Vec::new();
    let u32_ = |p: &mut Vec<u8>, v: usize| p.extend_from_slice(&(v as u32).to_le_bytes());
    let f64_ = |p: &mut Vec<u8>, v: f64| p.extend_from_slice(&v.to_le_bytes());
    u32_(&mut p, t.tube_x_m.len());
    for &x in &t.tube_x_m {
        f64_(&mut p, x);
    }
    u32_(&mut p, t.loads.len());
    for l in &t.loads {
        u32_(&mut p, l.tube);
        f64_(&mut p, l.offset_m);
        f64_(&mut p, l.x_m);
        f64_(&mut p, l.z_m);
    }
    u32_(&mut p, t.spec.receivers_x_m.len());
    for &x in &t.spec.receivers_x_m {
        f64_(&mut p, x);
    }
    u32_(&mut p, t.bands.len());
    for b in &t.bands {
        p.extend_from_slice(&b.band_n.to_le_bytes());
        f64_(&mut p, b.mesh_f_max_hz);
        p.extend_from_slice(&(b.n_dofs as u64).to_le_bytes());
        u32_(&mut p, b.freqs.len());
        for f in &b.freqs {
            f64_(&mut p, f.omega);
            f64_(&mut p, f.k_max);
            u32_(&mut p, f.k_y.len());
            for &k in &f.k_y {
                f64_(&mut p, k);
            }
            for g in &f.g {
                for z in g {
                    p.extend_from_slice(&(z.re as f32).to_le_bytes());
                    p.extend_from_slice(&(z.im as f32).to_le_bytes());
                }
            }
        }
    }
    let mut out = Vec::with_capacity(p.len() + 64);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(t.hash.len() as u32).to_le_bytes());
    out.extend_from_slice(t.hash.as_bytes());
    out.extend_from_slice(&(p.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(&p).to_le_bytes());
    out.extend_from_slice(&p);
    out
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end =
            self.at.checked_add(n).filter(|&e| e <= self.b.len()).ok_or_else(|| {
                format!("truncated (needs {} more bytes at offset {})", n, self.at)
            })?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u32(&mut self) -> Result<u32, String> {
        let s = self.take(4)?;
        Ok(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
    }
    fn i32(&mut self) -> Result<i32, String> {
        Ok(self.u32()? as i32)
    }
    fn u64(&mut self) -> Result<u64, String> {
        let s = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(s);
        Ok(u64::from_le_bytes(a))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn f32(&mut self) -> Result<f32, String> {
        Ok(f32::from_bits(self.u32()?))
    }
    /// A count, bounded so a corrupt value cannot allocate without end.
    fn count(&mut self, what: &str, max: usize) -> Result<usize, String> {
        let n = self.u32()? as usize;
        if n > max {
            return Err(format!("corrupt: {what} count {n} > {max}"));
        }
        Ok(n)
    }
}

/// The header's input hash and the decoded table, or the reason the bytes are unusable.
pub fn decode(bytes: &[u8], spec: &TableSpec) -> Result<TransferTable, String> {
    let mut r = Reader { b: bytes, at: 0 };
    if r.take(8).map_err(|_| "truncated header".to_string())? != MAGIC {
        return Err("not a transfer cache (bad magic)".into());
    }
    let v = r.u32()?;
    if v != FORMAT_VERSION {
        return Err(format!("format version {v}, this build reads {FORMAT_VERSION}"));
    }
    let hl = r.count("hash length", 256)?;
    let hash = String::from_utf8(r.take(hl)?.to_vec()).map_err(|_| "corrupt hash".to_string())?;
    let plen = r.u64()? as usize;
    let crc = r.u32()?;
    let payload = r.take(plen)?;
    if r.at != bytes.len() {
        return Err(format!("corrupt: {} trailing bytes", bytes.len() - r.at));
    }
    if crc32fast::hash(payload) != crc {
        return Err("corrupt (CRC-32 mismatch)".into());
    }
    let mut r = Reader { b: payload, at: 0 };
    let nt = r.count("tube", 16)?;
    let tube_x_m = (0..nt).map(|_| r.f64()).collect::<Result<Vec<_>, _>>()?;
    let nl = r.count("load", 1024)?;
    let mut loads = Vec::with_capacity(nl);
    for _ in 0..nl {
        loads.push(LoadPoint {
            tube: r.u32()? as usize,
            offset_m: r.f64()?,
            x_m: r.f64()?,
            z_m: r.f64()?,
        });
    }
    let nr = r.count("receiver", 4096)?;
    let recs = (0..nr).map(|_| r.f64()).collect::<Result<Vec<_>, _>>()?;
    if recs != spec.receivers_x_m {
        return Err(format!(
            "receivers {recs:?} differ from the requested {:?}",
            spec.receivers_x_m
        ));
    }
    let nb = r.count("band", 200)?;
    let mut bands = Vec::with_capacity(nb);
    for _ in 0..nb {
        let band_n = r.i32()?;
        let mesh_f_max_hz = r.f64()?;
        let n_dofs = r.u64()? as usize;
        let nf = r.count("frequency", 64)?;
        let mut freqs = Vec::with_capacity(nf);
        for _ in 0..nf {
            let omega = r.f64()?;
            let k_max = r.f64()?;
            let nk = r.count("k_y", 1 << 16)?;
            let k_y = (0..nk).map(|_| r.f64()).collect::<Result<Vec<_>, _>>()?;
            let ng = nk * nl * nr;
            if ng * 24 > payload.len() {
                return Err("truncated (G block larger than the file)".into());
            }
            let mut g = Vec::with_capacity(ng);
            for _ in 0..ng {
                let mut v = [C64::new(0.0, 0.0); 3];
                for z in &mut v {
                    *z = C64::new(r.f32()? as f64, r.f32()? as f64);
                }
                g.push(v);
            }
            freqs.push(FrequencyBlock { omega, k_max, k_y, g });
        }
        bands.push(BandBlock { band_n, mesh_f_max_hz, n_dofs, freqs });
    }
    if r.at != payload.len() {
        return Err(format!("corrupt: {} unread payload bytes", payload.len() - r.at));
    }
    let t = TransferTable { spec: spec.clone(), tube_x_m, loads, bands, hash };
    t.check().map_err(|e| format!("inconsistent: {e}"))?;
    Ok(t)
}

/// Why a cache at `path` cannot be used for (`site`, `spec`), or the table.
fn try_load(path: &Path, site: &Site, spec: &TableSpec) -> Result<TransferTable, String> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err("missing".into()),
        Err(e) => return Err(format!("unreadable: {e}")),
    };
    let want = input_hash(site.model().map_err(|e| e.to_string())?, spec)
        .map_err(|e| format!("inputs: {e}"))?;
    let t = decode(&bytes, spec)?;
    if t.hash != want {
        return Err(format!(
            "stale: built from inputs with hash {}, the current inputs hash to {want} \
             (site ground/tunnel/fe sections, grid spec, receivers or code revision changed)",
            t.hash
        ));
    }
    Ok(t)
}

/// The site directory of a site path (a directory or its site.toml).
pub fn site_dir(site_path: &Path) -> PathBuf {
    if site_path.is_dir() {
        site_path.to_path_buf()
    } else {
        site_path.parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf)
    }
}

/// Loads the cache and refuses a missing, corrupt or stale one.
pub fn load(site_dir: &Path, site: &Site, spec: &TableSpec) -> Result<TransferTable> {
    let path = cache_path(site_dir, spec);
    try_load(&path, site, spec).map_err(|why| {
        anyhow::anyhow!(
            "transfer cache {}: {why}; rebuild the cache with `metrovib transfer build --site {}`",
            path.display(),
            site_dir.display()
        )
    })
}

/// Loads the cache, or (missing, corrupt, stale: the reason is printed) builds and writes it.
pub fn load_or_build(
    site_dir: &Path,
    site: &Site,
    spec: &TableSpec,
    progress: bool,
) -> Result<TransferTable> {
    let path = cache_path(site_dir, spec);
    match try_load(&path, site, spec) {
        Ok(t) => Ok(t),
        Err(why) => {
            eprintln!("transfer cache {}: {why}; rebuilding", path.display());
            build_and_write(site_dir, site, spec, progress)
        }
    }
}

/// Build statistics written next to the cache.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BuildStats {
    pub file: String,
    pub input_hash: String,
    pub band_lo_hz: f64,
    pub band_hi_hz: f64,
    pub n_omega: usize,
    pub mesh_factor: f64,
    pub wall_s: f64,
    pub pairs: usize,
    pub peak_rss_mb: Option<f64>,
    pub threads: usize,
    pub bands: Vec<BandStats>,
    pub bytes: usize,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct BandStats {
    pub nominal_hz: f64,
    pub mesh_f_max_hz: f64,
    pub n_dofs: usize,
    pub pairs: usize,
    /// k_max of each solve frequency, rad/m.
    pub k_max: Vec<f64>,
    /// Wall time of the band, s.
    pub wall_s: f64,
}

/// Peak resident set size of this process (VmHWM), MB, where /proc is available.
pub fn peak_rss_mb() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// Builds the table (progress on stderr), writes it atomically with its stats sidecar.
pub fn build_and_write(
    site_dir: &Path,
    site: &Site,
    spec: &TableSpec,
    progress: bool,
) -> Result<TransferTable> {
    let path = cache_path(site_dir, spec);
    let t0 = Instant::now();
    // Elapsed time at the last report of each band: band wall = difference of consecutive ones.
    let last = std::sync::Mutex::new(Vec::<f64>::new());
    let cb = |p: &BuildProgress| {
        let el = t0.elapsed().as_secs_f64();
        if let Ok(mut g) = last.lock() {
            if g.len() <= p.band_index {
                g.resize(p.band_index + 1, f64::NAN);
            }
            g[p.band_index] = el;
        }
        if progress {
            eprintln!(
                "  [{:>6.1} s] band {}/{} ({} Hz, {} DOFs) level {}: {} pairs solved",
                el,
                p.band_index + 1,
                p.n_bands,
                p.nominal_hz,
                p.n_dofs,
                p.level,
                p.pairs_done
            );
        }
    };
    let table = build_table(site.model()?, spec, &cb).context("building the transfer table")?;
    let wall = t0.elapsed().as_secs_f64();
    let lasts = last.lock().map(|g| g.clone()).unwrap_or_default();
    let mut band_walls: Vec<f64> = lasts
        .iter()
        .enumerate()
        .map(|(i, &t)| t - if i == 0 { 0.0 } else { lasts[i - 1] })
        .collect();
    band_walls.resize(table.bands.len(), f64::NAN);
    let bytes = encode(&table);
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let tmp = path.with_extension("bin.tmp");
    std::fs::write(&tmp, &bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, &path).with_context(|| format!("renaming to {}", path.display()))?;
    let stats = BuildStats {
        file: path.display().to_string(),
        input_hash: table.hash.clone(),
        band_lo_hz: spec.band_lo_hz,
        band_hi_hz: spec.band_hi_hz,
        n_omega: spec.n_omega,
        mesh_factor: spec.mesh_factor,
        wall_s: wall,
        pairs: table.n_pairs(),
        peak_rss_mb: peak_rss_mb(),
        threads: rayon::current_num_threads(),
        bands: table
            .bands
            .iter()
            .zip(&band_walls)
            .map(|(b, w)| BandStats {
                nominal_hz: crate::dsp::octave::Band::new(b.band_n).nominal_hz,
                mesh_f_max_hz: b.mesh_f_max_hz,
                n_dofs: b.n_dofs,
                pairs: b.freqs.iter().map(|f| f.k_y.len()).sum(),
                k_max: b.freqs.iter().map(|f| f.k_max).collect(),
                wall_s: *w,
            })
            .collect(),
        bytes: bytes.len(),
    };
    let json = path.with_extension("json");
    std::fs::write(&json, serde_json::to_string_pretty(&stats)?)
        .with_context(|| format!("writing {}", json.display()))?;
    if progress {
        eprintln!(
            "wrote {} ({} pairs, {:.1} s, {:.1} MB, peak RSS {:?} MB)",
            path.display(),
            stats.pairs,
            wall,
            bytes.len() as f64 / 1e6,
            stats.peak_rss_mb.map(|m| m.round())
        );
    }
    if table.bands.is_empty() {
        bail!("empty table");
    }
    Ok(table)
}
