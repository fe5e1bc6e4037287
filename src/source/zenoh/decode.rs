//! Turning zenoh payloads into [`LiveEvent`]s: the choice of decoder, AccelBlock and Imu
//! decoding, the assembly of Imu samples into blocks, and the counters of [`LiveStats`].
//!
//! **Decoder choice** ([`choose_decoder`]), first rule that applies:
//! 1. the sample's encoding schema (the part after `;` of the zenoh encoding, e.g.
//!    `application/cdr;metrovib_msgs/msg/AccelBlock`): a name ending in `/AccelBlock` →
//!    AccelBlock; `sensor_msgs/msg/Imu` (or the DDS spelling `sensor_msgs::msg::dds_::Imu_`) →
//!    Imu;
//! 2. the key's last chunk: `…/accel` → AccelBlock, `…/imu` → Imu;
//! 3. otherwise both are tried, AccelBlock first (an AccelBlock payload is never a valid Imu of
//!    the same length and vice versa in practice, and a failure of both is malformed).
//!
//! **Names.** A block's `channel` is `/` + the key (`/vib/<site>/<sensor>/accel`), i.e. the MCAP
//! topic, so it matches a configured sensor's `topic`. An AccelBlock keeps the `sensor_id` of its
//! payload (`<site>/<sensor>` by convention); an Imu stream's sensor id is the key without the
//! leading `vib/` and the trailing `/imu` (`<site>/<sensor>`). Imu samples of one key are
//! assembled by [`BlockAssembler`] (rate estimated from the stream, gaps visible through
//! `first_sample_index`); a partial Imu block still pending when the source closes is lost.
//!
//! Malformed payloads become [`LiveEvent::Malformed`] naming the key and the decoder error
//! (field and byte offset); they are counted per key and logged (the first 10 per key, then
//! every 1000th), and decoding goes on.

use crate::source::accel_block::AccelBlock;
use crate::source::assembler::{AssemblerConfig, BlockAssembler};
use crate::source::imu::decode_imu;
use crate::source::live::LiveEvent;
use crate::units::TimestampNs;
use serde::Serialize;
use std::collections::{BTreeMap, VecDeque};

/// Which decoder a payload gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PayloadKind {
    AccelBlock,
    Imu,
    /// Neither schema nor key says: try AccelBlock, then Imu.
    Unknown,
}

/// Chooses the decoder from the zenoh encoding string and the key; see the file documentation.
pub fn choose_decoder(encoding: &str, key: &str) -> PayloadKind {
    let schema = encoding.split_once(';').map(|(_, s)| s.trim()).unwrap_or("");
    if schema.ends_with("/AccelBlock") || schema == "AccelBlock" {
        return PayloadKind::AccelBlock;
    }
    if schema == "sensor_msgs/msg/Imu" || schema == "sensor_msgs::msg::dds_::Imu_" {
        return PayloadKind::Imu;
    }
    match key.rsplit('/').next() {
        Some("accel") => PayloadKind::AccelBlock,
        Some("imu") => PayloadKind::Imu,
        _ => PayloadKind::Unknown,
    }
}

/// The sensor id of an Imu stream on `key` (see the file documentation).
pub fn imu_sensor_id(key: &str) -> String {
    let k = key.strip_prefix("vib/").unwrap_or(key);
    k.strip_suffix("/imu").unwrap_or(k).to_string()
}

/// Counters of one sensor.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct SensorLiveStats {
    /// Blocks delivered.
    pub blocks: u64,
    /// Samples (per axis) in those blocks.
    pub samples: u64,
    /// `first_sample_index` + length of the last block (the next expected index).
    pub next_index: u64,
}

/// Counters of a live source (monotonic over its life).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct LiveStats {
    /// Data samples (zenoh messages) handed over by zenoh, including those later dropped.
    pub received: u64,
    /// Blocks decoded and delivered (AccelBlocks plus assembled Imu blocks).
    pub decoded: u64,
    /// Payloads that could not be decoded.
    pub malformed: u64,
    /// Data samples dropped because the ring was full (data loss).
    pub dropped: u64,
    /// Presence changes received / dropped by their own ring's overflow.
    pub presence_events: u64,
    pub presence_dropped: u64,
    /// Data samples waiting in the ring right now.
    pub queued: usize,
    /// Per sensor id, sorted.
    pub per_sensor: BTreeMap<String, SensorLiveStats>,
    /// Malformed payloads per key, sorted.
    pub malformed_by_key: BTreeMap<String, u64>,
}

/// Decoding state of a live source; see the file documentation.
pub struct LiveDecoder {
    imu_cfg: AssemblerConfig,
    assemblers: BTreeMap<String, BlockAssembler>,
    stats: LiveStats,
}

impl LiveDecoder {
    /// `imu_block_s`: block length of assembled Imu streams, s.
    pub fn new(imu_block_s: f64) -> LiveDecoder {
        let imu_cfg = AssemblerConfig { block_duration_s: imu_block_s, ..Default::default() };
        LiveDecoder { imu_cfg, assemblers: BTreeMap::new(), stats: LiveStats::default() }
    }

