//! The raw-message layer of the MCAP reader: bytes → `(channel, sequence, log_time,
//! publish_time, data)` plus the schema and channel definitions, before any schema decoding.
//!
//! This file owns *how* a recording is walked:
//! * **Indexed** (log-time order, stable for equal times) when the file has a readable Summary
//!   with chunk indexes **and** every channel the summary's statistics or chunk indexes refer to
//!   is defined in the summary. This uses `mcap::sans_io::IndexedReader` and loads only the
//!   chunks it needs.
//! * **Linear** (file order) otherwise: no summary, no chunk indexes, or a summary that does not
//!   repeat the channels (the spec allows that; mcap issue #1692). The linear walk is our own
//!   top-level record loop (record parsing and chunk decompression are the `mcap` crate's
//!   `parse_record` and `ChunkReader`), so every error carries a **byte offset**: a truncated file
//!   ends with [`SourceError::Truncated`] naming the offset of the first incomplete record (all
//!   records before it were read, the end magic is not required), a corrupt chunk is reported
//!   with its offset and skipped, and reading goes on with the next record.
//!
//! Known limit: a file that is indexed but also has messages outside chunks would lose those in
//! indexed mode; writers (Rust, Python, C++) do not produce such files.

use super::error::SourceError;
use mcap::read::{parse_record, ChunkReader};
use mcap::records::{Record, Statistics};
use mcap::sans_io::{IndexedReadEvent, IndexedReader, IndexedReaderOptions};
use mcap::Summary;
use std::collections::{BTreeMap, BTreeSet, HashSet, VecDeque};

/// Largest (decompressed) chunk the indexed reader accepts: 1 GiB. Protects against crafted
/// files that declare huge chunks (mcap issue #1813); metrovib writes 1 MiB chunks.
pub const MAX_CHUNK_BYTES: usize = 1 << 30;

/// One message, as stored.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RawMessage {
    pub channel_id: u16,
    pub sequence: u32,
    pub log_time: u64,
    pub publish_time: u64,
    pub data: Vec<u8>,
    /// Byte offset of the message record, or of the chunk that holds it.
    pub offset: u64,
}

/// A schema record.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SchemaDef {
    pub id: u16,
    pub name: String,
    pub encoding: String,
    pub data: Vec<u8>,
}

/// A channel record.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelDef {
    pub id: u16,
    pub topic: String,
    /// 0 = no schema.
    pub schema_id: u16,
    pub message_encoding: String,
    pub metadata: BTreeMap<String, String>,
}

/// How the file is being read.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub enum ReadMode {
    /// Through the summary's chunk indexes, in log-time order.
    Indexed,
    /// Record by record in file order; `reason` says why not indexed.
    Linear { reason: String },
}

struct LinearState {
    pos: usize,
    after_data_end: bool,
    footer_seen: bool,
    finished: bool,
}

struct IndexedState {
    reader: IndexedReader,
    last_chunk_offset: u64,
    last_chunk_end: u64,
    /// (channel, sequence, log_time) of every message yielded, so that a linear re-read after
    /// an indexed failure does not yield them twice.
    yielded: HashSet<(u16, u32, u64)>,
    /// Compressed-data offset → chunk record offset, from the chunk indexes.
    chunk_starts: BTreeMap<u64, u64>,
}

#[derive(Default)]
struct Defs {
    schemas: BTreeMap<u16, SchemaDef>,
    channels: BTreeMap<u16, ChannelDef>,
    profile: Option<String>,
}

/// Iterator over the raw messages of an MCAP file held in `B` (an mmap, a `Vec<u8>`, a slice).
///
/// Yields `Ok(message)` and `Err(report)` items; it keeps going after recoverable errors (a
/// corrupt chunk) and ends after a fatal one (truncation).
pub struct RawReader<B: AsRef<[u8]>> {
    buf: B,
    name: String,
    mode: ReadMode,
    linear: LinearState,
    indexed: Option<IndexedState>,
    defs: Defs,
    stats: Option<Statistics>,
    summary: Option<Summary>,
    /// Log-time window: start inclusive, end exclusive.
    window: (Option<u64>, Option<u64>),
    pending: VecDeque<Result<RawMessage, SourceError>>,
    messages_read: u64,
    /// Messages already yielded by the indexed read before it failed.
    skip: HashSet<(u16, u32, u64)>,
}

