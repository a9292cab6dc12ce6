//! The control law on its own: discretisation, steady state, guards.

use controller::{
    wrap_pi, Curves, DgController, DgLaw, DgState, Flags, FrontEndState, LawError, Measurement,
    Params, PhaseRate, Scheme,
};

mod common;
use common::fixture::{curves, meas, params};

fn with_phase_rate(index: usize, k_psi: f64, w_psi_rad_s: f64) -> Params<f64> {
    Params {
        phase_rate: PhaseRate { k_psi, w_psi_rad_s },
        ..params(index)
    }
}

#[test]
fn filter_is_discretised_exactly() {
    for dt in [controller::SAMPLE_PERIOD_S, 1e-3, 1e-2, 0.1] {
        let mut c = DgController::new(params(0), dt, curves(), 0.0).unwrap();
        for k in 1..=50 {
            let o = c.step(&meas(5.0, 100.0, -40.0));
            let t = k as f64 * dt;
            let want = 1.0 - (-params(0).w_c_rad_s * t).exp();
            assert!((o.p_f_w - 100.0 * want).abs() < 1e-10, "dt {dt} k {k}");
            assert!((o.q_f_w + 40.0 * want).abs() < 1e-10);
        }
    }
}

#[test]
fn phase_advances_by_the_exact_integral_of_f() {
    // With P constant from P_f = 0, θ(t) = f_min t + c [P t − P (1 − e^{−w t})/w].
    for dt in [1e-4, 1e-3, 3e-2] {
        let mut c = DgController::new(params(1), dt, curves(), 0.0).unwrap();
        let p = 300.0;
        let phi = curves().phi(1, 5.0);
        let gain = 0.1 / (phi * 1000.0);
        let w = params(1).w_c_rad_s;
        let mut o = c.output();
        let n = (0.2 / dt) as usize;
        for _ in 0..n {
            o = c.step(&meas(5.0, p, 0.0));
        }
        let t = n as f64 * dt;
        let exact = 49.0 * t + gain * (p * t - p * (1.0 - (-w * t).exp()) / w);
        let want = exact - exact.floor();
        assert!(
            (o.theta_turns - want).abs() < 1e-10,
            "dt {dt}: {} vs {want}",
            o.theta_turns
        );
    }
}

#[test]
fn phase_stays_accurate_for_an_hour() {
    let dt = 1e-3;
    let mut c = DgController::new(params(0), dt, curves(), 0.0).unwrap();
    // Settle the filter, then count an hour of turns at the settled frequency.
    for _ in 0..1000 {
        c.step(&meas(5.0, 50.0, 0.0));
    }
    let f = c.output().f_hz;
    let th0 = c.output().theta_turns;
    let steps = 3_600_000;
    for _ in 0..steps {
        c.step(&meas(5.0, 50.0, 0.0));
    }
    let turns = f * dt * steps as f64 + th0;
    let want = turns - turns.floor();
    let o = c.output();
    assert!(o.theta_turns >= 0.0 && o.theta_turns < 1.0);
    assert!(
        (o.theta_turns - want).abs() < 1e-7,
        "{} vs {want}",
        o.theta_turns
    );
}

