//! The finite-row part of `metrovib bandgap --rows N`: the frequency grid and range parsing,
//! and the insertion-loss spectra of a cell for the waves of the requested polarisations
//! (SH out-of-plane; P and SV in-plane) with their SVG. App wiring (anyhow).

use crate::doc::bandgap::InsertionLoss;
use crate::model::bandgap::finite_rows::{barrier_transmission, BarrierOptions, Incident};
use crate::model::bandgap::{Polarisation, UnitCell};
use crate::report::bandplot::{insertion_loss_svg, IlSeries};
use anyhow::{bail, Context, Result};

/// The finite-row insertion-loss part of a run.
#[derive(Debug, Clone)]
pub struct BarrierRun {
    pub rows: usize,
    pub frequencies_hz: Vec<f64>,
    pub options: BarrierOptions,
}

/// A frequency range `LO-HI` in Hz (e.g. `7-9`, `2.5-30`).
pub fn parse_hz_range(text: &str) -> Result<(f64, f64)> {
    let (lo, hi) = text
        .split_once('-')
        .with_context(|| format!("frequency range {text:?}: expected LO-HI in Hz, e.g. 7-9"))?;
    let p = |v: &str| -> Result<f64> {
        v.trim()
            .parse::<f64>()
            .with_context(|| format!("frequency range {text:?}: {v:?} is not a number"))
    };
    let (lo, hi) = (p(lo)?, p(hi)?);
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        bail!("frequency range {text:?}: need 0 < LO < HI");
    }
    Ok((lo, hi))
}

/// Frequencies lo, lo + step, … ≤ hi (Hz).
pub fn frequency_grid(lo: f64, hi: f64, step: f64) -> Result<Vec<f64>> {
    if !(lo > 0.0 && hi > lo && step > 0.0 && (hi - lo) / step < 1e5) {
        bail!("frequency range {lo}–{hi} Hz with step {step} Hz: need 0 < lo < hi, step > 0");
    }
    let n = ((hi - lo) / step + 1e-9).floor() as usize;
    Ok((0..=n).map(|i| lo + step * i as f64).collect())
}

/// The insertion-loss spectra of `cell` for the waves of `pols`, and their SVG.
pub(super) fn insertion_loss(
    name: &str,
    cell: &UnitCell,
    pols: &[Polarisation],
    b: &BarrierRun,
    gaps: &[(f64, f64)],
) -> Result<(Vec<InsertionLoss>, String)> {
    let mut out = Vec::new();
    let mut series = Vec::new();
    for &p in pols {
        let waves: &[Incident] = match p {
            Polarisation::OutOfPlane => &[Incident::Sh],
            Polarisation::InPlane => &[Incident::P, Incident::Sv],
        };
        for &w in waves {
            let mut o = b.options;
            if w != Incident::Sh {
                o.incidence_deg = 0.0;
            }
            let pts = barrier_transmission(cell, b.rows, w, &b.frequencies_hz, &o)
                .with_context(|| format!("{name}: {} rows, {}", b.rows, w.name()))?;
            series.push(IlSeries {
                label: w.name().to_string(),
                points: pts.iter().map(|q| (q.frequency_hz, q.insertion_loss_db)).collect(),
            });
            out.push(InsertionLoss {
                wave: w.name(),
                rows: b.rows,
                incidence_deg: o.incidence_deg,
                loss_factor: o.loss_factor,
                frequency_hz: pts.iter().map(|q| q.frequency_hz).collect(),
                insertion_loss_db: pts.iter().map(|q| q.insertion_loss_db).collect(),
                transmission: pts.iter().map(|q| q.transmission).collect(),
            });
        }
    }
    let title = format!("Insertion loss, {} rows: {name}", b.rows);
    Ok((out, insertion_loss_svg(&title, &series, gaps)?))
}
