//! sd-notify without systemd: the test binds a Unix datagram socket, runs the daemon with
//! `NOTIFY_SOCKET` and `WATCHDOG_USEC`, and reads READY=1, repeated WATCHDOG=1 pings (the
//! pipeline is making progress) and STOPPING=1 after SIGTERM.
#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use crate::serve_common;
use nix::sys::signal::Signal;
use serve_common::*;
use std::os::unix::net::UnixDatagram;
use std::time::{Duration, Instant};

#[test]
fn ready_watchdog_and_stopping_are_sent() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("synth.mcap");
    write_recording(&rec, &Spec::default());
    let cfg = write_config(dir.path(), &rec, "");
    let sock_path = dir.path().join("notify.sock");
    let sock = UnixDatagram::bind(&sock_path).unwrap();
    sock.set_read_timeout(Some(Duration::from_millis(200))).unwrap();
    let mut child = spawn(
        &cfg,
        &["--speed", "5"],
        &[("NOTIFY_SOCKET", sock_path.to_str().unwrap()), ("WATCHDOG_USEC", "1000000")],
    );
    let mut msgs: Vec<String> = Vec::new();
    let mut buf = [0u8; 4096];
    let t = Instant::now();
    while t.elapsed() < Duration::from_secs(60) {
        if let Ok(n) = sock.recv(&mut buf) {
            msgs.push(String::from_utf8_lossy(&buf[..n]).to_string());
        }
        let pings = msgs.iter().filter(|m| m.lines().any(|l| l == "WATCHDOG=1")).count();
        if msgs.iter().any(|m| m.contains("READY=1")) && pings >= 3 {
            break;
        }
    }
    let ready = msgs.iter().position(|m| m.lines().any(|l| l == "READY=1"));
    let first_ping = msgs.iter().position(|m| m.lines().any(|l| l == "WATCHDOG=1"));
    assert!(ready.is_some(), "no READY=1 in {msgs:?}\n{}", log(&cfg));
    assert!(first_ping.is_some_and(|p| Some(p) > ready), "pings after READY: {msgs:?}");
    assert!(msgs.iter().filter(|m| m.lines().any(|l| l == "WATCHDOG=1")).count() >= 3, "{msgs:?}");
    signal(&child, Signal::SIGTERM);
    let t = Instant::now();
    let mut stopping = false;
    while t.elapsed() < Duration::from_secs(20) && !stopping {
        if let Ok(n) = sock.recv(&mut buf) {
            stopping = String::from_utf8_lossy(&buf[..n]).lines().any(|l| l == "STOPPING=1");
        }
    }
    assert!(stopping, "no STOPPING=1");
    let status = wait(&mut child, Duration::from_secs(30));
    assert!(status.success(), "{}", log(&cfg));
}
