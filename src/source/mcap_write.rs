//! The MCAP recording writer for `metrovib_msgs/msg/AccelBlock` channels.
//!
//! This file owns the on-disk conventions of metrovib recordings:
//! * header profile `ros2`; one schema `metrovib_msgs/msg/AccelBlock` (`ros2msg`) added with
//!   `add_schema` (ids start at 1, never 0);
//! * one channel per sensor, topic `/vib/<site>/<sensor>/accel`, message encoding `cdr`,
//!   metadata `offered_qos_profiles` = "" (required by the ROS 2 profile), `site`, `sensor`,
//!   `sensor_id` (= `<site>/<sensor>`, also the message's `sensor_id`) plus the sensor constants
//!   of [`SensorConstants`] (`position_m` as "x,y,z", `sensitivity`, `serial`, `unit`, …);
//! * **log_time = publish_time = stamp of sample 0** (acquisition time, not receive time), so
//!   indexed time windows and replay follow the DAQ clock;
//! * `compression_threads(0)` (no zstd worker threads), compression zstd (default), lz4 or none,
//!   chunk size configurable (default 1 MiB); [`RecordingWriter::finish`] must be called and its
//!   error handled (dropping the writer without it loses the summary);
//! * MCAP Metadata records ([`RecordingWriter::write_metadata`]), e.g. the simulator's
//!   `metrovib.truth`.

use super::accel_block::{AccelBlock, ACCEL_BLOCK_MSGDEF, ACCEL_BLOCK_SCHEMA_NAME};
use super::error::SourceError;
use crate::sample::SampleBlock;
use std::collections::BTreeMap;
use std::io::{BufWriter, Seek, Write};
use std::path::Path;

/// Chunk compression.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CompressionChoice {
    #[default]
    Zstd,
    Lz4,
    None,
}

impl CompressionChoice {
    /// Parses a CLI value: `zstd`, `lz4` or `none`.
    pub fn parse(s: &str) -> Option<CompressionChoice> {
        match s.trim().to_ascii_lowercase().as_str() {
            "zstd" => Some(CompressionChoice::Zstd),
            "lz4" => Some(CompressionChoice::Lz4),
            "none" => Some(CompressionChoice::None),
            _ => None,
        }
    }

    fn to_mcap(self) -> Option<mcap::Compression> {
        match self {
            CompressionChoice::Zstd => Some(mcap::Compression::Zstd),
            CompressionChoice::Lz4 => Some(mcap::Compression::Lz4),
            CompressionChoice::None => None,
        }
    }
}

/// Writer options.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WriterOptions {
    pub compression: CompressionChoice,
    /// Uncompressed chunk size in bytes. Default 64 KiB: a chunk is compressed whole, so a
    /// truncated file (power loss, copy cut short) loses at most its last chunk — about 5 s of
    /// 1 kHz triaxial data — while indexes stay small. The crate's default is 1 MiB.
    pub chunk_size: u64,
    /// Codec level; 0 is the codec's default (zstd 3). The daemon's event recordings use 1
    /// (`sink::mcap_events::EVENT_ZSTD_LEVEL` says why).
    pub level: u32,
}

impl Default for WriterOptions {
    fn default() -> Self {
        WriterOptions { compression: CompressionChoice::Zstd, chunk_size: 64 * 1024, level: 0 }
    }
}

/// Constants of one sensor, stored as channel metadata.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SensorConstants {
    /// Mounting position in the site frame, m; stored as "x,y,z".
    pub position_m: Option<[f64; 3]>,
    /// Free text, e.g. "1.02 V/g".
    pub sensitivity: Option<String>,
    pub serial: Option<String>,
    /// Unit the sensor measured in before conversion (blocks are always written in m/s^2).
    pub unit: Option<String>,
    /// Mounting frame name (message `frame_id`); defaults to the sensor name.
    pub frame_id: Option<String>,
    /// Any further key/value pairs.
    pub extra: BTreeMap<String, String>,
}

/// Handle of a sensor channel in a [`RecordingWriter`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SensorChannel(usize);

struct Chan {
    id: u16,
    sequence: u32,
    sensor_id: String,
    frame_id: String,
}

/// What [`RecordingWriter::finish`] reports.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WriteSummary {
    pub messages: u64,
    pub channels: usize,
}

/// Writes AccelBlock recordings; see the file documentation.
pub struct RecordingWriter<W: Write + Seek> {
    w: mcap::Writer<W>,
    name: String,
    schema_id: u16,
    chans: Vec<Chan>,
    messages: u64,
}

