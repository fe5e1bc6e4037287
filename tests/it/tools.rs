//! The external tools the tests drive: Prometheus Alertmanager, Chromium, `systemd-analyze`,
//! and Python with the modules of the interop tests. Under `CI=true` a missing tool fails the
//! test with the tool's name (`.ci/run` installs them all); elsewhere the test prints what it
//! left out and why, and returns. `METROVIB_WITHOUT_PYTHON=1` leaves the Python parts out on
//! purpose, but never under `CI=true`.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Whether the tests run as CI (`CI=true`), where nothing may be left out.
pub fn in_ci() -> bool {
    std::env::var("CI").as_deref() == Ok("true")
}

/// `found`, or (tool missing) a failure under CI and a note plus `None` elsewhere.
fn required<T>(found: Option<T>, tool: &str, install: &str) -> Option<T> {
    required_in(in_ci(), found, tool, install)
}

fn required_in<T>(ci: bool, found: Option<T>, tool: &str, install: &str) -> Option<T> {
    match found {
        Some(t) => Some(t),
        None if ci => panic!("{tool} is not installed ({install}); required under CI=true"),
        None => {
            eprintln!("left out: {tool} is not installed ({install})");
            None
        }
    }
}

/// The first of `paths` that exists, as the tool `tool` (see [`required`]).
pub fn binary(tool: &str, paths: &[&str], install: &str) -> Option<PathBuf> {
    required(paths.iter().map(PathBuf::from).find(|p| p.exists()), tool, install)
}

/// The file `path` as the tool `tool` (see [`required`]).
pub fn binary_at(tool: &str, path: &Path, install: &str) -> Option<PathBuf> {
    required(path.exists().then(|| path.to_path_buf()), tool, install)
}

/// The Python interpreter (`METROVIB_PYTHON`, default `python3`) when it can `import` every
/// module of `imports` (e.g. `"mcap, mcap_ros2"`). A missing interpreter or module fails the
/// test naming what to install (`pip`); `None` only for `METROVIB_WITHOUT_PYTHON=1` outside CI.
pub fn python(imports: &str, pip: &str) -> Option<String> {
    if std::env::var("METROVIB_WITHOUT_PYTHON").as_deref() == Ok("1") && !in_ci() {
        eprintln!(
            "left out on purpose (METROVIB_WITHOUT_PYTHON=1): the Python part needing {imports}"
        );
        return None;
    }
    let py = std::env::var("METROVIB_PYTHON").unwrap_or_else(|_| "python3".into());
    match Command::new(&py).args(["-c", &format!("import {imports}")]).output() {
        Ok(o) if o.status.success() => Some(py),
        Ok(o) => panic!(
            "{py} cannot import {imports} (pip install {pip}), or set METROVIB_WITHOUT_PYTHON=1 \
             outside CI: {}",
            String::from_utf8_lossy(&o.stderr)
        ),
        Err(e) => panic!("cannot run {py} ({e}); install Python 3 (and pip install {pip})"),
    }
}

#[test]
fn a_missing_tool_fails_under_ci_and_is_left_out_elsewhere() {
    let ci = std::panic::catch_unwind(|| required_in::<()>(true, None, "no-such-tool", "x"));
    let msg = ci.err().and_then(|e| e.downcast_ref::<String>().cloned()).unwrap_or_default();
    assert!(msg.contains("no-such-tool is not installed"), "{msg:?}");
    assert_eq!(required_in::<()>(false, None, "no-such-tool", "x"), None);
    assert_eq!(required_in(true, Some(3), "t", "x"), Some(3));
}
