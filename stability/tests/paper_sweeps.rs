//! The paper's root loci (Figs. 2 and 3) with both models, and what Table 1's filter
//! resistance does to them.

mod common;

use common::*;
use stability::root_locus::{run_sweep, SweepKind, SweepRequest};
use stability::timedomain::run_native;
use stability::{analyse, AnalysisOptions, Error, Microgrid, Model, SchemeKind};

/// Figs. 2 and 3 with lossless filters (the system the paper's eqs. 3–7 describe): at every
/// point of both sweeps exactly one eigenvalue is zero (|λ| ≤ 1e-9·max|λ|, the rotational
/// mode) and every other is in the open left half-plane — for the paper's model and for the
/// full closed loop.
#[test]
fn paper_sweeps_one_zero_eigenvalue_rest_stable_both_models() {
    let cfg = paper_lossless();
    for model in [Model::Paper, Model::Full] {
        for kind in [SweepKind::Load, SweepKind::Wc] {
            let mut req = SweepRequest::paper(kind, model, 13);
            req.lossless = true;
            let res = run_sweep(&cfg, &req).unwrap();
            assert_eq!(res.points.len(), 13);
            for p in &res.points {
                assert!(
                    p.equilibrium,
                    "{} {} at {}: {:?}",
                    model.name(),
                    kind.name(),
                    p.value,
                    p.error
                );
                let max_abs = p
                    .eigenvalues
                    .iter()
                    .fold(0.0f64, |m, e| m.max(e[0].hypot(e[1])));
                let zeros = p
                    .eigenvalues
                    .iter()
                    .filter(|e| e[0].hypot(e[1]) <= 1e-9 * max_abs)
                    .count();
                assert_eq!(zeros, 1, "{} {} at {}", model.name(), kind.name(), p.value);
                let z = p.zero_eigenvalue.unwrap();
                assert!(z[0].hypot(z[1]) <= 1e-9 * max_abs);
                for e in &p.eigenvalues {
                    if e[0].hypot(e[1]) > 1e-9 * max_abs {
                        assert!(
                            e[0] < 0.0,
                            "{} {} at {}: {e:?}",
                            model.name(),
                            kind.name(),
                            p.value
                        );
                    }
                }
                assert!(p.stable);
                assert_eq!(p.eigenvalues.len(), 9);
            }
            let s = |k: usize| res.points[k].slowest.unwrap();
            println!(
                "{} model, {} sweep {:.4} → {:.4}: slowest {:.6} (τ = {:.3} s) → {:.6} (τ = {:.3} s)",
                model.name(),
                kind.name(),
                res.points[0].value,
                res.points[12].value,
                s(0).re,
                s(0).time_constant_s.unwrap(),
                s(12).re,
                s(12).time_constant_s.unwrap()
            );
        }
    }
}

/// The eigenvalues at 18, 12 and 6 Ω (w_c = 100π) — printed for the record — and the slowest
/// mode's time constant, for the default DG (the double loop, Table 1's filters) and for the
/// open-loop DG with lossless filters. The phase modes speed up as the load grows, in both:
/// not the "slower dynamics as the load increases" of Fig. 2's caption (docs/design.md §11.4).
/// For three DGs the two phase modes coincide (`M = κ(1Vᵀ − ΣV·I)` has one non-zero
/// eigenvalue, n − 1 times). With the double loop the DG's voltage is its capacitor's, behind
/// an output impedance of milliohms: the modes are those of eqs. (3)–(7) with only the lines
/// in the string, slower than the open-loop DG's, whose filter inductor adds to the string's.
#[test]
fn eigenvalues_at_18_12_6_ohm() {
    for (name, cfg, expect) in [
        (
            "double loop, Table 1 filters",
            paper(),
            [32.42, 14.48, 3.740],
        ),
        (
            "open loop, lossless filters",
            paper_open_loop_lossless(),
            [15.95, 7.28, 2.08],
        ),
    ] {
        let sys = Microgrid::new(&cfg, SchemeKind::Optimal).unwrap();
        let mut taus = Vec::new();
        for r in [18.0, 12.0, 6.0] {
            for model in [Model::Paper, Model::Full] {
                let a = analyse(&sys, &resistive(r), model, &AnalysisOptions::default()).unwrap();
                let s = a.spectrum.slowest().unwrap();
                println!(
                    "{name}, {r} Ω {}: f = {:.5} Hz, I = {:.4} A, P = {:.1} W; eigenvalues {}; slowest τ = {:.3} s",
                    model.name(),
                    a.op.f_hz,
                    a.op.i_a,
                    a.op.p_total_w,
                    fmt_eigs(&a.spectrum.eigenvalues()),
                    s.time_constant_s.unwrap()
                );
                // The rotational mode's eigenvector is the common phase shift.
                assert!(a.spectrum.rotation_alignment.unwrap() > 1.0 - 1e-9);
                if model == Model::Paper {
                    taus.push(s.time_constant_s.unwrap());
                }
            }
        }
        assert!(taus[0] > taus[1] && taus[1] > taus[2], "{name}: {taus:?}");
        for (t, e) in taus.iter().zip(expect) {
            assert!((t - e).abs() < 3e-3 * e, "{name}: τ {taus:?} vs {expect:?}");
        }
    }
}