/// All raw messages of a buffer plus the reports, in the order the reader produced them.
#[derive(Debug)]
pub struct RawRead {
    pub mode: ReadMode,
    pub messages: Vec<RawMessage>,
    pub errors: Vec<SourceError>,
}

/// Reads every raw message, choosing indexed or linear reading as described in the file docs.
pub fn raw_messages(bytes: &[u8]) -> RawRead {
    collect(RawReader::new(bytes, "<buffer>"))
}

/// Reads every raw message linearly, in file order.
pub fn raw_messages_linear(bytes: &[u8]) -> RawRead {
    collect(RawReader::new_linear(bytes, "<buffer>"))
}

fn collect(r: Result<RawReader<&[u8]>, SourceError>) -> RawRead {
    match r {
        Err(e) => RawRead {
            mode: ReadMode::Linear { reason: "not an MCAP file".into() },
            messages: vec![],
            errors: vec![e],
        },
        Ok(mut r) => {
            let mut messages = Vec::new();
            let mut errors = Vec::new();
            for item in r.by_ref() {
                match item {
                    Ok(m) => messages.push(m),
                    Err(e) => errors.push(e),
                }
            }
            RawRead { mode: r.mode().clone(), messages, errors }
        }
    }
}

fn choose_mode(buf: &[u8]) -> (Option<Summary>, ReadMode) {
    let s = match Summary::read(buf) {
        Ok(Some(s)) => s,
        Ok(None) => return (None, ReadMode::Linear { reason: "the file has no summary".into() }),
        Err(e) => {
            return (None, ReadMode::Linear { reason: format!("the summary is unreadable: {e}") })
        }
    };
    if s.chunk_indexes.is_empty() {
        let r = "the summary has no chunk indexes".to_string();
        return (Some(s), ReadMode::Linear { reason: r });
    }
    let mut referenced: BTreeSet<u16> = BTreeSet::new();
    if let Some(st) = &s.stats {
        referenced.extend(st.channel_message_counts.keys());
    }
    for ci in &s.chunk_indexes {
        referenced.extend(ci.message_index_offsets.keys());
    }
    let missing: Vec<u16> =
        referenced.iter().copied().filter(|id| !s.channels.contains_key(id)).collect();
    if s.channels.is_empty() || !missing.is_empty() {
        let r = format!("the summary lacks channel definitions (missing ids {missing:?})");
        return (Some(s), ReadMode::Linear { reason: r });
    }
    (Some(s), ReadMode::Indexed)
}

impl<B: AsRef<[u8]>> RawReader<B> {
    /// Opens a buffer, choosing the mode. Fails only if it does not start with the MCAP magic.
    pub fn new(buf: B, name: &str) -> Result<Self, SourceError> {
        Self::open(buf, name, false)
    }

    /// Opens a buffer for linear (file-order) reading regardless of its summary.
    pub fn new_linear(buf: B, name: &str) -> Result<Self, SourceError> {
        Self::open(buf, name, true)
    }

