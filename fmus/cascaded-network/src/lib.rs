//! The model of `CascadedNetwork.fmu` (the binary is the crate in `fmu/`): the series string
//! of `n` DGs — each an averaged inverter behind its LC filter and line — feeding one R–L
//! load, in phasor or EMT fidelity (parameter `fidelity`). The physics is
//! `network::StringModel`, the same code the native simulation runs.
//!
//! Inputs per DG `k` (1-based): `V_ref_k` (RMS), `theta_k`, `omega_k` (phasor) or `v_ref_k`
//! (EMT, instantaneous), plus the load `R_load`, `L_load` (the master steps the load). Outputs:
//! `I` (RMS), `i` (instantaneous), per DG `P_k`, `Q_k` and the instantaneous terminal voltage
//! `v_k`, and `V_pcc`, `v_pcc`, `P_load`, `Q_load`. In phasor fidelity the outputs follow the
//! inputs at the same instant (feed-through): after `fmi2DoStep(t, h)` they are the solution for
//! the inputs set before the step. In EMT fidelity they are the state at `t + h` after
//! integrating over the step with the inputs held.
//!
//! The number of DGs and the default circuit come from `resources/network.json` (written by
//! `cascade-fmu build`); the variable table, and so the interface GUID, depends on them.
//!
//! The variable table ([`variables`], module `table`) is the single source of truth: value
//! references ([`vr`]), the runtime checks of the FMI layer, `modelDescription.xml` and its
//! GUID, the HTML documentation, the get/set dispatch and the state's parameter and input
//! blocks are all generated from its rows; the per-DG variables are one row template each.
//!
//! | module | what |
//! |---|---|
//! | `table` | the variable table and the numbering of the DGs, and the checks its rows name |
//! | `defaults` | `resources/network.json`: the string's circuit and start values |
//! | `model` | the model's fields, the circuit, initialisation and the step: the adapter to `network` |
//! | `state` | the model's part of a serialized FMU state |
//! | `wiring` | which controller variable connects to which network variable |

#![forbid(unsafe_code)]

mod dd;
mod defaults;
pub mod me;
mod model;
mod state;
mod table;
mod wiring;

pub use defaults::{BranchSpec, NetworkDefaults, SourceSpec, NETWORK_FILE};
pub use model::CascadedNetworkFmu;
pub use table::{variables, vr, Dg};
pub use wiring::{connections, connections_for};

use model_description::builder::ModelInfo;
use model_description::{fmi3, FmiModelDescription};

/// Default internal step of the EMT integration, s.
pub const H_MAX_DEFAULT_S: f64 = 5e-6;

/// The start of `fidelity` in the Model Exchange description: 2, the EMT ODE (the phasor
/// fidelity, 1, is algebraic outputs with the states standing still).
pub const ME_FIDELITY_START: i32 = 2;

pub fn model_info() -> ModelInfo {
    fmu_common::project_model_info::<CascadedNetworkFmu>(
        "The cascaded (series) string of DG inverters with LC filters, lines and an R-L load",
    )
}

pub fn model_description(d: &NetworkDefaults) -> Result<FmiModelDescription, String> {
    fmu_common::describe::<CascadedNetworkFmu>(model_info(), &variables_cs(d))
}

/// The variable table of the Co-Simulation descriptions: [`variables`] with each output's
/// `dependencies` the inputs the phasor fidelity reads (`V_ref_k`, `theta_k`, `omega_k`,
/// `R_load`, `L_load`), which its directional derivatives are along; `v_ref_k` (EMT) reaches
/// no output at the same instant (`docs/design.md` §6.15).
pub fn variables_cs(d: &NetworkDefaults) -> Vec<model_description::builder::VarDef> {
    let mut rows = variables(d);
    let deps = fmu_common::intern_vrs(dd::phasor_inputs(d.n()));
    for r in rows.iter_mut() {
        if r.causality == fmi_export::model::Causality::Output {
            r.depends_on = Some(deps);
        }
    }
    rows
}

