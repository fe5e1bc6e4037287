//! SVG plots for the reports, drawn with `plotters` into strings (no files, no fonts needed: the
//! SVG backend emits `<text>` elements that the browser lays out).
//!
//! Owns the two figures of the replay report: the time history of a channel with the detected
//! events shaded, and a 1/3-octave velocity spectrum against criterion curves. Inputs are plain
//! numbers (and the figure data of `doc::figures`), so this module depends on nothing else.

use crate::doc::figures::Curve;
use plotters::prelude::*;

/// Errors while drawing (plotters' errors are stringly typed).
#[derive(Debug, thiserror::Error)]
#[error("plot {title:?}: {message}")]
pub struct PlotError {
    pub title: String,
    pub message: String,
}

fn perr<E: std::fmt::Display>(title: &str) -> impl Fn(E) -> PlotError + '_ {
    move |e| PlotError { title: title.to_string(), message: e.to_string() }
}

/// A shaded time span on the time-history plot (an event window).
#[derive(Debug, Clone)]
pub struct Span {
    pub t0_s: f64,
    pub t1_s: f64,
    pub label: String,
    /// Whether the span is a normal pass-by (blue) or an odd one (too short/long: grey).
    pub normal: bool,
}

/// Time history as a min/max envelope per pixel column: `t_s[i]`, `lo[i]`, `hi[i]` in m/s².
pub fn time_history_svg(
    title: &str,
    t_s: &[f64],
    lo: &[f64],
    hi: &[f64],
    spans: &[Span],
) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 320)).into_drawing_area();
        root.fill(&WHITE).map_err(perr(title))?;
        let t_max = t_s.last().copied().unwrap_or(1.0).max(1e-3);
        let amp = lo.iter().chain(hi).fold(0.0f64, |m, v| m.max(v.abs())).max(1e-9) * 1.1;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t_max, -amp..amp)
            .map_err(perr(title))?;
        chart
            .configure_mesh()
            .x_desc("time since start of record (s)")
            .y_desc("acceleration (m/s²)")
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(perr(title))?;
        for s in spans {
            let colour = if s.normal { BLUE.mix(0.15) } else { BLACK.mix(0.12) };
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(s.t0_s, -amp), (s.t1_s, amp)],
                    colour.filled(),
                )))
                .map_err(perr(title))?;
            chart
                .draw_series(std::iter::once(Text::new(
                    s.label.clone(),
                    (s.t0_s, amp * 0.92),
                    ("sans-serif", 13).into_font().color(&BLACK),
                )))
                .map_err(perr(title))?;
        }
        // Envelope: a vertical segment per column from lo to hi.
        chart
            .draw_series(t_s.iter().zip(lo.iter().zip(hi)).map(|(&t, (&l, &h))| {
                PathElement::new(vec![(t, l), (t, h)], RGBColor(30, 30, 30).stroke_width(1))
            }))
            .map_err(perr(title))?;
        root.present().map_err(perr(title))?;
    }
    Ok(svg)
}

/// A tick label with about three significant digits and no trailing zeros (0.05, 1.25, 250).
fn sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let mag = v.abs().log10().floor().clamp(-20.0, 20.0) as i32;
    let digits = (2 - mag).clamp(0, 9) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// 1/3-octave RMS velocity spectrum (µm/s per band at its exact centre) against curves.
