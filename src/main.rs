//! The `metrovib` command line: argument parsing (clap), logging setup, dispatch to `app`, and
//! the mapping of outcomes to exit codes (0 success, 1 error, 2 usage). The only other place
//! besides `app` where `anyhow` is used.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use metrovib::app::serve::config::Pacing;
use metrovib::app::{analyze, predict, replay, serve};
use metrovib::config::{AnalysisMethod, Site};
use metrovib::model::passage::{PassageOptions, TrackVariant};
use metrovib::report::{html, table};
use metrovib::sample::Axis;
use metrovib::source::accel_unit::AccelUnit;
use metrovib::source::csv_import::{import_csv, CsvImportOptions};
use metrovib::source::mcap_write::CompressionChoice;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The bundled default site (the paper's Tianjin Line 3 section).
const DEFAULT_SITE: &str = "calibration/tianjin-line3";

#[derive(Parser)]
#[command(
    name = "metrovib",
    version,
    about = "Metro-induced vibration monitoring: MCAP/CSV ingest, IEC 61260-1 1/3-octave analysis, \
             pass-by detection and assessment against VC, GB 10070, JGJ/T 170, GB/T 50355, FTA \
             and legacy ISO 2631-2 criteria",
    after_help = "Examples:\n  metrovib replay recordings/munich-bridge.mcap --report out/report.html --json out/replay.json\n  \
                  metrovib analyze recordings/munich-bridge.mcap --json\n  \
                  metrovib import csv export.csv.zip --out rec.mcap --sensor acc01\n  \
                  metrovib check-site calibration/tianjin-line3\n  metrovib criteria\n  \
                  metrovib predict track --track sfst --report out/track.html"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Replay a recording: detect pass-bys, analyse and assess each one, write JSON and an HTML report.
    #[command(after_help = "Examples:\n  metrovib replay recordings/munich-bridge.mcap\n  \
                            metrovib replay rec.mcap --site calibration/tianjin-line3 --json out.json --report out.html")]
    Replay {
        /// The MCAP recording (AccelBlock or sensor_msgs/Imu channels).
        file: PathBuf,
        /// Site directory (or its site.toml): sensors, criteria, analysis and detection settings.
        #[arg(long, default_value = DEFAULT_SITE)]
        site: PathBuf,
        /// Write the `metrovib.replay/1` JSON document here.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Write the self-contained HTML report here.
        #[arg(long)]
        report: Option<PathBuf>,
        /// Axis to analyse (default: z, the vertical axis, when present).
        #[arg(long, value_enum)]
        axis: Option<AxisArg>,
        /// No progress bar.
        #[arg(long)]
        no_progress: bool,
    },
    /// Print whole-record 1/3-octave band levels per channel and axis (table or JSON).
    #[command(after_help = "Examples:\n  metrovib analyze recordings/munich-bridge.mcap\n  \
                            metrovib analyze rec.mcap --topic /vib/site/acc1/accel --window 16 --json")]
    Analyze {
        /// The MCAP recording.
        file: PathBuf,
        /// Only this channel topic.
        #[arg(long)]
        topic: Option<String>,
        /// Welch window in seconds (default 8).
        #[arg(long)]
        window: Option<f64>,
        /// Band-level method (default: the site's, normally hybrid).
        #[arg(long, value_enum)]
        method: Option<MethodArg>,
        /// Print the `metrovib.analyze/1` JSON document instead of the table.
        #[arg(long)]
        json: bool,
        /// Site directory (analysis settings, sensor scale factors).
        #[arg(long, default_value = DEFAULT_SITE)]
        site: PathBuf,
    },
    /// Import data into the native recording format.
    #[command(subcommand)]
    Import(ImportCommand),
    /// Validate a site configuration and print a summary (all problems are reported at once).
    #[command(after_help = "Example:\n  metrovib check-site calibration/tianjin-line3")]
    CheckSite {
        /// Site directory or site.toml.
        #[arg(default_value = DEFAULT_SITE)]
        site: PathBuf,
    },
    /// Predict with the physics model of the reference paper.
    #[command(subcommand)]
    Predict(PredictCommand),
    /// Calibrate the site model on recorded passages (batch MAP fit; issue 6), or show the
    /// snapshot history.
    #[command(
        args_conflicts_with_subcommands = true,
        after_help = "Examples:\n  metrovib calibrate --site calibration/tianjin-line3 recordings/sim.mcap --json out/cal.json --report out/cal.html\n  \
                      metrovib calibrate history --site calibration/tianjin-line3 --svg out/history.svg"
    )]
    Calibrate(CalibrateArgs),
    /// Design search (row piles).
    #[command(subcommand)]
    Design(DesignCommand),
    /// The ground transfer cache (2.5D FE, issue 5).
    #[command(subcommand)]
    Transfer(TransferCommand),
    /// List the criteria catalogue (ids usable in site.toml).
    #[command(after_help = "Example:\n  metrovib criteria")]
    Criteria,
    /// Simulate a SYNTHETIC site recording with the full-chain model: train passages (fresh
    /// irregularity each, speed scatter, both tubes, timetable, optional roughness trend) at the
    /// site's sensors plus ambient background; the true parameters go into the file.
    Simulate(metrovib::app::simulate::cli::SimulateArgs),
    /// Run the monitoring daemon: replay (or live) sources, interval values, pass-by events,
    /// alerts, SQLite history, HTTP (/healthz, /metrics, /api/*, status page), systemd notify.
    #[command(
        after_help = "Examples:\n  metrovib serve                      # bundled default: replay of recordings/munich-bridge.mcap in real time, http://127.0.0.1:9464/\n  \
                            metrovib serve --speed 20\n  \
                            metrovib serve --config /etc/metrovib/metrovib.toml\n  \
                            metrovib serve --config test.toml --as-fast-as-possible --exit-at-end"
    )]
    Serve {
        /// The configuration file (TOML); default: the bundled one
        /// (calibration/tianjin-line3/serve.toml).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Replay pacing: N times real time (overrides the config).
        #[arg(long, conflicts_with = "as_fast_as_possible")]
        speed: Option<f64>,
        /// Replay as fast as the analysis goes (overrides the config).
        #[arg(long)]
        as_fast_as_possible: bool,
        /// Shut down (as on SIGTERM) once every replay source has ended.
        #[arg(long)]
        exit_at_end: bool,
    },
    /// Validate a `serve` configuration and print the effective configuration (defaults filled
    /// in). Every problem is reported at once with its key path.
    #[command(after_help = "Example:\n  metrovib check-config systemd/metrovib.toml.example")]
    CheckConfig {
        /// The configuration file.
        file: PathBuf,
    },
    /// Build the 2.5D ground mesh of the site (soil layers, twin tunnels, invert fill, PML)
    /// for an f_max, print its node/element/DOF counts and optionally draw it as SVG.
    #[command(
        after_help = "Example:\n  metrovib mesh --site calibration/tianjin-line3 --f-max 100 --svg out/mesh.svg"
    )]
    Mesh {
        /// Site directory.
        #[arg(long, default_value = DEFAULT_SITE)]
        site: PathBuf,
        /// Highest frequency the mesh resolves (8 nodes per shear wavelength), Hz.
        #[arg(long, default_value_t = 100.0)]
        f_max: f64,
        /// Force a uniform element size, m (an error if it cannot resolve f_max).
        #[arg(long)]
        element_size: Option<f64>,
        /// Write the mesh drawing here.
        #[arg(long)]
        svg: Option<PathBuf>,
    },
    /// Band structure of the site's pile lattice (or of a unit cell file): both polarisations,
    /// gaps, the pile-length rule, a band-diagram SVG and a `metrovib.bandgap/1` JSON document.
    #[command(after_help = "Examples:\n  metrovib bandgap --site calibration/tianjin-line3\n  \
                            metrovib bandgap --pile local-resonance --polarisation out-of-plane --svg out/bands.svg\n  \
                            metrovib bandgap --cell cell.toml --json out/bands.json")]
    Bandgap {
        /// Site directory (its `[model.piles]` and soil).
        #[arg(long, default_value = DEFAULT_SITE)]
        site: PathBuf,
        /// A unit-cell TOML file instead of the site's piles.
        #[arg(long)]
        cell: Option<PathBuf>,
        /// Which of the site's piles.
        #[arg(long, value_enum, default_value = "both")]
        pile: PileArg,
        #[arg(long, value_enum, default_value = "both")]
        polarisation: PolarisationArg,
        /// Material reading when (E, ν) and (Vs, Vp) are both given (default: the site's).
        #[arg(long, value_enum)]
        reading: Option<ReadingArg>,
        /// Points along Γ–X–M–Γ.
        #[arg(long, default_value_t = 40)]
        k_points: usize,
        /// Bands per k-point.
        #[arg(long, default_value_t = 10)]
        bands: usize,
        /// Elements around the pile (multiple of 4).
        #[arg(long, default_value_t = 12)]
        n_theta: usize,
        /// Radial element size, m.
        #[arg(long, default_value_t = 0.15)]
        radial_size: f64,
        #[arg(long)]
        json: Option<PathBuf>,
        /// Band diagram SVG (one file per pile: `-<pile>` is inserted before the extension
        /// when there are two).
        #[arg(long)]
        svg: Option<PathBuf>,
        /// Also the insertion loss of this many finite rows (2D supercell with PML);
        /// adds `insertion_loss[]` to the JSON and an `-<pile>-il` SVG.
        #[arg(long)]
        rows: Option<usize>,
        /// Frequency range of the insertion loss, Hz.
        #[arg(long, default_value = "2-20")]
        il_hz: String,
        /// Frequency step of the insertion loss, Hz.
        #[arg(long, default_value_t = 0.1)]
        il_step: f64,
        /// Angle of incidence from the row normal, degrees (out-of-plane only).
        #[arg(long, default_value_t = 0.0)]
        incidence_deg: f64,
        /// Hysteretic loss factor η of every material in the insertion-loss model.
        #[arg(long, default_value_t = 0.0)]
        loss_factor: f64,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum PileArg {
    LocalResonance,
    Pipe,
    Both,
}

#[derive(Clone, Copy, ValueEnum)]
enum PolarisationArg {
    OutOfPlane,
    InPlane,
    Both,
}

#[derive(Clone, Copy, ValueEnum)]
enum ReadingArg {
    ENu,
    Velocities,
}

#[derive(Subcommand)]
enum ImportCommand {
    /// Convert a DAQ CSV export (or a .zip holding one) to an MCAP recording of AccelBlock messages.
    #[command(
        after_help = "Examples:\n  metrovib import csv bridge.csv.zip --out recordings/bridge.mcap --site munich --sensor acc01\n  \
                            metrovib import csv daq.csv --out rec.mcap --rate 1024 --unit g --columns x=AX,y=AY,z=AZ"
    )]
    Csv {
        /// The CSV file (header row first; `.zip` archives with one CSV are read directly).
        file: PathBuf,
        /// Output MCAP file.
        #[arg(long)]
        out: PathBuf,
        /// Sample rate in Hz (required when there is no time column).
        #[arg(long)]
        rate: Option<f64>,
        /// Unit of the axis columns when the header does not say (`[g]`, `[m/s^2]`, `[mm/s^2]`).
        #[arg(long)]
        unit: Option<String>,
        /// Axis columns: `x=COL,y=COL,z=COL` (any subset) or `COL1,COL2,COL3` (x, y, z).
        /// Default: the columns whose name contains ACC.
        #[arg(long)]
        columns: Option<String>,
        /// Name of the time column (default: auto-detect).
        #[arg(long)]
        time_column: Option<String>,
        /// Ignore any time column and use --rate.
        #[arg(long)]
        no_time_column: bool,
        /// Site id used in the topic /vib/<site>/<sensor>/accel.
        #[arg(long, default_value = "import")]
        site: String,
        /// Sensor id used in the topic.
        #[arg(long, default_value = "acc1")]
        sensor: String,
        /// Chunk compression: zstd, lz4 or none.
        #[arg(long, default_value = "zstd")]
        compression: String,
    },
}

