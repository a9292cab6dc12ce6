//! Physical faults as an importer meets them: the packaged FMUs, loaded by our importer, at
//! open and short circuit, at start-up with no current, beyond their tables and with a
//! missing dispatch table — the status, the logged reason and the outputs (README "Faults and
//! limits").

mod common;

use importer::{Fmu, Instance, Status};

const DT: f64 = controller::SAMPLE_PERIOD_S;

fn fmu(name: &str) -> Fmu {
    Fmu::open(common::paper_fmus().join(name)).unwrap()
}

/// An instance through initialisation, with integer parameters set before it ends.
fn ready(fmu: &Fmu, name: &str, ints: &[(&str, i32)]) -> Instance {
    let inst = fmu.instantiate(name, false, true).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    for (n, v) in ints {
        inst.set_integer(&[fmu.integer_vr(n).unwrap()], &[*v])
            .unwrap();
    }
    inst.exit_initialization_mode().unwrap();
    inst
}

fn reals(fmu: &Fmu, names: &[&str]) -> Vec<u32> {
    names.iter().map(|n| fmu.real_vr(n).unwrap()).collect()
}

/// The network with in-phase DG references of 110/3 V at 50 Hz (instantaneous ones at `t`).
fn drive(net: &Fmu, inst: &Instance, t: f64) {
    let w = 2.0 * std::f64::consts::PI * 50.0;
    for k in 1..=3 {
        let vr = reals(
            net,
            &[
                &format!("V_ref_{k}"),
                &format!("theta_{k}"),
                &format!("omega_{k}"),
                &format!("v_ref_{k}"),
            ],
        );
        let v = 110.0 / 3.0;
        inst.set_real(&vr, &[v, w * t, w, 2f64.sqrt() * v * (w * t).sin()])
            .unwrap();
    }
}

const NET_OUT: [&str; 9] = [
    "I", "i", "V_pcc", "v_pcc", "P_load", "Q_load", "P_1", "P_2", "P_3",
];

#[test]
fn network_fmu_open_circuit_warns_once_and_carries_no_current() {
    let net = fmu("CascadedNetwork.fmu");
    for fidelity in [1, 2] {
        let inst = ready(&net, "open", &[("fidelity", fidelity)]);
        let load = reals(&net, &["R_load", "L_load"]);
        let outs = reals(&net, &NET_OUT);
        inst.set_real(&load, &[f64::INFINITY, 0.0]).unwrap();
        let mut t = 0.0;
        for k in 0..200 {
            drive(&net, &inst, t);
            let s = inst.do_step(t, DT, true).unwrap();
            t += DT;
            assert_eq!(
                s,
                if k == 0 { Status::Warning } else { Status::Ok },
                "step {k}"
            );
            let o = inst.get_real(&outs).unwrap();
            assert!(o.iter().all(|x| x.is_finite()), "{o:?}");
            assert_eq!(o[1], 0.0, "instantaneous current");
            if fidelity == 1 {
                assert_eq!(o[0], 0.0);
                assert!((o[2] - 110.0).abs() < 5.0, "open-circuit V_pcc {}", o[2]);
                assert!(o[4..].iter().all(|&p| p == 0.0), "{o:?}");
            }
        }
        assert!(
            common::logged(&inst, "open circuit"),
            "{:?}",
            inst.log_records()
        );
    }
}

