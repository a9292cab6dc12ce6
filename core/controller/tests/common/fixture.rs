//! The three-DG fixture of the law's tests, shared by `core/controller/tests/law.rs` and the
//! property tests in `testkit/tests/law_props.rs` (which include this file by path: the core
//! itself has no dev-dependency that rustc 1.63 cannot build, so its proptests live there).

use controller::{Curves, Measurement, Params, PhaseRate, Scheme};

/// Three DGs whose shares change at 10 A: (1, 2, 3)/6 below, (2, 1, 1)/4 at 20 A.
pub const I_A: [f64; 3] = [1.0, 10.0, 20.0];
pub const G_W: [f64; 9] = [10.0, 100.0, 1000.0, 20.0, 200.0, 500.0, 30.0, 300.0, 500.0];
pub const SUM_W: [f64; 3] = [60.0, 600.0, 2000.0];

pub fn curves() -> Curves<'static, f64> {
    Curves::new(&I_A, &G_W, &SUM_W).unwrap()
}

/// DG `index` of the fixture with the paper's Table 1 law parameters, phase-rate term off.
pub fn params(index: usize) -> Params<f64> {
    Params {
        index,
        v_pcc_v: 110.0,
        f_min_hz: 49.0,
        f_max_hz: 51.0,
        h_hz_per_pu: 0.1,
        s_base_va: 1000.0,
        w_c_rad_s: 100.0 * std::f64::consts::PI,
        i_min_a: 0.5,
        phi_min: 1e-3,
        scheme: Scheme::Optimal,
        phase_rate: PhaseRate::off(),
    }
}

pub fn meas(i: f64, p: f64, q: f64) -> Measurement<f64> {
    Measurement {
        i_rms_a: i,
        p_w: p,
        q_var: q,
    }
}
