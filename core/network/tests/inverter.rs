//! `network::inverter` against the EMT network: `controller::InnerLoop` closing the loop around
//! one DG of `network::emt::Emt` with a series R–L load, in steady state, against
//! `V_o = G·V_ref − Z_o·I_o` (`docs/design.md` §3.5).
//!
//! `cargo test -p network --test inverter -- --nocapture` prints the agreement.

use controller::{InnerGains, InnerLoop, InnerSamples, InnerState};
use network::emt::{Emt, State};
use network::inverter::{Inverter, LcFilter, SampledPlant};
use network::{Branch, Circuit, Load};
use num_complex::Complex64;
use std::f64::consts::{SQRT_2, TAU};

const T: f64 = controller::SAMPLE_PERIOD_S;
/// EMT sub-steps per control sample, for the fundamentals of the continuous waveforms.
const FINE: usize = 16;

fn circuit(f: &LcFilter) -> Circuit {
    Circuit::new(vec![Branch {
        l_f_h: f.l_f_h,
        r_f_ohm: f.r_f_ohm,
        c_f_f: f.c_f_f,
        r_d_ohm: f.r_d_ohm,
        l_line_h: 0.0,
        r_line_ohm: 0.0,
    }])
    .unwrap()
}

#[test]
fn the_sampled_plant_is_the_emt_filter_over_a_held_step() {
    for f in [LcFilter::TABLE_1, LcFilter::TABLE_2] {
        let p = SampledPlant::new(&f, T);
        let mut emt = Emt::new(circuit(&f), T / 2000.0).unwrap();
        let x0 = [2.0, 50.0];
        emt.set_state(State {
            i_f_a: vec![x0[0]],
            v_c_v: vec![x0[1]],
            i_s_a: 0.0,
        })
        .unwrap();
        let u = 100.0;
        emt.step(T, &Load::OPEN, &[u]).unwrap();
        let s = emt.state();
        for (r, got) in [s.i_f_a[0], s.v_c_v[0]].into_iter().enumerate() {
            let want = p.phi[r][0] * x0[0] + p.phi[r][1] * x0[1] + p.gamma_u[r] * u;
            assert!(
                (got - want).abs() < 1e-8 * want.abs().max(1.0),
                "{f:?}, state {r}: EMT {got}, ZOH {want}"
            );
        }
    }
}

/// The fundamentals (RMS phasors, `x = √2·Im(X e^{jωt})`) of `v_o` and `i_o` in the EMT, from
/// `settle_s` on over one second (whole cycles at any whole frequency in Hz).
fn emt_fundamentals(
    f: &LcFilter,
    g: &InnerGains<f64>,
    load: &Load,
    v_ref_rms: f64,
    f_hz: f64,
    f_res_hz: f64,
    settle_s: f64,
) -> (Complex64, Complex64) {
    let lp = InnerLoop::new(*g, T).unwrap();
    let mut st = InnerState::default();
    // h_max: 4 trapezoidal substeps per EMT step of T/FINE.
    let mut emt = Emt::new(circuit(f), T / (4 * FINE) as f64 * (1.0 + 1e-9)).unwrap();
    let (w, w_res) = (TAU * f_hz, TAU * f_res_hz);
    let n_settle = (settle_s / T).round() as usize;
    let n_window = (1.0 / T).round() as usize;
    let (mut v_acc, mut i_acc) = (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0));
    let mut v_o = 0.0;
    for k in 0..n_settle + n_window {
        let t_k = k as f64 * T;
        let s = emt.state();
        let samples = InnerSamples {
            v_o_v: v_o,
            i_f_a: s.i_f_a[0],
            i_o_a: s.i_s_a,
        };
        let v_ref = SQRT_2 * v_ref_rms * (w * t_k).sin();
        let u = lp.step(&mut st, v_ref, w_res, &samples);
        for j in 1..=FINE {
            let out = emt.step(T / FINE as f64, load, &[u]).unwrap();
            v_o = out.v_out_v[0];
            if k >= n_settle {
                let t = t_k + j as f64 * T / FINE as f64;
                let e = Complex64::from_polar(1.0, -w * t);
                v_acc += v_o * e;
                i_acc += out.i_s_a * e;
            }
        }
    }
    let scale = Complex64::new(0.0, SQRT_2 / (n_window * FINE) as f64);
    (v_acc * scale, i_acc * scale)
}

struct Case {
    name: &'static str,
    filter: LcFilter,
    gains: InnerGains<f64>,
    v_rms: f64,
    load: Load,
}

