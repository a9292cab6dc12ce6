//! The law in f32 (the microcontroller's FPU) against f64 over the paper's Case 1.

use cascade_testkit::{case1_open_loop, paper_config, run_law};

/// Wrapped phase difference in turns.
fn dtheta(a: f64, b: f64) -> f64 {
    let d = a - b;
    (d - d.round()).abs()
}

#[test]
fn f32_tracks_f64_over_case1() {
    let cfg = paper_config();
    let table = cfg.table().unwrap();
    let dt = controller::SAMPLE_PERIOD_S;
    let mut worst = [0.0f64; 5];
    for i in 0..cfg.dg.len() {
        let seq = case1_open_loop(&table, i, dt, 3.0);
        let a = run_law::<f64>(&cfg, &table, i, dt, &seq);
        let b = run_law::<f32>(&cfg, &table, i, dt, &seq);
        for (x, y) in a.iter().zip(&b) {
            worst[0] = worst[0].max((x.f_hz - y.f_hz).abs());
            worst[1] = worst[1].max((x.v_ref_rms_v - y.v_ref_rms_v).abs());
            worst[2] = worst[2].max(dtheta(x.theta_turns, y.theta_turns));
            worst[3] = worst[3].max((x.v_ref_v - y.v_ref_v).abs());
            worst[4] = worst[4].max((x.p_f_w - y.p_f_w).abs() / x.p_f_w.abs().max(1.0));
        }
    }
    eprintln!(
        "f32 vs f64 over Case 1 (3 s at 12.8 kHz, 3 DGs): |Δf| ≤ {:e} Hz, |ΔV| ≤ {:e} V, \
         |Δθ| ≤ {:e} turns, |Δv_ref| ≤ {:e} V, |ΔP_f|/P_f ≤ {:e}",
        worst[0], worst[1], worst[2], worst[3], worst[4]
    );
    assert!(worst[0] < 1e-5, "frequency");
    assert!(worst[1] < 1e-4, "amplitude");
    assert!(worst[2] < 3e-5, "phase");
    assert!(worst[3] < 0.02, "instantaneous reference");
    assert!(worst[4] < 1e-5, "filtered power");
}
