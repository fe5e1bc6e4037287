//! The rolling MCAP recorder of live data: every live block is appended to the current file
//! (through [`RecordingWriter`], so the files are ordinary metrovib recordings that `replay` and
//! `analyze` read), and the file is rotated by size and by age.
//!
//! This file owns the rotation rules and file naming:
//! * **Names**: `<dir>/live_<site>_<YYYYMMDD>T<HHMMSS.mmm>Z.mcap`, the UTC wall time at which the
//!   file was opened (the `now_ns` passed to the write that opened it), so a directory listing
//!   sorts chronologically; `_1`, `_2`, … are appended if that name already exists.
//! * **Size**: after a write, when the file's size on disk reaches `max_bytes`, it is finished
//!   and the next write opens a new one. Chunks reach the disk whole, so a file may exceed
//!   `max_bytes` by up to one compressed chunk (`chunk_size_bytes` before compression) plus its
//!   summary.
//! * **Age**: before a write, a file older than `max_age_s` (by `now_ns`, the caller's wall
//!   clock) is finished first.
//! * **Durability**: every `flush_every_s` the current chunk is closed ([`RecordingWriter::flush`])
//!   so a crash loses at most that much; the unfinished file (no summary) is still readable by
//!   `source::mcap_read` (linear fallback).
//! * **Finish**: on rotation and in [`RollingRecorder::finish`] (shutdown) `finish()` writes the
//!   summary; errors are returned. A write error (disk full …) abandons the current file (its
//!   flushed part stays readable) and the next write starts a new one.
//! * **Retention**: with `retain_bytes` > 0, after every rotation the oldest finished
//!   `live_<site>_*.mcap` files of the directory (by name, i.e. by time; also those of earlier
//!   runs) are deleted until the finished files total at most `retain_bytes`; the file being
//!   written is never touched. Each deletion is logged.
//! * **Channels**: one per sensor and file, created on the sensor's first block in that file;
//!   the topic's sensor part is the block's `sensor_id` without the `<site>/` prefix.

use super::error::SourceError;
use super::mcap_write::{
    CompressionChoice, RecordingWriter, SensorChannel, SensorConstants, WriterOptions,
};
use crate::sample::SampleBlock;
use crate::units::TimestampNs;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Chunk compression of the rolling files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RollingCompression {
    /// zstd (default): about 2× smaller on vibration data, cheap at these rates.
    #[default]
    Zstd,
    Lz4,
    None,
}

impl RollingCompression {
    fn choice(self) -> CompressionChoice {
        match self {
            RollingCompression::Zstd => CompressionChoice::Zstd,
            RollingCompression::Lz4 => CompressionChoice::Lz4,
            RollingCompression::None => CompressionChoice::None,
        }
    }
}

/// Rolling recorder configuration (a TOML table; unknown keys are errors).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RollingConfig {
    /// Directory of the files (created if missing).
    pub dir: PathBuf,
    /// Rotate when a file reaches this many bytes on disk. Default 1 GiB: about 20 min of 64
    /// triaxial sensors at 1024 Hz after zstd, a size every tool copies comfortably.
    #[serde(default = "default_max_bytes")]
    pub max_bytes: u64,
    /// Rotate files older than this, s. Default 3600: hourly files, the unit of "replay that
    /// period".
    #[serde(default = "default_max_age_s")]
    pub max_age_s: u64,
    /// `zstd` (default), `lz4` or `none`.
    #[serde(default)]
    pub compression: RollingCompression,
    /// Uncompressed chunk size, bytes. Default 64 KiB (as `mcap_write`): a crash loses at most
    /// one chunk, and the size check is that fine-grained.
    #[serde(default = "default_chunk_size")]
    pub chunk_size_bytes: u64,
    /// Close the current chunk at least this often, s (0: only when full). Default 10 s: the most
    /// data a crash can lose.
    #[serde(default = "default_flush_every_s")]
    pub flush_every_s: u64,
    /// Keep at most this many bytes of finished files in `dir`, deleting the oldest (0, the
    /// default: keep everything and rely on the disk-space health alert). A month of 64
    /// triaxial sensors is ≈ 2 TB; set this to what the disk can spare.
    #[serde(default)]
    pub retain_bytes: u64,
}

