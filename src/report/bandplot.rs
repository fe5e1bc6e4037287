//! The band-diagram SVG (as the paper's Figs. 12 and 16): band frequencies along Γ–X–M–Γ, one
//! colour per polarisation, gaps shaded, the symmetry points marked. Plain numbers in, an SVG
//! string out (plotters), so it depends on nothing of the model.

use plotters::prelude::*;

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
        let colours = [RGBColor(20, 60, 200), RGBColor(210, 40, 30), RGBColor(0, 140, 0)];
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
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(|e| perr(&e))?;
        root.present().map_err(|e| perr(&e))?;
    }
    Ok(svg)
}
