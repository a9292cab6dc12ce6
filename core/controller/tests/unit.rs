//! The DG unit's whole-sample step (`DgUnit::step_emt`) against its two parts.

use controller::{
    Curves, DgLaw, DgState, DgUnit, FrontEndState, InnerGains, InnerLoop, InnerSamples, InnerState,
    LineDrop, SquareRoot, SAMPLE_PERIOD_S,
};

/// Another correctly rounded square root (through `f64`, whose double rounding is exact for
/// square roots), standing in for a firmware's FPU instruction (`SquareRoot`).
struct ViaF64;
impl SquareRoot<f32> for ViaF64 {
    fn sqrt(x: f32) -> f32 {
        (x as f64).sqrt() as f32
    }
}

mod common;
use common::fixture::{params, G_W, I_A, SUM_W};

/// xorshift64*: the samples' numbers (the core has no dev-dependencies).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    /// Mostly a sinusoid-sized value; now and then a non-finite or clamped one, ±0 or a random
    /// bit pattern.
    fn sample(&mut self, scale: f32) -> f32 {
        let r = self.next();
        match r % 16 {
            0 => [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -0.0][(r >> 8) as usize % 4],
            1 => [3e6, -2e6, 1.000_000_1e6, f32::MAX][(r >> 8) as usize % 4],
            2 => f32::from_bits((r >> 32) as u32),
            _ => scale * ((r >> 40) as f32 / (1u64 << 24) as f32 - 0.5),
        }
    }
}

/// `step_emt`, which cleans the two samples the front end and the double loop share once,
/// gives every output, command and state bit of `step_instantaneous` followed by `emt`, in
/// f32 (the firmware's) with and without line-drop compensation and without a double loop,
/// for any samples; and so does `step_emt_with` another correct square root.
#[test]
fn step_emt_is_the_law_then_emt_bit_for_bit() {
    let (x, g, s) = (
        I_A.map(|v| v as f32),
        G_W.map(|v| v as f32),
        SUM_W.map(|v| v as f32),
    );
    let curves = Curves::new(&x, &g, &s).unwrap();
    let dt = SAMPLE_PERIOD_S as f32;
    let gains = InnerGains {
        kp_v_a_per_v: 0.05,
        kr_v_a_per_vs: 20.0,
        w_r_rad_s: 1.0,
        kp_i_v_per_a: 6.0,
        k_ff_i: 1.0,
        k_ff_v: 1.0,
        u_max_v: 400.0,
    };
    let drop = LineDrop {
        r_ohm: 0.2,
        l_h: 1e-3,
    };
    let lp = Some(InnerLoop::new(gains, dt).unwrap());
    for (d, line_drop, inner) in [(0, LineDrop::off(), lp), (1, drop, lp), (2, drop, None)] {
        let law = DgLaw::new(params(d).convert::<f32>(), dt).unwrap();
        let unit = DgUnit { line_drop, inner };
        let st0 = law.initial_state(&curves, 0.1);
        let (mut a, mut b) = (
            (st0, FrontEndState::default(), InnerState::default()),
            (st0, FrontEndState::default(), InnerState::default()),
        );
        let mut c = a;
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15 + d as u64);
        for k in 0..50_000 {
            let smp = InnerSamples {
                v_o_v: rng.sample(300.0),
                i_f_a: rng.sample(40.0),
                i_o_a: rng.sample(40.0),
            };
            let (oa, ca) = unit.step_emt(&law, &curves, &mut a.0, &mut a.1, &mut a.2, &smp);
            let (oc, cc) =
                unit.step_emt_with::<ViaF64>(&law, &curves, &mut c.0, &mut c.1, &mut c.2, &smp);
            let ob = law.step_instantaneous(&curves, &mut b.0, &mut b.1, smp.v_o_v, smp.i_o_a);
            let cb = unit.emt(&mut b.2, &b.1, &ob, &smp);
            let words = |o: &controller::Output<f32>, c: &controller::Command<f32>| {
                [
                    o.f_hz,
                    o.theta_turns,
                    o.v_ref_v,
                    o.phi,
                    o.p_f_w,
                    o.q_f_w,
                    c.v_rms_v,
                    c.theta_rad,
                    c.v_v,
                ]
                .map(f32::to_bits)
            };
            assert_eq!(
                words(&oa, &ca),
                words(&ob, &cb),
                "DG {d}, sample {k}: {smp:?}"
            );
            assert_eq!(oa.flags, ob.flags, "DG {d}, sample {k}");
            assert_eq!(words(&oa, &ca), words(&oc, &cc), "DG {d}, sample {k}");
            let state = |st: &DgState<f32>, fe: &FrontEndState<f32>, is: &InnerState<f32>| {
                [
                    st.theta_turns,
                    st.theta_lo_turns,
                    st.p_f_w,
                    st.q_f_w,
                    st.i_a,
                    fe.v_alpha,
                    fe.v_beta,
                    fe.i_alpha,
                    fe.i_beta,
                    is.x1,
                    is.x2,
                    is.u_next_v,
                ]
                .map(f32::to_bits)
            };
            assert_eq!(
                state(&a.0, &a.1, &a.2),
                state(&b.0, &b.1, &b.2),
                "DG {d}, sample {k}"
            );
            assert_eq!(a.2.saturated, b.2.saturated);
            assert_eq!(oa.flags, oc.flags, "DG {d}, sample {k}");
            assert_eq!(
                state(&a.0, &a.1, &a.2),
                state(&c.0, &c.1, &c.2),
                "DG {d}, sample {k}"
            );
        }
    }
}

