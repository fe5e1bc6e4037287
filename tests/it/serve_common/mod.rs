//! Helpers shared by the `serve_*` integration tests: a synthetic recording with known pass-bys,
//! gap and clipping; config files; spawning the real binary; HTTP and SQLite look-ups.
#![allow(dead_code, clippy::unwrap_used)] // shared test helpers: a panic is a test failure

use metrovib::sample::{SampleBlock, FLAG_CLIPPING};
use metrovib::source::mcap_write::{RecordingWriter, SensorConstants, WriterOptions};
use metrovib::units::TimestampNs;
use std::io::Read;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Sample rate of the synthetic recording, Hz.
pub const FS: f64 = 256.0;
/// Start of the synthetic recording (2024-01-01T00:00:00Z).
pub const T0_NS: i64 = 1_704_067_200_000_000_000;

/// What the synthetic recording contains.
#[derive(Debug, Clone)]
pub struct Spec {
    pub duration_s: usize,
    /// Pass-by centres, s; each is an 8 Hz tone of `passby_rms` m/s² under a 10 s Hann envelope.
    pub passbys_s: Vec<f64>,
    pub passby_rms: f64,
    pub noise_rms: f64,
    /// Blocks (1 s each) left out, producing a gap.
    pub missing_blocks: Vec<usize>,
    /// Blocks flagged as clipped.
    pub clipped_blocks: Vec<usize>,
}

impl Default for Spec {
    fn default() -> Self {
        Spec {
            duration_s: 200,
            passbys_s: vec![50.0, 110.0, 170.0],
            passby_rms: 0.01,
            noise_rms: 1e-4,
            missing_blocks: vec![85, 86],
            clipped_blocks: vec![140],
        }
    }
}

