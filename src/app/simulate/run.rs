//! `metrovib simulate` end to end: the site, the transfer cache (the widest present, or
//! `--cache-band`), the variant, the full-chain passage model, and the atomic write of the
//! recording (a `.tmp` sibling renamed into place), plus the printed summary.

use super::chain_model::{model_truth, ChainModel};
use super::engine::PassageModel;
use super::{simulate_with_model, ModelContext, SimulateOptions, SimulateOutcome};
use crate::app::transfer_cache;
use crate::config::Site;
use crate::model::chain::TableSpec;
use crate::model::passage::TrackVariant;
use anyhow::{anyhow, Context, Result};
use std::path::PathBuf;

/// A finished `metrovib simulate` run.
#[derive(Debug, Clone)]
pub struct SimulateRun {
    pub outcome: SimulateOutcome,
    /// The transfer cache used.
    pub cache: PathBuf,
    /// What to print.
    pub summary: String,
}

/// The track variant of `--variant`.
pub fn parse_variant(site: &Site, v: Option<&str>) -> Result<TrackVariant> {
    match v.unwrap_or("ordinary") {
        "ordinary" => Ok(TrackVariant::Ordinary),
        "cfst" => Ok(TrackVariant::Fst("cfst")),
        "sfst" => Ok(TrackVariant::Fst("sfst")),
        other => {
            if site.model()?.fst_variant(other).is_none() {
                return Err(anyhow!(
                    "--variant: {other:?} is not ordinary or one of the site's model.fst ids ({})",
                    site.model()?.fst.iter().map(|f| f.id.as_str()).collect::<Vec<_>>().join(", ")
                ));
            }
            // TrackVariant carries a &'static str id: leaking one short string per run is
            // harmless in a CLI command.
            Ok(TrackVariant::Fst(Box::leak(other.to_string().into_boxed_str())))
        }
    }
}

/// `metrovib simulate`: loads the site and its transfer cache, simulates, writes `o.out`
/// atomically (a `.tmp` sibling renamed into place).
pub fn run(o: &SimulateOptions, cache_band: Option<(f64, f64)>) -> Result<SimulateRun> {
    let fname = o.out.file_name().map(|f| f.to_string_lossy().to_lowercase()).unwrap_or_default();
    if !fname.contains("synthetic") {
        return Err(anyhow!(
            "--out: {}: the file name must contain \"synthetic\" (simulated recordings are labelled synthetic everywhere)",
            o.out.display()
        ));
    }
    let site =
        Site::load(&o.site).with_context(|| format!("--site: loading {}", o.site.display()))?;
    site.model()?;
    let dir = transfer_cache::site_dir(&o.site);
    let candidates = match cache_band {
        Some(b) => vec![b],
        // The narrowest committed cache that covers --band-hi (a 1–50 Hz recording keeps
        // naming the 1–50 Hz cache when a 1–100 Hz one is present too), else the widest.
        None => match o.band_hi_hz {
            Some(h) if h <= 50.0 + 1e-9 => vec![(1.0, 50.0), (1.0, 100.0)],
            _ => vec![(1.0, 100.0), (1.0, 50.0)],
        },
    };
    let specs: Vec<TableSpec> = candidates.iter().map(|&(a, b)| TableSpec::new(a, b)).collect();
    let spec = specs.iter().find(|s| transfer_cache::cache_path(&dir, s).exists()).ok_or_else(|| {
        anyhow!(
            "missing transfer cache (--site {}, --cache-band): none of {} exists; build one with `metrovib predict ground --site {}`",
            o.site.display(),
            specs
                .iter()
                .map(|s| transfer_cache::cache_path(&dir, s).display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
            o.site.display()
        )
    })?;
    let cache = transfer_cache::cache_path(&dir, spec);
    let table = transfer_cache::load(&dir, &site, spec)?;
    let (t_lo, t_hi) = table.band_range();
    let band = (o.band_lo_hz.unwrap_or(t_lo), o.band_hi_hz.unwrap_or(t_hi));
    if band.0 < t_lo - 1e-9 || band.1 > t_hi + 1e-9 || band.0 > band.1 {
        return Err(anyhow!(
            "--band-lo/--band-hi: {}–{} Hz is outside the transfer cache's {t_lo}–{t_hi} Hz",
            band.0,
            band.1
        ));
    }
    let variant = parse_variant(&site, o.variant.as_deref())?;
    let model =
        ChainModel::new(site.model()?, &table, variant, band, o.lines_per_band, o.solver.solver())?;
    let ctx = ModelContext {
        receivers_x_m: table.receivers_x_m().to_vec(),
        n_tubes: table.tube_x_m.len(),
        nominal_speed_m_s: o.speed_m_s.unwrap_or(site.model()?.train.speed_m_s()),
        variant: variant.name().to_string(),
        band,
        truth: model_truth(site.model()?, &table, model.record_s()),
    };
    if let Some(d) = o.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(d).with_context(|| format!("--out: creating {}", d.display()))?;
    }
    let tmp = o.out.with_extension("mcap.tmp");
    let f = std::fs::File::create(&tmp)
        .with_context(|| format!("--out: creating {}", tmp.display()))?;
    let clock = std::time::Instant::now();
    let (w, outcome) = simulate_with_model(o, &site, &model, &ctx, std::io::BufWriter::new(f))?;
    let f =
        w.into_inner().map_err(|e| anyhow!("--out: flushing {}: {}", tmp.display(), e.error()))?;
    f.sync_all().with_context(|| format!("--out: syncing {}", tmp.display()))?;
    std::fs::rename(&tmp, &o.out)
        .with_context(|| format!("--out: renaming {} to {}", tmp.display(), o.out.display()))?;
    let secs = clock.elapsed().as_secs_f64();
    let summary = summary_text(o, &outcome, &cache, secs);
    Ok(SimulateRun { outcome, cache, summary })
}

