//! SVG figures in the style of the paper's Figs. 5–8 from a recorded trace.

use plotters::prelude::*;
use sim::Trace;
use std::path::Path;

/// One panel: title, y label, and named series (x, y).
pub struct Panel {
    pub title: String,
    pub y_label: String,
    pub series: Vec<(String, Vec<(f64, f64)>)>,
}

const COLOURS: [RGBColor; 12] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(0, 0, 128),
    RGBColor(0, 128, 128),
];

fn range(series: &[(String, Vec<(f64, f64)>)]) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for (_, pts) in series {
        for &(a, b) in pts {
            if a.is_finite() && b.is_finite() {
                x = (x.0.min(a), x.1.max(a));
                y = (y.0.min(b), y.1.max(b));
            }
        }
    }
    if !x.0.is_finite() {
        x = (0.0, 1.0);
        y = (0.0, 1.0);
    }
    if x.1 <= x.0 {
        x.1 = x.0 + 1.0;
    }
    let pad = if y.1 > y.0 {
        0.05 * (y.1 - y.0)
    } else {
        0.5 * y.0.abs().max(1e-9)
    };
    ((x.0, x.1), (y.0 - pad, y.1 + pad))
}

/// Draws panels stacked vertically into one SVG file, against time.
pub fn draw(path: &Path, title: &str, panels: &[Panel]) -> Result<(), String> {
    render(path, title, "t (s)", panels, false)
}

/// As [`draw`], with `x_label` on the x axes and one legend beside the panels for series
/// named alike in every panel; a series of a single point shows as a dot.
pub fn draw_xy(path: &Path, title: &str, x_label: &str, panels: &[Panel]) -> Result<(), String> {
    render(path, title, x_label, panels, true)
}

fn render(
    path: &Path,
    title: &str,
    x_label: &str,
    panels: &[Panel],
    side_legend: bool,
) -> Result<(), String> {
    let h = 40 + 260 * panels.len() as u32;
    let legend_w = if side_legend { 300 } else { 0 };
    let root = SVGBackend::new(path, (900 + legend_w, h)).into_drawing_area();
    let err = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (top, body) = root.split_vertically(40);
    top.titled(title, ("sans-serif", 20)).map_err(|e| err(&e))?;
    let (body, legend) = body.split_horizontally(900);
    if side_legend {
        let names = panels.first().map_or(&[][..], |p| &p.series[..]);
        for (k, (name, _)) in names.iter().enumerate() {
            let c = COLOURS[k % COLOURS.len()];
            let y = 30 + 20 * k as i32;
            legend
                .draw(&PathElement::new(vec![(8, y), (30, y)], c.stroke_width(3)))
                .map_err(|e| err(&e))?;
            legend
                .draw(&Text::new(name.as_str(), (36, y - 7), ("sans-serif", 13)))
                .map_err(|e| err(&e))?;
        }
    }
    let areas = body.split_evenly((panels.len(), 1));
    for (area, p) in areas.iter().zip(panels) {
        let ((x0, x1), (y0, y1)) = range(&p.series);
        let mut chart = ChartBuilder::on(area)
            .caption(&p.title, ("sans-serif", 15))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(p.y_label.as_str())
            .draw()
            .map_err(|e| err(&e))?;
        for (k, (name, pts)) in p.series.iter().enumerate() {
            let c = COLOURS[k % COLOURS.len()];
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
                .map_err(|e| err(&e))?
                .label(name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
            if pts.len() == 1 {
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))
                    .map_err(|e| err(&e))?;
            }
        }
        if p.series.len() > 1 && !side_legend {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(|e| err(&e))?;
        }
    }
    root.present().map_err(|e| err(&e))
}

/// `(t, column)` pairs of a trace.
pub fn xy(trace: &Trace, name: &str) -> Vec<(f64, f64)> {
    let t = trace.column("t_s").unwrap_or_default();
    let y = trace.column(name).unwrap_or_default();
    t.into_iter().zip(y).collect()
}

