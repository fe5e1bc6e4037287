//! The application: wiring only. Command modules read files and sockets, call the library
//! (`monitor`, `model`, `calibrate`, `dsp`, …) and write what it returns; the daemon's tasks,
//! channels, tokens and threads live in `serve`. `anyhow` is allowed here (it is the edge).
//!
//! - `cli`: one module per subcommand: clap arguments → options → run → outputs.
//! - Command modules (one per subcommand or family; none imports another): `analyze`,
//!   `replay`, `predict` (`predict track`), `predict_ground`, `calibrate`, `simulate`,
//!   `bandgap`, `design`, `mesh`, `serve` (the daemon).
//! - Shared modules that several commands use (IO and wiring, not commands):
//!   `calibration_model` (the calibration's forward model of a site: transfer, tables, their
//!   cache, snapshot files), `transfer_cache` (the ground transfer tables on disk, also
//!   `transfer build`), `read` (recordings with a progress bar), `solver_choice` (the track
//!   solver option).
//!
//! What two commands share and does no IO belongs in the library (`monitor` for the
//! monitoring, `report` for renderings, `doc` for documents), not here.

pub mod analyze;
pub mod bandgap;
pub mod calibrate;
pub mod calibration_model;
pub mod cli;
pub mod design;
pub mod mesh;
pub mod predict;
pub mod predict_ground;
pub mod read;
pub mod replay;
pub mod serve;
pub mod simulate;
pub mod site_path;
pub mod solver_choice;
pub mod transfer_cache;
