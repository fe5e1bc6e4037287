//! `metrovib analyze`: whole-record 1/3-octave band levels and overall figures per channel and
//! axis, as a table or a `metrovib.analyze/1` JSON document.
//!
//! Only clean segments are analysed (see `app::segments`); with several segments, band mean
//! squares are combined by length (`app::combine`). The analysis settings come from the site
//! (`--site`), with the window and method overridable on the command line.

use super::combine::{combine_overall, combine_spectra};
use super::convert;
use super::segments::{axis_segments, quality_issues};
use crate::config::{AnalysisMethod, Site};
use crate::dsp;
use crate::report::model::{self as doc, AnalyzeDoc};
use crate::sample::Axis;
use crate::units::TimestampNs;
use anyhow::{Context, Result};
use std::path::PathBuf;

/// Options of one analyze run.
#[derive(Debug, Clone)]
pub struct AnalyzeOptions {
    pub file: PathBuf,
    pub site: PathBuf,
    /// Only channels whose topic equals this.
    pub topic: Option<String>,
    /// Welch window, s (default: 8 s, see the README; the site's running-level window is 1 s).
    pub window_s: Option<f64>,
    pub method: Option<AnalysisMethod>,
    pub progress: bool,
}

/// Default whole-record Welch window, s: at 1024 Hz it resolves the FFT bands from 2.5 Hz and
/// averages many segments over a long record; lower bands go to the filter bank (hybrid).
pub const DEFAULT_RECORD_WINDOW_S: f64 = 8.0;

pub fn run(opts: &AnalyzeOptions) -> Result<AnalyzeDoc> {
    let site =
        Site::load(&opts.site).with_context(|| format!("loading site {}", opts.site.display()))?;
    let (rec, read_errors) = super::read::read_with_progress(&opts.file, opts.progress)?;
    let mut errors: Vec<String> = read_errors.iter().map(|e| e.to_string()).collect();
    let mut analysis = site.analysis.clone();
    if let Some(m) = opts.method {
        analysis.method = m;
    }
    let window_s = opts.window_s.unwrap_or(DEFAULT_RECORD_WINDOW_S);
    let cfg = convert::analysis_config(&analysis, Some(window_s));
    let mut channels = Vec::new();
    if let Some(t) = &opts.topic {
        if !rec.sensors.iter().any(|s| &s.channel == t) {
            let topics: Vec<&str> = rec.sensors.iter().map(|s| s.channel.as_str()).collect();
            anyhow::bail!(
                "{}: no decodable channel with topic {t:?} (topics: {topics:?})",
                opts.file.display()
            );
        }
    }
    for series in &rec.sensors {
        if opts.topic.as_ref().is_some_and(|t| t != &series.channel) {
            continue;
        }
        let m = site.sensor_for_topic(&series.channel);
        let origin = series.blocks.first().map(|b| b.t0).unwrap_or(TimestampNs(0));
        let (quality, excluded_s) = quality_issues(series, origin);
        let present = series.blocks.first().map(|b| b.present_axes()).unwrap_or_default();
        let mut axes = Vec::new();
        for ax in Axis::ALL.into_iter().filter(|a| present.contains(a)) {
            let segs = axis_segments(series, ax, m.profile.scale_to_si);
            let mut spectra = Vec::new();
            let mut overall = Vec::new();
            for seg in &segs {
                match dsp::analyze_axis(&seg.x, seg.fs, &cfg) {
                    Ok(a) => {
                        spectra.push((seg.x.len(), a.spectrum));
                        overall.push((seg.x.len(), a.overall));
                    }
                    Err(e) => errors.push(format!(
                        "{} axis {}: segment at {:.1} s not analysed: {e}",
                        series.channel,
                        ax.name(),
                        seg.t0.seconds_since(origin)
                    )),
                }
            }
            let (Some(spec), Some(ov)) = (combine_spectra(&spectra), combine_overall(&overall))
            else {
                continue;
            };
            let n: usize = spectra.iter().map(|p| p.0).sum();
            let fs = segs[0].fs;
            axes.push(doc::AxisAnalysis {
                axis: ax.name().to_string(),
                sample_rate_hz: fs,
                duration_s: n as f64 / fs,
                n_samples: n as u64,
                bands: convert::band_rows(&spec),
                overall: ov,
            });
        }
        channels.push(doc::ChannelAnalysis {
            topic: series.channel.clone(),
            sensor_id: m.sensor.map(|s| s.id.clone()).unwrap_or_else(|| series.sensor_id.clone()),
            schema: rec
                .channels
                .iter()
                .find(|c| c.topic == series.channel)
                .map(|c| c.schema_name.clone())
                .unwrap_or_default(),
            axes,
            quality,
            excluded_s,
        });
    }
    Ok(AnalyzeDoc {
        schema: doc::ANALYZE_SCHEMA,
        metrovib_version: env!("CARGO_PKG_VERSION"),
        file: opts.file.display().to_string(),
        analysis: convert::analysis_echo(&analysis, window_s),
        channels,
        errors,
    })
}
