//! `get_reals` and `set_reals`, the network's one-call-at-a-time getter and setter (the FMI
//! layer's `fmi2GetReal` / `fmi2SetReal` go through them), against `get_real` and `set_real`
//! value by value, in every mode the model has (Initialization Mode with the outputs to
//! solve, stepping, Model Exchange): the same values, the same refusal at the same index, and
//! the same model afterwards.

mod common;
use cascaded_network::{vr, CascadedNetworkFmu};
use common::{instance, resources};
use fmi_export::model::{BaseType, Causality, Fmi2Model, Variability};
use fmi_export::{Kind, Logger};

/// Every Real value reference of the model, and the Real inputs (settable while stepping).
fn real_vrs(m: &CascadedNetworkFmu) -> (Vec<u32>, Vec<u32>) {
    let reals: Vec<_> = m
        .variables()
        .iter()
        .filter(|v| v.base_type == BaseType::Real)
        .collect();
    let all = reals.iter().map(|v| v.vr).collect();
    let inputs = reals
        .iter()
        .filter(|v| v.causality == Causality::Input && v.variability == Variability::Continuous)
        .map(|v| v.vr)
        .collect();
    (all, inputs)
}

/// Both getters over every Real variable: equal, bit for bit (NaN included).
fn same_reads(a: &mut CascadedNetworkFmu, b: &mut CascadedNetworkFmu, vrs: &[u32], when: &str) {
    let log = Logger::silent("t");
    let mut batch = vec![0.0; vrs.len()];
    let r = a.get_reals(vrs, &mut batch, &log);
    let single: Vec<Result<f64, String>> = vrs.iter().map(|vr| b.get_real(*vr, &log)).collect();
    match r {
        Ok(()) => {
            for ((vr, x), y) in vrs.iter().zip(&batch).zip(&single) {
                let y = y
                    .as_ref()
                    .unwrap_or_else(|e| panic!("{when}: vr {vr}: {e}"));
                assert_eq!(x.to_bits(), y.to_bits(), "{when}: vr {vr}");
            }
        }
        Err((k, e)) => {
            assert_eq!(single.iter().position(|r| r.is_err()), Some(k), "{when}");
            assert_eq!(single[k].as_ref().unwrap_err(), &e, "{when}");
        }
    }
}

/// `set_reals` on `a`, `set_real` one by one (to the first refusal) on `b`.
fn set_both(a: &mut CascadedNetworkFmu, b: &mut CascadedNetworkFmu, vrs: &[u32], x: &[f64]) {
    let log = Logger::silent("t");
    let batch = a.set_reals(vrs, x, &log);
    let mut single = Ok(());
    for (k, (vr, v)) in vrs.iter().zip(x).enumerate() {
        if let Err(e) = b.set_real(*vr, *v, &log) {
            single = Err((k, e));
            break;
        }
    }
    assert_eq!(batch, single, "vrs {vrs:?}, values {x:?}");
}

/// Inputs to set, some refused: a NaN in the middle, an unknown value reference, a load
/// resistance of zero (out of range).
fn cases(inputs: &[u32]) -> Vec<(Vec<u32>, Vec<f64>)> {
    let v = |k: usize, off| vr::dg(k, off);
    vec![
        (
            vec![
                v(1, vr::V_REF_INST),
                v(2, vr::V_REF_INST),
                v(3, vr::V_REF_INST),
            ],
            vec![40.0, 50.0, 60.0],
        ),
        (
            vec![
                v(1, vr::V_REF_INST),
                v(2, vr::V_REF_INST),
                v(3, vr::V_REF_INST),
            ],
            vec![41.0, f64::NAN, 61.0],
        ),
        (
            vec![v(1, vr::V_REF_INST), 999_999, v(3, vr::V_REF_INST)],
            vec![42.0, 1.0, 62.0],
        ),
        (vec![vr::R_LOAD, v(2, vr::V_REF_INST)], vec![0.0, 52.0]),
        (vec![vr::R_LOAD], vec![7.5]),
        (
            inputs.to_vec(),
            inputs
                .iter()
                .enumerate()
                .map(|(k, _)| 1.0 + k as f64)
                .collect(),
        ),
        (vec![], vec![]),
    ]
}

fn run(kind: Kind) {
    // One folder per test: the two tests run in parallel, and each writes its file.
    let (dir, _) = resources(&format!("batched-{kind:?}"));
    let log = Logger::silent("t");
    let (mut a, mut b) = (instance(&dir, kind), instance(&dir, kind));
    let (all, inputs) = real_vrs(&a);
    assert!(inputs.len() >= 4, "inputs {inputs:?}");
    for m in [&mut a, &mut b] {
        m.setup_experiment(0.0, None, None, &log).unwrap();
        m.enter_initialization_mode(&log).unwrap();
    }
    for (vrs, x) in cases(&inputs) {
        set_both(&mut a, &mut b, &vrs, &x);
        same_reads(&mut a, &mut b, &all, "initialization mode");
    }
    for m in [&mut a, &mut b] {
        set_inputs(m, &log);
        m.exit_initialization_mode(&log).unwrap();
    }
    for step in 0..5 {
        let t = step as f64 / 12800.0;
        for (vrs, x) in cases(&inputs) {
            set_both(&mut a, &mut b, &vrs, &x);
            same_reads(&mut a, &mut b, &all, "after a set");
        }
        set_inputs(&mut a, &log);
        set_inputs(&mut b, &log);
        if kind == Kind::CoSimulation {
            let (sa, sb) = (
                a.do_step(t, 1.0 / 12800.0, &log),
                b.do_step(t, 1.0 / 12800.0, &log),
            );
            assert_eq!(format!("{sa:?}"), format!("{sb:?}"));
        } else {
            for m in [&mut a, &mut b] {
                m.set_time(t + 1.0 / 12800.0, &log).unwrap();
            }
        }
        same_reads(&mut a, &mut b, &all, "after a step");
    }
}

fn set_inputs(m: &mut CascadedNetworkFmu, log: &Logger) {
    for k in 1..=3 {
        m.set_real(vr::dg(k, vr::V_REF_INST), 40.0 + k as f64, log)
            .unwrap();
    }
    m.set_real(vr::R_LOAD, 5.0, log).unwrap();
}

#[test]
fn co_simulation_batches_equal_value_by_value() {
    run(Kind::CoSimulation);
}

#[test]
fn model_exchange_batches_equal_value_by_value() {
    run(Kind::ModelExchange);
}
