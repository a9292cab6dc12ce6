//! `cascade-fmu simulate` and `demo`: runs, `results.csv`, `summary.json`, figures.

use crate::plots::{self, derived, draw, xy, Panel};
use crate::say;
use sim::{Fidelity, Plant, RunResult, Scenario, SchemeKind};
use std::path::Path;

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub fn progress_bar(label: &str) -> indicatif::ProgressBar {
    let pb = indicatif::ProgressBar::new(1000);
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix:>22} [{bar:40}] {percent:>3}% {elapsed_precise} eta {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    pb.set_prefix(label.to_string());
    pb
}

/// Runs one scenario natively with a progress bar.
pub fn run(
    plant: &Plant,
    sc: &Scenario,
    scheme: SchemeKind,
    fid: Fidelity,
) -> Result<RunResult, String> {
    let pb = progress_bar(&format!("{} {}", scheme.name(), fid.name()));
    let r = sim::run(plant, sc, scheme, fid, &mut |x| {
        pb.set_position((1000.0 * x) as u64)
    });
    pb.finish_and_clear();
    r
}

/// Writes `results.csv`, `summary.json` and the figures of one run into `dir`.
pub fn write_run(
    dir: &Path,
    plant: &Plant,
    sc: &Scenario,
    r: &RunResult,
    scheme: SchemeKind,
    fid: Fidelity,
) -> Result<Vec<String>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let csv = dir.join("results.csv");
    cascade_package::fmu::write_atomically(&csv, r.trace.to_csv().as_bytes())?;
    let summary = dir.join("summary.json");
    let text = serde_json::to_string_pretty(&r.summary).map_err(|e| e.to_string())? + "\n";
    cascade_package::fmu::write_atomically(&summary, text.as_bytes())?;
    let names: Vec<String> = plant.cfg.dg.iter().map(|d| d.name.clone()).collect();
    let label = format!("{} scheme, {} network", scheme.name(), fid.name());
    let mut files = vec![csv.display().to_string(), summary.display().to_string()];
    files.extend(plots::paper_figures(
        dir,
        &r.trace,
        &names,
        plant.cfg.grid.h_hz_per_pu,
        plant.cfg.grid.s_base_va,
        &label,
    )?);
    let f7 = dir.join("fig7_pcc_voltage.svg");
    let all = xy(&r.trace, "v_pcc_v");
    let panels: Vec<Panel> = match fid {
        // The waveform around every load change (recorded at every step there).
        Fidelity::Emt if sc.load.len() > 1 => sc
            .load
            .iter()
            .skip(1)
            .map(|l| Panel {
                title: format!(
                    "instantaneous PCC voltage around the load change at {} s",
                    l.t_start_s
                ),
                y_label: "v_pcc (V)".into(),
                series: vec![(
                    "v_pcc".into(),
                    all.iter()
                        .copied()
                        .filter(|(t, _)| (t - l.t_start_s).abs() <= 0.04)
                        .collect(),
                )],
            })
            .collect(),
        Fidelity::Emt => vec![Panel {
            title: "instantaneous PCC voltage (as recorded)".into(),
            y_label: "v_pcc (V)".into(),
            series: vec![("v_pcc".into(), all)],
        }],
        Fidelity::Phasor => vec![Panel {
            title: "RMS PCC voltage".into(),
            y_label: "V_pcc (V)".into(),
            series: vec![("V_pcc".into(), all)],
        }],
    };
    draw(
        &f7,
        &format!("Fig. 7 — voltage at the PCC ({label})"),
        &panels,
    )?;
    files.push(f7.display().to_string());
    Ok(files)
}

/// Fig. 8: TAGC of the proposed scheme against proportional sharing (and the true optimum
/// for the power the proposed scheme delivers).
pub fn tagc_figure(
    dir: &Path,
    plant: &Plant,
    optimal: &RunResult,
    proportional: &RunResult,
    fid: Fidelity,
) -> Result<String, String> {
    let n = plant.n();
    let cols: Vec<String> = (1..=n).map(|i| format!("p_w_{i}")).collect();
    let pb = plant.cfg.problem().map_err(|e| e.to_string())?;
    let best = derived(&optimal.trace, &cols, |p| {
        pb.solve(p.iter().sum()).map_or(f64::NAN, |d| d.total_cost)
    });
    let f8 = dir.join("fig8_tagc.svg");
    draw(
        &f8,
        &format!(
            "Fig. 8 — total active generation cost ({} network)",
            fid.name()
        ),
        &[
            Panel {
                title: "(a) proportional sharing".into(),
                y_label: "TAGC".into(),
                series: vec![("proportional".into(), xy(&proportional.trace, "tagc"))],
            },
            Panel {
                title: "(b) proposed scheme, and the optimum for the same delivered power".into(),
                y_label: "TAGC".into(),
                series: vec![
                    ("proposed".into(), xy(&optimal.trace, "tagc")),
                    ("optimum".into(), best),
                ],
            },
        ],
    )?;
    Ok(f8.display().to_string())
}

