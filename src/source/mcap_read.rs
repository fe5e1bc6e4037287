//! Reading recordings: raw MCAP messages → decoded [`SampleBlock`]s per sensor.
//!
//! This file owns schema dispatch and the two public reading shapes:
//! * [`BlockStream`]: an iterator of `Result<SampleBlock, SourceError>` over one file (mmap'd),
//!   in the raw layer's order (log-time order when indexed, file order when linear; see
//!   [`super::mcap_raw`]). Memory stays bounded by a chunk plus the Imu blocks being assembled.
//!   An assembled Imu block is yielded when it is complete (at its last sample), so with several
//!   Imu channels blocks are in log-time order of their *last* sample, not of `t0`.
//!   For a progress bar: [`BlockStream::total_messages`] (from the statistics, when present),
//!   [`BlockStream::messages_read`], [`BlockStream::byte_position`] / [`BlockStream::file_len`].
//! * [`read_recording`]: the whole file collected into a [`Recording`] plus every report, built
//!   on the same stream: partial results are always returned, errors never discard data that
//!   was readable.
//!
//! Dispatch by the channel's schema name (with message encoding `cdr`):
//! `metrovib_msgs/msg/AccelBlock` (one block per message) and `sensor_msgs/msg/Imu` (one sample
//! per message, assembled into 1 s blocks by [`BlockAssembler`]; the sensor id is the channel
//! metadata `sensor_id`, else the topic). Any other schema is skipped and listed, once and sorted,
//! in a single [`SourceError::UnsupportedSchemas`] at the end of the stream, except channels with
//! message encoding `json` (side data: derived topics, train logs), skipped silently. A message that fails
//! to decode is reported (topic, sequence, field, byte offset) and skipped.
//!
//! MCAP Metadata records (name + string map) are read by [`read_metadata_records`]: through the
//! summary's metadata index, or by a linear scan when the file has no summary.

use super::accel_block::{AccelBlock, ACCEL_BLOCK_SCHEMA_NAME};
use super::assembler::{AssemblerConfig, BlockAssembler, TimingStats};
use super::error::SourceError;
use super::imu::{decode_imu, IMU_SCHEMA_NAME};
use super::mcap_raw::{RawMessage, RawReader, ReadMode};
use crate::sample::SampleBlock;
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::path::Path;

pub use super::mcap_raw::{raw_messages, raw_messages_linear, RawRead};

/// Which decoder a channel uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Decoder {
    AccelBlock,
    Imu,
    Unsupported,
}

/// A channel of the recording.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelSummary {
    pub id: u16,
    pub topic: String,
    pub schema_name: String,
    pub schema_encoding: String,
    pub message_encoding: String,
    pub metadata: BTreeMap<String, String>,
    /// Messages read from this channel.
    pub message_count: u64,
    pub decoder: Decoder,
}

/// The blocks of one sensor.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorSeries {
    pub sensor_id: String,
    /// Topic of the channel the blocks came from.
    pub channel: String,
    /// Blocks ordered by `t0` (stable).
    pub blocks: Vec<SampleBlock>,
    /// Timing statistics of an assembled (Imu) stream.
    pub timing: Option<TimingStats>,
}

/// A whole recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    pub file: String,
    pub mode: ReadMode,
    /// Message count from the summary statistics, if present.
    pub statistics_message_count: Option<u64>,
    /// Messages actually read.
    pub messages_read: u64,
    /// Sorted by channel id.
    pub channels: Vec<ChannelSummary>,
    /// Sorted by sensor id.
    pub sensors: Vec<SensorSeries>,
}

impl Recording {
    /// The series of one sensor.
    pub fn sensor(&self, sensor_id: &str) -> Option<&SensorSeries> {
        self.sensors.iter().find(|s| s.sensor_id == sensor_id)
    }
}

enum ChanState {
    Accel,
    Imu(Box<BlockAssembler>),
    Unsupported,
}

/// Streaming decoder over one file; see the file documentation.
pub struct BlockStream<B: AsRef<[u8]>> {
    raw: RawReader<B>,
    cfg: AssemblerConfig,
    states: BTreeMap<u16, ChanState>,
    counts: BTreeMap<u16, u64>,
    imu_sensor: BTreeMap<u16, String>,
    unsupported: BTreeSet<String>,
    unknown_reported: BTreeSet<u16>,
    out: VecDeque<Result<SampleBlock, SourceError>>,
    raw_done: bool,
    timing: BTreeMap<String, TimingStats>,
    name_hint: String,
    /// File pages before this offset were given back ([`BlockStream::release_read_pages`]).
    released_upto: u64,
}

/// [`BlockStream::release_read_pages`] acts once this many bytes were read past the last
/// release: 4 MiB, a few chunks, so the `madvise` calls cost nothing against the decoding.
pub const RELEASE_EVERY_BYTES: u64 = 4 << 20;

