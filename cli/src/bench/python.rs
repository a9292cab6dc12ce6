//! The same closed loop written in Python with NumPy and SciPy
//! (`benches/python/phasor_closed_loop.py`), timed and compared with ours.

use controller::SAMPLE_PERIOD_S;
use network::Fidelity;
use serde_json::{json, Value};
use sim::Plant;
use std::path::Path;
use std::process::Command;

use super::cosim::{case1, cosim_seconds, native_seconds};
use super::Options;

/// The Python/SciPy closed loop (`benches/python/phasor_closed_loop.py`).
const PYTHON_LOOP: &str = include_str!("../../../benches/python/phasor_closed_loop.py");

pub(super) fn section(
    cfg: &design::Config,
    opts: &Options,
    python: &Path,
) -> Result<Value, String> {
    let dir = opts.work.join("python");
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let script = dir.join("phasor_closed_loop.py");
    let config = dir.join("paper.toml");
    let scenario = dir.join("paper-case1.toml");
    for (p, text) in [
        (&script, PYTHON_LOOP),
        (&config, crate::simulate::PAPER_CONFIG),
        (&scenario, crate::simulate::PAPER_CASE1),
    ] {
        std::fs::write(p, text).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    let t_end = if opts.quick { 0.3 } else { 3.0 };
    let dt = SAMPLE_PERIOD_S;
    let out = Command::new(python)
        .arg(&script)
        .arg("--config")
        .arg(&config)
        .arg("--scenario")
        .arg(&scenario)
        .args(["--dt", &format!("{dt:e}"), "--t-end", &format!("{t_end}")])
        .output()
        .map_err(|e| format!("cannot run {}: {e}", python.display()))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(format!(
            "{} {}: {}",
            python.display(),
            script.display(),
            err.lines().last().unwrap_or("failed")
        ));
    }
    let py: Value = serde_json::from_slice(&out.stdout)
        .map_err(|e| format!("the Python reference printed no JSON: {e}"))?;
    let loop_s = py["loop_s"].as_f64().ok_or("no loop_s from Python")?;
    // Ours on the same scenario: natively (and its end state, to compare) and by FMUs. The
    // Python reference implements the open-loop DG (each DG's LC filter behind its command),
    // so the native run it is compared with is that model; the FMUs run as built.
    let mut open_loop = cfg.clone();
    open_loop.set_dg_model(design::DgModel::OpenLoop);
    let plant = Plant::new(open_loop)?;
    let sc = case1(dt, t_end)?;
    let (native_s, snap) = native_seconds(&plant, &sc, Fidelity::Phasor, 1)?;
    let fmu_s = cosim_seconds(
        &opts.fmus,
        &Plant::new(cfg.clone())?,
        &sc,
        Fidelity::Phasor,
        1,
    )?;
    let nums = |k: &str| -> Vec<f64> {
        py[k]
            .as_array()
            .map(|a| a.iter().filter_map(Value::as_f64).collect())
            .unwrap_or_default()
    };
    let (f_py, p_py) = (nums("f_hz"), nums("p_w"));
    let ok = f_py.len() == plant.n() && p_py.len() == plant.n();
    let df = (0..plant.n())
        .map(|k| (f_py.get(k).copied().unwrap_or(f64::NAN) - snap.out[k].f_hz).abs())
        .fold(0.0, f64::max);
    let dp = (0..plant.n())
        .map(|k| (p_py.get(k).copied().unwrap_or(f64::NAN) - snap.p_w[k]).abs() / snap.p_w[k].abs())
        .fold(0.0, f64::max);
    Ok(json!({
        "python": py,
        "t_end_s": t_end,
        "dt_s": dt,
        "loop_s": loop_s,
        "real_time_factor": t_end / loop_s,
        "ours_native_s": native_s,
        "ours_fmu_s": fmu_s,
        "python_over_native": loop_s / native_s,
        "python_over_fmu": loop_s / fmu_s,
        "agreement": {
            "max_abs_f_difference_hz": if ok { json!(df) } else { Value::Null },
            "max_rel_p_difference": if ok { json!(dp) } else { Value::Null },
            "tolerance": "1e-9 Hz and 1e-9 relative",
            "agrees": ok && df <= 1e-9 && dp <= 1e-9,
        },
        "notes": "benches/python/phasor_closed_loop.py: Case 1, phasor fidelity, the same model written with NumPy (network, law) and SciPy (brentq economic dispatch behind the curves); loop_s is its time loop only (the curves take setup_s); compared with our native simulation at the end of the run",
    }))
}
