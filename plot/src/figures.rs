//! The kinds of figure, each written to one SVG file: stacked panels against a shared x axis,
//! a line chart, a root locus.

use plotters::prelude::*;
use std::path::Path;

use crate::axes::range;
use crate::chart::{self, Axes, Frame, Layer, Marks};
use crate::style::{
    colour, ramp, CAPTION_PX, CHART_SIZE, FONT, GUIDE_ALPHA, GUIDE_PX, LINE_PX, LOCUS_SIZE,
    PANEL_HEIGHT, PANEL_WIDTH, SIDE_LEGEND_WIDTH, TITLE_BAND, TITLE_PX,
};
use crate::{Corner, Error, Panel, Scale, Series};

/// Where the legend of a panel figure goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PanelLegend {
    /// In each panel that has more than one series.
    Inside,
    /// Once, beside the panels, for series named alike in every panel (the first panel's).
    Beside,
}

/// Panels stacked vertically, one x label for all: `title` above them.
pub struct Panels<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub panels: &'a [Panel],
    pub legend: PanelLegend,
}

/// Writes a panel figure to `path`; each series is a line (a lone point a dot).
pub fn panels_svg(path: &Path, fig: &Panels<'_>) -> Result<(), Error> {
    let err = |e: String| Error::at(path, e);
    let beside = fig.legend == PanelLegend::Beside;
    let height = TITLE_BAND + PANEL_HEIGHT * fig.panels.len() as u32;
    let width = PANEL_WIDTH + if beside { SIDE_LEGEND_WIDTH } else { 0 };
    let root = SVGBackend::new(path, (width, height)).into_drawing_area();
    let e = |e: DrawingAreaErrorKind<_>| err(e.to_string());
    root.fill(&WHITE).map_err(e)?;
    let (top, body) = root.split_vertically(TITLE_BAND);
    top.titled(fig.title, (FONT, TITLE_PX)).map_err(e)?;
    let (body, side) = body.split_horizontally(PANEL_WIDTH);
    if beside {
        let names = fig.panels.first().map_or(&[][..], |p| &p.series[..]);
        let entries: Vec<(&str, RGBAColor)> = names
            .iter()
            .enumerate()
            .map(|(k, (name, _))| (name.as_str(), colour(k).to_rgba()))
            .collect();
        chart::side_legend(&side, &entries).map_err(err)?;
    }
    let areas = body.split_evenly((fig.panels.len(), 1));
    for (area, p) in areas.iter().zip(fig.panels) {
        let pts = || p.series.iter().flat_map(|s| s.1.iter());
        let (x, y) = match (
            range(pts().map(|q| q.0), Scale::Linear, false),
            range(pts().map(|q| q.1), Scale::Linear, true),
        ) {
            (Some(x), Some(y)) => (x, y),
            _ => ((0.0, 1.0), (0.0, 1.0)),
        };
        let named = !beside && p.series.len() > 1;
        let layers: Vec<Layer<'_>> = p
            .series
            .iter()
            .enumerate()
            .map(|(k, (name, pts))| Layer {
                name: named.then_some(name.as_str()),
                points: pts,
                colour: colour(k).to_rgba(),
                width: LINE_PX,
                marks: Marks::Line,
            })
            .collect();
        chart::draw(
            area,
            &Frame {
                caption: &p.title,
                caption_px: CAPTION_PX,
                margin: 8,
                x_label_area: 30,
            },
            &Axes {
                x_label: fig.x_label,
                y_label: &p.y_label,
                x_scale: Scale::Linear,
                y_scale: Scale::Linear,
                x,
                y,
            },
            &layers,
            Some(Corner::MiddleRight),
        )
        .map_err(err)?;
    }
    root.present().map_err(e)
}

/// A dashed reference line drawn lighter in the colour of `lines[line]` (e.g. a slope to
/// compare a measured line with).
pub struct Guide {
    pub line: usize,
    pub series: Series,
}

/// One chart of lines with a dot at every point.
pub struct LineChart<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x_scale: Scale,
    pub y_scale: Scale,
    /// The x axis' range; `None`: the lines' (unpadded).
    pub x_range: Option<(f64, f64)>,
    pub lines: &'a [Series],
    /// Guides do not widen the axes.
    pub guides: &'a [Guide],
    pub legend: Corner,
}

