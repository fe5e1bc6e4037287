//! `metrovib serve` with live transports, every part real: the daemon binary with a zenoh source
//! listening on loopback, Rust zenoh publishers (AccelBlock CDR) and the Python publisher
//! (`tests/py/zenoh_pub.py`), a zenoh subscriber on `vib/<site>/alerts`, liveliness tokens, and
//! the real `prometheus-alertmanager`.
//!
//! * `live_alarm_over_zenoh_reaches_the_zenoh_alert_topic_and_python_blocks_arrive`
//! * `liveliness_token_gone_raises_offline_and_a_returning_publisher_clears_it`
//! * `alertmanager_lists_the_live_alarm_then_resolves_it`
//! * `alertmanager_down_at_first_gets_the_queued_alert_once_started`
//! * `live_config_problems_are_reported_with_their_key_paths`
//! * `zenoh_sink_without_a_source_uses_its_own_session`
//!
//! Ports 18400–18499. Every wait is bounded; the daemon and Alertmanager are killed on drop.

#![allow(clippy::unwrap_used)] // test code: a panic is a test failure

use crate::alertmanager_common;
use crate::serve_common;

use alertmanager_common::{binary_path, Am};
use metrovib::app::serve::config::ServeConfig;
use metrovib::sample::SampleBlock;
use metrovib::source::accel_block::{AccelBlock, ACCEL_BLOCK_SCHEMA_NAME};
use metrovib::units::TimestampNs;
use serde_json::Value;
use serve_common::{db, get, http_addr, root};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use zenoh::bytes::Encoding;
use zenoh::qos::CongestionControl;
use zenoh::Session;

const SITE: &str = "tianjin-line3";
const SENSOR: &str = "p36";
const WAIT: Duration = Duration::from_secs(60);
const FS: f64 = 256.0;
/// Block length in samples (0.25 s).
const N: usize = 64;

fn ep(port: u16) -> String {
    format!("tcp/127.0.0.1:{port}")
}

/// A running daemon, killed on drop (a failing test leaves nothing behind).
struct Daemon {
    child: Child,
    config: PathBuf,
}

impl Daemon {
    fn start(dir: &Path, extra: &str) -> Daemon {
        let text = format!(
            "site = {site:?}\nstate_dir = {state:?}\ninterval_s = 1.0\ngrace_s = 5.0\n\
             [http]\nlisten = \"127.0.0.1:0\"\n\
             [health]\nclear_after_s = 1.0\noffline_s = 2.0\ncheck_every_s = 0.2\n\
             [events]\nrecord_mcap = false\n{extra}\n",
            site = root().join("calibration/tianjin-line3").display().to_string(),
            state = dir.join("state").display().to_string(),
        );
        let config = dir.join("serve.toml");
        std::fs::write(&config, text).unwrap();
        let child = serve_common::spawn(&config, &[], &[]);
        Daemon { child, config }
    }

    fn state(&self) -> PathBuf {
        self.config.parent().unwrap().join("state")
    }

    fn log(&self) -> String {
        serve_common::log(&self.config)
    }

    /// SIGTERM and a clean exit.
    fn stop(mut self) {
        serve_common::signal(&self.child, nix::sys::signal::Signal::SIGTERM);
        let st = serve_common::wait(&mut self.child, WAIT);
        assert!(st.success(), "daemon exit {st:?}\n{}", self.log());
    }
}

impl Drop for Daemon {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

async fn open_peer(connect: &[u16]) -> Session {
    let mut c = zenoh::Config::default();
    let list = serde_json::to_string(&connect.iter().map(|p| ep(*p)).collect::<Vec<_>>()).unwrap();
    c.insert_json5("mode", "\"peer\"").unwrap();
    c.insert_json5("listen/endpoints", "[]").unwrap();
    c.insert_json5("connect/endpoints", &list).unwrap();
    c.insert_json5("scouting/multicast/enabled", "false").unwrap();
    tokio::time::timeout(WAIT, zenoh::open(c)).await.unwrap().unwrap()
}

async fn close(s: Session) {
    tokio::time::timeout(Duration::from_secs(10), s.close()).await.unwrap().unwrap();
}

fn wall_ns() -> i64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().as_nanos() as i64
}

