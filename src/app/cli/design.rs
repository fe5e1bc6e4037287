//! `metrovib design piles`: arguments (ranges as MIN,MAX,STEP), the search and its outputs.

use super::output::{stdout_write, write_file};
use super::ReadingArg;
use crate::app::bandgap::parse_hz_range;
use crate::app::design::{run as design_run, DesignRun};
use crate::app::site_path;
use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct PilesArgs {
    #[arg(long)]
    pub site: Option<PathBuf>,
    /// Target band LO-HI, Hz (default: the --fst natural frequency ± --margin).
    #[arg(long)]
    pub target_hz: Option<String>,
    /// FST variant for the default target.
    #[arg(long, default_value = "sfst")]
    pub fst: String,
    /// Relative margin around the natural frequency.
    #[arg(long, default_value_t = 0.1)]
    pub margin: f64,
    /// Lattice constant range MIN,MAX,STEP (m).
    #[arg(long, default_value = "1.0,2.5,0.25")]
    pub spacing: String,
    /// Pile (sleeve outer) diameter range MIN,MAX,STEP (m).
    #[arg(long, default_value = "0.6,1.4,0.1")]
    pub diameter: String,
    /// Sleeve thickness range MIN,MAX,STEP (m); MIN is the manufacturable minimum.
    #[arg(long, default_value = "0.05,0.25,0.025")]
    pub sleeve: String,
    /// Soil clearance: r2 ≤ a/2 − clearance (m).
    #[arg(long, default_value_t = 0.2)]
    pub clearance: f64,
    /// Rows (cost proxy); default: the site's.
    #[arg(long)]
    pub rows: Option<usize>,
    #[arg(long, value_enum)]
    pub reading: Option<ReadingArg>,
    /// Candidates printed.
    #[arg(long, default_value_t = 10)]
    pub top: usize,
    /// Minimum fraction of the target covered by the FE gap.
    #[arg(long, default_value_t = 0.8)]
    pub min_coverage: f64,
    /// Design points confirmed by the FE solve.
    #[arg(long, default_value_t = 40)]
    pub fe_candidates: usize,
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// A `MIN,MAX,STEP` range of the option `--what`.
fn triple(s: &str, what: &str) -> Result<(f64, f64, f64)> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| anyhow::anyhow!("--{what} {s:?}: {e}"))?;
    match v.as_slice() {
        [a, b, c] => Ok((*a, *b, *c)),
        _ => anyhow::bail!("--{what} {s:?}: expected MIN,MAX,STEP"),
    }
}

pub fn run_piles(a: PilesArgs) -> Result<()> {
    let out = design_run(&DesignRun {
        site: site_path::resolve(a.site)?,
        target_hz: a.target_hz.as_deref().map(parse_hz_range).transpose()?,
        fst: a.fst,
        margin: a.margin,
        spacing_m: triple(&a.spacing, "spacing")?,
        diameter_m: triple(&a.diameter, "diameter")?,
        sleeve_m: triple(&a.sleeve, "sleeve")?,
        clearance_m: a.clearance,
        rows: a.rows,
        reading: a.reading.map(Into::into),
        top: a.top,
        min_coverage: a.min_coverage,
        fe_candidates: a.fe_candidates,
    })?;
    stdout_write(&out.summary)?;
    if let Some(p) = a.json {
        write_file(&p, &serde_json::to_string_pretty(&out.json)?)?;
    }
    Ok(())
}
