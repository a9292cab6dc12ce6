//! Physical faults at the PCC and inputs beyond the circuit's range: what the string does
//! (README "Faults and limits").

use network::{emt::Emt, Branch, Circuit, Fidelity, Load, NetInputs, StringModel};
use num_complex::Complex64;
use std::f64::consts::{PI, SQRT_2};

const W: f64 = 2.0 * PI * 50.0;

fn paper_circuit() -> Circuit {
    Circuit::new(
        [1.5e-3, 1.6e-3, 1.2e-3]
            .iter()
            .map(|&l| Branch {
                l_f_h: 1.5e-3,
                r_f_ohm: 0.4,
                c_f_f: 20e-6,
                r_d_ohm: 3.3,
                l_line_h: l,
                r_line_ohm: 0.05,
            })
            .collect(),
    )
    .unwrap()
}

const V: [f64; 3] = [20.0, 35.0, 55.0];
const TH: [f64; 3] = [0.0, 0.05, -0.03];

/// Runs the EMT string from rest for `t` s with sources `√2 V_k sin(ωt + θ_k)`; returns the
/// outputs of every step.
fn emt_run(c: &Circuit, load: &Load, t: f64, dt: f64) -> Vec<network::emt::Outputs> {
    let mut e = Emt::new(c.clone(), 5e-6).unwrap();
    let steps = (t / dt).round() as usize;
    (1..=steps)
        .map(|k| {
            let tk = k as f64 * dt;
            let u: Vec<f64> = (0..3)
                .map(|j| SQRT_2 * V[j] * (W * tk + TH[j]).sin())
                .collect();
            e.step(dt, load, &u).unwrap()
        })
        .collect()
}

#[test]
fn open_circuit_carries_no_current_and_shows_the_open_circuit_voltage() {
    let c = paper_circuit();
    let open = c.solve_phasor(&V, &TH, W, &Load::OPEN).unwrap();
    assert_eq!(open.i_rms_a, 0.0);
    assert!(open.p_w.iter().chain(&open.q_var).all(|&x| x == 0.0));
    assert_eq!((open.p_load_w, open.q_load_var), (0.0, 0.0));
    // The limit of a very large resistance.
    let big = c
        .solve_phasor(
            &V,
            &TH,
            W,
            &Load {
                r_ohm: 1e12,
                l_h: 0.0,
            },
        )
        .unwrap();
    assert!(
        (open.v_pcc - big.v_pcc).norm() <= 1e-6 * open.v_pcc.norm(),
        "{} vs {}",
        open.v_pcc,
        big.v_pcc
    );
    for k in 0..3 {
        assert!((open.v_out[k] - big.v_out[k]).norm() <= 1e-6 * open.v_out[k].norm());
    }
    // EMT: the current is 0 at every step, the PCC voltage settles to the phasor's.
    let dt = controller::SAMPLE_PERIOD_S;
    let run = emt_run(&c, &Load::OPEN, 0.2, dt);
    assert!(run.iter().all(|o| o.i_s_a == 0.0 && o.v_pcc_v.is_finite()));
    let t_end = run.len() as f64 * dt;
    let want = SQRT_2 * (open.v_pcc * Complex64::from_polar(1.0, W * t_end)).im;
    let got = run.last().unwrap().v_pcc_v;
    // Within 2 % of the amplitude: the sources are held over each step (a phase lag of
    // ω·dt/2 = 0.012 rad).
    assert!(
        (got - want).abs() <= 0.02 * SQRT_2 * open.v_pcc.norm(),
        "{got} vs {want}"
    );
}

#[test]
fn opening_the_load_interrupts_the_current_at_once() {
    let c = paper_circuit();
    let mut m = StringModel::new(c, Fidelity::Emt, 5e-6, W).unwrap();
    let dt = controller::SAMPLE_PERIOD_S;
    let zeros = [0.0; 3];
    let omega = [W; 3];
    let mut last = (0.0, 0.0, Vec::new());
    let mut loaded = 0.0;
    for k in 1..=1280 {
        let t = k as f64 * dt;
        let u: Vec<f64> = (0..3)
            .map(|j| SQRT_2 * V[j] * (W * t + TH[j]).sin())
            .collect();
        let load = if k <= 640 {
            Load {
                r_ohm: 12.0,
                l_h: 5e-3,
            }
        } else {
            Load::OPEN
        };
        let inp = NetInputs {
            v_rms: &zeros,
            theta_rad: &zeros,
            omega_rad_s: &omega,
            v_inst: &u,
            load,
        };
        let o = m.step(dt, &inp).unwrap();
        if k == 640 {
            assert!(o.i_rms_a > 1.0, "loaded: {o:?}");
            loaded = o.p_load_w;
        }
        if k > 640 {
            assert_eq!(o.i_inst_a, 0.0, "step {k}");
            assert!(o.v_pcc_inst_v.is_finite() && o.v_pcc_rms_v.is_finite());
        }
        last = (o.i_rms_a, o.p_load_w, o.p_w.clone());
    }
    // The meters (SOGIs) follow: RMS current and powers decay to 0 once the current is gone.
    assert!(last.0 < 1e-3, "I = {}", last.0);
    assert!(
        last.1.abs() < 1e-4 * loaded,
        "P_load = {} of {loaded}",
        last.1
    );
    assert!(
        last.2.iter().all(|p| p.abs() < 1e-4 * loaded),
        "P = {:?}",
        last.2
    );
}

