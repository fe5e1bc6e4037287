//! The `--cell FILE` format of `metrovib bandgap`: a unit cell in TOML (lattice constant and
//! type, the matrix, rings from the centre out), every material as (E, ν, ρ) and/or
//! (Vs, Vp, ρ), resolved under the file's (or the command's) reading with the consistency
//! warnings. App wiring (anyhow).

use crate::config::piles::RawMaterialReading;
use crate::model::bandgap::cell_material::{MaterialSpec, CONSISTENCY_TOLERANCE};
use crate::model::bandgap::{Fill, Lattice, Ring, UnitCell};
use crate::model::site::MaterialReading;
use anyhow::{bail, Context, Result};
use serde::Deserialize;
use std::path::Path;

/// A unit cell described in TOML (the `--cell FILE` format). Every material may be given as
/// (E, ν, ρ), as (Vs, Vp, ρ) or both ([`MaterialSpec`]).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellFile {
    /// Lattice constant a, m.
    pub lattice_constant_m: f64,
    /// `square` (default) or `triangular`.
    #[serde(default)]
    pub lattice: Option<String>,
    #[serde(default)]
    pub material_reading: RawMaterialReading,
    /// The matrix (soil).
    pub matrix: MaterialSpec,
    /// Rings from the centre out.
    pub rings: Vec<CellFileRing>,
}

/// One ring of a [`CellFile`]: `material`, or `void = true` for the innermost ring only.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellFileRing {
    pub outer_radius_m: f64,
    #[serde(default)]
    pub void: bool,
    #[serde(default)]
    pub material: Option<MaterialSpec>,
}

pub(super) fn load_cell_file(
    path: &Path,
    reading: Option<MaterialReading>,
) -> Result<(UnitCell, Vec<String>)> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let de = toml::Deserializer::new(&text);
    let f: CellFile = serde_path_to_error::deserialize(de)
        .map_err(|e| anyhow::anyhow!("{}: {}: {}", path.display(), e.path(), e.inner()))?;
    let reading = reading.unwrap_or(f.material_reading.into());
    let mut warnings = Vec::new();
    let mut problems = Vec::new();
    let tol = CONSISTENCY_TOLERANCE;
    let mut resolve = |m: &MaterialSpec, key: &str| match m.resolve(reading, key, tol) {
        Ok(r) => {
            warnings.extend(r.warnings.iter().map(ToString::to_string));
            Some(r.elastic)
        }
        Err(e) => {
            problems.push(e.to_string());
            None
        }
    };
    let matrix = resolve(&f.matrix, "matrix");
    let mut other = Vec::new();
    let mut rings = Vec::new();
    for (i, r) in f.rings.iter().enumerate() {
        let key = format!("rings[{i}]");
        let fill = match (&r.material, r.void) {
            (Some(m), false) => match resolve(m, &format!("{key}.material")) {
                Some(e) => Fill::Solid(e),
                None => continue,
            },
            (None, true) => Fill::Void,
            _ => {
                other.push(format!("{key}: give either a material or void = true"));
                continue;
            }
        };
        rings.push(Ring {
            outer_radius_m: r.outer_radius_m,
            fill,
            name: if r.void { "void" } else { "ring" },
        });
    }
    let lattice = match f.lattice.as_deref() {
        None | Some("square") => Lattice::Square,
        Some("triangular") => Lattice::Triangular,
        Some(x) => {
            other.push(format!("lattice: {x:?} is not one of \"square\", \"triangular\""));
            Lattice::Square
        }
    };
    problems.extend(other);
    let matrix = match (matrix, problems.is_empty()) {
        (Some(m), true) => m,
        _ => bail!("{}: {}", path.display(), problems.join("; ")),
    };
    let cell = UnitCell { lattice_constant_m: f.lattice_constant_m, lattice, rings, matrix };
    cell.validate().with_context(|| path.display().to_string())?;
    Ok((cell, warnings))
}