/// The FMI 3.0 model description from the same table (`fmu_common::describe_fmi3`): the
/// variables of [`model_description`], each per-DG template (`V_ref_1` … `V_ref_n`) as one
/// array (`V_ref`, at `V_ref_1`'s value reference, sized by the constant `n`), plus the
/// independent variable `time`; its `instantiationToken` hashes [`model_description`]'s GUID
/// with the arrays (`docs/design.md` §6.11).
pub fn model_description_fmi3(d: &NetworkDefaults) -> Result<fmi3::ModelDescription, String> {
    fmu_common::describe_fmi3::<CascadedNetworkFmu>(model_info(), &variables_cs(d))
}

/// The description of the Model Exchange archive (module [`me`], `docs/design.md` §6.14):
/// `<ModelExchange>` only, the Co-Simulation table with the ODE's states and derivatives
/// ([`me::variables_me`]); another interface, so another GUID than [`model_description`]'s.
pub fn model_description_me(d: &NetworkDefaults) -> Result<FmiModelDescription, String> {
    fmu_common::describe::<CascadedNetworkFmu>(me_model_info(), &me::variables_me(d)?)
}

/// The FMI 3.0 Model Exchange description from the same table, the per-DG variables as arrays
/// as in [`model_description_fmi3`]; its `instantiationToken` hashes [`model_description_me`]'s
/// GUID with the arrays.
pub fn model_description_me_fmi3(d: &NetworkDefaults) -> Result<fmi3::ModelDescription, String> {
    fmu_common::describe_fmi3::<CascadedNetworkFmu>(me_model_info(), &me::variables_me(d)?)
}

