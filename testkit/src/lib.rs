//! Scenarios shared by the cross-crate integration tests in `testkit/tests/`.

#![forbid(unsafe_code)]

use controller::{Curves, DgController, Measurement, Output, Real};
use design::{Config, DispatchTable};
use std::path::PathBuf;

/// The repository's `examples/` folder.
pub fn examples_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

/// `examples/paper.toml`.
pub fn paper_config() -> Config {
    Config::from_file(&examples_dir().join("paper.toml")).expect("examples/paper.toml")
}

/// The paper's Case 1 loads: (start s, P W, Q var) of 0.683/0.185, 1.35/0.366, 2/0.541 p.u.
/// of 1 kVA at 0, 1 and 2 s.
pub const CASE1_LOADS: [(f64, f64, f64); 3] = [
    (0.0, 683.0, 185.0),
    (1.0, 1350.0, 366.0),
    (2.0, 2000.0, 541.0),
];

/// What DG `i` measures during Case 1 when the string shares ideally (`P_i = φ_i P_L`,
/// `Q_i = φ_i Q_L`, `I = |S_L| / V_PCC`), sampled every `dt` for `t_end` seconds. The
/// measurements pass through a first-order lag of 2 ms so that they are not pure steps.
pub fn case1_open_loop(
    table: &DispatchTable,
    i: usize,
    dt: f64,
    t_end: f64,
) -> Vec<Measurement<f64>> {
    let (x, g, s) = table.flat::<f64>();
    let curves = Curves::new(&x, &g, &s).expect("valid table");
    let n = (t_end / dt).round() as usize;
    let a = 1.0 - (-dt / 2e-3f64).exp();
    let (mut p, mut q) = (0.0, 0.0);
    (0..n)
        .map(|k| {
            let t = k as f64 * dt;
            let &(_, pl, ql) = CASE1_LOADS.iter().rev().find(|l| t >= l.0).unwrap();
            p += a * (pl - p);
            q += a * (ql - q);
            let i_rms = (p * p + q * q).sqrt() / table.v_pcc_v;
            let phi = curves.phi(i, i_rms);
            Measurement {
                i_rms_a: i_rms,
                p_w: phi * p,
                q_var: phi * q,
            }
        })
        .collect()
}

/// Runs one DG's law in `R` over a measurement sequence and returns the outputs as `f64`.
pub fn run_law<R: Real>(
    cfg: &Config,
    table: &DispatchTable,
    i: usize,
    dt: f64,
    seq: &[Measurement<f64>],
) -> Vec<Output<f64>> {
    let (x, g, s) = table.flat::<R>();
    let curves = Curves::new(&x, &g, &s).expect("valid table");
    let p = cfg.params(i, false);
    let params = p.convert::<R>();
    let mut c = DgController::new(params, R::from_f64(dt), curves, R::ZERO).expect("valid law");
    seq.iter()
        .map(|m| {
            let o = c.step(&Measurement {
                i_rms_a: R::from_f64(m.i_rms_a),
                p_w: R::from_f64(m.p_w),
                q_var: R::from_f64(m.q_var),
            });
            Output {
                f_hz: o.f_hz.to_f64(),
                omega_rad_s: o.omega_rad_s.to_f64(),
                theta_turns: o.theta_turns.to_f64(),
                theta_rad: o.theta_rad.to_f64(),
                v_ref_rms_v: o.v_ref_rms_v.to_f64(),
                v_ref_v: o.v_ref_v.to_f64(),
                sin_theta: o.sin_theta.to_f64(),
                cos_theta: o.cos_theta.to_f64(),
                phi: o.phi.to_f64(),
                p_f_w: o.p_f_w.to_f64(),
                q_f_w: o.q_f_w.to_f64(),
                flags: o.flags,
            }
        })
        .collect()
}
