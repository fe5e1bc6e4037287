//! The `metrovib serve` configuration file: its TOML schema (every table `deny_unknown_fields`,
//! every key optional with a documented default) and its validation, which reports every
//! problem at once with its key path (the same collector as `site.toml`). The daemon runs with
//! the resolved form, [`ServeSettings`](super::settings::ServeSettings).
//!
//! Sources and sinks are tables of their own so that further kinds (`[sources.zenoh]`,
//! `[sinks.alertmanager]`, `[sinks.zenoh]`) slot in beside them.
//!
//! # Configuration
//!
//! Relative paths in a config file resolve against the file's directory; the bundled default
//! (`calibration/tianjin-line3/serve.toml`) resolves against the working directory. Unknown keys
//! are errors; every problem is reported at once with its key path. `site.toml` is validated by
//! `config::Site` (unknown keys are errors, problems reported at once with key paths, readings of
//! the paper listed as warnings by `check-site`).

use crate::alert::{HealthRules, LevelRules};
use crate::config::problem::Checker;
use crate::config::site::deserialize_collecting;
use crate::config::Problem;
use crate::sink::alertmanager::AlertmanagerConfig;
use crate::source::rolling::{RollingCompression, RollingConfig};
use crate::source::zenoh::{ZenohMode, ZenohSourceConfig};
use serde::{Deserialize, Serialize};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};

/// The bundled default: replay of the bundled recording in real time with the bundled site.
pub const DEFAULT_CONFIG: &str = include_str!("../../../calibration/tianjin-line3/serve.toml");

/// The whole file. Every field has a default, so an empty file is valid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServeConfig {
    /// Site directory (or its site.toml): sensors, criteria, analysis, detection. Absent:
    /// `$METROVIB_SITE`, else the bundled site (`app::site_path`).
    pub site: Option<PathBuf>,
    /// Where the SQLite database, event recordings and runtime files go.
    pub state_dir: Option<PathBuf>,
    /// Length of one interval value, s.
    pub interval_s: f64,
    /// Shutdown grace time: SIGTERM to exit at most this long, s.
    pub grace_s: f64,
    pub http: HttpConfig,
    pub sources: SourcesConfig,
    pub alerts: AlertsConfig,
    pub health: HealthConfig,
    pub retention: RetentionConfig,
    pub events: EventsConfig,
    pub sinks: SinksConfig,
    /// `[calibration]`: continuous calibration (`app::serve::calibration`).
    pub calibration: super::calibration::CalibrationConfig,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HttpConfig {
    /// Listen address; loopback by default. Port 0 picks a free port (written to
    /// `<state_dir>/http.addr`).
    pub listen: SocketAddr,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SourcesConfig {
    /// MCAP replay sources, `[[sources.replay]]`.
    pub replay: Vec<ReplayConfig>,
    /// The live zenoh source, `[sources.zenoh]` (optional).
    pub zenoh: Option<ZenohServeConfig>,
}

/// `[sources.zenoh]`: the keys of [`ZenohSourceConfig`] (same names, defaults and rules) plus the
/// optional `[sources.zenoh.recording]` table. The fields are repeated rather than
/// `#[serde(flatten)]`-ed because serde does not support `flatten` together with
/// `deny_unknown_fields`; [`ZenohServeConfig::source`] maps them back one to one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZenohServeConfig {
    #[serde(default)]
    pub mode: ZenohMode,
    #[serde(default)]
    pub listen: Vec<String>,
    #[serde(default)]
    pub connect: Vec<String>,
    #[serde(default)]
    pub key_expr: Option<String>,
    #[serde(default)]
    pub liveliness_key_expr: Option<String>,
    #[serde(default)]
    pub trains_key_expr: Option<String>,
    #[serde(default = "default_ring_capacity")]
    pub ring_capacity: usize,
    #[serde(default)]
    pub multicast_scouting: bool,
    #[serde(default = "default_imu_block_s")]
    pub imu_block_s: f64,
    /// Rolling MCAP recording of the live blocks (default off).
    #[serde(default)]
    pub recording: Option<LiveRecordingConfig>,
}

fn default_ring_capacity() -> usize {
    crate::source::zenoh::config::DEFAULT_RING_CAPACITY
}

