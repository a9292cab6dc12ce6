//! The paper's model against the numerical linearisation of the full closed loop.

mod common;

use common::*;
use stability::compare::compare_models;
use stability::configs::with_line_resistance;
use stability::equilibrium::equilibrium;
use stability::full::NetworkFrequency;
use stability::paper::{paper_matrix, power_sensitivities};
use stability::{analyse, AnalysisOptions, Microgrid, Model, SchemeKind};

/// Where the full model's extra effects vanish — no line resistance, `φ` not depending on `I`
/// (proportional sharing: fixed shares), reactances held at the operating point's frequency —
/// the two models are the same linearisation, so their eigenvalues and matrices agree to
/// ~1e-6 relative (measured: ~1e-9). Table 1's filters, resistive and Case 1 loads.
#[test]
fn paper_and_full_agree_when_the_extra_effects_vanish() {
    let cfg = with_line_resistance(&paper(), 0.0);
    let sys = Microgrid::new(&cfg, SchemeKind::Proportional).unwrap();
    let mut loads = vec![resistive(18.0), resistive(12.0), resistive(6.0)];
    loads.extend(case1(&cfg));
    for load in loads {
        let c = compare_models(&sys, &load, NetworkFrequency::Held).unwrap();
        println!(
            "R = {:.3} Ω, L = {:.2} mH: max relative eigenvalue difference {:.2e}, matrix {:.2e}, slowest {:.8} vs {:.8}",
            load.r_ohm,
            1e3 * load.l_h,
            c.max_rel_eig_diff,
            c.matrix_rel_diff,
            c.slowest_paper[0],
            c.slowest_full[0]
        );
        assert!(c.max_rel_eig_diff < 1e-6, "{c:?}");
        assert!(c.matrix_rel_diff < 1e-6, "{c:?}");
        assert!(c.slowest_rel_diff < 1e-6);
    }
}

/// Otherwise the difference is reported ([`compare_models`]) — printed here for the paper's
/// scheme at Case 1's loads: (a) with the reactances following the frequency, (b) with `φ(I)`
/// as well (the paper's scheme), (c) with 0.2 Ω of line resistance in every line. The effects
/// are small (≲ 1e-4 on the slow modes) but not zero.
#[test]
fn differences_of_the_full_model_are_reported() {
    let base = paper();
    let cases = [
        (
            "proportional, reactances follow f",
            base.clone(),
            SchemeKind::Proportional,
        ),
        (
            "optimal (φ(I)), reactances follow f",
            base.clone(),
            SchemeKind::Optimal,
        ),
        (
            "optimal, R_line = 0.2 Ω",
            with_line_resistance(&base, 0.2),
            SchemeKind::Optimal,
        ),
    ];
    for (name, cfg, scheme) in cases {
        let sys = Microgrid::new(&cfg, scheme).unwrap();
        for load in case1(&cfg) {
            let c = compare_models(&sys, &load, NetworkFrequency::MeanOfDgs).unwrap();
            println!(
                "{name}, R = {:.3} Ω: slowest paper {:.8} full {:.8} (relative {:.2e}); max eigenvalue difference {:.2e}; matrix {:.2e}",
                load.r_ohm, c.slowest_paper[0], c.slowest_full[0], c.slowest_rel_diff, c.max_rel_eig_diff, c.matrix_rel_diff
            );
            assert!(c.max_rel_eig_diff.is_finite() && c.max_rel_eig_diff < 1e-2);
            assert!(c.matrix_rel_diff > 1e-9, "the effects should be visible");
        }
    }
}