/// Maps a file read-only.
pub fn map_file(path: &Path) -> Result<memmap2::Mmap, SourceError> {
    let file = std::fs::File::open(path).map_err(|source| SourceError::Io {
        path: path.to_path_buf(),
        what: "opening the recording",
        source,
    })?;
    // SAFETY: the map is read-only and private to this process. If another process truncates
    // the file while it is mapped, reads of the lost pages fault (SIGBUS); metrovib only maps
    // finished recordings, or growing ones that are only appended to, where this cannot happen.
    #[allow(unsafe_code)]
    let map = unsafe { memmap2::Mmap::map(&file) };
    map.map_err(|source| SourceError::Io {
        path: path.to_path_buf(),
        what: "memory-mapping the recording",
        source,
    })
}

impl BlockStream<memmap2::Mmap> {
    /// Opens and maps a file.
    pub fn open(path: &Path) -> Result<Self, SourceError> {
        let map = map_file(path)?;
        BlockStream::from_buffer(map, &path.display().to_string())
    }

    /// Gives the mapped pages before the read position back to the kernel (`MADV_DONTNEED`),
    /// once [`RELEASE_EVERY_BYTES`] were read since the last release, so that a long replay's
    /// resident set does not grow to the size of the file (the pages are clean page cache,
    /// but they count in the process's RSS). Returns the bytes released by this call. A page
    /// touched again (an indexed read going back to an earlier chunk, the summary) is read
    /// from the file again: the contents are the same, only the cost of a page fault differs.
    pub fn release_read_pages(&mut self) -> u64 {
        const PAGE: u64 = 4096;
        let upto = (self.raw.byte_position().min(self.raw.file_len()) / PAGE) * PAGE;
        if upto < self.released_upto + RELEASE_EVERY_BYTES {
            return 0;
        }
        let (from, len) = (self.released_upto, upto - self.released_upto);
        // SAFETY: the range is page-aligned and inside the map (upto ≤ the file length, which
        // is the map's length). The map is a private read-only file mapping; MADV_DONTNEED
        // only drops this process's copies of pages it never wrote, and a later access
        // re-reads them from the file. Any slice into the map stays valid and sees the same
        // bytes, under the precondition of `map_file` (the file is not rewritten while mapped).
        #[allow(unsafe_code)]
        let r = unsafe {
            self.raw.buffer().unchecked_advise_range(
                memmap2::UncheckedAdvice::DontNeed,
                from as usize,
                len as usize,
            )
        };
        // on failure too: not fatal (the pages simply stay resident), and not retried on
        // every block
        self.released_upto = upto;
        match r {
            Ok(()) => len,
            Err(e) => {
                tracing::debug!(file = self.name_hint, error = %e, "madvise(DONTNEED) failed");
                0
            }
        }
    }
}

impl<B: AsRef<[u8]>> BlockStream<B> {
    /// Reads from a buffer already in memory; `name` is used in errors.
    pub fn from_buffer(buf: B, name: &str) -> Result<Self, SourceError> {
        Ok(BlockStream {
            raw: RawReader::new(buf, name)?,
            cfg: AssemblerConfig::default(),
            states: BTreeMap::new(),
            counts: BTreeMap::new(),
            imu_sensor: BTreeMap::new(),
            unsupported: BTreeSet::new(),
            unknown_reported: BTreeSet::new(),
            out: VecDeque::new(),
            raw_done: false,
            timing: BTreeMap::new(),
            name_hint: name.to_string(),
            released_upto: 0,
        })
    }

    /// Restricts the stream to messages with `start <= log_time < end_before` (ns; call before
    /// reading). For AccelBlock recordings written by metrovib, log_time is the stamp of sample 0.
    pub fn with_time_window(mut self, start: Option<u64>, end_before: Option<u64>) -> Self {
        self.raw = self.raw.with_time_window(start, end_before);
        self
    }

    /// Sets how Imu samples are assembled (before reading starts).
    pub fn with_assembler_config(mut self, cfg: AssemblerConfig) -> Self {
        self.cfg = cfg;
        self
    }

    pub fn mode(&self) -> &ReadMode {
        self.raw.mode()
    }
    /// Total message count from the file's statistics, if it has them.
    pub fn total_messages(&self) -> Option<u64> {
        self.raw.total_messages()
    }
    pub fn messages_read(&self) -> u64 {
        self.raw.messages_read()
    }
    pub fn byte_position(&self) -> u64 {
        self.raw.byte_position()
    }
    pub fn file_len(&self) -> u64 {
        self.raw.file_len()
    }
    /// Timing statistics of the Imu streams finished so far (all of them once the stream ended),
    /// by sensor id.
    pub fn imu_timing(&self) -> &BTreeMap<String, TimingStats> {
        &self.timing
    }

