//! MCAP reading and writing: the real Jackal Imu recording (BSD-3, `tests/data/jackal-imu-mcap`),
//! writer/reader round trips for every compression, truncated files, unsupported schemas.

#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use metrovib::sample::{SampleBlock, FLAG_CLIPPING};
use metrovib::source::error::SourceError;
use metrovib::source::mcap_raw::ReadMode;
use metrovib::source::mcap_read::{read_recording, read_recording_bytes, BlockStream, Decoder};
use metrovib::source::mcap_write::{
    CompressionChoice, RecordingWriter, SensorConstants, WriterOptions,
};
use metrovib::units::TimestampNs;
use std::io::Cursor;
use std::path::Path;

fn data(p: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(p)
}

#[test]
fn jackal_imu_rate_jitter_count_gravity() {
    let (rec, errors) = read_recording(&data("jackal-imu-mcap/jackal_imu_50Hz.mcap"));
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(rec.mode, ReadMode::Indexed);
    assert_eq!(rec.statistics_message_count, Some(3061));
    assert_eq!(rec.messages_read, 3061);
    assert_eq!(rec.channels.len(), 1);
    assert_eq!(rec.channels[0].topic, "/imu/data");
    assert_eq!(rec.channels[0].decoder, Decoder::Imu);
    assert_eq!(rec.channels[0].message_count, 3061);
    let s = rec.sensor("/imu/data").unwrap();
    let t = s.timing.clone().unwrap();
    println!(
        "jackal: rate {:.4} Hz, median interval {:.6} s, mean {:.6} s, jitter std {:.6} s, \
         max |dev| {:.6} s, samples {}, duration {:.3} s, gaps {}, overlaps {}, irregular blocks {}/{}",
        t.nominal_rate_hz,
        t.median_interval_s,
        t.mean_interval_s,
        t.jitter_std_s,
        t.max_abs_deviation_s,
        t.samples,
        t.duration_s(),
        t.gaps,
        t.overlaps,
        t.irregular_blocks,
        t.blocks
    );
    assert!((t.nominal_rate_hz - 50.0).abs() < 0.5, "{t:?}");
    assert_eq!(t.samples, 3061);
    assert!((t.duration_s() - 61.2).abs() < 0.5, "{}", t.duration_s());
    let n: usize = s.blocks.iter().map(SampleBlock::len).sum();
    assert_eq!(n as u64, 3061 - t.unassembled_samples);
    let zmean: f64 =
        s.blocks.iter().flat_map(|b| b.z.iter()).map(|&v| f64::from(v)).sum::<f64>() / n as f64;
    println!("jackal: mean z acceleration {zmean:.4} m/s^2");
    assert!((zmean - 9.8).abs() < 0.3, "{zmean}");
    let q = metrovib::source::quality::check_series(&s.sensor_id, &s.blocks);
    println!("jackal quality: {} issues, {} samples", q.issues.len(), q.samples);
    assert!(q.is_clean(), "{:?}", q.issues);
    assert_eq!(metrovib::source::quality::clean_segments(&s.blocks).len(), 1);
    // consecutive blocks either continue the sample index or carry a gap
    for w in s.blocks.windows(2) {
        assert!(w[1].first_sample_index >= w[0].first_sample_index + w[0].len() as u64);
    }
}

fn block(i: u64, n: usize) -> SampleBlock {
    SampleBlock {
        sensor_id: "ignored".into(),
        channel: String::new(),
        t0: TimestampNs(1_700_000_000_000_000_000 + (i * n as u64) as i64 * 1_000_000),
        sample_rate_hz: 1000.0,
        first_sample_index: i * n as u64,
        x: (0..n).map(|k| (k as f32 * 0.01).sin()).collect(),
        y: vec![],
        z: (0..n).map(|k| 9.8 + k as f32 * 1e-3).collect(),
        flags: if i == 3 { FLAG_CLIPPING } else { 0 },
    }
}

/// Writes `blocks` blocks of 100 samples for two sensors into memory.
fn write_file(opts: &WriterOptions, blocks: u64) -> Vec<u8> {
    let mut w = RecordingWriter::new(Cursor::new(Vec::new()), "mem.mcap", opts).unwrap();
    let consts = SensorConstants {
        position_m: Some([1.0, 2.5, -3.0]),
        sensitivity: Some("1.02 V/g".into()),
        serial: Some("SN42".into()),
        unit: Some("g".into()),
        ..Default::default()
    };
    let a = w.add_sensor("site1", "pier3/acc1", &consts).unwrap();
    let b = w.add_sensor("site1", "acc2", &SensorConstants::default()).unwrap();
    for i in 0..blocks {
        w.write_sample_block(a, &block(i, 100)).unwrap();
        w.write_sample_block(b, &block(i, 100)).unwrap();
    }
    let (cur, sum) = w.finish_into_inner().unwrap();
    assert_eq!(sum.messages, 2 * blocks);
    cur.into_inner()
}

