//! The live zenoh source against real zenoh sessions on loopback: Rust and Python publishers,
//! AccelBlock and Imu payloads, liveliness, the train log, malformed payloads, ring overflow and a restarting
//! peer. Every wait is bounded; every session is closed explicitly.
//!
//! Ports: 18210–18219 (one per test; the brief's range for fixed ports is 18200–18399).
//! The Python tests need `python3` with `eclipse-zenoh==1.10.2` (or `$METROVIB_PYTHON`); without
//! it they FAIL saying so, unless `METROVIB_WITHOUT_PYTHON=1` leaves them out on purpose (never
//! under `CI=true`).

#![allow(clippy::unwrap_used)] // test code: a panic is a test failure

use metrovib::sample::SampleBlock;
use metrovib::source::accel_block::{AccelBlock, ACCEL_BLOCK_SCHEMA_NAME};
use metrovib::source::imu::{encode_imu, IMU_SCHEMA_NAME};
use metrovib::source::live::LiveEvent;
use metrovib::source::zenoh::{ZenohSource, ZenohSourceConfig};
use metrovib::units::TimestampNs;
use std::path::Path;
use std::process::Command;
use std::time::Duration;
use zenoh::bytes::Encoding;
use zenoh::pubsub::Publisher;
use zenoh::qos::CongestionControl;
use zenoh::Session;

const SITE: &str = "site";
const WAIT: Duration = Duration::from_secs(20);

fn ep(port: u16) -> String {
    format!("tcp/127.0.0.1:{port}")
}

fn source_cfg(listen: &[u16], connect: &[u16]) -> ZenohSourceConfig {
    ZenohSourceConfig {
        listen: listen.iter().map(|p| ep(*p)).collect(),
        connect: connect.iter().map(|p| ep(*p)).collect(),
        key_expr: Some(format!("vib/{SITE}/*/*")),
        ..Default::default()
    }
}

async fn open_peer(listen: &[u16], connect: &[u16]) -> Session {
    let mut c = zenoh::Config::default();
    let list =
        |v: &[u16]| serde_json::to_string(&v.iter().map(|p| ep(*p)).collect::<Vec<_>>()).unwrap();
    c.insert_json5("mode", "\"peer\"").unwrap();
    c.insert_json5("listen/endpoints", &list(listen)).unwrap();
    c.insert_json5("connect/endpoints", &list(connect)).unwrap();
    c.insert_json5("scouting/multicast/enabled", "false").unwrap();
    tokio::time::timeout(WAIT, zenoh::open(c)).await.unwrap().unwrap()
}

async fn close(s: Session) {
    tokio::time::timeout(Duration::from_secs(10), s.close()).await.unwrap().unwrap();
}

async fn publisher(s: &Session, key: &str, schema: &str) -> Publisher<'static> {
    publisher_with(s, key, Encoding::APPLICATION_CDR.with_schema(schema)).await
}

/// A publisher with `encoding`, returned once a subscriber matches it.
async fn publisher_with(s: &Session, key: &str, encoding: Encoding) -> Publisher<'static> {
    let p = s
        .declare_publisher(key.to_string())
        .encoding(encoding)
        .congestion_control(CongestionControl::Block)
        .await
        .unwrap();
    let t0 = std::time::Instant::now();
    while !p.matching_status().await.unwrap().matching() {
        assert!(t0.elapsed() < WAIT, "no subscriber matched {key} within {WAIT:?}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    p
}

async fn next_event(src: &ZenohSource) -> LiveEvent {
    tokio::time::timeout(WAIT, src.recv())
        .await
        .unwrap_or_else(|_| panic!("no event within {WAIT:?}; stats {:?}", src.stats()))
        .expect("source closed")
}

async fn next_block(src: &ZenohSource) -> SampleBlock {
    match next_event(src).await {
        LiveEvent::Block(b) => b,
        other => panic!("expected a block, got {other:?}"),
    }
}

/// A block with awkward values (negative zero, subnormals, extremes, NaN) for bit-exact checks.
fn test_block(sensor: &str, k: u64) -> SampleBlock {
    let special = [-0.0f32, f32::MIN_POSITIVE / 8.0, f32::MAX, f32::MIN, f32::NAN, 1e-30];
    let x: Vec<f32> = (0..64)
        .map(|i| if i < 6 { special[i] } else { ((k * 64 + i as u64) as f32 * 0.37).sin() })
        .collect();
    SampleBlock {
        sensor_id: format!("{SITE}/{sensor}"),
        channel: String::new(),
        t0: TimestampNs(1_700_000_000_000_000_000 + k as i64 * 64_000_000),
        sample_rate_hz: 1000.0,
        first_sample_index: k * 64,
        y: x.iter().map(|v| -v).collect(),
        z: x.iter().map(|v| v * 0.5 + 9.81).collect(),
        x,
        flags: (k % 3) as u32,
    }
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|f| f.to_bits()).collect()
}

