//! `metrovib simulate`: synthetic site recordings from the full-chain model.
//!
//! Resolves the options against the site (receivers, variant, speed, band range) and the
//! transfer cache, plans the timetable (`model::sim::timetable`), builds the ground truth
//! ([`truth::SimTruth`]) and hands the writing to [`engine::write_simulation`] with the
//! full-chain passage model ([`chain_model::ChainModel`]). The output is an AccelBlock MCAP
//! file labelled synthetic everywhere: channel metadata `synthetic=true`, the
//! `metrovib.truth` Metadata record, the `/vib/<site>/trains` channel (also `synthetic`).

pub mod chain_model;
pub mod cli;
pub mod engine;
mod run;
pub mod truth;

pub use run::{parse_variant, run, SimulateRun};

use crate::config::Site;
use crate::model::sim::ambient::AmbientSpec;
use crate::model::sim::timetable::{
    parse_timetable, plan, PlannedPassage, RoughnessTrend, Schedule, TimetableSpec, Tubes,
};
use crate::source::csv_time::parse_datetime;
use crate::source::mcap_write::{RecordingWriter, SensorConstants, WriterOptions};
use crate::units::TimestampNs;
use anyhow::{anyhow, Context, Result};
use engine::{EngineStats, Frame, PassageModel, ReceiverPlan};
use std::path::PathBuf;
use truth::{
    ModelTruth, PassageTruth, ReceiverTruth, SimSettings, SimTruth, TRUTH_METADATA_NAME,
    TRUTH_SCHEMA,
};

/// Default recording start (fixed, so that files never depend on the clock): a weekday
/// morning at the paper's site, 2023-11-29 08:00:00 UTC.
pub const DEFAULT_START_UTC: &str = "2023-11-29T08:00:00Z";
/// Default ADC step: 2^-23 m/s² (a 24-bit converter over ±1 m/s² ≈ ±0.1 g, close to the
/// AS0130's 0.12 g range). Also lets zstd compress the samples' low mantissa bytes.
pub const DEFAULT_QUANTUM_M_S2: f64 = 1.0 / 8_388_608.0;

/// Every option of `metrovib simulate` (CLI defaults in `main.rs` mirror [`Default`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateOptions {
    pub site: PathBuf,
    pub out: PathBuf,
    pub passages: usize,
    pub seed: u64,
    /// Recording start, UTC (`YYYY-MM-DDTHH:MM:SS[.f]Z`).
    pub start_utc: String,
    pub headway_s: f64,
    pub headway_jitter_s: f64,
    /// Timetable file (`offset_s[,tube]` per line) instead of the headway.
    pub timetable: Option<PathBuf>,
    pub tubes: Tubes,
    /// None: the site's speed.
    pub speed_m_s: Option<f64>,
    pub speed_scatter: f64,
    /// None: `ordinary` (the measured site is an ordinary-track section).
    pub variant: Option<String>,
    pub trend_db_per_passage: f64,
    pub trend_from_passage: usize,
    /// A roughness step after `trend_from_passage`, dB.
    pub step_db: f64,
    /// None: no ambient at all.
    pub ambient: Option<AmbientSpec>,
    /// None: the site's `[[sensors]]`. Entries: a sensor id, or `x=<metres>` for a cache
    /// receiver.
    pub receivers: Option<Vec<String>>,
    /// None: each receiver's axes (a site sensor's configured axes, `z,x` for an `x=` receiver).
    /// Some: these axes (`z` and/or `x`) for every receiver; `z` alone halves the file.
    pub axes: Option<Vec<String>>,
    /// None: the transfer cache's range.
    pub band_lo_hz: Option<f64>,
    pub band_hi_hz: Option<f64>,
    pub lines_per_band: usize,
    pub lead_in_s: f64,
    pub tail_s: f64,
    pub quantum_m_s2: Option<f64>,
    pub taper_s: f64,
    pub progress: bool,
    /// Track solver of the passages (default: the reduced one).
    pub solver: crate::app::solver_choice::SolverChoice,
}

