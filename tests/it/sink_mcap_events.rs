//! Event recordings: written with derived JSON topics, read back by the project's own reader
//! (`source::mcap_read`) for the raw blocks and by the `mcap` crate for the JSON messages.
#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use metrovib::sample::SampleBlock;
use metrovib::sink::mcap_events::{file_name, write_event, BandLevel, EventRecording, EventStats};
use metrovib::source::mcap_read::read_recording;
use metrovib::units::TimestampNs;

fn block(k: u64) -> SampleBlock {
    SampleBlock {
        sensor_id: "s/acc1".into(),
        channel: "/vib/s/acc1/accel".into(),
        t0: TimestampNs(1_000_000_000 * (100 + k as i64)),
        sample_rate_hz: 100.0,
        first_sample_index: k * 100,
        x: vec![],
        y: vec![],
        z: (0..100).map(|i| (i as f32 * 0.1).sin()).collect(),
        flags: 0,
    }
}

#[test]
fn event_recording_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let blocks: Vec<SampleBlock> = (0..12).map(block).collect();
    let ev = EventRecording {
        site: "s".into(),
        sensor: "acc1".into(),
        start_ns: 100_000_000_000,
        blocks: blocks.clone(),
        bands: vec![BandLevel {
            nominal_hz: 8.0,
            center_hz: 7.94,
            velocity_um_s: 12.5,
            accel_db: 80.0,
        }],
        stats: EventStats {
            rms: 0.7,
            peak: 1.0,
            vlz_db: Some(75.0),
            max_level_db: 90.0,
            worst_margin_db: Some(-3.0),
            class: "normal".into(),
        },
        alerts: vec![],
    };
    let name = write_event(dir.path(), &ev).unwrap();
    assert_eq!(name, file_name("acc1", 100_000_000_000));
    assert!(!dir.path().join(format!("{name}.part")).exists(), "renamed when finished");
    let path = dir.path().join(&name);
    let (rec, errs) = read_recording(&path);
    assert_eq!(rec.sensors.len(), 1);
    assert_eq!(
        rec.sensors[0].blocks,
        blocks
            .iter()
            .map(|b| SampleBlock { sensor_id: "s/acc1".into(), ..b.clone() })
            .collect::<Vec<_>>()
    );
    // The derived JSON topics are side data: the block reader skips them without an error
    // (source::mcap_read), and they are read back below.
    assert!(errs.is_empty(), "JSON side topics must not be reported as errors: {errs:?}");
    let bytes = std::fs::read(&path).unwrap();
    let mut json = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.message_encoding == "json" {
            let schema = m.channel.schema.as_ref().unwrap();
            assert_eq!(schema.encoding, "jsonschema");
            json.push((
                m.channel.topic.clone(),
                serde_json::from_slice::<serde_json::Value>(&m.data).unwrap(),
            ));
        }
    }
    assert_eq!(json.len(), 2);
    assert_eq!(json[0].0, "/vib/s/acc1/bands");
    assert_eq!(json[0].1["bands"][0]["velocity_um_s"], 12.5);
    assert_eq!(json[0].1["timestamp"]["sec"], 100);
    assert_eq!(json[1].0, "/vib/s/acc1/stats");
    assert_eq!(json[1].1["worst_margin_db"], -3.0);
}
