//! The detector state machine and its configuration (see the module docs of `detect`).

use serde::Serialize;

/// Detector parameters. Times in seconds, levels in dB.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectorConfig {
    /// Trigger threshold above the background, dB. 10 dB follows TB/T 3152-2007's requirement
    /// that train minus background be at least 10 dB for a valid passage.
    pub threshold_db: f64,
    /// The level must fall this far below the trigger threshold to end the event, dB.
    pub hysteresis_db: f64,
    /// Time constant of the background follower, s (much longer than a pass-by).
    pub background_tau_s: f64,
    /// Time constant of the running level, s (1 s "slow" per GB 10071 / ISO 2631-1 by default).
    pub level_tau_s: f64,
    /// Shorter active phases are reported as [`EventClass::TooShort`], s.
    pub min_duration_s: f64,
    /// Longer active phases are cut and reported as [`EventClass::TooLong`], s.
    pub max_duration_s: f64,
    /// Window extension before the trigger, s.
    pub pre_roll_s: f64,
    /// Window extension after the release, s.
    pub post_roll_s: f64,
    /// Corner of the first-order DC blocker, Hz.
    pub highpass_hz: f64,
}

impl Default for DetectorConfig {
    fn default() -> Self {
        DetectorConfig {
            threshold_db: 10.0,
            hysteresis_db: 3.0,
            background_tau_s: 30.0,
            level_tau_s: 1.0,
            min_duration_s: 2.0,
            max_duration_s: 60.0,
            pre_roll_s: 2.0,
            post_roll_s: 2.0,
            highpass_hz: 0.5,
        }
    }
}

/// How a detected event relates to the duration limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventClass {
    /// Active duration within [min, max].
    Normal,
    /// Active duration below `min_duration_s` (e.g. an impact, not a train).
    TooShort,
    /// Active duration reached `max_duration_s`; the window was cut there.
    TooLong,
    /// The stream ended while the event was active.
    Truncated,
}

/// One detected event. Indices count samples from the first sample pushed (index 0).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Detection {
    /// First sample of the reported window (trigger − pre-roll, clamped to 0).
    pub window_start: u64,
    /// One past the last sample of the reported window (release + post-roll, clamped).
    pub window_end: u64,
    /// Sample at which the level first exceeded background + threshold.
    pub trigger: u64,
    /// Sample at which the level fell below the release level (or the cut/stream end).
    pub release: u64,
    /// Maximum running level during the active phase, dB re 1e-6 m/s².
    pub max_level_db: f64,
    /// Background estimate at the trigger, dB re 1e-6 m/s².
    pub background_db: f64,
    pub class: EventClass,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum State {
    /// Warming up the level and background estimates; no triggers.
    WarmUp {
        until: u64,
    },
    Idle,
    Active {
        trigger: u64,
        max_db: f64,
        bg_db: f64,
    },
    /// Released; waiting out the post-roll, during which a re-trigger extends the event.
    PostRoll {
        trigger: u64,
        release: u64,
        max_db: f64,
        bg_db: f64,
    },
    /// Cut at max duration; waits until the level falls below release before re-arming.
    Saturated,
}

/// Streaming pass-by detector for one channel.
#[derive(Debug, Clone)]
pub struct Detector {
    cfg: DetectorConfig,
    fs: f64,
    /// Exponential mean-square coefficient a = e^(−1/(fs·τ)).
    a_level: f64,
    /// DC blocker: y[n] = x[n] − x[n−1] + r·y[n−1].
    hp_r: f64,
    hp_prev_x: f64,
    hp_prev_y: f64,
    ms: f64,
    bg_db: f64,
    /// Samples per state-machine tick (≈ 10 ms).
    tick: u64,
    n: u64,
    started: bool,
    state: State,
}

const A0: f64 = 1e-6;

fn db_of_ms(ms: f64) -> f64 {
    10.0 * (ms.max(1e-30) / (A0 * A0)).log10()
}

/// Warm-up: 5 level time constants (level within e^-5 of steady state), and at least 1 s.
fn warm_up_len(cfg: &DetectorConfig, fs: f64) -> u64 {
    ((5.0 * cfg.level_tau_s).max(1.0) * fs) as u64
}