impl Default for SimulateOptions {
    fn default() -> Self {
        SimulateOptions {
            site: PathBuf::from("calibration/tianjin-line3"),
            out: PathBuf::from("recordings/simulated-synthetic.mcap"),
            passages: 10,
            seed: 1,
            start_utc: DEFAULT_START_UTC.to_string(),
            headway_s: 120.0,
            headway_jitter_s: 10.0,
            timetable: None,
            tubes: Tubes::Both,
            speed_m_s: None,
            speed_scatter: 0.05,
            variant: None,
            trend_db_per_passage: 0.0,
            trend_from_passage: 1,
            step_db: 0.0,
            ambient: Some(AmbientSpec::default()),
            receivers: None,
            axes: None,
            band_lo_hz: None,
            band_hi_hz: None,
            lines_per_band: 2,
            lead_in_s: 40.0,
            tail_s: 40.0,
            quantum_m_s2: Some(DEFAULT_QUANTUM_M_S2),
            taper_s: 1.0,
            progress: false,
            solver: Default::default(),
        }
    }
}

/// The outcome of a run.
#[derive(Debug, Clone)]
pub struct SimulateOutcome {
    pub truth: SimTruth,
    pub stats: EngineStats,
    pub messages: u64,
    pub bytes: u64,
}

/// Resolves `--receivers` against the site's sensors and the model's receivers.
pub fn resolve_receivers(
    site: &Site,
    wanted: Option<&[String]>,
    axes_override: Option<&[String]>,
    model_x_m: &[f64],
) -> Result<Vec<ReceiverPlan>> {
    let axes_override: Option<Vec<String>> = match axes_override {
        Some(list) => {
            let mut v: Vec<String> = Vec::new();
            for a in list {
                let a = a.trim().to_ascii_lowercase();
                if a != "z" && a != "x" {
                    return Err(anyhow!(
                        "--axes: {a:?} is not an axis the ground model computes (z or x)"
                    ));
                }
                if v.contains(&a) {
                    return Err(anyhow!("--axes: {a:?} is listed twice"));
                }
                v.push(a);
            }
            if v.is_empty() {
                return Err(anyhow!("--axes: give at least one of z, x"));
            }
            Some(v)
        }
        None => None,
    };
    let find = |x: f64| model_x_m.iter().position(|m| (m - x).abs() < 1e-3);
    let listing = || model_x_m.iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(", ");
    let names: Vec<String> = match wanted {
        Some(w) => w.to_vec(),
        None => site.sensors.iter().map(|s| s.id.clone()).collect(),
    };
    if names.is_empty() {
        return Err(anyhow!("--receivers: none given and the site has no [[sensors]]"));
    }
    let mut out: Vec<ReceiverPlan> = Vec::new();
    for name in names {
        let name = name.trim().to_string();
        let (sensor, x_m, position, fs, axes, model) = if let Some(x) = name.strip_prefix("x=") {
            let x: f64 = x.parse().map_err(|_| {
                anyhow!("--receivers: {name:?}: `x=` needs a distance in metres, e.g. x=24")
            })?;
            (
                format!("x{x}"),
                x,
                [x, 0.0, 0.0],
                1024.0,
                vec!["z".into(), "x".into()],
                "synthetic receiver".to_string(),
            )
        } else {
            let s = site.sensor(&name).ok_or_else(|| {
                anyhow!(
                    "--receivers: unknown receiver {name:?} (the site's sensors: {}; or x=<metres> for a transfer-cache receiver at {} m)",
                    site.sensors.iter().map(|s| s.id.as_str()).collect::<Vec<_>>().join(", "),
                    listing()
                )
            })?;
            let mut axes: Vec<String> = Vec::new();
            for a in &s.profile.axes {
                let n = match a {
                    crate::config::Axis::Z => "z",
                    crate::config::Axis::X => "x",
                    crate::config::Axis::Y => continue,
                };
                axes.push(n.to_string());
            }
            if axes.is_empty() {
                axes.push("z".into());
            }
            (
                s.id.clone(),
                s.position_m[0],
                s.position_m,
                s.profile.sample_rate_hz.unwrap_or(1024.0),
                axes,
                s.profile.model.clone(),
            )
        };
        let idx = find(x_m).ok_or_else(|| {
            anyhow!(
                "--receivers: receiver {sensor:?} at x = {x_m} m is not in the transfer cache (its receivers are at {} m)",
                listing()
            )
        })?;
        let axes = axes_override.clone().unwrap_or(axes);
        if out.iter().any(|r| r.truth.sensor == sensor) {
            return Err(anyhow!("--receivers: {sensor:?} is listed twice"));
        }
        let mut c = SensorConstants {
            position_m: Some(position),
            unit: Some("m/s^2".into()),
            ..Default::default()
        };
        c.extra.insert("synthetic".into(), "true".into());
        c.extra.insert("generator".into(), "metrovib simulate".into());
        c.extra.insert("model".into(), format!("{model} (SYNTHETIC: simulated by metrovib)"));
        c.extra.insert("sample_rate_hz".into(), format!("{fs}"));
        c.extra.insert("axes".into(), axes.join(","));
        c.extra.insert("distance_from_centreline_m".into(), format!("{x_m}"));
        let topic = RecordingWriter::<std::io::Cursor<Vec<u8>>>::topic(&site.id, &sensor);
        out.push(ReceiverPlan {
            truth: ReceiverTruth { sensor, topic, x_m, sample_rate_hz: fs, axes },
            model_index: idx,
            constants: c,
        });
    }
    Ok(out)
}