fn default_max_bytes() -> u64 {
    1 << 30
}
fn default_max_age_s() -> u64 {
    3600
}
fn default_chunk_size() -> u64 {
    64 * 1024
}
fn default_flush_every_s() -> u64 {
    10
}

impl RollingConfig {
    /// A configuration with the defaults for `dir`.
    pub fn new(dir: &Path) -> RollingConfig {
        RollingConfig {
            dir: dir.to_path_buf(),
            max_bytes: default_max_bytes(),
            max_age_s: default_max_age_s(),
            compression: RollingCompression::Zstd,
            chunk_size_bytes: default_chunk_size(),
            flush_every_s: default_flush_every_s(),
            retain_bytes: 0,
        }
    }

    /// Every problem, each prefixed with its key.
    pub fn validate(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.dir.as_os_str().is_empty() {
            out.push("dir: must not be empty".to_string());
        }
        if self.max_bytes < 4096 {
            out.push(format!("max_bytes: {} is below 4096", self.max_bytes));
        }
        if self.max_age_s == 0 {
            out.push("max_age_s: must be at least 1 s".to_string());
        }
        if !(1024..=64 << 20).contains(&self.chunk_size_bytes) {
            out.push(format!(
                "chunk_size_bytes: {} is outside 1 KiB..=64 MiB",
                self.chunk_size_bytes
            ));
        }
        out
    }
}

type FileWriter = RecordingWriter<BufWriter<std::fs::File>>;

struct Current {
    path: PathBuf,
    writer: FileWriter,
    opened_ns: i64,
    last_flush_ns: i64,
    channels: BTreeMap<String, SensorChannel>,
}

/// Records live blocks into rotating MCAP files; see the file documentation.
pub struct RollingRecorder {
    cfg: RollingConfig,
    site: String,
    current: Option<Current>,
    finished: Vec<PathBuf>,
    deleted: Vec<PathBuf>,
}

/// The file-name form of a time: `YYYYMMDDTHHMMSS.mmmZ`.
fn stamp_for_name(now_ns: i64) -> String {
    TimestampNs(now_ns).to_utc_string().replace(['-', ':'], "")
}

impl RollingRecorder {
    /// Creates the directory if needed; opens no file until the first block.
    pub fn new(cfg: &RollingConfig, site: &str) -> Result<Self, SourceError> {
        let problems = cfg.validate();
        let bad_site = site.is_empty()
            || !site.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
        if !problems.is_empty() || bad_site {
            let mut reasons = problems;
            if bad_site {
                reasons
                    .push(format!("site {site:?} is not usable in a file name ([A-Za-z0-9._-]+)"));
            }
            return Err(SourceError::WriterInput {
                path: cfg.dir.display().to_string(),
                reason: reasons.join("; "),
            });
        }
        std::fs::create_dir_all(&cfg.dir).map_err(|source| SourceError::Io {
            path: cfg.dir.clone(),
            what: "creating the rolling recording directory",
            source,
        })?;
        Ok(RollingRecorder {
            cfg: cfg.clone(),
            site: site.to_string(),
            current: None,
            finished: vec![],
            deleted: vec![],
        })
    }

    /// The file being written, if any.
    pub fn current_path(&self) -> Option<&Path> {
        self.current.as_ref().map(|c| c.path.as_path())
    }

    /// Files finished so far and still kept (rotation order).
    pub fn finished_files(&self) -> &[PathBuf] {
        &self.finished
    }

    /// Files deleted by the retention rule (deletion order).
    pub fn deleted_files(&self) -> &[PathBuf] {
        &self.deleted
    }

    /// Deletes the oldest finished files of this site in the directory until they total at
    /// most `retain_bytes` (see the file documentation).
    fn enforce_retention(&mut self) -> Result<(), SourceError> {
        if self.cfg.retain_bytes == 0 {
            return Ok(());
        }
        let prefix = format!("live_{}_", self.site);
        let current = self.current.as_ref().map(|c| c.path.clone());
        let rd = std::fs::read_dir(&self.cfg.dir).map_err(|source| SourceError::Io {
            path: self.cfg.dir.clone(),
            what: "listing the rolling recording directory",
            source,
        })?;
        let mut files: Vec<(PathBuf, u64)> = rd
            .filter_map(|e| e.ok())
            .filter(|e| {
                e.file_name()
                    .to_str()
                    .is_some_and(|n| n.starts_with(&prefix) && n.ends_with(".mcap"))
            })
            .map(|e| e.path())
            .filter(|p| Some(p) != current.as_ref())
            .filter_map(|p| Some((p.clone(), std::fs::metadata(&p).ok()?.len())))
            .collect();
        files.sort();
        let mut total: u64 = files.iter().map(|f| f.1).sum();
        for (path, len) in files {
            if total <= self.cfg.retain_bytes {
                break;
            }
            std::fs::remove_file(&path).map_err(|source| SourceError::Io {
                path: path.clone(),
                what: "deleting an old rolling recording (retain_bytes)",
                source,
            })?;
            tracing::info!(path = %path.display(), bytes = len, "rolling recorder: old file deleted (retain_bytes)");
            total -= len;
            self.finished.retain(|p| p != &path);
            self.deleted.push(path);
        }
        Ok(())
    }