#[derive(Subcommand)]
enum DesignCommand {
    /// Local-resonance row piles whose out-of-plane band gap covers a target band (default:
    /// the FST natural frequency from the track model ± a margin): lumped prune, FE confirm,
    /// ranked by coverage then a cost proxy, with the paper's pile-length rule.
    #[command(
        after_help = "Examples:\n  metrovib design piles --site calibration/tianjin-line3 --target-hz 7-9\n  \
                            metrovib design piles --fst sfst --margin 0.1 --json out/design.json"
    )]
    Piles {
        #[arg(long, default_value = DEFAULT_SITE)]
        site: PathBuf,
        /// Target band LO-HI, Hz (default: the --fst natural frequency ± --margin).
        #[arg(long)]
        target_hz: Option<String>,
        /// FST variant for the default target.
        #[arg(long, default_value = "sfst")]
        fst: String,
        /// Relative margin around the natural frequency.
        #[arg(long, default_value_t = 0.1)]
        margin: f64,
        /// Lattice constant range MIN,MAX,STEP (m).
        #[arg(long, default_value = "1.0,2.5,0.25")]
        spacing: String,
        /// Pile (sleeve outer) diameter range MIN,MAX,STEP (m).
        #[arg(long, default_value = "0.6,1.4,0.1")]
        diameter: String,
        /// Sleeve thickness range MIN,MAX,STEP (m); MIN is the manufacturable minimum.
        #[arg(long, default_value = "0.05,0.25,0.025")]
        sleeve: String,
        /// Soil clearance: r2 ≤ a/2 − clearance (m).
        #[arg(long, default_value_t = 0.2)]
        clearance: f64,
        /// Rows (cost proxy); default: the site's.
        #[arg(long)]
        rows: Option<usize>,
        #[arg(long, value_enum)]
        reading: Option<ReadingArg>,
        /// Candidates printed.
        #[arg(long, default_value_t = 10)]
        top: usize,
        /// Minimum fraction of the target covered by the FE gap.
        #[arg(long, default_value_t = 0.8)]
        min_coverage: f64,
        /// Design points confirmed by the FE solve.
        #[arg(long, default_value_t = 40)]
        fe_candidates: usize,
        #[arg(long)]
        json: Option<PathBuf>,
    },
}