/// The paper's configuration and Case 1 scenario, built in (the same files as
/// `examples/paper.toml` and `examples/paper-case1.toml`).
pub const PAPER_CONFIG: &str = include_str!("../../examples/paper.toml");
pub const PAPER_CASE1: &str = include_str!("../../examples/paper-case1.toml");
/// The paper's prototype (Section 7, Table 2) and its load steps.
pub const PAPER_EXPERIMENT: &str = include_str!("../../examples/paper-experiment.toml");
pub const PAPER_EXPERIMENT_CASE: &str = include_str!("../../examples/paper-experiment-case.toml");

/// `cascade-fmu demo`: the FMUs, Case 1 in both fidelities, Case 2 (TAGC against
/// proportional sharing), and a long Case 1 that shows the synchronisation time.
pub fn demo(out: &Path) -> Result<(), String> {
    let cfg = design::Config::from_toml_str(PAPER_CONFIG).map_err(|e| e.to_string())?;
    let sc = Scenario::from_toml_str(PAPER_CASE1).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let fmus = out.join("fmus");
    let built = cascade_package::fmu::build_all(&cfg, &fmus)?;
    say!(
        "FMUs: {}",
        built
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let plant = Plant::new(cfg)?;
    let mut case1 = Vec::new();
    for fid in [Fidelity::Phasor, Fidelity::Emt] {
        let opt = run(&plant, &sc, SchemeKind::Optimal, fid)?;
        let prop = run(&plant, &sc, SchemeKind::Proportional, fid)?;
        let dir = out.join(format!("case1-{}", fid.name()));
        write_run(&dir, &plant, &sc, &opt, SchemeKind::Optimal, fid)?;
        write_run(
            &dir.join("proportional"),
            &plant,
            &sc,
            &prop,
            SchemeKind::Proportional,
            fid,
        )?;
        let f8 = tagc_figure(&dir, &plant, &opt, &prop, fid)?;
        say!(
            "\nCase 1 and 2, {} network ({}):",
            fid.name(),
            dir.display()
        );
        say!("  interval   f_1..f_n (Hz)                spread (Hz)   TAGC proposed  proportional  optimum");
        for (o, p) in opt.summary.iter().zip(&prop.summary) {
            let f: Vec<String> = o.f.iter().map(|x| format!("{x:.4}")).collect();
            say!(
                "  [{:.0}, {:.0}] s  {:<28} {:>10.2e}   {:>12.1}  {:>12.1}  {:>8.1}{}",
                o.t_start,
                o.t_end,
                f.join(" "),
                o.f_spread_hz,
                o.tagc,
                p.tagc,
                o.tagc_optimal,
                if o.synchronised {
                    ""
                } else {
                    "  (not yet synchronised)"
                }
            );
        }
        say!("  figures: fig5, fig6, fig7 and {f8}");
        case1.push((opt, prop));
    }
    // With the paper's h the phase mode needs tens of seconds: show it.
    let long = Scenario::from_toml_str(&sim::scenario::case1_toml(90.0, 7.8125e-5, 0.05))
        .map_err(|e| e.to_string())?;
    let r = run(&plant, &long, SchemeKind::Optimal, Fidelity::Phasor)?;
    let dir = out.join("case1-long-phasor");
    write_run(
        &dir,
        &plant,
        &long,
        &r,
        SchemeKind::Optimal,
        Fidelity::Phasor,
    )?;
    say!("\nCase 1 with 90 s per load (phasor, {}):", dir.display());
    for s in &r.summary {
        say!(
            "  [{:.0}, {:.0}] s  spread {:.2e} Hz, max |P_i/ΣP − φ_i| = {:.2e}, TAGC {:.1} (optimum {:.1})",
            s.t_start, s.t_end, s.f_spread_hz, s.share_error, s.tagc, s.tagc_optimal
        );
    }
    // Root loci in the style of the paper's Figs. 2 and 3 (lossless filters, as its eqs. 3-7),
    // and the synchronisation-speed trade-off in h.
    let dir = out.join("stability");
    for sweep in ["load", "wc"] {
        let res = stability::stability_command(
            &plant.cfg, sweep, None, None, 13, "paper", "optimal", true,
        )
        .map_err(|e| e.to_string())?;
        crate::plots::stability::write_sweep(&res, &dir)?;
        let slow: Vec<String> = res
            .points
            .iter()
            .filter_map(|p| p.slowest.as_ref().and_then(|m| m.time_constant_s))
            .map(|t| format!("{t:.2}"))
            .collect();
        say!(
            "\nRoot locus, {} sweep ({}): all stable with one zero eigenvalue: {}; slowest-mode time constants (s): {}",
            sweep,
            dir.display(),
            res.all_stable(),
            slow.join(" ")
        );
    }
    crate::plots::stability::tradeoff_report(&plant.cfg, &dir, controller::SAMPLE_PERIOD_S)?;
    say!(
        "  the h trade-off and the phase-rate term: {}/tradeoff.json",
        dir.display()
    );

    // The paper's claims: Case 1 with the line-drop compensation, the experiment (Table 2),
    // and the root loci of the configuration as it is (both models).
    let mut ldc_cfg = plant.cfg.clone();
    ldc_cfg.grid.line_drop_compensation = true;
    let ldc = Plant::new(ldc_cfg)?;
    let xcfg = design::Config::from_toml_str(PAPER_EXPERIMENT).map_err(|e| e.to_string())?;
    let xsc = Scenario::from_toml_str(PAPER_EXPERIMENT_CASE).map_err(|e| e.to_string())?;
    let xplant = Plant::new(xcfg)?;
    let mut extra = Vec::new();
    for (name, p, scn) in [
        ("case1-line-drop", &ldc, &sc),
        ("experiment", &xplant, &xsc),
    ] {
        for fid in [Fidelity::Phasor, Fidelity::Emt] {
            let r = run(p, scn, SchemeKind::Optimal, fid)?;
            let dir = out.join(format!("{name}-{}", fid.name()));
            write_run(&dir, p, scn, &r, SchemeKind::Optimal, fid)?;
            extra.push(r);
        }
    }
    let sweep = |kind: &str, model: &str| {
        stability::stability_command(&plant.cfg, kind, None, None, 13, model, "optimal", false)
            .map_err(|e| e.to_string())
    };
    let (lp, lf, wp, wf) = (
        sweep("load", "paper")?,
        sweep("load", "full")?,
        sweep("wc", "paper")?,
        sweep("wc", "full")?,
    );
    let ev = crate::claims::Evidence {
        cfg: &plant.cfg,
        phasor: (&case1[0].0, &case1[0].1),
        emt: (&case1[1].0, &case1[1].1),
        line_drop: (&extra[0], &extra[1]),
        experiment: (&extra[2], &extra[3]),
        experiment_cfg: &xplant.cfg,
        load_paper: &lp,
        load_full: &lf,
        wc_paper: &wp,
        wc_full: &wf,
    };
    let claims = crate::claims::claims(&ev);
    let page = out.join("paper-claims.md");
    cascade_package::fmu::write_atomically(&page, crate::claims::to_markdown(&claims).as_bytes())?;
    say!(
        "\nThe paper's claims ({}; the same as docs/paper-claims.md):\n{}",
        page.display(),
        crate::claims::to_text(&claims).trim_end()
    );

    // The same Case 1 with the other DG models (docs/design.md §3.1): ideal inner voltage loops
    // (the filters leave the string), and the open-loop DG (the filters in the string: the
    // DGs are not synchronised after 1 s, §11.7).
    for (model, name, what) in [
        (
            design::DgModel::Ideal,
            "case1-ideal-loop-emt",
            "ideal inner voltage loops",
        ),
        (
            design::DgModel::OpenLoop,
            "case1-open-loop-emt",
            "the open-loop DG, its filter in the string",
        ),
    ] {
        let mut cfg = plant.cfg.clone();
        cfg.set_dg_model(model);
        let p = Plant::new(cfg)?;
        let r = run(&p, &sc, SchemeKind::Optimal, Fidelity::Emt)?;
        let dir = out.join(name);
        write_run(&dir, &p, &sc, &r, SchemeKind::Optimal, Fidelity::Emt)?;
        say!("\nCase 1 with {what} (EMT, {}):", dir.display());
        for s in &r.summary {
            say!(
                "  [{:.0}, {:.0}] s  spread {:.2e} Hz, P_load {:.1} W, V_PCC {:.1} V, TAGC {:.1} (optimum {:.1})",
                s.t_start,
                s.t_end,
                s.f_spread_hz,
                s.p_load,
                s.v_pcc_rms_v,
                s.tagc,
                s.tagc_optimal
            );
        }
    }
    Ok(())
}
