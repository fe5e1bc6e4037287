//! The band-diagram SVG (as the paper's Figs. 12 and 16): band frequencies along Γ–X–M–Γ, one
//! colour per polarisation, gaps shaded, the symmetry points marked. Plain numbers in, an SVG
//! string out (plotters); `diagram` reads those numbers off a computed
//! `model::bandgap::BandStructure`. Also the insertion-loss
//! spectrum of a finite-row barrier against frequency, with the band gaps shaded.

use super::plot::PlotError;
use crate::model::bandgap::BandStructure;
use plotters::prelude::*;

const COLOURS: [RGBColor; 3] = [RGBColor(20, 60, 200), RGBColor(210, 40, 30), RGBColor(0, 140, 0)];

/// Draws the legend at `pos` and writes the drawing out.
fn finish<'a>(
    chart: &mut ChartContext<
        'a,
        SVGBackend<'a>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    root: &DrawingArea<SVGBackend<'a>, plotters::coord::Shift>,
    pos: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(pos)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

/// One polarisation's bands: `bands[n]` is a polyline of (path coordinate, Hz) points.
#[derive(Debug, Clone)]
pub struct BandFamily {
    pub label: String,
    pub bands: Vec<Vec<(f64, f64)>>,
    /// Gaps [lower, upper] Hz.
    pub gaps: Vec<(f64, f64)>,
}

/// Draws the diagram up to `f_max` Hz; `ticks` are (path coordinate, label) of Γ, X, M, Γ.
pub fn band_diagram_svg(
    title: &str,
    families: &[BandFamily],
    ticks: &[(f64, String)],
    f_max: f64,
) -> Result<String, super::plot::PlotError> {
    let perr = |e: &dyn std::fmt::Display| super::plot::PlotError {
        title: title.to_string(),
        message: e.to_string(),
    };
    let s_max = ticks.iter().map(|t| t.0).fold(0.0, f64::max).max(1e-9);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (620, 460)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| perr(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 17))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..s_max, 0.0..f_max)
            .map_err(|e| perr(&e))?;
        let tick_list: Vec<(f64, String)> = ticks.to_vec();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .y_desc("frequency (Hz)")
            .x_desc("reduced wavevector")
            .x_labels(0)
            .draw()
            .map_err(|e| perr(&e))?;
        let colours = COLOURS;
        for (i, fam) in families.iter().enumerate() {
            let c = colours[i % colours.len()];
            for &(lo, hi) in &fam.gaps {
                if lo < f_max {
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(0.0, lo), (s_max, hi.min(f_max))],
                            c.mix(0.15).filled(),
                        )))
                        .map_err(|e| perr(&e))?;
                }
            }
        }
        for (t, label) in &tick_list {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(*t, 0.0), (*t, f_max)],
                    BLACK.mix(0.4).stroke_width(1),
                )))
                .map_err(|e| perr(&e))?;
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (*t, -0.035 * f_max),
                    ("sans-serif", 15).into_font(),
                )))
                .map_err(|e| perr(&e))?;
        }
        for (i, fam) in families.iter().enumerate() {
            let c = colours[i % colours.len()];
            for (n, b) in fam.bands.iter().enumerate() {
                // Runs of consecutive points inside the range: a band leaving the plot is cut,
                // never joined across the gap in its samples.
                let runs = b.split(|p| p.1 > f_max || !p.1.is_finite()).filter(|r| !r.is_empty());
                for (r, run) in runs.enumerate() {
                    let s = chart
                        .draw_series(LineSeries::new(run.iter().copied(), c.stroke_width(2)))
                        .map_err(|e| perr(&e))?;
                    if n == 0 && r == 0 {
                        s.label(fam.label.clone()).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                        });
                    }
                }
            }
        }
        finish(&mut chart, &root, SeriesLabelPosition::UpperLeft).map_err(|e| perr(&e))?;
    }
    Ok(svg)
}

