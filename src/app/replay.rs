//! `metrovib replay`: a recorded MCAP file through the whole analysis chain.
//!
//! Loads the site, reads the file (partial reads are kept, errors listed) and hands the
//! recording to `monitor::replay`, whose `metrovib.replay/1` document and figure data the CLI
//! prints as a table and writes as JSON and an HTML report.

use crate::config::Site;
use crate::monitor::replay::{replay_recording, ReplayOutcome};
use crate::sample::Axis;
use anyhow::{Context, Result};
use std::path::PathBuf;

/// Options of one replay run.
#[derive(Debug, Clone)]
pub struct ReplayOptions {
    pub file: PathBuf,
    pub site: PathBuf,
    /// Axis to analyse; default: the first vertical axis the site's profile lists, else z, else
    /// the first axis present.
    pub axis: Option<Axis>,
    pub progress: bool,
}

/// Runs a replay.
pub fn run(opts: &ReplayOptions) -> Result<ReplayOutcome> {
    let site =
        Site::load(&opts.site).with_context(|| format!("loading site {}", opts.site.display()))?;
    let (rec, errors) = super::read::read_with_progress(&opts.file, opts.progress)?;
    Ok(replay_recording(
        &site,
        &rec,
        &errors.iter().map(|e| e.to_string()).collect::<Vec<_>>(),
        &opts.file,
        opts.axis,
    ))
}
