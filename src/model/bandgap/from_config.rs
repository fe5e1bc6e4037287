//! From the site's `[model.piles]` and `[model.soil]` to band-structure unit cells: the
//! local-resonance pile (concrete core, rubber sleeve) and the hollow pipe pile, with the
//! material reading (E, ν) or (Vs, Vp) the site selects, and the soil layer used as the matrix.

use super::cell::{Elastic, Fill, UnitCell};
use super::BandgapError;
use crate::config::material::Material;
use crate::config::piles::MaterialReading;
use crate::config::ModelSite;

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

/// The elastic constants of `m` under `reading`; `key` names the material in errors.
pub fn elastic(m: &Material, reading: MaterialReading, key: &str) -> Result<Elastic, BandgapError> {
    match reading {
        MaterialReading::ENu => {
            Ok(Elastic::from_e_nu(m.youngs_modulus_pa, m.poisson_ratio, m.density_kg_m3))
        }
        MaterialReading::Velocities => match (m.shear_wave_velocity_m_s, m.p_wave_velocity_m_s) {
            (Some(vs), Some(vp)) => Ok(Elastic::from_velocities(vs, vp, m.density_kg_m3)),
            _ => Err(BandgapError::Invalid {
                key: key.to_string(),
                reason:
                    "the velocities reading needs shear_wave_velocity_m_s and p_wave_velocity_m_s"
                        .into(),
            }),
        },
    }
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
    let p = &site.piles;
    let reading = reading.unwrap_or(p.material_reading);
    let li = matrix_layer(site);
    let layer = site.soil.layers.get(li).ok_or_else(|| BandgapError::Invalid {
        key: "model.piles.matrix_layer".into(),
        reason: format!("no soil layer {li}"),
    })?;
    // The soil's primaries are (E, ν, ρ) always: Table 1's printed Vs is checked, not used.
    let soil =
        Elastic::from_e_nu(layer.youngs_modulus_pa, layer.poisson_ratio, layer.density_kg_m3);
    let a = p.lattice_constant_m;
    let cell = match kind {
        PileKind::LocalResonance => {
            let lr = &p.local_resonance;
            let core = elastic(&lr.core, reading, "model.piles.local_resonance.core")?;
            let sleeve = elastic(&lr.sleeve, reading, "model.piles.local_resonance.sleeve")?;
            UnitCell::coated(a, lr.core_radius_m, lr.sleeve_outer_radius_m, core, sleeve, soil)
        }
        PileKind::Pipe => {
            let wall = elastic(&p.pipe.wall, reading, "model.piles.pipe.wall")?;
            UnitCell::pipe(a, p.pipe.inner_radius_m, p.pipe.outer_radius_m, Fill::Void, wall, soil)
        }
    };
    cell.validate()?;
    Ok(cell)
}
