//! The eigenvalues of strings of 3, 100 and 1000 DGs, both models, timed.

use serde_json::{json, Value};
use std::time::Instant;

pub(super) fn section(cfg: &design::Config, quick: bool) -> Result<Value, String> {
    let load = stability::tradeoff::case1_loads(cfg)
        .first()
        .map(|c| c.load())
        .ok_or("no Case 1 load")?;
    let ns: &[usize] = if quick { &[3, 100] } else { &[3, 100, 1000] };
    let mut runs = Vec::new();
    for &n in ns {
        for model in [stability::Model::Paper, stability::Model::Full] {
            let t0 = Instant::now();
            let r = stability::string_scaling(cfg, n, model, &load, false)
                .map_err(|e| format!("eigenvalues of {n} DGs ({}): {e}", model.name()))?;
            let total = t0.elapsed().as_secs_f64();
            let mut v = serde_json::to_value(&r).map_err(|e| e.to_string())?;
            v["total_s"] = json!(total);
            runs.push(v);
        }
    }
    Ok(json!({
        "runs": runs,
        "notes": "stability::string_scaling: a string of n DGs (Table 1 scaled so the total stays the same) at Case 1's first load, with its filters' resistance; all 3n eigenvalues of [ΔP_f, ΔQ_f, Δδ]. paper: eqs. 21-26 corrected, via the n × n reduced matrix above 30 DGs; full: numerical linearisation of the whole closed loop. total_s includes the equilibrium and the matrix",
    }))
}