fn check_name(path: &str, what: &str, s: &str) -> Result<(), SourceError> {
    let bad = s.is_empty()
        || s.starts_with('/')
        || s.ends_with('/')
        || s.contains("//")
        || s.chars().any(|c| c.is_whitespace() || c.is_control());
    if bad {
        return Err(SourceError::WriterInput {
            path: path.to_string(),
            reason: format!(
                "{what} {s:?} is not usable in a topic (empty, leading/trailing '/', '//' or whitespace)"
            ),
        });
    }
    Ok(())
}

impl RecordingWriter<BufWriter<std::fs::File>> {
    /// Creates (truncates) `path`.
    pub fn create(path: &Path, opts: &WriterOptions) -> Result<Self, SourceError> {
        let f = std::fs::File::create(path).map_err(|source| SourceError::Io {
            path: path.to_path_buf(),
            what: "creating the MCAP file",
            source,
        })?;
        RecordingWriter::new(BufWriter::new(f), &path.display().to_string(), opts)
    }
}

impl<W: Write + Seek> RecordingWriter<W> {
    /// Writes to any seekable sink; `name` is used in errors.
    pub fn new(sink: W, name: &str, opts: &WriterOptions) -> Result<Self, SourceError> {
        let werr = |what: &str| {
            let name = name.to_string();
            let what = what.to_string();
            move |source| SourceError::Write { path: name, what, source }
        };
        let mut w = mcap::WriteOptions::new()
            .compression(opts.compression.to_mcap())
            .chunk_size(Some(opts.chunk_size))
            .profile("ros2")
            .compression_threads(0)
            .compression_level(opts.level)
            .create(sink)
            .map_err(werr("creating the writer"))?;
        let schema_id = w
            .add_schema(ACCEL_BLOCK_SCHEMA_NAME, "ros2msg", ACCEL_BLOCK_MSGDEF.as_bytes())
            .map_err(werr("adding the AccelBlock schema"))?;
        Ok(RecordingWriter { w, name: name.to_string(), schema_id, chans: vec![], messages: 0 })
    }

    /// The topic of a sensor: `/vib/<site>/<sensor>/accel`.
    pub fn topic(site: &str, sensor: &str) -> String {
        format!("/vib/{site}/{sensor}/accel")
    }

    /// Adds the channel of sensor `<site>/<sensor>`.
    pub fn add_sensor(
        &mut self,
        site: &str,
        sensor: &str,
        constants: &SensorConstants,
    ) -> Result<SensorChannel, SourceError> {
        check_name(&self.name, "site", site)?;
        check_name(&self.name, "sensor", sensor)?;
        let sensor_id = format!("{site}/{sensor}");
        let frame_id = constants.frame_id.clone().unwrap_or_else(|| sensor.to_string());
        let mut md: BTreeMap<String, String> = constants.extra.clone();
        md.insert("offered_qos_profiles".into(), String::new());
        md.insert("site".into(), site.into());
        md.insert("sensor".into(), sensor.into());
        md.insert("sensor_id".into(), sensor_id.clone());
        md.insert("frame_id".into(), frame_id.clone());
        if let Some([x, y, z]) = constants.position_m {
            md.insert("position_m".into(), format!("{x},{y},{z}"));
        }
        if let Some(s) = &constants.sensitivity {
            md.insert("sensitivity".into(), s.clone());
        }
        if let Some(s) = &constants.serial {
            md.insert("serial".into(), s.clone());
        }
        if let Some(s) = &constants.unit {
            md.insert("unit".into(), s.clone());
        }
        let topic = Self::topic(site, sensor);
        let id = self.w.add_channel(self.schema_id, &topic, "cdr", &md).map_err(|source| {
            SourceError::Write {
                path: self.name.clone(),
                what: format!("adding channel {topic}"),
                source,
            }
        })?;
        self.chans.push(Chan { id, sequence: 0, sensor_id, frame_id });
        Ok(SensorChannel(self.chans.len() - 1))
    }

    /// The `sensor_id` written into this channel's messages.
    pub fn sensor_id(&self, ch: SensorChannel) -> Option<&str> {
        self.chans.get(ch.0).map(|c| c.sensor_id.as_str())
    }

    /// Writes one wire block as is (log_time = publish_time = its stamp; negative stamps are
    /// written as 0).
    pub fn write_block(
        &mut self,
        ch: SensorChannel,
        block: &AccelBlock,
    ) -> Result<(), SourceError> {
        let Some(c) = self.chans.get_mut(ch.0) else {
            return Err(SourceError::WriterInput {
                path: self.name.clone(),
                reason: format!("unknown sensor channel handle {}", ch.0),
            });
        };
        let bytes = block.encode()?;
        let t = block.stamp.to_ns().0.max(0) as u64;
        let header = mcap::records::MessageHeader {
            channel_id: c.id,
            sequence: c.sequence,
            log_time: t,
            publish_time: t,
        };
        c.sequence = c.sequence.wrapping_add(1);
        self.w.write_to_known_channel(&header, &bytes).map_err(|source| SourceError::Write {
            path: self.name.clone(),
            what: format!("writing message {} of channel {}", header.sequence, header.channel_id),
            source,
        })?;
        self.messages += 1;
        Ok(())
    }

