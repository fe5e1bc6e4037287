//! `metrovib check-site`: validates a site and prints what it holds (sensors, their criteria,
//! the analysis settings and the validation warnings).

use super::output::stdout_write;
use crate::app::site_path;
use crate::config::Site;
use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct CheckSiteArgs {
    /// Site directory or site.toml.
    #[arg()]
    pub site: Option<PathBuf>,
}

pub fn run(a: CheckSiteArgs) -> Result<()> {
    let s = Site::load(&site_path::resolve(a.site)?)?;
    stdout_write(&summary(&s))
}

/// The summary of a valid site.
fn summary(s: &Site) -> String {
    let mut txt = format!(
        "site {} ({}) from {}: valid\n  analysis: {:?}, window {} s, bands {}–{} Hz, VLz {}\n  sensors:\n",
        s.id,
        s.name,
        s.file.display(),
        s.analysis.method,
        s.analysis.window_s,
        s.analysis.band_lo_hz,
        s.analysis.band_hi_hz,
        s.analysis.vlz_weighting.name()
    );
    for sen in &s.sensors {
        let c: Vec<&str> = sen.profile.criteria.iter().map(|c| c.criterion_id.as_str()).collect();
        txt +=
            &format!("    {} {} at {:?} m: {}\n", sen.id, sen.topic, sen.position_m, c.join(", "));
    }
    txt += &match &s.model_site {
        Some(m) => format!(
            "  model: {} soil layers, {} floating-slab variant(s), piles {} m\n",
            m.soil.layers.len(),
            m.fst.len(),
            m.piles.length_m
        ),
        None => "  model: none (a monitoring-only site: replay, analyze and serve without \
                 [calibration])\n"
            .to_string(),
    };
    for w in &s.warnings {
        txt += &format!("  warning: {}: {}\n", w.path, w.message);
    }
    txt
}
