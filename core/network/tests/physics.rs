//! The two fidelities against each other and against closed forms.

use network::{emt::Emt, Branch, Circuit, Load};
use num_complex::Complex64;
use std::f64::consts::{PI, SQRT_2};

fn paper_circuit(with_filter: bool) -> Circuit {
    let lines = [1.5e-3, 1.6e-3, 1.2e-3];
    Circuit::new(
        lines
            .iter()
            .map(|&l| Branch {
                l_f_h: if with_filter { 1.5e-3 } else { 0.0 },
                r_f_ohm: if with_filter { 0.4 } else { 0.0 },
                c_f_f: if with_filter { 20e-6 } else { 0.0 },
                r_d_ohm: if with_filter { 3.3 } else { 0.0 },
                l_line_h: l,
                r_line_ohm: 0.05,
            })
            .collect(),
    )
    .unwrap()
}

#[test]
fn phasor_without_filter_is_eq_3_to_7() {
    let c = paper_circuit(false);
    let w = 2.0 * PI * 50.0;
    let load = Load {
        r_ohm: 12.0,
        l_h: 5e-3,
    };
    let v = [20.0, 35.0, 55.0];
    let th = [0.0, 0.05, -0.03];
    let s = c.solve_phasor(&v, &th, w, &load).unwrap();
    // z' = 1 / (z_x + Σ z_i) = |z'| e^{jθ'}: P_i = V_i |z'| Σ V_j cos(δ_i − δ_j − θ') (eq. 6),
    // Q_i = V_i |z'| Σ V_j sin(δ_i − δ_j − θ') (eq. 7).
    let z = Complex64::new(12.0 + 0.15, w * (5e-3 + 4.3e-3));
    let zp = 1.0 / z;
    for i in 0..3 {
        let mut p = 0.0;
        let mut q = 0.0;
        for j in 0..3 {
            let ang = th[i] - th[j] - zp.arg();
            p += v[i] * zp.norm() * v[j] * ang.cos();
            q += v[i] * zp.norm() * v[j] * ang.sin();
        }
        assert!((s.p_w[i] - p).abs() < 1e-9, "P_{i}: {} vs {p}", s.p_w[i]);
        assert!(
            (s.q_var[i] - q).abs() < 1e-9,
            "Q_{i}: {} vs {q}",
            s.q_var[i]
        );
    }
    // Power balance: Σ P_i = P_load + line losses.
    let losses = 0.15 * s.i_rms_a * s.i_rms_a;
    let sum_p: f64 = s.p_w.iter().sum();
    assert!((sum_p - s.p_load_w - losses).abs() < 1e-9);
    let sum_q: f64 = s.q_var.iter().sum();
    let q_lines = w * 4.3e-3 * s.i_rms_a * s.i_rms_a;
    assert!((sum_q - s.q_load_var - q_lines).abs() < 1e-9);
}

#[test]
fn load_from_power_draws_that_power() {
    let w = 2.0 * PI * 50.0;
    let l = Load::from_power(683.0, 185.0, 110.0, w);
    let z = Complex64::new(l.r_ohm, w * l.l_h);
    let i = 110.0 / z.norm();
    assert!((l.r_ohm * i * i - 683.0).abs() < 1e-9);
    assert!((w * l.l_h * i * i - 185.0).abs() < 1e-9);
}

/// EMT with sinusoidal sources settles to the phasor solution: cycle-averaged powers and the
/// RMS current agree.
#[test]
fn emt_steady_state_equals_phasor() {
    for with_filter in [false, true] {
        let c = paper_circuit(with_filter);
        let f = 49.9;
        let w = 2.0 * PI * f;
        let load = Load {
            r_ohm: 15.0,
            l_h: 8e-3,
        };
        let v = [25.0, 38.0, 52.0];
        let th = [0.02, -0.01, 0.0];
        let ph = c.solve_phasor(&v, &th, w, &load).unwrap();
        let mut emt = Emt::new(c.clone(), 5e-6).unwrap();
        let dt = controller::SAMPLE_PERIOD_S;
        let steps_per_cycle = controller::SAMPLE_RATE_HZ / f;
        let settle = (0.5 * controller::SAMPLE_RATE_HZ) as usize;
        let mut t = 0.0;
        let run = |emt: &mut Emt, t: &mut f64| {
            let t0 = *t;
            let o = emt
                .step_with(dt, &load, |k, tau| {
                    SQRT_2 * v[k] * (w * (t0 + tau) + th[k]).sin()
                })
                .unwrap();
            *t += dt;
            o
        };
        for _ in 0..settle {
            run(&mut emt, &mut t);
        }
        // Average over 10 whole cycles (integrate with the trapezoid of the samples).
        let n = (10.0 * steps_per_cycle).round() as usize;
        let mut p = [0.0; 3];
        let mut i2 = 0.0;
        for _ in 0..n {
            let o = run(&mut emt, &mut t);
            for (pk, ok) in p.iter_mut().zip(&o.p_w) {
                *pk += ok / n as f64;
            }
            i2 += o.i_s_a * o.i_s_a / n as f64;
        }
        for (k, (pe, pp)) in p.iter().zip(&ph.p_w).enumerate() {
            let rel = (pe - pp).abs() / pp.abs();
            assert!(
                rel < 2e-3,
                "filter {with_filter}, DG {k}: EMT {pe} vs phasor {pp}"
            );
        }
        let rel = (i2.sqrt() - ph.i_rms_a).abs() / ph.i_rms_a;
        assert!(rel < 2e-3, "I: {} vs {}", i2.sqrt(), ph.i_rms_a);
    }
}

