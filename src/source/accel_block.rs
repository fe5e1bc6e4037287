//! The `metrovib_msgs/msg/AccelBlock` message: a block of uniformly sampled 3-axis acceleration.
//!
//! This file owns the message: its ros2msg schema text ([`ACCEL_BLOCK_MSGDEF`], built from
//! `metrovib_msgs/msg/AccelBlock.msg` (beside this file) plus the dependent `builtin_interfaces/Time` and
//! `geometry_msgs/Quaternion` definitions after `===` separators, as MCAP's ros2msg encoding
//! requires), its little-endian CDR encoding (through the `cdr` crate) and decoding (through
//! [`CdrReader`], so errors name the field and byte offset), and the conversion to the in-memory
//! [`SampleBlock`] in m/s². The same bytes are used in MCAP files and on zenoh.

use super::accel_unit::AccelUnit;
use super::cdr_reader::CdrReader;
use super::error::SourceError;
use crate::sample::SampleBlock;
use crate::units::TimestampNs;
use serde::{Deserialize, Serialize};

/// The schema name (ROS 2 type name).
pub const ACCEL_BLOCK_SCHEMA_NAME: &str = "metrovib_msgs/msg/AccelBlock";

/// The full ros2msg text stored in the MCAP `Schema.data` (encoding `ros2msg`).
pub const ACCEL_BLOCK_MSGDEF: &str = concat!(
    include_str!("metrovib_msgs/msg/AccelBlock.msg"),
    "================================================================================\n",
    "MSG: builtin_interfaces/Time\n",
    "int32 sec\n",
    "uint32 nanosec\n",
    "================================================================================\n",
    "MSG: geometry_msgs/Quaternion\n",
    "float64 x\n",
    "float64 y\n",
    "float64 z\n",
    "float64 w\n",
);

/// `builtin_interfaces/Time`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}

impl Time {
    /// Nanoseconds since the epoch of the stamp.
    pub fn to_ns(self) -> TimestampNs {
        TimestampNs(i64::from(self.sec) * 1_000_000_000 + i64::from(self.nanosec))
    }
    /// The stamp of a time in ns. Times outside the `i32` seconds range saturate.
    pub fn from_ns(t: TimestampNs) -> Time {
        let sec = t.0.div_euclid(1_000_000_000);
        let nanosec = t.0.rem_euclid(1_000_000_000) as u32;
        let sec = sec.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32;
        Time { sec, nanosec }
    }
}

/// `geometry_msgs/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Quaternion {
    /// The identity rotation.
    pub const IDENTITY: Quaternion = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 };
}

/// `metrovib_msgs/msg/AccelBlock`, fields in wire order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AccelBlock {
    /// Acquisition time of sample 0.
    pub stamp: Time,
    pub sensor_id: String,
    pub frame_id: String,
    pub sample_rate_hz: f64,
    pub first_sample_index: u64,
    /// `"m/s^2"`, `"g"` or `"mm/s^2"`.
    pub unit: String,
    pub orientation: Quaternion,
    pub x: Vec<f32>,
    pub y: Vec<f32>,
    pub z: Vec<f32>,
    pub flags: u32,
}

impl AccelBlock {
    /// Little-endian CDR bytes (with the 4-byte encapsulation header).
    pub fn encode(&self) -> Result<Vec<u8>, SourceError> {
        cdr::serialize::<_, _, cdr::CdrLe>(self, cdr::Infinite).map_err(|e| {
            SourceError::InvalidField {
                context: format!("AccelBlock of sensor {:?}", self.sensor_id),
                field: "(whole message)",
                reason: format!("CDR serialisation failed: {e}"),
            }
        })
    }

    /// Decodes little-endian CDR. `context` names the message in errors.
    pub fn decode(bytes: &[u8], context: &str) -> Result<AccelBlock, SourceError> {
        let mut r = CdrReader::new(bytes, context)?;
        let stamp = Time { sec: r.i32("stamp.sec")?, nanosec: r.u32("stamp.nanosec")? };
        let sensor_id = r.string("sensor_id")?;
        let frame_id = r.string("frame_id")?;
        let sample_rate_hz = r.f64("sample_rate_hz")?;
        let first_sample_index = r.u64("first_sample_index")?;
        let unit = r.string("unit")?;
        let orientation = Quaternion {
            x: r.f64("orientation.x")?,
            y: r.f64("orientation.y")?,
            z: r.f64("orientation.z")?,
            w: r.f64("orientation.w")?,
        };
        let x = r.f32_seq("x")?;
        let y = r.f32_seq("y")?;
        let z = r.f32_seq("z")?;
        let flags = r.u32("flags")?;
        Ok(AccelBlock {
            stamp,
            sensor_id,
            frame_id,
            sample_rate_hz,
            first_sample_index,
            unit,
            orientation,
            x,
            y,
            z,
            flags,
        })
    }