/// `step_instantaneous`, which tests the front end's new states and the law's state in one
/// comparison, gives every output, flag and state bit of the front end's `measure` followed
/// by the law's `step` (each with its own test), in f32 and f64, for any samples and for
/// states written from outside: non-finite values, and finite ones whose sums overflow.
#[test]
fn the_joint_state_test_is_the_front_end_then_the_law() {
    fn run<R: controller::Real + core::fmt::Debug>(from: fn(f32) -> R, bits: fn(R) -> u64) {
        let (x, g, s) = (
            I_A.map(R::from_f64),
            G_W.map(R::from_f64),
            SUM_W.map(R::from_f64),
        );
        let curves = Curves::new(&x, &g, &s).unwrap();
        let dt = R::from_f64(SAMPLE_PERIOD_S);
        for d in 0..3 {
            let law = DgLaw::new(params(d).convert::<R>(), dt).unwrap();
            let st0 = law.initial_state(&curves, R::from_f64(0.1));
            let (mut a, mut b) = (
                (st0, FrontEndState::default()),
                (st0, FrontEndState::default()),
            );
            let mut rng = Rng(0x51_7cc1_b727_220a + d as u64);
            for k in 0..50_000 {
                if k % 61 == 0 {
                    // States from outside: a value each, now and then garbage.
                    let mut garbage = || from(rng.sample(3e38));
                    a.0.p_f_w = garbage();
                    a.0.i_a = garbage();
                    a.1.v_alpha = garbage();
                    a.1.i_beta = garbage();
                    b = a;
                }
                let (v, i) = (from(rng.sample(300.0)), from(rng.sample(40.0)));
                let oa = law.step_instantaneous(&curves, &mut a.0, &mut a.1, v, i);
                let m = b.1.measure(v, i, law.tuned_omega(&b.0), dt);
                let ob = law.step(&curves, &mut b.0, &m);
                let out = |o: &controller::Output<R>| {
                    [o.f_hz, o.theta_turns, o.v_ref_v, o.phi, o.p_f_w, o.q_f_w].map(bits)
                };
                assert_eq!(out(&oa), out(&ob), "DG {d}, sample {k}");
                assert_eq!(oa.flags, ob.flags, "DG {d}, sample {k}");
                let state = |st: &DgState<R>, fe: &FrontEndState<R>| {
                    [
                        st.theta_turns,
                        st.theta_lo_turns,
                        st.p_f_w,
                        st.q_f_w,
                        st.i_a,
                        fe.v_alpha,
                        fe.v_beta,
                        fe.i_alpha,
                        fe.i_beta,
                    ]
                    .map(bits)
                };
                assert_eq!(state(&a.0, &a.1), state(&b.0, &b.1), "DG {d}, sample {k}");
            }
        }
    }
    run::<f32>(|x| x, |x| x.to_bits() as u64);
    run::<f64>(|x| x as f64, f64::to_bits);
}
