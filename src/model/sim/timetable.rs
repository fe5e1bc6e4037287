//! The timetable of a simulated recording: when each train passes the measured section, in
//! which tube and direction, at what speed, with which irregularity realisation (seed) and
//! which roughness offset (the trend).
//!
//! Conventions (see also the `model::sim` documentation):
//! * the **pass time** is the instant the train's midpoint passes the section y = 0 of the
//!   receivers; the first passage passes `lead_in_s` after the recording start;
//! * `Schedule::Headway`: pass times `lead_in + i·headway + U(−jitter, +jitter)`;
//!   `Schedule::Offsets`: the given offsets from the start (a timetable file);
//! * consecutive passages must be at least one model record apart (the record is 32 s by
//!   default), otherwise their records would overlap in a way no real single-line headway does;
//! * tubes alternate 0, 1, 0, … (`Tubes::Both`); tube 0 carries direction `Up` (+y), tube 1
//!   `Down` (−y);
//! * speed: Gaussian with standard deviation `speed_scatter × nominal`, truncated at ±2σ;
//! * irregularity seed: a SplitMix64 derivation of (seed, passage index), so every passage has
//!   a fresh, reproducible realisation;
//! * roughness trend: passage i (1-based) gets `db_per_passage × max(0, i − from_passage)` dB,
//!   plus `step_db` for every passage after `from_passage` (a step: ground rails replaced by
//!   rough ones, or a defect)
//!   of irregularity PSD level (passage `from_passage` is the last at 0 dB).

use super::rng::{self, TAG_PASSAGE_SEED, TAG_TIMETABLE};
use super::{invalid, SimError};
use crate::units::TimestampNs;
use rand::Rng;
use serde::{Deserialize, Serialize};

/// Travel direction along the line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// +y (tube 0).
    Up,
    /// −y (tube 1).
    Down,
}

impl Direction {
    pub fn of_tube(tube: usize) -> Direction {
        if tube == 0 {
            Direction::Up
        } else {
            Direction::Down
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Direction::Up => "up",
            Direction::Down => "down",
        }
    }
}

/// Which tubes carry the simulated trains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Tubes {
    /// Alternating 0, 1, 0, 1, …
    Both,
    /// Only this tube.
    Only(usize),
}

/// One entry of a timetable file: offset from the recording start and optionally the tube.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimetableEntry {
    pub offset_s: f64,
    pub tube: Option<usize>,
}

/// How the pass times are laid out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Schedule {
    /// Fixed headway with uniform jitter, s.
    Headway { headway_s: f64, jitter_s: f64 },
    /// Explicit pass times (offsets from the start, ascending).
    Offsets(Vec<TimetableEntry>),
}

/// The roughness trend: dB of irregularity PSD per passage after passage `from_passage`, and
/// a step of `step_db` from the next passage on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RoughnessTrend {
    pub db_per_passage: f64,
    /// 1-based: passages up to and including this one are at 0 dB (0: passage 1 is already
    /// raised by one step).
    pub from_passage: usize,
    /// A step added to every passage after `from_passage`, dB (absent in older truth records).
    #[serde(default)]
    pub step_db: f64,
}

impl RoughnessTrend {
    pub const NONE: RoughnessTrend =
        RoughnessTrend { db_per_passage: 0.0, from_passage: 1, step_db: 0.0 };

    /// The offset of passage `i` (1-based), dB.
    pub fn offset_db(&self, i: usize) -> f64 {
        let step = if i > self.from_passage { self.step_db } else { 0.0 };
        self.db_per_passage * i.saturating_sub(self.from_passage) as f64 + step
    }
}

/// Everything the timetable depends on.
#[derive(Debug, Clone, PartialEq)]
pub struct TimetableSpec {
    pub n_passages: usize,
    /// Recording start.
    pub start: TimestampNs,
    /// Quiet time from the start to the first pass time (headway schedule), s.
    pub lead_in_s: f64,
    pub schedule: Schedule,
    pub tubes: Tubes,
    /// Number of tubes the site (and its transfer cache) has.
    pub n_tubes: usize,
    pub nominal_speed_m_s: f64,
    /// Relative standard deviation of the speed (0.05 = 5 %).
    pub speed_scatter: f64,
    pub trend: RoughnessTrend,
    /// Length of one model record, s (the minimum spacing of pass times).
    pub record_s: f64,
    pub seed: u64,
}

/// One planned passage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannedPassage {
    /// 1-based.
    pub index: usize,
    /// Pass time of the train's midpoint at y = 0.
    pub time_ns: TimestampNs,
    pub tube: usize,
    pub direction: Direction,
    pub speed_m_s: f64,
    /// Irregularity realisation seed (`PassageOptions::seed`).
    pub seed: u64,
    /// Irregularity PSD offset, dB (the trend).
    pub roughness_offset_db: f64,
}