    fn open(buf: B, name: &str, force_linear: bool) -> Result<Self, SourceError> {
        let bytes = buf.as_ref();
        if bytes.len() < 8 || bytes[..8] != mcap::MAGIC[..] {
            return Err(SourceError::NotMcap { file: name.to_string() });
        }
        let (summary, mut mode) = choose_mode(bytes);
        if force_linear {
            mode = ReadMode::Linear { reason: "linear reading was requested".into() };
        }
        let mut defs = Defs::default();
        let mut indexed = None;
        if let (ReadMode::Indexed, Some(s)) = (&mode, &summary) {
            match IndexedReader::new_with_options(
                s,
                IndexedReaderOptions::new().with_record_length_limit(MAX_CHUNK_BYTES),
            ) {
                Ok(reader) => {
                    // Insertion into ordered maps: the hash order does not matter.
                    defs.schemas.extend(s.schemas.iter().map(|(id, sc)| {
                        let def = SchemaDef {
                            id: *id,
                            name: sc.name.clone(),
                            encoding: sc.encoding.clone(),
                            data: sc.data.to_vec(),
                        };
                        (*id, def)
                    }));
                    defs.channels.extend(s.channels.iter().map(|(id, ch)| {
                        let def = ChannelDef {
                            id: *id,
                            topic: ch.topic.clone(),
                            schema_id: ch.schema.as_ref().map_or(0, |s| s.id),
                            message_encoding: ch.message_encoding.clone(),
                            metadata: ch.metadata.clone(),
                        };
                        (*id, def)
                    }));
                    indexed = Some(IndexedState {
                        reader,
                        last_chunk_offset: 0,
                        last_chunk_end: 0,
                        yielded: HashSet::new(),
                        chunk_starts: s
                            .chunk_indexes
                            .iter()
                            .filter_map(|ci| {
                                ci.compressed_data_offset().ok().map(|o| (o, ci.chunk_start_offset))
                            })
                            .collect(),
                    });
                }
                Err(e) => {
                    mode = ReadMode::Linear { reason: format!("indexed reader refused: {e}") };
                }
            }
        }
        Ok(RawReader {
            name: name.to_string(),
            mode,
            linear: LinearState {
                pos: 8,
                after_data_end: false,
                footer_seen: false,
                finished: false,
            },
            indexed,
            defs,
            stats: summary.as_ref().and_then(|s| s.stats.clone()),
            summary,
            window: (None, None),
            pending: VecDeque::new(),
            messages_read: 0,
            skip: HashSet::new(),
            buf,
        })
    }

    /// Restricts reading to messages with `start <= log_time < end_before` (call before reading).
    /// Indexed reading then loads only the chunks that overlap the window; linear reading
    /// filters (it still walks the file up to the end).
    pub fn with_time_window(mut self, start: Option<u64>, end_before: Option<u64>) -> Self {
        self.window = (start, end_before);
        if let (Some(ix), Some(s)) = (self.indexed.as_mut(), self.summary.as_ref()) {
            let mut o = IndexedReaderOptions::new().with_record_length_limit(MAX_CHUNK_BYTES);
            if let Some(t) = start {
                o = o.starting_at(t);
            }
            if let Some(t) = end_before {
                o = o.ending_before(t);
            }
            match IndexedReader::new_with_options(s, o) {
                Ok(r) => ix.reader = r,
                Err(e) => {
                    self.indexed = None;
                    self.mode = ReadMode::Linear { reason: format!("indexed reader refused: {e}") };
                }
            }
        }
        self
    }

    fn in_window(&self, t: u64) -> bool {
        self.window.0.is_none_or(|s| t >= s) && self.window.1.is_none_or(|e| t < e)
    }

    /// The reading mode in use.
    pub fn mode(&self) -> &ReadMode {
        &self.mode
    }
    /// Channels defined so far (all of them from the start in indexed mode).
    pub fn channels(&self) -> &BTreeMap<u16, ChannelDef> {
        &self.defs.channels
    }
    /// A channel by id.
    pub fn channel(&self, id: u16) -> Option<&ChannelDef> {
        self.defs.channels.get(&id)
    }
    /// A schema by id.
    pub fn schema(&self, id: u16) -> Option<&SchemaDef> {
        self.defs.schemas.get(&id)
    }
    /// The header's profile, once the header was read (linear mode).
    pub fn profile(&self) -> Option<&str> {
        self.defs.profile.as_deref()
    }
    /// The summary's statistics, if the summary was readable.
    pub fn statistics(&self) -> Option<&Statistics> {
        self.stats.as_ref()
    }
    /// Total message count from the statistics (for a progress bar), if present.
    pub fn total_messages(&self) -> Option<u64> {
        self.stats.as_ref().map(|s| s.message_count)
    }
    /// Messages yielded so far.
    pub fn messages_read(&self) -> u64 {
        self.messages_read
    }
    /// Byte offset reached in the file (end of the last record or chunk read).
    pub fn byte_position(&self) -> u64 {
        match &self.indexed {
            Some(ix) => ix.last_chunk_end,
            None => self.linear.pos as u64,
        }
    }
    /// The buffer being read (the mapped file).
    pub fn buffer(&self) -> &B {
        &self.buf
    }

