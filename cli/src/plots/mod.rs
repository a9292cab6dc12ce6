//! The command line's figures: its results turned into the plain data of the `plot` crate,
//! which draws every figure in one style. Here: a run's trace as series ([`xy`], [`derived`]),
//! the paper's Figs. 5 and 6 ([`paper_figures`]), panels against time or another x
//! ([`draw`], [`draw_xy`]; `simulate` draws Figs. 7 and 8 with them, `sweep` its summary),
//! and the stability figures ([`stability`]). The bench's scaling figure is `bench::plot`.

use sim::Trace;
use std::path::Path;

pub mod stability;

pub use plot::Panel;

/// Draws panels stacked vertically into one SVG file, against time.
pub fn draw(path: &Path, title: &str, panels: &[Panel]) -> Result<(), String> {
    plot::panels_svg(
        path,
        &plot::Panels {
            title,
            x_label: "t (s)",
            panels,
            legend: plot::PanelLegend::Inside,
        },
    )
    .map_err(String::from)
}

/// As [`draw`], with `x_label` on the x axes and one legend beside the panels for series
/// named alike in every panel; a series of a single point shows as a dot.
pub fn draw_xy(path: &Path, title: &str, x_label: &str, panels: &[Panel]) -> Result<(), String> {
    plot::panels_svg(
        path,
        &plot::Panels {
            title,
            x_label,
            panels,
            legend: plot::PanelLegend::Beside,
        },
    )
    .map_err(String::from)
}

/// `(t, column)` pairs of a trace.
pub fn xy(trace: &Trace, name: &str) -> Vec<(f64, f64)> {
    let t = trace.column("t_s").unwrap_or_default();
    let y = trace.column(name).unwrap_or_default();
    t.into_iter().zip(y).collect()
}

/// `(t, f(row))` for a function of several columns.
pub fn derived(trace: &Trace, names: &[String], f: impl Fn(&[f64]) -> f64) -> Vec<(f64, f64)> {
    let idx: Vec<usize> = names.iter().filter_map(|n| trace.position(n)).collect();
    let t = trace.position("t_s").unwrap_or(0);
    trace
        .rows()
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