#[test]
fn round_trip_all_compressions() {
    for compression in [CompressionChoice::Zstd, CompressionChoice::Lz4, CompressionChoice::None] {
        let opts = WriterOptions { compression, chunk_size: 16 * 1024, level: 0 };
        let bytes = write_file(&opts, 20);
        let (rec, errors) = read_recording_bytes(&bytes, "mem.mcap");
        assert!(errors.is_empty(), "{compression:?}: {errors:?}");
        assert_eq!(rec.mode, ReadMode::Indexed);
        assert_eq!(rec.statistics_message_count, Some(40));
        assert_eq!(rec.sensors.len(), 2);
        let s = rec.sensor("site1/pier3/acc1").unwrap();
        assert_eq!(s.channel, "/vib/site1/pier3/acc1/accel");
        assert_eq!(s.blocks.len(), 20);
        for (i, b) in s.blocks.iter().enumerate() {
            let want = block(i as u64, 100);
            assert_eq!(
                (b.t0, b.first_sample_index, b.flags),
                (want.t0, want.first_sample_index, want.flags)
            );
            assert_eq!((&b.x, &b.y, &b.z), (&want.x, &want.y, &want.z));
        }
        let ch = rec.channels.iter().find(|c| c.topic == "/vib/site1/pier3/acc1/accel").unwrap();
        assert_eq!(ch.schema_name, "metrovib_msgs/msg/AccelBlock");
        assert_eq!(ch.schema_encoding, "ros2msg");
        assert_eq!(ch.message_encoding, "cdr");
        assert_eq!(ch.metadata["offered_qos_profiles"], "");
        assert_eq!(ch.metadata["position_m"], "1,2.5,-3");
        assert_eq!(ch.metadata["serial"], "SN42");
        assert_eq!(ch.message_count, 20);
    }
}

#[test]
fn streaming_reports_progress() {
    let bytes = write_file(&WriterOptions { chunk_size: 8 * 1024, ..Default::default() }, 30);
    let mut s = BlockStream::from_buffer(bytes.as_slice(), "mem.mcap").unwrap();
    assert_eq!(s.total_messages(), Some(60));
    let mut last_t = i64::MIN;
    let mut n = 0;
    let mut last_pos = 0;
    while let Some(item) = s.next() {
        let b = item.unwrap();
        assert!(b.t0.0 >= last_t, "log-time order");
        last_t = b.t0.0;
        assert!(s.byte_position() >= last_pos && s.byte_position() <= s.file_len());
        last_pos = s.byte_position();
        n += 1;
    }
    assert_eq!((n, s.messages_read()), (60, 60));
    assert!(last_pos > 0);
}

#[test]
fn truncated_files_keep_readable_blocks_and_name_the_offset() {
    let opts =
        WriterOptions { compression: CompressionChoice::Zstd, chunk_size: 4 * 1024, level: 0 };
    let bytes = write_file(&opts, 40);
    let full = 80;
    for cut in [bytes.len() / 2, bytes.len() - 10, bytes.len() / 3 + 7] {
        let (rec, errors) = read_recording_bytes(&bytes[..cut], "cut.mcap");
        let blocks: usize = rec.sensors.iter().map(|s| s.blocks.len()).sum();
        println!("cut at {cut} of {}: {blocks} blocks, errors {errors:?}", bytes.len());
        assert!(blocks > 0, "cut {cut}");
        assert!(matches!(rec.mode, ReadMode::Linear { .. }));
        if cut == bytes.len() - 10 {
            assert_eq!(blocks, full, "only the summary was cut");
        } else {
            assert!(blocks < full);
        }
        assert_eq!(errors.len(), 1, "{errors:?}");
        let msg = errors[0].to_string();
        assert!(msg.contains(&cut.to_string()), "{msg}");
        let off = match &errors[0] {
            SourceError::Truncated { offset, .. } | SourceError::UnexpectedEnd { offset, .. } => {
                *offset
            }
            other => panic!("unexpected {other}"),
        };
        assert!(off as usize <= cut && msg.contains(&format!("byte offset {off}")), "{msg}");
    }
}

#[test]
fn corrupt_chunk_is_skipped_with_its_offset() {
    let opts =
        WriterOptions { compression: CompressionChoice::None, chunk_size: 4 * 1024, level: 0 };
    let mut bytes = write_file(&opts, 40);
    // Flip bytes in the middle of the file: inside some chunk's data (CRC then fails).
    let mid = bytes.len() / 2;
    for b in &mut bytes[mid..mid + 16] {
        *b ^= 0xff;
    }
    let (rec, errors) = read_recording_bytes(&bytes, "bad.mcap");
    let blocks: usize = rec.sensors.iter().map(|s| s.blocks.len()).sum();
    println!("corrupt: {blocks} blocks, {errors:?}");
    assert!(blocks > 0 && blocks < 80);
    assert!(errors.iter().any(|e| e.to_string().contains("byte offset")), "{errors:?}");
}