fn encode(b: &SampleBlock) -> Vec<u8> {
    AccelBlock::from_sample_block(b, "frame").encode().unwrap()
}

fn assert_same_block(got: &SampleBlock, sent: &SampleBlock, key: &str) {
    assert_eq!(got.sensor_id, sent.sensor_id);
    assert_eq!(got.channel, format!("/{key}"));
    assert_eq!(got.t0, sent.t0);
    assert_eq!(got.sample_rate_hz.to_bits(), sent.sample_rate_hz.to_bits());
    assert_eq!(got.first_sample_index, sent.first_sample_index);
    assert_eq!(got.flags, sent.flags);
    assert_eq!(bits(&got.x), bits(&sent.x));
    assert_eq!(bits(&got.y), bits(&sent.y));
    assert_eq!(bits(&got.z), bits(&sent.z));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn rust_publisher_blocks_arrive_bit_exact() {
    let src = ZenohSource::open(&source_cfg(&[18210], &[]), SITE).await.unwrap();
    let peer = open_peer(&[], &[18210]).await;
    let key = format!("vib/{SITE}/p1/accel");
    let p = publisher(&peer, &key, ACCEL_BLOCK_SCHEMA_NAME).await;
    let sent: Vec<SampleBlock> = (0..20).map(|k| test_block("p1", k)).collect();
    for b in &sent {
        p.put(encode(b)).await.unwrap();
    }
    for b in &sent {
        assert_same_block(&next_block(&src).await, b, &key);
    }
    let st = src.stats();
    assert_eq!((st.received, st.decoded, st.malformed, st.dropped), (20, 20, 0, 0), "{st:?}");
    let ps = &st.per_sensor[&format!("{SITE}/p1")];
    assert_eq!((ps.blocks, ps.samples, ps.next_index), (20, 20 * 64, 20 * 64));
    drop(p);
    close(peer).await;
    src.close().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn imu_from_rust_is_assembled_into_blocks() {
    let mut cfg = source_cfg(&[18218], &[]);
    cfg.imu_block_s = 0.5;
    let src = ZenohSource::open(&cfg, SITE).await.unwrap();
    let peer = open_peer(&[], &[18218]).await;
    let key = format!("vib/{SITE}/imu1/imu");
    let p = publisher(&peer, &key, IMU_SCHEMA_NAME).await;
    // 200 samples at 200 Hz: the rate is estimated from the first 64; 100-sample blocks.
    for k in 0..200i64 {
        let t = TimestampNs(1_700_000_000_000_000_000 + k * 5_000_000);
        p.put(encode_imu(t, "imu_link", [k as f64 * 0.25, 1.0, -9.8])).await.unwrap();
    }
    for j in 0..2u64 {
        let b = next_block(&src).await;
        assert_eq!(b.sensor_id, format!("{SITE}/imu1"));
        assert_eq!(b.first_sample_index, j * 100);
        assert!((b.sample_rate_hz - 200.0).abs() < 1e-6, "{}", b.sample_rate_hz);
        assert_eq!(b.len(), 100);
        let want: Vec<f32> = (0..100).map(|i| ((j * 100 + i) as f64 * 0.25) as f32).collect();
        assert_eq!(b.x, want);
    }
    drop(p);
    close(peer).await;
    src.close().await;
}

fn spawn_py(py: &str, args: &[&str]) -> std::process::Child {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/py/zenoh_pub.py");
    Command::new(py)
        .arg(script)
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

async fn wait_py(child: std::process::Child) {
    let out =
        tokio::time::timeout(WAIT, tokio::task::spawn_blocking(move || child.wait_with_output()))
            .await
            .expect("python publisher did not exit")
            .unwrap()
            .unwrap();
    assert!(
        out.status.success(),
        "python publisher failed: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn python_accel_block_publisher() {
    let Some(py) = crate::tools::python("zenoh", "eclipse-zenoh==1.10.2") else { return };
    let src = ZenohSource::open(&source_cfg(&[18211], &[]), SITE).await.unwrap();
    let key = format!("vib/{SITE}/py1/accel");
    let child = spawn_py(&py, &["accel", &ep(18211), &key, &format!("{SITE}/py1"), "12"]);
    for b in 0..12u64 {
        let got = next_block(&src).await;
        assert_eq!(got.sensor_id, format!("{SITE}/py1"));
        assert_eq!(got.channel, format!("/{key}"));
        assert_eq!(got.t0, TimestampNs(1_700_000_000_000_000_000 + b as i64 * 100_000_000));
        assert_eq!(
            (got.first_sample_index, got.flags, got.sample_rate_hz),
            (b * 100, (b % 4) as u32, 1000.0)
        );
        let x: Vec<f32> = (0..100).map(|i| (0.001 * (b * 100 + i) as f64) as f32).collect();
        let y: Vec<f32> = (0..100).map(|i| (-0.5 + 0.01 * i as f64) as f32).collect();
        let z: Vec<f32> = (0..100).map(|i| (9.81 + 0.0001 * i as f64) as f32).collect();
        assert_eq!(
            (bits(&got.x), bits(&got.y), bits(&got.z)),
            (bits(&x), bits(&y), bits(&z)),
            "block {b}"
        );
    }
    wait_py(child).await;
    assert_eq!(src.stats().malformed, 0);
    src.close().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn python_imu_publisher() {
    let Some(py) = crate::tools::python("zenoh", "eclipse-zenoh==1.10.2") else { return };
    let src = ZenohSource::open(&source_cfg(&[18212], &[]), SITE).await.unwrap();
    let key = format!("vib/{SITE}/pyimu/imu");
    let child = spawn_py(&py, &["imu", &ep(18212), &key, "imu_link", "250"]);
    // 250 samples at 100 Hz in 1 s blocks: two complete blocks (the third is still open).
    for j in 0..2u64 {
        let b = next_block(&src).await;
        assert_eq!(b.sensor_id, format!("{SITE}/pyimu"));
        assert_eq!(b.channel, format!("/{key}"));
        assert_eq!(b.first_sample_index, j * 100);
        assert_eq!(b.t0, TimestampNs(1_700_000_000_000_000_000 + (j * 100) as i64 * 10_000_000));
        assert!((b.sample_rate_hz - 100.0).abs() < 1e-6, "{}", b.sample_rate_hz);
        let x: Vec<f32> = (0..100).map(|i| (0.01 * (j * 100 + i) as f64) as f32).collect();
        assert_eq!(b.x, x);
        assert!(b.y.iter().all(|v| *v == -0.02f32) && b.z.iter().all(|v| *v == 9.8f32));
    }
    wait_py(child).await;
    let st = src.stats();
    assert_eq!((st.received, st.decoded, st.malformed), (250, 2, 0), "{st:?}");
    src.close().await;
}

async fn next_presence(src: &ZenohSource) -> (String, bool) {
    match next_event(src).await {
        LiveEvent::Presence { sensor, online, .. } => (sensor, online),
        other => panic!("expected presence, got {other:?}"),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn liveliness_gives_presence_offline_and_back_online() {
    // A token that exists before the source opens arrives through the subscriber's history.
    let early = open_peer(&[18217], &[]).await;
    let _early_token =
        early.liveliness().declare_token(format!("vib/alive/{SITE}/early")).await.unwrap();
    let src = ZenohSource::open(&source_cfg(&[18213], &[18217]), SITE).await.unwrap();
    assert_eq!(next_presence(&src).await, ("early".to_string(), true));

    let a = open_peer(&[], &[18213]).await;
    let token = a.liveliness().declare_token(format!("vib/alive/{SITE}/p7")).await.unwrap();
    assert_eq!(next_presence(&src).await, ("p7".to_string(), true));
    // The publisher disappears (its session ends): offline.
    drop(token);
    close(a).await;
    assert_eq!(next_presence(&src).await, ("p7".to_string(), false));
    // It comes back: online again.
    let b = open_peer(&[], &[18213]).await;
    let _t = b.liveliness().declare_token(format!("vib/alive/{SITE}/p7")).await.unwrap();
    assert_eq!(next_presence(&src).await, ("p7".to_string(), true));
    assert_eq!(src.stats().presence_events, 4);
    close(b).await;
    close(early).await;
    src.close().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn malformed_payloads_are_counted_and_good_blocks_keep_flowing() {
    let src = ZenohSource::open(&source_cfg(&[18214], &[]), SITE).await.unwrap();
    let peer = open_peer(&[], &[18214]).await;
    let key = format!("vib/{SITE}/p2/accel");
    let p = publisher(&peer, &key, ACCEL_BLOCK_SCHEMA_NAME).await;
    let good: Vec<SampleBlock> = (0..3).map(|k| test_block("p2", k)).collect();
    let truncated = encode(&good[0])[..40].to_vec();
    p.put(encode(&good[0])).await.unwrap();
    p.put(b"definitely not CDR".to_vec()).await.unwrap();
    p.put(encode(&good[1])).await.unwrap();
    p.put(truncated).await.unwrap();
    p.put(encode(&good[2])).await.unwrap();
    assert_same_block(&next_block(&src).await, &good[0], &key);
    let LiveEvent::Malformed { key: k1, reason: r1, .. } = next_event(&src).await else { panic!() };
    assert_eq!(k1, key);
    assert!(r1.contains(&key), "{r1}");
    assert_same_block(&next_block(&src).await, &good[1], &key);
    let LiveEvent::Malformed { reason: r2, .. } = next_event(&src).await else { panic!() };
    assert!(r2.contains("byte offset"), "the reason names the offset: {r2}");
    assert_same_block(&next_block(&src).await, &good[2], &key);
    let st = src.stats();
    assert_eq!((st.received, st.decoded, st.malformed), (5, 3, 2), "{st:?}");
    assert_eq!(st.malformed_by_key[&key], 2);
    drop(p);
    close(peer).await;
    src.close().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn train_log_messages_become_train_events() {
    let src = ZenohSource::open(&source_cfg(&[18219], &[]), SITE).await.unwrap();
    let peer = open_peer(&[], &[18219]).await;
    let key = format!("vib/{SITE}/trains");
    let p = publisher_with(&peer, &key, Encoding::APPLICATION_JSON).await;
    p.put(r#"{"time_ns": 1700000000000000000, "tube": 1, "speed_m_s": 14.2}"#).await.unwrap();
    p.put(r#"{"time_ns": 1700000000000000000, "tube": 1}"#).await.unwrap();
    match next_event(&src).await {
        LiveEvent::Train(t) => {
            assert_eq!((t.time_ns, t.tube, t.speed_m_s), (1_700_000_000_000_000_000, 1, 14.2))
        }
        other => panic!("expected a train event, got {other:?}"),
    }
    match next_event(&src).await {
        LiveEvent::Malformed { key: k, reason, .. } => {
            assert_eq!(k, key);
            assert!(reason.contains(&key) && reason.contains("speed_m_s"), "{reason}");
        }
        other => panic!("expected a malformed event, got {other:?}"),
    }
    drop(p);
    close(peer).await;
    src.close().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn ring_overflow_drops_oldest_and_counts() {
    let mut cfg = source_cfg(&[18215], &[]);
    cfg.ring_capacity = 4;
    let src = ZenohSource::open(&cfg, SITE).await.unwrap();
    let peer = open_peer(&[], &[18215]).await;
    let key = format!("vib/{SITE}/p3/accel");
    let p = publisher(&peer, &key, ACCEL_BLOCK_SCHEMA_NAME).await;
    for k in 0..50 {
        p.put(encode(&test_block("p3", k))).await.unwrap();
    }
    // The consumer is stalled (nobody calls recv) until zenoh has handed over all 50.
    let t0 = std::time::Instant::now();
    while src.stats().received < 50 {
        assert!(t0.elapsed() < WAIT, "only {:?} received", src.stats());
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let st = src.stats();
    assert_eq!((st.received, st.dropped, st.queued), (50, 46, 4), "{st:?}");
    match next_event(&src).await {
        LiveEvent::Dropped { count, .. } => assert_eq!(count, 46),
        other => panic!("expected Dropped first, got {other:?}"),
    }
    // The newest four survive, in order.
    for k in 46..50 {
        assert_eq!(next_block(&src).await.first_sample_index, k * 64);
    }
    assert!(tokio::time::timeout(Duration::from_millis(300), src.recv()).await.is_err());
    drop(p);
    close(peer).await;
    src.close().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn restarted_peer_is_reconnected_and_the_gap_shows() {
    // The source connects to the publisher's endpoint; zenoh retries that connection.
    let src = ZenohSource::open(&source_cfg(&[], &[18216]), SITE).await.unwrap();
    let key = format!("vib/{SITE}/p4/accel");
    let a = open_peer(&[18216], &[]).await;
    let p = publisher(&a, &key, ACCEL_BLOCK_SCHEMA_NAME).await;
    for k in 0..5 {
        p.put(encode(&test_block("p4", k))).await.unwrap();
    }
    for k in 0..5 {
        assert_eq!(next_block(&src).await.first_sample_index, k * 64);
    }
    drop(p);
    close(a).await;
    tokio::time::sleep(Duration::from_millis(500)).await;
    // The peer restarts on the same endpoint; its counter moved on while it was away.
    let b = open_peer(&[18216], &[]).await;
    let p = publisher(&b, &key, ACCEL_BLOCK_SCHEMA_NAME).await;
    for k in 100..103 {
        p.put(encode(&test_block("p4", k))).await.unwrap();
    }
    let first = next_block(&src).await;
    assert_eq!(first.first_sample_index, 100 * 64, "blocks flow again after the restart");
    let st = src.stats();
    // The jump is visible: the last block before the restart ended at index 5 × 64.
    assert!(first.first_sample_index > 5 * 64);
    for k in 101..103 {
        assert_eq!(next_block(&src).await.first_sample_index, k * 64);
    }
    assert_eq!(st.per_sensor[&format!("{SITE}/p4")].blocks, 6);
    drop(p);
    close(b).await;
    src.close().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn invalid_config_is_rejected_with_every_problem() {
    let cfg = ZenohSourceConfig {
        listen: vec!["udp/1.2.3.4:1".into()],
        ring_capacity: 0,
        ..Default::default()
    };
    let e = ZenohSource::open(&cfg, "bad/site").await.err().unwrap().to_string();
    assert!(e.contains("listen[0]") && e.contains("ring_capacity") && e.contains("site"), "{e}");
}