    /// The decode-side counters (`received`, `dropped`, `queued` are filled in by the source).
    pub fn stats(&self) -> &LiveStats {
        &self.stats
    }

    /// Decodes one payload received on `key` with zenoh encoding `encoding` at `at`, appending
    /// the resulting events (zero or more blocks, or one `Malformed`) to `out`.
    pub fn decode(
        &mut self,
        key: &str,
        encoding: &str,
        payload: &[u8],
        at: TimestampNs,
        out: &mut VecDeque<LiveEvent>,
    ) {
        let channel = format!("/{key}");
        let ctx = format!("zenoh key {key}");
        let accel =
            |p: &[u8]| AccelBlock::decode(p, &ctx).and_then(|b| b.to_sample_block(&channel));
        let result = match choose_decoder(encoding, key) {
            PayloadKind::AccelBlock => accel(payload).map(|b| vec![b]).map_err(|e| e.to_string()),
            PayloadKind::Imu => self.imu(key, &channel, &ctx, payload).map_err(|e| e.to_string()),
            PayloadKind::Unknown => match accel(payload) {
                Ok(b) => Ok(vec![b]),
                Err(ea) => self
                    .imu(key, &channel, &ctx, payload)
                    .map_err(|ei| format!("neither an AccelBlock ({ea}) nor an Imu ({ei})")),
            },
        };
        match result {
            Ok(blocks) => {
                for b in blocks {
                    let s = self.stats.per_sensor.entry(b.sensor_id.clone()).or_default();
                    s.blocks += 1;
                    s.samples += b.len() as u64;
                    s.next_index = b.first_sample_index + b.len() as u64;
                    self.stats.decoded += 1;
                    out.push_back(LiveEvent::Block(b));
                }
            }
            Err(reason) => {
                self.stats.malformed += 1;
                let n = self.stats.malformed_by_key.entry(key.to_string()).or_insert(0);
                *n += 1;
                if *n <= 10 || *n % 1000 == 0 {
                    tracing::warn!(key, count = *n, %reason, "malformed zenoh payload skipped");
                }
                out.push_back(LiveEvent::Malformed { key: key.to_string(), reason, at });
            }
        }
    }

    fn imu(
        &mut self,
        key: &str,
        channel: &str,
        ctx: &str,
        payload: &[u8],
    ) -> Result<Vec<crate::sample::SampleBlock>, crate::source::SourceError> {
        let s = decode_imu(payload, ctx)?;
        let asm = self.assemblers.entry(key.to_string()).or_insert_with(|| {
            BlockAssembler::new(&imu_sensor_id(key), channel, self.imu_cfg.clone())
        });
        Ok(asm.push(s.stamp, s.accel))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::SampleBlock;
    use crate::source::imu::encode_imu;

    #[test]
    fn decoder_choice_by_schema_then_key() {
        use PayloadKind::*;
        assert_eq!(
            choose_decoder("application/cdr;metrovib_msgs/msg/AccelBlock", "a/b/imu"),
            AccelBlock
        );
        assert_eq!(choose_decoder("application/cdr;sensor_msgs/msg/Imu", "a/b/accel"), Imu);
        assert_eq!(choose_decoder("application/cdr", "vib/s/p1/accel"), AccelBlock);
        assert_eq!(choose_decoder("zenoh/bytes", "vib/s/p1/imu"), Imu);
        assert_eq!(choose_decoder("zenoh/bytes", "vib/s/p1/raw"), Unknown);
        assert_eq!(imu_sensor_id("vib/s/p1/imu"), "s/p1");
    }

    #[test]
    fn unknown_kind_tries_both_and_malformed_is_counted() {
        let mut d = LiveDecoder::new(0.1);
        let mut out = VecDeque::new();
        let b = SampleBlock {
            sensor_id: "s/p1".into(),
            channel: String::new(),
            t0: TimestampNs(1_000_000_000),
            sample_rate_hz: 100.0,
            first_sample_index: 7,
            x: vec![1.0, 2.0],
            y: vec![],
            z: vec![3.0, 4.0],
            flags: 0,
        };
        let bytes = AccelBlock::from_sample_block(&b, "p1").encode().unwrap();
        d.decode("vib/s/p1/raw", "", &bytes, TimestampNs(0), &mut out);
        let Some(LiveEvent::Block(got)) = out.pop_front() else { panic!("{out:?}") };
        assert_eq!((got.channel.as_str(), got.x.clone()), ("/vib/s/p1/raw", b.x.clone()));
        for i in 0..80 {
            let p = encode_imu(TimestampNs(i * 10_000_000), "f", [i as f64, 0.0, 9.8]);
            d.decode("vib/s/p2/raw", "", &p, TimestampNs(0), &mut out);
        }
        d.decode("vib/s/p2/raw", "", b"junk", TimestampNs(5), &mut out);
        let blocks = out.iter().filter(|e| matches!(e, LiveEvent::Block(_))).count();
        assert!(blocks >= 1, "{out:?}");
        assert!(
            matches!(out.back(), Some(LiveEvent::Malformed { key, .. }) if key == "vib/s/p2/raw")
        );
        assert_eq!(d.stats().malformed, 1);
        assert_eq!(d.stats().per_sensor["s/p1"].next_index, 9);
    }
}