fn default_imu_block_s() -> f64 {
    crate::source::zenoh::config::DEFAULT_IMU_BLOCK_S
}

impl ZenohServeConfig {
    /// The source configuration proper.
    pub fn source(&self) -> ZenohSourceConfig {
        ZenohSourceConfig {
            mode: self.mode,
            listen: self.listen.clone(),
            connect: self.connect.clone(),
            key_expr: self.key_expr.clone(),
            liveliness_key_expr: self.liveliness_key_expr.clone(),
            trains_key_expr: self.trains_key_expr.clone(),
            ring_capacity: self.ring_capacity,
            multicast_scouting: self.multicast_scouting,
            imu_block_s: self.imu_block_s,
        }
    }
}

/// `[sources.zenoh.recording]`: the keys of [`RollingConfig`]; `dir` defaults to
/// `<state_dir>/live` (relative paths: against the config file's directory).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LiveRecordingConfig {
    #[serde(default)]
    pub enabled: Option<bool>,
    #[serde(default)]
    pub dir: Option<PathBuf>,
    #[serde(default)]
    pub max_bytes: Option<u64>,
    #[serde(default)]
    pub max_age_s: Option<u64>,
    #[serde(default)]
    pub compression: Option<RollingCompression>,
    #[serde(default)]
    pub chunk_size_bytes: Option<u64>,
    #[serde(default)]
    pub flush_every_s: Option<u64>,
    #[serde(default)]
    pub retain_bytes: Option<u64>,
}

impl LiveRecordingConfig {
    /// Whether recording is on (`enabled`, default true when the table is present).
    pub fn is_enabled(&self) -> bool {
        self.enabled.unwrap_or(true)
    }

