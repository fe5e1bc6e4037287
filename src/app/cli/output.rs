//! Where the commands' outputs go: files (parent directories created) and standard output
//! (written whole and flushed, so a closed pipe is an error the binary can recognise).

use anyhow::{Context, Result};
use std::io::Write as _;
use std::path::Path;

/// Writes `contents` to `path`, creating its directory.
pub fn write_file(path: &Path, contents: &str) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    std::fs::write(path, contents).with_context(|| format!("writing {}", path.display()))
}

/// Writes `contents` to `path` and says so on stderr.
pub fn write_file_noted(path: &Path, contents: &str) -> Result<()> {
    write_file(path, contents)?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

/// Prints `s` on standard output.
pub fn stdout_write(s: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(s.as_bytes())?;
    out.flush()?;
    Ok(())
}
