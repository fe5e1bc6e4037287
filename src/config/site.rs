//! The validated [`Site`] and [`Site::load`]: read `site.toml`, collect every unknown key and
//! every semantic problem, and build the checked, derived site description.
//!
//! Loading runs in three passes so that one error lists everything (style §4 rule 6):
//! 1. TOML syntax (`toml::Value`); a syntax error stops here, since nothing after it is known.
//! 2. Schema: deserialize into the raw structs (all `deny_unknown_fields`); each unknown key or
//!    mistyped value is recorded with its key path and removed, and deserialization retried, so
//!    that all unknown keys are reported at once and semantic checks still run.
//! 3. Semantics: ranges, cross-references (criterion ids, Nyquist), consistency warnings.

use super::model::{check_model, RawModelSite};
use super::problem::{Checker, ConfigError, Problem};
use super::sensor::{self, RawProfile, RawSensor, Sensor, SensorProfile};
use super::settings::{self, AnalysisSettings, DetectionSettings, RawAnalysis, RawDetection};
use crate::model::site::ModelSite;
use serde::de::DeserializeOwned;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The file name looked up when `Site::load` is given a directory.
pub const SITE_FILE: &str = "site.toml";

/// The schema version this code reads.
pub const SCHEMA_VERSION: u32 = 1;

/// The settings a command uses when no site is given (`analyze`): the bundled site's analysis
/// and detection settings, no sensors, and a default profile without criteria (levels only,
/// nothing assessed).
pub const BUILTIN_SITE: &str = r#"schema_version = 1
[site]
id = "none"
name = "no site given: built-in analysis settings, no criteria"
[analysis]
window_s = 1.0
overlap = 0.75
band_lo_hz = 1.0
band_hi_hz = 200.0
method = "hybrid"
vlz_weighting = "iso2631_1985"
[detection]
threshold_db = 10.0
hysteresis_db = 3.0
background_tau_s = 30.0
level_tau_s = 1.0
min_duration_s = 3.0
max_duration_s = 60.0
pre_roll_s = 2.0
post_roll_s = 2.0
[default_sensor]
model = "unknown"
axes = ["z"]
scale_to_si = 1.0
criteria = []
"#;

/// Default warning margin when neither the assignment nor `[criteria]` gives one, dB.
pub const DEFAULT_WARNING_MARGIN_DB: f64 = 3.0;

/// A validated site.
#[derive(Debug, Clone, PartialEq)]
pub struct Site {
    /// Site id, e.g. `tianjin-line3`.
    pub id: String,
    /// Human name.
    pub name: String,
    /// Directory holding `site.toml` (snapshots go under it).
    pub dir: PathBuf,
    /// The file that was loaded.
    pub file: PathBuf,
    /// Configured sensors, sorted by id.
    pub sensors: Vec<Sensor>,
    /// Profile for channels that match no configured sensor.
    pub default_sensor: SensorProfile,
    /// Band analysis settings.
    pub analysis: AnalysisSettings,
    /// Pass-by detection settings.
    pub detection: DetectionSettings,
    /// The physical model description; `None` for a monitoring-only site (use
    /// [`Site::model`], which names what is missing).
    pub model_site: Option<ModelSite>,
    /// Non-fatal findings (paper inconsistencies etc.), sorted by key path.
    pub warnings: Vec<Problem>,
}

/// The sensor (if any) and the profile that apply to a topic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorMatch<'a> {
    /// The configured sensor, or `None` when the default profile applies.
    pub sensor: Option<&'a Sensor>,
    /// The profile to use (the sensor's, or the site default).
    pub profile: &'a SensorProfile,
}

impl Site {
    /// Load and validate `path`, which is either a `site.toml` or a directory containing one.
    pub fn load(path: &Path) -> Result<Site, ConfigError> {
        let file = if path.is_dir() { path.join(SITE_FILE) } else { path.to_path_buf() };
        let text = std::fs::read_to_string(&file)
            .map_err(|source| ConfigError::Io { path: file.clone(), source })?;
        let dir = file.parent().map(Path::to_path_buf).unwrap_or_default();
        Site::from_toml_str(&text, &file, &dir)
    }