/// Eqs. (10)–(16) at a fixed operating point: with P_i = φ_i P and Q_i = φ_i Q every DG
/// settles to f = f_min + h P / S_base, V_i = g_i(I)/Σ g(I) · V_PCC, Σ V_i = V_PCC, and
/// P_i : P_j = V_i : V_j.
#[test]
fn steady_state_matches_eqs_10_to_16() {
    let dt = controller::SAMPLE_PERIOD_S;
    for i_a in [0.8, 3.0, 10.0, 14.0, 19.99] {
        let p_total = 1234.0;
        let q_total = 321.0;
        let cs: Vec<_> = (0..3)
            .map(|j| DgController::new(params(j), dt, curves(), 0.1 * j as f64).unwrap())
            .collect();
        let mut outs = Vec::new();
        for mut c in cs {
            let phi = curves().phi(c.law.params().index, i_a);
            let m = meas(i_a, phi * p_total, phi * q_total);
            let mut o = c.output();
            for _ in 0..12_800 {
                o = c.step(&m);
            }
            outs.push(o);
        }
        let f_want = 49.0 + 0.1 * p_total / 1000.0;
        let g_sum = curves().g_sum(i_a);
        let mut v_sum = 0.0;
        for (j, o) in outs.iter().enumerate() {
            assert!(
                (o.f_hz - f_want).abs() < 1e-9,
                "eq. 10: {} vs {f_want}",
                o.f_hz
            );
            let v_want = curves().g(j, i_a) / g_sum * 110.0;
            assert!((o.v_ref_rms_v - v_want).abs() < 1e-9, "eq. 16");
            v_sum += o.v_ref_rms_v;
            assert!((o.p_f_w / outs[0].p_f_w - o.v_ref_rms_v / outs[0].v_ref_rms_v).abs() < 1e-9);
            assert!((o.q_f_w / outs[0].q_f_w - o.v_ref_rms_v / outs[0].v_ref_rms_v).abs() < 1e-9);
            assert_eq!(o.flags.0 & !Flags::LOW_CURRENT, 0);
        }
        assert!((v_sum - 110.0).abs() < 1e-9, "eq. 15: {v_sum}");
    }
}

#[test]
fn guards_give_defined_outputs() {
    let dt = 1e-4;
    let mut c = DgController::new(params(2), dt, curves(), 0.0).unwrap();
    let phi_guard = curves().phi(2, 0.5);
    // I = 0 and tiny: φ at the guard current.
    for i in [0.0, 1e-300, 1e-9, 0.4999] {
        let o = c.step(&meas(i, 10.0, 1.0));
        assert!(o.flags.contains(Flags::LOW_CURRENT));
        assert_eq!(o.phi, phi_guard);
    }
    // Huge I: curves held at the last point, flagged.
    let o = c.step(&meas(1e12, 10.0, 1.0));
    assert!(o.flags.contains(Flags::ABOVE_TABLE));
    assert_eq!(o.phi, 0.25);
    // NaN, negative and infinite current: the last valid value (1e12) is held.
    for bad in [f64::NAN, -1.0, f64::INFINITY, f64::NEG_INFINITY] {
        let o = c.step(&meas(bad, 10.0, 1.0));
        assert!(o.flags.contains(Flags::BAD_CURRENT));
        assert_eq!(o.phi, 0.25);
    }
    // NaN power: the filter holds.
    let before = c.output().p_f_w;
    let o = c.step(&meas(5.0, f64::NAN, f64::INFINITY));
    assert!(o.flags.contains(Flags::BAD_POWER));
    assert_eq!(o.p_f_w, before);
    // Huge power: clamped; the frequency saturates at f_max and says so.
    for _ in 0..100 {
        c.step(&meas(5.0, 1e300, -1e300));
    }
    let o = c.output();
    assert!(o.flags.contains(Flags::POWER_CLAMPED) && o.flags.contains(Flags::FREQ_HIGH));
    assert_eq!(o.f_hz, 51.0);
    // Negative power: frequency held at f_min.
    for _ in 0..20_000 {
        c.step(&meas(5.0, -500.0, 0.0));
    }
    let o = c.output();
    assert!(o.flags.contains(Flags::FREQ_LOW));
    assert_eq!(o.f_hz, 49.0);
    for v in [o.theta_turns, o.v_ref_v, o.p_f_w, o.q_f_w] {
        assert!(v.is_finite());
    }
}

#[test]
fn zero_share_uses_phi_floor() {
    // DG 0 with a table in which it has no share at low current.
    let i = [1.0, 10.0];
    let g = [0.0, 50.0, 100.0, 50.0];
    let s = [100.0, 100.0];
    let cv = Curves::new(&i, &g, &s).unwrap();
    let mut c = DgController::new(params(0), 1e-4, cv, 0.0).unwrap();
    let o = c.step(&meas(1.0, 0.0, 0.0));
    assert_eq!(o.phi, 0.0);
    assert_eq!(o.v_ref_rms_v, 0.0);
    assert!(o.flags.contains(Flags::PHI_FLOOR));
    assert_eq!(o.f_hz, 49.0);
}

