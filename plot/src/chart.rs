//! One chart on a drawing area: the axes (linear or log on each), the mesh, the layers of data
//! (lines, dashed guides, markers, crosses) and the legend. Every figure draws through here.

use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::axes::{short_number, visible};
use crate::style::{CROSS_PX, DOT_PX, FONT, LEGEND_ALPHA, LEGEND_PX};
use crate::{Corner, Scale};

/// How a layer marks its points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Marks {
    /// A line through the points; a lone point shows as a dot.
    Line,
    /// A line through the points and a dot at each.
    LineAndDots,
    /// A dashed line (a guide), no dots.
    Dashed,
    /// A cross at each point, no line.
    Crosses,
}

/// One set of points drawn in one colour; a named layer has a legend entry.
pub(crate) struct Layer<'a> {
    pub name: Option<&'a str>,
    pub points: &'a [(f64, f64)],
    pub colour: RGBAColor,
    pub width: u32,
    pub marks: Marks,
}

/// The axes of a chart: labels, scales and ranges.
pub(crate) struct Axes<'a> {
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x_scale: Scale,
    pub y_scale: Scale,
    pub x: (f64, f64),
    pub y: (f64, f64),
}

/// The frame around a chart: caption and its size, margin, room for the x labels.
pub(crate) struct Frame<'a> {
    pub caption: &'a str,
    pub caption_px: u32,
    pub margin: u32,
    pub x_label_area: u32,
}

/// Room for the y labels, px (the same in every chart).
const Y_LABEL_AREA: u32 = 70;

type Area<'b> = DrawingArea<SVGBackend<'b>, Shift>;

/// Draws a chart of `layers` into `area`, with a legend in `legend` when any layer is named.
pub(crate) fn draw(
    area: &Area<'_>,
    frame: &Frame<'_>,
    axes: &Axes<'_>,
    layers: &[Layer<'_>],
    legend: Option<Corner>,
) -> Result<(), String> {
    let mut b = ChartBuilder::on(area);
    b.caption(frame.caption, (FONT, frame.caption_px))
        .margin(frame.margin)
        .x_label_area_size(frame.x_label_area)
        .y_label_area_size(Y_LABEL_AREA);
    let ((x0, x1), (y0, y1)) = (axes.x, axes.y);
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    match (axes.x_scale, axes.y_scale) {
        (Scale::Linear, Scale::Linear) => {
            let c = b.build_cartesian_2d(x0..x1, y0..y1).map_err(e)?;
            fill(c, axes, layers, legend)
        }
        (Scale::Linear, Scale::Log) => {
            let c = b
                .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                .map_err(e)?;
            fill(c, axes, layers, legend)
        }
        (Scale::Log, Scale::Linear) => {
            let c = b
                .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                .map_err(e)?;
            fill(c, axes, layers, legend)
        }
        (Scale::Log, Scale::Log) => {
            let c = b
                .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                .map_err(e)?;
            fill(c, axes, layers, legend)
        }
    }
}

/// The mesh, the layers and the legend of a chart whose axes are built.
fn fill<'a, X, Y>(
    mut chart: ChartContext<'a, SVGBackend<'a>, Cartesian2d<X, Y>>,
    axes: &Axes<'_>,
    layers: &[Layer<'_>],
    legend: Option<Corner>,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let tick = |v: &f64| short_number(*v);
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(axes.x_label).y_desc(axes.y_label);
    // Log axes label their ticks as short numbers (plotters would print every digit).
    if axes.x_scale == Scale::Log {
        mesh.x_label_formatter(&tick);
    }
    if axes.y_scale == Scale::Log {
        mesh.y_label_formatter(&tick);
    }
    mesh.draw().map_err(e)?;
    let inside = |&(x, y): &(f64, f64)| {
        visible(x, axes.x_scale)
            && visible(y, axes.y_scale)
            && x >= axes.x.0
            && x <= axes.x.1
            && y >= axes.y.0
            && y <= axes.y.1
    };
    let mut named = false;
    for l in layers {
        let style = l.colour.stroke_width(l.width);
        let pts: Vec<(f64, f64)> = match l.marks {
            // Crosses outside the view would be drawn over the frame: drop them.
            Marks::Crosses => l.points.iter().copied().filter(inside).collect(),
            _ => l
                .points
                .iter()
                .copied()
                .filter(|&(x, y)| visible(x, axes.x_scale) && visible(y, axes.y_scale))
                .collect(),
        };
        let anno = match l.marks {
            Marks::Line | Marks::LineAndDots => chart
                .draw_series(LineSeries::new(pts.iter().copied(), style))
                .map_err(e)?,
            Marks::Dashed => chart
                .draw_series(DashedLineSeries::new(pts.iter().copied(), 6, 4, style))
                .map_err(e)?,
            Marks::Crosses => chart
                .draw_series(pts.iter().map(|&p| Cross::new(p, CROSS_PX, style)))
                .map_err(e)?,
        };
        if let Some(name) = l.name {
            named = true;
            if l.marks == Marks::Crosses {
                anno.label(name)
                    .legend(move |(x, y)| Cross::new((x + 10, y), CROSS_PX, style));
            } else {
                anno.label(name)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
            }
        }
        let dots = match l.marks {
            Marks::LineAndDots => true,
            Marks::Line => pts.len() == 1,
            Marks::Dashed | Marks::Crosses => false,
        };
        if dots {
            let fill = l.colour.filled();
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, DOT_PX, fill)))
                .map_err(e)?;
        }
    }
    if let (Some(corner), true) = (legend, named) {
        chart
            .configure_series_labels()
            .position(match corner {
                Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
                Corner::UpperRight => SeriesLabelPosition::UpperRight,
                Corner::MiddleRight => SeriesLabelPosition::MiddleRight,
            })
            .label_font((FONT, LEGEND_PX))
            .background_style(WHITE.mix(LEGEND_ALPHA))
            .border_style(BLACK)
            .draw()
            .map_err(e)?;
    }
    Ok(())
}

/// A legend drawn beside the charts: a short line in each colour and its name.
pub(crate) fn side_legend(area: &Area<'_>, entries: &[(&str, RGBAColor)]) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    for (k, (name, c)) in entries.iter().enumerate() {
        let y = 30 + 20 * k as i32;
        area.draw(&PathElement::new(
            vec![(8, y), (30, y)],
            c.stroke_width(crate::style::LINE_PX + 1),
        ))
        .map_err(e)?;
        area.draw(&Text::new(*name, (36, y - 7), (FONT, LEGEND_PX)))
            .map_err(e)?;
    }
    Ok(())
}
