//! `metrovib analyze`: arguments and outputs (band table, or the JSON document on stdout).

use super::output::stdout_write;
use crate::app::analyze::{self, AnalyzeOptions};
use crate::app::site_path;
use crate::config::AnalysisMethod;
use crate::report::table;
use anyhow::Result;
use clap::ValueEnum;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct AnalyzeArgs {
    /// The MCAP recording.
    pub file: PathBuf,
    /// Only this channel topic.
    #[arg(long)]
    pub topic: Option<String>,
    /// Welch window in seconds (default 8).
    #[arg(long)]
    pub window: Option<f64>,
    /// Band-level method (default: the site's, normally hybrid).
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Print the `metrovib.analyze/1` JSON document instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Site directory (analysis settings, sensor scale factors, criteria); default
    /// `$METROVIB_SITE`, else built-in analysis settings and no criteria.
    #[arg(long)]
    pub site: Option<PathBuf>,
}

/// The band-level method.
#[derive(Clone, Copy, ValueEnum)]
pub enum MethodArg {
    Fft,
    FilterBank,
    Hybrid,
}

impl From<MethodArg> for AnalysisMethod {
    fn from(m: MethodArg) -> AnalysisMethod {
        match m {
            MethodArg::Fft => AnalysisMethod::Fft,
            MethodArg::FilterBank => AnalysisMethod::FilterBank,
            MethodArg::Hybrid => AnalysisMethod::Hybrid,
        }
    }
}

pub fn run(a: AnalyzeArgs) -> Result<()> {
    let doc = analyze::run(&AnalyzeOptions {
        file: a.file,
        site: site_path::explicit(a.site),
        topic: a.topic,
        window_s: a.window,
        method: a.method.map(AnalysisMethod::from),
        progress: !a.json,
    })?;
    if a.json {
        stdout_write(&(serde_json::to_string_pretty(&doc)? + "\n"))
    } else {
        stdout_write(&table::analyze_table(&doc))
    }
}
