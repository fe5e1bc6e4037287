//! Every versioned document metrovib writes (`metrovib.<name>/<version>` in its `schema`
//! field): the types and their serde form, nothing else. `monitor` and `app` build them,
//! `report` renders them, `sink` stores them; none of them is a configuration type, so a change
//! to the site or serve schema is never silently a change to an output schema.
//!
//! Adding a field is a minor change; renaming or removing one bumps the schema version. Units
//! are in the field names or documented on the field; levels carry their reference in the name.
//!
//! - `analysis`: `metrovib.analyze/1`, `metrovib.replay/1` (and its event document, which the
//!   daemon also stores per event);
//! - `predict_track`: `metrovib.predict-track/1`; `predict_ground`: `metrovib.predict-ground/1`;
//! - `calibrate`: `metrovib.calibrate/1`;
//! - `bandgap`: `metrovib.bandgap/1`; `design_piles`: `metrovib.design-piles/1`;
//! - `figures`: the plain data the HTML replay report draws besides its document.
//!
//! Documents written elsewhere, because they are also read back as inputs: the calibration
//! snapshot (`calibrate::snapshot`, `metrovib.calibration-snapshot/1`) and the simulator's
//! truth record (`app::simulate::truth`, `metrovib.sim_truth/1`).

pub mod analysis;
pub mod bandgap;
pub mod calibrate;
pub mod design_piles;
pub mod figures;
pub mod predict_ground;
pub mod predict_track;

pub use analysis::*;