impl Detector {
    /// A detector for a stream sampled at `fs` Hz (must be finite and > 0).
    pub fn new(cfg: DetectorConfig, fs: f64) -> Detector {
        let a_level = (-1.0 / (fs * cfg.level_tau_s)).exp();
        let hp_r = (-2.0 * std::f64::consts::PI * cfg.highpass_hz / fs).exp();
        let tick = ((fs / 100.0).round() as u64).max(1);
        let warm = warm_up_len(&cfg, fs);
        Detector {
            cfg,
            fs,
            a_level,
            hp_r,
            hp_prev_x: 0.0,
            hp_prev_y: 0.0,
            ms: 0.0,
            bg_db: f64::NAN,
            tick,
            n: 0,
            started: false,
            state: State::WarmUp { until: warm },
        }
    }

    /// The exponential detector coefficient a = e^(−1/(fs·τ)).
    pub fn level_coefficient(&self) -> f64 {
        self.a_level
    }

    /// Current running level, dB re 1e-6 m/s².
    pub fn level_db(&self) -> f64 {
        db_of_ms(self.ms)
    }

    /// Current background estimate, dB re 1e-6 m/s² (NaN before the first tick).
    pub fn background_db(&self) -> f64 {
        self.bg_db
    }

    /// The trigger sample of an event that is being tracked but not yet emitted (active, or
    /// waiting out its post-roll); None when idle, warming up or saturated.
    pub fn pending_trigger(&self) -> Option<u64> {
        match self.state {
            State::Active { trigger, .. } | State::PostRoll { trigger, .. } => Some(trigger),
            State::WarmUp { .. } | State::Idle | State::Saturated => None,
        }
    }

    /// The warm-up length, samples: a detector started this long before an event finds it as
    /// one that has run all along (level within e^-5 of steady state).
    pub fn warm_up_samples(&self) -> u64 {
        warm_up_len(&self.cfg, self.fs)
    }

    fn s2n(&self, s: f64) -> u64 {
        (s * self.fs).round().max(0.0) as u64
    }

    /// Feeds consecutive samples (m/s², all finite) and returns events completed by them.
    pub fn push(&mut self, samples: &[f32]) -> Vec<Detection> {
        let mut out = Vec::new();
        for &x in samples {
            let x = f64::from(x);
            if !self.started {
                // Start the DC blocker at the first sample so a large offset (gravity) does not
                // produce a step transient.
                self.hp_prev_x = x;
                self.started = true;
            }
            let y = x - self.hp_prev_x + self.hp_r * self.hp_prev_y;
            self.hp_prev_x = x;
            self.hp_prev_y = y;
            self.ms = self.a_level * self.ms + (1.0 - self.a_level) * y * y;
            self.n += 1;
            if self.n % self.tick == 0 {
                if let Some(d) = self.step() {
                    out.push(d);
                }
            }
        }
        out
    }

    /// Ends the stream: an active event is emitted as `Truncated`, a post-roll is cut short.
    pub fn finish(&mut self) -> Vec<Detection> {
        let n = self.n;
        let st = std::mem::replace(&mut self.state, State::Idle);
        match st {
            State::Active { trigger, max_db, bg_db } => {
                vec![self.emit(trigger, n, max_db, bg_db, EventClass::Truncated)]
            }
            State::PostRoll { trigger, release, max_db, bg_db } => {
                let class = self.classify(trigger, release);
                vec![self.emit(trigger, release, max_db, bg_db, class)]
            }
            _ => Vec::new(),
        }
    }

    fn classify(&self, trigger: u64, release: u64) -> EventClass {
        let dur = (release - trigger) as f64 / self.fs;
        if dur < self.cfg.min_duration_s {
            EventClass::TooShort
        } else {
            EventClass::Normal
        }
    }

    fn emit(
        &self,
        trigger: u64,
        release: u64,
        max_db: f64,
        bg_db: f64,
        class: EventClass,
    ) -> Detection {
        Detection {
            window_start: trigger.saturating_sub(self.s2n(self.cfg.pre_roll_s)),
            window_end: (release + self.s2n(self.cfg.post_roll_s)).min(self.n),
            trigger,
            release,
            max_level_db: max_db,
            background_db: bg_db,
            class,
        }
    }

