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
//!   ROS-style definition lives in `msg/AccelBlock.msg` at the repository root (usable as is in a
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