/// The timetable spec of the options.
pub fn timetable_spec(
    o: &SimulateOptions,
    start: TimestampNs,
    nominal_speed_m_s: f64,
    record_s: f64,
    n_tubes: usize,
) -> Result<TimetableSpec> {
    let schedule = match &o.timetable {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("--timetable: reading {}", p.display()))?;
            Schedule::Offsets(parse_timetable(&text)?)
        }
        None => Schedule::Headway { headway_s: o.headway_s, jitter_s: o.headway_jitter_s },
    };
    Ok(TimetableSpec {
        n_passages: o.passages,
        start,
        lead_in_s: o.lead_in_s,
        schedule,
        tubes: o.tubes,
        n_tubes,
        nominal_speed_m_s,
        speed_scatter: o.speed_scatter,
        trend: RoughnessTrend {
            db_per_passage: o.trend_db_per_passage,
            from_passage: o.trend_from_passage,
            step_db: o.step_db,
        },
        record_s,
        seed: o.seed,
    })
}

/// Parses `--start`.
pub fn parse_start(s: &str) -> Result<TimestampNs> {
    parse_datetime(s.trim(), &crate::source::csv_time::LocalTime::Utc)
        .ok_or_else(|| anyhow!("--start: {s:?} is not a UTC date-time like {DEFAULT_START_UTC}"))
}

/// What the model side contributes besides the passages themselves.
#[derive(Debug, Clone)]
pub struct ModelContext {
    /// Lateral positions of the model's receivers, m.
    pub receivers_x_m: Vec<f64>,
    pub n_tubes: usize,
    pub nominal_speed_m_s: f64,
    pub variant: String,
    /// Band range of the passages, Hz.
    pub band: (f64, f64),
    pub truth: ModelTruth,
}