    /// File length in bytes.
    pub fn file_len(&self) -> u64 {
        self.buf.as_ref().len() as u64
    }

    /// Leaves indexed mode after a failure at `offset`: the whole file is walked linearly
    /// instead (that walk reports and skips the bad chunk), without repeating messages.
    fn abandon_indexed(&mut self, offset: u64, reason: String) {
        if let Some(ix) = self.indexed.take() {
            self.skip = ix.yielded;
        }
        self.mode = ReadMode::Linear {
            reason: format!(
                "the indexed read failed near byte offset {offset} ({reason}); re-read linearly"
            ),
        };
    }

    fn next_indexed(&mut self) -> Option<Result<RawMessage, SourceError>> {
        let buf = self.buf.as_ref();
        let ix = self.indexed.as_mut()?;
        loop {
            let ev = match ix.reader.next_event()? {
                Ok(ev) => ev,
                Err(e) => {
                    let (offset, reason) = (ix.last_chunk_offset, e.to_string());
                    let err = SourceError::Indexed {
                        file: self.name.clone(),
                        offset,
                        reason: reason.clone(),
                    };
                    self.abandon_indexed(offset, reason);
                    return Some(Err(err));
                }
            };
            match ev {
                IndexedReadEvent::ReadChunkRequest { offset, length } => {
                    ix.last_chunk_offset = offset;
                    let end = (offset as usize).checked_add(length);
                    let res = match end {
                        Some(end) if end <= buf.len() => {
                            ix.last_chunk_end = end as u64;
                            let rec = &buf[offset as usize..end];
                            let start = ix.chunk_starts.get(&offset).copied();
                            match check_uncompressed_chunk_crc(buf, start) {
                                Err(reason) => {
                                    // The linear re-read reports this chunk with its offset.
                                    self.abandon_indexed(offset, reason.to_string());
                                    return None;
                                }
                                Ok(()) => ix
                                    .reader
                                    .insert_chunk_record_data(offset, rec)
                                    .map_err(|e| e.to_string()),
                            }
                        }
                        _ => Err(format!("chunk of {length} bytes reaches past the file end")),
                    };
                    if let Err(reason) = res {
                        let err = SourceError::Indexed {
                            file: self.name.clone(),
                            offset,
                            reason: reason.clone(),
                        };
                        self.abandon_indexed(offset, reason);
                        return Some(Err(err));
                    }
                }
                IndexedReadEvent::Message { header, data } => {
                    ix.yielded.insert((header.channel_id, header.sequence, header.log_time));
                    return Some(Ok(RawMessage {
                        channel_id: header.channel_id,
                        sequence: header.sequence,
                        log_time: header.log_time,
                        publish_time: header.publish_time,
                        data: data.to_vec(),
                        offset: ix.last_chunk_offset,
                    }));
                }
            }
        }
    }