#[test]
fn proportional_scheme_keeps_its_share() {
    let mut p = params(0);
    p.scheme = Scheme::Proportional { phi: 1.0 / 3.0 };
    let mut c = DgController::new(p, 1e-4, curves(), 0.0).unwrap();
    for i in [0.0, 3.0, 15.0, 100.0] {
        let o = c.step(&meas(i, 100.0, 0.0));
        assert_eq!(o.phi, 1.0 / 3.0);
        assert_eq!(o.v_ref_rms_v, 110.0 / 3.0);
    }
}

#[test]
fn bad_parameters_are_named() {
    let mut p = params(0);
    p.w_c_rad_s = -1.0;
    assert_eq!(
        DgLaw::new(p, 1e-4).unwrap_err(),
        LawError::BadParam("w_c_rad_s")
    );
    let mut p = params(0);
    p.f_max_hz = 48.0;
    assert_eq!(
        DgLaw::new(p, 1e-4).unwrap_err(),
        LawError::BadParam("f_max_hz")
    );
    assert_eq!(
        DgLaw::new(params(0), 0.0).unwrap_err(),
        LawError::BadParam("dt_s")
    );
    assert_eq!(
        DgLaw::new(params(0), f64::NAN).unwrap_err(),
        LawError::BadParam("dt_s")
    );
    let mut p = params(0);
    p.scheme = Scheme::Proportional { phi: 1.5 };
    assert_eq!(DgLaw::new(p, 1e-4).unwrap_err(), LawError::BadParam("phi"));
    for k in [1.0, -0.1, f64::NAN] {
        assert_eq!(
            DgLaw::new(with_phase_rate(0, k, 10.0), 1e-4).unwrap_err(),
            LawError::BadParam("k_psi")
        );
    }
    for w in [0.0, -1.0, f64::INFINITY] {
        assert_eq!(
            DgLaw::new(with_phase_rate(0, 0.5, w), 1e-4).unwrap_err(),
            LawError::BadParam("w_psi_rad_s")
        );
    }
    assert_eq!(
        DgController::new(params(3), 1e-4, curves(), 0.0).unwrap_err(),
        LawError::IndexOutOfRange
    );
}

#[test]
fn state_is_plain_data() {
    let mut a = DgController::new(params(1), 1e-4, curves(), 0.3).unwrap();
    for k in 0..500 {
        a.step(&meas(3.0 + k as f64 * 0.01, 200.0, 50.0));
    }
    let saved = a.state;
    let mut b = a;
    let run = |c: &mut DgController<f64>| {
        (0..500)
            .map(|k| c.step(&meas(8.0 - k as f64 * 0.01, 300.0, 10.0)))
            .collect::<Vec<_>>()
    };
    let ra = run(&mut a);
    b.state = saved;
    let rb = run(&mut b);
    assert_eq!(ra, rb);
}

#[test]
fn wrap_is_in_range_and_keeps_the_angle() {
    use std::f64::consts::{PI, TAU};
    for x in [-10.0, -PI, -3.0, 0.0, 3.0, PI, 7.0, 1e3, -1e3] {
        let y = wrap_pi(x);
        assert!(y > -PI && y <= PI, "{x} -> {y}");
        assert!(((x - y) / TAU - ((x - y) / TAU).round()).abs() < 1e-9);
        let y32 = wrap_pi(x as f32);
        assert!(
            y32 > -PI as f32 - 1e-6 && y32 <= PI as f32 + 1e-6,
            "{x} -> {y32}"
        );
    }
    assert_eq!(wrap_pi(-PI), PI);
}

#[test]
fn phase_rate_off_is_the_paper_law_bit_for_bit() {
    // k_psi = 0 with any filter corner is the law without the term, whatever the inputs.
    let dt = controller::SAMPLE_PERIOD_S;
    let mut a = DgController::new(params(2), dt, curves(), 0.3).unwrap();
    let mut b = DgController::new(with_phase_rate(2, 0.0, 123.0), dt, curves(), 0.3).unwrap();
    for k in 0..5000 {
        let x = k as f64 * 0.01;
        let m = meas(
            5.0 + x.sin(),
            300.0 + 50.0 * x.cos(),
            80.0 * (2.0 * x).sin(),
        );
        assert_eq!(a.step(&m), b.step(&m), "step {k}");
        assert_eq!(a.state, b.state);
    }
}