#[derive(clap::Args)]
struct CalibrateArgs {
    #[command(subcommand)]
    history: Option<CalibrateSub>,
    #[arg(long, default_value = DEFAULT_SITE)]
    site: PathBuf,
    /// MCAP recordings with pass-bys (and, optionally, a `/vib/<site>/trains` log).
    recordings: Vec<PathBuf>,
    /// Track variant the site runs on: ordinary, cfst, sfst.
    #[arg(long, default_value = "cfst")]
    variant: String,
    /// Irregularity correction: per wavelength band, or level + short-wave slope.
    #[arg(long, value_parser = ["bands", "parametric"], default_value = "bands")]
    roughness: String,
    /// With --roughness bands: wavelength nodes per octave (3: one-third-octave bands; 1:
    /// octave bands, for fewer passages).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=6))]
    nodes_per_octave: u32,
    /// Keep the soil loss factor at its nominal value.
    #[arg(long)]
    fixed_soil: bool,
    /// Keep the FST spring damping at its nominal value.
    #[arg(long)]
    fixed_fst: bool,
    /// Also estimate the fastener damping.
    #[arg(long)]
    free_fastener: bool,
    /// Initial per-band scatter, dB (re-estimated from the residuals).
    #[arg(long, default_value_t = 3.0)]
    sigma: f64,
    /// Per-passage offset prior σ, dB.
    #[arg(long, default_value_t = 1.5)]
    sigma_offset: f64,
    /// How the background before each pass-by enters: `model` (added to the prediction; every
    /// resolved band is used) or `subtract` (bands --margin above it, background-subtracted;
    /// biased high near the background).
    #[arg(long, value_enum, default_value = "model")]
    background: metrovib::app::calibrate::ingest::BackgroundMode,
    /// With --background subtract: a band is used when this far above the background, dB.
    #[arg(long, default_value_t = 6.0)]
    margin: f64,
    #[arg(long)]
    band_lo: Option<f64>,
    #[arg(long)]
    band_hi: Option<f64>,
    /// Do not write a snapshot.
    #[arg(long)]
    no_snapshot: bool,
    /// Irregularity realisations averaged in the forward tables (their cost grows with it; a
    /// table cached under the site's calibration-cache/ is reused).
    #[arg(long, default_value_t = metrovib::app::calibrate::tables::DEFAULT_ENSEMBLE_SEEDS)]
    ensemble_seeds: usize,
    /// Excitation lines per 1/3-octave band of the forward tables' passages (1: the historical
    /// tables; match the recordings' `simulate --lines-per-band` to average over the band the
    /// same way).
    #[arg(long, default_value_t = 1)]
    table_lines_per_band: usize,
    /// Fail (naming the file) instead of building forward tables that are not cached.
    #[arg(long)]
    cached_tables_only: bool,
    #[arg(long)]
    json: Option<PathBuf>,
    #[arg(long)]
    report: Option<PathBuf>,
}