    /// Writes a [`SampleBlock`] (m/s², identity orientation); its `sensor_id` is replaced by the
    /// channel's so the file stays consistent.
    pub fn write_sample_block(
        &mut self,
        ch: SensorChannel,
        block: &SampleBlock,
    ) -> Result<(), SourceError> {
        let Some(c) = self.chans.get(ch.0) else {
            return Err(SourceError::WriterInput {
                path: self.name.clone(),
                reason: format!("unknown sensor channel handle {}", ch.0),
            });
        };
        let mut ab = AccelBlock::from_sample_block(block, &c.frame_id);
        ab.sensor_id = c.sensor_id.clone();
        self.write_block(ch, &ab)
    }

    /// Adds a JSON channel with a JSON Schema (derived topics for Foxglove: band levels, stats,
    /// alerts); returns its channel id for [`RecordingWriter::write_json`].
    pub fn add_json_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        json_schema: &str,
    ) -> Result<u16, SourceError> {
        self.add_json_channel_with_metadata(topic, schema_name, json_schema, &BTreeMap::new())
    }

    /// [`RecordingWriter::add_json_channel`] with channel metadata (e.g. `synthetic=true`).
    pub fn add_json_channel_with_metadata(
        &mut self,
        topic: &str,
        schema_name: &str,
        json_schema: &str,
        metadata: &BTreeMap<String, String>,
    ) -> Result<u16, SourceError> {
        let werr = |what: String| {
            let path = self.name.clone();
            move |source| SourceError::Write { path, what, source }
        };
        let sid = self
            .w
            .add_schema(schema_name, "jsonschema", json_schema.as_bytes())
            .map_err(werr(format!("adding schema {schema_name}")))?;
        self.w
            .add_channel(sid, topic, "json", metadata)
            .map_err(werr(format!("adding channel {topic}")))
    }

    /// Writes one JSON message on a channel from [`RecordingWriter::add_json_channel`].
    pub fn write_json(
        &mut self,
        channel_id: u16,
        log_time_ns: u64,
        json: &[u8],
    ) -> Result<(), SourceError> {
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.messages as u32,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.w.write_to_known_channel(&header, json).map_err(|source| SourceError::Write {
            path: self.name.clone(),
            what: format!("writing a JSON message on channel {channel_id}"),
            source,
        })?;
        self.messages += 1;
        Ok(())
    }

    /// Writes an MCAP Metadata record (name + string map; indexed in the summary, read back by
    /// [`super::mcap_read::read_metadata_records`]). Closes the current chunk first.
    pub fn write_metadata(
        &mut self,
        name: &str,
        metadata: &BTreeMap<String, String>,
    ) -> Result<(), SourceError> {
        let record = mcap::records::Metadata { name: name.to_string(), metadata: metadata.clone() };
        self.w.write_metadata(&record).map_err(|source| SourceError::Write {
            path: self.name.clone(),
            what: format!("writing metadata record {name:?}"),
            source,
        })
    }

    /// Closes the current chunk so that what was written so far survives a crash.
    pub fn flush(&mut self) -> Result<(), SourceError> {
        self.w.flush().map_err(|source| SourceError::Write {
            path: self.name.clone(),
            what: "flushing".into(),
            source,
        })
    }

    /// Writes the summary and footer. Must be called; errors are returned, not swallowed.
    pub fn finish(mut self) -> Result<WriteSummary, SourceError> {
        self.w.finish().map_err(|source| SourceError::Write {
            path: self.name.clone(),
            what: "finishing (summary and footer)".into(),
            source,
        })?;
        Ok(WriteSummary { messages: self.messages, channels: self.chans.len() })
    }

    /// Finishes and returns the sink (e.g. an in-memory `Cursor<Vec<u8>>`).
    pub fn finish_into_inner(mut self) -> Result<(W, WriteSummary), SourceError> {
        self.w.finish().map_err(|source| SourceError::Write {
            path: self.name.clone(),
            what: "finishing (summary and footer)".into(),
            source,
        })?;
        let summary = WriteSummary { messages: self.messages, channels: self.chans.len() };
        Ok((self.w.into_inner(), summary))
    }
}
