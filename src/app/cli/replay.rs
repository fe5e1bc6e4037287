//! `metrovib replay`: arguments and outputs (event table, JSON, HTML report).

use super::output::{stdout_write, write_file_noted};
use crate::app::replay::{self, ReplayOptions};
use crate::app::site_path;
use crate::report::{html, table};
use crate::sample::Axis;
use anyhow::Result;
use clap::ValueEnum;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct ReplayArgs {
    /// The MCAP recording (AccelBlock or sensor_msgs/Imu channels).
    pub file: PathBuf,
    /// Site directory (or its site.toml): sensors, criteria, analysis and detection settings.
    #[arg(long)]
    pub site: Option<PathBuf>,
    /// Write the `metrovib.replay/1` JSON document here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write the self-contained HTML report here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Axis to analyse (default: z, the vertical axis, when present).
    #[arg(long, value_enum)]
    pub axis: Option<AxisArg>,
    /// No progress bar.
    #[arg(long)]
    pub no_progress: bool,
}

/// The analysed axis.
#[derive(Clone, Copy, ValueEnum)]
pub enum AxisArg {
    X,
    Y,
    Z,
}

impl From<AxisArg> for Axis {
    fn from(a: AxisArg) -> Axis {
        match a {
            AxisArg::X => Axis::X,
            AxisArg::Y => Axis::Y,
            AxisArg::Z => Axis::Z,
        }
    }
}

pub fn run(a: ReplayArgs) -> Result<()> {
    let opts = ReplayOptions {
        file: a.file,
        site: site_path::resolve(a.site)?,
        axis: a.axis.map(Axis::from),
        progress: !a.no_progress,
    };
    let out = replay::run(&opts)?;
    stdout_write(&table::replay_table(&out.doc))?;
    if let Some(p) = a.json {
        write_file_noted(&p, &serde_json::to_string_pretty(&out.doc)?)?;
    }
    if let Some(p) = a.report {
        write_file_noted(&p, &html::render(&out.doc, &out.figures)?)?;
    }
    Ok(())
}