    /// Validate configuration text; `file` and `dir` are recorded and used in messages.
    pub fn from_toml_str(text: &str, file: &Path, dir: &Path) -> Result<Site, ConfigError> {
        let value: toml::Value = toml::from_str(text).map_err(|e| ConfigError::Syntax {
            path: file.to_path_buf(),
            message: e.to_string(),
        })?;
        let mut ck = Checker::default();
        let raw: Option<RawSiteFile> = deserialize_collecting(value, &mut ck);
        let invalid =
            |ck: Checker| ConfigError::Invalid { path: file.to_path_buf(), problems: ck.problems };
        let Some(raw) = raw else { return Err(invalid(ck)) };
        if raw.schema_version != SCHEMA_VERSION {
            ck.err(
                "schema_version",
                format!("{} is not supported (expected {SCHEMA_VERSION})", raw.schema_version),
            );
        }
        if raw.site.id.trim().is_empty() {
            ck.err("site.id", "must not be empty");
        }
        let margin = raw.criteria.default_warning_margin_db.unwrap_or(DEFAULT_WARNING_MARGIN_DB);
        ck.non_negative("criteria.default_warning_margin_db", margin);
        let analysis = settings::analysis(&raw.analysis, &mut ck);
        let detection = settings::detection(&raw.detection, &mut ck);
        let default_sensor =
            sensor::default_profile(&raw.default_sensor, analysis.as_ref(), margin, &mut ck);
        let sensors = sensor::sensors(raw.sensors, analysis.as_ref(), margin, &mut ck);
        let model = raw.model.map(ModelSite::from);
        if let Some(m) = &model {
            check_model(m, &mut ck);
        }
        match (analysis, detection) {
            (Some(analysis), Some(detection)) if ck.problems.is_empty() => {
                let mut warnings = ck.warnings;
                warnings.sort();
                Ok(Site {
                    id: raw.site.id,
                    name: raw.site.name,
                    dir: dir.to_path_buf(),
                    file: file.to_path_buf(),
                    sensors,
                    default_sensor,
                    analysis,
                    detection,
                    model_site: model,
                    warnings,
                })
            }
            _ => Err(invalid(ck)),
        }
    }

    /// The built-in settings ([`BUILTIN_SITE`]) for commands run without a site.
    pub fn builtin() -> Result<Site, ConfigError> {
        Site::from_toml_str(BUILTIN_SITE, Path::new("<built-in defaults>"), Path::new(""))
    }

