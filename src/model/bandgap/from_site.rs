//! From the site's `[model.piles]` and `[model.soil]` to band-structure unit cells: the
//! local-resonance pile (concrete core, rubber sleeve) and the hollow pipe pile, with the
//! material reading (E, ν) or (Vs, Vp) the site selects, and the soil layer used as the matrix.

use super::cell::{Elastic, Fill, Lattice, UnitCell};
use super::cell_material::{MaterialSpec, MaterialWarning, Resolved, CONSISTENCY_TOLERANCE};
use super::BandgapError;
use crate::model::site::ground::SoilLayer;
use crate::model::site::material::Material;
use crate::model::site::piles::MaterialReading;
use crate::model::site::ModelSite;

/// Which pile of the site.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PileKind {
    /// Concrete core in a rubber sleeve (§4.2).
    LocalResonance,
    /// Hollow concrete tube (§4.3).
    Pipe,
}

impl PileKind {
    pub fn name(self) -> &'static str {
        match self {
            PileKind::LocalResonance => "local-resonance",
            PileKind::Pipe => "hollow-pipe",
        }
    }
}

/// The material of a config entry as a [`MaterialSpec`] (E, ν, ρ always; Vs, Vp as printed).
pub fn spec(m: &Material) -> MaterialSpec {
    MaterialSpec::new(
        m.youngs_modulus_pa,
        m.poisson_ratio,
        m.density_kg_m3,
        m.shear_wave_velocity_m_s,
        m.p_wave_velocity_m_s,
    )
}

/// A soil layer as a [`MaterialSpec`] (Table 1 prints Vs but not Vp).
pub fn layer_spec(l: &SoilLayer) -> MaterialSpec {
    MaterialSpec::new(
        l.youngs_modulus_pa,
        l.poisson_ratio,
        l.density_kg_m3,
        l.shear_wave_velocity_m_s,
        l.p_wave_velocity_m_s,
    )
}

/// The elastic constants of `m` under `reading`; `key` names the material in errors.
pub fn elastic(m: &Material, reading: MaterialReading, key: &str) -> Result<Elastic, BandgapError> {
    Ok(spec(m).resolve(reading, key, CONSISTENCY_TOLERANCE)?.elastic)
}

/// The soil layer index used as the matrix: configured, or the one overlapping the pile most.
pub fn matrix_layer(site: &ModelSite) -> usize {
    if let Some(i) = site.piles.matrix_layer {
        return i;
    }
    let len = site.piles.length_m;
    let mut top = 0.0;
    let mut best = (0, f64::NEG_INFINITY);
    for (i, l) in site.soil.layers.iter().enumerate() {
        let overlap = (top + l.thickness_m).min(len) - top.min(len);
        if overlap > best.1 {
            best = (i, overlap);
        }
        top += l.thickness_m;
    }
    best.0
}

/// The unit cell of `kind` for the site, with `reading` overriding the site's choice.
pub fn site_cell(
    site: &ModelSite,
    kind: PileKind,
    reading: Option<MaterialReading>,
) -> Result<UnitCell, BandgapError> {
    Ok(site_cell_checked(site, kind, reading)?.0)
}

/// As [`site_cell`], with the consistency warnings of the cell's materials (pile rings and the
/// matrix layer). The reading applies to every material of the cell, the soil matrix included
/// (the soil's Vp then follows from its printed Vs and ν).
pub fn site_cell_checked(
    site: &ModelSite,
    kind: PileKind,
    reading: Option<MaterialReading>,
) -> Result<(UnitCell, Vec<MaterialWarning>), BandgapError> {
    let p = &site.piles;
    let reading = reading.unwrap_or(p.material_reading);
    let li = matrix_layer(site);
    let layer = site.soil.layers.get(li).ok_or_else(|| BandgapError::Invalid {
        key: "model.piles.matrix_layer".into(),
        reason: format!("no soil layer {li}"),
    })?;
    let mut warnings = Vec::new();
    let mut take = |r: Resolved| {
        warnings.extend(r.warnings);
        r.elastic
    };
    let tol = CONSISTENCY_TOLERANCE;
    let soil =
        take(layer_spec(layer).resolve(reading, &format!("model.soil.layers[{li}]"), tol)?);
    let a = p.lattice_constant_m;
    let mut cell = match kind {
        PileKind::LocalResonance => {
            let lr = &p.local_resonance;
            let k = "model.piles.local_resonance";
            let core = take(spec(&lr.core).resolve(reading, &format!("{k}.core"), tol)?);
            let sleeve = take(spec(&lr.sleeve).resolve(reading, &format!("{k}.sleeve"), tol)?);
            UnitCell::coated(a, lr.core_radius_m, lr.sleeve_outer_radius_m, core, sleeve, soil)
        }
        PileKind::Pipe => {
            let wall = take(spec(&p.pipe.wall).resolve(reading, "model.piles.pipe.wall", tol)?);
            UnitCell::pipe(a, p.pipe.inner_radius_m, p.pipe.outer_radius_m, Fill::Void, wall, soil)
        }
    };
    if p.lattice == "triangular" {
        cell.lattice = Lattice::Triangular;
    }
    cell.validate()?;
    Ok((cell, warnings))
}

/// The consistency warnings of every soil layer and every pile material of the site (the
/// paper's rubber and its soil layer 3 among them), under `reading`.
pub fn site_material_checks(
    site: &ModelSite,
    reading: MaterialReading,
) -> Result<Vec<MaterialWarning>, BandgapError> {
    let tol = CONSISTENCY_TOLERANCE;
    let mut out = Vec::new();
    for (i, l) in site.soil.layers.iter().enumerate() {
        out.extend(
            layer_spec(l).resolve(reading, &format!("model.soil.layers[{i}]"), tol)?.warnings,
        );
    }
    let p = &site.piles;
    for (k, m) in [
        ("model.piles.local_resonance.core", &p.local_resonance.core),
        ("model.piles.local_resonance.sleeve", &p.local_resonance.sleeve),
        ("model.piles.pipe.wall", &p.pipe.wall),
    ] {
        out.extend(spec(m).resolve(reading, k, tol)?.warnings);
    }
    Ok(out)
}