/// The samples (m/s²) of the synthetic signal.
pub fn synth_signal(spec: &Spec) -> Vec<f32> {
    let n = spec.duration_s * FS as usize;
    let mut state: u64 = 0x2545F4914F6CDD1D;
    let mut noise = move || {
        // xorshift64*, uniform in [−1, 1): deterministic broadband background.
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        let r = state.wrapping_mul(0x2545F4914F6CDD1D);
        (r >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let amp = spec.passby_rms * 2f64.sqrt();
    (0..n)
        .map(|i| {
            let t = i as f64 / FS;
            let mut x = spec.noise_rms * 3f64.sqrt() * noise();
            for c in &spec.passbys_s {
                let u = (t - c) / 10.0 + 0.5;
                if (0.0..1.0).contains(&u) {
                    let env = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * u).cos();
                    x += amp * env * (2.0 * std::f64::consts::PI * 8.0 * t).sin();
                }
            }
            x as f32
        })
        .collect()
}

/// Writes the synthetic recording: site `synth`, sensor `acc1`, 1 s blocks, z axis.
pub fn write_recording(path: &Path, spec: &Spec) {
    let x = synth_signal(spec);
    let mut w = RecordingWriter::create(path, &WriterOptions::default()).unwrap();
    let ch = w.add_sensor("synth", "acc1", &SensorConstants::default()).unwrap();
    let bs = FS as usize;
    for k in 0..spec.duration_s {
        if spec.missing_blocks.contains(&k) {
            continue;
        }
        let z = x[k * bs..(k + 1) * bs].to_vec();
        let b = SampleBlock {
            sensor_id: "synth/acc1".into(),
            channel: "/vib/synth/acc1/accel".into(),
            t0: TimestampNs(T0_NS + k as i64 * 1_000_000_000),
            sample_rate_hz: FS,
            first_sample_index: (k * bs) as u64,
            x: vec![],
            y: vec![],
            z,
            flags: if spec.clipped_blocks.contains(&k) { FLAG_CLIPPING } else { 0 },
        };
        w.write_sample_block(ch, &b).unwrap();
    }
    w.finish().unwrap();
}

/// The crate root (for the bundled site).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A config file in `dir` replaying `recording` fast, HTTP on port 0, state in `dir/state`.
pub fn write_config(dir: &Path, recording: &Path, extra: &str) -> PathBuf {
    let text = format!(
        "site = {site:?}\nstate_dir = {state:?}\ninterval_s = 10.0\ngrace_s = 10.0\n\
         [http]\nlisten = \"127.0.0.1:0\"\n\
         [[sources.replay]]\npath = {rec:?}\npacing = \"fast\"\n\
         [health]\nclear_after_s = 5.0\noffline_s = 30.0\ncheck_every_s = 0.2\n{extra}\n",
        site = root().join("calibration/tianjin-line3").display().to_string(),
        state = dir.join("state").display().to_string(),
        rec = recording.display().to_string(),
    );
    let p = dir.join("serve.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// Spawns `metrovib serve --config CONFIG ARGS…`, stderr to `dir/serve.log`.
pub fn spawn(config: &Path, args: &[&str], envs: &[(&str, &str)]) -> Child {
    let log = config.with_extension("log");
    let f = std::fs::OpenOptions::new().create(true).append(true).open(&log).unwrap();
    let mut c = Command::new(env!("CARGO_BIN_EXE_metrovib"));
    c.arg("serve").arg("--config").arg(config).args(args);
    c.env("RUST_LOG", "info,metrovib::alert=info");
    for (k, v) in envs {
        c.env(k, v);
    }
    c.stdout(Stdio::null()).stderr(f).current_dir(root());
    c.spawn().unwrap()
}

/// The log of a spawned daemon.
pub fn log(config: &Path) -> String {
    std::fs::read_to_string(config.with_extension("log")).unwrap_or_default()
}

/// Waits for the exit status (panics after `timeout`, killing the child).
pub fn wait(child: &mut Child, timeout: Duration) -> std::process::ExitStatus {
    let t = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        if t.elapsed() > timeout {
            let _ = child.kill();
            panic!("daemon did not exit within {timeout:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The HTTP address the daemon wrote to `<state>/http.addr`.
pub fn http_addr(state: &Path, timeout: Duration) -> SocketAddr {
    let t = Instant::now();
    loop {
        if let Ok(s) = std::fs::read_to_string(state.join("http.addr")) {
            if let Ok(a) = s.trim().parse() {
                return a;
            }
        }
        assert!(t.elapsed() < timeout, "no http.addr in {}", state.display());
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// GET: (status, body).
pub fn get(addr: SocketAddr, path: &str) -> (u16, String) {
    let url = format!("http://{addr}{path}");
    match ureq::get(&url).timeout(Duration::from_secs(20)).call() {
        Ok(r) => {
            let code = r.status();
            let mut s = String::new();
            r.into_reader().read_to_string(&mut s).unwrap();
            (code, s)
        }
        Err(ureq::Error::Status(code, r)) => (code, r.into_string().unwrap_or_default()),
        Err(e) => panic!("GET {url}: {e}"),
    }
}

/// Polls `f` until it returns `Some` (panics after `timeout`).
pub fn until<T>(timeout: Duration, what: &str, mut f: impl FnMut() -> Option<T>) -> T {
    let t = Instant::now();
    loop {
        if let Some(v) = f() {
            return v;
        }
        assert!(t.elapsed() < timeout, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// Opens the daemon's database.
pub fn db(state: &Path) -> rusqlite::Connection {
    rusqlite::Connection::open(state.join("metrovib.sqlite")).unwrap()
}

pub fn count(c: &rusqlite::Connection, sql: &str) -> i64 {
    c.query_row(sql, [], |r| r.get(0)).unwrap()
}

/// (seq, key, status) of every alert row, by seq.
pub fn alert_rows(c: &rusqlite::Connection) -> Vec<(i64, String, String)> {
    let mut st = c.prepare("SELECT seq, key, status FROM alerts ORDER BY seq").unwrap();
    st.query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)))
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap()
}

/// Every key's statuses alternate raised, cleared, raised, … (no duplicate state change).
pub fn assert_alternating(rows: &[(i64, String, String)]) {
    let mut last: std::collections::BTreeMap<&str, &str> = Default::default();
    for (seq, key, status) in rows {
        let prev = last.insert(key.as_str(), status.as_str());
        match (prev, status.as_str()) {
            (None, "raised") | (Some("cleared"), "raised") | (Some("raised"), "cleared") => {}
            other => panic!("seq {seq} {key}: {other:?} is a duplicate state change"),
        }
    }
    let seqs: Vec<i64> = rows.iter().map(|r| r.0).collect();
    let want: Vec<i64> = (1..=rows.len() as i64).collect();
    assert_eq!(seqs, want, "seq is contiguous from 1");
}

/// Sends a signal to the child.
pub fn signal(child: &Child, sig: nix::sys::signal::Signal) {
    nix::sys::signal::kill(nix::unistd::Pid::from_raw(child.id() as i32), sig).unwrap();
}

/// `PRAGMA integrity_check` result (`ok` when consistent).
pub fn integrity(c: &rusqlite::Connection) -> String {
    c.query_row("PRAGMA integrity_check", [], |r| r.get(0)).unwrap()
}

/// The key prefix of the synthetic sensor's alerts (default profile: vc-d, GB 10070 day/night).
pub const KEY: &str = "tianjin-line3/synth/acc1";

/// Statuses of one key, in seq order.
pub fn statuses(rows: &[(i64, String, String)], key: &str) -> Vec<String> {
    rows.iter().filter(|r| r.1 == key).map(|r| r.2.clone()).collect()
}
