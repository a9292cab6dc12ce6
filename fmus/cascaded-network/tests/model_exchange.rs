//! The network's Model Exchange (module `me`) through the model's `Fmi2Model` methods, as the
//! FMI layer calls them: integrated by an importer's fixed-step RK4 with the inputs held over
//! each 1/12800 s (as a Co-Simulation master holds them), it reproduces the Co-Simulation EMT
//! instance's instantaneous outputs; its directional derivatives equal central differences of
//! its own derivatives and outputs; its FMU state round-trips; and the phasor fidelity gives
//! the Co-Simulation phasor outputs and directional derivatives with the states standing still.

mod common;
use cascaded_network::me::{DERIVATIVE_VR, STATE_VR};
use cascaded_network::{vr, CascadedNetworkFmu};
use common::{instance, resources};
use fmi_export::model::{Fmi2Model, StepOutcome};
use fmi_export::{Kind, Logger};
use std::f64::consts::TAU;

const DT: f64 = 1.0 / 12800.0;

/// The sources: three sinusoids near the paper's operating point.
fn sources(t: f64) -> [f64; 3] {
    let w = TAU * 50.0;
    [0.0, 1.0, 2.0].map(|k| 45.0 * (w * t + 0.1 * k).sin() * std::f64::consts::SQRT_2)
}

fn set_inputs(m: &mut CascadedNetworkFmu, v: [f64; 3], r_load: f64, log: &Logger) {
    for (k, x) in v.iter().enumerate() {
        m.set_real(vr::dg(k + 1, vr::V_REF_INST), *x, log).unwrap();
    }
    m.set_real(vr::R_LOAD, r_load, log).unwrap();
}

/// A Model Exchange instance initialised with the sources at `t` and `R_load = r_load`.
fn initialised_me(dir: &std::path::Path, t: f64, r_load: f64) -> CascadedNetworkFmu {
    let log = Logger::silent("t");
    let mut me = instance(dir, Kind::ModelExchange);
    me.setup_experiment(0.0, None, None, &log).unwrap();
    me.enter_initialization_mode(&log).unwrap();
    set_inputs(&mut me, sources(t), r_load, &log);
    me.exit_initialization_mode(&log).unwrap();
    me
}

#[test]
fn rk4_over_held_inputs_reproduces_the_co_simulation_emt() {
    let log = Logger::silent("t");
    let (dir, _) = resources("rk4");
    let mut cs = instance(&dir, Kind::CoSimulation);
    let mut me = instance(&dir, Kind::ModelExchange);
    cs.set_integer(vr::FIDELITY, 2, &log).unwrap();
    for m in [&mut cs, &mut me] {
        m.setup_experiment(0.0, None, None, &log).unwrap();
        m.enter_initialization_mode(&log).unwrap();
        set_inputs(m, sources(0.0), 16.0, &log);
        m.exit_initialization_mode(&log).unwrap();
    }
    let nx = me.continuous_states();
    assert_eq!(nx, 17, "2·3 circuit + i_s + 2·3 + 4 meter states");
    let outs = [
        vr::I_INST,
        vr::V_PCC_INST,
        vr::dg(1, vr::V_OUT),
        vr::dg(3, vr::I_F),
    ];
    let (mut x, mut k) = (
        vec![0.0; nx],
        [vec![0.0; nx], vec![0.0; nx], vec![0.0; nx], vec![0.0; nx]],
    );
    let mut worst = [0.0f64; 4];
    let mut peak = [0.0f64; 4];
    let sub = 16;
    let h = DT / sub as f64;
    for step in 0..1280 {
        let t = step as f64 * DT;
        // The load steps from 16 to 9 Ohm at 50 ms: an input event for the importer.
        let r_load = if t < 0.05 { 16.0 } else { 9.0 };
        let v = sources(t);
        set_inputs(&mut cs, v, r_load, &log);
        assert_eq!(cs.do_step(t, DT, &log), StepOutcome::Completed);
        set_inputs(&mut me, v, r_load, &log);
        me.get_continuous_states(&mut x, &log).unwrap();
        for _ in 0..sub {
            let x0 = x.clone();
            let stage = |m: &mut CascadedNetworkFmu, xs: &[f64], out: &mut Vec<f64>| {
                m.set_continuous_states(xs, &log).unwrap();
                m.get_derivatives(out, &log).unwrap();
            };
            stage(&mut me, &x0, &mut k[0]);
            let x1: Vec<f64> = (0..nx).map(|i| x0[i] + 0.5 * h * k[0][i]).collect();
            stage(&mut me, &x1, &mut k[1]);
            let x2: Vec<f64> = (0..nx).map(|i| x0[i] + 0.5 * h * k[1][i]).collect();
            stage(&mut me, &x2, &mut k[2]);
            let x3: Vec<f64> = (0..nx).map(|i| x0[i] + h * k[2][i]).collect();
            stage(&mut me, &x3, &mut k[3]);
            for i in 0..nx {
                x[i] = x0[i] + h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
            }
            me.set_continuous_states(&x, &log).unwrap();
        }
        for (j, o) in outs.iter().enumerate() {
            let (a, b) = (
                cs.get_real(*o, &log).unwrap(),
                me.get_real(*o, &log).unwrap(),
            );
            worst[j] = worst[j].max((a - b).abs());
            peak[j] = peak[j].max(a.abs());
        }
    }
    for j in 0..4 {
        let rel = worst[j] / peak[j];
        println!(
            "output {}: max |ME - CS| = {:.3e} of peak {:.3}",
            outs[j], rel, peak[j]
        );
        assert!(rel < 2e-4, "output {}: {rel:e}", outs[j]);
    }
}

