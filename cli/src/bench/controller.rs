//! The controller's step: `DgLaw::step` (phasor measurements) and `step_instantaneous`
//! (through the SOGI front end) in f32 and f64, ns per step.

use controller::{Curves, DgLaw, FrontEndState, Measurement, SAMPLE_PERIOD_S, SAMPLE_RATE_HZ};
use serde_json::{json, Value};
use std::time::Instant;

use super::best_of;

fn law_ns_per_step<R: controller::Real>(
    cfg: &design::Config,
    steps: usize,
    instantaneous: bool,
) -> Result<f64, String> {
    let table = cfg.table().map_err(|e| e.to_string())?;
    let (x, g, s) = table.flat::<R>();
    let curves = Curves::new(&x, &g, &s).map_err(|e| format!("{e:?}"))?;
    let params = cfg.params(1, false).convert::<R>();
    let law = DgLaw::new(params, R::from_f64(SAMPLE_PERIOD_S)).map_err(|e| format!("{e:?}"))?;
    let mut st = law.initial_state(&curves, R::ZERO);
    let mut fe = FrontEndState::<R>::default();
    let w = std::f64::consts::TAU * 50.0 / SAMPLE_RATE_HZ;
    let t0 = Instant::now();
    let mut acc = R::ZERO;
    for k in 0..steps {
        // A slowly varying measurement, so that nothing is constant-folded.
        let o = if instantaneous {
            let ph = w * (k % SAMPLE_RATE_HZ as usize) as f64;
            let v = R::from_f64(50.0 * ph.sin());
            let i = R::from_f64(8.0 * (ph - 0.3).sin());
            law.step_instantaneous(&curves, &mut st, &mut fe, v, i)
        } else {
            let i = R::from_f64(6.0 + 0.000_01 * (k % 1000) as f64);
            let m = Measurement {
                i_rms_a: i,
                p_w: R::from_f64(177.0),
                q_var: R::from_f64(60.0),
            };
            law.step(&curves, &mut st, &m)
        };
        acc += o.v_ref_v;
    }
    let ns = t0.elapsed().as_secs_f64() * 1e9 / steps as f64;
    std::hint::black_box(acc);
    Ok(ns)
}

pub(super) fn section(cfg: &design::Config, quick: bool) -> Result<Value, String> {
    let steps = if quick { 20_000 } else { 400_000 };
    let reps = if quick { 1 } else { 5 };
    Ok(json!({
        "ns_per_step": {
            "f32": best_of(reps, || law_ns_per_step::<f32>(cfg, steps, false))?,
            "f64": best_of(reps, || law_ns_per_step::<f64>(cfg, steps, false))?,
            "f32_instantaneous": best_of(reps, || law_ns_per_step::<f32>(cfg, steps, true))?,
            "f64_instantaneous": best_of(reps, || law_ns_per_step::<f64>(cfg, steps, true))?,
        },
        "notes": "DgLaw::step with (I, P, Q) (phasor fidelity), and step_instantaneous with (v, i) through the SOGI front end (EMT fidelity); 1/12800 s steps",
    }))
}