    /// Walks top-level records until something is pending or the file is done.
    fn step_linear(&mut self) {
        let buf = self.buf.as_ref();
        let st = &mut self.linear;
        let name = &self.name;
        let len = buf.len();
        while self.pending.is_empty() && !st.finished {
            if st.footer_seen {
                if len - st.pos < 8 || buf[st.pos..st.pos + 8] != mcap::MAGIC[..] {
                    self.pending.push_back(Err(SourceError::UnexpectedEnd {
                        file: name.clone(),
                        offset: st.pos as u64,
                        file_len: len as u64,
                        missing: "the end magic after the footer",
                    }));
                }
                st.finished = true;
                break;
            }
            if st.pos == len {
                self.pending.push_back(Err(SourceError::UnexpectedEnd {
                    file: name.clone(),
                    offset: st.pos as u64,
                    file_len: len as u64,
                    missing: "a Footer record and the end magic (truncated?)",
                }));
                st.finished = true;
                break;
            }
            if len - st.pos < 9 {
                self.pending.push_back(Err(SourceError::Truncated {
                    file: name.clone(),
                    offset: st.pos as u64,
                    opcode: buf[st.pos],
                    declared: 9,
                    file_len: len as u64,
                }));
                st.finished = true;
                break;
            }
            let opcode = buf[st.pos];
            let mut lb = [0u8; 8];
            lb.copy_from_slice(&buf[st.pos + 1..st.pos + 9]);
            let rec_len = u64::from_le_bytes(lb);
            if rec_len > (len - st.pos - 9) as u64 {
                self.pending.push_back(Err(SourceError::Truncated {
                    file: name.clone(),
                    offset: st.pos as u64,
                    opcode,
                    declared: rec_len,
                    file_len: len as u64,
                }));
                st.finished = true;
                break;
            }
            let off = st.pos as u64;
            // rec_len fits in the remaining length (checked above), hence in usize.
            let body = &buf[st.pos + 9..st.pos + 9 + rec_len as usize];
            st.pos += 9 + rec_len as usize;
            if st.after_data_end {
                // Summary section: only the footer matters to the walk.
                if opcode == mcap::records::op::FOOTER {
                    st.footer_seen = true;
                }
                continue;
            }
            let rec = match parse_record(opcode, body) {
                Ok(r) => r,
                Err(e) => {
                    self.pending.push_back(Err(SourceError::CorruptRecord {
                        file: name.clone(),
                        offset: off,
                        opcode,
                        reason: e.to_string(),
                    }));
                    continue;
                }
            };
            match rec {
                Record::Chunk { header, data } => {
                    let compression = header.compression.clone();
                    let reader = match ChunkReader::new(header, &data) {
                        Ok(r) => r,
                        Err(e) => {
                            self.pending.push_back(Err(SourceError::CorruptChunk {
                                file: name.clone(),
                                offset: off,
                                compression,
                                reason: e.to_string(),
                            }));
                            continue;
                        }
                    };
                    // The CRC is checked only at the end of the chunk, so its messages are held
                    // back until the whole chunk has been read without error.
                    let mut held = VecDeque::new();
                    let mut failure = None;
                    for inner in reader {
                        match inner {
                            Ok(r) => handle(r, off, name, &mut self.defs, &mut held),
                            Err(e) => {
                                failure = Some(e.to_string());
                                break;
                            }
                        }
                    }
                    match failure {
                        None => self.pending.extend(held),
                        Some(reason) => {
                            let dropped = held.iter().filter(|m| m.is_ok()).count();
                            self.pending.push_back(Err(SourceError::CorruptChunk {
                                file: name.clone(),
                                offset: off,
                                compression,
                                reason: format!("{reason} ({dropped} messages decoded before the failure were dropped)"),
                            }));
                        }
                    }
                }
                Record::DataEnd(_) => st.after_data_end = true,
                Record::Footer(_) => st.footer_seen = true,
                other => handle(other, off, name, &mut self.defs, &mut self.pending),
            }
        }
    }
}

