//! metrovib: a monitoring and model-calibration daemon for metro-induced ground vibration.
//!
//! # Bird's-eye view
//!
//! metrovib sits beside a metro line that passes vibration-sensitive receivers (laboratories with
//! VC-D/VC-E instruments, historic buildings, dwellings). It ingests accelerometer streams
//! (recorded MCAP files, later live zenoh), analyses them the way the field does (Hann-window
//! FFT, IEC 61260-1 one-third-octave bands, VAL/VLz/VdB levels, ISO 2631 weightings), detects
//! train pass-bys, and assesses every event against the criteria configured for each sensor
//! (VC curves, GB 10070, JGJ/T 170, GB/T 50355, FTA, legacy ISO 2631-2). Later issues add the
//! daemon, the alert sinks, the physics model of the reference paper (train–floating-slab track,
//! tunnel–soil ground, periodic row piles) and its continuous calibration.
//!
//! Data flows one way:
//!
//! ```text
//!   source ──SampleBlock──▶ dsp ──BandSpectrum──▶ detect / criteria ──▶ report
//!      ▲                                                    ▲      └──▶ alert ──Notification──▶ sink
//!   config (Site: sensors, analysis, detection, criteria) ──┘        model, calibrate beside
//! ```
//!
//! The daemon (`metrovib serve`, `app::serve`) runs the same chain continuously:
//!
//! ```text
//!  replay / live source ──LiveEvent──▶ pipeline task: per-sensor analysis (quality, intervals,
//!    (bounded: replay blocks,          detector, event analysis) ──▶ alert engine (pure)
//!     live drops oldest, counted)        │ one SQLite transaction per batch (rows, notifications
//!                                        ▼ → outbox, engine state, resume points)
//!                                  event-recorder thread (the batch's MCAP event files first)
//!                                        ▼
//!                                  sqlite writer thread ──doorbell──▶ one thread per AlertSink
//!  HTTP (axum): /healthz /metrics /api/* status page ◀── shared status + read-only SQLite
//! ```
//!
//! # Code map
//!
//! - `units`: `Hz`, `Seconds`, `TimestampNs` (i64 ns since the Unix epoch), `Decibel` with its
//!   `LevelRef`. Every level that leaves a function carries its reference.
//! - `sample`: `SampleBlock`, the unit of data between `source` and `dsp` (m/s², one sensor,
//!   uniformly sampled, with `first_sample_index` for gap detection) and the `FLAG_*` bits.
//! - `source`: the only module that knows wire formats: the `metrovib_msgs/msg/AccelBlock` CDR
//!   message, ROS 2 `sensor_msgs/msg/Imu`, MCAP reading (indexed, linear fallback, truncated
//!   files) and writing, CSV import, the operator's train log (`trains`: the JSON
//!   `/vib/<site>/trains` messages, replayed or on zenoh), the rolling live recorder with its
//!   retention, and the per-sensor data-quality report.
//! - `dsp`: windows, Welch PSD, bin→band maps with fractional edge weights, the Butterworth
//!   filter bank, weightings (Wk, Wd, Wm, ISO 2631-1:1985 z, JGJ/T 170), levels, running RMS,
//!   MTVV, VDV, VLz,max, JGJ/T 170 VLmax; for the daemon, the streaming filter bank
//!   (`bank_stream`, state carried across blocks), the per-interval analyser (`interval`, the
//!   batch numbers at a fraction of the cost) and per-thread FFT-plan caches (`plans`); for
//!   calibration, the exact band energy of a record (`band_energy`: the model's band
//!   definition).
//! - `criteria`: the catalogue of limit curves and single-number limits, and the assessment of a
//!   measured spectrum (margin per band, worst band, pass/warning/fail, strictest VC class).
//! - `detect`: the streaming pass-by detector.
//! - `config`: raw TOML → validated `Site`; reports every problem at once with its key path.
//! - `report`: the versioned JSON documents, the terminal table and the self-contained HTML
//!   report with SVG plots.
//! - `model` (pure): `irregularity` (FRA/German/measured spectra, temporal PSD, seeded
//!   synthesis, Eqs. 8–9, the calibrated correction ΔL_R(λ)), `vehicle` (17-DOF car, 48-wheel train receptance, Hertz), `track`
//!   (rails, slab, Floquet cell, coupling, support forces), `passage` (the three composed into
//!   one train passage: wheel–rail forces, support forces, band levels; `passage::reduced`
//!   the same from one β sweep per excitation line, ≈ 10× cheaper, the default of
//!   `predict ground` and `simulate`), `source_term` (the
//!   band-wise transfer from irregularity level to support-force level; the full-passage
//!   reference), `source_term_fast` (the same transfer in ≈ 0.4 s, the one a calibration loop
//!   calls), `bandgap` (pile-lattice unit cell: periodic Q9 O-grid, Bloch reduction, both
//!   polarisations, gaps, square and triangular lattices, (E, ν, ρ)/(Vs, Vp, ρ) materials with
//!   consistency warnings, the N-row barrier transmission supercell, the pile design search;
//!   issue 7), `ground` (the 2.5D FE tunnel–soil cross-section: body-fitted Q8 mesh from the
//!   site, K0 + i·k_y·K1 + k_y²·K2 − ω²M, PML or Liu boundary, symbolic-once sparse solves per
//!   (ω, k_y), reciprocity; issue 5), `chain` (the full chain, issue 5: the transfer table of
//!   vertical unit loads at the support positions to surface receivers over an adaptive
//!   (ω, k_y ≥ 0) grid, its k_y → Δy synthesis, and the coupling of a passage's stationary
//!   support forces to receiver spectra, time histories, band levels and insertion losses;
//!   `chain::barrier` applies a row-pile barrier's 2D transmission to the waves crossing it,
//!   issue 7; `app::transfer_cache` keeps the table on disk under
//!   `calibration/<site>/transfer/`),
//!   `sim` (the simulator's pure generators: timetable, speed scatter, roughness trend, ambient
//!   noise, spectral resampling; `app::simulate` writes the synthetic recordings).
//!   Support-force representation for the ground model: per-support spectra (and time
//!   histories) over a window centred on the receiver, on the grid ω_k = 2πkΔf; the compact
//!   per-(ω, β) cell-0 solve (`TrackModel::cell_response`, any cell n by e^{−iβnL_s}, Eq. 16)
//!   is exposed for consumers that integrate over β themselves.
//! - `calibrate` (pure; issue 6): the calibration parameters θ (priors, bounds, log transforms),
//!   the band-wise forward model in dB built from precomputed tables (source term over speed and
//!   damping, site irregularity, an ensemble-mean transfer per tube, analytic soil attenuation) with analytic
//!   Jacobians, the batch MAP Levenberg–Marquardt fit with identifiability diagnostics, the
//!   recursive EKF with innovation gating, drift detection and the TOML snapshot documents. The
//!   app side (`app::calibrate`: tables from the site and the transfer cache, recordings →
//!   passages, CLI, report, snapshot files; `app::serve::calibration`: the daemon's worker
//!   thread) does the IO.
//! - `alert` (pure): the alert rule engine: per sensor × criterion (× band) warning/alarm
//!   levels with hysteresis and hold time, system-health rules, one `Notification` per state
//!   change with a persisted `seq`; its state is serde-serialisable.
//! - `sink`: the alert contract (`Notification`, `AlertSink`), the dispatcher (thread per sink,
//!   durable SQLite outbox, retry with backoff), the structured-log sink, the SQLite history
//!   (`sink::sqlite`: WAL, single writer, retention, queries) and the MCAP event recordings.
//! - `app` (binary-side wiring, `anyhow` allowed): `replay`, `analyze`, `import`, `predict`
//!   (`predict track`, `predict ground` with its pile scenarios and `--snapshot`),
//!   `transfer_cache`, `simulate`, `calibrate`, and `serve`
//!   (the daemon: config, replay source and pacing, pipeline, the event-recording stage
//!   (`recorder`: event MCAP files written off the pipeline's thread, each batch forwarded to the
//!   SQLite writer only after its files exist), HTTP, metrics, status page,
//!   sd-notify/watchdog, SIGHUP reload, shutdown).
//!
//! # Invariants
//!
//! 1. `dsp`, `detect`, `criteria` and `alert` do no IO, never `.await` and never read the clock.
//! 2. Only `source` knows recording wire formats (MCAP, CDR, DAQ CSV). The one other parser is
//!    `model::irregularity::parse_srni_csv`, which reads a model *input table* (measured rail
//!    roughness) from text the caller supplies; it does no IO.
//! 3. All time is `TimestampNs` (i64 ns) or a sample index; all levels carry their reference.
//! 4. Sample continuity is checked through `first_sample_index` (or stamps for Imu); gaps,
//!    NaN/Inf samples and clipping are reported per sensor and the affected samples are never
//!    analysed silently: analysis runs only on clean contiguous segments, and the report lists
//!    what was skipped and why.
//! 5. Output maps are sorted (sensors by id, bands ascending): outputs are deterministic.
//! 6. Library errors are `thiserror` enums naming the file, field or offset; `anyhow` only in
//!    `main.rs` and `app`.
//! 7. The alert engine, like `dsp`/`detect`, is pure: time comes in as `TimestampNs` with each
//!    observation. Every channel between daemon tasks is bounded and documents what happens
//!    when it is full. Notifications reach sinks only through the SQLite outbox, committed in
//!    the same transaction as the engine state: a crash neither loses nor duplicates an alert
//!    state change (sinks may see a notification twice and de-duplicate by `seq`).

pub mod alert;
pub mod app;
pub mod calibrate;
pub mod config;
pub mod criteria;
pub mod detect;
pub mod dsp;
pub mod model;
pub mod report;
pub mod sample;
pub mod sink;
pub mod source;
pub mod units;