#[test]
fn short_circuit_current_is_limited_by_filters_and_lines() {
    let c = paper_circuit();
    let short = Load {
        r_ohm: 0.0,
        l_h: 0.0,
    };
    assert!(short.is_short());
    let s = c.solve_phasor(&V, &TH, W, &short).unwrap();
    assert!(s.i_rms_a.is_finite() && s.i_rms_a > 0.0);
    assert_eq!(s.v_pcc, Complex64::new(0.0, 0.0));
    assert_eq!((s.p_load_w, s.q_load_var), (0.0, 0.0));
    // Every watt the DGs deliver is lost in the lines and filters.
    let p: f64 = s.p_w.iter().sum();
    assert!(p > 0.0 && p.is_finite());
    // EMT from rest: finite, and the current settles to the phasor's amplitude.
    let run = emt_run(&c, &short, 0.3, controller::SAMPLE_PERIOD_S);
    assert!(run.iter().all(|o| o.i_s_a.is_finite()));
    let tail = &run[run.len() - 256..];
    let peak = tail.iter().map(|o| o.i_s_a.abs()).fold(0.0, f64::max);
    assert!(
        (peak - SQRT_2 * s.i_rms_a).abs() <= 0.02 * SQRT_2 * s.i_rms_a,
        "{peak} vs {}",
        SQRT_2 * s.i_rms_a
    );
    // Without lines or filters a short circuit has no defined current: refused.
    let bare = Circuit::new(vec![
        Branch {
            l_f_h: 0.0,
            r_f_ohm: 0.0,
            c_f_f: 0.0,
            r_d_ohm: 0.0,
            l_line_h: 0.0,
            r_line_ohm: 0.0,
        };
        3
    ])
    .unwrap();
    let e = bare.solve_phasor(&V, &TH, W, &short).unwrap_err();
    assert!(e.0.contains("zero impedance"), "{e}");
    let e = Emt::new(bare, 5e-6)
        .unwrap()
        .step(1e-4, &short, &[1.0, 1.0, 1.0])
        .unwrap_err();
    assert!(e.0.contains("neither inductance nor resistance"), "{e}");
}

#[test]
fn loads_that_are_not_a_resistance_are_refused() {
    let c = paper_circuit();
    for (r, l) in [
        (f64::NAN, 0.0),
        (-1.0, 0.0),
        (f64::NEG_INFINITY, 0.0),
        (10.0, f64::INFINITY),
        (10.0, -1e-3),
    ] {
        let load = Load { r_ohm: r, l_h: l };
        let e = c.solve_phasor(&V, &TH, W, &load).unwrap_err();
        assert!(e.0.contains("load"), "{r} {l}: {e}");
        let e = Emt::new(c.clone(), 5e-6)
            .unwrap()
            .step(1e-4, &load, &[1.0, 1.0, 1.0])
            .unwrap_err();
        assert!(e.0.contains("load"), "{r} {l}: {e}");
    }
}

/// Found by `fuzz/run.sh` (fmu_state, a restored state with sources of −1.4e306 V at
/// 5.7e47 rad/s): finite but absurd inputs overflowed to NaN outputs that the network FMU
/// returned with fmi2OK. Now an error naming the output.
#[test]
fn inputs_that_overflow_the_solution_are_an_error_not_nan() {
    let zeros = [0.0; 3];
    let omega = [W; 3];
    for fid in [Fidelity::Emt, Fidelity::Phasor] {
        let mut m = StringModel::new(paper_circuit(), fid, 5e-6, W).unwrap();
        let huge = [1.5e308, 1.5e308, 0.0];
        let (v_rms, v_inst) = match fid {
            Fidelity::Phasor => (huge, zeros),
            Fidelity::Emt => (zeros, huge),
        };
        let inp = NetInputs {
            v_rms: &v_rms,
            theta_rad: &zeros,
            omega_rad_s: &omega,
            v_inst: &v_inst,
            load: Load {
                r_ohm: 12.0,
                l_h: 0.0,
            },
        };
        let e = m.step(controller::SAMPLE_PERIOD_S, &inp).unwrap_err();
        assert!(e.0.contains("not finite"), "{}: {e}", fid.name());
    }
}

/// Found by `fuzz/run.sh` (fmu_state, a timeout: a restored state with `h_max = 1.3e-12 s`):
/// one step of 1/12800 s ran 6e7 substeps, and up to 1e9 were accepted. Now the internal step
/// is at least 1 ns and one step at most 1e7 substeps.
#[test]
fn the_work_of_one_emt_step_is_bounded() {
    let c = paper_circuit();
    let e = Emt::new(c.clone(), 1.3e-12).unwrap_err();
    assert!(e.0.contains("at least 1e-9"), "{e}");
    let load = Load {
        r_ohm: 12.0,
        l_h: 0.0,
    };
    let mut fine = Emt::new(c.clone(), network::emt::MIN_H_MAX_S).unwrap();
    assert!(fine
        .step(controller::SAMPLE_PERIOD_S, &load, &[1.0; 3])
        .is_ok());
    let e = fine.step(1.0, &load, &[1.0; 3]).unwrap_err();
    assert!(e.0.contains("1e7 internal steps"), "{e}");
    let e = StringModel::new(c, Fidelity::Emt, 0.0, W).unwrap_err();
    assert!(e.0.contains("at least"), "{e}");
}
