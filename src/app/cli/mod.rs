//! The command line, one module per subcommand: its clap arguments (`…Args`), their mapping to
//! the command's options, and the run that prints or writes the command's outputs. `main.rs`
//! holds only the subcommand list and the exit codes. Each module here calls its own command
//! module of `app` (and shared ones); none calls another subcommand.

// The `///` comments of the clap arguments are the `--help` texts, written for a terminal
// (`<site>`, `[[sensors]]` as a user types them), so rustdoc's link and HTML checks do not
// apply to them.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]

pub mod analyze;
pub mod bandgap;
pub mod calibrate;
pub mod criteria;
pub mod design;
pub mod import;
pub mod mesh;
pub mod output;
pub mod predict;
pub mod replay;
pub mod serve;
pub mod site;
pub mod transfer;

use clap::ValueEnum;

/// How a pile material is read when both (E, ν) and (Vs, Vp) are given (`bandgap`, `design`).
#[derive(Clone, Copy, ValueEnum)]
pub enum ReadingArg {
    ENu,
    Velocities,
}

impl From<ReadingArg> for crate::model::site::piles::MaterialReading {
    fn from(r: ReadingArg) -> Self {
        match r {
            ReadingArg::ENu => crate::model::site::piles::MaterialReading::ENu,
            ReadingArg::Velocities => crate::model::site::piles::MaterialReading::Velocities,
        }
    }
}