#[test]
fn unsupported_schemas_listed_once_sorted() {
    let mut w = mcap::WriteOptions::new()
        .profile("ros2")
        .compression_threads(0)
        .create(Cursor::new(Vec::new()))
        .unwrap();
    let md = Default::default();
    let s1 = w.add_schema("zeta/msg/Z", "ros2msg", b"int32 a").unwrap();
    let s2 = w.add_schema("alpha/msg/A", "ros2msg", b"int32 a").unwrap();
    let c1 = w.add_channel(s1, "/z", "cdr", &md).unwrap();
    let c2 = w.add_channel(s2, "/a", "cdr", &md).unwrap();
    let c3 = w.add_channel(s2, "/a2", "cdr", &md).unwrap();
    for (i, c) in [c1, c2, c3, c1].into_iter().enumerate() {
        let h = mcap::records::MessageHeader {
            channel_id: c,
            sequence: i as u32,
            log_time: i as u64,
            publish_time: i as u64,
        };
        w.write_to_known_channel(&h, &[0, 1, 0, 0, 1, 0, 0, 0]).unwrap();
    }
    w.finish().unwrap();
    let bytes = w.into_inner().into_inner();
    let (rec, errors) = read_recording_bytes(&bytes, "other.mcap");
    assert!(rec.sensors.is_empty());
    assert_eq!(rec.messages_read, 4);
    assert_eq!(errors.len(), 1, "{errors:?}");
    match &errors[0] {
        SourceError::UnsupportedSchemas { names } => {
            assert_eq!(names, &vec!["alpha/msg/A".to_string(), "zeta/msg/Z".to_string()])
        }
        other => panic!("{other}"),
    }
}

#[test]
fn summary_without_channels_falls_back_to_linear() {
    let mut w = mcap::WriteOptions::new()
        .profile("ros2")
        .compression_threads(0)
        .repeat_channels(false)
        .repeat_schemas(false)
        .create(Cursor::new(Vec::new()))
        .unwrap();
    let sid = w
        .add_schema(
            "metrovib_msgs/msg/AccelBlock",
            "ros2msg",
            metrovib::source::accel_block::ACCEL_BLOCK_MSGDEF.as_bytes(),
        )
        .unwrap();
    let md = [("offered_qos_profiles".to_string(), String::new())].into_iter().collect();
    let ch = w.add_channel(sid, "/vib/s/a/accel", "cdr", &md).unwrap();
    for i in 0..5u64 {
        let mut ab =
            metrovib::source::accel_block::AccelBlock::from_sample_block(&block(i, 10), "a");
        ab.sensor_id = "s/a".into();
        let h = mcap::records::MessageHeader {
            channel_id: ch,
            sequence: i as u32,
            log_time: i,
            publish_time: i,
        };
        w.write_to_known_channel(&h, &ab.encode().unwrap()).unwrap();
    }
    w.finish().unwrap();
    let bytes = w.into_inner().into_inner();
    let (rec, errors) = read_recording_bytes(&bytes, "nochan.mcap");
    assert!(errors.is_empty(), "{errors:?}");
    assert!(
        matches!(&rec.mode, ReadMode::Linear { reason } if reason.contains("lacks channel")),
        "{:?}",
        rec.mode
    );
    assert_eq!(rec.sensor("s/a").unwrap().blocks.len(), 5);
}

#[test]
fn bad_messages_are_reported_and_the_rest_kept() {
    let mut w =
        RecordingWriter::new(Cursor::new(Vec::new()), "mem.mcap", &WriterOptions::default())
            .unwrap();
    let ch = w.add_sensor("s", "a", &SensorConstants::default()).unwrap();
    for i in 0..4u64 {
        let mut ab =
            metrovib::source::accel_block::AccelBlock::from_sample_block(&block(i, 10), "a");
        ab.sensor_id = "s/a".into();
        if i == 2 {
            ab.unit = "furlong/fortnight^2".into();
        }
        w.write_block(ch, &ab).unwrap();
    }
    let (cur, _) = w.finish_into_inner().unwrap();
    let (rec, errors) = read_recording_bytes(&cur.into_inner(), "mem.mcap");
    assert_eq!(rec.sensor("s/a").unwrap().blocks.len(), 3);
    assert_eq!(errors.len(), 1, "{errors:?}");
    let e = errors[0].to_string();
    assert!(e.contains("furlong/fortnight^2") && e.contains("/vib/s/a/accel"), "{e}");
}

