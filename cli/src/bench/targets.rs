//! The targets of issue 9 checked against the measured figures (met, missed, or not
//! measured), and the machine they were measured on.

use serde_json::{json, Value};

fn target(what: &str, goal: &str, measured: Option<f64>, met: Option<bool>) -> Value {
    json!({"what": what, "target": goal, "measured": measured, "met": met})
}

pub(super) fn targets(v: &Value) -> Vec<Value> {
    let mut t = Vec::new();
    let f = |p: &str| v.pointer(p).and_then(Value::as_f64);
    let r = f("/fmi_layer/ratio_fmi_export_over_c");
    t.push(target(
        "FMI layer: the C reference FMU's model on fmi-export / in plain C, fmi2DoStep+fmi2GetReal per call",
        "<= 1.0",
        r,
        r.map(|x| x <= 1.0),
    ));
    let r = f("/fmu/ratio_dg_controller_over_dahlquist");
    t.push(target(
        "DgController fmi2DoStep+fmi2GetReal / Dahlquist (C) per call",
        "<= 1.0",
        r,
        r.map(|x| x <= 1.0),
    ));
    if let Some(strings) = v.pointer("/network/strings").and_then(Value::as_array) {
        for s in strings {
            let x = s["ratio_1000_over_10"].as_f64();
            let name = match s["fidelity"].as_str().unwrap_or("?") {
                "emt_substeps" => "emt, by the substep method alone",
                other => other,
            };
            t.push(target(
                &format!("network step t(1000)/t(10), {name}"),
                "<= 110",
                x,
                x.map(|x| x <= 110.0),
            ));
        }
    }
    if let Some(runs) = v.pointer("/cosim/runs").and_then(Value::as_array) {
        for r in runs {
            let x = r.pointer("/fmu/real_time_factor").and_then(Value::as_f64);
            let fid = r["fidelity"].as_str().unwrap_or("?");
            let goal = if fid == "emt" { 100.0 } else { 10_000.0 };
            t.push(target(
                &format!(
                    "Case 1 co-simulation real-time factor, {fid}, step {} s",
                    r["dt_s"]
                ),
                &format!(">= {goal}"),
                x,
                x.map(|x| x >= goal),
            ));
            let ratio = r["fmu_over_native"].as_f64();
            t.push(target(
                &format!(
                    "Case 1 co-simulation / native, {fid}, step {} s (overhead per FMU step: {:.0} ns)",
                    r["dt_s"],
                    r["overhead_ns_per_fmu_step"].as_f64().unwrap_or(f64::NAN)
                ),
                "<= 1.25",
                ratio,
                ratio.map(|x| x <= 1.25),
            ));
        }
    }
    if let Some(runs) = v.pointer("/stability/runs").and_then(Value::as_array) {
        for r in runs.iter().filter(|r| r["n"] == 1000) {
            let x = r["total_s"].as_f64();
            t.push(target(
                &format!(
                    "eigenvalues of the 1000-DG string ({} states), {} model, s",
                    r["states"], r["model"]
                ),
                "<= 30",
                x,
                x.map(|x| x <= 30.0),
            ));
        }
    }
    t
}

pub(super) fn machine() -> Value {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, m)| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into());
    let kernel = std::fs::read_to_string("/proc/sys/kernel/osrelease")
        .map(|s| s.trim().to_string())
        .unwrap_or_default();
    json!({
        "cpu": cpu,
        "cores": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        "os": format!("{} {kernel}", std::env::consts::OS),
        "rustc": env!("CASCADE_RUSTC_VERSION"),
        "profile": if cfg!(debug_assertions) { "debug" } else { "release" },
    })
}