#[test]
fn network_fmu_short_circuit_warns_and_stays_finite() {
    let net = fmu("CascadedNetwork.fmu");
    for fidelity in [1, 2] {
        let inst = ready(&net, "short", &[("fidelity", fidelity)]);
        let load = reals(&net, &["R_load", "L_load"]);
        let outs = reals(&net, &NET_OUT);
        inst.set_real(&load, &[0.0, 0.0]).unwrap();
        let mut t = 0.0;
        let mut statuses = Vec::new();
        for _ in 0..400 {
            drive(&net, &inst, t);
            statuses.push(inst.do_step(t, DT, true).unwrap());
            t += DT;
            let o = inst.get_real(&outs).unwrap();
            assert!(o.iter().all(|x| x.is_finite()), "{o:?}");
            assert_eq!(o[4], 0.0, "no power in a short circuit");
        }
        assert_eq!(statuses[0], Status::Warning);
        assert!(statuses[1..].iter().all(|s| *s == Status::Ok));
        assert!(
            common::logged(&inst, "short circuit"),
            "{:?}",
            inst.log_records()
        );
        let i = inst.get_real(&outs[..1]).unwrap()[0];
        assert!(i > 27.3, "beyond the rated current: {i} A");
    }
}

#[test]
fn network_fmu_refuses_loads_and_inputs_without_an_answer() {
    let net = fmu("CascadedNetwork.fmu");
    let load = reals(&net, &["R_load", "L_load"]);
    for (r, l) in [
        (f64::NAN, 0.0),
        (-1.0, 0.0),
        (f64::NEG_INFINITY, 0.0),
        (1.0, f64::INFINITY),
    ] {
        let inst = ready(&net, "bad", &[]);
        let e = inst.set_real(&load, &[r, l]).unwrap_err();
        assert_eq!(e.status, Status::Error, "{r} {l}");
        assert!(!inst.log_records().is_empty());
    }
    // An internal step so short that one fmi2DoStep would take minutes (found by fuzzing).
    let inst = net.instantiate("h_max", false, true).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.set_integer(&[net.integer_vr("fidelity").unwrap()], &[2])
        .unwrap();
    // Below its declared min: refused when set.
    let e = inst
        .set_real(&reals(&net, &["h_max"]), &[1.3e-12])
        .unwrap_err();
    assert_eq!(e.status, Status::Error);
    assert!(
        common::logged(&inst, "at least 1e-9 s"),
        "{:?}",
        inst.log_records()
    );
    // Inputs that overflow the solution: the step fails with a reason (found by fuzzing; it
    // used to return NaN with fmi2OK).
    let inst = ready(&net, "huge", &[("fidelity", 2)]);
    let v = reals(&net, &["v_ref_1", "v_ref_2"]);
    inst.set_real(&v, &[1.5e308, 1.5e308]).unwrap();
    let e = inst.do_step(0.0, DT, true).unwrap_err();
    assert_eq!(e.status, Status::Error);
    assert!(
        common::logged(&inst, "not finite"),
        "{:?}",
        inst.log_records()
    );
}

#[test]
fn network_fmu_at_start_up_with_every_input_zero_uses_the_nominal_frequency() {
    let net = fmu("CascadedNetwork.fmu");
    for fidelity in [1, 2] {
        let inst = ready(&net, "zero", &[("fidelity", fidelity)]);
        let zero: Vec<u32> = (1..=3)
            .flat_map(|k| {
                reals(
                    &net,
                    &[
                        &format!("V_ref_{k}"),
                        &format!("theta_{k}"),
                        &format!("omega_{k}"),
                        &format!("v_ref_{k}"),
                    ],
                )
            })
            .collect();
        inst.set_real(&zero, &vec![0.0; zero.len()]).unwrap();
        let outs = reals(&net, &NET_OUT);
        for k in 0..10 {
            let s = inst.do_step(k as f64 * DT, DT, true).unwrap();
            assert_eq!(s, if k == 0 { Status::Warning } else { Status::Ok });
            let o = inst.get_real(&outs).unwrap();
            assert!(o.iter().all(|&x| x == 0.0), "no source, no current: {o:?}");
        }
        assert!(
            common::logged(&inst, "no positive frequency"),
            "{:?}",
            inst.log_records()
        );
    }
}

const DG_OUT: [&str; 6] = ["f", "V_ref", "phi", "P_f", "theta", "I_used"];

