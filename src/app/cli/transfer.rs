//! `metrovib transfer build`: builds (or checks) a site's ground transfer cache.

use super::output::stdout_write;
use crate::app::site_path;
use crate::app::transfer_cache;
use crate::config::Site;
use crate::model::chain::TableSpec;
use anyhow::{Context, Result};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct BuildArgs {
    #[arg(long)]
    pub site: Option<PathBuf>,
    /// Lowest band, nominal Hz.
    #[arg(long, default_value_t = 1.0)]
    pub band_lo: f64,
    /// Highest band, nominal Hz.
    #[arg(long, default_value_t = 100.0)]
    pub band_hi: f64,
    /// Solve frequencies per band.
    #[arg(long, default_value_t = 2)]
    pub n_omega: usize,
    /// Mesh f_max = this × band upper edge (1.25 = converged, 1.0 = band-edge meshes).
    #[arg(long, default_value_t = crate::model::ground::CONVERGED_MESH_FACTOR)]
    pub mesh_factor: f64,
    /// Extra k_y bisection levels below the base step.
    #[arg(long, default_value_t = 1)]
    pub refine_levels: usize,
    /// Rebuild even if a valid cache exists.
    #[arg(long)]
    pub force: bool,
}

pub fn run_build(a: BuildArgs) -> Result<()> {
    let site = site_path::resolve(a.site)?;
    let s = Site::load(&site).with_context(|| format!("loading site {}", site.display()))?;
    let mut spec = TableSpec::new(a.band_lo, a.band_hi);
    spec.n_omega = a.n_omega;
    spec.mesh_factor = a.mesh_factor;
    spec.rules.refine_levels = a.refine_levels;
    let dir = transfer_cache::site_dir(&site);
    let t = if a.force {
        transfer_cache::build_and_write(&dir, &s, &spec, true)?
    } else {
        transfer_cache::load_or_build(&dir, &s, &spec, true)?
    };
    stdout_write(&format!(
        "transfer table {}: {} bands, {} pairs, hash {}\n",
        transfer_cache::cache_path(&dir, &spec).display(),
        t.bands.len(),
        t.n_pairs(),
        t.input_hash()
    ))
}