fn summary_text(
    o: &SimulateOptions,
    out: &SimulateOutcome,
    cache: &std::path::Path,
    secs: f64,
) -> String {
    use std::fmt::Write as _;
    let t = &out.truth;
    let mut s = String::new();
    let dur = out.stats.samples_per_receiver.first().copied().unwrap_or(0) as f64
        / t.receivers.first().map_or(1.0, |r| r.sample_rate_hz);
    let _ = writeln!(
        s,
        "{}: SYNTHETIC recording of site {} ({} passages, {:.0} s from {}, {} receiver(s): {}), {} messages, {:.2} MB, in {secs:.1} s",
        o.out.display(),
        t.site,
        t.passages.len(),
        dur,
        t.settings.start_utc,
        t.receivers.len(),
        t.receivers.iter().map(|r| format!("{} (x = {} m)", r.sensor, r.x_m)).collect::<Vec<_>>().join(", "),
        out.messages,
        out.bytes as f64 / 1e6,
    );
    let _ = writeln!(
        s,
        "  model: {} track, bands {}–{} Hz, transfer cache {} (input hash {})",
        t.settings.variant,
        t.settings.band_lo_hz,
        t.settings.band_hi_hz,
        cache.display(),
        t.model.transfer_cache_input_hash
    );
    let _ = writeln!(
        s,
        "  {:>3}  {:<24} {:>8} {:>4} {:>5} {:>8} {:>9}",
        "#", "pass time (UTC)", "t, s", "tube", "dir", "v, m/s", "rough dB"
    );
    for p in &t.passages {
        let _ = writeln!(
            s,
            "  {:>3}  {:<24} {:>8.2} {:>4} {:>5} {:>8.3} {:>+9.2}",
            p.index,
            p.time_utc,
            p.time_ns.seconds_since(t.settings.start_ns),
            p.tube,
            p.direction.name(),
            p.speed_m_s,
            p.roughness_offset_db
        );
    }
    s
}