/// The indexed reader does not check chunk CRCs. For uncompressed chunks (where a flipped bit
/// would otherwise go unnoticed) check it here; compressed chunks are checked by their
/// decompressor's own framing. `start` is the chunk record's offset from the chunk index.
fn check_uncompressed_chunk_crc(buf: &[u8], start: Option<u64>) -> Result<(), ChunkCheck> {
    let Some(start) = start.map(|s| s as usize) else {
        return Err(ChunkCheck::NotIndexed);
    };
    if start.checked_add(9).is_none_or(|e| e > buf.len()) {
        return Err(ChunkCheck::HeaderPastEnd);
    }
    let mut lb = [0u8; 8];
    lb.copy_from_slice(&buf[start + 1..start + 9]);
    let len = u64::from_le_bytes(lb);
    let end = usize::try_from(len).ok().and_then(|l| (start + 9).checked_add(l));
    let Some(end) = end.filter(|e| *e <= buf.len()) else {
        return Err(ChunkCheck::RecordPastEnd);
    };
    match parse_record(buf[start], &buf[start + 9..end]) {
        Ok(Record::Chunk { header, data }) => {
            if header.compression.is_empty() && header.uncompressed_crc != 0 {
                let crc = crc32fast::hash(&data);
                if crc != header.uncompressed_crc {
                    return Err(ChunkCheck::Crc { stored: header.uncompressed_crc, computed: crc });
                }
            }
            Ok(())
        }
        Ok(_) => Err(ChunkCheck::NotAChunk { opcode: buf[start] }),
        Err(e) => Err(ChunkCheck::Mcap(e.to_string())),
    }
}

/// Why an uncompressed chunk failed its check.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
enum ChunkCheck {
    #[error("the chunk index does not match the requested chunk")]
    NotIndexed,
    #[error("chunk record header lies past the file end")]
    HeaderPastEnd,
    #[error("chunk record reaches past the file end")]
    RecordPastEnd,
    #[error("chunk CRC mismatch: stored {stored:#010x}, computed {computed:#010x}")]
    Crc { stored: u32, computed: u32 },
    #[error("record with opcode {opcode:#04x} where a chunk was expected")]
    NotAChunk { opcode: u8 },
    #[error("{0}")]
    Mcap(String),
}

/// Schema, channel and message records (top level or inside a chunk).
fn handle(
    rec: Record<'_>,
    off: u64,
    name: &str,
    defs: &mut Defs,
    pending: &mut VecDeque<Result<RawMessage, SourceError>>,
) {
    match rec {
        Record::Header(h) => defs.profile = Some(h.profile),
        Record::Schema { header, data } => {
            if header.id == 0 {
                pending.push_back(Err(SourceError::CorruptRecord {
                    file: name.to_string(),
                    offset: off,
                    opcode: mcap::records::op::SCHEMA,
                    reason: format!("schema {:?} has the reserved id 0", header.name),
                }));
                return;
            }
            defs.schemas.entry(header.id).or_insert(SchemaDef {
                id: header.id,
                name: header.name,
                encoding: header.encoding,
                data: data.to_vec(),
            });
        }
        Record::Channel(c) => {
            defs.channels.entry(c.id).or_insert(ChannelDef {
                id: c.id,
                topic: c.topic,
                schema_id: c.schema_id,
                message_encoding: c.message_encoding,
                metadata: c.metadata,
            });
        }
        Record::Message { header, data } => pending.push_back(Ok(RawMessage {
            channel_id: header.channel_id,
            sequence: header.sequence,
            log_time: header.log_time,
            publish_time: header.publish_time,
            data: data.to_vec(),
            offset: off,
        })),
        _ => {}
    }
}

impl<B: AsRef<[u8]>> RawReader<B> {
    /// The next message or report, ignoring the time window.
    fn next_any(&mut self) -> Option<Result<RawMessage, SourceError>> {
        let mut item = None;
        let mut from_index = false;
        if self.indexed.is_some() {
            item = self.next_indexed();
            // When the indexed read was abandoned it is `None` now: go on linearly.
            from_index = item.is_some() || self.indexed.is_some();
        }
        if !from_index {
            item = loop {
                if self.pending.is_empty() {
                    self.step_linear();
                }
                match self.pending.pop_front() {
                    Some(Ok(m)) if self.skip.remove(&(m.channel_id, m.sequence, m.log_time)) => {}
                    other => break other,
                }
            };
        }
        item
    }
}

impl<B: AsRef<[u8]>> Iterator for RawReader<B> {
    type Item = Result<RawMessage, SourceError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            let item = self.next_any();
            if let Some(Ok(m)) = &item {
                if !self.in_window(m.log_time) {
                    continue;
                }
                self.messages_read += 1;
            }
            return item;
        }
    }
}
