//! A per-band table on a rectangular grid of axes with multilinear interpolation and its
//! derivative along each axis: the form in which the expensive parts of the forward model
//! (source term T_b over speed and damping, transfer over speed, the site irregularity's band
//! levels over speed) are precomputed once and evaluated in microseconds.
//!
//! Outside an axis' range the value is held at the end node (derivative 0 there); an axis with
//! one node is constant. Piecewise linear: the derivative jumps at the nodes, which the
//! estimators tolerate (Gauss–Newton steps) and the Jacobian test avoids by evaluating inside
//! cells.

use super::{invalid, CalibError};
use serde::{Deserialize, Serialize};

/// Values `width` per grid node; node index is row-major over `axes` (last axis fastest).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridTable {
    pub axes: Vec<Vec<f64>>,
    pub width: usize,
    pub values: Vec<f64>,
}

impl GridTable {
    /// Checks the shape and that every axis is strictly increasing and every value finite.
    pub fn new(
        axes: Vec<Vec<f64>>,
        width: usize,
        values: Vec<f64>,
    ) -> Result<GridTable, CalibError> {
        let nodes: usize = axes.iter().map(|a| a.len()).product();
        if axes.iter().any(|a| a.is_empty()) || values.len() != nodes * width {
            return Err(invalid(
                "grid table",
                format!("{} values for {nodes} nodes × {width}", values.len()),
            ));
        }
        for (i, a) in axes.iter().enumerate() {
            if a.windows(2).any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
                || a.iter().any(|x| !x.is_finite())
            {
                return Err(invalid(
                    format!("grid axis {i}"),
                    format!("{a:?} is not strictly increasing"),
                ));
            }
        }
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(invalid("grid table", format!("value {k} is not finite")));
        }
        Ok(GridTable { axes, width, values })
    }

    /// A table that is constant along every axis.
    pub fn constant(values: Vec<f64>, n_axes: usize) -> GridTable {
        GridTable { axes: vec![vec![0.0]; n_axes], width: values.len(), values }
    }

    /// Interpolated values at `x` (one coordinate per axis) into `out` (width), and if `grad`
    /// is given, ∂value/∂x_a into `grad[a]` (each width long).
    #[allow(clippy::needless_range_loop)] // axis index a, b address several per-axis arrays
    pub fn eval(&self, x: &[f64], out: &mut [f64], mut grad: Option<&mut [Vec<f64>]>) {
        let na = self.axes.len();
        // per axis: lower node, fraction, inverse cell width (0 if clamped/constant)
        let mut lo = vec![0usize; na];
        let mut fr = vec![0.0; na];
        let mut inv = vec![0.0; na];
        let mut hi_ok = vec![false; na];
        for (a, ax) in self.axes.iter().enumerate() {
            let v = x.get(a).copied().unwrap_or(ax[0]);
            if ax.len() == 1 || v <= ax[0] {
                lo[a] = 0;
                fr[a] = 0.0;
                hi_ok[a] = ax.len() > 1;
            } else if v >= ax[ax.len() - 1] {
                lo[a] = ax.len() - 2;
                fr[a] = 1.0;
                hi_ok[a] = true;
            } else {
                let i = ax.partition_point(|&n| n <= v).saturating_sub(1).min(ax.len() - 2);
                lo[a] = i;
                fr[a] = (v - ax[i]) / (ax[i + 1] - ax[i]);
                inv[a] = 1.0 / (ax[i + 1] - ax[i]);
                hi_ok[a] = true;
            }
        }
        out.iter_mut().for_each(|o| *o = 0.0);
        if let Some(g) = grad.as_deref_mut() {
            g.iter_mut().for_each(|r| r.iter_mut().for_each(|o| *o = 0.0));
        }
        let corners = 1usize << na;
        for c in 0..corners {
            let mut w = 1.0;
            let mut idx = 0usize;
            let mut skip = false;
            for a in 0..na {
                let up = (c >> a) & 1 == 1;
                if up && !hi_ok[a] {
                    skip = true;
                    break;
                }
                w *= if up { fr[a] } else { 1.0 - fr[a] };
                idx = idx * self.axes[a].len() + lo[a] + usize::from(up);
            }
            if skip {
                continue;
            }
            let row = &self.values[idx * self.width..(idx + 1) * self.width];
            for (o, v) in out.iter_mut().zip(row) {
                *o += w * v;
            }
            if let Some(g) = grad.as_deref_mut() {
                for a in 0..na {
                    if inv[a] == 0.0 {
                        continue;
                    }
                    // ∂w/∂x_a: the factor of axis a replaced by ±1/h
                    let up = (c >> a) & 1 == 1;
                    let mut wa = if up { inv[a] } else { -inv[a] };
                    for b in 0..na {
                        if b != a {
                            let ub = (c >> b) & 1 == 1;
                            wa *= if ub { fr[b] } else { 1.0 - fr[b] };
                        }
                    }
                    for (o, v) in g[a].iter_mut().zip(row) {
                        *o += wa * v;
                    }
                }
            }
        }
    }

    /// The range covered by axis `a`.
    pub fn range(&self, a: usize) -> (f64, f64) {
        let ax = &self.axes[a];
        (ax[0], ax[ax.len() - 1])
    }
}