fn step_dg(fmu: &Fmu, inst: &Instance, t: f64, i: f64, p: f64) -> (Status, Vec<f64>, i32) {
    inst.set_real(&reals(fmu, &["I", "P", "Q"]), &[i, p, 0.1 * p])
        .unwrap();
    let s = inst.do_step(t, DT, true).unwrap();
    let o = inst.get_real(&reals(fmu, &DG_OUT)).unwrap();
    let flags = inst
        .get_integer(&[fmu.integer_vr("flags").unwrap()])
        .unwrap()[0];
    assert!(o.iter().all(|x| x.is_finite()), "{o:?}");
    (s, o, flags)
}

fn paper_curves() -> (design::Config, design::DispatchTable) {
    let cfg = cascade_testkit::paper_config();
    let t = cfg.table().unwrap();
    (cfg, t)
}

#[test]
fn dg_fmu_at_start_up_with_no_current_uses_i_min_and_f_min() {
    let (cfg, table) = paper_curves();
    let (x, g, s) = table.flat::<f64>();
    let curves = controller::Curves::new(&x, &g, &s).unwrap();
    let ctrl = fmu("DgController.fmu");
    for dg in 1..=3 {
        // Every input at its start value 0, as a master that starts the loop at rest.
        let inst = ready(&ctrl, "startup", &[("dg_index", dg)]);
        for k in 0..100 {
            let (s, o, flags) = step_dg(&ctrl, &inst, k as f64 * DT, 0.0, 0.0);
            assert_eq!(s, Status::Ok, "the low-current guard is normal at start-up");
            assert_eq!(flags, controller::Flags::LOW_CURRENT as i32);
            assert_eq!(o[2], curves.phi(dg as usize - 1, cfg.i_min_a()));
            assert_eq!(o[0], cfg.grid.f_min_hz);
        }
        assert!(inst.log_records().iter().all(|r| r.status == Status::Ok));
    }
}

#[test]
fn dg_fmu_beyond_its_table_warns_and_takes_its_rating_share() {
    let ctrl = fmu("DgController.fmu");
    let inst = ready(&ctrl, "overload", &[("dg_index", 2)]);
    // DG2 at its limit inside the table (I = 25 A): no flag.
    let (s, o, flags) = step_dg(&ctrl, &inst, 0.0, 25.0, 900.0);
    assert_eq!((s, flags), (Status::Ok, 0));
    let (_, table) = paper_curves();
    assert_eq!(table.g(1, 25.0), 1000.0);
    assert!((o[2] - 1000.0 / (table.g(0, 25.0) + 1000.0 + table.g(2, 25.0))).abs() < 1e-12);
    // Beyond the table (I = 40 A > 27.3 A): a warning once, φ = P_max,2 / Σ P_max.
    let (s, o, flags) = step_dg(&ctrl, &inst, DT, 40.0, 1000.0);
    assert_eq!(s, Status::Warning);
    assert_eq!(flags & controller::Flags::ABOVE_TABLE as i32, 2);
    assert_eq!(o[2], 1.0 / 3.0);
    assert!(
        common::logged(&inst, "beyond the dispatch table"),
        "{:?}",
        inst.log_records()
    );
    let (s, _, _) = step_dg(&ctrl, &inst, 2.0 * DT, 40.0, 1000.0);
    assert_eq!(s, Status::Ok, "reported once while it lasts");
    // A power that would drive f past f_max: clamped there, with a warning.
    let mut last = (Status::Ok, Vec::new(), 0);
    let mut warned = false;
    for k in 3..2000 {
        last = step_dg(&ctrl, &inst, k as f64 * DT, 20.0, 1e5);
        warned |= last.0 == Status::Warning;
    }
    assert!(warned && common::logged(&inst, "clamped at f_max"));
    assert_eq!(last.1[0], 51.0);
    assert_ne!(last.2 & controller::Flags::FREQ_HIGH as i32, 0);
}

