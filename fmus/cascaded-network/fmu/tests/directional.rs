//! The Co-Simulation network's directional derivatives through the binary's exported
//! `fmi2GetDirectionalDerivative` and `fmi3GetDirectionalDerivative` (this crate's cdylib,
//! loaded by our importer), against central differences of its outputs (`docs/design.md`
//! §6.15):
//! * phasor fidelity: the partials of every output along every input equal the difference of
//!   the outputs one step gives for the inputs moved either way;
//! * EMT fidelity: every partial is exactly zero, and so is the difference of the outputs read
//!   after the input moved at the same communication point (no feed-through);
//! * what the description declares: `providesDirectionalDerivative(s)="true"`, each output's
//!   dependencies the phasor inputs, and no nonzero partial outside them.

#[path = "../../../dg-controller/fmu/tests/agreement/mod.rs"]
#[allow(dead_code)]
mod agreement;

use cascaded_network::{vr, NetworkDefaults, NETWORK_FILE};
use importer::{Fmu, Instance};

fn defaults() -> NetworkDefaults {
    let cfg =
        design::Config::from_toml_str(include_str!("../../../../examples/paper.toml")).unwrap();
    NetworkDefaults::from_config(&cfg).unwrap()
}

/// The paper's network as an FMI 2.0 folder and as an FMI 3.0 folder (the same binary).
fn folders(d: &NetworkDefaults) -> [agreement::Folder; 2] {
    let xml2 = model_description::to_xml(&cascaded_network::model_description(d).unwrap()).unwrap();
    let files = [(NETWORK_FILE, d.to_json())];
    let f2 = agreement::folder(
        "CascadedNetwork",
        "cascaded-network-fmu",
        "cascaded_network_fmu",
        &xml2,
        &files,
    );
    let xml3 =
        model_description::fmi3::to_xml(&cascaded_network::model_description_fmi3(d).unwrap())
            .unwrap();
    let f3 = agreement::folder(
        "CascadedNetwork",
        "cascaded-network-fmu",
        "cascaded_network_fmu",
        &xml3,
        &files,
    );
    let tuple = importer::host_platform().unwrap().fmi3_tuple();
    std::fs::create_dir_all(f3.0.join(format!("binaries/{tuple}"))).unwrap();
    std::fs::rename(
        f3.0.join("binaries/linux64/CascadedNetwork.so"),
        f3.0.join(format!("binaries/{tuple}/CascadedNetwork.so")),
    )
    .unwrap();
    [f2, f3]
}

fn outputs(d: &NetworkDefaults) -> Vec<u32> {
    let mut v = vec![
        vr::I,
        vr::I_INST,
        vr::V_PCC,
        vr::V_PCC_INST,
        vr::P_LOAD,
        vr::Q_LOAD,
    ];
    for k in 1..=d.n() {
        v.extend([vr::P, vr::Q, vr::V_OUT, vr::I_F].map(|o| vr::dg(k, o)));
    }
    v
}

fn inputs(d: &NetworkDefaults) -> Vec<u32> {
    let mut v = vec![vr::R_LOAD, vr::L_LOAD];
    for k in 1..=d.n() {
        v.extend([vr::V_REF, vr::THETA, vr::OMEGA, vr::V_REF_INST].map(|o| vr::dg(k, o)));
    }
    v
}

/// An instance whose value calls take the table's (FMI 2.0) value references: each is
/// translated by name to the opened FMU's (in FMI 3.0, the element `X[k]` of array `X` that
/// our importer's view offers for `X_k`, gathered by the importer into whole arrays).
struct Net {
    inst: Instance,
    map: std::collections::HashMap<u32, u32>,
}

impl std::ops::Deref for Net {
    type Target = Instance;
    fn deref(&self) -> &Instance {
        &self.inst
    }
}

impl Net {
    fn tr(&self, vrs: &[u32]) -> Vec<u32> {
        vrs.iter().map(|v| self.map[v]).collect()
    }
    fn get_real(&self, vrs: &[u32]) -> Result<Vec<f64>, importer::FmiError> {
        self.inst.get_real(&self.tr(vrs))
    }
    fn set_real(&self, vrs: &[u32], x: &[f64]) -> Result<importer::Status, importer::FmiError> {
        self.inst.set_real(&self.tr(vrs), x)
    }
    fn get_directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
    ) -> Result<Vec<f64>, importer::FmiError> {
        self.inst
            .get_directional_derivative(&self.tr(unknowns), &self.tr(knowns), seed)
    }
}