#[test]
fn phase_rate_leaves_the_steady_state_alone() {
    // Constant powers: the term decays to zero, and f, φ, V are those of the paper's law.
    let dt = 1e-3;
    let mut a = DgController::new(params(1), dt, curves(), 0.0).unwrap();
    let mut b = DgController::new(with_phase_rate(1, 0.6, 10.0), dt, curves(), 0.0).unwrap();
    let m = meas(5.0, 300.0, -120.0);
    let (mut oa, mut ob) = (a.output(), b.output());
    for _ in 0..20_000 {
        oa = a.step(&m);
        ob = b.step(&m);
    }
    assert!(b.state.psi_valid);
    assert!(b.state.psi_err_rad.abs() < 1e-12, "{}", b.state.psi_err_rad);
    assert!((b.state.psi_f_rad - (-120.0f64).atan2(300.0)).abs() < 1e-12);
    assert!((oa.f_hz - ob.f_hz).abs() < 1e-12);
    assert_eq!((oa.phi, oa.v_ref_rms_v), (ob.phi, ob.v_ref_rms_v));
}

#[test]
fn phase_rate_feeds_back_the_fraction_k_psi_of_the_slip() {
    // A power angle turning at s Hz (constant |S|) through the angle filter leaves the
    // error 2π·s/w_ψ in steady state, so the term is k_ψ·w_ψ/(2π)·2π·s/w_ψ = k_ψ·s Hz. The
    // angle crosses ±π many times on the way (wrap).
    let (k_psi, w_psi, s_hz) = (0.6, 10.0, 0.2);
    let dt = 1e-4;
    let mut a = DgController::new(params(1), dt, curves(), 0.0).unwrap();
    let mut b = DgController::new(with_phase_rate(1, k_psi, w_psi), dt, curves(), 0.0).unwrap();
    let (mut oa, mut ob) = (a.output(), b.output());
    let steps = 100_000; // 10 s: 100 filter time constants, 2 turns of the angle
    for k in 0..steps {
        // Angle at the step's middle, so that the held sample is the step's mean.
        let psi = std::f64::consts::TAU * s_hz * (k as f64 + 0.5) * dt;
        let m = meas(5.0, 400.0 * psi.cos(), 400.0 * psi.sin());
        oa = a.step(&m);
        ob = b.step(&m);
    }
    // The rest of the law sees the powers only through P_f, which is the same in both.
    assert_eq!(a.state.p_f_w, b.state.p_f_w);
    let extra = ob.f_hz - oa.f_hz;
    assert!(
        (extra - k_psi * s_hz).abs() < 1e-3 * k_psi * s_hz,
        "{extra}"
    );
}

#[test]
fn phase_rate_needs_an_angle() {
    // Below 1e-6·S_base of apparent power there is no angle: no term, and the filter restarts
    // from the next valid angle instead of jumping.
    let dt = 1e-3;
    let mut c = DgController::new(with_phase_rate(0, 0.6, 10.0), dt, curves(), 0.0).unwrap();
    let mut plain = DgController::new(params(0), dt, curves(), 0.0).unwrap();
    for _ in 0..100 {
        let m = meas(0.0, 0.0, 0.0);
        assert_eq!(c.step(&m), plain.step(&m));
        assert!(!c.state.psi_valid && c.state.psi_err_rad == 0.0);
    }
    c.step(&meas(5.0, 0.0, 200.0));
    assert!(c.state.psi_valid);
    assert_eq!(c.state.psi_f_rad, std::f64::consts::FRAC_PI_2);
    c.step(&meas(5.0, 1e-7, 0.0));
    assert!(!c.state.psi_valid && c.state.psi_err_rad == 0.0);
    // Non-finite powers are held at the filtered values, as without the term.
    let o = c.step(&meas(5.0, f64::NAN, f64::INFINITY));
    assert!(o.f_hz.is_finite() && c.state.psi_f_rad.is_finite());
    assert!(o.flags.contains(Flags::BAD_POWER));
}

