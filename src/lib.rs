//! metrovib: a monitoring and model-calibration daemon for metro-induced ground vibration.
//!
//! # Bird's-eye view
//!
//! metrovib sits beside a metro line that passes vibration-sensitive receivers (laboratories with
//! VC-D/VC-E instruments, historic buildings, dwellings). It ingests accelerometer streams
//! (recorded MCAP files and live zenoh), analyses them the way the field does (Hann-window FFT,
//! IEC 61260-1 one-third-octave bands, VAL/VLz/VdB levels, ISO 2631 weightings), detects train
//! pass-bys, assesses every interval and event against the criteria configured for each sensor
//! (VC curves, GB 10070, JGJ/T 170, GB/T 50355, FTA, legacy ISO 2631-2) and alerts when limits
//! are exceeded. Beside the monitoring it carries the physics model of the reference paper
//! (train–floating-slab track, 2.5D tunnel–soil ground, periodic row piles) and calibrates it
//! continuously against the measured pass-bys.
//!
//! Data flows one way:
//!
//! ```text
//!   source ──SampleBlock──▶ dsp ──BandSpectrum──▶ detect / criteria ──▶ monitor ──▶ doc ──▶ report
//!                                                                         │
//!                                                     alert (pure) ◀──────┘──▶ sink
//!   config: raw TOML → validated Site / ServeConfig;   model, calibrate beside
//! ```
//!
//! The daemon (`metrovib serve`, `app::serve`) runs the same chain continuously:
//!
//! ```text
//!  replay / live source ──LiveEvent──▶ pipeline task: monitor::sensor_analysis per sensor
//!    (bounded: replay blocks,          (quality, intervals, detector, event analysis)
//!     live drops oldest, counted)        ──▶ alert engine (pure) ──▶ one SQLite transaction
//!                                        per batch (rows, notifications → outbox, engine
//!                                        state, resume points)
//!                                  event-recorder thread (the batch's MCAP event files first)
//!                                        ▼
//!                                  sqlite writer thread ──doorbell──▶ one thread per AlertSink
//!  HTTP (axum): /healthz /metrics /api/* status page ◀── shared status + read-only SQLite
//! ```
//!
//! # Code map
//!
//! Each module may use those below it in this list, never those above.
//!
//! - `app`: wiring only: `app::cli` (one module per subcommand: arguments → options → run →
//!   outputs), the command modules, the shared IO modules (calibration model files, transfer
//!   cache, reading with progress), and `app::serve`, the daemon's tasks, channels, threads,
//!   HTTP and systemd integration. The binary `main.rs` holds the subcommand list and the exit
//!   codes.
//! - `config`: the serde schema of `site.toml` resolved once into a validated `Site` (the
//!   `[model]` part into `model::site::ModelSite`), every problem reported at once with its key
//!   path. (The daemon's `serve.toml` schema is
//!   `app::serve::config`.)
//! - `report`: renderers of documents: the terminal tables and summaries, the self-contained
//!   HTML reports, SVG plots. Text in, text out; no document type lives here.
//! - `sink`: alert and data transports: the `AlertSink` contract, the dispatcher (a thread per
//!   sink, durable SQLite outbox, retry with backoff), the structured log, zenoh, Alertmanager,
//!   the SQLite history (WAL, single writer, retention, queries) and the MCAP event recordings.
//! - `alert` (pure): the rule engine (hysteresis, hold, dedup, persisted `seq`) and its output,
//!   `Notification`.
//! - `monitor` (pure): the monitoring logic that the replay and the daemon share: site settings
//!   → analysis configuration, clean segments, whole-record and event analysis, the replay and
//!   analyze documents, the daemon's per-sensor streaming analysis, alert observations, health
//!   rows, storage rows, resume points, calibration passage assembly.
//! - `doc`: every versioned document type (`metrovib.*/N`) and the report's figure data.
//! - `calibrate` (pure): the calibration parameters θ (priors, bounds, transforms), the band-wise
//!   forward model with analytic Jacobians, the batch MAP Levenberg–Marquardt fit with
//!   identifiability diagnostics, the recursive EKF, drift detection and the snapshot document.
//! - `criteria`: the catalogue of limit curves and single-number limits, and the assessment of a
//!   measured spectrum.
//! - `detect`: the streaming pass-by detector.
//! - `model` (pure): the site description it takes (`model::site`), irregularity spectra and
//!   synthesis, the vehicle, the floating-slab track,
//!   the train passage (full and reduced solvers), the source term, the pile-lattice band gaps
//!   and finite-row barriers, the 2.5D FE ground model, the full chain (transfer tables, their
//!   synthesis and coupling), and the simulator's pure generators.
//! - `dsp` (pure): windows, Welch PSD, bin→band maps with fractional edge weights, the
//!   Butterworth filter bank (batch and streaming), weightings, levels, running RMS, MTVV, VDV,
//!   VLz,max, the per-interval analyser, FFT-plan caches, the exact band energy of a record.
//! - `source`: the only module that knows wire formats: the `metrovib_msgs/msg/AccelBlock` CDR
//!   message, ROS 2 `sensor_msgs/msg/Imu`, MCAP reading (indexed, linear fallback, truncated
//!   files) and writing, CSV import, the zenoh live source, the operator's train log, the rolling
//!   live recorder, and the per-sensor data-quality checks. MCAP reading and writing live here
//!   once; the event recordings of `sink` write through `source::mcap_write`, so one writer
//!   knows the format, its profile and its compression.
//! - `sample`, `units`: the shared vocabulary: `SampleBlock` (m/s², one sensor, uniformly
//!   sampled, with `first_sample_index` for gap detection) and its `FLAG_*` bits;
//!   `TimestampNs` (i64 ns since the Unix epoch) and `Decibel` with its `LevelRef`.
//!
//! # Invariants
//!
//! 1. `dsp`, `detect`, `criteria`, `model`, `calibrate`, `alert`, `monitor` and `doc` do no IO,
//!    never `.await` and never read the clock. Only `app` tasks and `sink` threads block or wait;
//!    only `app` reads a clock (time below it is data: `TimestampNs` passed in).
//! 2. Only `source` knows recording wire formats (MCAP, CDR, DAQ CSV, zenoh payloads); only
//!    `sink` knows alert transports and storage. The one other parser is
//!    `model::irregularity::parse_srni_csv`, which reads a model *input table* (measured rail
//!    roughness) from text the caller supplies; it does no IO.
//! 3. All time is `TimestampNs` (i64 ns) or a sample index; all levels carry their reference.
//! 4. Sample continuity is checked through `first_sample_index` (or stamps for Imu); gaps,
//!    NaN/Inf samples and clipping are reported per sensor and the affected samples are never
//!    analysed silently: analysis runs only on clean contiguous segments, and the outputs list
//!    what was skipped and why.
//! 5. Output maps are sorted (sensors by id, bands ascending): outputs are deterministic, and
//!    RNGs are seeded.
//! 6. Library errors are `thiserror` enums naming the file, field or offset; `anyhow` only in
//!    `main.rs` and `app`. Errors become exit codes (`main.rs`) or health alerts (`app::serve`)
//!    only at that edge; a failure is never turned into a silent default.
//! 7. Every channel between daemon tasks is bounded and documents what happens when it is full.
//!    Notifications reach sinks only through the SQLite outbox, committed in the same
//!    transaction as the engine state: a crash neither loses nor duplicates an alert state
//!    change (sinks may see a notification twice and de-duplicate by `seq`).
//! 8. Matrices: faer owns the large and the complex dense solves: the 2.5D ground model's
//!    supernodal LDLᵀ, the track model's cell and wheel–rail solves (`model::track::dense_lu`),
//!    the vehicle's and the band-gap cell's eigenproblems. nalgebra owns the estimators' small
//!    real matrices (`DMatrix`: tens of parameters, a few hundred band levels per passage): the
//!    normal equations, the Kalman covariance and gain, the posterior covariance and its
//!    eigen-decomposition (`calibrate::symmetric`). Documents write them row-major.
//! 9. `model` owns its parameter types (`model::site`, plain data without serde) and does not
//!    import `config`; `config` reads the site file into raw serde twins, checks them and
//!    converts them into those types once, at load.

pub mod alert;
pub mod app;
pub mod calibrate;
pub mod config;
pub mod criteria;
pub mod detect;
pub mod doc;
pub mod dsp;
pub mod model;
pub mod monitor;
pub mod report;
pub mod sample;
pub mod sink;
pub mod source;
pub mod units;
