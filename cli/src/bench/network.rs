//! The network's step: `StringModel::step` per fidelity for strings of 3 to 1000 DGs, ns per
//! step and per DG.

use controller::SAMPLE_PERIOD_S;
use network::emt::StepMethod;
use network::{Branch, Circuit, Fidelity, Load, NetInputs, StringModel};
use serde_json::{json, Value};
use std::time::Instant;

use super::best_of;

/// A string of `n` DGs with Table 1's filters and lines, loaded for about 2/3 of its rating.
pub fn string_model(n: usize, fidelity: Fidelity) -> Result<(StringModel, Load), String> {
    let branch = |k: usize| Branch {
        l_f_h: 1.5e-3,
        r_f_ohm: 0.4,
        c_f_f: 20e-6,
        r_d_ohm: 3.3,
        l_line_h: [1.5e-3, 1.6e-3, 1.2e-3][k % 3],
        r_line_ohm: 0.0,
    };
    let circuit = Circuit::new((0..n).map(branch).collect()).map_err(|e| e.to_string())?;
    let w = std::f64::consts::TAU * 50.0;
    let m = StringModel::new(circuit, fidelity, 5e-6, w).map_err(|e| e.to_string())?;
    let load = Load {
        r_ohm: 12.0 * (n as f64 / 3.0),
        l_h: 2e-3,
    };
    Ok((m, load))
}

/// ns per `StringModel::step`; `method`: how EMT advances a held step (default `Auto`).
fn network_ns_per_step(
    n: usize,
    fidelity: Fidelity,
    method: Option<StepMethod>,
    steps: usize,
) -> Result<f64, String> {
    let (mut m, load) = string_model(n, fidelity)?;
    if let (Some(method), Some(emt)) = (method, m.emt_mut()) {
        emt.set_method(method);
    }
    let w = std::f64::consts::TAU * 50.0;
    let v = vec![110.0 / n as f64; n];
    let th = vec![0.0; n];
    let om = vec![w; n];
    let mut vi = vec![0.0; n];
    let dt = SAMPLE_PERIOD_S;
    let t0 = Instant::now();
    for k in 0..steps {
        let s = (w * k as f64 * dt).sin();
        for x in vi.iter_mut() {
            *x = std::f64::consts::SQRT_2 * 110.0 / n as f64 * s;
        }
        let inp = NetInputs {
            v_rms: &v,
            theta_rad: &th,
            omega_rad_s: &om,
            v_inst: &vi,
            load,
        };
        m.step(dt, &inp).map_err(|e| e.to_string())?;
    }
    Ok(t0.elapsed().as_secs_f64() * 1e9 / steps as f64)
}

pub const STRING_LENGTHS: [usize; 4] = [3, 10, 100, 1000];

pub(super) fn section(quick: bool) -> Result<Value, String> {
    let reps = if quick { 1 } else { 5 };
    let mut out = Vec::new();
    // EMT twice: as users get it (the composite map of the substeps where cheaper, for small
    // strings), and by the substeps alone (the O(n) method, what long strings use).
    let cases = [
        (Fidelity::Phasor, None, "phasor"),
        (Fidelity::Emt, None, "emt"),
        (Fidelity::Emt, Some(StepMethod::Substeps), "emt_substeps"),
    ];
    for (fid, method, label) in cases {
        let mut per_n = serde_json::Map::new();
        let mut per_dg = serde_json::Map::new();
        let mut t = [0.0; 4];
        for (j, n) in STRING_LENGTHS.into_iter().enumerate() {
            // About the same work per measurement for every n.
            let budget = if quick { 100_000 } else { 4_000_000 };
            let steps = (budget / (n * if fid == Fidelity::Emt { 16 } else { 1 })).max(20);
            t[j] = best_of(reps, || network_ns_per_step(n, fid, method, steps))?;
            per_n.insert(n.to_string(), json!(t[j]));
            per_dg.insert(n.to_string(), json!(t[j] / n as f64));
        }
        out.push(json!({
            "fidelity": label,
            "ns_per_step": per_n,
            "ns_per_step_per_dg": per_dg,
            "ratio_1000_over_10": t[3] / t[1],
        }));
    }
    Ok(json!({
        "strings": out,
        "notes": "StringModel::step of 1/12800 s; EMT integrates in substeps of at most 5 µs (16 per step) and meters P, Q, I with SOGIs; emt: network::emt's default method (the composite map of the 16 substeps where its cost model says it is cheaper, built once the load has been constant for 2(p+n) steps, included in the timing), emt_substeps: the substeps alone; Table 1's filters, lines cycling 1.5/1.6/1.2 mH",
    }))
}