    /// One state-machine tick at sample `self.n`.
    fn step(&mut self) -> Option<Detection> {
        let level = db_of_ms(self.ms);
        let n = self.n;
        let on = self.bg_db + self.cfg.threshold_db;
        let off = on - self.cfg.hysteresis_db;
        let tick_s = self.tick as f64 / self.fs;
        // The background follows the level in dB, with its own time constant, but only while no
        // event is being tracked.
        let follow = |bg: f64, tau: f64| -> f64 {
            if bg.is_nan() {
                level
            } else {
                bg + (level - bg) * (tick_s / tau).min(1.0)
            }
        };
        match self.state {
            State::WarmUp { until } => {
                // Fast convergence during warm-up: the background tracks with the level's τ.
                self.bg_db = follow(self.bg_db, self.cfg.level_tau_s);
                if n >= until {
                    self.state = State::Idle;
                }
                None
            }
            State::Idle => {
                if level > on {
                    self.state = State::Active { trigger: n, max_db: level, bg_db: self.bg_db };
                } else {
                    self.bg_db = follow(self.bg_db, self.cfg.background_tau_s);
                }
                None
            }
            State::Active { trigger, max_db, bg_db } => {
                let max_db = max_db.max(level);
                if (n - trigger) as f64 / self.fs >= self.cfg.max_duration_s {
                    self.state = State::Saturated;
                    return Some(self.emit(trigger, n, max_db, bg_db, EventClass::TooLong));
                }
                self.state = if level < off {
                    State::PostRoll { trigger, release: n, max_db, bg_db }
                } else {
                    State::Active { trigger, max_db, bg_db }
                };
                None
            }
            State::PostRoll { trigger, release, max_db, bg_db } => {
                if level > on {
                    self.state = State::Active { trigger, max_db: max_db.max(level), bg_db };
                    None
                } else if n - release >= self.s2n(self.cfg.post_roll_s) {
                    self.state = State::Idle;
                    let class = self.classify(trigger, release);
                    Some(self.emit(trigger, release, max_db, bg_db, class))
                } else {
                    None
                }
            }
            State::Saturated => {
                if level < off {
                    self.state = State::Idle;
                }
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    const FS: f64 = 256.0;

    /// Background noise of RMS `bg` with sine bursts `(start_s, dur_s, amp)` on top, plus an
    /// offset of 9.81 m/s² (gravity) that the DC blocker must remove.
    fn signal(total_s: f64, bg: f64, bursts: &[(f64, f64, f64)], seed: u64) -> Vec<f32> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = (total_s * FS) as usize;
        (0..n)
            .map(|i| {
                let t = i as f64 / FS;
                // Uniform noise with RMS bg: U(-√3 bg, √3 bg).
                let mut v = 9.81 + rng.gen_range(-1.0..1.0) * bg * 3f64.sqrt();
                for &(s, d, a) in bursts {
                    if t >= s && t < s + d {
                        v += a * (2.0 * std::f64::consts::PI * 12.5 * t).sin();
                    }
                }
                v as f32
            })
            .collect()
    }

    fn run(cfg: DetectorConfig, x: &[f32], chunk: usize) -> Vec<Detection> {
        let mut d = Detector::new(cfg, FS);
        let mut out = Vec::new();
        for c in x.chunks(chunk) {
            out.extend(d.push(c));
        }
        out.extend(d.finish());
        out
    }

    #[test]
    fn exact_coefficient() {
        let d = Detector::new(DetectorConfig::default(), 1024.0);
        assert!((1.0 - d.level_coefficient() - 9.7609e-4).abs() < 1e-8);
    }

    #[test]
    fn detects_passbys_with_right_windows() {
        // Two 8 s pass-bys 30 dB above a 1e-3 m/s² background.
        let x = signal(120.0, 1e-3, &[(30.0, 8.0, 0.045), (80.0, 8.0, 0.045)], 1);
        let ev = run(DetectorConfig::default(), &x, 97);
        assert_eq!(ev.len(), 2, "{ev:?}");
        for (e, start) in ev.iter().zip([30.0, 80.0]) {
            assert_eq!(e.class, EventClass::Normal);
            let t_on = e.trigger as f64 / FS;
            let t_off = e.release as f64 / FS;
            // With τ = 1 s the level crosses +10 dB soon after the burst starts and falls below
            // +7 dB a few τ after it ends (30 dB → 7 dB takes ≈ τ·ln(10^2.3) ≈ 5.3 s).
            assert!(t_on > start && t_on < start + 0.5, "trigger at {t_on}");
            assert!(t_off > start + 8.0 && t_off < start + 8.0 + 6.5, "release at {t_off}");
            assert_eq!(e.window_start, e.trigger - 2 * FS as u64);
            assert!((e.background_db - 60.0).abs() < 1.0, "bg {}", e.background_db);
            // The 1 s slow maximum of an 8 s burst: RMS 0.0318 → 90.05 dB, read at √(1−e^−8).
            assert!((e.max_level_db - 90.05).abs() < 0.3, "max {}", e.max_level_db);
        }
    }

    #[test]
    fn chunking_does_not_change_results() {
        let x = signal(60.0, 1e-3, &[(20.0, 6.0, 0.03)], 2);
        assert_eq!(run(DetectorConfig::default(), &x, 1), run(DetectorConfig::default(), &x, 4096));
    }

    #[test]
    fn short_long_and_truncated_events_are_reported() {
        let cfg = DetectorConfig { level_tau_s: 0.125, max_duration_s: 20.0, ..Default::default() };
        // 0.3 s impact, 40 s rumble, and a burst running off the end of the record.
        let x =
            signal(150.0, 1e-3, &[(20.0, 0.3, 0.1), (50.0, 40.0, 0.03), (140.0, 20.0, 0.03)], 3);
        let ev = run(cfg, &x, 1000);
        let classes: Vec<EventClass> = ev.iter().map(|e| e.class).collect();
        assert_eq!(classes, vec![EventClass::TooShort, EventClass::TooLong, EventClass::Truncated]);
        let long = &ev[1];
        assert!(((long.release - long.trigger) as f64 / FS - 20.0).abs() < 0.05);
        assert_eq!(ev[2].window_end, x.len() as u64);
    }

    #[test]
    fn pending_trigger_and_a_late_start_find_the_same_event() {
        // The restart rule of the daemon: a detector started a warm-up (plus the pre-roll)
        // before an event's window finds that event as the detector that ran all along does.
        let x = signal(120.0, 1e-3, &[(70.0, 8.0, 0.045)], 6);
        let cfg = DetectorConfig::default();
        let full = run(cfg.clone(), &x, 256);
        assert_eq!(full.len(), 1, "{full:?}");
        let e = &full[0];
        // pending while the burst runs, not before it or after the emission
        let mut d = Detector::new(cfg.clone(), FS);
        d.push(&x[..(60.0 * FS) as usize]);
        assert_eq!(d.pending_trigger(), None);
        d.push(&x[(60.0 * FS) as usize..(74.0 * FS) as usize]);
        assert_eq!(d.pending_trigger(), Some(e.trigger));
        let rest = d.push(&x[(74.0 * FS) as usize..]);
        assert_eq!(rest.len(), 1);
        assert_eq!(d.pending_trigger(), None);
        // a late start, warm-up + pre-roll before the window
        let warm = d.warm_up_samples();
        assert_eq!(warm, (5.0 * FS) as u64);
        let from = e.window_start - warm;
        let late = run(cfg, &x[from as usize..], 256);
        assert_eq!(late.len(), 1, "{late:?}");
        let l = &late[0];
        let tick = (FS / 100.0).round() as u64;
        assert!((l.trigger + from).abs_diff(e.trigger) <= tick, "{l:?} vs {e:?}");
        // the release depends on the background estimate, which a 5 s warm-up knows to
        // ≈ 0.4 dB (measured 0.35 dB, 0.09 s later)
        assert!((l.release + from).abs_diff(e.release) <= 20 * tick, "{l:?} vs {e:?}");
        assert!((l.background_db - e.background_db).abs() < 1.0);
        assert!((l.max_level_db - e.max_level_db).abs() < 0.05);
        assert_eq!(l.class, e.class);
    }

    #[test]
    fn quiet_record_has_no_events_and_background_adapts() {
        // A step in background level (×3, +9.5 dB, below the 10 dB threshold) must be absorbed.
        let mut x = signal(100.0, 1e-3, &[], 4);
        x.extend(signal(200.0, 3e-3, &[], 5));
        let mut d = Detector::new(DetectorConfig::default(), FS);
        let ev: Vec<_> = x.chunks(512).flat_map(|c| d.push(c)).collect();
        assert!(ev.is_empty(), "{ev:?}");
        assert!((d.background_db() - 69.5).abs() < 1.0, "bg {}", d.background_db());
    }
}