/// A live publisher of one sensor: AccelBlock CDR on `vib/<site>/<sensor>/accel`, 0.25 s blocks
/// at 256 Hz paced in real time, data time = wall time, an 8 Hz tone of `rms` m/s² on x and z.
struct Pub {
    session: Session,
    publisher: zenoh::pubsub::Publisher<'static>,
    _token: Option<zenoh::liveliness::LivelinessToken>,
    t0_ns: i64,
    start: tokio::time::Instant,
    k: u64,
}

impl Pub {
    async fn open(port: u16, token: bool) -> Pub {
        let session = open_peer(&[port]).await;
        let key = format!("vib/{SITE}/{SENSOR}/accel");
        let publisher = session
            .declare_publisher(key.clone())
            .encoding(Encoding::APPLICATION_CDR.with_schema(ACCEL_BLOCK_SCHEMA_NAME))
            .congestion_control(CongestionControl::Block)
            .await
            .unwrap();
        let t = Instant::now();
        while !publisher.matching_status().await.unwrap().matching() {
            assert!(t.elapsed() < WAIT, "the daemon did not subscribe to {key} within {WAIT:?}");
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        let _token = if token {
            let k = format!("vib/alive/{SITE}/{SENSOR}");
            Some(session.liveliness().declare_token(k).await.unwrap())
        } else {
            None
        };
        Pub {
            session,
            publisher,
            _token,
            t0_ns: wall_ns(),
            start: tokio::time::Instant::now(),
            k: 0,
        }
    }

    /// Publishes `secs` of signal in real time.
    async fn run(&mut self, secs: f64, rms: f64) {
        let blocks = (secs * FS / N as f64).ceil() as u64;
        let amp = rms * 2f64.sqrt();
        for _ in 0..blocks {
            let k = self.k;
            let v: Vec<f32> = (0..N)
                .map(|i| {
                    let t = (k as usize * N + i) as f64 / FS;
                    let noise = 1e-9 * ((k as usize * N + i) as f64 * 1.7).sin();
                    (amp * (2.0 * std::f64::consts::PI * 8.0 * t).sin() + noise) as f32
                })
                .collect();
            let b = SampleBlock {
                sensor_id: format!("{SITE}/{SENSOR}"),
                channel: String::new(),
                t0: TimestampNs(self.t0_ns + (k as f64 * N as f64 / FS * 1e9) as i64),
                sample_rate_hz: FS,
                first_sample_index: k * N as u64,
                x: v.clone(),
                y: vec![0.0; N],
                z: v,
                flags: 0,
            };
            let due = self.start + Duration::from_secs_f64(k as f64 * N as f64 / FS);
            tokio::time::sleep_until(due).await;
            let bytes = AccelBlock::from_sample_block(&b, "frame").encode().unwrap();
            self.publisher.put(bytes).await.unwrap();
            self.k += 1;
        }
    }

    async fn close(self) {
        drop(self._token);
        drop(self.publisher);
        close(self.session).await;
    }
}

fn metric(addr: std::net::SocketAddr, name: &str) -> Option<f64> {
    let (code, body) = get(addr, "/metrics");
    assert_eq!(code, 200);
    body.lines()
        .find(|l| l.starts_with(name) && !l.starts_with('#'))
        .and_then(|l| l.rsplit(' ').next())
        .and_then(|v| v.parse().ok())
}

/// Waits for a notification on the alert subscriber matching `f`.
async fn next_alert(
    sub: &zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
    what: &str,
    f: impl Fn(&Value) -> bool,
) -> Value {
    let t = Instant::now();
    loop {
        let left = WAIT.saturating_sub(t.elapsed());
        let s = tokio::time::timeout(left, sub.recv_async())
            .await
            .unwrap_or_else(|_| panic!("no {what} on the alert topic within {WAIT:?}"))
            .unwrap();
        let v: Value = serde_json::from_slice(&s.payload().to_bytes()).unwrap();
        if f(&v) {
            return v;
        }
    }
}

fn live_toml(port: u16) -> String {
    format!("[sources.zenoh]\nlisten = [\"{}\"]\n", ep(port))
}

/// The test's publishers run while the daemon's own loop waits, so the polling helpers run on
/// blocking threads.
async fn blocking<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    tokio::task::spawn_blocking(f).await.unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn live_alarm_over_zenoh_reaches_the_zenoh_alert_topic_and_python_blocks_arrive() {
    let port = 18401;
    let dir = tempfile::tempdir().unwrap();
    let d = Daemon::start(
        dir.path(),
        &format!("{}[sources.zenoh.recording]\n[sinks.zenoh]\nenabled = true\n", live_toml(port)),
    );
    let addr = {
        let st = d.state();
        blocking(move || http_addr(&st, WAIT)).await
    };
    let sub_session = open_peer(&[port]).await;
    let sub = sub_session.declare_subscriber(format!("vib/{SITE}/alerts")).await.unwrap();
    let mut p = Pub::open(port, true).await;
    // Quiet first (an analysis baseline), then a tone far above every criterion.
    p.run(1.0, 1e-7).await;
    let pub_task = tokio::spawn(async move {
        p.run(4.0, 0.5).await;
        p
    });
    let alarm = next_alert(&sub, "raised alarm", |v| {
        v["status"] == "raised" && v["severity"] == "alarm" && v["sensor"] == SENSOR
    })
    .await;
    assert_eq!(alarm["site"], SITE);
    assert!(alarm["key"].as_str().unwrap().starts_with(&format!("{SITE}/{SENSOR}/")), "{alarm}");
    assert!(alarm["value"].as_f64().unwrap() > alarm["limit"].as_f64().unwrap(), "{alarm}");
    let p = pub_task.await.unwrap();
    p.close().await;

    // Live counters in /metrics.
    let received = blocking(move || {
        serve_common::until(WAIT, "20 live samples counted", || {
            metric(addr, "metrovib_live_received_total").filter(|v| *v >= 20.0)
        })
    })
    .await;
    assert!(received >= 20.0, "received {received}");

    // The Python publisher (an independent CDR encoder): its blocks reach the analysis.
    let before = metric(addr, "metrovib_live_decoded_total").unwrap();
    let py = std::env::var("METROVIB_PYTHON").unwrap_or_else(|_| "python3".into());
    let out = blocking(move || {
        Command::new(py)
            .arg(root().join("tests/py/zenoh_pub.py"))
            .args(["accel", &ep(port), &format!("vib/{SITE}/py1/accel"), "tianjin-line3/py1", "20"])
            .stderr(Stdio::piped())
            .output()
            .unwrap()
    })
    .await;
    assert!(
        out.status.success() && String::from_utf8_lossy(&out.stdout).contains("published 20"),
        "python publisher failed (needs eclipse-zenoh): {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got = blocking(move || {
        serve_common::until(WAIT, "python blocks decoded", || {
            metric(addr, "metrovib_live_decoded_total").filter(|v| *v >= before + 20.0)
        })
    })
    .await;
    assert!(got >= before + 20.0);
    let (_, sensors) = get(addr, "/api/sensors");
    assert!(sensors.contains("tianjin-line3/py1"), "{sensors}");

