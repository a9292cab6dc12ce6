//! The dispatch-table reader of DgController.fmu (`resources/dispatch_table.json` and the
//! `table_file` parameter): `design::DispatchTable::from_json`, then what the FMU does with a
//! table it accepted (`Curves::prevalidated`, the control law).
//!
//! Properties: no panic; errors are one line; a table that passed the check is valid for the
//! controller core, gives finite curves `g_i ≥ 0` and shares `φ_i ∈ [0, 1]` summing to 1
//! (within the core's 1e-6 on row sums) at any current (NaN, negative and beyond the table
//! included), a law whose outputs are finite with the frequency in `[f_min, f_max]`, and
//! survives its JSON round trip.
#![no_main]

use controller::{Curves, DgLaw, FrontEndState, Measurement};
use design::DispatchTable;
use libfuzzer_sys::fuzz_target;

fn check(t: &DispatchTable) {
    let (x, g, s) = t.flat::<f64>();
    let curves = Curves::prevalidated(&x, &g, &s)
        .unwrap_or_else(|e| panic!("a checked table is refused by the core: {e:?}"));
    assert!(
        Curves::new(&x, &g, &s).is_ok(),
        "Curves::new refuses a checked table"
    );
    let n = t.n();
    let last = *x.last().expect("two points at least");
    let mut currents = vec![
        0.0,
        -1.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        last * 2.0,
        f64::MAX,
    ];
    currents.extend(x.iter().copied());
    currents.extend(x.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    for &i in currents.iter().take(64) {
        let mut sum = 0.0;
        for j in 0..n {
            let gj = curves.g(j, i);
            let phi = curves.phi(j, i);
            assert!(gj.is_finite() && gj >= 0.0, "g_{j}({i}) = {gj}");
            assert!((0.0..=1.0 + 1e-12).contains(&phi), "phi_{j}({i}) = {phi}");
            sum += phi;
        }
        // The core accepts row sums within 1e-6 relative of g_sum_w (Curves::new).
        assert!((sum - 1.0).abs() <= 2e-6, "sum of phi at {i} A = {sum}");
    }
    // The law of each DG (the paper's parameters) over a few steps of odd measurements.
    let cfg = cascade_fuzz::paper();
    for j in 0..n.min(4) {
        let mut p = cfg.params(0, false);
        p.index = j;
        let law = DgLaw::new(p, cascade_fuzz::DT).expect("paper parameters");
        let mut st = law.initial_state(&curves, 0.0);
        let mut fe = FrontEndState::default();
        for (k, &i) in currents.iter().take(16).enumerate() {
            let m = Measurement {
                i_rms_a: i,
                p_w: 1000.0 * k as f64,
                q_var: -100.0,
            };
            let outs = [
                law.step(&curves, &mut st, &m),
                law.step_instantaneous(&curves, &mut st, &mut fe, 100.0, i),
            ];
            for o in outs {
                assert!(
                    o.f_hz.is_finite()
                        && o.theta_rad.is_finite()
                        && o.v_ref_rms_v.is_finite()
                        && o.v_ref_v.is_finite()
                        && o.phi.is_finite(),
                    "non-finite output {o:?}"
                );
                assert!(
                    (cfg.grid.f_min_hz..=cfg.grid.f_max_hz).contains(&o.f_hz),
                    "f = {} Hz",
                    o.f_hz
                );
            }
        }
    }
    let back = DispatchTable::from_json(&t.to_json())
        .unwrap_or_else(|e| panic!("the table does not read back: {e}"));
    assert_eq!(&back, t, "the table changed in its JSON round trip");
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match DispatchTable::from_json(text) {
        Ok(t) => check(&t),
        Err(e) => {
            let s = e.to_string();
            assert!(!s.contains('\n'), "not one line: {s:?}");
        }
    }
});