    /// The channels seen so far, sorted by id.
    pub fn channel_summaries(&self) -> Vec<ChannelSummary> {
        self.raw
            .channels()
            .values()
            .map(|c| {
                let (schema_name, schema_encoding) = match self.raw.schema(c.schema_id) {
                    Some(s) => (s.name.clone(), s.encoding.clone()),
                    None => (String::new(), String::new()),
                };
                let decoder = match self.states.get(&c.id) {
                    Some(ChanState::Accel) => Decoder::AccelBlock,
                    Some(ChanState::Imu(_)) => Decoder::Imu,
                    _ => Decoder::Unsupported,
                };
                ChannelSummary {
                    id: c.id,
                    topic: c.topic.clone(),
                    schema_name,
                    schema_encoding,
                    message_encoding: c.message_encoding.clone(),
                    metadata: c.metadata.clone(),
                    message_count: self.counts.get(&c.id).copied().unwrap_or(0),
                    decoder,
                }
            })
            .collect()
    }

    fn state_for(&mut self, channel_id: u16) -> Option<&mut ChanState> {
        if !self.states.contains_key(&channel_id) {
            let ch = self.raw.channel(channel_id)?.clone();
            let schema = self.raw.schema(ch.schema_id);
            let name = schema.map(|s| s.name.clone()).unwrap_or_default();
            let st = if ch.message_encoding == "cdr" && name == ACCEL_BLOCK_SCHEMA_NAME {
                ChanState::Accel
            } else if ch.message_encoding == "cdr" && name == IMU_SCHEMA_NAME {
                let sid = ch.metadata.get("sensor_id").cloned().unwrap_or(ch.topic.clone());
                self.imu_sensor.insert(channel_id, sid.clone());
                ChanState::Imu(Box::new(BlockAssembler::new(&sid, &ch.topic, self.cfg.clone())))
            } else if ch.message_encoding == "json" {
                // JSON channels are side data, not samples (derived topics of event
                // recordings, the simulator's train log): skipped without a report.
                ChanState::Unsupported
            } else {
                let label = if name.is_empty() {
                    format!("(no schema; topic {}, encoding {:?})", ch.topic, ch.message_encoding)
                } else if ch.message_encoding != "cdr" {
                    format!("{name} (message encoding {:?})", ch.message_encoding)
                } else {
                    name
                };
                self.unsupported.insert(label);
                ChanState::Unsupported
            };
            self.states.insert(channel_id, st);
        }
        self.states.get_mut(&channel_id)
    }

    fn decode(&mut self, m: RawMessage) {
        let Some(topic) = self.raw.channel(m.channel_id).map(|c| c.topic.clone()) else {
            if self.unknown_reported.insert(m.channel_id) {
                self.out.push_back(Err(SourceError::UnknownChannel {
                    file: self.raw_name(),
                    offset: m.offset,
                    channel_id: m.channel_id,
                }));
            }
            return;
        };
        *self.counts.entry(m.channel_id).or_insert(0) += 1;
        let ctx = format!("topic {topic}, sequence {}, log_time {}", m.sequence, m.log_time);
        let mut produced = Vec::new();
        match self.state_for(m.channel_id) {
            Some(ChanState::Accel) => {
                match AccelBlock::decode(&m.data, &ctx).and_then(|b| b.to_sample_block(&topic)) {
                    Ok(b) => produced.push(Ok(b)),
                    Err(e) => produced.push(Err(e)),
                }
            }
            Some(ChanState::Imu(asm)) => match decode_imu(&m.data, &ctx) {
                Ok(s) => produced.extend(asm.push(s.stamp, s.accel).into_iter().map(Ok)),
                Err(e) => produced.push(Err(e)),
            },
            Some(ChanState::Unsupported) | None => {}
        }
        self.out.extend(produced);
    }

    fn raw_name(&self) -> String {
        self.name_hint.clone()
    }

    fn finish_tail(&mut self) {
        let ids: Vec<u16> = self.states.keys().copied().collect();
        for id in ids {
            if let Some(ChanState::Imu(asm)) = self.states.get_mut(&id) {
                let blocks = asm.finish();
                let stats = asm.stats();
                self.out.extend(blocks.into_iter().map(Ok));
                if let Some(sid) = self.imu_sensor.get(&id) {
                    self.timing.insert(sid.clone(), stats);
                }
            }
        }
        if !self.unsupported.is_empty() {
            let names: Vec<String> = self.unsupported.iter().cloned().collect();
            self.out.push_back(Err(SourceError::UnsupportedSchemas { names }));
        }
    }
}

impl<B: AsRef<[u8]>> Iterator for BlockStream<B> {
    type Item = Result<SampleBlock, SourceError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(item) = self.out.pop_front() {
                return Some(item);
            }
            if self.raw_done {
                return None;
            }
            match self.raw.next() {
                Some(Ok(m)) => self.decode(m),
                Some(Err(e)) => self.out.push_back(Err(e)),
                None => {
                    self.raw_done = true;
                    self.finish_tail();
                }
            }
        }
    }
}

