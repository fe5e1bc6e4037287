//! What the HTML replay report draws besides its document: per sensor a min/max envelope of the
//! analysed axis and the criterion curves for the event spectra. Plain data, computed by
//! `monitor` from the samples and drawn by `report`.

/// A min/max envelope of one sensor's analysed axis for the time-history plot.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    pub t_s: Vec<f64>,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

impl Trace {
    /// Envelope of `x` (sampled at `fs`, starting at `t0_s`) in about `columns` columns.
    pub fn envelope(x: &[f32], fs: f64, t0_s: f64, columns: usize) -> Trace {
        let mean = x.iter().map(|v| f64::from(*v)).sum::<f64>() / x.len().max(1) as f64;
        let step = (x.len() / columns.max(1)).max(1);
        let mut tr = Trace::default();
        for (i, c) in x.chunks(step).enumerate() {
            let (lo, hi) = c.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                let v = f64::from(*v) - mean;
                (l.min(v), h.max(v))
            });
            tr.t_s.push(t0_s + (i * step) as f64 / fs);
            tr.lo.push(lo);
            tr.hi.push(hi);
        }
        tr
    }
    /// Appends another segment's envelope (segments in time order).
    pub fn extend(&mut self, other: Trace) {
        self.t_s.extend(other.t_s);
        self.lo.extend(other.lo);
        self.hi.extend(other.hi);
    }
}

/// What the report needs besides the document: per sensor (same order as `doc.sensors`) its
/// trace, and the criterion curves (velocity, µm/s) to draw on its event spectra.
#[derive(Debug, Clone, Default)]
pub struct Figures {
    pub traces: Vec<Trace>,
    pub curves: Vec<Vec<Curve>>,
}

/// A criterion curve on the spectrum plot: `(frequency Hz, velocity µm/s)` points.
#[derive(Debug, Clone)]
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}
