//! Which site and which bundled data a command uses, independent of the working directory.
//!
//! The site is `--site`, else `$METROVIB_SITE`, else (for `serve`) the configuration's `site`,
//! else the bundled Tianjin Line 3 site. The bundled data (`calibration/`, `recordings/`, the
//! bundled `serve.toml`'s paths) is looked up, in order, under:
//!
//! 1. `<dir of the executable>/../share/metrovib` (the Debian package: `/usr/bin/metrovib`
//!    and `/usr/share/metrovib/`);
//! 2. `/usr/share/metrovib`;
//! 3. the source checkout the binary was built from (`CARGO_MANIFEST_DIR`), when it still
//!    exists (a development build, `cargo run`).
//!
//! The first directory that holds `calibration/tianjin-line3/site.toml` wins; when none does,
//! the error lists the directories tried.

use anyhow::{bail, Result};
use std::path::{Path, PathBuf};

/// The environment variable that names the site when `--site` is absent.
pub const SITE_ENV: &str = "METROVIB_SITE";

/// The bundled site, relative to the bundled data directory.
pub const BUNDLED_SITE: &str = "calibration/tianjin-line3";

/// The directories the bundled data is looked for in, in order.
pub fn bundled_roots() -> Vec<PathBuf> {
    let mut v = Vec::new();
    if let Some(bin_dir) =
        std::env::current_exe().ok().and_then(|e| e.parent().map(Path::to_path_buf))
    {
        v.push(bin_dir.join("../share/metrovib"));
    }
    v.push(PathBuf::from("/usr/share/metrovib"));
    v.push(PathBuf::from(env!("CARGO_MANIFEST_DIR")));
    v
}

/// The bundled data directory (the one holding `calibration/` and `recordings/`).
pub fn bundled_root() -> Result<PathBuf> {
    let roots = bundled_roots();
    for r in &roots {
        if r.join(BUNDLED_SITE).join("site.toml").is_file() {
            return Ok(r.clone());
        }
    }
    let tried: Vec<String> =
        roots.iter().map(|r| r.join(BUNDLED_SITE).display().to_string()).collect();
    bail!(
        "no site given (--site or ${SITE_ENV}) and the bundled site is not installed (tried {})",
        tried.join(", ")
    )
}

/// The site a command uses: `arg` (`--site`), else `$METROVIB_SITE`, else the bundled site.
pub fn resolve(arg: Option<PathBuf>) -> Result<PathBuf> {
    match explicit(arg) {
        Some(p) => Ok(p),
        None => Ok(bundled_root()?.join(BUNDLED_SITE)),
    }
}

/// The site given by `--site` or `$METROVIB_SITE`, if either is set (commands that use a site
/// only when asked).
pub fn explicit(arg: Option<PathBuf>) -> Option<PathBuf> {
    arg.or_else(|| std::env::var_os(SITE_ENV).filter(|v| !v.is_empty()).map(PathBuf::from))
}
