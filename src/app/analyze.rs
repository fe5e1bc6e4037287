//! `metrovib analyze`: whole-record 1/3-octave band levels and overall figures per channel and
//! axis, as a table or a `metrovib.analyze/1` JSON document.
//!
//! Loads the site (only when one is given: `--site` or `$METROVIB_SITE`; else the built-in
//! settings of `config::site::BUILTIN_SITE`, nothing assessed) and the file; the analysis is
//! `monitor::record_analysis`. The window and method can be overridden on the command line.

use crate::config::{AnalysisMethod, Site};
use crate::doc::AnalyzeDoc;
use crate::monitor::record_analysis::{analyse_recording, DEFAULT_RECORD_WINDOW_S};
use anyhow::{Context, Result};
use std::path::PathBuf;

/// Options of one analyze run.
#[derive(Debug, Clone)]
pub struct AnalyzeOptions {
    pub file: PathBuf,
    /// The site (settings, sensor profiles, criteria); `None`: the built-in settings.
    pub site: Option<PathBuf>,
    /// Only channels whose topic equals this.
    pub topic: Option<String>,
    /// Welch window, s (default: 8 s, see the README; the site's running-level window is 1 s).
    pub window_s: Option<f64>,
    pub method: Option<AnalysisMethod>,
    pub progress: bool,
}

pub fn run(opts: &AnalyzeOptions) -> Result<AnalyzeDoc> {
    let site = match &opts.site {
        Some(p) => Site::load(p).with_context(|| format!("loading site {}", p.display()))?,
        None => Site::builtin()?,
    };
    let (rec, read_errors) = super::read::read_with_progress(&opts.file, opts.progress)?;
    let errors: Vec<String> = read_errors.iter().map(|e| e.to_string()).collect();
    let mut analysis = site.analysis.clone();
    if let Some(m) = opts.method {
        analysis.method = m;
    }
    let window_s = opts.window_s.unwrap_or(DEFAULT_RECORD_WINDOW_S);
    if let Some(t) = &opts.topic {
        if !rec.sensors.iter().any(|s| &s.channel == t) {
            let topics: Vec<&str> = rec.sensors.iter().map(|s| s.channel.as_str()).collect();
            anyhow::bail!(
                "{}: no decodable channel with topic {t:?} (topics: {topics:?})",
                opts.file.display()
            );
        }
    }
    Ok(analyse_recording(
        &site,
        &rec,
        errors,
        &opts.file,
        opts.topic.as_deref(),
        &analysis,
        window_s,
    ))
}
