//! The operator's train log: the JSON side channel `/vib/<site>/trains` of a recording (the
//! simulator writes it; a signalling system can publish the same on zenoh key
//! `vib/<site>/trains`), one message per passage, schema `metrovib.train_passage`:
//! `{"time_ns": <pass time, ns since the epoch>, "tube": <0 = the tube nearer the sensors>,
//! "speed_m_s": <m/s>}` (other fields are ignored). This module owns that wire format; the
//! batch calibration and the daemon consume the typed [`TrainLog`].

use super::error::SourceError;
use std::path::Path;

/// One train log entry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainLog {
    /// When the train passed the site, ns since the Unix epoch (data time).
    pub time_ns: i64,
    /// Tube (track) index, 0 = the near tube.
    pub tube: usize,
    /// Train speed, m/s.
    pub speed_m_s: f64,
}

#[derive(Debug, serde::Deserialize)]
struct TrainMsg {
    time_ns: i64,
    tube: usize,
    speed_m_s: f64,
}

/// Decodes one message; `context` (file and offset, or zenoh key) names it in the error.
pub fn parse(bytes: &[u8], context: &str) -> Result<TrainLog, SourceError> {
    let m: TrainMsg = serde_json::from_slice(bytes).map_err(|e| SourceError::InvalidField {
        context: context.to_string(),
        field: "train_passage",
        reason: format!("not a metrovib.train_passage JSON message: {e}"),
    })?;
    if !(m.speed_m_s.is_finite() && m.speed_m_s > 0.0) {
        return Err(SourceError::InvalidField {
            context: context.to_string(),
            field: "speed_m_s",
            reason: format!("{} is not a positive speed", m.speed_m_s),
        });
    }
    Ok(TrainLog { time_ns: m.time_ns, tube: m.tube, speed_m_s: m.speed_m_s })
}

/// Whether `topic` is a train log topic (it ends in `/trains`).
pub fn is_trains_topic(topic: &str) -> bool {
    topic.ends_with("/trains")
}

/// The train log of a recording: every message of its trains topics, in log-time order, and
/// the problems (an unreadable tail, a message not understood, each naming the file), which
/// do not stop the rest from being read.
pub fn read_trains(path: &Path) -> (Vec<TrainLog>, Vec<String>) {
    let (msgs, err) = super::mcap_json::read_topics(path, &is_trains_topic);
    let mut notes = Vec::new();
    if let Some(e) = err {
        notes.push(format!("{}: trains topic: {e}", path.display()));
    }
    let mut out = Vec::new();
    for (topic, log_time, data) in msgs {
        match parse(&data, &format!("{} topic {topic} at log time {log_time} ns", path.display())) {
            Ok(t) => out.push(t),
            Err(e) => notes.push(e.to_string()),
        }
    }
    (out, notes)
}

/// The entry of `trains` for a passage seen from `start_ns` to `end_ns`: the one nearest the
/// window's middle among those within `match_s` of the window (None: no entry).
pub fn match_passage(
    trains: &[TrainLog],
    start_ns: i64,
    end_ns: i64,
    match_s: f64,
) -> Option<&TrainLog> {
    let pad = (match_s * 1e9) as i64;
    let mid = start_ns / 2 + end_ns / 2;
    trains
        .iter()
        .filter(|t| t.time_ns >= start_ns - pad && t.time_ns <= end_ns + pad)
        .min_by_key(|t| (t.time_ns - mid).abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_rejects_with_the_context() {
        let t = parse(br#"{"time_ns": 5, "tube": 1, "speed_m_s": 14.5, "x": 0}"#, "f").unwrap();
        assert_eq!(t, TrainLog { time_ns: 5, tube: 1, speed_m_s: 14.5 });
        let e = parse(br#"{"time_ns": 5, "tube": 1}"#, "rec.mcap at 3").unwrap_err().to_string();
        assert!(e.contains("rec.mcap at 3") && e.contains("speed_m_s"), "{e}");
        let e = parse(br#"{"time_ns": 5, "tube": 0, "speed_m_s": -1}"#, "k").unwrap_err();
        assert!(e.to_string().contains("positive"), "{e}");
    }

    #[test]
    fn matches_the_nearest_entry_within_the_tolerance() {
        let s = 1_000_000_000i64;
        let log = [
            TrainLog { time_ns: 100 * s, tube: 0, speed_m_s: 15.0 },
            TrainLog { time_ns: 112 * s, tube: 1, speed_m_s: 14.0 },
            TrainLog { time_ns: 300 * s, tube: 0, speed_m_s: 16.0 },
        ];
        assert_eq!(match_passage(&log, 105 * s, 125 * s, 20.0).unwrap().tube, 1);
        assert_eq!(match_passage(&log, 90 * s, 105 * s, 20.0).unwrap().time_ns, 100 * s);
        assert!(match_passage(&log, 200 * s, 210 * s, 20.0).is_none());
        assert_eq!(match_passage(&log, 250 * s, 260 * s, 45.0).unwrap().time_ns, 300 * s);
        // two candidates: the nearer one to the window's middle (205 s) wins
        assert_eq!(match_passage(&log, 200 * s, 210 * s, 95.0).unwrap().time_ns, 112 * s);
    }
}