#[derive(Subcommand)]
enum CalibrateSub {
    /// Print the parameter history of the site's snapshots; optionally plot it.
    History {
        #[arg(long, default_value = DEFAULT_SITE)]
        site: PathBuf,
        /// Write the SVG plot here.
        #[arg(long)]
        svg: Option<PathBuf>,
    },
}

#[derive(Subcommand)]
enum TransferCommand {
    /// Build (or check) the site's ground transfer cache under <site>/transfer/.
    #[command(
        after_help = "Examples:\n  metrovib transfer build --site calibration/tianjin-line3 --band-hi 50\n  \
                            metrovib transfer build --band-lo 1 --band-hi 100 --n-omega 2 --force"
    )]
    Build {
        #[arg(long, default_value = DEFAULT_SITE)]
        site: PathBuf,
        /// Lowest band, nominal Hz.
        #[arg(long, default_value_t = 1.0)]
        band_lo: f64,
        /// Highest band, nominal Hz.
        #[arg(long, default_value_t = 100.0)]
        band_hi: f64,
        /// Solve frequencies per band.
        #[arg(long, default_value_t = 2)]
        n_omega: usize,
        /// Mesh f_max = this × band upper edge (1.25 = converged, 1.0 = band-edge meshes).
        #[arg(long, default_value_t = metrovib::model::ground::CONVERGED_MESH_FACTOR)]
        mesh_factor: f64,
        /// Extra k_y bisection levels below the base step.
        #[arg(long, default_value_t = 1)]
        refine_levels: usize,
        /// Rebuild even if a valid cache exists.
        #[arg(long)]
        force: bool,
    },
}

