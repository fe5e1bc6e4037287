//! The configuration the daemon runs with: a validated [`ServeConfig`] (the file's schema)
//! resolved once, at load, into absolute paths, a socket address, durations, pacing enums, the
//! alert engine's rules, the storage retention and the sessions of the zenoh parts. Nothing
//! downstream re-parses a string, re-derives a unit or re-joins a path.
//!
//! Paths resolve against the directory of the config file (the bundled default: the bundled
//! data directory, `app::site_path`); the site is `serve --site`, else `$METROVIB_SITE`, else
//! the file's `site`, else the bundled site; the state directory is `state_dir`, else the first entry of `$STATE_DIRECTORY`
//! (systemd's `StateDirectory=`), else `./state`.

use super::calibration::CalibrationConfig;
use super::config::{AtEnd, PacingMode, ServeConfig, ServeConfigError};
use crate::alert::{HealthRules, LevelRules};
use crate::app::site_path;
use crate::sink::alertmanager::AlertmanagerConfig;
use crate::sink::sqlite::Retention;
use crate::source::rolling::RollingConfig;
use crate::source::zenoh::ZenohSourceConfig;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Nanoseconds in a day, for the retention ages.
const DAY_NS: f64 = 86_400e9;
/// Bytes in the config file's MB.
const MB: f64 = 1_048_576.0;

/// The daemon's configuration, resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct ServeSettings {
    /// Site directory (or its site.toml).
    pub site: PathBuf,
    /// Where the SQLite database, event recordings and runtime files go.
    pub state_dir: PathBuf,
    /// Length of one interval value.
    pub interval: Duration,
    /// Shutdown grace time.
    pub grace: Duration,
    /// HTTP listen address.
    pub listen: SocketAddr,
    /// MCAP replay sources.
    pub replay: Vec<ReplaySource>,
    /// The live zenoh source, if configured.
    pub zenoh: Option<LiveSource>,
    /// Thresholds of the level alerts.
    pub level_rules: LevelRules,
    /// Thresholds of the health alerts.
    pub health_rules: HealthRules,
    /// How often the periodic checks (offline, disk, lag) run.
    pub check_every: Duration,
    /// Optional cap on the state directory's size, bytes.
    pub state_cap_bytes: Option<u64>,
    /// Ages after which stored rows are deleted (data time).
    pub retention: Retention,
    /// Where event MCAP files go; `None`: not recorded.
    pub events_dir: Option<PathBuf>,
    /// The alert sinks.
    pub sinks: Sinks,
    /// `[calibration]`.
    pub calibration: CalibrationConfig,
    /// The file as validated, paths resolved: `check-config` prints it, a reload compares it.
    pub file: ServeConfig,
}

/// How a replay source is paced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pacing {
    /// Log time × speed.
    Realtime { speed: f64 },
    /// As fast as the pipeline takes blocks.
    Fast,
}

/// One MCAP replay source.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplaySource {
    /// An MCAP file, or a directory whose `*.mcap` files are replayed in name order.
    pub path: PathBuf,
    pub pacing: Pacing,
    pub at_end: AtEnd,
}

/// The live zenoh source and its optional rolling recording.
#[derive(Debug, Clone, PartialEq)]
pub struct LiveSource {
    pub session: ZenohSourceConfig,
    /// `None`: live blocks are not recorded.
    pub recording: Option<RollingConfig>,
}

/// The configured alert sinks.
#[derive(Debug, Clone, PartialEq)]
pub struct Sinks {
    /// The structured-log sink.
    pub log: bool,
    pub alertmanager: Option<AlertmanagerConfig>,
    /// The zenoh alert sink and the session it publishes through.
    pub zenoh: Option<ZenohSinkSession>,
}

/// Which session the zenoh alert sink publishes through.
#[derive(Debug, Clone, PartialEq)]
pub enum ZenohSinkSession {
    /// The live source's session (`[sources.zenoh]` is configured).
    Source,
    /// A session of its own (peer, no scouting) on the sink's endpoints.
    Own(ZenohSourceConfig),
}

