//! The pile-barrier part of `metrovib predict ground`: the scenario names
//! (`<track>[+piles|+hollow-piles]`), the barrier of the site's `[model.piles]` on the
//! transfer table's solve frequencies ([`crate::model::chain::pile_transmission`]), its JSON section
//! and its band diagram for the report. App wiring (anyhow).

use crate::config::Site;
use crate::doc::predict_ground::{BarrierBand, BarrierDoc, BarrierGap};
use crate::model::bandgap::from_site::{matrix_layer, site_cell, PileKind};
use crate::model::bandgap::{band_structure, BandOptions, Polarisation};
use crate::model::chain::pile_transmission::{
    barrier_factors, BarrierFactors, BarrierSpec, BeyondCone, DepthLeak,
};
use crate::model::chain::TransferTable;
use crate::model::passage::TrackVariant;
use anyhow::{bail, Context, Result};

/// One scenario: a track and, optionally, a row-pile barrier between the tunnel and the
/// receiver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Scenario {
    pub track: TrackVariant,
    pub piles: Option<PileKind>,
}

impl Scenario {
    /// `ordinary`, `cfst`, `sfst`, each optionally with `+piles` (local resonance) or
    /// `+hollow-piles` (hollow pipe piles).
    pub fn parse(text: &str) -> Result<Scenario> {
        let t = text.trim();
        let (track, piles) = match t.split_once('+') {
            None => (t, None),
            Some((a, "piles")) => (a, Some(PileKind::LocalResonance)),
            Some((a, "hollow-piles")) => (a, Some(PileKind::Pipe)),
            Some((_, b)) => bail!(
                "scenario {text:?}: unknown barrier {b:?} (expected piles or hollow-piles, \
                 e.g. sfst+piles)"
            ),
        };
        let track = match track {
            "ordinary" => TrackVariant::Ordinary,
            "cfst" => TrackVariant::Fst("cfst"),
            "sfst" => TrackVariant::Fst("sfst"),
            other => bail!(
                "scenario {text:?}: unknown track {other:?} (expected ordinary, cfst or sfst)"
            ),
        };
        Ok(Scenario { track, piles })
    }

    /// The scenario's name as it is parsed.
    pub fn name(&self) -> String {
        match self.piles {
            None => self.track.name().to_string(),
            Some(PileKind::LocalResonance) => format!("{}+piles", self.track.name()),
            Some(PileKind::Pipe) => format!("{}+hollow-piles", self.track.name()),
        }
    }
}

/// Settings of the barrier model (CLI).
#[derive(Debug, Clone, PartialEq)]
pub struct BarrierSettings {
    /// Frequencies per solve-frequency sub-band of the |T|² energy mean.
    pub sub_frequencies: usize,
    pub beyond_cone: BeyondCone,
    /// Hysteretic loss factor of every material of the 2D model (default: 2ζ of the lattice's
    /// matrix layer, the soil damping the ground model uses).
    pub loss_factor: Option<f64>,
    /// Apply the under-the-tips leak estimate (otherwise it is only reported).
    pub depth_leak: bool,
    /// Compute the band diagrams for the report (both polarisations, 40 k-points).
    pub band_diagram: bool,
}

impl Default for BarrierSettings {
    fn default() -> Self {
        BarrierSettings {
            sub_frequencies: 6,
            beyond_cone: BeyondCone::Clamp,
            loss_factor: None,
            depth_leak: false,
            band_diagram: true,
        }
    }
}

/// A barrier ready for the chain, with its document and band-diagram SVG.
pub struct SiteBarrier {
    pub kind: PileKind,
    pub factors: BarrierFactors,
    pub doc: BarrierDoc,
    pub diagram_svg: Option<String>,
}

/// The barrier of the site's piles of `kind` on the solve frequencies of `table`.
pub fn site_barrier(
    site: &Site,
    table: &TransferTable,
    kind: PileKind,
    settings: &BarrierSettings,
) -> Result<SiteBarrier> {
    let m = site.model()?;
    let p = &m.piles;
    let cell = site_cell(m, kind, None).with_context(|| format!("{} unit cell", kind.name()))?;
    let li = matrix_layer(m);
    let layer = m.soil.layers.get(li).context("model.piles.matrix_layer: no such soil layer")?;
    let loss = settings.loss_factor.unwrap_or(2.0 * layer.damping_ratio);
    // The leak estimate uses the lattice's matrix (the medium of the 2D model): with the
    // paper's piles that is silty clay (Vs 290 m/s); soil layer 1 (the fill) would put even
    // less energy below the tips and understate the leak.
    let leak = DepthLeak {
        pile_length_m: p.length_m,
        vs_m_s: cell.matrix.vs(),
        vp_m_s: cell.matrix.vp(),
        apply: settings.depth_leak,
    };
    let rows = p.n_rows as usize;
    let mut spec = BarrierSpec::behind_first_row(
        p.distance_from_centreline_m,
        p.lattice_constant_m,
        rows,
        loss,
        leak,
    );
    spec.sub_frequencies = settings.sub_frequencies;
    spec.beyond_cone = settings.beyond_cone;
    let factors = barrier_factors(table, &cell, &spec)
        .with_context(|| format!("{} barrier transmission", kind.name()))?;
    let (gaps, diagram_svg) = if settings.band_diagram {
        let bs = band_structure(
            &cell,
            &[Polarisation::OutOfPlane, Polarisation::InPlane],
            &BandOptions::default(),
        )
        .with_context(|| format!("{} band structure", kind.name()))?;
        let gaps = [&bs.out_of_plane, &bs.in_plane]
            .into_iter()
            .flatten()
            .flat_map(|b| {
                b.gaps.iter().map(|g| BarrierGap {
                    polarisation: b.polarisation.name(),
                    lower_hz: g.lower_hz,
                    upper_hz: g.upper_hz,
                })
            })
            .collect();
        let svg = crate::report::bandplot::diagram(
            kind.name(),
            &bs,
            crate::report::bandplot::diagram_f_max(&bs),
        )?;
        (gaps, Some(svg))
    } else {
        (Vec::new(), None)
    };
    let doc = BarrierDoc {
        pile: kind.name(),
        rows,
        lattice_constant_m: p.lattice_constant_m,
        first_row_x_m: p.distance_from_centreline_m,
        strip_m: [spec.x_front_m, spec.x_back_m],
        pile_length_m: p.length_m,
        matrix_layer: li,
        matrix_vs_m_s: cell.matrix.vs(),
        loss_factor: loss,
        sin_theta: spec.sin_theta.clone(),
        sub_frequencies: spec.sub_frequencies,
        beyond_cone: match spec.beyond_cone {
            BeyondCone::Clamp => "clamp",
            BeyondCone::Transparent => "transparent",
        },
        depth_leak_applied: leak.apply,
        gaps,
        bands: factors
            .band_normal
            .iter()
            .map(|b| BarrierBand {
                nominal_hz: b.nominal_hz,
                il_2d_db: b.il_2d_db,
                fraction_below_tips: b.fraction_below_tips,
                il_with_leak_db: b.il_with_leak_db,
            })
            .collect(),
    };
    Ok(SiteBarrier { kind, factors, doc, diagram_svg })
}
