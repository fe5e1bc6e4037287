//! Test fixture shared by the Alertmanager tests: a real `prometheus-alertmanager` (Debian
//! package) started on a loopback port with a null receiver, clustering off and its own
//! temporary storage, waited for until `/-/ready`, and killed on drop.
#![allow(dead_code)]

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How long Alertmanager may take to become ready.
pub const READY_WAIT: Duration = Duration::from_secs(30);

/// The binary (`$METROVIB_ALERTMANAGER`, default the Debian path), if it exists.
pub fn binary_path() -> PathBuf {
    PathBuf::from(
        std::env::var("METROVIB_ALERTMANAGER")
            .unwrap_or_else(|_| "/usr/bin/prometheus-alertmanager".into()),
    )
}

/// A running Alertmanager, killed on drop.
pub struct Am {
    child: Child,
    pub port: u16,
    _dir: tempfile::TempDir,
}

impl Am {
    pub fn start(bin: &Path, port: u16) -> Am {
        let dir = tempfile::tempdir().unwrap();
        let cfg = dir.path().join("am.yml");
        std::fs::write(
            &cfg,
            "route:\n  receiver: \"null\"\n  group_wait: 1s\n  group_interval: 1s\n  repeat_interval: 1h\n\
             receivers:\n  - name: \"null\"\n",
        )
        .unwrap();
        let child = Command::new(bin)
            .arg(format!("--config.file={}", cfg.display()))
            .arg(format!("--storage.path={}", dir.path().display()))
            .arg(format!("--web.listen-address=127.0.0.1:{port}"))
            .arg("--cluster.listen-address=")
            .arg("--log.level=warn")
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .unwrap();
        let am = Am { child, port, _dir: dir };
        let t0 = Instant::now();
        loop {
            if let Ok(r) =
                ureq::get(&format!("{}/-/ready", am.base())).timeout(Duration::from_secs(2)).call()
            {
                if r.status() == 200 {
                    break;
                }
            }
            assert!(
                t0.elapsed() < READY_WAIT,
                "alertmanager on port {port} not ready within {READY_WAIT:?}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
        am
    }

    pub fn base(&self) -> String {
        format!("http://127.0.0.1:{}", self.port)
    }

    /// Alerts Alertmanager lists (active, silenced, inhibited and unprocessed; not resolved).
    pub fn alerts(&self) -> Vec<Value> {
        let r = ureq::get(&format!("{}/api/v2/alerts", self.base())).call().unwrap();
        let v: Value = r.into_json().unwrap();
        v.as_array().unwrap().clone()
    }
}

impl Drop for Am {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