/// Gains near those `design::inner` computes for the two filters (any stable set serves).
fn cases() -> Vec<Case> {
    let g1 = InnerGains {
        kp_v_a_per_v: 0.045,
        kr_v_a_per_vs: 2.4,
        w_r_rad_s: 0.0,
        kp_i_v_per_a: 7.4,
        k_ff_i: 1.0,
        k_ff_v: 1.0,
        u_max_v: f64::INFINITY,
    };
    let g2 = InnerGains {
        kp_v_a_per_v: 0.08,
        kr_v_a_per_vs: 4.2,
        kp_i_v_per_a: 3.46,
        ..g1
    };
    let w_nom = TAU * 50.0;
    let l1 = Load::from_power(500.0, 250.0, 110.0, w_nom);
    let l2 = Load::from_power(200.0, 100.0, 100.0, w_nom);
    let (t1, t2) = (LcFilter::TABLE_1, LcFilter::TABLE_2);
    let mk = |name, filter, gains, v_rms, load| Case {
        name,
        filter,
        gains,
        v_rms,
        load,
    };
    vec![
        mk("Table 1", t1, g1, 110.0, l1),
        mk("Table 2", t2, g2, 100.0, l2),
        // Finite loop gain at ω: the Thevenin impedance is no longer ≈ 0.
        mk(
            "Table 1, w_r = 20 rad/s",
            t1,
            InnerGains {
                w_r_rad_s: 20.0,
                ..g1
            },
            110.0,
            l1,
        ),
        mk(
            "Table 2, no resonator",
            t2,
            InnerGains {
                kr_v_a_per_vs: 0.0,
                ..g2
            },
            100.0,
            l2,
        ),
        mk(
            "Table 1, feed-forwards 0.5",
            t1,
            InnerGains {
                k_ff_i: 0.5,
                k_ff_v: 0.5,
                ..g1
            },
            110.0,
            l1,
        ),
    ]
}

#[test]
fn the_thevenin_response_is_the_emt_steady_state() {
    let mut worst_p: f64 = 0.0;
    let mut worst_v: f64 = 0.0;
    for c in cases() {
        let inv = Inverter::new(c.filter, c.gains, T).unwrap();
        // (f_hz, f_res_hz): tuned, and (detuned) the resonator at 50 Hz, the reference at 49, 51.
        for (f_hz, f_res_hz) in [
            (49.0, 49.0),
            (50.0, 50.0),
            (51.0, 51.0),
            (49.0, 50.0),
            (51.0, 50.0),
        ] {
            let (w, w_res) = (TAU * f_hz, TAU * f_res_hz);
            let th = inv.response(w, w_res);
            let (v_o, i_o) =
                emt_fundamentals(&c.filter, &c.gains, &c.load, c.v_rms, f_hz, f_res_hz, 0.6);
            let v_ref = Complex64::new(c.v_rms, 0.0);
            // The relation itself, with the EMT's current.
            let v_rel = th.k * v_ref - th.z_th * i_o;
            let dv = (v_rel - v_o).norm() / v_o.norm();
            // The phasor network's prediction: the DG as a Thevenin source into the load.
            let z_load = Complex64::new(c.load.r_ohm, w * c.load.l_h);
            let i_ph = th.k * v_ref / (th.z_th + z_load);
            let s_ph = (th.k * v_ref - th.z_th * i_ph) * i_ph.conj();
            let s_emt = v_o * i_o.conj();
            let dp = (s_ph.re - s_emt.re).abs() / s_emt.re;
            let dq = (s_ph.im - s_emt.im).abs() / s_emt.norm();
            println!(
                "{:28} {f_hz} Hz (res. {f_res_hz} Hz): |G| = {:.6} ∠ {:+.4}°, |Z_o| = {:.4} Ω ∠ {:+.1}°; \
                 EMT P = {:.3} W, Q = {:.3} var; phasor − EMT: P {:+.2e}, Q {:+.2e} (of |S|), \
                 |ΔV_o|/|V_o| {:.2e}",
                c.name,
                th.k.norm(),
                th.k.arg().to_degrees(),
                th.z_th.norm(),
                th.z_th.arg().to_degrees(),
                s_emt.re,
                s_emt.im,
                (s_ph.re - s_emt.re) / s_emt.re,
                (s_ph.im - s_emt.im) / s_emt.norm(),
                dv
            );
            worst_p = worst_p.max(dp).max(dq);
            worst_v = worst_v.max(dv);
        }
    }
    println!("worst: powers {worst_p:.2e}, |ΔV_o|/|V_o| {worst_v:.2e}");
    // The target was 0.5 % on the powers. Measured (when the model landed): powers within
    // 4.5e-6 of |S|, V_o within 5.4e-6, the worst at Table 2's filter (the EMT's integration
    // error and the images in i_o, which the relation takes as a sinusoid). The bounds leave
    // a factor of 10.
    assert!(worst_p < 5e-5, "powers off by {worst_p}");
    assert!(worst_v < 5e-5, "V_o off by {worst_v}");
}
