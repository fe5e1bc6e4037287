//! Reading a recording for the CLI, with an optional progress bar on stderr (indicatif), drawn
//! only for files large enough to need one.

use crate::source::mcap_read::{collect_with_progress, BlockStream, Recording};
use crate::source::SourceError;
use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::Path;

/// Files above this size get a progress bar (smaller ones read in well under a second).
const PROGRESS_MIN_BYTES: u64 = 8 << 20;

/// Reads a whole recording: every readable block plus the reader's errors (truncation, decode
/// failures, unsupported schemas). Only failing to open/map the file at all is an `Err`.
pub fn read_with_progress(path: &Path, progress: bool) -> Result<(Recording, Vec<SourceError>)> {
    let stream = BlockStream::open(path)?;
    let len = stream.file_len();
    if !progress || len < PROGRESS_MIN_BYTES {
        return Ok(collect_with_progress(stream, |_| {}));
    }
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {bytes}/{total_bytes} ({eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_message(format!("reading {}", path.display()));
    let mut last = 0u64;
    let out = collect_with_progress(stream, |s| {
        let pos = s.byte_position();
        if pos >= last + (1 << 20) {
            bar.set_position(pos);
            last = pos;
        }
    });
    bar.finish_and_clear();
    Ok(out)
}