/// `(t, f(row))` for a function of several columns.
pub fn derived(trace: &Trace, names: &[String], f: impl Fn(&[f64]) -> f64) -> Vec<(f64, f64)> {
    let idx: Vec<usize> = names
        .iter()
        .filter_map(|n| trace.names.iter().position(|m| m == n))
        .collect();
    let t = trace.names.iter().position(|m| m == "t_s").unwrap_or(0);
    trace
        .rows
        .iter()
        .map(|r| {
            let v: Vec<f64> = idx.iter().map(|&k| r[k]).collect();
            (r[t], f(&v))
        })
        .collect()
}

/// Figs. 5 and 6 of the paper for a run of `n` DGs with `h` (Hz/p.u.) and `s_base` (VA):
/// loads, frequencies, `(h/φ_i)·P_i/S_base`, active and reactive sharing, sharing ratios.
pub fn paper_figures(
    dir: &Path,
    trace: &Trace,
    names: &[String],
    h: f64,
    s_base: f64,
    label: &str,
) -> Result<Vec<String>, String> {
    let n = names.len();
    let per = |key: &str| -> Vec<(String, Vec<(f64, f64)>)> {
        (1..=n)
            .map(|i| (names[i - 1].clone(), xy(trace, &format!("{key}_{i}"))))
            .collect()
    };
    let hp: Vec<(String, Vec<(f64, f64)>)> = (1..=n)
        .map(|i| {
            let cols = [format!("p_w_{i}"), format!("phi_{i}")];
            (
                names[i - 1].clone(),
                derived(trace, &cols, |v| h / v[1].max(1e-12) * v[0] / s_base),
            )
        })
        .collect();
    let ratio = |key: &str| -> Vec<(String, Vec<(f64, f64)>)> {
        (1..=n)
            .map(|i| {
                let cols = [format!("{key}_{i}"), format!("{key}_1")];
                (
                    format!("{}/{}", names[i - 1], names[0]),
                    derived(trace, &cols, |v| v[0] / v[1]),
                )
            })
            .collect()
    };
    let f5 = dir.join("fig5_active_power_and_frequency.svg");
    draw(
        &f5,
        &format!("Fig. 5 — active power and frequency ({label})"),
        &[
            Panel {
                title: "(a) total active load".into(),
                y_label: "P_load (W)".into(),
                series: vec![("P_load".into(), xy(trace, "p_load_w"))],
            },
            Panel {
                title: "(b) frequency of every DG".into(),
                y_label: "f (Hz)".into(),
                series: per("f_hz"),
            },
            Panel {
                title: "(c) (h/φ_i)·P_i / S_base: equal when synchronised".into(),
                y_label: "Hz".into(),
                series: hp,
            },
            Panel {
                title: "(d) active power sharing".into(),
                y_label: "P_i (W)".into(),
                series: per("p_w"),
            },
        ],
    )?;
    let f6 = dir.join("fig6_reactive_power_sharing.svg");
    draw(
        &f6,
        &format!("Fig. 6 — reactive power and sharing ratios ({label})"),
        &[
            Panel {
                title: "(a) reactive load".into(),
                y_label: "Q_load (var)".into(),
                series: vec![("Q_load".into(), xy(trace, "q_load_var"))],
            },
            Panel {
                title: "(b) reactive power sharing".into(),
                y_label: "Q_i (var)".into(),
                series: per("q_var"),
            },
            Panel {
                title: "(c) ratio of reactive power to DG 1's".into(),
                y_label: "Q_i/Q_1".into(),
                series: ratio("q_var"),
            },
            Panel {
                title: "(d) ratio of active power to DG 1's".into(),
                y_label: "P_i/P_1".into(),
                series: ratio("p_w"),
            },
        ],
    )?;
    Ok(vec![f5.display().to_string(), f6.display().to_string()])
}