/// One insertion-loss spectrum: a label and (Hz, dB) points.
#[derive(Debug, Clone)]
pub struct IlSeries {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// The insertion-loss plot of a finite-row barrier: IL (dB) against frequency, one line per
/// wave, with the Bloch band gaps `gaps` [lower, upper] Hz shaded for comparison.
pub fn insertion_loss_svg(
    title: &str,
    series: &[IlSeries],
    gaps: &[(f64, f64)],
) -> Result<String, super::plot::PlotError> {
    let perr = |e: &dyn std::fmt::Display| super::plot::PlotError {
        title: title.to_string(),
        message: e.to_string(),
    };
    let pts = || series.iter().flat_map(|s| s.points.iter()).filter(|p| p.1.is_finite());
    let f_lo = pts().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let f_hi = pts().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
    let (f_lo, f_hi) = if f_hi > f_lo { (f_lo, f_hi) } else { (0.0, 1.0) };
    // Clip the display at 60 dB: lossless resonances reach far beyond and flatten the rest.
    let il_max = pts().map(|p| p.1).fold(1.0, f64::max).min(60.0) * 1.05;
    let il_min = pts().map(|p| p.1).fold(0.0, f64::min).max(-20.0);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (620, 400)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| perr(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 17))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(f_lo..f_hi, il_min..il_max)
            .map_err(|e| perr(&e))?;
        chart
            .configure_mesh()
            .x_desc("frequency (Hz)")
            .y_desc("insertion loss (dB)")
            .draw()
            .map_err(|e| perr(&e))?;
        for &(lo, hi) in gaps {
            if hi > f_lo && lo < f_hi {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(lo.max(f_lo), il_min), (hi.min(f_hi), il_max)],
                        RGBColor(20, 60, 200).mix(0.12).filled(),
                    )))
                    .map_err(|e| perr(&e))?;
            }
        }
        let colours = COLOURS;
        for (i, s) in series.iter().enumerate() {
            let c = colours[i % colours.len()];
            let line = s.points.iter().map(|&(f, v)| (f, v.clamp(il_min, il_max)));
            chart
                .draw_series(LineSeries::new(line, c.stroke_width(2)))
                .map_err(|e| perr(&e))?
                .label(s.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
        }
        finish(&mut chart, &root, SeriesLabelPosition::UpperRight).map_err(|e| perr(&e))?;
    }
    Ok(svg)
}

/// The band diagram's upper frequency: three times the first gap's upper edge (the design
/// range), else the top of the fourth band of the first computed polarisation.
pub fn diagram_f_max(bs: &BandStructure) -> f64 {
    let all = [&bs.out_of_plane, &bs.in_plane];
    let f_first = all
        .iter()
        .filter_map(|b| b.as_ref())
        .flat_map(|b| &b.gaps)
        .map(|g| g.upper_hz)
        .fold(f64::INFINITY, f64::min);
    let f_low = all.iter().find_map(|b| b.as_ref()).map_or(1.0, |b| {
        b.frequencies_hz.iter().filter_map(|f| f.get(3).copied()).fold(0.0, f64::max)
    });
    if f_first.is_finite() {
        3.0 * f_first
    } else {
        f_low.max(1.0)
    }
}

/// The band-diagram SVG of `bs` up to `f_max` Hz.
pub fn diagram(name: &str, bs: &BandStructure, f_max: f64) -> Result<String, PlotError> {
    let mut families = Vec::new();
    let mut ticks = Vec::new();
    for b in [&bs.out_of_plane, &bs.in_plane].into_iter().flatten() {
        let n_b = b.frequencies_hz.first().map_or(0, Vec::len);
        let on_path: Vec<(f64, &Vec<f64>)> = b
            .k_points
            .iter()
            .zip(&b.frequencies_hz)
            .filter(|(k, _)| k.path_s.is_finite())
            .map(|(k, f)| (k.path_s, f))
            .collect();
        let bands = (0..n_b).map(|n| on_path.iter().map(|(s, f)| (*s, f[n])).collect()).collect();
        let gaps = b.gaps.iter().map(|g| (g.lower_hz, g.upper_hz)).collect();
        families.push(BandFamily { label: b.polarisation.name().to_string(), bands, gaps });
        if ticks.is_empty() {
            ticks = b
                .k_points
                .iter()
                .filter_map(|k| k.label.map(|l| (k.path_s, l.to_string())))
                .collect();
        }
    }
    band_diagram_svg(&format!("Band diagram: {name}"), &families, &ticks, f_max)
}
