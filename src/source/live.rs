//! What a live source hands the daemon's pipeline: decoded blocks, sensor presence changes and
//! counted faults. This file owns only the event type shared by the live transports (zenoh today)
//! and the pipeline; the transports themselves live beside it (`source::zenoh`).

use crate::sample::SampleBlock;
use crate::units::TimestampNs;

/// One event from a live source, in arrival order per sensor.
#[derive(Debug, Clone)]
pub enum LiveEvent {
    /// A decoded block (AccelBlock, or Imu samples assembled into a block).
    Block(SampleBlock),
    /// A sensor's liveliness token appeared (`online = true`) or disappeared.
    Presence { sensor: String, online: bool, at: TimestampNs },
    /// A payload that could not be decoded: counted and logged, never analysed.
    Malformed { key: String, reason: String, at: TimestampNs },
    /// Samples were dropped before analysis (ring buffer overflow): data loss, counted.
    Dropped { count: u64, at: TimestampNs },
    /// An entry of the operator's train log (`source::trains`): the speed and tube of a
    /// passage, for continuous calibration.
    Train(crate::source::trains::TrainLog),
}