#[derive(Subcommand)]
enum PredictCommand {
    /// Train–floating-slab-track model: FST natural frequency, receptances, wheel–rail forces,
    /// support-force time histories and 1/3-octave levels, insertion loss of CFST and SFST.
    #[command(
        after_help = "Examples:\n  metrovib predict track --track cfst --json out/track.json --report out/track.html\n  \
                            metrovib predict track --track sfst --speed 20 --lines-per-band 2 --receptance-freqs 10,50,100"
    )]
    Track {
        #[arg(long, default_value = DEFAULT_SITE)]
        site: PathBuf,
        /// ordinary, cfst or sfst (the three are always computed for the insertion loss; this
        /// one is shown in detail).
        #[arg(long, value_enum, default_value = "cfst")]
        track: TrackArg,
        /// Train speed, m/s (default: the site's, 54 km/h).
        #[arg(long)]
        speed: Option<f64>,
        /// Excitation lines per 1/3-octave band (cost grows linearly).
        #[arg(long, default_value_t = 1)]
        lines_per_band: usize,
        /// Lowest band, nominal Hz.
        #[arg(long, default_value_t = 1.0)]
        band_lo: f64,
        /// Highest band, nominal Hz.
        #[arg(long, default_value_t = 100.0)]
        band_hi: f64,
        /// Half length of the support window around the receiver, m.
        #[arg(long, default_value_t = 50.0)]
        window_half_length: f64,
        /// Frequencies (Hz) of the reported point and moving receptances.
        #[arg(long, value_delimiter = ',', default_value = "10,31.5,63")]
        receptance_freqs: Vec<f64>,
        #[arg(long)]
        json: Option<PathBuf>,
        #[arg(long)]
        report: Option<PathBuf>,
    },
    /// Full chain: train–track passage → support forces → 2.5D ground transfer (cached under
    /// <site>/transfer/) → surface receiver: 1/3-octave levels, VC class, insertion loss.
    #[command(
        after_help = "Examples:\n  metrovib predict ground --site calibration/tianjin-line3 --scenarios ordinary,cfst,sfst --report out/ground.html\n  \
                            metrovib predict ground --band-hi 50 --scenarios ordinary,sfst,sfst+piles,sfst+hollow-piles --report out/piles.html\n  \
                            metrovib predict ground --band-hi 50 --snapshot latest --scenarios ordinary,sfst --report out/calibrated.html\n  \
                            metrovib predict ground --scenarios cfst --receiver 20 --json out/ground.json"
    )]
    Ground {
        #[arg(long, default_value = DEFAULT_SITE)]
        site: PathBuf,
        /// Comma-separated: ordinary, cfst, sfst, each optionally with +piles (local-resonance
        /// row piles of the site's [model.piles]) or +hollow-piles (hollow pipe piles).
        #[arg(long, value_delimiter = ',', default_value = "ordinary,cfst,sfst", value_parser = parse_scenario)]
        scenarios: Vec<metrovib::app::predict_ground::barrier::Scenario>,
        /// Receiver lateral distance from the line centreline, m (a table receiver).
        #[arg(long, default_value_t = 36.0)]
        receiver: f64,
        /// Tube the train runs in: 0 = near side (towards the receivers), 1 = far side.
        #[arg(long, default_value_t = 0)]
        tube: usize,
        /// Train speed, m/s (default: the site's).
        #[arg(long)]
        speed: Option<f64>,
        /// Excitation lines per 1/3-octave band.
        #[arg(long, default_value_t = 2)]
        lines_per_band: usize,
        /// Track solver of the passages: `reduced` (one β sweep per excitation line, ≈ 10×
        /// faster, band levels within 0.03 dB of the reference) or `full` (the reference).
        #[arg(long, value_enum, default_value = "reduced")]
        solver: metrovib::app::solver_choice::SolverChoice,
        /// Band range of the passage and of the transfer table, nominal Hz.
        #[arg(long, default_value_t = 1.0)]
        band_lo: f64,
        #[arg(long, default_value_t = 100.0)]
        band_hi: f64,
        /// Transfer table: solve frequencies per band, mesh factor.
        #[arg(long, default_value_t = 2)]
        n_omega: usize,
        #[arg(long, default_value_t = metrovib::model::ground::CONVERGED_MESH_FACTOR)]
        mesh_factor: f64,
        /// Transfer table band range, when it differs from the passage's (e.g. a 1–100 Hz
        /// table serving a 1–50 Hz passage).
        #[arg(long)]
        table_band_hi: Option<f64>,
        /// Build the transfer table if it is missing or stale (otherwise refuse).
        #[arg(long)]
        build: bool,
        /// Pile scenarios: frequencies per solve-frequency sub-band of the barrier's |T|² mean.
        #[arg(long, default_value_t = 6)]
        barrier_sub_frequencies: usize,
        /// Pile scenarios: what waves beyond the tabulated angles (sin θ > 0.95) get.
        #[arg(long, value_enum, default_value = "clamp")]
        barrier_beyond_cone: BeyondArg,
        /// Pile scenarios: hysteretic loss factor of the 2D barrier model (default: 2ζ of the
        /// lattice's matrix soil layer).
        #[arg(long)]
        barrier_loss_factor: Option<f64>,
        /// Pile scenarios: let the Rayleigh-wave energy below the pile tips pass unattenuated
        /// (otherwise it is only reported).
        #[arg(long)]
        barrier_depth_leak: bool,
        /// Pile scenarios: skip the band diagrams of the report.
        #[arg(long)]
        no_band_diagram: bool,
        /// Use a calibration snapshot's θ: `latest` (the newest under <site>/snapshots/) or a
        /// snapshot file.
        #[arg(long)]
        snapshot: Option<String>,
        #[arg(long)]
        json: Option<PathBuf>,
        #[arg(long)]
        report: Option<PathBuf>,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum BeyondArg {
    Clamp,
    Transparent,
}

fn parse_scenario(s: &str) -> Result<metrovib::app::predict_ground::barrier::Scenario, String> {
    metrovib::app::predict_ground::barrier::Scenario::parse(s).map_err(|e| e.to_string())
}

#[derive(Clone, Copy, ValueEnum)]
enum TrackArg {
    Ordinary,
    Cfst,
    Sfst,
}

#[derive(Clone, Copy, ValueEnum)]
enum AxisArg {
    X,
    Y,
    Z,
}

#[derive(Clone, Copy, ValueEnum)]
enum MethodArg {
    Fft,
    FilterBank,
    Hybrid,
}

fn write_file(path: &Path, contents: &str) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    std::fs::write(path, contents).with_context(|| format!("writing {}", path.display()))
}

