//! Decoding ROS 2 `sensor_msgs/msg/Imu` (little-endian CDR) into one acceleration sample.
//!
//! This file owns the Imu wire layout: `std_msgs/Header` (stamp `int32 sec, uint32 nanosec`, then
//! `string frame_id`), orientation (4 × f64), its covariance (9 × f64), angular velocity
//! (3 × f64) and covariance (9), linear acceleration (3 × f64, m/s² including gravity, REP 103)
//! and covariance (9). Only the stamp, frame id and linear acceleration are kept.

use super::cdr_reader::CdrReader;
use super::error::SourceError;
use crate::units::TimestampNs;

/// The schema name this decoder handles.
pub const IMU_SCHEMA_NAME: &str = "sensor_msgs/msg/Imu";

/// One sample of an Imu message.
#[derive(Debug, Clone, PartialEq)]
pub struct ImuSample {
    /// `header.stamp` in ns.
    pub stamp: TimestampNs,
    pub frame_id: String,
    /// Linear acceleration x, y, z in m/s².
    pub accel: [f64; 3],
}

/// Decodes one `sensor_msgs/msg/Imu` CDR payload. `context` names the message in errors.
pub fn decode_imu(bytes: &[u8], context: &str) -> Result<ImuSample, SourceError> {
    let mut r = CdrReader::new(bytes, context)?;
    let sec = r.i32("header.stamp.sec")?;
    let nanosec = r.u32("header.stamp.nanosec")?;
    let frame_id = r.string("header.frame_id")?;
    let _orientation = r.f64_array::<4>("orientation")?;
    let _oc = r.f64_array::<9>("orientation_covariance")?;
    let _gyro = r.f64_array::<3>("angular_velocity")?;
    let _gc = r.f64_array::<9>("angular_velocity_covariance")?;
    let accel = r.f64_array::<3>("linear_acceleration")?;
    let _ac = r.f64_array::<9>("linear_acceleration_covariance")?;
    Ok(ImuSample {
        stamp: TimestampNs(i64::from(sec) * 1_000_000_000 + i64::from(nanosec)),
        frame_id,
        accel,
    })
}

/// Encodes an Imu message with the given stamp, frame and acceleration (everything else zero,
/// orientation covariance\[0\] = −1 meaning "no orientation"). For tests and fixtures.
pub fn encode_imu(stamp: TimestampNs, frame_id: &str, accel: [f64; 3]) -> Vec<u8> {
    #[derive(serde::Serialize)]
    struct Imu<'a> {
        sec: i32,
        nanosec: u32,
        frame_id: &'a str,
        orientation: [f64; 4],
        oc: [f64; 9],
        gyro: [f64; 3],
        gc: [f64; 9],
        accel: [f64; 3],
        ac: [f64; 9],
    }
    let mut oc = [0.0; 9];
    oc[0] = -1.0;
    let m = Imu {
        sec: stamp.0.div_euclid(1_000_000_000) as i32,
        nanosec: stamp.0.rem_euclid(1_000_000_000) as u32,
        frame_id,
        orientation: [0.0, 0.0, 0.0, 1.0],
        oc,
        gyro: [0.0; 3],
        gc: [0.0; 9],
        accel,
        ac: [0.0; 9],
    };
    // Serialising fixed arrays, numbers and a string into a Vec cannot fail.
    cdr::serialize::<_, _, cdr::CdrLe>(&m, cdr::Infinite).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_size() {
        let b = encode_imu(TimestampNs(47_580_000_001), "base_link", [0.1, -0.2, 9.8]);
        // 4 header + 8 stamp + 4 len + 10 "base_link\0" + 2 pad + 37 f64 = 324 (as in the Jackal file)
        assert_eq!(b.len(), 324);
        let s = decode_imu(&b, "t").unwrap();
        assert_eq!(s.stamp, TimestampNs(47_580_000_001));
        assert_eq!(s.frame_id, "base_link");
        assert_eq!(s.accel, [0.1, -0.2, 9.8]);
        let e = decode_imu(&b[..100], "topic /imu").unwrap_err().to_string();
        assert!(e.contains("topic /imu") && e.contains("byte offset"), "{e}");
    }
}