/// `unresolved[i]` marks bands the method could not resolve (drawn hollow).
pub fn band_spectrum_svg(
    title: &str,
    centers_hz: &[f64],
    velocity_um_s: &[f64],
    unresolved: &[bool],
    curves: &[Curve],
) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(perr(title))?;
        let f_lo = centers_hz.first().copied().unwrap_or(1.0).min(1.0) * 0.85;
        let f_hi = centers_hz.last().copied().unwrap_or(100.0).max(80.0) * 1.15;
        let positive = velocity_um_s.iter().copied().filter(|v| *v > 0.0 && v.is_finite());
        let v_min = positive.clone().fold(f64::INFINITY, f64::min);
        let v_max = positive.fold(0.0f64, f64::max);
        let c_min =
            curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)).fold(f64::INFINITY, f64::min);
        let c_max = curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)).fold(0.0f64, f64::max);
        let y_lo = v_min.min(c_min).clamp(1e-6, 1.0) * 0.5;
        let y_hi = v_max.max(c_max).max(y_lo * 10.0) * 2.0;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 17))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((f_lo..f_hi).log_scale(), (y_lo..y_hi).log_scale())
            .map_err(perr(title))?;
        chart
            .configure_mesh()
            .x_desc("1/3-octave band centre frequency (Hz)")
            .y_desc("RMS velocity (µm/s)")
            .light_line_style(WHITE.mix(0.0))
            .x_label_formatter(&|v| sig(*v))
            .y_label_formatter(&|v| sig(*v))
            .draw()
            .map_err(perr(title))?;
        let palette =
            [RED, MAGENTA, RGBColor(230, 120, 0), RGBColor(0, 140, 0), CYAN, RGBColor(120, 60, 0)];
        for (i, c) in curves.iter().enumerate() {
            let colour = palette[i % palette.len()];
            chart
                .draw_series(LineSeries::new(c.points.iter().copied(), colour.stroke_width(2)))
                .map_err(perr(title))?
                .label(c.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
                });
        }
        let pts: Vec<(f64, f64, bool)> = centers_hz
            .iter()
            .zip(velocity_um_s)
            .zip(unresolved)
            .filter(|((_, v), _)| **v > 0.0 && v.is_finite())
            .map(|((f, v), u)| (*f, *v, *u))
            .collect();
        chart
            .draw_series(LineSeries::new(pts.iter().map(|p| (p.0, p.1)), BLUE.stroke_width(2)))
            .map_err(perr(title))?
            .label("measured")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLUE.stroke_width(2)));
        chart
            .draw_series(pts.iter().map(|&(f, v, u)| {
                let style = if u { BLUE.stroke_width(1) } else { BLUE.filled() };
                Circle::new((f, v), 4, style)
            }))
            .map_err(perr(title))?;
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(perr(title))?;
        root.present().map_err(perr(title))?;
    }
    Ok(svg)
}

/// One series of a line chart.
#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// Axis scale of a line chart.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log,
}