    drop(sub);
    close(sub_session).await;
    let state = d.state();
    blocking(move || d.stop()).await;
    // The rolling recording was finished into <state>/live.
    let files: Vec<_> = std::fs::read_dir(state.join("live")).unwrap().collect();
    assert!(!files.is_empty(), "no rolling recording in {}", state.join("live").display());
    // The SQLite alert rows agree with what the zenoh sink published.
    let c = db(&state);
    let n = serve_common::count(
        &c,
        "SELECT count(*) FROM alerts WHERE key LIKE 'tianjin-line3/p36/%alarm'",
    );
    assert!(n >= 1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn liveliness_token_gone_raises_offline_and_a_returning_publisher_clears_it() {
    let port = 18411;
    let dir = tempfile::tempdir().unwrap();
    let d = Daemon::start(dir.path(), &format!("{}[sinks.zenoh]\n", live_toml(port)));
    let sub_session = open_peer(&[port]).await;
    let sub = sub_session.declare_subscriber(format!("vib/{SITE}/alerts")).await.unwrap();
    let mut p = Pub::open(port, true).await;
    p.run(1.5, 1e-7).await;
    p.close().await;
    let off = next_alert(&sub, "raised offline", |v| {
        v["status"] == "raised" && v["criterion"] == "offline" && v["sensor"] == SENSOR
    })
    .await;
    assert_eq!(off["severity"], "health");
    // A new publisher (new session, new token) returns.
    let mut p = Pub::open(port, true).await;
    let run = tokio::spawn(async move {
        p.run(5.0, 1e-7).await;
        p
    });
    let cleared = next_alert(&sub, "cleared offline", |v| {
        v["status"] == "cleared" && v["criterion"] == "offline" && v["sensor"] == SENSOR
    })
    .await;
    assert_eq!(cleared["key"], off["key"]);
    run.await.unwrap().close().await;
    drop(sub);
    close(sub_session).await;
    let state = d.state();
    blocking(move || d.stop()).await;
    let rows = serve_common::alert_rows(&db(&state));
    let st = serve_common::statuses(&rows, off["key"].as_str().unwrap());
    assert!(st.starts_with(&["raised".to_string(), "cleared".to_string()]), "{st:?}");
}

fn am_binary() -> PathBuf {
    let p = binary_path();
    assert!(p.exists(), "{} not found (Debian package prometheus-alertmanager)", p.display());
    p
}

/// The listed (not resolved) criterion alerts of the live sensor.
fn alarms(am: &Am) -> Vec<Value> {
    am.alerts()
        .into_iter()
        .filter(|a| a["labels"]["sensor"] == SENSOR && a["labels"]["alertname"] != "MetrovibHealth")
        .collect()
}

fn am_toml(port: u16, am_port: u16) -> String {
    format!(
        "{}[sinks.alertmanager]\nurl = \"http://127.0.0.1:{am_port}\"\ntimeout_ms = 2000\n\
         resend_every_s = 0\n",
        live_toml(port)
    )
}

async fn wait_alarm_listed(am: Am) -> (Am, Value) {
    blocking(move || {
        let a = serve_common::until(WAIT, "the alarm in alertmanager", || {
            alarms(&am).into_iter().find(|a| a["labels"]["severity"] == "alarm")
        });
        (am, a)
    })
    .await
}

fn check_labels(a: &Value) {
    assert_eq!(a["labels"]["site"], SITE, "{a}");
    assert_eq!(a["labels"]["sensor"], SENSOR, "{a}");
    assert!(a["labels"]["criterion"].as_str().is_some_and(|c| !c.is_empty()), "{a}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn alertmanager_lists_the_live_alarm_then_resolves_it() {
    let (port, am_port) = (18421, 18422);
    let am = blocking(move || Am::start(&am_binary(), am_port)).await;
    let dir = tempfile::tempdir().unwrap();
    let d = Daemon::start(dir.path(), &am_toml(port, am_port));
    let mut p = Pub::open(port, true).await;
    p.run(1.0, 1e-7).await;
    p.run(3.0, 0.5).await;
    let (am, a) = wait_alarm_listed(am).await;
    check_labels(&a);
    // Quiet again: the alarm clears and Alertmanager no longer lists it (resolved).
    // 30 s: the interval's low bands come from the streaming filter bank, whose 1–2.5 Hz
    // band-passes ring down over several seconds after the loud phase (a 40 dB decay of the
    // 1 Hz band takes ≈ 6 s), so the alarms in those bands clear only after that.
    let quiet = tokio::spawn(async move {
        p.run(30.0, 1e-7).await;
        p
    });
    let cfg = d.config.clone();
    let am = blocking(move || {
        let t = Instant::now();
        while !alarms(&am).is_empty() {
            assert!(
                t.elapsed() < WAIT,
                "alarm not resolved in alertmanager: {:?}\n{}",
                alarms(&am),
                serve_common::log(&cfg)
            );
            std::thread::sleep(Duration::from_millis(100));
        }
        am
    })
    .await;
    quiet.await.unwrap().close().await;
    blocking(move || d.stop()).await;
    drop(am);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn alertmanager_down_at_first_gets_the_queued_alert_once_started() {
    let (port, am_port) = (18431, 18432);
    let dir = tempfile::tempdir().unwrap();
    let d = Daemon::start(dir.path(), &am_toml(port, am_port));
    let addr = {
        let st = d.state();
        blocking(move || http_addr(&st, WAIT)).await
    };
    let mut p = Pub::open(port, true).await;
    p.run(1.0, 1e-7).await;
    p.run(3.0, 0.5).await;
    // Raised, but not deliverable: it waits in the outbox (queued, retried).
    blocking(move || {
        serve_common::until(WAIT, "a queued alertmanager notification", || {
            let (_, m) = get(addr, "/metrics");
            m.lines()
                .find(|l| l.starts_with("metrovib_sink_queued{sink=\"alertmanager\"}"))
                .and_then(|l| l.rsplit(' ').next())
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|v| *v >= 1.0)
        })
    })
    .await;
    let am = blocking(move || Am::start(&am_binary(), am_port)).await;
    let keep = tokio::spawn(async move {
        p.run(6.0, 0.5).await;
        p
    });
    let (am, a) = wait_alarm_listed(am).await;
    check_labels(&a);
    keep.await.unwrap().close().await;
    blocking(move || d.stop()).await;
    drop(am);
}

#[test]
fn live_config_problems_are_reported_with_their_key_paths() {
    let bad = "[sources.zenoh]\nlisten = [\"udp/1.2.3.4:7447\"]\nring_capacity = 0\n\
               [sources.zenoh.recording]\nmax_bytes = 10\n\
               [sinks.alertmanager]\nurl = \"https://am:9093\"\n\
               [sinks.zenoh]\nconnect = [\"tcp/127.0.0.1:1\"]\n";
    let e = ServeConfig::parse(bad, Path::new("t.toml")).unwrap_err().to_string();
    for key in [
        "sources.zenoh.listen[0]",
        "sources.zenoh.ring_capacity",
        "sources.zenoh.recording.max_bytes",
        "sinks.alertmanager.url",
        "sinks.zenoh",
    ] {
        assert!(e.contains(&format!("{key}: ")), "{key} missing in {e}");
    }
    let e = ServeConfig::parse("[sinks.zenoh]\n", Path::new("t.toml")).unwrap_err().to_string();
    assert!(e.contains("sinks.zenoh: without [sources.zenoh]"), "{e}");
    let e = ServeConfig::parse("[sources.zenoh]\nlisten = []\nfoo = 1\n", Path::new("t.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("sources.zenoh.foo"), "{e}");
    let ok = ServeConfig::parse(
        "[sources.zenoh]\nlisten = [\"tcp/127.0.0.1:7447\"]\n[sources.zenoh.recording]\n\
         [sinks.zenoh]\n[sinks.alertmanager]\nurl = \"http://127.0.0.1:9093\"\n",
        Path::new("t.toml"),
    )
    .unwrap();
    assert!(ok.sources.zenoh.is_some() && ok.sinks.zenoh.is_some());
    let again = ServeConfig::parse(&ok.to_toml().unwrap(), Path::new("again")).unwrap();
    assert_eq!(again, ok);
}

/// `[sinks.zenoh]` without a zenoh source: the sink opens its own session from `connect` and
/// publishes the alarms of a replay (paced ×10, so the session is up before the first pass-by).
#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn zenoh_sink_without_a_source_uses_its_own_session() {
    let port = 18441;
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("synth.mcap");
    serve_common::write_recording(&rec, &serve_common::Spec::default());
    let mut c = zenoh::Config::default();
    c.insert_json5("mode", "\"peer\"").unwrap();
    c.insert_json5("listen/endpoints", &format!("[\"{}\"]", ep(port))).unwrap();
    c.insert_json5("scouting/multicast/enabled", "false").unwrap();
    let s = tokio::time::timeout(WAIT, zenoh::open(c)).await.unwrap().unwrap();
    let sub = s.declare_subscriber(format!("vib/{SITE}/alerts")).await.unwrap();
    let d = Daemon::start(
        dir.path(),
        &format!(
            "[[sources.replay]]\npath = {:?}\npacing = \"realtime\"\nspeed = 10.0\n\
             [sinks.zenoh]\nconnect = [\"{}\"]\n",
            rec.display().to_string(),
            ep(port)
        ),
    );
    let a = next_alert(&sub, "raised alarm of the replay", |v| {
        v["status"] == "raised" && v["severity"] == "alarm" && v["sensor"] == "synth/acc1"
    })
    .await;
    assert_eq!(a["site"], SITE);
    blocking(move || d.stop()).await;
    drop(sub);
    close(s).await;
}
