//! `metrovib serve` and `metrovib check-config`: arguments, the pacing override, and the
//! effective configuration printed by `check-config`.

use super::output::stdout_write;
use crate::app::serve::{self, settings::Pacing, ServeOptions};
use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct ServeArgs {
    /// The configuration file (TOML); default: the bundled one
    /// (calibration/tianjin-line3/serve.toml).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Replay pacing: N times real time (overrides the config).
    #[arg(long, conflicts_with = "as_fast_as_possible")]
    pub speed: Option<f64>,
    /// Replay as fast as the analysis goes (overrides the config).
    #[arg(long)]
    pub as_fast_as_possible: bool,
    /// Shut down (as on SIGTERM) once every replay source has ended.
    #[arg(long)]
    pub exit_at_end: bool,
    /// The site directory; default: $METROVIB_SITE, else the configuration's `site`, else
    /// the bundled site.
    #[arg(long)]
    pub site: Option<PathBuf>,
}

#[derive(clap::Args)]
pub struct CheckConfigArgs {
    /// The configuration file.
    pub file: PathBuf,
}

pub fn run(a: ServeArgs) -> Result<()> {
    let pacing = match (a.speed, a.as_fast_as_possible) {
        (_, true) => Some(Pacing::Fast),
        (Some(s), false) if s.is_finite() && s > 0.0 => Some(Pacing::Realtime { speed: s }),
        (Some(s), false) => anyhow::bail!("--speed {s}: must be a positive number"),
        (None, false) => None,
    };
    serve::run(ServeOptions { config: a.config, pacing, exit_at_end: a.exit_at_end, site: a.site })
}

pub fn check_config(a: CheckConfigArgs) -> Result<()> {
    let effective = serve::check_config(&a.file)?;
    stdout_write(&format!("# {}: valid; effective configuration:\n{effective}", a.file.display()))
}
