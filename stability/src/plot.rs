//! SVG plots: root loci in the style of the paper's Figs. 2 and 3 (Re λ against Im λ, one
//! marker per eigenvalue, coloured from blue at the first sweep value to red at the last),
//! a zoom on the slow modes near the origin, and line plots for the trade-off studies.

use plotters::prelude::*;
use std::path::Path;

use crate::root_locus::SweepResult;
use crate::Error;

fn plot_err<E: std::fmt::Display>(e: E) -> Error {
    Error::Plot(e.to_string())
}

/// A sweep value for a label: four significant digits, no trailing zeros.
fn fmt_value(v: f64) -> String {
    let s = format!(
        "{:.*}",
        (3 - v.abs().max(1e-300).log10().floor() as i32).max(0) as usize,
        v
    );
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Blue → red as `t` goes 0 → 1.
fn ramp(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    RGBColor(lerp(20.0, 220.0), lerp(80.0, 30.0), lerp(230.0, 40.0))
}

/// Which part of the plane a root-locus plot shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// Every eigenvalue.
    All,
    /// The slow modes: eigenvalues within 5 % of the largest magnitude.
    Slow,
}

fn bounds(pts: &[(f64, f64)], view: View) -> Option<(f64, f64, f64, f64)> {
    let max_abs = pts.iter().fold(0.0f64, |m, p| m.max(p.0.hypot(p.1)));
    if max_abs.is_nan() || max_abs <= 0.0 {
        return None;
    }
    let sel: Vec<&(f64, f64)> = match view {
        View::All => pts.iter().collect(),
        View::Slow => pts
            .iter()
            .filter(|p| p.0.hypot(p.1) <= 0.05 * max_abs)
            .collect(),
    };
    let re_min = sel.iter().fold(0.0f64, |m, p| m.min(p.0));
    let re_max = sel.iter().fold(0.0f64, |m, p| m.max(p.0));
    let im_max = sel.iter().fold(0.0f64, |m, p| m.max(p.1.abs()));
    let span = (re_max - re_min).max(1e-9);
    let x0 = re_min - 0.08 * span;
    let x1 = re_max + 0.08 * span;
    let y = (im_max * 1.15).max(0.25 * span);
    Some((x0, x1, -y, y))
}

/// Writes a root locus of `res` to `path`.
pub fn root_locus_svg(res: &SweepResult, path: &Path, view: View) -> Result<(), Error> {
    let all: Vec<(f64, f64)> = res
        .points
        .iter()
        .flat_map(|p| p.eigenvalues.iter().map(|e| (e[0], e[1])))
        .collect();
    let (x0, x1, y0, y1) = bounds(&all, view).unwrap_or((-1.0, 0.1, -1.0, 1.0));
    let root = SVGBackend::new(path, (900, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let what = match res.sweep {
        crate::root_locus::SweepKind::Load => "resistive load",
        crate::root_locus::SweepKind::Wc => "w_c",
    };
    let (first, last) = match (res.points.first(), res.points.last()) {
        (Some(a), Some(b)) => (a.value, b.value),
        _ => (0.0, 0.0),
    };
    let caption = format!(
        "Root locus, {what} {} → {} {} ({} model{}{})",
        fmt_value(first),
        fmt_value(last),
        res.unit,
        res.model.name(),
        if res.lossless {
            ", lossless filters"
        } else {
            ""
        },
        if view == View::Slow {
            ", slow modes"
        } else {
            ""
        }
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc("Re λ (1/s)")
        .y_desc("Im λ (rad/s)")
        .draw()
        .map_err(plot_err)?;
    chart
        .draw_series(LineSeries::new(vec![(0.0, y0), (0.0, y1)], BLACK.mix(0.3)))
        .map_err(plot_err)?;
    let n = res.points.len().max(2) as f64 - 1.0;
    let marks = [0, res.points.len() / 2, res.points.len().saturating_sub(1)];
    for (k, p) in res.points.iter().enumerate() {
        let c = ramp(k as f64 / n);
        let pts: Vec<(f64, f64)> = p
            .eigenvalues
            .iter()
            .map(|e| (e[0], e[1]))
            .filter(|&(x, y)| x >= x0 && x <= x1 && y >= y0 && y <= y1)
            .collect();
        let s = chart
            .draw_series(
                pts.into_iter()
                    .map(|xy| Cross::new(xy, 5, c.stroke_width(2))),
            )
            .map_err(plot_err)?;
        if marks.contains(&k) {
            s.label(format!("{} {}", fmt_value(p.value), res.unit))
                .legend(move |(x, y)| Cross::new((x + 10, y), 5, c.stroke_width(2)));
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(plot_err)?;
    root.present().map_err(plot_err)
}

/// One line of a line plot: name and points.
pub type Line = (String, Vec<(f64, f64)>);

/// Writes a line plot (markers at the points) to `path`; `log_y` puts the y axis on a log
/// scale (non-positive values are dropped).
pub fn line_plot_svg(
    path: &Path,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    lines: &[Line],
    log_y: bool,
) -> Result<(), Error> {
    let pts: Vec<(f64, f64)> = lines
        .iter()
        .flat_map(|l| l.1.iter().cloned())
        .filter(|p| p.0.is_finite() && p.1.is_finite() && (!log_y || p.1 > 0.0))
        .collect();
    if pts.is_empty() {
        return Err(Error::Plot(format!("{title}: nothing to plot")));
    }
    let (mut x0, mut x1) = pts
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (mut y0, mut y1) = pts
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    if x1 <= x0 {
        x0 -= 0.5;
        x1 += 0.5;
    }
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let colors = [
        RGBColor(20, 80, 230),
        RGBColor(220, 30, 40),
        RGBColor(30, 150, 60),
        RGBColor(160, 60, 180),
        RGBColor(230, 140, 20),
        RGBColor(40, 40, 40),
    ];
    macro_rules! draw {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(x_desc)
                .y_desc(y_desc)
                .draw()
                .map_err(plot_err)?;
            for (k, (name, l)) in lines.iter().enumerate() {
                let c = colors[k % colors.len()];
                let data: Vec<(f64, f64)> = l
                    .iter()
                    .cloned()
                    .filter(|p| p.0.is_finite() && p.1.is_finite() && (!log_y || p.1 > 0.0))
                    .collect();
                chart
                    .draw_series(LineSeries::new(data.clone(), c.stroke_width(2)))
                    .map_err(plot_err)?
                    .label(name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
                chart
                    .draw_series(data.into_iter().map(|p| Circle::new(p, 3, c.filled())))
                    .map_err(plot_err)?;
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(plot_err)?;
        }};
    }
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70);
    if log_y {
        y0 /= 1.5;
        y1 *= 1.5;
        draw!(builder
            .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
            .map_err(plot_err)?);
    } else {
        let pad = 0.08 * (y1 - y0).max(1e-12);
        y0 -= pad;
        y1 += pad;
        draw!(builder
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(plot_err)?);
    }
    root.present().map_err(plot_err)
}