#[test]
fn directional_derivatives_equal_central_differences() {
    let log = Logger::silent("t");
    let (dir, _) = resources("dd");
    let mut me = instance(&dir, Kind::ModelExchange);
    me.setup_experiment(0.0, None, None, &log).unwrap();
    me.enter_initialization_mode(&log).unwrap();
    set_inputs(&mut me, sources(0.003), 14.0, &log);
    me.set_real(vr::L_LOAD, 5e-3, &log).unwrap();
    me.exit_initialization_mode(&log).unwrap();
    let nx = me.continuous_states();
    // A state away from rest.
    let x: Vec<f64> = (0..nx)
        .map(|j| 3.0 * ((j as f64) * 0.7).sin() + 0.5)
        .collect();
    me.set_continuous_states(&x, &log).unwrap();
    let mut unknowns: Vec<u32> = (0..nx as u32).map(|j| DERIVATIVE_VR + j).collect();
    unknowns.extend([
        vr::I,
        vr::I_INST,
        vr::V_PCC,
        vr::P_LOAD,
        vr::dg(2, vr::P),
        vr::dg(3, vr::Q),
    ]);
    let mut knowns: Vec<u32> = (0..nx as u32).map(|j| STATE_VR + j).collect();
    knowns.extend([
        vr::dg(1, vr::V_REF_INST),
        vr::dg(2, vr::OMEGA),
        vr::R_LOAD,
        vr::L_LOAD,
    ]);
    let value = |m: &mut CascadedNetworkFmu, v: u32| m.get_real(v, &log).unwrap();
    let mut worst = 0.0f64;
    for (j, &kv) in knowns.iter().enumerate() {
        let mut d = vec![0.0; unknowns.len()];
        me.directional_derivative(&unknowns, &[kv], &[1.0], &mut d, &log)
            .unwrap();
        // Central difference of the same unknowns along this known.
        let base = value(&mut me, kv);
        let step = 1e-6 * base.abs().max(1e-3);
        let at = |m: &mut CascadedNetworkFmu, delta: f64| -> Vec<f64> {
            if kv >= STATE_VR {
                let mut xs = x.clone();
                xs[j] += delta;
                m.set_continuous_states(&xs, &log).unwrap();
            } else {
                m.set_real(kv, base + delta, &log).unwrap();
            }
            let r = unknowns.iter().map(|u| value(m, *u)).collect();
            m.set_continuous_states(&x, &log).unwrap();
            if kv < STATE_VR {
                m.set_real(kv, base, &log).unwrap();
            }
            r
        };
        let (plus, minus) = (at(&mut me, step), at(&mut me, -step));
        for (i, dv) in d.iter().enumerate() {
            let fd = (plus[i] - minus[i]) / (2.0 * step);
            // The central difference's own rounding: a few ulps of the values over the step.
            let floor = 1e-12 * plus[i].abs().max(minus[i].abs()) / step;
            let rel = (fd - dv).abs() / fd.abs().max(dv.abs()).max(floor).max(1e-300);
            worst = worst.max(rel);
            assert!(
                rel <= 1e-6,
                "d {} / d {kv}: analytic {dv:e}, central difference {fd:e} ({rel:e})",
                unknowns[i]
            );
        }
    }
    println!(
        "{} unknowns x {} knowns: largest relative difference {worst:e}",
        unknowns.len(),
        knowns.len()
    );
}

