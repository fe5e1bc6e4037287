//! The error type of the `source` module.
//!
//! This file owns [`SourceError`]. Every message names where the problem is: the file, the
//! byte offset in an MCAP file, the channel and field of a message, or the line and column of a
//! CSV file. Readers return these *alongside* partial results, so most of them are reports, not
//! reasons to stop.

use std::path::PathBuf;

/// A problem while reading, decoding, importing or writing acceleration data.
#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    /// The file could not be opened, mapped, read or written.
    #[error("{path}: {what}: {source}")]
    Io {
        path: PathBuf,
        what: &'static str,
        #[source]
        source: std::io::Error,
    },

    /// The file does not start with the MCAP magic bytes.
    #[error(
        "{file}: not an MCAP file (the first 8 bytes at byte offset 0 are not the MCAP magic)"
    )]
    NotMcap { file: String },

    /// A record reaches past the end of the file: the file was truncated at or after `offset`.
    #[error(
        "{file}: truncated at byte offset {offset}: record (opcode {opcode:#04x}) declares {declared} \
         bytes but the file ends at byte {file_len}; everything before byte offset {offset} was read"
    )]
    Truncated { file: String, offset: u64, opcode: u8, declared: u64, file_len: u64 },

    /// The file ends (at a record boundary or inside a record header) before the footer.
    #[error(
        "{file}: file ends at byte {file_len} without {missing}; last complete record ends at \
         byte offset {offset}"
    )]
    UnexpectedEnd { file: String, offset: u64, file_len: u64, missing: &'static str },

    /// A record whose length is in bounds could not be parsed.
    #[error("{file}: corrupt record (opcode {opcode:#04x}) at byte offset {offset}: {reason}")]
    CorruptRecord { file: String, offset: u64, opcode: u8, reason: String },

    /// A chunk could not be decompressed or checked; its messages were skipped.
    #[error("{file}: corrupt chunk at byte offset {offset} ({compression}); its messages were skipped: {reason}")]
    CorruptChunk { file: String, offset: u64, compression: String, reason: String },

    /// The indexed reader failed; `offset` is the chunk it was reading, if known.
    #[error("{file}: indexed read failed near byte offset {offset}: {reason}")]
    Indexed { file: String, offset: u64, reason: String },

    /// A message refers to a channel id that no channel record defined.
    #[error("{file}: message at byte offset {offset} refers to unknown channel id {channel_id}")]
    UnknownChannel { file: String, offset: u64, channel_id: u16 },

    /// Channels with these schemas (sorted, listed once) were skipped.
    #[error("unsupported schemas, their messages were skipped: {}", names.join(", "))]
    UnsupportedSchemas { names: Vec<String> },

    /// A CDR payload could not be decoded.
    #[error("{context}: CDR field `{field}` at byte offset {offset}: {reason}")]
    Cdr { context: String, field: &'static str, offset: usize, reason: String },

    /// A decoded message has values that make no valid block.
    #[error("{context}: field `{field}`: {reason}")]
    InvalidField { context: String, field: &'static str, reason: String },

    /// An acceleration unit that metrovib does not know.
    #[error("{context}: unknown acceleration unit {unit:?} (known: \"m/s^2\", \"g\", \"mm/s^2\")")]
    UnknownUnit { context: String, unit: String },

    /// A CSV problem at a given line (1-based, the header is line 1) and column.
    #[error("{file}: line {line}, column {column:?}: {reason}")]
    Csv { file: String, line: u64, column: String, reason: String },

    /// A CSV import option that cannot work with this file.
    #[error("{file}: {reason}")]
    Import { file: String, reason: String },

    /// The MCAP writer failed.
    #[error("{path}: MCAP write failed while {what}: {source}")]
    Write {
        path: String,
        what: String,
        #[source]
        source: mcap::McapError,
    },

    /// A writer argument (site, sensor, block) is not acceptable.
    #[error("{path}: {reason}")]
    WriterInput { path: String, reason: String },
}
