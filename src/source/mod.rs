//! Data sources: everything that turns bytes from outside (MCAP recordings, ROS 2 messages, DAQ
//! CSV exports) into [`crate::sample::SampleBlock`]s, and the MCAP recording writer.
//!
//! This module owns the wire formats (`metrovib_msgs/msg/AccelBlock` and `sensor_msgs/msg/Imu`
//! in CDR), reading and writing MCAP files, the assembly of single-sample messages into blocks,
//! CSV import, and the per-sensor data-quality checks that must run before any analysis. It does
//! no signal processing.
//!
//! Files, one concept each:
//! * [`error`]: the [`SourceError`] enum shared by the readers, writer and importer.
//! * [`accel_unit`]: acceleration units on the wire and in CSV headers, and their factor to m/s².
//! * [`cdr_reader`]: a little-endian CDR cursor whose errors name the field and byte offset.
//! * [`accel_block`]: the `metrovib_msgs/msg/AccelBlock` message (schema text, CDR codec). The
//!   ROS-style definition lives in `src/source/metrovib_msgs/msg/AccelBlock.msg` (usable as is in a
//!   ROS 2 package `metrovib_msgs`) and is `include_str!`-ed into the schema text.
//! * [`live`]: the event type live transports hand the daemon's pipeline.
//! * [`imu`]: decoding `sensor_msgs/msg/Imu` into one acceleration sample.
//! * [`assembler`]: single samples → blocks, with rate, jitter and gap estimation.
//! * [`mcap_raw`]: the raw-message layer (linear walk with byte offsets, indexed read, fallback).
//! * [`mcap_read`]: schema decoding on top of it: [`mcap_read::read_recording`] and the
//!   streaming [`mcap_read::BlockStream`].
//! * [`mcap_write`]: the recording writer.
//! * [`quality`]: gaps, overlaps, NaN/Inf, flags → [`quality::QualityReport`], clean segments.
//! * [`csv_time`]: parsing time columns of CSV exports.
//! * [`csv_import`]: DAQ CSV (optionally zipped) → MCAP.
//! * [`zenoh`]: the live zenoh source (session, drop-oldest ring, AccelBlock/Imu decoding,
//!   liveliness → presence).
//! * [`rolling`]: the rolling MCAP recorder of live blocks (size/age rotation).
//!
//! # Recording format
//!
//! Native blocks are `metrovib_msgs/msg/AccelBlock` (ros2msg schema, CDR encoding) in MCAP files
//! with profile `ros2`, one channel per sensor on topic `/vib/<site>/<sensor>/accel` (channel
//! metadata: `offered_qos_profiles`, plus sensor constants: position, sensitivity, serial, unit,
//! source file/columns for imports). `log_time` = `publish_time` = the stamp of sample 0; flags
//! bit0 clipping, bit1 clock not synced, bit2 self-test fail, bit3 irregular sampling;
//! `first_sample_index` is a running counter from which gaps and overlaps are detected. Python's
//! `mcap` + `mcap-ros2-support` read the files metrovib writes (tested both ways). Chunks are zstd
//! by default (lz4 or none selectable), 64 KiB uncompressed, so a truncated file loses at most its
//! last chunk.
//!
//! ROS 2 `sensor_msgs/msg/Imu` (one sample per message) is assembled into 1 s blocks: the rate is
//! 1/median interval, jitter is its standard deviation, a block whose interval std exceeds 10 % of
//! the interval is flagged irregular, an interval over 1.5× is a gap. Tested on the real Jackal
//! IMU recording: 3061 messages, 50.000 Hz, jitter 0, 61.2 s, mean z 9.75 m/s².
//!
//! Reading is robust: the 416 MCAP conformance inputs pass at message level (`416 passed, 0
//! failed`, printed by `cargo test --test it source_conformance -- --nocapture`); zstd and lz4 chunks
//! are read; a summary without channels falls back to a linear read; a truncated or corrupt file
//! yields every readable message plus an error naming the byte offset; unsupported schemas are
//! listed by name. Gaps, overlaps, time jumps, NaN/Inf samples and the flags are reported per
//! sensor and the affected blocks are excluded from analysis (the analysis runs on the clean
//! contiguous segments).
//!
//! The replay memory-maps its input and gives the decoded pages back (`MADV_DONTNEED` every 4 MiB
//! read, `mcap_read::BlockStream::release_read_pages`), so the file-backed resident set stays flat
//! (16 MB over a one-hour, 11 MB replay instead of growing to the file's size). Test
//! `released_pages_leave_the_resident_set_and_the_blocks_are_unchanged` (`tests/it/source_mcap.rs`):
//! a 24 MB file is resident whole without the releases, less than 8 MiB with them, and every block
//! is identical.

pub mod accel_block;
pub mod accel_unit;
pub mod assembler;
pub mod cdr_reader;
pub mod csv_import;
pub mod csv_time;
pub mod error;
pub mod imu;
pub mod live;
pub mod mcap_json;
pub mod mcap_raw;
pub mod mcap_read;
pub mod mcap_write;
pub mod quality;
pub mod rolling;
pub mod trains;
pub mod zenoh;

pub use error::SourceError;