    /// The sensor whose topic is `topic`, falling back to the default profile.
    pub fn sensor_for_topic(&self, topic: &str) -> SensorMatch<'_> {
        match self.sensors.iter().find(|s| s.topic == topic) {
            Some(s) => SensorMatch { sensor: Some(s), profile: &s.profile },
            None => SensorMatch { sensor: None, profile: &self.default_sensor },
        }
    }

    /// The physical model, or the error that names the missing `[model]` sections.
    pub fn model(&self) -> Result<&ModelSite, ConfigError> {
        self.model_site.as_ref().ok_or_else(|| ConfigError::NoModel { path: self.file.clone() })
    }

    /// The sensor with this id.
    pub fn sensor(&self, id: &str) -> Option<&Sensor> {
        self.sensors.iter().find(|s| s.id == id)
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSiteFile {
    schema_version: u32,
    site: RawSiteMeta,
    analysis: RawAnalysis,
    detection: RawDetection,
    #[serde(default)]
    criteria: RawCriteriaDefaults,
    default_sensor: RawProfile,
    #[serde(default)]
    sensors: Vec<RawSensor>,
    #[serde(default)]
    model: Option<RawModelSite>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSiteMeta {
    id: String,
    name: String,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCriteriaDefaults {
    #[serde(default)]
    default_warning_margin_db: Option<f64>,
}

/// Upper bound on schema retries (each removes one offending key).
const MAX_SCHEMA_PROBLEMS: usize = 200;

/// Deserialize `value` as `T`, recording every unknown key (and mistyped value) with its path.
/// Offending keys are removed and deserialization retried; returns `None` if a problem cannot
/// be removed (e.g. a missing required key), after recording it.
pub(crate) fn deserialize_collecting<T: DeserializeOwned>(
    mut value: toml::Value,
    ck: &mut Checker,
) -> Option<T> {
    let mut removed: Vec<String> = Vec::new();
    for _ in 0..MAX_SCHEMA_PROBLEMS {
        let err = match serde_path_to_error::deserialize::<_, T>(value.clone()) {
            Ok(t) => return Some(t),
            Err(e) => e,
        };
        let segments: Vec<Seg> = err.path().iter().filter_map(Seg::from_serde).collect();
        // toml appends "\nin `path`" to messages; the path is rendered separately.
        let message = err.inner().to_string().lines().next().unwrap_or_default().trim().to_string();
        let parent = render_path(&segments);
        if let Some(key) = backticked_after(&message, "unknown field ") {
            // serde_path_to_error points at the unknown key itself for maps it tracks.
            let (table_path, full) = if segments.last() == Some(&Seg::Key(key.clone())) {
                (segments[..segments.len() - 1].to_vec(), parent.clone())
            } else {
                let mut full = segments.clone();
                full.push(Seg::Key(key.clone()));
                (segments.clone(), render_path(&full))
            };
            let expected = message.split_once(", expected ").map(|(_, e)| e).unwrap_or("");
            ck.err(&full, format!("unknown key (expected {expected})"));
            let mut with_key = table_path.clone();
            with_key.push(Seg::Key(key));
            if !remove(&mut value, &with_key) {
                return None;
            }
            removed.push(full);
        } else if let Some(key) = backticked_after(&message, "missing field ") {
            let mut full = segments.clone();
            full.push(Seg::Key(key));
            let full = render_path(&full);
            if !removed.contains(&full) {
                ck.err(&full, "required key is missing");
            }
            return None;
        } else {
            ck.err(&parent, message);
            if segments.is_empty() || !remove(&mut value, &segments) {
                return None;
            }
            removed.push(parent);
        }
    }
    ck.err("", "too many schema problems; stopped");
    None
}

#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

impl Seg {
    fn from_serde(s: &serde_path_to_error::Segment) -> Option<Seg> {
        match s {
            serde_path_to_error::Segment::Map { key } => Some(Seg::Key(key.clone())),
            serde_path_to_error::Segment::Seq { index } => Some(Seg::Index(*index)),
            _ => None,
        }
    }
}

fn render_path(segments: &[Seg]) -> String {
    let mut out = String::new();
    for s in segments {
        match s {
            Seg::Key(k) => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(k);
            }
            Seg::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

/// The text between the backticks that follow `prefix` in `message`.
fn backticked_after(message: &str, prefix: &str) -> Option<String> {
    let rest = message.split_once(prefix)?.1.strip_prefix('`')?;
    Some(rest.split_once('`')?.0.to_string())
}

/// Remove the value at `path` from `root`; false if the path does not exist.
fn remove(root: &mut toml::Value, path: &[Seg]) -> bool {
    let Some((last, parents)) = path.split_last() else { return false };
    let mut cur = root;
    for s in parents {
        let next = match (s, cur) {
            (Seg::Key(k), toml::Value::Table(t)) => t.get_mut(k),
            (Seg::Index(i), toml::Value::Array(a)) => a.get_mut(*i),
            _ => None,
        };
        match next {
            Some(n) => cur = n,
            None => return false,
        }
    }
    match (last, cur) {
        (Seg::Key(k), toml::Value::Table(t)) => t.remove(k).is_some(),
        // Removing an array element would shift indices; replace is impossible without the
        // type, so give up on element-level type errors.
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_site_is_valid_and_assesses_nothing() {
        let s = Site::builtin().unwrap_or_else(|e| panic!("{e}"));
        assert!(s.sensors.is_empty() && s.default_sensor.criteria.is_empty());
        assert!(s.model_site.is_none() && s.warnings.is_empty());
    }

    #[test]
    fn path_helpers() {
        let segs = vec![Seg::Key("model".into()), Seg::Key("layers".into()), Seg::Index(2)];
        assert_eq!(render_path(&segs), "model.layers[2]");
        assert_eq!(
            backticked_after("unknown field `colour`, expected one of `a`", "unknown field "),
            Some("colour".to_string())
        );
        assert_eq!(backticked_after("missing field x", "missing field "), None);
        let mut v: toml::Value = toml::from_str("[a]\nb = [{ c = 1, d = 2 }]").unwrap();
        let path =
            [Seg::Key("a".into()), Seg::Key("b".into()), Seg::Index(0), Seg::Key("c".into())];
        assert!(remove(&mut v, &path));
        assert!(!remove(&mut v, &path), "already removed");
        assert_eq!(v, toml::from_str::<toml::Value>("[a]\nb = [{ d = 2 }]").unwrap());
    }
}
