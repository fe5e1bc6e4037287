//! Application wiring for the CLI subcommands: `replay`, `analyze`, `import csv` and
//! `check-site`, `simulate`. This is the only library code that may use `anyhow` (it is the app layer) and
//! that composes `source`, `dsp`, `detect`, `criteria`, `config` and `report`.

pub mod analyze;
pub mod bandgap;
pub mod calibrate;
pub mod combine;
pub mod convert;
pub mod design;
pub mod mesh;
pub mod predict;
pub mod predict_ground;
pub mod read;
pub mod replay;
pub mod segments;
pub mod serve;
pub mod simulate;
pub mod solver_choice;
pub mod transfer_cache;
