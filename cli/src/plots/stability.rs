//! The stability figures, from the stability crate's results: the root loci of a sweep (the
//! paper's Figs. 2 and 3) with a zoom on the slow modes, and the charts of the trade-off
//! report. Each writer also has the stability crate write the JSON behind its figures.

use design::Config;
use plot::{short_number, Corner, LineChart, LocusStep, RootLocus, Scale, Series, View};
use stability::report::{TradeoffReport, RECOMMENDED};
use stability::tradeoff::{ExtensionStudy, HTradeoff, PfTradeoff};
use stability::{SweepKind, SweepResult};
use std::path::{Path, PathBuf};

/// Writes a sweep's files into `dir` (created if missing): `stability_<sweep>.json`,
/// `root_locus_<sweep>.svg` (every eigenvalue) and `root_locus_<sweep>_zoom.svg` (the slow
/// modes near the origin). Returns their paths, in that order.
pub fn write_sweep(res: &SweepResult, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let j = stability::write_sweep_json(res, dir).map_err(|e| e.to_string())?;
    let s = res.sweep.name();
    let a = dir.join(format!("root_locus_{s}.svg"));
    root_locus_svg(res, &a, View::All)?;
    let z = dir.join(format!("root_locus_{s}_zoom.svg"));
    root_locus_svg(res, &z, View::Slow)?;
    Ok(vec![j, a, z])
}

/// Writes the root locus of `res` to `path`: a cross per eigenvalue, coloured from blue at
/// the first sweep value to red at the last; the first, middle and last values in the legend.
pub fn root_locus_svg(res: &SweepResult, path: &Path, view: View) -> Result<(), String> {
    let what = match res.sweep {
        SweepKind::Load => "resistive load",
        SweepKind::Wc => "w_c",
    };
    let (first, last) = match (res.points.first(), res.points.last()) {
        (Some(a), Some(b)) => (a.value, b.value),
        _ => (0.0, 0.0),
    };
    let title = format!(
        "Root locus, {what} {} → {} {} ({} model{}{})",
        short_number(first),
        short_number(last),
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
    let marks = [0, res.points.len() / 2, res.points.len().saturating_sub(1)];
    let steps: Vec<LocusStep> = res
        .points
        .iter()
        .enumerate()
        .map(|(k, p)| LocusStep {
            label: marks
                .contains(&k)
                .then(|| format!("{} {}", short_number(p.value), res.unit)),
            eigenvalues: p.eigenvalues.iter().map(|e| (e[0], e[1])).collect(),
        })
        .collect();
    plot::root_locus_svg(
        path,
        &RootLocus {
            title: &title,
            steps: &steps,
            view,
        },
    )
    .map_err(String::from)
}

/// The trade-off report of `cfg` ([`stability::tradeoff_report`], which writes
/// `tradeoff.json` into `dir`) and its charts: `tradeoff_h.svg`, `tradeoff_pf.svg`,
/// `tradeoff_extension.svg`. `dt_s` is the step of its time-domain runs.
pub fn tradeoff_report(cfg: &Config, dir: &Path, dt_s: f64) -> Result<TradeoffReport, String> {
    let rep = stability::tradeoff_report(cfg, dir, dt_s).map_err(|e| e.to_string())?;
    tradeoff_figures(&rep, dir)?;
    Ok(rep)
}

/// A line chart of time constants (s) against `x_label`.
fn tau_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    lines: &[Series],
    y_scale: Scale,
) -> Result<(), String> {
    plot::lines_svg(
        path,
        &LineChart {
            title,
            x_label,
            y_label: "time constant (s)",
            x_scale: Scale::Linear,
            y_scale,
            x_range: None,
            lines,
            guides: &[],
            legend: Corner::UpperRight,
        },
    )
    .map_err(String::from)
}

/// The charts of a trade-off report, written into `dir`; their paths.
pub fn tradeoff_figures(rep: &TradeoffReport, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let hm = rep.h_max_hz_per_pu;
    let h_lines = |t: &HTradeoff, tag: &str| -> Vec<Series> {
        t.loads
            .iter()
            .enumerate()
            .map(|(k, l)| {
                (
                    format!("{} ({tag})", l.name),
                    t.rows
                        .iter()
                        .filter_map(|r| r.modes[k].time_constant_s.map(|tau| (r.h_hz_per_pu, tau)))
                        .collect(),
                )
            })
            .collect()
    };
    let mut lines = h_lines(&rep.h_lossless, "lossless");
    lines.extend(h_lines(&rep.h_configured, "configured"));
    let h = dir.join("tradeoff_h.svg");
    tau_chart(
        &h,
        &format!("Slowest phase mode against h (band allows h ≤ {hm:.3} Hz/p.u.)"),
        "h (Hz per unit)",
        &lines,
        Scale::Log,
    )?;
    let pf_line = |t: &PfTradeoff, tag: &str| -> Series {
        (
            format!("1 kVA, {tag}"),
            t.rows
                .iter()
                .filter_map(|r| r.mode.time_constant_s.map(|tau| (r.power_factor, tau)))
                .collect(),
        )
    };
    let pf = dir.join("tradeoff_pf.svg");
    tau_chart(
        &pf,
        "Slowest phase mode against the load's power factor (missing: no equilibrium)",
        "power factor (lagging)",
        &[
            pf_line(&rep.pf_lossless, "lossless filters"),
            pf_line(&rep.pf_configured, "configured filters"),
        ],
        Scale::Linear,
    )?;
    let ext_lines = |s: &ExtensionStudy, tag: &str| -> Vec<Series> {
        s.loads
            .iter()
            .enumerate()
            .map(|(k, l)| {
                let mut pts: Vec<(f64, f64)> = s.base[k]
                    .time_constant_s
                    .map(|t| vec![(0.0, t)])
                    .unwrap_or_default();
                pts.extend(
                    s.rows
                        .iter()
                        .filter(|r| r.extension.k_p == 0.0)
                        .filter_map(|r| {
                            let m = &r.modes[k];
                            if m.stable {
                                m.time_constant_s.map(|t| (r.extension.k_psi, t))
                            } else {
                                None
                            }
                        }),
                );
                (format!("{} ({tag})", l.name), pts)
            })
            .collect()
    };
    let mut el = ext_lines(&rep.extension_lossless, "lossless");
    el.extend(ext_lines(&rep.extension_configured, "configured"));
    let ext = dir.join("tradeoff_extension.svg");
    tau_chart(
        &ext,
        &format!(
            "Phase-rate term: slowest mode against k_psi (w_psi = {} rad/s; missing: unstable)",
            RECOMMENDED.w_psi_rad_s
        ),
        "k_psi",
        &el,
        Scale::Log,
    )?;
    Ok(vec![h, pf, ext])
}