    /// Appends one block; `now_ns` is the wall clock (ns since the epoch) used for naming, age
    /// rotation and flushing.
    pub fn write(&mut self, b: &SampleBlock, now_ns: i64) -> Result<(), SourceError> {
        let too_old = self.current.as_ref().is_some_and(|c| {
            now_ns.saturating_sub(c.opened_ns)
                >= (self.cfg.max_age_s as i64).saturating_mul(1_000_000_000)
        });
        if too_old {
            self.rotate()?;
        }
        if self.current.is_none() {
            self.current = Some(self.open(now_ns)?);
        }
        let result = self.append(b, now_ns);
        if result.is_err() {
            // The mcap writer refuses writes after a failure: abandon this file.
            if let Some(c) = self.current.take() {
                tracing::error!(path = %c.path.display(), "rolling recorder: write failed, file abandoned");
                let _ = c.writer.finish();
                self.finished.push(c.path);
            }
            return result;
        }
        let full = self.current.as_ref().is_some_and(|c| {
            std::fs::metadata(&c.path).map(|m| m.len() >= self.cfg.max_bytes).unwrap_or(false)
        });
        if full {
            self.rotate()?;
        }
        Ok(())
    }

    fn append(&mut self, b: &SampleBlock, now_ns: i64) -> Result<(), SourceError> {
        let site = self.site.clone();
        let flush_ns = (self.cfg.flush_every_s as i64).saturating_mul(1_000_000_000);
        let Some(c) = self.current.as_mut() else { return Ok(()) };
        let ch = match c.channels.get(&b.sensor_id) {
            Some(ch) => *ch,
            None => {
                let sensor = b.sensor_id.strip_prefix(&format!("{site}/")).unwrap_or(&b.sensor_id);
                let ch = c.writer.add_sensor(&site, sensor, &SensorConstants::default())?;
                c.channels.insert(b.sensor_id.clone(), ch);
                ch
            }
        };
        c.writer.write_sample_block(ch, b)?;
        if flush_ns > 0 && now_ns.saturating_sub(c.last_flush_ns) >= flush_ns {
            c.writer.flush()?;
            c.last_flush_ns = now_ns;
        }
        Ok(())
    }

    fn open(&self, now_ns: i64) -> Result<Current, SourceError> {
        let base = format!("live_{}_{}", self.site, stamp_for_name(now_ns));
        let mut path = self.cfg.dir.join(format!("{base}.mcap"));
        let mut k = 1;
        while path.exists() {
            path = self.cfg.dir.join(format!("{base}_{k}.mcap"));
            k += 1;
        }
        let opts = WriterOptions {
            compression: self.cfg.compression.choice(),
            chunk_size: self.cfg.chunk_size_bytes,
            level: 0,
        };
        let writer = RecordingWriter::create(&path, &opts)?;
        tracing::info!(path = %path.display(), "rolling recorder: new file");
        Ok(Current {
            path,
            writer,
            opened_ns: now_ns,
            last_flush_ns: now_ns,
            channels: BTreeMap::new(),
        })
    }

    fn rotate(&mut self) -> Result<(), SourceError> {
        if let Some(c) = self.current.take() {
            self.finished.push(c.path.clone());
            c.writer.finish()?;
        }
        self.enforce_retention()
    }

    /// Finishes the current file and returns every file written (rotation order).
    pub fn finish(mut self) -> Result<Vec<PathBuf>, SourceError> {
        self.rotate()?;
        Ok(std::mem::take(&mut self.finished))
    }
}