#[test]
fn state_round_trips_and_phasor_outputs_are_algebraic() {
    let log = Logger::silent("t");
    let (dir, _) = resources("rt");
    let mut me = initialised_me(&dir, 0.001, 12.0);
    let nx = me.continuous_states();
    let x: Vec<f64> = (0..nx).map(|j| j as f64 - 4.0).collect();
    me.set_continuous_states(&x, &log).unwrap();
    let mut bytes = Vec::new();
    me.serialize_state(&mut bytes);
    let mut other = instance(&dir, Kind::ModelExchange);
    other.deserialize_state(&bytes).unwrap();
    let mut back = vec![0.0; nx];
    other.get_continuous_states(&mut back, &log).unwrap();
    assert_eq!(back, x);
    assert_eq!(
        other.get_real(vr::I_INST, &log).unwrap().to_bits(),
        me.get_real(vr::I_INST, &log).unwrap().to_bits()
    );

    // Phasor fidelity: the states stand still, the outputs follow the phasor inputs at once
    // and equal a Co-Simulation phasor instance's.
    let mut ph = instance(&dir, Kind::ModelExchange);
    let mut cs = instance(&dir, Kind::CoSimulation);
    for m in [&mut ph, &mut cs] {
        m.set_integer(vr::FIDELITY, 1, &log).unwrap();
        m.setup_experiment(0.0, None, None, &log).unwrap();
        m.enter_initialization_mode(&log).unwrap();
        m.exit_initialization_mode(&log).unwrap();
    }
    let mut dx = vec![1.0; nx];
    ph.get_derivatives(&mut dx, &log).unwrap();
    assert!(dx.iter().all(|d| *d == 0.0));
    for m in [&mut ph, &mut cs] {
        m.set_real(vr::dg(2, vr::V_REF), 40.0, &log).unwrap();
        m.set_real(vr::R_LOAD, 10.0, &log).unwrap();
    }
    assert_eq!(cs.do_step(0.0, 1e-3, &log), StepOutcome::Completed);
    for o in [
        vr::I,
        vr::V_PCC,
        vr::dg(1, vr::P),
        vr::dg(2, vr::Q),
        vr::Q_LOAD,
    ] {
        assert_eq!(
            ph.get_real(o, &log).unwrap(),
            cs.get_real(o, &log).unwrap(),
            "output {o}"
        );
    }
    // Its directional derivatives are the phasor solution's, as a Co-Simulation phasor
    // instance's (module `dd`); a state's column and a derivative's row are zero.
    let (mut a, mut b) = ([0.0], [0.0]);
    ph.directional_derivative(&[vr::I], &[vr::R_LOAD], &[1.0], &mut a, &log)
        .unwrap();
    cs.directional_derivative(&[vr::I], &[vr::R_LOAD], &[1.0], &mut b, &log)
        .unwrap();
    assert_eq!(a, b);
    assert!(a[0] < 0.0, "more resistance, less current: {a:?}");
    let mut z = [1.0, 1.0];
    ph.directional_derivative(&[vr::I, DERIVATIVE_VR], &[STATE_VR], &[1.0], &mut z, &log)
        .unwrap();
    assert_eq!(z, [0.0, 0.0]);
}

/// The derivatives are evaluated once per change and then reused (`Me::touch`): after every
/// kind of change (states, a DG's input, the load) they equal those of a fresh instance
/// restored from the same FMU state, which has evaluated nothing yet; read one by one with
/// `get_real` they equal `get_derivatives`.
#[test]
fn cached_derivatives_follow_every_change() {
    let log = Logger::silent("t");
    let (dir, _) = resources("cache");
    let mut me = initialised_me(&dir, 0.002, 12.0);
    let nx = me.continuous_states();
    let derivatives = |m: &mut CascadedNetworkFmu| {
        let mut dx = vec![0.0; nx];
        m.get_derivatives(&mut dx, &log).unwrap();
        dx
    };
    let fresh = |m: &CascadedNetworkFmu| {
        let mut bytes = Vec::new();
        m.serialize_state(&mut bytes);
        let mut other = instance(&dir, Kind::ModelExchange);
        other.deserialize_state(&bytes).unwrap();
        derivatives(&mut other)
    };
    let mut before = derivatives(&mut me);
    assert_eq!(before, fresh(&me));
    let x: Vec<f64> = (0..nx).map(|j| 0.5 * j as f64 - 1.0).collect();
    type Change = Box<dyn Fn(&mut CascadedNetworkFmu)>;
    let changes: [(&str, Change); 3] = [
        (
            "states",
            Box::new(move |m| m.set_continuous_states(&x, &Logger::silent("t")).unwrap()),
        ),
        (
            "v_ref_2",
            Box::new(|m| {
                m.set_real(vr::dg(2, vr::V_REF_INST), -30.0, &Logger::silent("t"))
                    .unwrap()
            }),
        ),
        (
            "R_load",
            Box::new(|m| m.set_real(vr::R_LOAD, 7.5, &Logger::silent("t")).unwrap()),
        ),
    ];
    for (what, change) in &changes {
        change(&mut me);
        let after = derivatives(&mut me);
        assert_ne!(after, before, "{what}: the change moves the derivatives");
        assert_eq!(after, fresh(&me), "{what}");
        for (j, d) in after.iter().enumerate() {
            let one = me.get_real(DERIVATIVE_VR + j as u32, &log).unwrap();
            assert_eq!(one.to_bits(), d.to_bits(), "{what}: der(x_{j})");
        }
        before = after;
    }
}
