//! `metrovib mesh`: the 2.5D ground model's cross-section mesh of a site (counts and SVG).

use super::output::{stdout_write, write_file};
use crate::app::mesh::{run as mesh_run, MeshRun};
use crate::app::site_path;
use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct MeshArgs {
    /// Site directory.
    #[arg(long)]
    pub site: Option<PathBuf>,
    /// Highest frequency the mesh resolves (8 nodes per shear wavelength), Hz.
    #[arg(long, default_value_t = 100.0)]
    pub f_max: f64,
    /// Force a uniform element size, m (an error if it cannot resolve f_max).
    #[arg(long)]
    pub element_size: Option<f64>,
    /// Write the mesh drawing here.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

pub fn run(a: MeshArgs) -> Result<()> {
    let out = mesh_run(&MeshRun {
        site: site_path::resolve(a.site)?,
        f_max_hz: a.f_max,
        element_size_m: a.element_size,
    })?;
    stdout_write(&out.summary)?;
    if let Some(p) = a.svg {
        write_file(&p, &out.svg)?;
    }
    Ok(())
}
