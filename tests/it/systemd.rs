//! The systemd unit: `systemd-analyze verify` prints nothing, and `systemd-analyze security
//! --offline=true` rates the exposure at most 2.0. The unit is copied under its own name into a
//! temporary directory with the binary paths pointed at an existing executable (verify checks
//! that `ExecStart=` exists). Skipped only when `systemd-analyze` is not installed.
#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use std::path::{Path, PathBuf};
use std::process::Command;

fn analyzer() -> Option<PathBuf> {
    crate::tools::binary(
        "systemd-analyze",
        &["/usr/bin/systemd-analyze", "/bin/systemd-analyze"],
        "Debian package systemd",
    )
}

fn prepared_unit(dir: &Path) -> PathBuf {
    let unit = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("systemd/metrovib.service"),
    )
    .unwrap();
    for key in [
        "Type=notify",
        "WatchdogSec=",
        "ExecStartPre=/usr/bin/metrovib check-config",
        "ExecReload=/bin/kill -HUP $MAINPID",
        "DynamicUser=yes",
        "StateDirectory=metrovib",
        "ConfigurationDirectory=metrovib",
    ] {
        assert!(unit.contains(key), "{key} missing in the unit");
    }
    let bin = env!("CARGO_BIN_EXE_metrovib");
    let p = dir.join("metrovib.service");
    std::fs::write(&p, unit.replace("/usr/bin/metrovib", bin)).unwrap();
    p
}

#[test]
fn unit_verifies_without_any_output() {
    let Some(sa) = analyzer() else { return };
    let dir = tempfile::tempdir().unwrap();
    let unit = prepared_unit(dir.path());
    let out = Command::new(sa)
        .args(["verify", "--man=no"])
        .arg(&unit)
        .current_dir(dir.path())
        .output()
        .unwrap();
    let text =
        format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success() && text.trim().is_empty(), "systemd-analyze verify:\n{text}");
}

#[test]
fn unit_exposure_is_at_most_2() {
    let Some(sa) = analyzer() else { return };
    let dir = tempfile::tempdir().unwrap();
    let unit = prepared_unit(dir.path());
    let out = Command::new(sa)
        .args(["security", "--offline=true", "--no-pager"])
        .arg(&unit)
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    let line = text
        .lines()
        .find(|l| l.contains("Overall exposure level"))
        .unwrap_or_else(|| panic!("no exposure in\n{text}"));
    let level: f64 = line
        .split(':')
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("cannot parse {line:?}"));
    eprintln!("{line}");
    assert!(level <= 2.0, "exposure {level} > 2.0\n{text}");
}