/// Writes a line chart to `path`. Points an axis cannot show (non-finite; on a log axis
/// non-positive) are left out; a chart with none left is an error.
pub fn lines_svg(path: &Path, fig: &LineChart<'_>) -> Result<(), Error> {
    let err = |e: String| Error::at(path, e);
    let pts = || fig.lines.iter().flat_map(|s| s.1.iter());
    let shown = |&&(x, y): &&(f64, f64)| {
        crate::axes::visible(x, fig.x_scale) && crate::axes::visible(y, fig.y_scale)
    };
    let (x, y) = match (
        fig.x_range
            .or_else(|| range(pts().filter(shown).map(|q| q.0), fig.x_scale, false)),
        range(pts().filter(shown).map(|q| q.1), fig.y_scale, true),
    ) {
        (Some(x), Some(y)) => (x, y),
        _ => return Err(err(format!("{}: nothing to plot", fig.title))),
    };
    let mut layers: Vec<Layer<'_>> = fig
        .lines
        .iter()
        .enumerate()
        .map(|(k, (name, pts))| Layer {
            name: Some(name.as_str()),
            points: pts,
            colour: colour(k).to_rgba(),
            width: LINE_PX,
            marks: Marks::LineAndDots,
        })
        .collect();
    layers.extend(fig.guides.iter().map(|g| Layer {
        name: Some(g.series.0.as_str()),
        points: &g.series.1,
        colour: colour(g.line).mix(GUIDE_ALPHA),
        width: GUIDE_PX,
        marks: Marks::Dashed,
    }));
    single_chart(
        path,
        CHART_SIZE,
        fig.title,
        &Axes {
            x_label: fig.x_label,
            y_label: fig.y_label,
            x_scale: fig.x_scale,
            y_scale: fig.y_scale,
            x,
            y,
        },
        &layers,
        fig.legend,
    )
}

/// Writes one chart filling a canvas of `size` to `path`, `title` above it.
fn single_chart(
    path: &Path,
    size: (u32, u32),
    title: &str,
    axes: &Axes<'_>,
    layers: &[Layer<'_>],
    legend: Corner,
) -> Result<(), Error> {
    let err = |e: String| Error::at(path, e);
    let root = SVGBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let frame = Frame {
        caption: title,
        caption_px: TITLE_PX,
        margin: 15,
        x_label_area: 45,
    };
    chart::draw(&root, &frame, axes, layers, Some(legend)).map_err(err)?;
    root.present().map_err(|e| err(e.to_string()))
}

/// Which part of the complex plane a root locus shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// Every eigenvalue.
    All,
    /// The slow modes: eigenvalues within 5 % of the largest magnitude.
    Slow,
}

/// The eigenvalues at one value of a sweep; a labelled step has a legend entry.
pub struct LocusStep {
    pub label: Option<String>,
    /// `(Re λ, Im λ)`, 1/s and rad/s.
    pub eigenvalues: Vec<(f64, f64)>,
}

/// A root locus: a cross per eigenvalue, coloured blue at the first step to red at the last
/// (the style of the paper's Figs. 2 and 3), the imaginary axis drawn in grey.
pub struct RootLocus<'a> {
    pub title: &'a str,
    pub steps: &'a [LocusStep],
    pub view: View,
}

/// The view of a root locus: `(re_min, re_max, im_min, im_max)` around the selected
/// eigenvalues and the origin, `None` for no eigenvalue.
fn locus_bounds(pts: &[(f64, f64)], view: View) -> Option<(f64, f64, f64, f64)> {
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
    let y = (im_max * 1.15).max(0.25 * span);
    Some((re_min - 0.08 * span, re_max + 0.08 * span, -y, y))
}

/// Writes a root locus to `path`.
pub fn root_locus_svg(path: &Path, fig: &RootLocus<'_>) -> Result<(), Error> {
    let all: Vec<(f64, f64)> = fig
        .steps
        .iter()
        .flat_map(|s| s.eigenvalues.iter().copied())
        .collect();
    let (x0, x1, y0, y1) = locus_bounds(&all, fig.view).unwrap_or((-1.0, 0.1, -1.0, 1.0));
    let axis = [(0.0, y0), (0.0, y1)];
    let mut layers = vec![Layer {
        name: None,
        points: &axis,
        colour: BLACK.mix(0.3),
        width: 1,
        marks: Marks::Line,
    }];
    let last = fig.steps.len().max(2) as f64 - 1.0;
    layers.extend(fig.steps.iter().enumerate().map(|(k, s)| Layer {
        name: s.label.as_deref(),
        points: &s.eigenvalues,
        colour: ramp(k as f64 / last).to_rgba(),
        width: LINE_PX,
        marks: Marks::Crosses,
    }));
    single_chart(
        path,
        LOCUS_SIZE,
        fig.title,
        &Axes {
            x_label: "Re λ (1/s)",
            y_label: "Im λ (rad/s)",
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            x: (x0, x1),
            y: (y0, y1),
        },
        &layers,
        Corner::UpperLeft,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slow_view_zooms_on_the_modes_near_the_origin() {
        let pts = [(-1000.0, 300.0), (-1.0, 0.5), (-2.0, -0.5), (0.0, 0.0)];
        let (a0, a1, _, ay) = locus_bounds(&pts, View::All).unwrap();
        let (s0, s1, _, sy) = locus_bounds(&pts, View::Slow).unwrap();
        assert!(a0 < -1000.0 && a1 > 0.0 && ay > 300.0);
        assert!(s0 < -2.0 && s0 > -3.0 && s1 > 0.0 && sy < 1.0);
        assert_eq!(locus_bounds(&[(0.0, 0.0)], View::All), None);
    }
}
