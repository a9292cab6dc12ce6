//! The line-drop compensation (docs/design.md §3.6) in the small-signal models: its operating
//! point is the simulation's, it holds the PCC at `V_PCC`, and its eigenvalues — both models
//! agreeing — predict the simulated decay.

mod common;

use common::*;
use sim::{run, Fidelity, Plant, Scenario};
use stability::root_locus::{run_sweep, SweepKind, SweepRequest};
use stability::timedomain::{decay_check, run_native, Observable};
use stability::tradeoff::pf_tradeoff;
use stability::{analyse, AnalysisOptions, Microgrid, Model, SchemeKind};

fn with_ldc(mut cfg: design::Config) -> design::Config {
    cfg.grid.line_drop_compensation = true;
    cfg
}

/// At Case 1's loads the analysis' equilibrium with the compensation is the native phasor
/// simulation's steady state (60 s per load): the same powers within 5e-4 relative (the
/// phasor `LineDrop` places the current at its own power angle from its command, which the
/// double loop's output differs from by `G ≠ 1` and `Z_o·I`; the analysis uses the current
/// itself), the PCC
/// within 1 % of 110 V, and the paper's shares. Both models give one zero eigenvalue and the
/// rest stable, agreeing within 1e-6 relative; the compensation moves the slow phase modes
/// (printed beside the uncompensated ones).
#[test]
fn compensated_equilibrium_is_the_simulations_and_stable() {
    let cfg = with_ldc(paper());
    let sys = Microgrid::new(&cfg, SchemeKind::Optimal).unwrap();
    let base = Microgrid::new(&paper(), SchemeKind::Optimal).unwrap();
    let sc = Scenario::from_toml_str(&sim::scenario::case1_toml(60.0, 1e-3, 1.0)).unwrap();
    let plant = Plant::new(cfg.clone()).unwrap();
    let r = run(
        &plant,
        &sc,
        SchemeKind::Optimal,
        Fidelity::Phasor,
        &mut |_| {},
    )
    .unwrap();
    let loads = case1(&cfg);
    for (k, load) in loads.iter().enumerate() {
        let mut slow = Vec::new();
        for model in [Model::Paper, Model::Full] {
            let a = analyse(&sys, load, model, &AnalysisOptions::default()).unwrap();
            assert_eq!(a.spectrum.zero_count(1e-9), 1, "{}", model.name());
            assert!(a.spectrum.stable_but_rotation(), "{}", model.name());
            slow.push(a.spectrum.slowest().unwrap().re);
            let s = &r.summary[k];
            for (i, (pa, ps)) in a.op.p_w.iter().zip(&s.p).enumerate() {
                assert!((pa - ps).abs() < 5e-4 * ps, "DG{}: {pa} vs {ps} W", i + 1);
            }
            let v_pcc = a.op.load().r_ohm.hypot(a.op.omega_rad_s * a.op.load_l_h) * a.op.i_a;
            assert!((v_pcc - 110.0).abs() < 1.1, "V_PCC {v_pcc} V");
            assert!(
                (s.v_pcc_rms_v - v_pcc).abs() < 5e-4 * v_pcc,
                "{} vs {v_pcc}",
                s.v_pcc_rms_v
            );
            for (p, phi) in a.op.p_w.iter().zip(&a.op.phi) {
                assert!((p / a.op.p_total_w - phi).abs() < 1e-9);
            }
            if model == Model::Paper {
                let off = analyse(&base, load, model, &AnalysisOptions::default()).unwrap();
                println!(
                    "R = {:.3} Ω, L = {:.2} mH: with the compensation V_PCC = {v_pcc:.3} V, P_load = {:.1} W, slowest {:.6} 1/s (τ = {:.3} s); without: V_PCC = {:.3} V, P_load = {:.1} W, slowest {:.6} 1/s (τ = {:.3} s); eigenvalues {}",
                    load.r_ohm,
                    1e3 * load.l_h,
                    a.op.p_load_w,
                    a.spectrum.slowest().unwrap().re,
                    a.spectrum.slowest().unwrap().time_constant_s.unwrap(),
                    off.op.load().r_ohm.hypot(off.op.omega_rad_s * off.op.load_l_h) * off.op.i_a,
                    off.op.p_load_w,
                    off.spectrum.slowest().unwrap().re,
                    off.spectrum.slowest().unwrap().time_constant_s.unwrap(),
                    fmt_eigs(&a.spectrum.eigenvalues())
                );
            }
        }
        assert!(
            (slow[0] - slow[1]).abs() < 1e-6 * slow[0].abs(),
            "paper {} vs full {}",
            slow[0],
            slow[1]
        );
    }
}

