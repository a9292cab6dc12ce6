//! Property tests of the control law: whatever the measurements and the step, in f32 and
//! f64, the outputs stay finite and in range. (Kept here, not in `core/controller/`, so that the
//! core has no dev-dependency that rustc 1.63 cannot build.)

use controller::{Curves, DgController, Measurement, Params, PhaseRate};
use proptest::prelude::*;

#[path = "../../core/controller/tests/common/fixture.rs"]
#[allow(dead_code)]
mod fixture;
use fixture::{curves, meas, params};

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>(),
        -1e4..1e4f64,
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(0.0)
    ]
}

proptest! {
    /// Whatever the measurements, the outputs stay finite and in range, with or without the
    /// phase-rate term.
    #[test]
    fn outputs_always_finite_and_in_range(
        seq in prop::collection::vec((any_f64(), any_f64(), any_f64()), 1..200),
        dt in 1e-6..0.5f64,
        k_psi in prop_oneof![Just(0.0), 0.0..0.999f64],
        w_psi in 0.1..1e4f64,
    ) {
        let par = Params { phase_rate: PhaseRate { k_psi, w_psi_rad_s: w_psi }, ..params(1) };
        let mut c = DgController::new(par, dt, curves(), 0.0).unwrap();
        let mut c32 = DgController::new(
            par.convert::<f32>(),
            dt as f32, Curves::new(&[1.0f32, 10.0, 20.0], &[10.0f32, 100.0, 1000.0, 20.0, 200.0, 500.0, 30.0, 300.0, 500.0], &[60.0f32, 600.0, 2000.0]).unwrap(), 0.0).unwrap();
        for (i, p, q) in seq {
            let o = c.step(&meas(i, p, q));
            prop_assert!(o.f_hz >= 49.0 && o.f_hz <= 51.0);
            prop_assert!(o.theta_turns >= 0.0 && o.theta_turns < 1.0);
            prop_assert!(o.v_ref_rms_v >= 0.0 && o.v_ref_rms_v <= 110.0);
            prop_assert!(o.v_ref_v.abs() <= 110.0 * 1.5);
            prop_assert!(o.p_f_w.is_finite() && o.q_f_w.is_finite());
            let o = c32.step(&Measurement { i_rms_a: i as f32, p_w: p as f32, q_var: q as f32 });
            prop_assert!(o.f_hz >= 49.0 && o.f_hz <= 51.0);
            prop_assert!(o.theta_turns >= 0.0 && o.theta_turns < 1.0);
            prop_assert!(o.v_ref_v.is_finite() && o.p_f_w.is_finite() && o.q_f_w.is_finite());
        }
    }
}

proptest! {
    /// The step's one-pass share lookup equals the interpolation of `g` and `g_sum`, and its
    /// beyond-the-table flag is `I > I_last`, for random tables and currents (in and out of
    /// range, NaN), in f64 and f32.
    #[test]
    fn one_pass_share_equals_the_interpolants(
        steps in prop::collection::vec(0.01..10.0f64, 2..16),
        rows in prop::collection::vec(prop::collection::vec(0.0..1e3f64, 16), 1..5),
        i in prop_oneof![-1.0..200.0f64, Just(f64::NAN), Just(0.0)],
        j in 0usize..6,
    ) {
        let k = steps.len();
        let x: Vec<f64> = steps.iter().scan(0.0, |acc, d| { *acc += d; Some(*acc) }).collect();
        let g: Vec<f64> = rows.iter().flat_map(|r| r[..k].iter().map(|v| v + 1.0)).collect();
        let sums: Vec<f64> = (0..k).map(|kk| rows.iter().map(|r| r[kk] + 1.0).sum()).collect();
        let c = Curves::new(&x, &g, &sums).unwrap();
        let (phi, above) = c.phi_and_above(j, i);
        if j >= rows.len() {
            prop_assert_eq!(phi, 0.0);
        } else {
            let want = (c.g(j, i) / c.g_sum(i)).clamp(0.0, 1.0);
            prop_assert!((phi - want).abs() <= 1e-12, "{} vs {}", phi, want);
        }
        prop_assert_eq!(above, i > x[k - 1]);
        let (x32, g32, s32): (Vec<f32>, Vec<f32>, Vec<f32>) = (
            x.iter().map(|&v| v as f32).collect(),
            g.iter().map(|&v| v as f32).collect(),
            sums.iter().map(|&v| v as f32).collect(),
        );
        if let Ok(c32) = Curves::new(&x32, &g32, &s32) {
            let (phi32, above32) = c32.phi_and_above(j, i as f32);
            if j < rows.len() {
                let want = (c32.g(j, i as f32) / c32.g_sum(i as f32)).clamp(0.0, 1.0);
                prop_assert!((phi32 - want).abs() <= 1e-6, "{} vs {}", phi32, want);
            }
            prop_assert_eq!(above32, (i as f32) > x32[k - 1]);
        }
    }
}