/// `T_Pδ`, `T_Qδ` (analytic, Thevenin equivalents) against central differences of
/// `Circuit::solve_phasor` itself.
#[test]
fn analytic_power_sensitivities_match_the_network_code() {
    let cfg = with_line_resistance(&paper(), 0.3);
    let sys = Microgrid::new(&cfg, SchemeKind::Optimal).unwrap();
    let load = case1(&cfg)[1];
    let op = equilibrium(&sys, &load).unwrap();
    let (tp, tq) = power_sensitivities(&sys, &op);
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for j in 0..3 {
        let mut d = op.delta_rad.clone();
        d[j] += h;
        let sp = sys
            .circuit()
            .solve_phasor(&op.v_rms, &d, op.omega_rad_s, &load)
            .unwrap();
        d[j] -= 2.0 * h;
        let sm = sys
            .circuit()
            .solve_phasor(&op.v_rms, &d, op.omega_rad_s, &load)
            .unwrap();
        for i in 0..3 {
            let dp = (sp.p_w[i] - sm.p_w[i]) / (2.0 * h);
            let dq = (sp.q_var[i] - sm.q_var[i]) / (2.0 * h);
            worst = worst
                .max((dp - tp[(i, j)]).abs() / tp.abs().max())
                .max((dq - tq[(i, j)]).abs() / tq.abs().max());
        }
    }
    println!("analytic vs numerical ∂P/∂δ, ∂Q/∂δ: worst relative difference {worst:.2e}");
    assert!(worst < 1e-7);
    // Rows sum to zero: a common phase shift moves no power.
    for i in 0..3 {
        assert!(tp.row(i).sum().abs() < 1e-9 * tp.abs().max());
        assert!(tq.row(i).sum().abs() < 1e-9 * tq.abs().max());
    }
    // The A matrix's structure (eq. 26, corrected).
    let a = paper_matrix(&sys, &op);
    let w_c = cfg.grid.w_c_rad_s;
    assert!((a[(0, 0)] + w_c).abs() < 1e-12 && (a[(4, 4)] + w_c).abs() < 1e-12);
    assert!((a[(1, 7)] - w_c * tp[(1, 1)]).abs() < 1e-9 * a[(1, 7)].abs());
    let g = std::f64::consts::TAU * cfg.grid.h_hz_per_pu / (op.phi[2] * cfg.grid.s_base_va);
    assert!((a[(8, 2)] - g).abs() < 1e-15 && a[(8, 5)] == 0.0 && a[(8, 8)] == 0.0);
}

/// The paper model's `n × n` reduction gives the `3n × 3n` matrix's spectrum.
#[test]
fn reduced_paper_spectrum_equals_the_full_size_one() {
    let cfg = paper();
    let sys = Microgrid::new(&cfg, SchemeKind::Optimal).unwrap();
    for load in case1(&cfg) {
        let mut e = Vec::new();
        for reduced in [false, true] {
            let opts = AnalysisOptions {
                reduced_paper: Some(reduced),
                participation: Some(false),
                ..AnalysisOptions::default()
            };
            e.push(
                analyse(&sys, &load, Model::Paper, &opts)
                    .unwrap()
                    .spectrum
                    .eigenvalues(),
            );
        }
        for (a, b) in e[0].iter().zip(&e[1]) {
            assert!(
                (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-9 * a[0].hypot(a[1]).max(1.0),
                "{a:?} vs {b:?}"
            );
        }
    }
}

/// The equilibrium is a fixed point of the full right-hand side, and the full Jacobian keeps
/// the rotational symmetry to rounding.
#[test]
fn equilibrium_is_a_fixed_point_and_rotation_is_exact() {
    let cfg = paper();
    let sys = Microgrid::new(&cfg, SchemeKind::Optimal).unwrap();
    for load in case1(&cfg) {
        let op = equilibrium(&sys, &load).unwrap();
        let lin = stability::full::full_matrix(&sys, &op, &Default::default()).unwrap();
        assert!(
            lin.equilibrium_residual < 1e-9,
            "{}",
            lin.equilibrium_residual
        );
        assert!(lin.rotation_residual < 1e-9, "{}", lin.rotation_residual);
        let f = op.f_hz;
        let total: f64 = op.p_w.iter().sum();
        // The frequency reports the total power, and P_i/ΣP = φ_i.
        assert!((f - (49.0 + 0.1 * total / 1000.0)).abs() < 1e-9);
        for (p, phi) in op.p_w.iter().zip(&op.phi) {
            assert!((p / total - phi).abs() < 1e-9);
        }
    }
}