/// An initialised instance at an operating point away from the start values: unequal
/// amplitudes, phases and frequencies, an R-L load; EMT with sinusoidal `v_ref_k`, stepped
/// for 20 ms so that the state is away from rest.
fn instance(fmu: &Fmu, d: &NetworkDefaults, fidelity: i32) -> Net {
    let map = cascaded_network::variables(d)
        .iter()
        .map(|v| (v.vr, fmu.vr(v.name).unwrap().value_reference))
        .collect();
    let inst = Net {
        inst: fmu.instantiate("dd", false, false).unwrap(),
        map,
    };
    inst.set_integer(&[vr::FIDELITY], &[fidelity]).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    let n = d.n();
    let w = std::f64::consts::TAU * 50.0;
    for k in 1..=n {
        let x = k as f64;
        inst.set_real(
            &[
                vr::dg(k, vr::V_REF),
                vr::dg(k, vr::THETA),
                vr::dg(k, vr::OMEGA),
            ],
            &[30.0 + 5.0 * x, 0.02 * x - 0.03, w + 0.1 * x - 0.2],
        )
        .unwrap();
    }
    inst.set_real(&[vr::R_LOAD, vr::L_LOAD], &[9.0, 4e-3])
        .unwrap();
    inst.exit_initialization_mode().unwrap();
    let dt = 1.0 / 12800.0;
    for s in 0..256 {
        let t = s as f64 * dt;
        if fidelity == 2 {
            for k in 1..=n {
                let v = 60.0 * (w * t + 0.1 * k as f64).sin();
                inst.set_real(&[vr::dg(k, vr::V_REF_INST)], &[v]).unwrap();
            }
        }
        inst.do_step(t, dt, true).unwrap();
    }
    inst
}

/// The step of each input's difference: 1e-4 Ω, 1e-7 H, 1e-3 V, 1e-5 rad, 1e-3 rad/s.
fn step(v: u32) -> f64 {
    match v {
        vr::R_LOAD => 1e-4,
        vr::L_LOAD => 1e-7,
        _ => match v % vr::DG_STRIDE {
            vr::V_REF | vr::V_REF_INST => 1e-3,
            vr::THETA => 1e-5,
            _ => 1e-3,
        },
    }
}

#[test]
fn the_descriptions_declare_the_derivatives_and_their_dependencies() {
    let d = defaults();
    let md = cascaded_network::model_description(&d).unwrap();
    assert!(
        md.co_simulation
            .as_ref()
            .unwrap()
            .provides_directional_derivative
    );
    let md3 = cascaded_network::model_description_fmi3(&d).unwrap();
    let xml3 = model_description::fmi3::to_xml(&md3).unwrap();
    assert!(xml3.contains("providesDirectionalDerivatives=\"true\""));
    let phasor: Vec<u32> = {
        let mut v: Vec<u32> = inputs(&d)
            .into_iter()
            .filter(|v| *v < 100 || v % vr::DG_STRIDE != vr::V_REF_INST)
            .collect();
        v.sort_unstable();
        v
    };
    let vars = md.variables();
    for u in &md.model_structure.outputs.unknowns {
        let deps: Vec<u32> = u
            .dependencies
            .as_ref()
            .expect("every output lists its dependencies")
            .iter()
            .map(|i| vars[*i as usize - 1].value_reference)
            .collect();
        let mut deps = deps;
        deps.sort_unstable();
        assert_eq!(deps, phasor, "{}", vars[u.index as usize - 1].name);
    }
}

