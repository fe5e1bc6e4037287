//! The whole-record analysis of `metrovib analyze`: per channel and axis present, 1/3-octave
//! band levels and overall figures of a recording already in memory, as the
//! `metrovib.analyze/1` document.
//!
//! Only clean segments are analysed (`clean_segments`); with several segments, band mean
//! squares are combined by length (`whole_record`). No IO: the caller reads the file.

use super::clean_segments::{axis_segments, quality_issues};
use super::doc_forms;
use super::settings::analysis_config;
use super::whole_record::{combine_overall, combine_spectra};
use crate::config::{AnalysisSettings, Site};
use crate::doc::{self, AnalyzeDoc};
use crate::dsp;
use crate::sample::Axis;
use crate::source::mcap_read::Recording;
use crate::units::TimestampNs;
use std::path::Path;

/// Default whole-record Welch window, s: at 1024 Hz it resolves the FFT bands from 2.5 Hz and
/// averages many segments over a long record; lower bands go to the filter bank (hybrid).
pub const DEFAULT_RECORD_WINDOW_S: f64 = 8.0;

/// The `metrovib.analyze/1` document of `rec` (only the channel `topic` when given), with the
/// reader's `errors` first and the analysis' own appended.
pub fn analyse_recording(
    site: &Site,
    rec: &Recording,
    mut errors: Vec<String>,
    file: &Path,
    topic: Option<&str>,
    analysis: &AnalysisSettings,
    window_s: f64,
) -> AnalyzeDoc {
    let cfg = analysis_config(analysis, Some(window_s));
    let mut channels = Vec::new();
    for series in &rec.sensors {
        if topic.is_some_and(|t| t != series.channel) {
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
                bands: doc_forms::band_rows(&spec),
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
    AnalyzeDoc {
        schema: doc::ANALYZE_SCHEMA,
        metrovib_version: env!("CARGO_PKG_VERSION"),
        file: file.display().to_string(),
        analysis: doc_forms::analysis_echo(analysis, window_s),
        channels,
        errors,
    }
}