/// Everything but the model: plans the passages, builds the truth and writes the recording
/// into `sink` (`o.out` names it in errors).
pub fn simulate_with_model<W: std::io::Write + std::io::Seek>(
    o: &SimulateOptions,
    site: &Site,
    model: &dyn PassageModel,
    ctx: &ModelContext,
    sink: W,
) -> Result<(W, SimulateOutcome)> {
    let (model_x_m, n_tubes, nominal_speed_m_s) =
        (&ctx.receivers_x_m[..], ctx.n_tubes, ctx.nominal_speed_m_s);
    let (variant, band, model_truth) = (ctx.variant.as_str(), ctx.band, ctx.truth.clone());
    if o.passages == 0 {
        return Err(anyhow!("--passages: must be at least 1"));
    }
    if !(o.tail_s.is_finite() && o.tail_s >= 0.0) {
        return Err(anyhow!("--tail: {} must be ≥ 0", o.tail_s));
    }
    if !(o.taper_s.is_finite() && o.taper_s >= 0.0 && o.taper_s < model.record_s() / 4.0) {
        return Err(anyhow!("--taper: {} s must be in [0, record/4)", o.taper_s));
    }
    let receivers = resolve_receivers(site, o.receivers.as_deref(), o.axes.as_deref(), model_x_m)?;
    let start = parse_start(&o.start_utc)?;
    let spec = timetable_spec(o, start, nominal_speed_m_s, model.record_s(), n_tubes)?;
    let planned: Vec<PlannedPassage> = plan(&spec)?;
    let passages: Vec<PassageTruth> = planned
        .iter()
        .map(|p| {
            let rs = model.pass_time_in_record_s(p.speed_m_s);
            PassageTruth {
                index: p.index,
                train: format!("SIM{:04}", p.index),
                time_ns: p.time_ns,
                time_utc: p.time_ns.to_utc_string(),
                record_start_ns: p.time_ns.add_seconds(-rs),
                tube: p.tube,
                direction: p.direction,
                speed_m_s: p.speed_m_s,
                seed: p.seed,
                variant: variant.to_string(),
                roughness_offset_db: p.roughness_offset_db,
                fra_k: model_truth.fra_k_site * 10f64.powf(p.roughness_offset_db / 10.0),
            }
        })
        .collect();
    if let Some(p) = passages.iter().find(|p| p.record_start_ns < start) {
        return Err(anyhow!(
            "--lead-in: passage {}'s record would start {:.1} s before the recording start; lengthen the lead-in",
            p.index,
            start.seconds_since(p.record_start_ns)
        ));
    }
    let end_s = passages
        .iter()
        .map(|p| {
            (p.time_ns.seconds_since(start) + o.tail_s)
                .max(p.record_start_ns.seconds_since(start) + model.record_s())
        })
        .fold(0.0, f64::max);
    let duration_s = end_s.ceil();
    let settings = SimSettings {
        passages: o.passages,
        seed: o.seed,
        start_ns: start,
        start_utc: start.to_utc_string(),
        lead_in_s: o.lead_in_s,
        tail_s: o.tail_s,
        schedule: spec.schedule.clone(),
        tubes: o.tubes,
        nominal_speed_m_s,
        speed_scatter: o.speed_scatter,
        variant: variant.to_string(),
        roughness_trend: spec.trend,
        ambient: o.ambient,
        band_lo_hz: band.0,
        band_hi_hz: band.1,
        lines_per_band: o.lines_per_band,
        quantum_m_s2: o.quantum_m_s2,
        taper_s: o.taper_s,
        solver: o.solver.solver().name().to_string(),
    };
    let truth = SimTruth {
        schema: TRUTH_SCHEMA.to_string(),
        synthetic: true,
        generator: "metrovib simulate".to_string(),
        metrovib_version: env!("CARGO_PKG_VERSION").to_string(),
        site: site.id.clone(),
        settings,
        model: model_truth,
        receivers: receivers.iter().map(|r| r.truth.clone()).collect(),
        passages,
    };
    let frame = Frame {
        site: site.id.clone(),
        t0: start,
        duration_s,
        ambient: o.ambient,
        seed: o.seed,
        quantum_m_s2: o.quantum_m_s2,
        taper_s: o.taper_s,
        progress: o.progress,
    };
    let mut w =
        RecordingWriter::new(sink, &o.out.display().to_string(), &WriterOptions::default())?;
    w.write_metadata(TRUTH_METADATA_NAME, &truth.to_metadata()?)?;
    let stats =
        engine::write_simulation(&mut w, model, &frame, &receivers, &planned, &truth.passages)?;
    let (mut sink, summary) = w.finish_into_inner()?;
    let bytes = sink.stream_position()?;
    Ok((sink, SimulateOutcome { truth, stats, messages: summary.messages, bytes }))
}