#[test]
fn phase_rate_rates_match_the_step() {
    // The continuous form: dθ/dt gains k_ψ·w_ψ/(2π)·wrap(ψ − ψ_f), dψ_f/dt = w_ψ·wrap(ψ − ψ_f).
    let law = DgLaw::new(with_phase_rate(1, 0.5, 20.0), 1e-4).unwrap();
    let plain = DgLaw::new(params(1), 1e-4).unwrap();
    let mut st = law.initial_state(&curves(), 0.0);
    st.p_f_w = 250.0;
    st.psi_f_rad = 3.0;
    st.psi_valid = true;
    let m = meas(5.0, -300.0, -10.0); // ψ just below −π + 0.04: the error wraps
    let r = law.rates(&curves(), &st, &m);
    let r0 = plain.rates(&curves(), &st, &m);
    let e = wrap_pi((-10.0f64).atan2(-300.0) - 3.0);
    assert!(e.abs() < 0.4, "{e}");
    assert!((r.dpsi_f_rad_per_s - 20.0 * e).abs() < 1e-12);
    assert!((r.f_hz - r0.f_hz - 0.5 * 20.0 / std::f64::consts::TAU * e).abs() < 1e-12);
    assert_eq!(
        (r.dp_f_w_per_s, r.dq_f_var_per_s),
        (r0.dp_f_w_per_s, r0.dq_f_var_per_s)
    );
    assert_eq!(r0.dpsi_f_rad_per_s, 0.0);
}

/// The frequency a state carries for the next sample's front end (`DgState::omega_rad_s`) is
/// `tuned_omega`'s and the output's (`output(st).omega_rad_s`), bit for bit, after
/// `initial_state` and after every kind of step (with the phase-rate term, with a bias, both
/// frequency clamps, bad and clamped measurements), in f64 and f32; `retune` gives it back to
/// a state written from outside.
#[test]
fn the_carried_frequency_is_the_outputs() {
    fn check<R: controller::Real>(law: &DgLaw<R>, st: &DgState<R>, what: &str) {
        let w = st.omega_rad_s.to_f64().to_bits();
        assert_eq!(w, law.tuned_omega(st).to_f64().to_bits(), "{what}");
        assert_eq!(w, law.output(st).omega_rad_s.to_f64().to_bits(), "{what}");
    }
    fn run<R: controller::Real>(curves: &Curves<R>) {
        let r = R::from_f64;
        for (d, k_psi) in [(0, 0.0), (1, 0.0), (2, 0.4)] {
            let law = DgLaw::new(
                with_phase_rate(d, k_psi, 10.0).convert::<R>(),
                r(1.0 / 12_800.0),
            )
            .unwrap();
            let mut st = law.initial_state(curves, r(0.3));
            check(&law, &st, "initial");
            let mut fe = FrontEndState::default();
            for k in 0..4_000u32 {
                let x = k as f64;
                // Powers through both clamps, currents through every region, bad values.
                let m = Measurement {
                    i_rms_a: r(match k % 97 {
                        0 => f64::NAN,
                        1 => -1.0,
                        _ => 12.0 + 11.0 * (0.01 * x).sin(),
                    }),
                    p_w: r(match k % 89 {
                        0 => f64::INFINITY,
                        1 => 3e13,
                        _ => 3e5 * (0.003 * x).sin(),
                    }),
                    q_var: r(200.0 * (0.002 * x).cos()),
                };
                match k % 3 {
                    0 => {
                        law.step(curves, &mut st, &m);
                    }
                    1 => {
                        law.step_with_bias(curves, &mut st, &m, r(0.5 * (0.05 * x).sin()));
                    }
                    _ => {
                        let v = r(150.0 * (0.02 * x).sin());
                        law.step_instantaneous(curves, &mut st, &mut fe, v, m.i_rms_a);
                    }
                }
                check(&law, &st, "step");
            }
            // Written from outside, garbage included: retune restores the invariant.
            st.p_f_w = r(f64::NAN);
            st.phi = r(0.2);
            law.retune(&mut st);
            check(&law, &st, "retuned");
        }
    }
    let c = curves();
    run::<f64>(&c);
    let (x, g, s) = (
        common::fixture::I_A.map(|v| v as f32),
        common::fixture::G_W.map(|v| v as f32),
        common::fixture::SUM_W.map(|v| v as f32),
    );
    run::<f32>(&Curves::new(&x, &g, &s).unwrap());
}