#[test]
fn phasor_partials_equal_central_differences_in_fmi2_and_fmi3() {
    let d = defaults();
    let outs = outputs(&d);
    let ins = inputs(&d);
    for folder in folders(&d) {
        let fmu = Fmu::open(&folder.0).unwrap();
        let version = fmu.model_description().fmi_version.clone();
        let inst = instance(&fmu, &d, 1);
        let base = inst.get_real(&ins).unwrap();
        let y0 = inst.get_real(&outs).unwrap();
        let mut worst = 0.0f64;
        let mut t = 256.0 / 12800.0;
        let dt = 1.0 / 12800.0;
        for (j, &kv) in ins.iter().enumerate() {
            let dd = inst
                .get_directional_derivative(&outs, &[kv], &[1.0])
                .unwrap();
            let h = step(kv);
            // The outputs a step gives with this input moved by ±h (phasor: memoryless).
            let mut at = |delta: f64| {
                inst.set_real(&[kv], &[base[j] + delta]).unwrap();
                inst.do_step(t, dt, true).unwrap();
                t += dt;
                let y = inst.get_real(&outs).unwrap();
                inst.set_real(&[kv], &[base[j]]).unwrap();
                y
            };
            let (yp, ym) = (at(h), at(-h));
            for i in 0..outs.len() {
                let fd = (yp[i] - ym[i]) / (2.0 * h);
                // The differences' rounding: 64 ulps of the largest output of the kind.
                let rounding =
                    64.0 * f64::EPSILON * y0.iter().map(|y| y.abs()).fold(0.0, f64::max) / h;
                let err = (dd[i] - fd).abs();
                let scale = dd[i].abs().max(fd.abs());
                assert!(
                    err <= 1e-6 * scale + rounding,
                    "FMI {version}: d {} / d {kv}: {} vs {fd}",
                    outs[i],
                    dd[i]
                );
                if rounding < 1e-8 * fd.abs() {
                    worst = worst.max(err / fd.abs());
                }
            }
            // v_ref_k is no phasor input: its column is zero.
            if kv % vr::DG_STRIDE == vr::V_REF_INST && kv >= vr::DG_STRIDE {
                assert!(dd.iter().all(|x| *x == 0.0), "{kv}: {dd:?}");
            } else {
                assert!(dd.iter().any(|x| *x != 0.0), "{kv}: {dd:?}");
            }
        }
        // A seed over several knowns is the sum of their columns.
        let knowns = [vr::R_LOAD, vr::dg(2, vr::THETA), vr::dg(3, vr::OMEGA)];
        let seed = [0.3, -2.0, 0.7];
        let combined = inst
            .get_directional_derivative(&outs, &knowns, &seed)
            .unwrap();
        let mut sum = vec![0.0; outs.len()];
        for (k, s) in knowns.iter().zip(seed) {
            let col = inst
                .get_directional_derivative(&outs, &[*k], &[1.0])
                .unwrap();
            for (a, c) in sum.iter_mut().zip(col) {
                *a += s * c;
            }
        }
        for (a, b) in combined.iter().zip(&sum) {
            assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0), "{a} vs {b}");
        }
        println!(
            "FMI {version}, phasor: {} outputs x {} inputs, worst relative error {worst:.2e} \
             where the differences' rounding is below 1e-8 of the change",
            outs.len(),
            ins.len()
        );
    }
}

#[test]
fn emt_outputs_have_no_feedthrough_in_fmi2_and_fmi3() {
    let d = defaults();
    let outs = outputs(&d);
    let ins = inputs(&d);
    for folder in folders(&d) {
        let fmu = Fmu::open(&folder.0).unwrap();
        let inst = instance(&fmu, &d, 2);
        let y0 = inst.get_real(&outs).unwrap();
        assert!(
            y0.iter().any(|y| y.abs() > 1.0),
            "a state away from rest: {y0:?}"
        );
        let base = inst.get_real(&ins).unwrap();
        for (j, &kv) in ins.iter().enumerate() {
            let dd = inst
                .get_directional_derivative(&outs, &[kv], &[1.0])
                .unwrap();
            assert!(dd.iter().all(|x| *x == 0.0), "{kv}: {dd:?}");
            // Moving the input at this communication point leaves the outputs as they are.
            inst.set_real(&[kv], &[base[j] + 10.0 * step(kv)]).unwrap();
            let y = inst.get_real(&outs).unwrap();
            assert_eq!(y, y0, "{kv}");
            inst.set_real(&[kv], &[base[j]]).unwrap();
        }
    }
}

#[test]
fn what_is_no_output_or_input_is_refused_by_name() {
    let d = defaults();
    let [f2, _f3] = folders(&d);
    let fmu = Fmu::open(&f2.0).unwrap();
    let inst = instance(&fmu, &d, 1);
    let e = inst
        .get_directional_derivative(&[vr::I], &[vr::dg(1, vr::L_F)], &[1.0])
        .unwrap_err();
    let log = inst.log_records();
    assert!(
        log.iter()
            .any(|r| r.message.contains("L_f_1 is not an input")),
        "{e}: {log:?}"
    );
    let _ = inst
        .get_directional_derivative(&[vr::R_LOAD], &[vr::R_LOAD], &[1.0])
        .unwrap_err();
    assert!(inst
        .log_records()
        .iter()
        .any(|r| r.message.contains("R_load is not an output")));
}