#[test]
fn truncated_file_on_disk_through_mmap() {
    let bytes = write_file(&WriterOptions { chunk_size: 4096, ..Default::default() }, 40);
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("t.mcap");
    let cut = bytes.len() * 2 / 3;
    std::fs::write(&p, &bytes[..cut]).unwrap();
    let (rec, errors) = read_recording(&p);
    assert!(rec.sensors.iter().map(|s| s.blocks.len()).sum::<usize>() > 0);
    assert_eq!(errors.len(), 1);
    let msg = errors[0].to_string();
    println!("{msg}");
    assert!(msg.contains(&cut.to_string()) && msg.contains("t.mcap"), "{msg}");
    // A file that is not MCAP at all.
    std::fs::write(&p, b"hello world, not an mcap file").unwrap();
    let (rec, errors) = read_recording(&p);
    assert!(rec.sensors.is_empty());
    assert!(errors[0].to_string().contains("not an MCAP file"), "{errors:?}");
}

#[test]
fn time_window_indexed_and_linear() {
    // 20 blocks of 100 ms per sensor; window = blocks 5..12.
    let bytes = write_file(&WriterOptions { chunk_size: 4096, ..Default::default() }, 20);
    let t = |i: u64| block(i, 100).t0.0 as u64;
    for linear in [false, true] {
        let mut cut = bytes.clone();
        if linear {
            cut.truncate(bytes.len() - 10); // no readable summary: linear with filter
        }
        let s = BlockStream::from_buffer(cut.as_slice(), "w.mcap")
            .unwrap()
            .with_time_window(Some(t(5)), Some(t(12)));
        assert_eq!(matches!(s.mode(), ReadMode::Indexed), !linear);
        let blocks: Vec<SampleBlock> = s.filter_map(Result::ok).collect();
        assert_eq!(blocks.len(), 14, "linear={linear}");
        assert!(blocks.iter().all(|b| b.t0.0 as u64 >= t(5) && (b.t0.0 as u64) < t(12)));
    }
}

/// Resident bytes of this process's mapping of `path` (`/proc/self/smaps`).
fn mapped_rss(path: &Path) -> u64 {
    let smaps = std::fs::read_to_string("/proc/self/smaps").unwrap();
    let name = path.to_str().unwrap();
    let mut inside = false;
    let mut kb = 0;
    for line in smaps.lines() {
        let mut f = line.split_whitespace();
        let (first, second) = (f.next().unwrap_or(""), f.next().unwrap_or(""));
        if first.contains('-') && second.len() == 4 {
            // a mapping header: address range, permissions, offset, device, inode [path]
            inside = line.ends_with(name);
        } else if inside && first == "Rss:" {
            kb += second.parse::<u64>().unwrap();
        }
    }
    kb * 1024
}

#[test]
fn released_pages_leave_the_resident_set_and_the_blocks_are_unchanged() {
    use metrovib::source::mcap_read::RELEASE_EVERY_BYTES;
    // ≈ 24 MB uncompressed: 1 500 blocks × 2 sensors × 1 000 samples × 2 axes × 4 B
    let mut w = RecordingWriter::new(
        Cursor::new(Vec::new()),
        "big.mcap",
        &WriterOptions { compression: CompressionChoice::None, ..Default::default() },
    )
    .unwrap();
    let a = w.add_sensor("site1", "a", &SensorConstants::default()).unwrap();
    let b = w.add_sensor("site1", "b", &SensorConstants::default()).unwrap();
    for i in 0..1500 {
        w.write_sample_block(a, &block(i, 1000)).unwrap();
        w.write_sample_block(b, &block(i, 1000)).unwrap();
    }
    let (cur, _) = w.finish_into_inner().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("big.mcap");
    std::fs::write(&p, cur.into_inner()).unwrap();
    let len = std::fs::metadata(&p).unwrap().len();
    assert!(len > 20 << 20, "{len}");
    let read = |release: bool| {
        let mut s = BlockStream::open(&p).unwrap();
        let mut blocks = Vec::new();
        let mut released = 0;
        while let Some(b) = s.next() {
            blocks.push(b.unwrap());
            if release {
                released += s.release_read_pages();
            }
        }
        let rss = mapped_rss(&p);
        (blocks, released, rss)
    };
    let (plain, none, rss_plain) = read(false);
    let (freed, released, rss_freed) = read(true);
    assert_eq!(none, 0);
    assert_eq!(plain.len(), 3000);
    assert_eq!(plain, freed, "releasing pages changes no sample");
    assert!(released + 2 * RELEASE_EVERY_BYTES >= len, "{released} of {len} released");
    // the whole file stays resident without the releases; at most the unreleased tail (and
    // the summary, read at the end) with them
    assert!(rss_plain > len * 9 / 10, "{rss_plain} of {len}");
    assert!(rss_freed < 2 * RELEASE_EVERY_BYTES, "{rss_freed} resident of {len}");
}