impl ServeSettings {
    /// Reads, validates and resolves a file; relative paths resolve against its directory.
    pub fn load(path: &Path) -> Result<ServeSettings, ServeConfigError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| ServeConfigError::Io { path: path.to_path_buf(), source })?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        ServeSettings::resolve(ServeConfig::parse(&text, path)?, &base, path)
    }

    /// The bundled default, with paths relative to the bundled data directory
    /// (`app::site_path::bundled_root`): it runs from any working directory.
    pub fn bundled() -> Result<ServeSettings, ServeConfigError> {
        let name = Path::new("<bundled serve.toml>");
        let file = ServeConfig::parse(super::config::DEFAULT_CONFIG, name)?;
        let root = site_path::bundled_root().map_err(|e| ServeConfigError::NoSite {
            path: name.to_path_buf(),
            message: format!("{e:#}"),
        })?;
        ServeSettings::resolve(file, &root, name)
    }

    /// Resolves a validated configuration; relative paths are joined to `base`. The site is
    /// `$METROVIB_SITE`, else the file's `site`, else the bundled site; `file` names the
    /// configuration in the error when none exists.
    pub fn resolve(
        mut file: ServeConfig,
        base: &Path,
        name: &Path,
    ) -> Result<ServeSettings, ServeConfigError> {
        let join = |p: &Path| if p.is_absolute() { p.to_path_buf() } else { base.join(p) };
        let site = match (site_path::explicit(None), &file.site) {
            (Some(env), _) => env,
            (None, Some(s)) => join(s),
            (None, None) => {
                site_path::bundled_root().map(|r| r.join(site_path::BUNDLED_SITE)).map_err(|e| {
                    ServeConfigError::NoSite { path: name.to_path_buf(), message: format!("{e:#}") }
                })?
            }
        };
        file.site = Some(site.clone());
        let state_dir = match &file.state_dir {
            Some(d) => join(d),
            None => std::env::var_os("STATE_DIRECTORY")
                .map(|s| {
                    // systemd may pass several colon-separated directories; the first is ours.
                    let s = s.to_string_lossy().to_string();
                    PathBuf::from(s.split(':').next().unwrap_or_default())
                })
                .unwrap_or_else(|| PathBuf::from("state")),
        };
        file.state_dir = Some(state_dir.clone());
        for r in &mut file.sources.replay {
            r.path = join(&r.path);
        }
        if let Some(rec) = file.sources.zenoh.as_mut().and_then(|z| z.recording.as_mut()) {
            rec.dir = rec.dir.as_deref().map(join);
        }
        let replay = file
            .sources
            .replay
            .iter()
            .map(|r| ReplaySource {
                path: r.path.clone(),
                pacing: match r.pacing {
                    PacingMode::Fast => Pacing::Fast,
                    PacingMode::Realtime => Pacing::Realtime { speed: r.speed },
                },
                at_end: r.at_end,
            })
            .collect();
        let zenoh = file.sources.zenoh.as_ref().map(|z| LiveSource {
            session: z.source(),
            recording: z
                .recording
                .as_ref()
                .filter(|r| r.is_enabled())
                .map(|r| r.rolling(&state_dir)),
        });
        let zenoh_sink = file.sinks.zenoh.as_ref().filter(|z| z.enabled).map(|z| {
            if file.sources.zenoh.is_some() {
                ZenohSinkSession::Source
            } else {
                ZenohSinkSession::Own(z.own_session())
            }
        });
        let (a, h, r) = (&file.alerts, &file.health, &file.retention);
        Ok(ServeSettings {
            site,
            interval: Duration::from_secs_f64(file.interval_s),
            grace: Duration::from_secs_f64(file.grace_s),
            listen: file.http.listen,
            replay,
            zenoh,
            level_rules: LevelRules {
                hysteresis_db: a.hysteresis_db,
                hold_s: a.hold_s,
                on_intervals: a.on_intervals,
                on_events: a.on_events,
                per_band: a.per_band,
            },
            health_rules: HealthRules {
                offline_s: h.offline_s,
                clear_after_s: h.clear_after_s,
                disk_min_free_bytes: (h.disk_min_free_mb * MB) as u64,
                lag_max_s: h.lag_max_s,
            },
            check_every: Duration::from_secs_f64(h.check_every_s),
            state_cap_bytes: h.state_cap_mb.map(|m| (m * MB) as u64),
            retention: Retention {
                intervals_ns: (r.intervals_days * DAY_NS) as i64,
                events_ns: (r.events_days * DAY_NS) as i64,
                alerts_ns: (r.alerts_days * DAY_NS) as i64,
                health_ns: (r.health_days * DAY_NS) as i64,
            },
            events_dir: file.events.record_mcap.then(|| state_dir.join("events")),
            sinks: Sinks {
                log: file.sinks.log.enabled,
                alertmanager: file.sinks.alertmanager.clone(),
                zenoh: zenoh_sink,
            },
            calibration: file.calibration.clone(),
            state_dir,
            file,
        })
    }

    /// Uses `site` (`serve --site`) instead of the resolved one.
    pub fn override_site(&mut self, site: PathBuf) {
        self.file.site = Some(site.clone());
        self.site = site;
    }

    /// Overrides the pacing of every replay source (`--speed N`, `--as-fast-as-possible`).
    pub fn override_pacing(&mut self, p: Pacing) {
        for r in &mut self.replay {
            r.pacing = p;
        }
    }

    /// The interval length, s (the analysers' unit).
    pub fn interval_s(&self) -> f64 {
        self.interval.as_secs_f64()
    }

    /// What a reload cannot change without a restart, compared with `running`: the names of
    /// the keys that differ.
    pub fn restart_only_changes(&self, running: &ServeSettings) -> Vec<&'static str> {
        let (a, b) = (&self.file, &running.file);
        [
            ("site", a.site != b.site),
            ("sources", a.sources != b.sources),
            ("http", a.http != b.http),
            ("state_dir", a.state_dir != b.state_dir),
            ("interval_s", a.interval_s != b.interval_s),
            ("sinks", a.sinks != b.sinks),
        ]
        .into_iter()
        .filter_map(|(k, differs)| differs.then_some(k))
        .collect()
    }
}
