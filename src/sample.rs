//! The in-memory unit of acceleration data that flows from `source/` to `dsp/`: a block of
//! uniformly sampled triaxial samples from one sensor, already converted to m/s².
//!
//! This module owns the block type, the flag bits shared with the wire format
//! (`metrovib_msgs/msg/AccelBlock.flags`) and the per-sensor data-quality report (gaps, NaN/Inf,
//! clipping, irregular sampling). It knows nothing about wire formats.

use crate::units::TimestampNs;
use serde::Serialize;

/// Flag bit 0: the sensor or DAQ reported overload/clipping somewhere in this block.
pub const FLAG_CLIPPING: u32 = 1 << 0;
/// Flag bit 1: the acquisition clock was not synchronised when this block was stamped.
pub const FLAG_CLOCK_UNSYNCED: u32 = 1 << 1;
/// Flag bit 2: the sensor self-test failed.
pub const FLAG_SELFTEST_FAIL: u32 = 1 << 2;
/// Flag bit 3 (set by metrovib when assembling single-sample messages): sampling was irregular.
pub const FLAG_IRREGULAR_SAMPLING: u32 = 1 << 3;

/// One of the three measurement axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];
    pub const fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        }
    }
}

/// A block of uniformly sampled acceleration from one sensor.
///
/// Invariants (checked by [`SampleBlock::validate_shape`]): `x`, `y`, `z` have equal length (an
/// axis the sensor does not have is an empty vector, and then all present axes share the length
/// `len()`), and `sample_rate_hz` is finite and positive.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleBlock {
    /// Stable sensor id, e.g. `tianjin-line3/p36/acc1`.
    pub sensor_id: String,
    /// Name of the channel or topic this block came from (for reports and errors).
    pub channel: String,
    /// Acquisition time of sample 0, ns since the Unix epoch.
    pub t0: TimestampNs,
    /// Nominal sample rate in Hz.
    pub sample_rate_hz: f64,
    /// Running sample counter of sample 0 since acquisition start; consecutive blocks must
    /// continue it exactly, otherwise there is a gap (or an overlap).
    pub first_sample_index: u64,
    /// Samples in m/s², one vector per axis; an absent axis is empty.
    pub x: Vec<f32>,
    pub y: Vec<f32>,
    pub z: Vec<f32>,
    /// Bit set of `FLAG_*`.
    pub flags: u32,
}

impl SampleBlock {
    /// Number of samples per present axis.
    pub fn len(&self) -> usize {
        self.x.len().max(self.y.len()).max(self.z.len())
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The samples of one axis (empty if the sensor lacks it).
    pub fn axis(&self, axis: Axis) -> &[f32] {
        match axis {
            Axis::X => &self.x,
            Axis::Y => &self.y,
            Axis::Z => &self.z,
        }
    }
    /// Axes that carry samples.
    pub fn present_axes(&self) -> Vec<Axis> {
        Axis::ALL.into_iter().filter(|a| !self.axis(*a).is_empty()).collect()
    }
    /// Duration covered by the block, s.
    pub fn duration_s(&self) -> f64 {
        self.len() as f64 / self.sample_rate_hz
    }
    /// Checks the shape invariants; returns the first violation.
    pub fn validate_shape(&self) -> Result<(), ShapeError> {
        if !(self.sample_rate_hz.is_finite() && self.sample_rate_hz > 0.0) {
            return Err(ShapeError::SampleRate { rate_hz: self.sample_rate_hz });
        }
        let n = self.len();
        for a in Axis::ALL {
            let l = self.axis(a).len();
            if l != 0 && l != n {
                return Err(ShapeError::AxisLength { axis: a.name(), samples: l, block: n });
            }
        }
        Ok(())
    }
}

/// A block that breaks the shape invariants of [`SampleBlock`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShapeError {
    /// The sample rate is not a positive finite number.
    #[error("sample_rate_hz is {rate_hz} (must be finite and > 0)")]
    SampleRate { rate_hz: f64 },
    /// An axis has another length than the block.
    #[error("axis {axis} has {samples} samples where the block has {block}")]
    AxisLength { axis: &'static str, samples: usize, block: usize },
}