fn finite_pos(option: &'static str, v: f64) -> Result<(), SimError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(option, format!("{v} must be positive and finite")))
    }
}

/// Plans the passages. Errors name the CLI option at fault.
pub fn plan(spec: &TimetableSpec) -> Result<Vec<PlannedPassage>, SimError> {
    if spec.n_passages == 0 {
        return Err(invalid("--passages", "must be at least 1"));
    }
    finite_pos("--speed", spec.nominal_speed_m_s)?;
    finite_pos("record length", spec.record_s)?;
    if !(spec.speed_scatter.is_finite() && (0.0..0.5).contains(&spec.speed_scatter)) {
        return Err(invalid(
            "--speed-scatter",
            format!("{} must be in [0, 0.5) (relative standard deviation)", spec.speed_scatter),
        ));
    }
    if !spec.trend.db_per_passage.is_finite() {
        return Err(invalid("--roughness-trend-db-per-passage", "must be finite"));
    }
    if !spec.trend.step_db.is_finite() {
        return Err(invalid("--roughness-step-db", "must be finite"));
    }
    if !(spec.lead_in_s.is_finite() && spec.lead_in_s >= 0.0) {
        return Err(invalid("--lead-in", format!("{} must be ≥ 0", spec.lead_in_s)));
    }
    if let Tubes::Only(t) = spec.tubes {
        if t >= spec.n_tubes {
            return Err(invalid(
                "--tube",
                format!("tube {t} does not exist (the site has {} tubes)", spec.n_tubes),
            ));
        }
    }
    let mut rng = rng::stream(spec.seed, TAG_TIMETABLE, 0);
    let offsets: Vec<(f64, Option<usize>)> = match &spec.schedule {
        Schedule::Headway { headway_s, jitter_s } => {
            finite_pos("--headway", *headway_s)?;
            if !(jitter_s.is_finite() && *jitter_s >= 0.0) {
                return Err(invalid("--headway-jitter", format!("{jitter_s} must be ≥ 0")));
            }
            if headway_s - 2.0 * jitter_s < spec.record_s {
                return Err(invalid(
                    "--headway",
                    format!(
                        "{headway_s} s minus twice the jitter ({jitter_s} s) is shorter than a \
                         passage's model record ({} s); consecutive passages would overlap",
                        spec.record_s
                    ),
                ));
            }
            (0..spec.n_passages)
                .map(|i| {
                    let j =
                        if *jitter_s > 0.0 { rng.gen_range(-jitter_s..=*jitter_s) } else { 0.0 };
                    (spec.lead_in_s + i as f64 * headway_s + j, None)
                })
                .collect()
        }
        Schedule::Offsets(entries) => {
            if entries.len() < spec.n_passages {
                return Err(invalid(
                    "--timetable",
                    format!(
                        "has {} entries, fewer than --passages {}",
                        entries.len(),
                        spec.n_passages
                    ),
                ));
            }
            let e = &entries[..spec.n_passages];
            for (i, en) in e.iter().enumerate() {
                if !(en.offset_s.is_finite() && en.offset_s >= 0.0) {
                    return Err(invalid(
                        "--timetable",
                        format!("entry {}: offset {} must be ≥ 0", i + 1, en.offset_s),
                    ));
                }
                if let Some(t) = en.tube.filter(|&t| t >= spec.n_tubes) {
                    return Err(invalid(
                        "--timetable",
                        format!(
                            "entry {}: tube {t} does not exist ({} tubes)",
                            i + 1,
                            spec.n_tubes
                        ),
                    ));
                }
            }
            for (i, w) in e.windows(2).enumerate() {
                if w[1].offset_s - w[0].offset_s < spec.record_s {
                    return Err(invalid(
                        "--timetable",
                        format!(
                            "entries {} and {} are {} s apart, shorter than a passage's model \
                             record ({} s)",
                            i + 1,
                            i + 2,
                            w[1].offset_s - w[0].offset_s,
                            spec.record_s
                        ),
                    ));
                }
            }
            e.iter().map(|en| (en.offset_s, en.tube)).collect()
        }
    };
    let mut out = Vec::with_capacity(spec.n_passages);
    for (i, (offset_s, tube)) in offsets.into_iter().enumerate() {
        let tube = tube.unwrap_or(match spec.tubes {
            Tubes::Both => i % spec.n_tubes.max(1),
            Tubes::Only(t) => t,
        });
        let sigma = spec.speed_scatter;
        let z = loop {
            let z = rng::normal(&mut rng);
            if z.abs() <= 2.0 {
                break z;
            }
        };
        let speed_m_s = spec.nominal_speed_m_s * (1.0 + sigma * z);
        out.push(PlannedPassage {
            index: i + 1,
            time_ns: spec.start.add_seconds(offset_s),
            tube,
            direction: Direction::of_tube(tube),
            speed_m_s,
            seed: rng::derive_seed(spec.seed, TAG_PASSAGE_SEED, i as u64),
            roughness_offset_db: spec.trend.offset_db(i + 1),
        });
    }
    Ok(out)
}

