//! The eigenvalues against the native simulation, and the phase-rate term in the time domain.

mod common;

use common::*;
use stability::equilibrium::equilibrium;
use stability::report::RECOMMENDED;
use stability::timedomain::{decay_check, run_extended, run_native, Observable};
use stability::tradeoff::{case1_loads, extension_time_domain};
use stability::{Extension, Microgrid, SchemeKind};

const DT: f64 = controller::SAMPLE_PERIOD_S;

/// DG 1 starts 0.01 rad away from its equilibrium phase; the native simulation's decay rate
/// (phasor fidelity, the paper's 12.8 kHz step) is fitted and compared with the slowest
/// non-zero eigenvalue of each model: within 5 % (measured with the default double loop: 0.03–2.1 %).
#[test]
fn slowest_eigenvalue_predicts_the_simulated_decay() {
    let lossless = paper_lossless();
    let cfg = paper();
    let c1 = case1(&cfg)[0];
    let cases = [
        (
            "lossless filters, 12 Ω, frequency spread",
            &lossless,
            resistive(12.0),
            Observable::FrequencySpread,
            1.0,
        ),
        (
            "lossless filters, 18 Ω, frequency spread",
            &lossless,
            resistive(18.0),
            Observable::FrequencySpread,
            1.0,
        ),
        (
            "Table 1 filters, Case 1 load 1, modal coordinate",
            &cfg,
            c1,
            Observable::Modal,
            1.0,
        ),
        (
            "Table 1 filters, Case 1 load 1, frequency spread",
            &cfg,
            c1,
            Observable::FrequencySpread,
            20.0,
        ),
    ];
    for (name, c, load, obs, t0) in cases {
        let r = decay_check(c, SchemeKind::Optimal, &load, 0.01, obs, t0, DT).unwrap();
        println!("{name}: {r}");
        assert!(
            r.rel_error_full < 0.05 && r.rel_error_paper < 0.05,
            "{name}: {r:?}"
        );
        assert!(r.fit.r2 > 0.999);
    }
}

/// This crate's closed loop (for the extended law) with the extension off is the native one.
#[test]
fn extended_loop_with_the_extension_off_is_the_native_loop() {
    let cfg = paper();
    let loads = [(0.0, case1(&cfg)[0]), (0.3, case1(&cfg)[2])];
    let theta0 = [0.01, 0.0, -0.02];
    let a = run_native(&cfg, SchemeKind::Optimal, &loads, &theta0, 0.6, DT, 1e-3).unwrap();
    let sys = Microgrid::new(&cfg, SchemeKind::Optimal).unwrap();
    let b = run_extended(&sys, &loads, &theta0, 0.6, DT, 1e-3).unwrap();
    assert_eq!(a.t_s.len(), b.t_s.len());
    for k in 0..a.t_s.len() {
        for i in 0..3 {
            assert_eq!(a.f_hz[k][i], b.f_hz[k][i]);
            assert_eq!(a.p_f_w[k][i], b.p_f_w[k][i]);
            assert_eq!(a.delta_rel_rad[k][i], b.delta_rel_rad[k][i]);
        }
    }
}

/// The transient terms vanish in steady state: the equilibrium is the same point.
#[test]
fn transient_terms_leave_the_equilibrium_alone() {
    let cfg = paper();
    let load = case1(&cfg)[1];
    let base = equilibrium(&Microgrid::new(&cfg, SchemeKind::Optimal).unwrap(), &load).unwrap();
    for ext in [RECOMMENDED, Extension::washout(-100.0)] {
        let e = equilibrium(
            &Microgrid::with_extension(&cfg, SchemeKind::Optimal, ext).unwrap(),
            &load,
        )
        .unwrap();
        assert_eq!(base.delta_rad, e.delta_rad);
        assert_eq!(base.p_w, e.p_w);
        assert_eq!(base.f_hz, e.f_hz);
    }
}

/// The phase-rate term in the time domain (Table 1 filters, Case 1's first load, then a step to
/// its second): the disturbance decays at the rate its eigenvalue predicts (within 5 %), more
/// than 2.5 times faster than with the paper's law; after the load step the DGs
/// re-synchronise several times sooner; the final frequency and powers are the paper law's.
#[test]
fn phase_rate_term_speeds_synchronisation_without_moving_the_steady_state() {
    let cfg = paper();
    let c1 = case1_loads(&cfg);
    let r = extension_time_domain(
        &cfg,
        SchemeKind::Optimal,
        RECOMMENDED,
        &c1[0],
        &c1[1],
        0.01,
        DT,
    )
    .unwrap();
    println!(
        "k_ψ = {}, w_ψ = {} rad/s: slowest eigenvalue {:.5} → {:.5} (×{:.2}); fitted {:.5} → {:.5}; \
         10 % settling {:?} → {:?} s; after the load step: re-synchronised (1 %) in {:?} → {:?} s, \
         frequency excursion {:.4} → {:.4} Hz, transient spread {:.4} → {:.4} Hz; final f {:.7} / {:.7} Hz",
        r.extension.k_psi,
        r.extension.w_psi_rad_s,
        r.predicted_base[0],
        r.predicted_ext[0],
        r.predicted_ext[0] / r.predicted_base[0],
        r.fit_base.rate_per_s,
        r.fit_ext.rate_per_s,
        r.settle10_base_s,
        r.settle10_ext_s,
        r.step_settle_base_s,
        r.step_settle_ext_s,
        r.step_excursion_base_hz,
        r.step_excursion_ext_hz,
        r.step_spread_base_hz,
        r.step_spread_ext_hz,
        r.final_f_base_hz,
        r.final_f_ext_hz
    );
    let rel = |fit: f64, pred: f64| (fit - pred).abs() / pred.abs();
    assert!(rel(r.fit_base.rate_per_s, r.predicted_base[0]) < 0.05);
    assert!(rel(r.fit_ext.rate_per_s, r.predicted_ext[0]) < 0.05);
    assert!(r.predicted_ext[0] / r.predicted_base[0] > 2.5);
    assert!(r.step_settle_ext_s.unwrap() * 3.0 < r.step_settle_base_s.unwrap());
    assert!((r.final_f_base_hz - r.final_f_ext_hz).abs() < 1e-6);
    for (a, b) in r.final_p_base_w.iter().zip(&r.final_p_ext_w) {
        assert!((a - b).abs() < 1e-3 * a, "{a} vs {b}");
    }
    assert!(r.step_spread_ext_hz < 0.1);
}
