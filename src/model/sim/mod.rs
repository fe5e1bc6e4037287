//! Pure generators of the site simulator (`metrovib simulate`): everything the
//! simulator needs besides the full-chain model itself, seeded and deterministic (ChaCha8
//! streams derived from one user seed; no IO, no clock).
//!
//! * [`rng`]: seed derivation (SplitMix64) and standard normal samples (Box–Muller).
//! * [`timetable`]: the passages to simulate: times (fixed headway with jitter, or given
//!   offsets), tubes and directions alternating, speed scatter, per-passage irregularity seeds
//!   and the roughness trend.
//! * [`ambient`]: the ambient ground background: a documented 1/3-octave target shape plus a
//!   sensor noise floor, synthesised as stationary Gaussian noise continuous over any length.
//! * [`resample`]: the model's band-limited periodic record → the sensor rate by spectral
//!   zero-padding, with an exact sub-sample time shift, and the end taper.
//! * [`mix`]: placing the resampled passages into one continuous signal with the ambient.
//!
//! The simulator composes these with `model::chain::predict_passage` in `app::simulate`.
//!
//! # Each passage
//!
//! A full `model::chain::predict_passage` with its own irregularity realisation (seed derived from
//! `--seed` and the passage number by SplitMix64), its speed, its tube and its FRA k (the trend):
//! vertical (`z`, up +) and lateral (`x`, towards the receivers +) acceleration at each receiver
//! over the model's 32 s record. The record is one period of a band-limited Fourier series, so it
//! is resampled to the sensor rate (1024 Hz) exactly by spectral zero-padding; the same
//! coefficients carry the sub-sample shift that puts the passage at its exact timetable time. Its
//! ends are tapered (1 s raised cosine: the periodic record wraps its ring-down) and it is added
//! into the continuous signal. The pass time is the instant the train's midpoint passes the
//! receivers' section y = 0 (7.8 s into the record at 15 m/s). The direction is a label: a train
//! running towards −y is the mirror image about y = 0 of one running towards +y, which leaves z
//! and x at the section unchanged; the tube is modelled.
//!
//! # Ambient background
//!
//! Stationary Gaussian noise, continuous across passages, independent per receiver and axis,
//! with the target 1/3-octave shape (dB re 1 µm/s², at `--ambient-db 42`):
//!
//! | f, Hz | 0.25 | 0.5 | 1 | 2 | 4 | 8 | 16 | 31.5 | 63 | 100 | 200 | 400 |
//! |---|---|---|---|---|---|---|---|---|---|---|---|---|
//! | dB | 40 | 52 | 52 | 48 | 44 | 42 | 42 | 44 | 44 | 42 | 38 | 32 |
//!
//! (42–52 dB over 1–100 Hz, rising towards low frequency, a road-traffic hump at 30–60 Hz, the
//! sensor's 0.5 Hz high-pass below), plus a white sensor floor of 5 µm/s²/√Hz (27.6 dB in the
//! 100 Hz band). Broadband it is 61.5 dB (58.9 dB above 1 Hz). It is synthesised in 64 s segments
//! of random Fourier coefficients overlapped by half with a sine window, whose squares sum to one,
//! so variance and spectrum are stationary. Tested with the project's own analysis
//! (`ambient_spectrum_matches_its_target`: 384 s, Welch 16 s, every band 1–200 Hz within ±1 dB of
//! the target, ±1.5 dB below 2 Hz).
//!
//! # What the file holds
//!
//! All labelled synthetic: one AccelBlock channel per receiver (`/vib/<site>/<sensor>/accel`, 1 s
//! blocks, channel metadata `synthetic=true`, `generator=metrovib simulate`, `model` = the sensor
//! model + "(SYNTHETIC: simulated by metrovib)", position, rate, axes, distance); the MCAP
//! metadata record `metrovib.truth` (map `schema` = `metrovib.sim_truth/1`, `synthetic` = `true`,
//! `json` = the truth document: `settings` (every option, resolved, including `solver`; "full"
//! when absent), `model` (soil damping ratio and loss factor η = 2ζ, fastener damping, rail loss
//! factor, FST isolator damping and slab loss factor, irregularity spectrum, FRA class and site
//! k, the transfer cache's input hash and band range, the record length), `receivers`, and per
//! passage `index`, `train`, `time_ns`/`time_utc`, `record_start_ns`, `tube`, `direction`,
//! `speed_m_s`, `seed`, `variant`, `roughness_offset_db`, `fra_k`), read with
//! `app::simulate::truth::read_truth` or `source::mcap_read::read_metadata_records`; and a JSON
//! channel `/vib/<site>/trains` (schema `metrovib.train_passage`): one message per passage at its
//! pass time, `{"time_ns", "tube", "direction", "speed_m_s", "train", "synthetic"}`, what an
//! operator's signalling log provides. The sample readers skip JSON channels; `metrovib
//! calibrate` and the daemon's calibration read it (`source::trains`). `replay` of a file with
//! `synthetic=true` channel metadata prints the SYNTHETIC line, sets `"synthetic": true` and
//! labels the HTML report (`replay_of_the_synthetic_default_is_labelled_synthetic`); the daemon's
//! status page and metrics do not carry the label.
//!
//! The roughness trend scales the irregularity PSD (FRA k), so the receiver band levels rise by
//! exactly the offset where the dynamic wheel–rail forces dominate: with a 3 dB step, 3.00 dB in
//! every band 8–20 Hz (`chain_roughness_trend_and_seeds`). Below ≈ 7 Hz at 36 m the static axle
//! loads (unaffected by roughness) dominate, and those bands rise by only −0.2…+1.8 dB: a drift
//! detector should watch bands ≥ 8 Hz. The file is a pure function of the options, the site and
//! the cache (`same_seed_same_bytes_other_seed_other_signal`).
//!
//! # The bundled recording
//!
//! `recordings/tianjin-line3-synthetic.mcap` uses the committed 1–50 Hz cache. Through it the
//! model puts a passage at p36 at only about 58 dB VAL while the train passes (record mean over a
//! 73 s file with one passage and no ambient: 50.0 dB vertical, dominated by the 40 and 50 Hz
//! bands at 42.9 and 49.3 dB; with the bands cut at 20 Hz, 34.9 dB), against 61.5 dB broadband
//! for the default urban ambient. The detector needs background + 10 dB (TB/T 3152), so at the
//! default ambient it finds no passage (a 2-passage 1–20 Hz file: 0 events); the bundled file
//! therefore uses `--ambient-db 24` (broadband 43.5 dB, a quiet night-time site), and `replay`
//! finds all 16 passages (VAL 55.6–60.4 dB, each window containing its pass time). Passages in
//! tube 1 (12 m further) stay below background + 10 dB, so the file uses the near tube only. The
//! paper measured more at 36 m; the missing 50–100 Hz bands are part of the difference. The file
//! is 7.2 MB (1438 s, zstd); `recordings/README.md` has the command.

pub mod ambient;
pub mod mix;
pub mod resample;
pub mod rng;
pub mod timetable;

/// Errors of the simulator's generators; each names the option (CLI flag) at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("{option}: {reason}")]
    Invalid { option: &'static str, reason: String },
}

pub(crate) fn invalid(option: &'static str, reason: impl Into<String>) -> SimError {
    SimError::Invalid { option, reason: reason.into() }
}
