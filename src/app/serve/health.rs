//! The daemon-side inputs of the periodic health checks: free space on the state directory
//! (`statvfs`, optionally capped by a size budget for the directory) and the process's resident
//! memory. The decisions themselves are the pure predicates of `alert::rules`.

use std::path::Path;

/// Free bytes available to the daemon on the file system of `dir`; with `cap_bytes`, at most
/// `cap − (size of dir)`.
pub fn free_bytes(dir: &Path, cap_bytes: Option<u64>) -> std::io::Result<u64> {
    let st = nix::sys::statvfs::statvfs(dir).map_err(std::io::Error::from)?;
    #[allow(clippy::unnecessary_cast)] // the field types differ between platforms
    let fs_free = st.blocks_available() as u64 * st.fragment_size() as u64;
    Ok(match cap_bytes {
        Some(cap) => fs_free.min(cap.saturating_sub(dir_size(dir))),
        None => fs_free,
    })
}

/// Total size of the regular files below `dir` (not following symlinks).
pub fn dir_size(dir: &Path) -> u64 {
    let mut total = 0;
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else { continue };
        for e in rd.flatten() {
            match e.file_type() {
                Ok(t) if t.is_dir() => stack.push(e.path()),
                Ok(t) if t.is_file() => total += e.metadata().map(|m| m.len()).unwrap_or(0),
                _ => {}
            }
        }
    }
    total
}

/// Resident set size of this process, bytes (Linux `/proc/self/statm`), if readable.
pub fn rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = s.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}
