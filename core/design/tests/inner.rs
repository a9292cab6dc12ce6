//! Property tests of `design::inner` over filters in the range the procedure is meant for
//! (`docs/design.md` §3.5): the designed loops are stable, damped and track.

use controller::InnerGains;
use design::inner::{check, design, Band, InnerSpec, LcFilter, POLE_RADIUS_MAX};
use proptest::prelude::*;

/// The range: L_f 0.6–3 mH, R_f 0.05–1 Ω, C_f 15–50 µF, R_d 3–6 Ω (Table 1 and Table 2 are
/// inside), sampled at 12.8–20 kHz. Below it (smaller L_f C_f, smaller R_d, slower
/// sampling) the LC poles' damping falls below the default `zeta_min` for some filters.
fn filter() -> impl Strategy<Value = LcFilter> {
    (0.6e-3..3e-3f64, 0.05..1.0f64, 15e-6..50e-6f64, 3.0..6.0f64).prop_map(|(l, r, c, rd)| {
        LcFilter {
            l_f_h: l,
            r_f_ohm: r,
            c_f_f: c,
            r_d_ohm: rd,
        }
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn designed_loops_are_stable_and_track(f in filter(), f_s in 12_800.0..20_000.0f64) {
        let spec = InnerSpec::default();
        let d = design(&f, f_s, &spec);
        prop_assert!(d.is_ok(), "{:?}: {}", f, d.unwrap_err());
        let d = d.unwrap();
        let r = &d.report;
        prop_assert!(r.max_radius < POLE_RADIUS_MAX, "{}", r);
        prop_assert!(r.zeta_min_above(2.0 * spec.band.f_max_hz) >= spec.zeta_min, "{}", r);
        let pm_i = r.current.phase_margin_deg().unwrap();
        prop_assert!((pm_i - spec.pm_i_deg).abs() < 2.0, "PM_i {} for {}", pm_i, r);
        prop_assert!(r.voltage.phase_margin_deg().unwrap() >= spec.pm_v_min_deg);
        for x in &r.responses {
            // Tracking: G(jω_res) = 1 but for the staircase's images (≤ 3e-3 seen).
            prop_assert!((x.g - 1.0).norm() < 5e-3, "{:?} for {}", x, r);
            prop_assert!(x.z_o_ohm.norm() < 1e-2, "{:?} for {}", x, r);
        }
        // The slowest pole settles within 30 % of the resonant envelope's target (its first-order model; with the
        // default's fast envelope it mixes with the proportional loop and may be faster).
        let tau = -1.0 / (f_s * r.max_radius.ln());
        prop_assert!(tau < 1.3 * d.tau_r_target_s, "τ {} for {}", tau, r);
    }

    #[test]
    fn any_gains_are_checked_or_refused_on_one_line(
        f in filter(),
        scale in prop::array::uniform4(-3.0..3.0f64),
        ff in prop::array::uniform2(-0.2..1.2f64),
    ) {
        let base = design(&LcFilter::TABLE_1, 12_800.0, &InnerSpec::default()).unwrap().gains;
        let g = InnerGains {
            kp_v_a_per_v: base.kp_v_a_per_v * 10f64.powf(scale[0]),
            kr_v_a_per_vs: base.kr_v_a_per_vs * 10f64.powf(scale[1]),
            w_r_rad_s: 10f64.powf(scale[2]) - 0.01,
            kp_i_v_per_a: base.kp_i_v_per_a * 10f64.powf(scale[3]),
            k_ff_i: ff[0],
            k_ff_v: ff[1],
            u_max_v: f64::INFINITY,
        };
        match check(&f, 12_800.0, &g, &Band::PAPER) {
            Ok(r) => prop_assert!(r.max_radius <= POLE_RADIUS_MAX),
            Err(e) => {
                prop_assert!(!e.0.contains('\n'), "{}", e);
                let named = ["kp_v_a_per_v", "kr_v_a_per_vs", "w_r_rad_s", "kp_i_v_per_a",
                    "k_ff_i", "k_ff_v"].iter().any(|n| e.0.starts_with(n));
                prop_assert!(named, "{}", e);
            }
        }
    }
}
