//! The `metrovib` binary: the subcommand list (each subcommand's arguments and run live in
//! `app::cli`), logging setup, and the mapping of outcomes to exit codes (0 success, 1 error,
//! 2 usage; a closed output pipe is a success). The only other place besides `app` where
//! `anyhow` is used.

use clap::{Parser, Subcommand};
use metrovib::app::cli;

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
    Replay(cli::replay::ReplayArgs),
    /// Print whole-record 1/3-octave band levels per channel and axis (table or JSON).
    #[command(after_help = "Examples:\n  metrovib analyze recordings/munich-bridge.mcap\n  \
                            metrovib analyze rec.mcap --topic /vib/site/acc1/accel --window 16 --json")]
    Analyze(cli::analyze::AnalyzeArgs),
    /// Import data into the native recording format.
    #[command(subcommand)]
    Import(ImportCommand),
    /// Validate a site configuration and print a summary (all problems are reported at once).
    #[command(after_help = "Example:\n  metrovib check-site calibration/tianjin-line3")]
    CheckSite(cli::site::CheckSiteArgs),
    /// Predict with the physics model of the reference paper.
    #[command(subcommand)]
    Predict(PredictCommand),
    /// Calibrate the site model on recorded passages (batch MAP fit), or show the
    /// snapshot history.
    #[command(
        args_conflicts_with_subcommands = true,
        after_help = "Examples:\n  metrovib calibrate --site calibration/tianjin-line3 recordings/sim.mcap --json out/cal.json --report out/cal.html\n  \
                      metrovib calibrate history --site calibration/tianjin-line3 --svg out/history.svg"
    )]
    Calibrate(cli::calibrate::CalibrateArgs),
    /// Design search (row piles).
    #[command(subcommand)]
    Design(DesignCommand),
    /// The ground transfer cache (2.5D FE).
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
        after_help = "Examples:\n  metrovib serve                      # bundled default: replay of recordings/tianjin-line3-synthetic.mcap in real time, http://127.0.0.1:9464/\n  \
                            metrovib serve --speed 20\n  \
                            metrovib serve --config /etc/metrovib/metrovib.toml\n  \
                            metrovib serve --config test.toml --as-fast-as-possible --exit-at-end"
    )]
    Serve(cli::serve::ServeArgs),
    /// Validate a `serve` configuration and print the effective configuration (defaults filled
    /// in). Every problem is reported at once with its key path.
    #[command(after_help = "Example:\n  metrovib check-config systemd/metrovib.toml.example")]
    CheckConfig(cli::serve::CheckConfigArgs),
    /// Build the 2.5D ground mesh of the site (soil layers, twin tunnels, invert fill, PML)
    /// for an f_max, print its node/element/DOF counts and optionally draw it as SVG.
    #[command(
        after_help = "Example:\n  metrovib mesh --site calibration/tianjin-line3 --f-max 100 --svg out/mesh.svg"
    )]
    Mesh(cli::mesh::MeshArgs),
    /// Band structure of the site's pile lattice (or of a unit cell file): both polarisations,
    /// gaps, the pile-length rule, a band-diagram SVG and a `metrovib.bandgap/1` JSON document.
    #[command(after_help = "Examples:\n  metrovib bandgap --site calibration/tianjin-line3\n  \
                            metrovib bandgap --pile local-resonance --polarisation out-of-plane --svg out/bands.svg\n  \
                            metrovib bandgap --cell cell.toml --json out/bands.json")]
    Bandgap(cli::bandgap::BandgapArgs),
}

#[derive(Subcommand)]
enum ImportCommand {
    /// Convert a DAQ CSV export (or a .zip holding one) to an MCAP recording of AccelBlock messages.
    #[command(
        after_help = "Examples:\n  metrovib import csv bridge.csv.zip --out recordings/bridge.mcap --site munich --sensor acc01\n  \
                            metrovib import csv daq.csv --out rec.mcap --rate 1024 --unit g --columns x=AX,y=AY,z=AZ"
    )]
    Csv(cli::import::CsvArgs),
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
    Piles(cli::design::PilesArgs),
}

#[derive(Subcommand)]
enum TransferCommand {
    /// Build (or check) the site's ground transfer cache under <site>/transfer/.
    #[command(
        after_help = "Examples:\n  metrovib transfer build --site calibration/tianjin-line3 --band-hi 50\n  \
                            metrovib transfer build --band-lo 1 --band-hi 100 --n-omega 2 --force"
    )]
    Build(cli::transfer::BuildArgs),
}

#[derive(Subcommand)]
enum PredictCommand {
    /// Train–floating-slab-track model: FST natural frequency, receptances, wheel–rail forces,
    /// support-force time histories and 1/3-octave levels, insertion loss of CFST and SFST.
    #[command(
        after_help = "Examples:\n  metrovib predict track --track cfst --json out/track.json --report out/track.html\n  \
                            metrovib predict track --track sfst --speed 20 --lines-per-band 2 --receptance-freqs 10,50,100"
    )]
    Track(cli::predict::TrackArgs),
    /// Full chain: train–track passage → support forces → 2.5D ground transfer (cached under
    /// <site>/transfer/) → surface receiver: 1/3-octave levels, VC class, insertion loss.
    #[command(
        after_help = "Examples:\n  metrovib predict ground --site calibration/tianjin-line3 --scenarios ordinary,cfst,sfst --report out/ground.html\n  \
                            metrovib predict ground --band-hi 50 --scenarios ordinary,sfst,sfst+piles,sfst+hollow-piles --report out/piles.html\n  \
                            metrovib predict ground --band-hi 50 --snapshot latest --scenarios ordinary,sfst --report out/calibrated.html\n  \
                            metrovib predict ground --scenarios cfst --receiver 20 --json out/ground.json"
    )]
    Ground(cli::predict::GroundArgs),
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Replay(a) => cli::replay::run(a),
        Command::Analyze(a) => cli::analyze::run(a),
        Command::Import(ImportCommand::Csv(a)) => cli::import::run_csv(a),
        Command::CheckSite(a) => cli::site::run(a),
        Command::Predict(PredictCommand::Track(a)) => cli::predict::run_track(a),
        Command::Predict(PredictCommand::Ground(a)) => cli::predict::run_ground(a),
        Command::Calibrate(a) => cli::calibrate::run(a),
        Command::Design(DesignCommand::Piles(a)) => cli::design::run_piles(a),
        Command::Transfer(TransferCommand::Build(a)) => cli::transfer::run_build(a),
        Command::Criteria => cli::criteria::run(),
        Command::Simulate(a) => {
            let (o, cache_band) = a.to_options()?;
            let out = metrovib::app::simulate::run(&o, cache_band)?;
            cli::output::stdout_write(&out.summary)
        }
        Command::Serve(a) => cli::serve::run(a),
        Command::CheckConfig(a) => cli::serve::check_config(a),
        Command::Mesh(a) => cli::mesh::run(a),
        Command::Bandgap(a) => cli::bandgap::run(a),
    }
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
