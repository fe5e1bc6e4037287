//! `metrovib bandgap`: arguments, the band-structure run (and the finite rows' insertion
//! loss) and its outputs (summary, JSON, one SVG per pile).

use super::output::{stdout_write, write_file};
use super::ReadingArg;
use crate::app::bandgap::{
    frequency_grid, parse_hz_range, run as bandgap_run, BandgapRun, BarrierRun, CellSource,
};
use crate::app::site_path;
use crate::model::bandgap::finite_rows::BarrierOptions;
use crate::model::bandgap::from_site::PileKind;
use crate::model::bandgap::{BandOptions, MeshOptions, Polarisation};
use anyhow::Result;
use clap::ValueEnum;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct BandgapArgs {
    /// Site directory (its `[model.piles]` and soil).
    #[arg(long)]
    pub site: Option<PathBuf>,
    /// A unit-cell TOML file instead of the site's piles.
    #[arg(long)]
    pub cell: Option<PathBuf>,
    /// Which of the site's piles.
    #[arg(long, value_enum, default_value = "both")]
    pub pile: PileArg,
    #[arg(long, value_enum, default_value = "both")]
    pub polarisation: PolarisationArg,
    /// Material reading when (E, ν) and (Vs, Vp) are both given (default: the site's).
    #[arg(long, value_enum)]
    pub reading: Option<ReadingArg>,
    /// Points along Γ–X–M–Γ.
    #[arg(long, default_value_t = 40)]
    pub k_points: usize,
    /// Bands per k-point.
    #[arg(long, default_value_t = 10)]
    pub bands: usize,
    /// Elements around the pile (multiple of 4).
    #[arg(long, default_value_t = 12)]
    pub n_theta: usize,
    /// Radial element size, m.
    #[arg(long, default_value_t = 0.15)]
    pub radial_size: f64,
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Band diagram SVG (one file per pile: `-<pile>` is inserted before the extension
    /// when there are two).
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Also the insertion loss of this many finite rows (2D supercell with PML);
    /// adds `insertion_loss[]` to the JSON and an `-<pile>-il` SVG.
    #[arg(long)]
    pub rows: Option<usize>,
    /// Frequency range of the insertion loss, Hz.
    #[arg(long, default_value = "2-20")]
    pub il_hz: String,
    /// Frequency step of the insertion loss, Hz.
    #[arg(long, default_value_t = 0.1)]
    pub il_step: f64,
    /// Angle of incidence from the row normal, degrees (out-of-plane only).
    #[arg(long, default_value_t = 0.0)]
    pub incidence_deg: f64,
    /// Hysteretic loss factor η of every material in the insertion-loss model.
    #[arg(long, default_value_t = 0.0)]
    pub loss_factor: f64,
}

/// Which of the site's piles.
#[derive(Clone, Copy, ValueEnum)]
pub enum PileArg {
    LocalResonance,
    Pipe,
    Both,
}

impl PileArg {
    fn kinds(self) -> Vec<PileKind> {
        match self {
            PileArg::LocalResonance => vec![PileKind::LocalResonance],
            PileArg::Pipe => vec![PileKind::Pipe],
            PileArg::Both => vec![PileKind::LocalResonance, PileKind::Pipe],
        }
    }
}

/// Which polarisations.
#[derive(Clone, Copy, ValueEnum)]
pub enum PolarisationArg {
    OutOfPlane,
    InPlane,
    Both,
}

impl PolarisationArg {
    fn polarisations(self) -> Vec<Polarisation> {
        match self {
            PolarisationArg::OutOfPlane => vec![Polarisation::OutOfPlane],
            PolarisationArg::InPlane => vec![Polarisation::InPlane],
            PolarisationArg::Both => vec![Polarisation::OutOfPlane, Polarisation::InPlane],
        }
    }
}

pub fn run(a: BandgapArgs) -> Result<()> {
    let source = match a.cell {
        Some(f) => CellSource::File(f),
        None => CellSource::Site { site: site_path::resolve(a.site)?, piles: a.pile.kinds() },
    };
    let options = BandOptions {
        mesh: MeshOptions { n_theta: a.n_theta, radial_size_m: a.radial_size },
        n_path: a.k_points,
        n_bands: a.bands,
        ..BandOptions::default()
    };
    let barrier = match a.rows {
        Some(rows) => {
            let (lo, hi) = parse_hz_range(&a.il_hz)?;
            Some(BarrierRun {
                rows,
                frequencies_hz: frequency_grid(lo, hi, a.il_step)?,
                options: BarrierOptions {
                    mesh: options.mesh,
                    incidence_deg: a.incidence_deg,
                    loss_factor: a.loss_factor,
                    ..BarrierOptions::default()
                },
            })
        }
        None => None,
    };
    let out = bandgap_run(&BandgapRun {
        source,
        polarisations: a.polarisation.polarisations(),
        reading: a.reading.map(Into::into),
        options,
        barrier,
    })?;
    stdout_write(&out.summary)?;
    if let Some(p) = a.json {
        write_file(&p, &serde_json::to_string_pretty(&out.json)?)?;
    }
    if let Some(p) = a.svg {
        let many = out.svgs.len() > 1;
        for (name, text) in &out.svgs {
            let path = if many { suffixed(&p, name) } else { p.clone() };
            write_file(&path, text)?;
        }
    }
    Ok(())
}

/// `p` with `-<name>` inserted before its extension (`svg` when it has none).
fn suffixed(p: &Path, name: &str) -> PathBuf {
    let stem = p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let ext =
        p.extension().map(|e| e.to_string_lossy().into_owned()).unwrap_or_else(|| "svg".into());
    p.with_file_name(format!("{stem}-{name}.{ext}"))
}