/// Parses a timetable file: one passage per line, `offset_s[,tube]` (offset from the recording
/// start in seconds; tube 0 or 1), `#` starts a comment, blank lines are skipped.
pub fn parse_timetable(text: &str) -> Result<Vec<TimetableEntry>, SimError> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut parts = line.split(',').map(str::trim);
        let bad = |what: &str| invalid("--timetable", format!("line {}: {what}: {line:?}", n + 1));
        let offset_s: f64 =
            parts.next().unwrap_or("").parse().map_err(|_| bad("offset is not a number"))?;
        let tube = match parts.next() {
            Some(t) if !t.is_empty() => Some(t.parse().map_err(|_| bad("tube is not 0 or 1"))?),
            _ => None,
        };
        if parts.next().is_some() {
            return Err(bad("expected `offset_s[,tube]`"));
        }
        out.push(TimetableEntry { offset_s, tube });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> TimetableSpec {
        TimetableSpec {
            n_passages: 6,
            start: TimestampNs(1_700_000_000_000_000_000),
            lead_in_s: 40.0,
            schedule: Schedule::Headway { headway_s: 100.0, jitter_s: 10.0 },
            tubes: Tubes::Both,
            n_tubes: 2,
            nominal_speed_m_s: 15.0,
            speed_scatter: 0.05,
            trend: RoughnessTrend { db_per_passage: 0.5, from_passage: 3, step_db: 0.0 },
            record_s: 32.0,
            seed: 42,
        }
    }

    #[test]
    fn headways_tubes_speeds_trend() {
        let p = plan(&spec()).unwrap();
        assert_eq!(p.len(), 6);
        for (i, q) in p.iter().enumerate() {
            let nominal = spec().start.add_seconds(40.0 + 100.0 * i as f64);
            assert!((q.time_ns.seconds_since(nominal)).abs() <= 10.0);
            assert_eq!(q.tube, i % 2);
            assert_eq!(q.direction, if i % 2 == 0 { Direction::Up } else { Direction::Down });
            assert!((q.speed_m_s / 15.0 - 1.0).abs() <= 0.1 + 1e-12);
        }
        let offs: Vec<f64> = p.iter().map(|q| q.roughness_offset_db).collect();
        assert_eq!(offs, vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.5]);
        let seeds: std::collections::BTreeSet<u64> = p.iter().map(|q| q.seed).collect();
        assert_eq!(seeds.len(), 6);
        assert_eq!(plan(&spec()).unwrap(), p);
        let other = plan(&TimetableSpec { seed: 43, ..spec() }).unwrap();
        assert_ne!(other[0].seed, p[0].seed);
    }

    #[test]
    fn bad_inputs_name_the_option() {
        let e = plan(&TimetableSpec { n_passages: 0, ..spec() }).unwrap_err().to_string();
        assert!(e.starts_with("--passages"), "{e}");
        let s = TimetableSpec {
            schedule: Schedule::Headway { headway_s: 40.0, jitter_s: 5.0 },
            ..spec()
        };
        let e = plan(&s).unwrap_err().to_string();
        assert!(e.starts_with("--headway") && e.contains("32 s"), "{e}");
        let e = plan(&TimetableSpec { tubes: Tubes::Only(2), ..spec() }).unwrap_err().to_string();
        assert!(e.starts_with("--tube"), "{e}");
    }

    #[test]
    fn timetable_file() {
        let t = parse_timetable("# offsets\n10\n60, 1\n\n130,0 # late\n").unwrap();
        assert_eq!(t.len(), 3);
        assert_eq!(t[1], TimetableEntry { offset_s: 60.0, tube: Some(1) });
        let p = plan(&TimetableSpec { n_passages: 3, schedule: Schedule::Offsets(t), ..spec() })
            .unwrap();
        assert_eq!(p.iter().map(|q| q.tube).collect::<Vec<_>>(), vec![0, 1, 0]);
        assert!(parse_timetable("abc").unwrap_err().to_string().contains("line 1"));
        let close = vec![
            TimetableEntry { offset_s: 0.0, tube: None },
            TimetableEntry { offset_s: 20.0, tube: None },
        ];
        let e =
            plan(&TimetableSpec { n_passages: 2, schedule: Schedule::Offsets(close), ..spec() })
                .unwrap_err()
                .to_string();
        assert!(e.contains("shorter than a passage's model record"), "{e}");
    }
}