/// With the open-loop DG (`dg_model = "open-loop"`: Table 1's filter resistance R_f = 0.4 Ω in
/// every DG in the string) the paper's resistive loads have no synchronous equilibrium: the
/// branch from the lossless circuit folds before the full resistance is reached, and the sweep
/// says so point by point. The native simulation agrees: at 12 Ω the DGs never lock — DG 1
/// slips a full turn against the others (docs/design.md §11.1). The default double loop, whose
/// voltage loop holds the capacitor voltage whatever `R_f`, has a stable equilibrium at every
/// point of both sweeps.
#[test]
fn table1_filters_have_no_equilibrium_under_resistive_loads_and_the_simulation_slips() {
    for model in [Model::Paper, Model::Full] {
        for kind in [SweepKind::Load, SweepKind::Wc] {
            let res = run_sweep(&paper(), &SweepRequest::paper(kind, model, 7)).unwrap();
            for p in &res.points {
                assert!(
                    p.equilibrium && p.stable,
                    "double loop {} {}: {:?}",
                    model.name(),
                    kind.name(),
                    p.error
                );
                assert_eq!(p.eigenvalues.len(), 9);
            }
        }
    }
    let cfg = paper_open_loop();
    for model in [Model::Paper, Model::Full] {
        let res = run_sweep(&cfg, &SweepRequest::paper(SweepKind::Load, model, 7)).unwrap();
        for p in &res.points {
            assert!(!p.equilibrium && p.eigenvalues.is_empty());
            let e = p.error.as_ref().unwrap();
            assert!(
                e.contains("fold") && e.contains("filter resistances"),
                "{e}"
            );
        }
        println!(
            "{}: {}",
            model.name(),
            res.points[0].error.as_ref().unwrap()
        );
    }
    let sys = Microgrid::new(&cfg, SchemeKind::Optimal).unwrap();
    let err = analyse(
        &sys,
        &resistive(12.0),
        Model::Full,
        &AnalysisOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, Error::NoEquilibrium(_)), "{err}");
    let tr = run_native(
        &cfg,
        SchemeKind::Optimal,
        &[(0.0, resistive(12.0))],
        &[0.0; 3],
        120.0,
        controller::SAMPLE_PERIOD_S,
        0.05,
    )
    .unwrap();
    let wrapped = tr.delta_rel_rad.iter().any(|d| d[1].abs() > 3.0);
    let spread_late = tr.frequency_spread()[tr.t_s.len() * 3 / 4..]
        .iter()
        .cloned()
        .fold(0.0, f64::max);
    println!("12 Ω, Table 1 filters, native simulation: phase of DG 2 against DG 1 passes ±π: {wrapped}; late frequency spread up to {spread_late:.4} Hz");
    assert!(wrapped && spread_late > 1e-3);
}

/// At the paper's Case 1 loads (power factor 0.965) Table 1's filters have a stable synchronous
/// equilibrium with either DG model: with the double loop the DGs are in phase (within 1e-3
/// rad), with the open-loop DG they differ by tenths of a radian.
#[test]
fn case1_loads_are_stable_with_table1_filters() {
    for (open_loop, cfg) in [(false, paper()), (true, paper_open_loop())] {
        let sys = Microgrid::new(&cfg, SchemeKind::Optimal).unwrap();
        for load in case1(&cfg) {
            for model in [Model::Paper, Model::Full] {
                let a = analyse(&sys, &load, model, &AnalysisOptions::default()).unwrap();
                assert_eq!(a.spectrum.zero_count(1e-9), 1);
                assert!(a.spectrum.stable_but_rotation());
                let s = a.spectrum.slowest().unwrap();
                println!(
                "R = {:.3} Ω, L = {:.2} mH, {}: δ = {:.4?} rad, f = {:.5} Hz, slowest {:.6} (τ = {:.3} s); {}",
                load.r_ohm,
                1e3 * load.l_h,
                model.name(),
                a.op.delta_rad,
                a.op.f_hz,
                s.re,
                s.time_constant_s.unwrap(),
                fmt_eigs(&a.spectrum.eigenvalues())
            );
                if open_loop {
                    assert!(a.op.delta_rad[2] > 0.1);
                } else {
                    assert!(a.op.delta_rad.iter().all(|d| d.abs() < 1e-3));
                }
            }
        }
    }
}

/// Participation factors: the slow modes live in the phases, the fast ones in the filters,
/// and every ΔQ_f mode is that state alone.
#[test]
fn participation_factors_locate_the_modes() {
    let cfg = paper();
    let sys = Microgrid::new(&cfg, SchemeKind::Optimal).unwrap();
    let a = analyse(
        &sys,
        &case1(&cfg)[0],
        Model::Full,
        &AnalysisOptions::default(),
    )
    .unwrap();
    let n = 3;
    for m in &a.spectrum.modes {
        let p = m.participation.as_ref().unwrap();
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        let phases: f64 = p[2 * n..3 * n].iter().sum();
        let q: f64 = p[n..2 * n].iter().sum();
        if m.lambda().norm() < 1.0 {
            assert!(phases > 0.99, "{m:?}");
        } else if (m.re + cfg.grid.w_c_rad_s).abs() < 1e-6 {
            assert!(q > 0.99 || phases < 0.5, "{m:?}");
        } else {
            assert!(p[..n].iter().sum::<f64>() > 0.9, "{m:?}");
        }
    }
    let s = a.spectrum.slowest().unwrap();
    println!(
        "slowest mode {:.6}: dominant states {:?}",
        s.re,
        s.dominant_states(3)
            .iter()
            .map(|(k, x)| (a.spectrum.state_names[*k].clone(), (x * 1e3).round() / 1e3))
            .collect::<Vec<_>>()
    );
}