    /// Converts to a [`SampleBlock`] in m/s². `channel` is the topic the block came from.
    ///
    /// Errors: an unknown unit (named), a non-finite or non-positive rate, axes of unequal
    /// non-zero lengths. The orientation and frame id are not applied (the analyser works in
    /// sensor axes); ask the lead if a rotated copy is needed.
    pub fn to_sample_block(&self, channel: &str) -> Result<SampleBlock, SourceError> {
        let context = format!("{channel}: AccelBlock of sensor {:?}", self.sensor_id);
        let unit = AccelUnit::parse(&self.unit).ok_or_else(|| SourceError::UnknownUnit {
            context: context.clone(),
            unit: self.unit.clone(),
        })?;
        let f = unit.to_si_factor();
        let conv = |v: &[f32]| -> Vec<f32> {
            if f == 1.0 {
                v.to_vec()
            } else {
                v.iter().map(|&s| (f64::from(s) * f) as f32).collect()
            }
        };
        let block = SampleBlock {
            sensor_id: self.sensor_id.clone(),
            channel: channel.to_string(),
            t0: self.stamp.to_ns(),
            sample_rate_hz: self.sample_rate_hz,
            first_sample_index: self.first_sample_index,
            x: conv(&self.x),
            y: conv(&self.y),
            z: conv(&self.z),
            flags: self.flags,
        };
        block.validate_shape().map_err(|reason| SourceError::InvalidField {
            context,
            field: "x/y/z/sample_rate_hz",
            reason: reason.to_string(),
        })?;
        Ok(block)
    }

    /// A wire block of a [`SampleBlock`] (unit `m/s^2`, identity orientation).
    pub fn from_sample_block(b: &SampleBlock, frame_id: &str) -> AccelBlock {
        AccelBlock {
            stamp: Time::from_ns(b.t0),
            sensor_id: b.sensor_id.clone(),
            frame_id: frame_id.to_string(),
            sample_rate_hz: b.sample_rate_hz,
            first_sample_index: b.first_sample_index,
            unit: AccelUnit::MetrePerSecondSquared.wire_name().to_string(),
            orientation: Quaternion::IDENTITY,
            x: b.x.clone(),
            y: b.y.clone(),
            z: b.z.clone(),
            flags: b.flags,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> AccelBlock {
        AccelBlock {
            stamp: Time { sec: 1_700_000_000, nanosec: 123_456_789 },
            sensor_id: "site1/pier3/acc1".into(),
            frame_id: "acc1".into(),
            sample_rate_hz: 1000.0,
            first_sample_index: 42,
            unit: "g".into(),
            orientation: Quaternion { x: 0.0, y: 0.0, z: 0.6, w: 0.8 },
            x: vec![0.5, -0.25, 1.0],
            y: vec![],
            z: vec![1.0, 1.0, 2.0],
            flags: 0b101,
        }
    }

    #[test]
    fn hand_decoder_agrees_with_cdr_crate() {
        let b = example();
        let bytes = b.encode().unwrap();
        assert_eq!(&bytes[0..4], &[0, 1, 0, 0]);
        assert_eq!(AccelBlock::decode(&bytes, "t").unwrap(), b);
        let via_crate: AccelBlock = cdr::deserialize(&bytes).unwrap();
        assert_eq!(via_crate, b);
    }

    #[test]
    fn truncated_payload_names_field_and_offset() {
        let bytes = example().encode().unwrap();
        let e = AccelBlock::decode(&bytes[..bytes.len() - 2], "topic /a").unwrap_err().to_string();
        assert!(e.contains("`flags`") && e.contains("byte offset"), "{e}");
    }

    #[test]
    fn conversion_to_si_and_unknown_unit() {
        let b = example();
        let s = b.to_sample_block("/vib/site1/acc1/accel").unwrap();
        assert_eq!(s.z, vec![9.80665f32, 9.80665, 19.6133]);
        assert!(s.y.is_empty());
        assert_eq!(s.t0, TimestampNs(1_700_000_000_123_456_789));
        let mut bad = b.clone();
        bad.unit = "ft/s^2".into();
        let e = bad.to_sample_block("ch").unwrap_err().to_string();
        assert!(e.contains("\"ft/s^2\""), "{e}");
        let mut ragged = b;
        ragged.x.pop();
        assert!(ragged.to_sample_block("ch").is_err());
    }

    #[test]
    fn msgdef_has_the_dependencies() {
        assert!(ACCEL_BLOCK_MSGDEF.starts_with("# metrovib_msgs/msg/AccelBlock"));
        assert!(ACCEL_BLOCK_MSGDEF.contains("\nMSG: builtin_interfaces/Time\nint32 sec\n"));
        assert!(ACCEL_BLOCK_MSGDEF.contains("\nMSG: geometry_msgs/Quaternion\nfloat64 x\n"));
    }
}