    /// The rolling recorder configuration, `dir` defaulting to `<state_dir>/live`.
    pub fn rolling(&self, state_dir: &Path) -> RollingConfig {
        let dir = self.dir.clone().unwrap_or_else(|| state_dir.join("live"));
        let mut r = RollingConfig::new(&dir);
        if let Some(v) = self.max_bytes {
            r.max_bytes = v;
        }
        if let Some(v) = self.max_age_s {
            r.max_age_s = v;
        }
        if let Some(v) = self.compression {
            r.compression = v;
        }
        if let Some(v) = self.chunk_size_bytes {
            r.chunk_size_bytes = v;
        }
        if let Some(v) = self.flush_every_s {
            r.flush_every_s = v;
        }
        if let Some(v) = self.retain_bytes {
            r.retain_bytes = v;
        }
        r
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReplayConfig {
    /// An MCAP file, or a directory whose `*.mcap` files are replayed in name order.
    pub path: PathBuf,
    /// `realtime` (paced by log time × `speed`) or `fast` (as fast as the analysis goes).
    pub pacing: PacingMode,
    /// Speed factor for `realtime` pacing (2 = twice real time).
    pub speed: f64,
    /// At the end: `stop` (the daemon keeps serving) or `loop` (start again, times shifted).
    pub at_end: AtEnd,
}

/// How a replay source is paced (`sources.replay[].pacing`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PacingMode {
    /// Paced by log time × `speed`.
    Realtime,
    /// As fast as the analysis goes.
    Fast,
}

/// What a replay source does at the end of its files (`sources.replay[].at_end`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AtEnd {
    /// The source ends; the daemon keeps serving.
    Stop,
    /// The files start again, their times shifted to follow on.
    Loop,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AlertsConfig {
    /// Clear when the margin is this far above the raise threshold, dB.
    pub hysteresis_db: f64,
    /// Interval alerts must persist (and clear) for this long, s.
    pub hold_s: f64,
    pub on_intervals: bool,
    pub on_events: bool,
    /// One alert per band for per-band criteria.
    pub per_band: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HealthConfig {
    /// Sensor offline after this long without data, s.
    pub offline_s: f64,
    /// Health alerts clear after the condition has been absent this long, s.
    pub clear_after_s: f64,
    /// Disk alert below this much free space on the state directory, MB.
    pub disk_min_free_mb: f64,
    /// Optional cap on the state directory's size, MB: free space counts as at most
    /// cap − used (for small dedicated budgets, and to test the disk alert).
    pub state_cap_mb: Option<f64>,
    /// Lag alert when the analysis runs this far behind its input, s.
    pub lag_max_s: f64,
    /// How often the periodic checks (offline, disk, lag) run, s.
    pub check_every_s: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RetentionConfig {
    pub intervals_days: f64,
    pub events_days: f64,
    pub alerts_days: f64,
    pub health_days: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EventsConfig {
    /// Write an MCAP file per pass-by event (raw blocks pre- to post-trigger + derived topics).
    pub record_mcap: bool,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SinksConfig {
    pub log: LogSinkConfig,
    /// `[sinks.alertmanager]` (optional): Alertmanager API v2.
    pub alertmanager: Option<AlertmanagerConfig>,
    /// `[sinks.zenoh]` (optional): alerts published on `vib/<site>/alerts`.
    pub zenoh: Option<ZenohSinkConfig>,
}

/// `[sinks.zenoh]`: publishes every notification as JSON on `vib/<site>/alerts`, through the
/// zenoh source's session; without `[sources.zenoh]` the sink opens a session of its own from
/// `listen`/`connect` (which must then name at least one endpoint).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZenohSinkConfig {
    #[serde(default = "default_true")]
    pub enabled: bool,
    /// Only without `[sources.zenoh]`: endpoints of the sink's own session.
    #[serde(default)]
    pub listen: Vec<String>,
    #[serde(default)]
    pub connect: Vec<String>,
}

fn default_true() -> bool {
    true
}

impl ZenohSinkConfig {
    /// The session configuration of a sink without a zenoh source (peer, no scouting).
    pub fn own_session(&self) -> ZenohSourceConfig {
        ZenohSourceConfig {
            listen: self.listen.clone(),
            connect: self.connect.clone(),
            ..ZenohSourceConfig::default()
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LogSinkConfig {
    pub enabled: bool,
}

impl Default for ServeConfig {
    fn default() -> Self {
        ServeConfig {
            site: None,
            state_dir: None,
            interval_s: 10.0,
            grace_s: 10.0,
            http: HttpConfig::default(),
            sources: SourcesConfig::default(),
            alerts: AlertsConfig::default(),
            health: HealthConfig::default(),
            retention: RetentionConfig::default(),
            events: EventsConfig::default(),
            sinks: SinksConfig::default(),
            calibration: Default::default(),
        }
    }
}

impl Default for HttpConfig {
    fn default() -> Self {
        HttpConfig { listen: SocketAddr::from(([127, 0, 0, 1], 9464)) }
    }
}

impl Default for ReplayConfig {
    fn default() -> Self {
        ReplayConfig {
            path: PathBuf::new(),
            pacing: PacingMode::Realtime,
            speed: 1.0,
            at_end: AtEnd::Stop,
        }
    }
}

impl Default for AlertsConfig {
    fn default() -> Self {
        let l = LevelRules::default();
        AlertsConfig {
            hysteresis_db: l.hysteresis_db,
            hold_s: l.hold_s,
            on_intervals: l.on_intervals,
            on_events: l.on_events,
            per_band: l.per_band,
        }
    }
}

impl Default for HealthConfig {
    fn default() -> Self {
        let h = HealthRules::default();
        HealthConfig {
            offline_s: h.offline_s,
            clear_after_s: h.clear_after_s,
            disk_min_free_mb: (h.disk_min_free_bytes >> 20) as f64,
            state_cap_mb: None,
            lag_max_s: h.lag_max_s,
            check_every_s: 1.0,
        }
    }
}

impl Default for RetentionConfig {
    fn default() -> Self {
        RetentionConfig {
            intervals_days: 30.0,
            events_days: 365.0,
            alerts_days: 365.0,
            health_days: 90.0,
        }
    }
}

impl Default for EventsConfig {
    fn default() -> Self {
        EventsConfig { record_mcap: true }
    }
}

impl Default for LogSinkConfig {
    fn default() -> Self {
        LogSinkConfig { enabled: true }
    }
}

/// Why a serve configuration was rejected.
#[derive(Debug, thiserror::Error)]
pub enum ServeConfigError {
    #[error("cannot read serve configuration {}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("serve configuration {} is not valid toml: {message}", path.display())]
    Syntax { path: PathBuf, message: String },
    #[error("serve configuration {}: {message}", path.display())]
    NoSite { path: PathBuf, message: String },
    #[error("invalid serve configuration {}: {} problem(s):\n{}", path.display(), problems.len(),
        problems.iter().map(|p| format!("  {p}")).collect::<Vec<_>>().join("\n"))]
    Invalid { path: PathBuf, problems: Vec<Problem> },
}

impl ServeConfig {
    /// Parses and validates `text`; `file` names it in messages.
    pub fn parse(text: &str, file: &Path) -> Result<ServeConfig, ServeConfigError> {
        let value: toml::Value = toml::from_str(text).map_err(|e| ServeConfigError::Syntax {
            path: file.to_path_buf(),
            message: e.to_string(),
        })?;
        let mut ck = Checker::default();
        let cfg: Option<ServeConfig> = deserialize_collecting(value, &mut ck);
        if let Some(c) = &cfg {
            c.check(&mut ck);
        }
        match cfg {
            Some(c) if ck.problems.is_empty() => Ok(c),
            _ => Err(ServeConfigError::Invalid { path: file.to_path_buf(), problems: ck.problems }),
        }
    }

    fn check(&self, ck: &mut Checker) {
        ck.positive("interval_s", self.interval_s);
        self.calibration.check(ck);
        ck.positive("grace_s", self.grace_s);
        for (i, r) in self.sources.replay.iter().enumerate() {
            let p = format!("sources.replay[{i}]");
            if r.path.as_os_str().is_empty() {
                ck.err(&format!("{p}.path"), "must name an MCAP file or a directory");
            }
            ck.positive(&format!("{p}.speed"), r.speed);
        }
        if let Some(z) = &self.sources.zenoh {
            report(ck, "sources.zenoh.", z.source().validate_at("sources.zenoh."));
            if let Some(rec) = &z.recording {
                let base = Path::new("<state_dir>");
                let problems = rec.rolling(base).validate();
                report(ck, "sources.zenoh.recording.", problems);
            }
        }
        if let Some(am) = &self.sinks.alertmanager {
            report(ck, "sinks.alertmanager.", am.validate());
        }
        if let Some(zs) = self.sinks.zenoh.as_ref().filter(|z| z.enabled) {
            if self.sources.zenoh.is_some() {
                if !zs.listen.is_empty() || !zs.connect.is_empty() {
                    ck.err(
                        "sinks.zenoh",
                        "listen/connect are only for a sink without [sources.zenoh]; the \
                         source's session is used (remove them)",
                    );
                }
            } else if zs.listen.is_empty() && zs.connect.is_empty() {
                ck.err(
                    "sinks.zenoh",
                    "without [sources.zenoh] the zenoh sink needs its own session: set \
                     sinks.zenoh.connect (or listen), or configure [sources.zenoh]",
                );
            } else {
                report(ck, "sinks.zenoh.", zs.own_session().validate_at("sinks.zenoh."));
            }
        }
        ck.non_negative("alerts.hysteresis_db", self.alerts.hysteresis_db);
        ck.non_negative("alerts.hold_s", self.alerts.hold_s);
        ck.positive("health.offline_s", self.health.offline_s);
        ck.non_negative("health.clear_after_s", self.health.clear_after_s);
        ck.non_negative("health.disk_min_free_mb", self.health.disk_min_free_mb);
        if let Some(c) = self.health.state_cap_mb {
            ck.positive("health.state_cap_mb", c);
        }
        ck.positive("health.lag_max_s", self.health.lag_max_s);
        ck.positive("health.check_every_s", self.health.check_every_s);
        for (k, v) in [
            ("retention.intervals_days", self.retention.intervals_days),
            ("retention.events_days", self.retention.events_days),
            ("retention.alerts_days", self.retention.alerts_days),
            ("retention.health_days", self.retention.health_days),
        ] {
            ck.positive(k, v);
        }
    }

    /// The effective configuration as TOML (defaults filled in).
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string_pretty(self)
    }
}

/// Adds problems of the form `<key>: <message>` (from the `validate` functions of the parts) to
/// the checker; keys without `prefix` get it prepended.
fn report(ck: &mut Checker, prefix: &str, problems: Vec<String>) {
    for p in problems {
        let (key, msg) = p.split_once(": ").unwrap_or((prefix.trim_end_matches('.'), &p));
        let key = if key.starts_with(prefix) { key.to_string() } else { format!("{prefix}{key}") };
        ck.err(&key, msg.to_string());
    }
}