/// Reads a whole recording: every readable block plus every report.
pub fn read_recording(path: &Path) -> (Recording, Vec<SourceError>) {
    match BlockStream::open(path) {
        Ok(s) => collect(s),
        Err(e) => (empty(&path.display().to_string()), vec![e]),
    }
}

/// Like [`read_recording`] for bytes in memory.
pub fn read_recording_bytes(bytes: &[u8], name: &str) -> (Recording, Vec<SourceError>) {
    match BlockStream::from_buffer(bytes, name) {
        Ok(s) => collect(s),
        Err(e) => (empty(name), vec![e]),
    }
}

fn empty(name: &str) -> Recording {
    Recording {
        file: name.to_string(),
        mode: ReadMode::Linear { reason: "the file could not be opened".into() },
        statistics_message_count: None,
        messages_read: 0,
        channels: vec![],
        sensors: vec![],
    }
}

/// Drains a stream into a [`Recording`].
pub fn collect<B: AsRef<[u8]>>(s: BlockStream<B>) -> (Recording, Vec<SourceError>) {
    collect_with_progress(s, |_| {})
}

/// Like [`collect`], calling `progress` with the stream after every item (for a progress bar:
/// [`BlockStream::byte_position`], [`BlockStream::file_len`], [`BlockStream::messages_read`]).
pub fn collect_with_progress<B: AsRef<[u8]>>(
    mut s: BlockStream<B>,
    mut progress: impl FnMut(&BlockStream<B>),
) -> (Recording, Vec<SourceError>) {
    let mut errors = Vec::new();
    let mut by_sensor: BTreeMap<String, SensorSeries> = BTreeMap::new();
    while let Some(item) = s.next() {
        progress(&s);
        match item {
            Ok(b) => by_sensor
                .entry(b.sensor_id.clone())
                .or_insert_with(|| SensorSeries {
                    sensor_id: b.sensor_id.clone(),
                    channel: b.channel.clone(),
                    blocks: vec![],
                    timing: None,
                })
                .blocks
                .push(b),
            Err(e) => errors.push(e),
        }
    }
    for (sid, t) in s.imu_timing() {
        if let Some(series) = by_sensor.get_mut(sid) {
            series.timing = Some(t.clone());
        }
    }
    let mut sensors: Vec<SensorSeries> = by_sensor.into_values().collect();
    for series in &mut sensors {
        series.blocks.sort_by_key(|b| b.t0);
    }
    let rec = Recording {
        file: s.name_hint.clone(),
        mode: s.mode().clone(),
        statistics_message_count: s.total_messages(),
        messages_read: s.messages_read(),
        channels: s.channel_summaries(),
        sensors,
    };
    (rec, errors)
}

/// One MCAP Metadata record: its name and string map.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MetadataRecord {
    pub name: String,
    pub metadata: BTreeMap<String, String>,
}

/// Every Metadata record of a file in memory, in file order: from the summary's metadata index
/// when present, else by a linear scan of the records (a file without a summary, e.g. one cut
/// short). `name` is used in errors.
pub fn read_metadata_records(bytes: &[u8], name: &str) -> Result<Vec<MetadataRecord>, SourceError> {
    let err = |what: &str| {
        let what = what.to_string();
        let file = name.to_string();
        move |e: mcap::McapError| SourceError::InvalidField {
            context: file,
            field: "metadata",
            reason: format!("{what}: {e}"),
        }
    };
    let summary = mcap::read::Summary::read(bytes).ok().flatten();
    if let Some(s) = summary.filter(|s| !s.metadata_indexes.is_empty()) {
        let mut idx = s.metadata_indexes.clone();
        idx.sort_by_key(|i| i.offset);
        return idx
            .iter()
            .map(|i| {
                mcap::read::metadata(bytes, i)
                    .map(|m| MetadataRecord { name: m.name, metadata: m.metadata })
                    .map_err(err("reading an indexed metadata record"))
            })
            .collect();
    }
    let mut out = Vec::new();
    let reader = mcap::read::LinearReader::new(bytes).map_err(err("opening the file"))?;
    for rec in reader {
        match rec {
            Ok(mcap::records::Record::Metadata(m)) => {
                out.push(MetadataRecord { name: m.name, metadata: m.metadata })
            }
            Ok(_) => {}
            // A damaged tail ends the scan; what was read is returned.
            Err(_) => break,
        }
    }
    Ok(out)
}

/// [`read_metadata_records`] of a file.
pub fn read_metadata_file(path: &Path) -> Result<Vec<MetadataRecord>, SourceError> {
    let map = map_file(path)?;
    read_metadata_records(&map, &path.display().to_string())
}