fn stdout_write(s: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(s.as_bytes())?;
    out.flush()?;
    Ok(())
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Replay { file, site, json, report, axis, no_progress } => {
            let axis = axis.map(|a| match a {
                AxisArg::X => Axis::X,
                AxisArg::Y => Axis::Y,
                AxisArg::Z => Axis::Z,
            });
            let out =
                replay::run(&replay::ReplayOptions { file, site, axis, progress: !no_progress })?;
            stdout_write(&table::replay_table(&out.doc))?;
            if let Some(p) = json {
                write_file(&p, &serde_json::to_string_pretty(&out.doc)?)?;
                eprintln!("wrote {}", p.display());
            }
            if let Some(p) = report {
                write_file(&p, &html::render(&out.doc, &out.figures)?)?;
                eprintln!("wrote {}", p.display());
            }
        }
        Command::Analyze { file, topic, window, method, json, site } => {
            let method = method.map(|m| match m {
                MethodArg::Fft => AnalysisMethod::Fft,
                MethodArg::FilterBank => AnalysisMethod::FilterBank,
                MethodArg::Hybrid => AnalysisMethod::Hybrid,
            });
            let doc = analyze::run(&analyze::AnalyzeOptions {
                file,
                site,
                topic,
                window_s: window,
                method,
                progress: !json,
            })?;
            if json {
                stdout_write(&(serde_json::to_string_pretty(&doc)? + "\n"))?;
            } else {
                stdout_write(&table::analyze_table(&doc))?;
            }
        }
        Command::Import(ImportCommand::Csv {
            file,
            out,
            rate,
            unit,
            columns,
            time_column,
            no_time_column,
            site,
            sensor,
            compression,
        }) => {
            let mut o = CsvImportOptions::new(&file, &out, &site, &sensor);
            o.rate_hz = rate;
            o.unit = match unit {
                Some(u) => Some(
                    AccelUnit::parse(&u)
                        .with_context(|| format!("--unit {u:?}: expected g, m/s^2 or mm/s^2"))?,
                ),
                None => None,
            };
            if let Some(c) = columns {
                o.set_columns(&c).map_err(anyhow::Error::msg)?;
            }
            o.time_column = time_column;
            o.ignore_time_column = no_time_column;
            o.writer.compression = CompressionChoice::parse(&compression).with_context(|| {
                format!("--compression {compression:?}: expected zstd, lz4 or none")
            })?;
            let s = import_csv(&o)?;
            let axes: Vec<String> = s.axes.iter().map(|a| format!("{a:?}")).collect();
            stdout_write(&format!(
                "imported {} rows at {:.4} Hz ({}) from {} into {} as {}: {} blocks, {:.1} s\n  axes: {}\n",
                s.rows,
                s.rate_hz,
                s.rate_source,
                s.input,
                s.output,
                s.topic,
                s.blocks,
                s.duration_s,
                axes.join("; ")
            ))?;
            for n in &s.notes {
                eprintln!("note: {n}");
            }
        }
        Command::CheckSite { site } => {
            let s = Site::load(&site)?;
            let mut txt = format!(
                "site {} ({}) from {}: valid\n  analysis: {:?}, window {} s, bands {}–{} Hz, VLz {}\n  sensors:\n",
                s.id,
                s.name,
                s.file.display(),
                s.analysis.method,
                s.analysis.window_s,
                s.analysis.band_lo_hz,
                s.analysis.band_hi_hz,
                s.analysis.vlz_weighting.name()
            );
            for sen in &s.sensors {
                let c: Vec<&str> =
                    sen.profile.criteria.iter().map(|c| c.criterion_id.as_str()).collect();
                txt += &format!(
                    "    {} {} at {:?} m: {}\n",
                    sen.id,
                    sen.topic,
                    sen.position_m,
                    c.join(", ")
                );
            }
            for w in &s.warnings {
                txt += &format!("  warning: {}: {}\n", w.path, w.message);
            }
            stdout_write(&txt)?;
        }
        Command::Transfer(TransferCommand::Build {
            site,
            band_lo,
            band_hi,
            n_omega,
            mesh_factor,
            refine_levels,
            force,
        }) => {
            use metrovib::app::transfer_cache;
            let s = metrovib::config::Site::load(&site)
                .with_context(|| format!("loading site {}", site.display()))?;
            let mut spec = metrovib::model::chain::TableSpec::new(band_lo, band_hi);
            spec.n_omega = n_omega;
            spec.mesh_factor = mesh_factor;
            spec.rules.refine_levels = refine_levels;
            let dir = transfer_cache::site_dir(&site);
            let t = if force {
                transfer_cache::build_and_write(&dir, &s, &spec, true)?
            } else {
                transfer_cache::load_or_build(&dir, &s, &spec, true)?
            };
            stdout_write(&format!(
                "transfer table {}: {} bands, {} pairs, hash {}\n",
                transfer_cache::cache_path(&dir, &spec).display(),
                t.bands.len(),
                t.n_pairs(),
                t.input_hash()
            ))?;
        }
        Command::Predict(PredictCommand::Ground {
            site,
            scenarios,
            receiver,
            tube,
            speed,
            lines_per_band,
            solver,
            band_lo,
            band_hi,
            n_omega,
            mesh_factor,
            table_band_hi,
            build,
            barrier_sub_frequencies,
            barrier_beyond_cone,
            barrier_loss_factor,
            barrier_depth_leak,
            no_band_diagram,
            snapshot,
            json,
            report,
        }) => {
            use metrovib::app::predict_ground;
            let mut spec =
                metrovib::model::chain::TableSpec::new(band_lo, table_band_hi.unwrap_or(band_hi));
            spec.n_omega = n_omega;
            spec.mesh_factor = mesh_factor;
            let opts = predict_ground::GroundPredictOptions {
                site,
                scenarios,
                receiver_x_m: receiver,
                tube,
                passage: PassageOptions {
                    speed_m_s: speed,
                    band_lo_hz: band_lo,
                    band_hi_hz: band_hi,
                    lines_per_band,
                    solver: solver.solver(),
                    ..PassageOptions::default()
                },
                spec,
                build,
                barrier: predict_ground::barrier::BarrierSettings {
                    sub_frequencies: barrier_sub_frequencies,
                    beyond_cone: match barrier_beyond_cone {
                        BeyondArg::Clamp => metrovib::model::chain::barrier::BeyondCone::Clamp,
                        BeyondArg::Transparent => {
                            metrovib::model::chain::barrier::BeyondCone::Transparent
                        }
                    },
                    loss_factor: barrier_loss_factor,
                    depth_leak: barrier_depth_leak,
                    band_diagram: !no_band_diagram,
                },
                snapshot: snapshot.as_deref().map(predict_ground::snapshot::SnapshotChoice::parse),
            };
            let (doc, html) = predict_ground::run(&opts)?;
            stdout_write(&predict_ground::summary(&doc))?;
            if let Some(p) = json {
                write_file(&p, &serde_json::to_string_pretty(&doc)?)?;
                eprintln!("wrote {}", p.display());
            }
            if let Some(p) = report {
                write_file(&p, &html)?;
                eprintln!("wrote {}", p.display());
            }
        }
        Command::Predict(PredictCommand::Track {
            site,
            track,
            speed,
            lines_per_band,
            band_lo,
            band_hi,
            window_half_length,
            receptance_freqs,
            json,
            report,
        }) => {
            let track = match track {
                TrackArg::Ordinary => TrackVariant::Ordinary,
                TrackArg::Cfst => TrackVariant::Fst("cfst"),
                TrackArg::Sfst => TrackVariant::Fst("sfst"),
            };
            let passage = PassageOptions {
                speed_m_s: speed,
                band_lo_hz: band_lo,
                band_hi_hz: band_hi,
                lines_per_band,
                window_half_length_m: window_half_length,
                ..PassageOptions::default()
            };
            let (doc, html) = predict::run(&predict::PredictOptions {
                site,
                track,
                passage,
                receptance_freqs_hz: receptance_freqs,
            })?;
            let mut txt = format!(
                "track {} at {:.2} m/s: natural frequency {}\n  band (Hz)  total force ordinary/cfst/sfst (dB re 1 N)  IL cfst  IL sfst\n",
                doc.track,
                doc.speed_m_s,
                doc.natural_frequency_hz.map_or("-".to_string(), |f| format!("{f:.2} Hz"))
            );
            for (i, il) in doc.insertion_loss_bands.iter().enumerate() {
                let l = |k: usize| doc.variants[k].total_force_bands[i].level_db;
                txt += &format!(
                    "  {:>8} {:>8.1} {:>8.1} {:>8.1} {:>8.1} {:>8.1}\n",
                    il.nominal_hz,
                    l(0),
                    l(1),
                    l(2),
                    il.cfst_db,
                    il.sfst_db
                );
            }
            stdout_write(&txt)?;
            if let Some(p) = json {
                write_file(&p, &serde_json::to_string_pretty(&doc)?)?;
                eprintln!("wrote {}", p.display());
            }
            if let Some(p) = report {
                write_file(&p, &html)?;
                eprintln!("wrote {}", p.display());
            }
        }
        Command::Serve { config, speed, as_fast_as_possible, exit_at_end } => {
            let pacing = match (speed, as_fast_as_possible) {
                (_, true) => Some(Pacing::Fast),
                (Some(s), false) if s.is_finite() && s > 0.0 => Some(Pacing::Realtime { speed: s }),
                (Some(s), false) => anyhow::bail!("--speed {s}: must be a positive number"),
                (None, false) => None,
            };
            serve::run(serve::ServeOptions { config, pacing, exit_at_end })?;
        }
        Command::Calibrate(a) => match a.history {
            Some(CalibrateSub::History { site, svg }) => {
                let site = metrovib::config::Site::load(&site)?;
                let (table, plot) = metrovib::app::calibrate::snapshots::history(&site.dir)?;
                stdout_write(&table)?;
                if let Some(p) = svg {
                    write_file(&p, &plot)?;
                    eprintln!("wrote {}", p.display());
                }
            }
            None => {
                use metrovib::app::calibrate::{self as cal, CalibrateOptions, RoughnessChoice};
                if a.recordings.is_empty() {
                    anyhow::bail!(
                        "calibrate: give one or more recordings (or `calibrate history`)"
                    );
                }
                let site = metrovib::config::Site::load(&a.site)?;
                let transfer = cal::load_transfer(&site)?;
                let o = CalibrateOptions {
                    site: a.site,
                    recordings: a.recordings,
                    variant: a.variant,
                    roughness: if a.roughness == "parametric" {
                        RoughnessChoice::Parametric
                    } else {
                        RoughnessChoice::Bands { per_octave: a.nodes_per_octave }
                    },
                    free_eta: !a.fixed_soil,
                    free_fst: !a.fixed_fst,
                    free_fastener: a.free_fastener,
                    sigma_db: a.sigma,
                    sigma_offset_db: a.sigma_offset,
                    background: a.background,
                    margin_db: a.margin,
                    band_lo_hz: a.band_lo,
                    band_hi_hz: a.band_hi,
                    write_snapshot: !a.no_snapshot,
                    progress: true,
                    ensemble_seeds: a.ensemble_seeds,
                    table_lines_per_band: a.table_lines_per_band,
                    cached_tables_only: a.cached_tables_only,
                };
                let out = cal::run(&o, site, transfer)?;
                stdout_write(&cal::summary(&out.doc))?;
                if let Some(p) = a.json {
                    write_file(&p, &serde_json::to_string_pretty(&out.doc)?)?;
                    eprintln!("wrote {}", p.display());
                }
                if let Some(p) = a.report {
                    write_file(&p, &cal::render_report(&out)?)?;
                    eprintln!("wrote {}", p.display());
                }
            }
        },
        Command::CheckConfig { file } => {
            let effective = serve::check_config(&file)?;
            stdout_write(&format!(
                "# {}: valid; effective configuration:\n{effective}",
                file.display()
            ))?;
        }
        Command::Mesh { site, f_max, element_size, svg } => {
            use metrovib::app::mesh::{run, MeshRun};
            let out = run(&MeshRun { site, f_max_hz: f_max, element_size_m: element_size })?;
            stdout_write(&out.summary)?;
            if let Some(p) = svg {
                write_file(&p, &out.svg)?;
            }
        }
        Command::Bandgap {
            site,
            cell,
            pile,
            polarisation,
            reading,
            k_points,
            bands,
            n_theta,
            radial_size,
            json,
            svg,
            rows,
            il_hz,
            il_step,
            incidence_deg,
            loss_factor,
        } => {
            use metrovib::app::bandgap::{
                frequency_grid, parse_hz_range, run, BandgapRun, BarrierRun, CellSource,
            };
            use metrovib::model::bandgap::barrier::BarrierOptions;
            use metrovib::model::bandgap::from_config::PileKind;
            use metrovib::model::bandgap::{BandOptions, MeshOptions, Polarisation};
            let source = match cell {
                Some(f) => CellSource::File(f),
                None => CellSource::Site {
                    site,
                    piles: match pile {
                        PileArg::LocalResonance => vec![PileKind::LocalResonance],
                        PileArg::Pipe => vec![PileKind::Pipe],
                        PileArg::Both => vec![PileKind::LocalResonance, PileKind::Pipe],
                    },
                },
            };
            let polarisations = match polarisation {
                PolarisationArg::OutOfPlane => vec![Polarisation::OutOfPlane],
                PolarisationArg::InPlane => vec![Polarisation::InPlane],
                PolarisationArg::Both => vec![Polarisation::OutOfPlane, Polarisation::InPlane],
            };
            let reading = reading.map(|r| match r {
                ReadingArg::ENu => metrovib::config::piles::MaterialReading::ENu,
                ReadingArg::Velocities => metrovib::config::piles::MaterialReading::Velocities,
            });
            let options = BandOptions {
                mesh: MeshOptions { n_theta, radial_size_m: radial_size },
                n_path: k_points,
                n_bands: bands,
                ..BandOptions::default()
            };
            let barrier = match rows {
                Some(rows) => {
                    let (lo, hi) = parse_hz_range(&il_hz)?;
                    Some(BarrierRun {
                        rows,
                        frequencies_hz: frequency_grid(lo, hi, il_step)?,
                        options: BarrierOptions {
                            mesh: options.mesh,
                            incidence_deg,
                            loss_factor,
                            ..BarrierOptions::default()
                        },
                    })
                }
                None => None,
            };
            let out = run(&BandgapRun { source, polarisations, reading, options, barrier })?;
            stdout_write(&out.summary)?;
            if let Some(p) = json {
                write_file(&p, &serde_json::to_string_pretty(&out.json)?)?;
            }
            if let Some(p) = svg {
                let many = out.svgs.len() > 1;
                for (name, text) in &out.svgs {
                    let path = if many {
                        let stem = p
                            .file_stem()
                            .map(|s| s.to_string_lossy().into_owned())
                            .unwrap_or_default();
                        let ext = p
                            .extension()
                            .map(|e| e.to_string_lossy().into_owned())
                            .unwrap_or_else(|| "svg".into());
                        p.with_file_name(format!("{stem}-{name}.{ext}"))
                    } else {
                        p.clone()
                    };
                    write_file(&path, text)?;
                }
            }
        }
        Command::Design(DesignCommand::Piles {
            site,
            target_hz,
            fst,
            margin,
            spacing,
            diameter,
            sleeve,
            clearance,
            rows,
            reading,
            top,
            min_coverage,
            fe_candidates,
            json,
        }) => {
            use metrovib::app::bandgap::parse_hz_range;
            use metrovib::app::design::{run, DesignRun};
            let triple = |s: &str, what: &str| -> Result<(f64, f64, f64)> {
                let v: Vec<f64> = s
                    .split(',')
                    .map(|x| x.trim().parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|e| anyhow::anyhow!("--{what} {s:?}: {e}"))?;
                match v.as_slice() {
                    [a, b, c] => Ok((*a, *b, *c)),
                    _ => anyhow::bail!("--{what} {s:?}: expected MIN,MAX,STEP"),
                }
            };
            let out = run(&DesignRun {
                site,
                target_hz: target_hz.as_deref().map(parse_hz_range).transpose()?,
                fst,
                margin,
                spacing_m: triple(&spacing, "spacing")?,
                diameter_m: triple(&diameter, "diameter")?,
                sleeve_m: triple(&sleeve, "sleeve")?,
                clearance_m: clearance,
                rows,
                reading: reading.map(|r| match r {
                    ReadingArg::ENu => metrovib::config::piles::MaterialReading::ENu,
                    ReadingArg::Velocities => metrovib::config::piles::MaterialReading::Velocities,
                }),
                top,
                min_coverage,
                fe_candidates,
            })?;
            stdout_write(&out.summary)?;
            if let Some(p) = json {
                write_file(&p, &serde_json::to_string_pretty(&out.json)?)?;
            }
        }
        Command::Simulate(args) => {
            let (o, cache_band) = args.to_options()?;
            let out = metrovib::app::simulate::run(&o, cache_band)?;
            stdout_write(&out.summary)?;
        }
        Command::Criteria => {
            let mut txt = String::new();
            for c in metrovib::criteria::catalog() {
                txt += &format!(
                    "{:<36} {}{}\n",
                    c.id,
                    c.title,
                    if c.withdrawn { " [withdrawn]" } else { "" }
                );
            }
            stdout_write(&txt)?;
        }
    }
    Ok(())
}

fn main() {
    let json_logs = std::env::var_os("JOURNAL_STREAM").is_some();
    let _ = tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn")),
        )
        .with_ansi(!json_logs && std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .with_writer(std::io::stderr)
        .try_init();
    let cli = Cli::parse();
    if let Err(e) = run(cli) {
        // A closed pipe (metrovib … | head) is not an error.
        if e.chain().any(|c| {
            c.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
        }) {
            std::process::exit(0);
        }
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