#[test]
fn dg_fmu_table_file_that_cannot_be_read_is_an_error_with_a_reason() {
    // The resources/ table missing: fmi2Instantiate fails (dg_controller_fmu.rs,
    // instantiate_fails_with_a_reason_without_resources). Here the `table_file` parameter.
    let ctrl = fmu("DgController.fmu");
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    let mut cases = vec![
        ("no-such-table.json".to_string(), "No such file"),
        ("/dev/zero".to_string(), "not a regular file"),
        (dir.path().display().to_string(), "not a regular file"),
    ];
    if made.is_ok_and(|s| s.success()) {
        cases.push((fifo.display().to_string(), "not a regular file"));
    }
    // A table of another string (2 DGs for this 3-DG FMU) in resources/: no instance.
    let copy = dir.path().join("two-dg-table");
    common::copy_dir(ctrl.directory(), &copy);
    let two = design::Config::from_file(&common::example("paper-experiment.toml"))
        .unwrap()
        .table()
        .unwrap();
    assert_eq!(two.n(), 2);
    std::fs::write(copy.join("resources/dispatch_table.json"), two.to_json()).unwrap();
    let e = Fmu::open(&copy)
        .unwrap()
        .instantiate("x", false, true)
        .unwrap_err()
        .to_string();
    assert!(e.contains("has 2 DGs"), "{e}");
    for (file, why) in cases {
        let inst = ctrl.instantiate("table", false, true).unwrap();
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.set_string(&[ctrl.string_vr("table_file").unwrap()], &[&file])
            .unwrap();
        let e = inst.exit_initialization_mode().unwrap_err();
        assert_eq!(e.status, Status::Error, "{file}");
        assert!(
            common::logged(&inst, why),
            "{file}: {:?}",
            inst.log_records()
        );
    }
}

/// `cascade-fmu simulate` through a load cut and a short circuit, natively and by
/// co-simulation of the FMUs: exit 0, finite results, the same numbers in both engines.
#[test]
fn cli_simulates_open_and_short_circuits_in_both_engines() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("faults.toml");
    std::fs::write(
        &sc,
        "[run]\nt_end_s = 0.3\n\
         [[load]]\nt_start_s = 0.0\np_w = 1350.0\nq_var = 366.0\n\
         [[load]]\nt_start_s = 0.1\nr_ohm = inf\n\
         [[load]]\nt_start_s = 0.2\nr_ohm = 0.0\n",
    )
    .unwrap();
    let mut summaries = Vec::new();
    for engine in ["native", "fmu"] {
        let out = dir.path().join(engine);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_cascade-fmu"))
            .args(["simulate", "--config"])
            .arg(common::example("paper.toml"))
            .arg("--scenario")
            .arg(&sc)
            .args(["--engine", engine, "--fmus"])
            .arg(common::paper_fmus())
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{engine}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
        for line in csv.lines().skip(1) {
            for x in line.split(',') {
                assert!(x.parse::<f64>().unwrap().is_finite(), "{engine}: {line}");
            }
        }
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        let s = s.as_array().unwrap().clone();
        assert_eq!(s.len(), 3);
        assert_eq!(s[1]["p_load"], 0.0, "{engine}: no load");
        assert!(s[1]["share_error"].is_null(), "undefined without power");
        assert_eq!(s[2]["p_load"], 0.0, "{engine}: short circuit");
        // The paper's lines are lossless: the DGs deliver reactive power only, and the power
        // shares are undefined.
        let sum = |k: &str| -> f64 {
            s[2][k]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| p.as_f64().unwrap())
                .sum()
        };
        assert!(sum("p").abs() < 1e-6 * sum("q"), "{engine}: {}", s[2]);
        assert!(s[2]["share_error"].is_null(), "{engine}: {}", s[2]);
        summaries.push(s);
    }
    assert_eq!(
        summaries[0], summaries[1],
        "co-simulation = native through the faults"
    );
}