/// The network's `ModelInfo` for Model Exchange: no `<CoSimulation>`, and the Model Exchange
/// capabilities of the FMI layer for this model (FMU states, directional derivatives; no
/// event indicators, `fmi2CompletedIntegratorStep` needed by nothing but called anyway).
fn me_model_info() -> ModelInfo {
    let base = model_info();
    let caps = model_description::MeCapabilities {
        provides_directional_derivative: true,
        completed_integrator_step_not_needed: true,
        ..model_description::MeCapabilities::from_co_simulation(&base.capabilities)
    };
    ModelInfo {
        model_exchange: Some(caps),
        co_simulation: false,
        ..base
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_export::model::{Fmi2Model, InstantiateArgs, StepOutcome};
    use fmi_export::Logger;

    /// A model of the paper's string, with its resources in a fresh folder.
    fn model(tag: &str) -> (CascadedNetworkFmu, std::path::PathBuf) {
        let cfg =
            design::Config::from_toml_str(include_str!("../../../examples/paper.toml")).unwrap();
        let dir = std::env::temp_dir().join(format!(
            "cascaded-network-test-{tag}-{}",
            std::process::id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let d = NetworkDefaults::from_config(&cfg).unwrap();
        std::fs::write(dir.join(NETWORK_FILE), d.to_json()).unwrap();
        let args = InstantiateArgs {
            instance_name: "test",
            resource_dir: Some(&dir),
            resource_location: None,
            guid: "",
            visible: false,
            logging_on: false,
            kind: fmi_export::Kind::CoSimulation,
        };
        let m = CascadedNetworkFmu::instantiate(&args, &Logger::silent("test")).unwrap();
        (m, dir)
    }

    /// The Real outputs (every one an InitialUnknown).
    fn outputs(m: &CascadedNetworkFmu) -> Vec<u32> {
        m.variables()
            .iter()
            .filter(|v| v.causality == fmi_export::model::Causality::Output)
            .filter(|v| v.base_type == fmi_export::model::BaseType::Real)
            .map(|v| v.vr)
            .collect()
    }

    // Found in an FMI 2.0.4 review: every output is an InitialUnknown, which a master may read
    // in Initialization Mode, but they were 0.0 until fmi2ExitInitializationMode.
    #[test]
    fn outputs_in_initialization_mode_follow_the_values_set_so_far() {
        let log = Logger::silent("test");
        for fidelity in [1, 2] {
            let (mut m, dir) = model(&format!("init-outputs-{fidelity}"));
            m.set_integer(vr::FIDELITY, fidelity, &log).unwrap();
            let read = |m: &mut CascadedNetworkFmu| -> Vec<u64> {
                outputs(m)
                    .iter()
                    .map(|&v| m.get_real(v, &log).unwrap().to_bits())
                    .collect()
            };
            let first = read(&mut m);
            // A later value applies to the next read.
            m.set_real(vr::R_LOAD, 9.0, &log).unwrap();
            m.set_real(vr::dg(2, vr::V_REF), 70.0, &log).unwrap();
            let before = read(&mut m);
            if fidelity == 1 {
                assert!(before.iter().any(|&x| f64::from_bits(x) != 0.0));
                assert_ne!(first, before, "R_load and V_ref_2 change the solution");
            }
            m.exit_initialization_mode(&log).unwrap();
            assert_eq!(before, read(&mut m), "fidelity {fidelity}");
            std::fs::remove_dir_all(&dir).unwrap();
        }
        // Values the network cannot solve: the read says why (as fmi2ExitInitializationMode
        // would), and reading a parameter still works.
        let (mut m, dir) = model("init-outputs-bad");
        m.set_integer(vr::dg(1, vr::SOURCE), 2, &log).unwrap();
        m.set_real(vr::dg(1, vr::C_F), 0.0, &log).unwrap();
        let e = m.get_real(vr::I, &log).unwrap_err();
        assert!(e.contains("source_1 = 2"), "{e}");
        assert_eq!(m.get_real(vr::dg(1, vr::C_F), &log), Ok(0.0));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_serialized_emt_state_continues_bit_for_bit() {
        // Long enough at one load for the composite step map to be built and used (then its
        // schedule is part of the state), then a load change and a restore in between.
        let log = Logger::silent("test");
        let (mut a, dir) = model("serialize-emt");
        a.set_integer(vr::FIDELITY, 2, &log).unwrap();
        a.exit_initialization_mode(&log).unwrap();
        let dt = controller::SAMPLE_PERIOD_S;
        let mut t = 0.0;
        let drive = |m: &mut CascadedNetworkFmu, t: f64| {
            for k in 1..=m.n {
                let v = 40.0 * (std::f64::consts::TAU * 50.0 * t + k as f64).sin();
                m.set_real(vr::dg(k, vr::V_REF_INST), v, &log).unwrap();
            }
        };
        let step = |m: &mut CascadedNetworkFmu, t: &mut f64| {
            drive(m, *t);
            assert!(matches!(m.do_step(*t, dt, &log), StepOutcome::Completed));
            *t += dt;
        };
        for _ in 0..100 {
            step(&mut a, &mut t);
        }
        let emt = a.model.as_ref().unwrap().emt().unwrap();
        assert!(
            emt.used_composite(),
            "the map is in use after 100 steps at one load"
        );
        let mut bytes = Vec::new();
        a.serialize_state(&mut bytes);
        let (mut b, dir_b) = model("serialize-emt-b");
        b.deserialize_state(&bytes).unwrap();
        let t0 = t;
        let mut tb = t0;
        for j in 0..60 {
            if j == 30 {
                a.set_real(vr::R_LOAD, 9.0, &log).unwrap();
                b.set_real(vr::R_LOAD, 9.0, &log).unwrap();
            }
            step(&mut a, &mut t);
            step(&mut b, &mut tb);
            for v in [
                vr::I_INST,
                vr::V_PCC_INST,
                vr::dg(1, vr::P),
                vr::dg(3, vr::V_OUT),
            ] {
                let (x, y) = (a.get_real(v, &log).unwrap(), b.get_real(v, &log).unwrap());
                assert_eq!(x.to_bits(), y.to_bits(), "step {j}, vr {v}: {x} vs {y}");
            }
        }
        // A malformed schedule is refused.
        let mut bad = bytes.clone();
        // From the end: the meters (length + 4·(n+2) values), seen, substeps, then h_s, R, L.
        let at = bytes.len() - (8 + 32 * (a.n + 2)) - 16 - 24;
        bad[at..at + 8].copy_from_slice(&f64::NAN.to_bits().to_le_bytes());
        assert!(b.deserialize_state(&bad).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
        std::fs::remove_dir_all(&dir_b).unwrap();
    }

    // Found by the misuse suite (tests/misuse): huge but finite inputs and parameters gave NaN or
    // infinite outputs with fmi2OK — a silently wrong number.
    #[test]
    fn a_non_finite_solution_is_refused_not_returned() {
        let log = Logger::silent("test");
        for fidelity in [1, 2] {
            let (mut m, dir) = model(&format!("input-{fidelity}"));
            m.set_integer(vr::FIDELITY, fidelity, &log).unwrap();
            m.exit_initialization_mode(&log).unwrap();
            assert!(matches!(m.do_step(0.0, 1e-4, &log), StepOutcome::Completed));
            let before = m.get_real(vr::I, &log).unwrap();
            let input = if fidelity == 1 {
                vr::V_REF
            } else {
                vr::V_REF_INST
            };
            m.set_real(vr::dg(1, input), 1e308, &log).unwrap();
            match m.do_step(1e-4, 1e-4, &log) {
                StepOutcome::Error(e) => assert!(e.contains("not finite"), "{e}"),
                other => panic!("fidelity {fidelity}: {other:?}"),
            }
            // The outputs keep their values from before the refused step.
            assert_eq!(m.get_real(vr::I, &log).unwrap().to_bits(), before.to_bits());
            std::fs::remove_dir_all(&dir).unwrap();
        }
        let (mut m, dir) = model("parameter");
        m.set_real(vr::dg(1, vr::L_LINE), 1e308, &log).unwrap();
        let refused = match m.exit_initialization_mode(&log) {
            Err(e) => e.contains("not finite"),
            Ok(()) => {
                matches!(m.do_step(0.0, 1e-4, &log), StepOutcome::Error(e) if e.contains("not finite"))
            }
        };
        assert!(refused, "L_line_1 = 1e308 must be refused");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_double_loop_source_is_refused_by_its_fmi_names() {
        let log = Logger::silent("test");
        let (mut m, dir) = model("sources");
        assert!(m.set_integer(vr::dg(1, vr::SOURCE), 3, &log).is_err());
        assert!(m.set_real(vr::dg(2, vr::KP_I), f64::NAN, &log).is_err());
        assert!(m.set_real(vr::dg(2, vr::U_MAX), f64::NAN, &log).is_err());
        m.set_real(vr::dg(2, vr::U_MAX), f64::INFINITY, &log)
            .unwrap();
        // A gain outside its declared range is refused when set (the layer names the variable).
        assert_eq!(
            m.set_real(vr::dg(2, vr::KP_I), 0.0, &log).unwrap_err(),
            "out of range (must be > 0)"
        );
        assert_eq!(
            m.set_real(vr::dg(3, vr::K_FF_V), 2.0, &log).unwrap_err(),
            "out of range (must be in [0, 1])"
        );
        std::fs::remove_dir_all(&dir).unwrap();
        // What one value cannot say is refused when initialisation ends, by the FMI names.
        let (mut m, dir) = model("source-c-f");
        m.set_integer(vr::dg(1, vr::SOURCE), 2, &log).unwrap();
        m.set_real(vr::dg(1, vr::C_F), 0.0, &log).unwrap();
        assert_eq!(
            m.exit_initialization_mode(&log).unwrap_err(),
            "DG 1: source_1 = 2 (double loop): c_f_f = 0: must be finite and > 0"
        );
        std::fs::remove_dir_all(&dir).unwrap();
        let (mut m, dir) = model("source-t-s");
        m.set_integer(vr::dg(1, vr::SOURCE), 2, &log).unwrap();
        // T_s in [1 ns, 1 s]: below it a double loop's discretisation is not finite.
        for t in [
            0.0,
            fmu_common::SMALLEST_POSITIVE,
            1e-9f64.next_down(),
            1.0f64.next_up(),
        ] {
            assert!(m.set_real(vr::T_S, t, &log).is_err(), "T_s = {t:e}");
        }
        for t in [1e-9, 1.0] {
            let (mut m, dir) = model(&format!("source-t-s-{t}"));
            m.set_integer(vr::dg(1, vr::SOURCE), 2, &log).unwrap();
            m.set_real(vr::T_S, t, &log).unwrap();
            m.exit_initialization_mode(&log)
                .unwrap_or_else(|e| panic!("T_s = {t:e}: {e}"));
            std::fs::remove_dir_all(&dir).unwrap();
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// `source_k = 2` in phasor fidelity: the closed loop's Thevenin equivalent, which all but
    /// removes the filter's drop (the terminal voltage follows the command).
    #[test]
    fn a_double_loop_source_regulates_the_terminal_voltage() {
        let log = Logger::silent("test");
        let mut p = Vec::new();
        for source in [1, 2] {
            let (mut m, dir) = model(&format!("regulates-{source}"));
            for k in 1..=m.n {
                m.set_integer(vr::dg(k, vr::SOURCE), source, &log).unwrap();
            }
            m.exit_initialization_mode(&log).unwrap();
            assert!(matches!(m.do_step(0.0, 1e-3, &log), StepOutcome::Completed));
            p.push(m.get_real(vr::V_PCC, &log).unwrap());
            std::fs::remove_dir_all(&dir).unwrap();
        }
        assert!(p[1] > p[0], "{p:?}");
    }

    /// The table's two accessors for the fast paths answer as the general ones: the setter
    /// without its message (`table_try_set_real`) takes a value exactly when `table_set_real`
    /// does and changes nothing otherwise, and the outputs' getter (`table_get_real_output`)
    /// gives each output's value and nothing for anything else. Over every value reference of
    /// the table (and some that are not), with values inside and outside each range.
    #[test]
    fn the_fast_accessors_of_the_table_agree_with_the_general_ones() {
        let (m, dir) = model("fast-accessors");
        let mut vrs: Vec<u32> = m.variables().iter().map(|v| v.vr).collect();
        vrs.extend([0, 3, 99, 100, 199, 250, 399, 400, u32::MAX]);
        let outs = outputs(&m);
        let snapshot = |m: &CascadedNetworkFmu| -> Vec<Option<u64>> {
            vrs.iter()
                .map(|&v| m.table_get_real(v).map(f64::to_bits))
                .collect()
        };
        let values = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            1e-12,
            2.0,
            1e9,
            -1e9,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            5e-324,
        ];
        let mut taken = 0;
        for &vr in &vrs {
            let expected_out = outs.contains(&vr).then(|| m.table_get_real(vr)).flatten();
            assert_eq!(
                m.table_get_real_output(vr).map(f64::to_bits),
                expected_out.map(f64::to_bits),
                "vr {vr}"
            );
            for &v in &values {
                let (mut a, mut b) = (m.clone(), m.clone());
                let ok = a.table_try_set_real(vr, v);
                let r = b.table_set_real(vr, v);
                assert_eq!(ok, matches!(r, Some(Ok(()))), "vr {vr} = {v}: {r:?}");
                assert_eq!(snapshot(&a), snapshot(&b), "vr {vr} = {v}");
                assert_eq!(a.stale, b.stale, "vr {vr} = {v}");
                if !ok {
                    assert_eq!(snapshot(&a), snapshot(&m), "vr {vr} = {v} refused");
                }
                taken += ok as usize;
            }
        }
        assert!(taken > 100, "{taken} values taken");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