/// Started from the phasor steady state, EMT stays there (no start-up transient), at any step.
#[test]
fn emt_warm_start_from_phasor_and_large_steps_are_stable() {
    let c = paper_circuit(true);
    let w = 2.0 * PI * 50.0;
    let load = Load {
        r_ohm: 18.0,
        l_h: 2e-3,
    };
    let v = [30.0, 40.0, 45.0];
    let th = [0.0; 3];
    let ph = c.solve_phasor(&v, &th, w, &load).unwrap();
    let mut emt = Emt::new(c.clone(), 2e-6).unwrap();
    emt.set_from_phasor(&ph, w);
    let i0 = emt.state().i_s_a;
    assert!((i0 - SQRT_2 * ph.i.im).abs() < 1e-12);
    // One period later the current is back where it was.
    let period = 1.0 / 50.0;
    let steps = 256;
    let dt = period / steps as f64;
    let mut t = 0.0;
    for _ in 0..steps {
        let t0 = t;
        emt.step_with(dt, &load, |k, tau| {
            SQRT_2 * v[k] * (w * (t0 + tau) + th[k]).sin()
        })
        .unwrap();
        t += dt;
    }
    assert!(
        (emt.state().i_s_a - i0).abs() < 1e-3 * ph.i_rms_a,
        "{} vs {i0}",
        emt.state().i_s_a
    );
    // Huge steps (h_max 1 s: one trapezoidal step) stay bounded.
    let mut e2 = Emt::new(c, 1.0).unwrap();
    for _ in 0..1000 {
        let o = e2.step(0.5, &load, &[100.0, -50.0, 30.0]).unwrap();
        assert!(o.i_s_a.is_finite() && o.i_s_a.abs() < 100.0);
    }
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let c = paper_circuit(true);
    let w = 2.0 * PI * 50.0;
    let load = Load {
        r_ohm: 18.0,
        l_h: 0.0,
    };
    assert!(c.solve_phasor(&[1.0, 2.0], &[0.0; 3], w, &load).is_err());
    assert!(c.solve_phasor(&[1.0; 3], &[0.0; 3], 0.0, &load).is_err());
    assert!(c
        .solve_phasor(&[f64::NAN, 1.0, 1.0], &[0.0; 3], w, &load)
        .is_err());
    assert!(c
        .solve_phasor(
            &[1.0; 3],
            &[0.0; 3],
            w,
            &Load {
                r_ohm: -1.0,
                l_h: 0.0
            }
        )
        .is_err());
    let mut e = Emt::new(c, 1e-5).unwrap();
    assert!(e.step(0.0, &load, &[0.0; 3]).is_err());
    assert!(e.step(-1.0, &load, &[0.0; 3]).is_err());
    assert!(e.step(f64::NAN, &load, &[0.0; 3]).is_err());
    assert!(e.step(1e-4, &load, &[f64::INFINITY, 0.0, 0.0]).is_err());
    assert!(e.step(1e-4, &load, &[0.0; 2]).is_err());
    assert!(e.step(1e9, &load, &[0.0; 3]).is_err());
    assert!(Circuit::new(vec![]).is_err());
    // Short circuit: load 0 Ω is fine (lines limit the current).
    let short = Load {
        r_ohm: 0.0,
        l_h: 0.0,
    };
    let o = e.step(1e-3, &short, &[10.0, 10.0, 10.0]).unwrap();
    assert!(o.i_s_a.is_finite());
}
