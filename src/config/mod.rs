//! Site configuration: `calibration/<site>/site.toml` (raw, serde) → validated [`Site`].
//!
//! Owns the schema of the site file, its loading and its validation. Unknown keys are errors;
//! validation collects *all* problems (unknown keys, bad values, unknown criterion ids, physical
//! ranges) with their key paths and names the file in the error (style §1.3, §4). Inconsistent
//! but usable inputs (the paper's Table 1 layer 3 Vs, the rubber Vs/Vp, …) are warnings in
//! [`Site::warnings`]. Files: `problem` (errors), `site` (loading, `Site`), `settings`
//! (analysis, detection), `sensor`, `material`, `ground`, `train`, `track`, `irregularity`, `piles`, `model`.
//! The `[model]` files hold the raw serde twins (`RawModelSite`, `RawTrack`, …) of the model's own
//! parameter types in `model::site`, their checks, and the conversions into them.
//! Everything here is plain data; only `Site::load` touches the file system.

pub mod ground;
pub mod irregularity;
pub mod material;
pub mod model;
pub mod piles;
pub mod problem;
pub mod sensor;
pub mod settings;
pub mod site;
pub mod track;
pub mod train;

pub use problem::{ConfigError, Problem};
pub use sensor::{Axis, CriterionAssignment, Sensor, SensorProfile};
pub use settings::{AnalysisMethod, AnalysisSettings, DetectionSettings, VlzWeighting};
pub use site::{SensorMatch, Site, SITE_FILE};