/// Both of the paper's sweeps with the compensation: an equilibrium at every point, one zero
/// eigenvalue, both models agreeing — and the slow phase mode in the right half-plane at
/// every point. The compensation takes the lines' reactance out of the string (the paper's
/// lines have no resistance), so under a purely resistive load only the double loop's
/// milliohm output impedance is left to couple the phases (docs/design.md §3.6).
#[test]
fn compensated_resistive_sweeps_have_a_slowly_unstable_phase_mode() {
    let cfg = with_ldc(paper());
    for kind in [SweepKind::Load, SweepKind::Wc] {
        let mut slowest = Vec::new();
        for model in [Model::Paper, Model::Full] {
            let res = run_sweep(&cfg, &SweepRequest::paper(kind, model, 7)).unwrap();
            let s: Vec<f64> = res
                .points
                .iter()
                .map(|p| {
                    assert!(p.equilibrium && !p.stable, "{} {}", model.name(), p.value);
                    assert_eq!(p.eigenvalues.len(), 9);
                    let m = p.slowest.as_ref().unwrap();
                    assert!(m.re > 0.0, "{} {}: {}", model.name(), p.value, m.re);
                    m.re
                })
                .collect();
            println!(
                "line-drop compensation, {} model, {} sweep: slowest eigenvalue {:?} 1/s",
                model.name(),
                kind.name(),
                s
            );
            slowest.push(s);
        }
        for (a, b) in slowest[0].iter().zip(&slowest[1]) {
            assert!((a - b).abs() < 1e-3 * a.abs(), "paper {a} vs full {b}");
        }
    }
}

/// Against the load's power factor at 1 kVA: unstable only at unity; any inductive load
/// couples the phases again (pf 0.999: τ ≈ 37 s; the paper's 0.965: 6.2 s).
#[test]
fn compensated_phase_mode_is_stable_for_every_inductive_load() {
    let cfg = with_ldc(paper());
    let pfs = [1.0, 0.999, 0.99, 0.965, 0.9, 0.8];
    let t = pf_tradeoff(&cfg, SchemeKind::Optimal, Model::Full, 1000.0, &pfs, false).unwrap();
    for r in &t.rows {
        println!(
            "line-drop compensation, 1 kVA at pf {}: slowest {:?} 1/s, τ {:?} s",
            r.power_factor, r.mode.lambda, r.mode.time_constant_s
        );
        assert_eq!(r.mode.stable, r.power_factor < 1.0, "pf {}", r.power_factor);
    }
}

/// The native simulation (phasor) agrees that the resistive equilibrium is unstable: DG 2
/// started 0.01 rad off it at 6 Ω, the phases move away from the equilibrium, faster and
/// faster (the growth rate is printed beside the eigenvalue's).
#[test]
fn compensated_resistive_equilibrium_departs_in_the_simulation() {
    let cfg = with_ldc(paper());
    let sys = Microgrid::new(&cfg, SchemeKind::Optimal).unwrap();
    let load = resistive(6.0);
    let a = analyse(&sys, &load, Model::Full, &AnalysisOptions::default()).unwrap();
    let eq = &a.op.delta_rad;
    let th0: Vec<f64> = eq
        .iter()
        .enumerate()
        .map(|(k, d)| (d + if k == 1 { 0.01 } else { 0.0 }) / std::f64::consts::TAU)
        .collect();
    let tr = run_native(
        &cfg,
        SchemeKind::Optimal,
        &[(0.0, load)],
        &th0,
        400.0,
        1e-3,
        100.0,
    )
    .unwrap();
    let dev: Vec<f64> = tr
        .delta_rel_rad
        .iter()
        .map(|d| {
            d.iter()
                .zip(eq)
                .map(|(x, e)| (x - e).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    let rates: Vec<f64> = dev
        .windows(2)
        .skip(1)
        .map(|w| (w[1] / w[0]).ln() / 100.0)
        .collect();
    println!(
        "line-drop compensation, 6 Ω: largest phase deviation from the equilibrium at t = {:?} s: {:?} rad; growth {:?} 1/s against the eigenvalue's {:.3e}",
        tr.t_s,
        dev,
        rates,
        a.spectrum.slowest().unwrap().re
    );
    assert!(dev.windows(2).skip(1).all(|w| w[1] > 1.5 * w[0]), "{dev:?}");
}

/// DG 1 starts 0.01 rad off its compensated equilibrium at Case 1's first load: the native
/// simulation's decay of the frequency spread (phasor, 12.8 kHz, the controllers' `LineDrop`
/// on their measurements) follows the slowest eigenvalue of each model within 1 % (measured
/// 0.04 %). The two slow phase modes are 6e-4 apart here (−0.114327, −0.114391 1/s), so the
/// modal coordinate of one is ill-conditioned and the spread is the observable to fit.
#[test]
fn compensated_eigenvalue_predicts_the_simulated_decay() {
    let cfg = with_ldc(paper());
    let c1 = case1(&cfg)[0];
    let (obs, t0) = (Observable::FrequencySpread, 20.0);
    let r = decay_check(
        &cfg,
        SchemeKind::Optimal,
        &c1,
        0.01,
        obs,
        t0,
        controller::SAMPLE_PERIOD_S,
    )
    .unwrap();
    println!("line-drop compensation, Case 1 load 1, {obs:?}: {r}");
    assert!(r.rel_error_full < 0.01 && r.rel_error_paper < 0.01, "{r:?}");
    assert!(r.fit.r2 > 0.999);
}
