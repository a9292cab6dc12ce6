//! The paper's Case 1 and 2 run by co-simulation of the packaged FMUs
//! (`cascade-fmu simulate --engine fmu`): with 90 s per load the DGs reach the steady state
//! the paper describes, in both fidelities; with the paper's 1 s per load the default DG keeps
//! them synchronised and the open-loop DG does not, and the summary says so.

mod common;

use serde_json::Value;
use std::process::Command;

fn scenario(dir: &std::path::Path, len: f64, dt: f64) -> std::path::PathBuf {
    let p = dir.join(format!("case1-{len}-{dt}.toml"));
    std::fs::write(&p, sim::scenario::case1_toml(len, dt, 0.5)).unwrap();
    p
}

fn simulate(
    sc: &std::path::Path,
    fidelity: &str,
    scheme: &str,
    out: &std::path::Path,
) -> Vec<Value> {
    simulate_with(
        &common::example("paper.toml"),
        common::paper_fmus(),
        sc,
        fidelity,
        scheme,
        out,
    )
}

fn simulate_with(
    config: &std::path::Path,
    fmus: &std::path::Path,
    sc: &std::path::Path,
    fidelity: &str,
    scheme: &str,
    out: &std::path::Path,
) -> Vec<Value> {
    let o = Command::new(env!("CARGO_BIN_EXE_cascade-fmu"))
        .args(["simulate", "--engine", "fmu", "--config"])
        .arg(config)
        .arg("--scenario")
        .arg(sc)
        .args(["--fidelity", fidelity, "--scheme", scheme, "--out"])
        .arg(out)
        .arg("--fmus")
        .arg(fmus)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "results.csv",
        "summary.json",
        "fig5_active_power_and_frequency.svg",
        "fig7_pcc_voltage.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} written");
    }
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    v.as_array().unwrap().clone()
}

fn nums(v: &Value, key: &str) -> Vec<f64> {
    v[key]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn case1_steady_state_through_the_fmus_both_fidelities() {
    let tmp = tempfile::tempdir().unwrap();
    let mut steady: Vec<Vec<Value>> = Vec::new();
    for (fidelity, dt) in [("phasor", 1e-3), ("emt", controller::SAMPLE_PERIOD_S)] {
        let sc = scenario(tmp.path(), 90.0, dt);
        let opt = simulate(
            &sc,
            fidelity,
            "optimal",
            &tmp.path().join(format!("{fidelity}-opt")),
        );
        let prop = simulate(
            &sc,
            fidelity,
            "proportional",
            &tmp.path().join(format!("{fidelity}-prop")),
        );
        assert_eq!(opt.len(), 3);
        for (o, p) in opt.iter().zip(&prop) {
            let f = nums(o, "f");
            let spread = o["f_spread_hz"].as_f64().unwrap();
            assert!(
                spread <= 1e-6,
                "{fidelity}: spread {spread} Hz at {}",
                o["t_end"]
            );
            for x in &f {
                assert!((49.0..=51.0).contains(x));
            }
            let pw = nums(o, "p");
            let phi = nums(o, "phi");
            let total: f64 = pw.iter().sum();
            for (pi, ph) in pw.iter().zip(&phi) {
                assert!(
                    (pi / total - ph).abs() <= 0.005 * ph,
                    "{fidelity}: {pi}/{total} vs φ {ph}"
                );
            }
            let (to, tp) = (o["tagc"].as_f64().unwrap(), p["tagc"].as_f64().unwrap());
            assert!(to < tp, "{fidelity}: TAGC {to} vs proportional {tp}");
            let gap = o["tagc_gap"].as_f64().unwrap();
            eprintln!(
                "{fidelity} [{}, {}] s: spread {spread:.2e} Hz, TAGC {to:.2} vs proportional {tp:.2}, gap to the optimum for the delivered power {gap:.3e}",
                o["t_start"], o["t_end"]
            );
            assert!(gap >= -1e-6 * to);
        }
        steady.push(opt);
    }
    // EMT (SOGI-metered, cycle-free) powers agree with the phasor ones within 2 %.
    for (ph, emt) in steady[0].iter().zip(&steady[1]) {
        for (a, b) in nums(ph, "p").iter().zip(nums(emt, "p")) {
            assert!((a - b).abs() <= 0.02 * a, "EMT {b} W vs phasor {a} W");
        }
    }
}

/// With the paper's 1 s per load (`examples/paper-case1.toml`), the default DG (the double
/// loop) keeps the DGs, started in phase, synchronised through the load steps: the spread at
/// the end of each interval is at most 1e-4 Hz (docs/design.md §11.7). The open-loop DG, with
/// its filter in the string, is not synchronised at any interval's end, and the summary says
/// so.
#[test]
fn paper_timing_synchronised_by_default_and_not_with_the_open_loop_dg() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = common::example("paper-case1.toml");
    let opt = simulate(&sc, "emt", "optimal", &tmp.path().join("emt"));
    for o in &opt {
        let spread = o["f_spread_hz"].as_f64().unwrap();
        eprintln!(
            "double loop, EMT, [{}, {}] s: spread {spread:.2e} Hz",
            o["t_start"], o["t_end"]
        );
        assert!(spread <= 1e-4, "{spread}");
    }
    let cfg = common::paper_config_with("dg_model = \"open-loop\"");
    let (_keep, fmus) = common::build_fmus(cfg.path());
    let open = simulate_with(
        cfg.path(),
        &fmus,
        &sc,
        "emt",
        "optimal",
        &tmp.path().join("open"),
    );
    for o in &open {
        let spread = o["f_spread_hz"].as_f64().unwrap();
        eprintln!(
            "open loop, EMT, [{}, {}] s: spread {spread:.2e} Hz",
            o["t_start"], o["t_end"]
        );
        assert!(
            o["synchronised"] == Value::Bool(false) && spread > 1e-4,
            "{spread}"
        );
    }
}