/// A general line chart (model predictions: force spectra, time histories, band levels).
/// Non-finite points, and non-positive ones on a log axis, are skipped.
pub fn line_chart_svg(
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[Series],
    x_scale: Scale,
    y_scale: Scale,
) -> Result<String, PlotError> {
    let ok = |v: f64, sc: Scale| v.is_finite() && (sc == Scale::Linear || v > 0.0);
    let pts: Vec<Vec<(f64, f64)>> = series
        .iter()
        .map(|s| {
            s.points.iter().copied().filter(|p| ok(p.0, x_scale) && ok(p.1, y_scale)).collect()
        })
        .collect();
    let all = pts.iter().flatten();
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return Err(PlotError { title: title.to_string(), message: "no finite points".into() });
    }
    let pad = |lo: f64, hi: f64, sc: Scale| -> (f64, f64) {
        match sc {
            Scale::Log => (lo / 1.3, hi * 1.3),
            Scale::Linear => {
                let d = (hi - lo).abs().max(hi.abs() * 1e-3).max(1e-12);
                (lo - 0.05 * d, hi + 0.05 * d)
            }
        }
    };
    let (x0, x1) = pad(x0, x1, x_scale);
    let (y0, y1) = pad(y0, y1, y_scale);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 400)).into_drawing_area();
        root.fill(&WHITE).map_err(perr(title))?;
        let palette = [BLUE, RED, RGBColor(0, 140, 0), MAGENTA, RGBColor(230, 120, 0), CYAN, BLACK];
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(x_desc)
                    .y_desc(y_desc)
                    .light_line_style(WHITE.mix(0.0))
                    .x_label_formatter(&|v| sig(*v))
                    .y_label_formatter(&|v| sig(*v))
                    .draw()
                    .map_err(perr(title))?;
                let mut data_i = 0;
                for (s, p) in series.iter().zip(&pts) {
                    // Criterion curves ("VC-…") are thin grey references, darker for the
                    // stricter classes, so they never share a colour with a prediction.
                    let (colour, width) =
                        match s.label.strip_prefix("VC-").and_then(|c| c.bytes().next()) {
                            Some(c) => {
                                let g = 180 - 20 * c.saturating_sub(b'A').min(6);
                                (RGBColor(g, g, g), 1)
                            }
                            None => {
                                data_i += 1;
                                (palette[(data_i - 1) % palette.len()], 2)
                            }
                        };
                    chart
                        .draw_series(LineSeries::new(p.iter().copied(), colour.stroke_width(width)))
                        .map_err(perr(title))?
                        .label(s.label.clone())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(width))
                        });
                }
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .position(SeriesLabelPosition::UpperRight)
                    .draw()
                    .map_err(perr(title))?;
            }};
        }
        let mut b = ChartBuilder::on(&root);
        b.caption(title, ("sans-serif", 17)).margin(10).x_label_area_size(40).y_label_area_size(70);
        match (x_scale, y_scale) {
            (Scale::Linear, Scale::Linear) => {
                draw!(b.build_cartesian_2d(x0..x1, y0..y1).map_err(perr(title))?)
            }
            (Scale::Log, Scale::Linear) => {
                draw!(b.build_cartesian_2d((x0..x1).log_scale(), y0..y1).map_err(perr(title))?)
            }
            (Scale::Linear, Scale::Log) => {
                draw!(b.build_cartesian_2d(x0..x1, (y0..y1).log_scale()).map_err(perr(title))?)
            }
            (Scale::Log, Scale::Log) => draw!(b
                .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                .map_err(perr(title))?),
        }
        root.present().map_err(perr(title))?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels() {
        assert_eq!(sig(0.05), "0.05");
        assert_eq!(sig(1.25), "1.25");
        assert_eq!(sig(250.0), "250");
        assert_eq!(sig(12.589), "12.6");
        assert_eq!(sig(0.001234), "0.00123");
        assert_eq!(sig(0.0), "0");
        assert_eq!(sig(-0.5), "-0.5");
    }

    #[test]
    fn plots_render_to_svg_with_content() {
        let t: Vec<f64> = (0..500).map(|i| i as f64 * 0.1).collect();
        let lo: Vec<f64> = t.iter().map(|x| -(x * 0.3).sin().abs() * 0.01).collect();
        let hi: Vec<f64> = lo.iter().map(|v| -v).collect();
        let spans = [Span { t0_s: 10.0, t1_s: 20.0, label: "E1".into(), normal: true }];
        let s = time_history_svg("test history", &t, &lo, &hi, &spans).unwrap();
        assert!(s.starts_with("<svg") && s.contains("test history") && s.contains("E1"));
        assert!(s.matches("<polyline").count() + s.matches("<line").count() >= 500);

        let f = [1.0, 1.26, 1.58, 2.0, 2.5];
        let v = [3.0, 4.0, 5.0, 0.0, 2.0];
        let c = [Curve { label: "VC-A".into(), points: vec![(1.0, 50.0), (80.0, 50.0)] }];
        let s = band_spectrum_svg("spec", &f, &v, &[false, true, false, false, false], &c).unwrap();
        assert!(s.contains("VC-A") && s.contains("measured"));
        // Four positive points drawn as circles (the zero band is skipped).
        assert_eq!(s.matches("<circle").count(), 4);
    }

    #[test]
    fn line_chart_all_scales_and_errors() {
        let a = Series {
            label: "a".into(),
            points: (1..50).map(|i| (i as f64, (i as f64).sqrt())).collect(),
        };
        let b =
            Series { label: "b".into(), points: vec![(1.0, -1.0), (f64::NAN, 2.0), (10.0, 3.0)] };
        for (xs, ys) in [
            (Scale::Linear, Scale::Linear),
            (Scale::Log, Scale::Linear),
            (Scale::Linear, Scale::Log),
            (Scale::Log, Scale::Log),
        ] {
            let s = line_chart_svg("chart", "x", "y", &[a.clone(), b.clone()], xs, ys).unwrap();
            // plotters puts each text on its own line inside <text>.
            assert!(
                s.contains("\nchart\n") && s.contains("\na\n") && s.contains("\nb\n"),
                "{xs:?} {ys:?}"
            );
            assert!(s.matches("<polyline").count() >= 2);
        }
        let empty = Series { label: "e".into(), points: vec![(0.0, 0.0)] };
        assert!(line_chart_svg("t", "x", "y", &[empty], Scale::Log, Scale::Log).is_err());
    }
}
