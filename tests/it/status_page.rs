//! The status page in headless Chromium: a screenshot of a running daemon's `/` is a real,
//! non-blank PNG (dimensions from the IHDR chunk, a size well above an empty page's), and the
//! rendered DOM holds the sensor name and the inline SVG spectrum. Skipped (with a message) only
//! when Chromium is not installed; CI installs it.
#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use crate::serve_common;
use nix::sys::signal::Signal;
use serve_common::*;
use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

fn chromium() -> Option<PathBuf> {
    crate::tools::binary(
        "chromium",
        &["/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"],
        "Debian package chromium",
    )
}

fn chrome(
    bin: &PathBuf,
    profile: &std::path::Path,
    extra: &[String],
    url: &str,
) -> std::process::Output {
    Command::new(bin)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--window-size=1280,2000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .output()
        .unwrap()
}

#[test]
fn status_page_renders_in_headless_chromium() {
    let Some(bin) = chromium() else { return };
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("synth.mcap");
    write_recording(&rec, &Spec::default());
    let cfg = write_config(dir.path(), &rec, "");
    let mut child = spawn(&cfg, &[], &[]);
    let state = dir.path().join("state");
    let addr = http_addr(&state, Duration::from_secs(60));
    until(Duration::from_secs(120), "replay done", || {
        get(addr, "/metrics").1.contains("metrovib_sources_done 1").then_some(())
    });
    let url = format!("http://{addr}/");
    let png = dir.path().join("page.png");
    let out = chrome(
        &bin,
        &dir.path().join("profile1"),
        &[format!("--screenshot={}", png.display())],
        &url,
    );
    let bytes = std::fs::read(&png)
        .unwrap_or_else(|_| panic!("no screenshot: {}", String::from_utf8_lossy(&out.stderr)));
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    assert_eq!(&bytes[12..16], b"IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((w, h), (1280, 2000));
    // A blank 1280×2000 page compresses to a few kB; text, tables and the SVG plot do not.
    assert!(bytes.len() > 40_000, "screenshot only {} bytes: blank?", bytes.len());

    let out = chrome(&bin, &dir.path().join("profile2"), &["--dump-dom".to_string()], &url);
    let dom = String::from_utf8_lossy(&out.stdout);
    assert!(dom.contains("synth/acc1"), "sensor name missing in the DOM");
    assert!(dom.contains("<svg"), "no inline SVG in the DOM");
    assert!(dom.contains("Active alerts"), "{dom}");
    signal(&child, Signal::SIGTERM);
    assert!(wait(&mut child, Duration::from_secs(30)).success());
}
