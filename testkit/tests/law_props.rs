//! Property tests of the control law: whatever the measurements and the step, in f32 and
//! f64, the outputs stay finite and in range. (Kept here, not in `core/controller/`, so that the
//! core has no dev-dependency that rustc 1.63 cannot build.)

use controller::{
    advance_turns, Curves, DgController, DgLaw, DgState, Flags, Measurement, Params, PhaseRate,
    Real,
};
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

/// The reference implementations the embedded step's cheaper code must equal bit for bit
/// (issue 19): the one-pass share lookup as it was (zipped over the whole tail of `g_w`), and
/// the phase sum with the plain `t − floor(t)` wrap.
mod reference {
    use controller::Real;

    pub fn phi_and_above<R: Real>(x: &[R], g_w: &[R], sums: &[R], j: usize, i: R) -> (R, bool) {
        let k = x.len();
        let row = &g_w[j * k..];
        let ratio = |g: R, sum: R| (g / sum).clamp_to(R::ZERO, R::ONE);
        let mut points = x.iter().zip(row).zip(sums);
        let ((&x0, &g0), &s0) = points.next().unwrap();
        let (mut x0, mut g0, mut s0) = (x0, g0, s0);
        let above_first = i > x0; // false for NaN
        if !above_first {
            return (ratio(g0, s0), false);
        }
        for ((&x1, &g1), &s1) in points {
            if i < x1 {
                let w = (i - x0) / (x1 - x0);
                return (ratio(g0 + w * (g1 - g0), s0 + w * (s1 - s0)), false);
            }
            (x0, g0, s0) = (x1, g1, s1);
        }
        (ratio(g0, s0), i > x0)
    }

    pub fn advance_turns<R: Real>(theta: R, y: R) -> (R, R) {
        let mut t = theta + y;
        let bb = t - theta;
        let mut lo = (theta - (t - bb)) + (y - bb);
        if !(t >= R::ZERO && t < R::ONE) {
            if t.is_finite() && lo.is_finite() {
                t -= t.floor();
            } else {
                t = R::ZERO;
                lo = R::ZERO;
            }
        }
        (t, lo)
    }
}

/// Random tables of `k` breakpoints and `n` rows with their sums, in f64.
fn table_strategy() -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>)> {
    (2usize..=12, 1usize..5).prop_flat_map(|(k, n)| {
        (
            prop_oneof![Just(0.0), 0.0..5.0f64],
            prop::collection::vec(1e-3..10.0f64, k - 1),
            prop::collection::vec(prop_oneof![Just(0.0), 0.0..1e3f64], n * k),
        )
            .prop_map(move |(x0, steps, g)| {
                let x: Vec<f64> = std::iter::once(x0)
                    .chain(steps.iter().scan(x0, |acc, d| {
                        *acc += d;
                        Some(*acc)
                    }))
                    .collect();
                // Every column needs a positive sum: the first row gets 1 W more.
                let g: Vec<f64> = g
                    .iter()
                    .enumerate()
                    .map(|(idx, v)| if idx < k { v + 1.0 } else { *v })
                    .collect();
                let sums = (0..k)
                    .map(|kk| (0..n).map(|j| g[j * k + kk]).sum())
                    .collect();
                (x, g, sums)
            })
    })
}

/// A current for the table `x`: anywhere, on a breakpoint, one unit in the last place beside
/// one, or not finite.
fn current_strategy(x: &[f64]) -> impl Strategy<Value = f64> {
    let (lo, hi) = (x[0] - 1.0, x[x.len() - 1] * 1.2 + 1.0);
    let points = x.to_vec();
    prop_oneof![
        lo..hi,
        (0..points.len(), -1i64..=1).prop_map(move |(m, d)| {
            let b = points[m];
            if b == 0.0 && d < 0 {
                -f64::MIN_POSITIVE
            } else {
                f64::from_bits((b.to_bits() as i64 + d) as u64)
            }
        }),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(-0.0),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]
    /// `Curves::phi_and_above` (exact-length slices, no zip over the tail of `g_w`) gives the
    /// same bits as the one-pass lookup it replaced, for every row, in f64 and f32.
    #[test]
    fn share_lookup_is_bit_identical_to_the_reference(
        (x, g, sums, i, j) in table_strategy().prop_flat_map(|(x, g, s)| {
            let n = g.len() / x.len();
            let cur = current_strategy(&x);
            (Just(x), Just(g), Just(s), cur, 0..n + 1)
        })
    ) {
        let n = g.len() / x.len();
        let c = Curves::new(&x, &g, &sums).unwrap();
        let got = c.phi_and_above(j, i);
        if j < n {
            let want = reference::phi_and_above(&x, &g, &sums, j, i);
            prop_assert_eq!((got.0.to_bits(), got.1), (want.0.to_bits(), want.1));
        } else {
            prop_assert_eq!((got.0, got.1), (0.0, i > x[x.len() - 1]));
        }
        let (x32, g32, s32): (Vec<f32>, Vec<f32>, Vec<f32>) = (
            x.iter().map(|&v| v as f32).collect(),
            g.iter().map(|&v| v as f32).collect(),
            sums.iter().map(|&v| v as f32).collect(),
        );
        if let Ok(c32) = Curves::new(&x32, &g32, &s32) {
            let got = c32.phi_and_above(j, i as f32);
            if j < n {
                let want = reference::phi_and_above(&x32, &g32, &s32, j, i as f32);
                prop_assert_eq!((got.0.to_bits(), got.1), (want.0.to_bits(), want.1));
            }
        }
    }
}

/// A phase or a phase advance: in the law's range, near the wrap points, anywhere, or special.
fn turns_strategy() -> impl Strategy<Value = f64> {
    prop_oneof![
        0.0..1.0f64,
        -1e-3..1e-3f64,
        prop_oneof![
            0.999..1.001f64,
            1.999..2.001f64,
            -1.001..-0.999f64,
            -0.001..0.001f64
        ],
        -10.0..10.0f64,
        any::<f64>(),
        Just(f64::MAX),
        Just(-f64::MAX),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(-0.0),
        Just(1.0),
        Just(2.0),
        Just(-1.0),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]
    /// `advance_turns` (one conditional subtraction where the sum lies in [0, 2)) gives the
    /// same phase and carried error, bit for bit, as the plain two-sum and `t − floor(t)`
    /// wrap, for any phase and advance, in f64 and f32 (f32 also from its own random bits).
    #[test]
    fn phase_advance_is_bit_identical_to_the_reference(
        theta in turns_strategy(),
        y in turns_strategy(),
        bits in (any::<u32>(), any::<u32>()),
    ) {
        let (got, want) = (advance_turns(theta, y), reference::advance_turns(theta, y));
        prop_assert_eq!((got.0.to_bits(), got.1.to_bits()), (want.0.to_bits(), want.1.to_bits()));
        for (a, b) in [(theta as f32, y as f32), (f32::from_bits(bits.0), f32::from_bits(bits.1))] {
            let (got, want) = (advance_turns(a, b), reference::advance_turns(a, b));
            prop_assert_eq!((got.0.to_bits(), got.1.to_bits()), (want.0.to_bits(), want.1.to_bits()));
        }
    }
}

proptest! {
    /// The output frequency and its flags, now taken from one set of comparisons, are
    /// `clamp_to(f_min, f_max)` of the raw frequency and FREQ_HIGH / FREQ_LOW as before (no
    /// flag for NaN), for any state and bias, in f64 and f32.
    #[test]
    fn frequency_clamp_and_flags_are_unchanged(
        phi in prop_oneof![0.0..1.0f64, Just(f64::NAN), Just(0.0), Just(1e-9)],
        p_f in prop_oneof![-1e6..1e6f64, Just(0.0)],
        bias in prop_oneof![-5.0..5.0f64, Just(f64::NAN), Just(f64::INFINITY), Just(0.0)],
    ) {
        let par = params(0);
        let law = DgLaw::new(par, 1.0 / 12_800.0).unwrap();
        let st = DgState { phi, p_f_w: p_f, ..DgState::default() };
        let o = law.output_with_bias(&st, bias);
        let (phi_eff, phi_flag) = if phi < par.phi_min { (par.phi_min, Flags::PHI_FLOOR) } else { (phi, 0) };
        let gain = par.h_hz_per_pu / (phi_eff * par.s_base_va);
        let f_raw = par.f_min_hz + gain * p_f + 0.0 * 0.0 + bias;
        let want = f_raw.clamp_to(par.f_min_hz, par.f_max_hz);
        let flag = if f_raw > par.f_max_hz { Flags::FREQ_HIGH } else if f_raw < par.f_min_hz { Flags::FREQ_LOW } else { 0 };
        prop_assert_eq!(o.f_hz.to_bits(), want.to_bits());
        prop_assert_eq!(o.flags.0, phi_flag | flag);

        let (par32, law32) = (par.convert::<f32>(), DgLaw::new(par.convert::<f32>(), 1.0 / 12_800.0).unwrap());
        let st32 = DgState { phi: phi as f32, p_f_w: p_f as f32, ..DgState::default() };
        let o = law32.output_with_bias(&st32, bias as f32);
        let (phi_eff, phi_flag) = if (phi as f32) < par32.phi_min { (par32.phi_min, Flags::PHI_FLOOR) } else { (phi as f32, 0) };
        let gain = par32.h_hz_per_pu / (phi_eff * par32.s_base_va);
        let f_raw = par32.f_min_hz + gain * p_f as f32 + 0.0 * 0.0 + bias as f32;
        let want = f_raw.clamp_to(par32.f_min_hz, par32.f_max_hz);
        let flag = if f_raw > par32.f_max_hz { Flags::FREQ_HIGH } else if f_raw < par32.f_min_hz { Flags::FREQ_LOW } else { 0 };
        prop_assert_eq!(o.f_hz.to_bits(), want.to_bits());
        prop_assert_eq!(o.flags.0, phi_flag | flag);
    }
}

/// A current or held current: anything, with the guard current (0.5 A), ±0 and the table's
/// range often.
fn current_or_garbage() -> impl Strategy<Value = f64> {
    prop_oneof![
        any_f64(),
        0.0..40.0f64,
        Just(0.5),
        Just(-0.0),
        Just(f64::NEG_INFINITY),
        Just(-1.0),
        0.499_999..0.500_001f64,
    ]
}

proptest! {
    /// The current's validity and its guard, now one comparison in the common case
    /// (`i + (i − i) ≥ i_min`), give the held current, the share and the current flags of the
    /// plain form they replaced (`i ≥ 0 && finite`, else hold a valid last current or 0; then
    /// `share` at the held current) bit for bit, for any measured and held current, in f64
    /// and f32.
    #[test]
    fn the_current_guard_equals_the_plain_form(
        i in current_or_garbage(),
        held in current_or_garbage(),
    ) {
        const CURRENT: u32 = Flags::BAD_CURRENT | Flags::LOW_CURRENT | Flags::ABOVE_TABLE;
        fn plain<R: Real>(law: &DgLaw<R>, c: &Curves<R>, st: &DgState<R>, i: R) -> (u64, u64, u32) {
            let mut st = *st;
            if !(st.p_f_w + st.q_f_w + st.i_a + st.psi_err_rad).is_finite() {
                st.sanitize();
            }
            let mut flags = 0;
            if i >= R::ZERO && i.is_finite() {
                st.i_a = i;
            } else {
                flags |= Flags::BAD_CURRENT;
                let held_ok = st.i_a >= R::ZERO; // false for NaN too
                if !held_ok {
                    st.i_a = R::ZERO;
                }
            }
            let (phi, f) = law.share(c, st.i_a);
            (st.i_a.to_f64().to_bits(), phi.to_f64().to_bits(), flags | f)
        }
        let law = DgLaw::new(params(0), 1.0 / 12_800.0).unwrap();
        let c = curves();
        let st = DgState { i_a: held, phi: 0.3, ..DgState::default() };
        let want = plain(&law, &c, &st, i);
        let mut s = st;
        let o = law.step(&c, &mut s, &meas(i, 500.0, 100.0));
        prop_assert_eq!((s.i_a.to_bits(), o.phi.to_bits(), o.flags.0 & CURRENT), want);

        let (x3, g3, s3) = (fixture::I_A.map(|v| v as f32), fixture::G_W.map(|v| v as f32), fixture::SUM_W.map(|v| v as f32));
        let cv = Curves::new(&x3, &g3, &s3).unwrap();
        let law = DgLaw::new(params(0).convert::<f32>(), 1.0 / 12_800.0).unwrap();
        let st = DgState { i_a: held as f32, phi: 0.3, ..DgState::default() };
        let want = plain(&law, &cv, &st, i as f32);
        let mut s = st;
        let m = Measurement { i_rms_a: i as f32, p_w: 500.0, q_var: 100.0 };
        let o = law.step(&cv, &mut s, &m);
        prop_assert_eq!(((s.i_a as f64).to_bits(), (o.phi as f64).to_bits(), o.flags.0 & CURRENT), want);
    }
}

proptest! {
    /// A finite power beyond MEAS_LIMIT_W, now clamped by its sign alone, steps the law exactly
    /// as the clamped value ±MEAS_LIMIT_W does (every output bit), with POWER_CLAMPED added,
    /// in f64 and f32; for P and for Q.
    #[test]
    fn a_clamped_power_steps_as_its_limit(
        mag in prop_oneof![1.000_001e12..1e13f64, 1e13..1e300f64, Just(f64::MAX)],
        negative in any::<bool>(),
        on_q in any::<bool>(),
        i in 0.0..30.0f64,
    ) {
        let x = if negative { -mag } else { mag };
        let lim = controller::MEAS_LIMIT_W;
        let clamped = if negative { -lim } else { lim };
        let m = |v: f64| if on_q { meas(i, 500.0, v) } else { meas(i, v, 100.0) };
        let words = |o: &controller::Output<f64>| [
            o.f_hz, o.omega_rad_s, o.theta_turns, o.v_ref_v, o.phi, o.p_f_w, o.q_f_w,
        ].map(f64::to_bits);
        let law = DgLaw::new(params(0), 1.0 / 12_800.0).unwrap();
        let c = curves();
        let (mut a, mut b) = (DgState::default(), DgState::default());
        let (oa, ob) = (law.step(&c, &mut a, &m(x)), law.step(&c, &mut b, &m(clamped)));
        prop_assert_eq!(words(&oa), words(&ob));
        prop_assert_eq!(oa.flags.0, ob.flags.0 | Flags::POWER_CLAMPED);

        let (x32, c32) = (x as f32, clamped as f32);
        prop_assume!(x32.is_finite() && (x32 as f64).abs() > lim);
        let (x3, g3, s3) = (fixture::I_A.map(|v| v as f32), fixture::G_W.map(|v| v as f32), fixture::SUM_W.map(|v| v as f32));
        let cv = Curves::new(&x3, &g3, &s3).unwrap();
        let law = DgLaw::new(params(0).convert::<f32>(), 1.0 / 12_800.0).unwrap();
        let m32 = |v: f32| if on_q {
            Measurement { i_rms_a: i as f32, p_w: 500.0, q_var: v }
        } else {
            Measurement { i_rms_a: i as f32, p_w: v, q_var: 100.0 }
        };
        let (mut a, mut b) = (DgState::default(), DgState::default());
        let (oa, ob) = (law.step(&cv, &mut a, &m32(x32)), law.step(&cv, &mut b, &m32(c32)));
        let words32 = |o: &controller::Output<f32>| [
            o.f_hz, o.omega_rad_s, o.theta_turns, o.v_ref_v, o.phi, o.p_f_w, o.q_f_w,
        ].map(f32::to_bits);
        prop_assert_eq!(words32(&oa), words32(&ob));
        prop_assert_eq!(oa.flags.0, ob.flags.0 | Flags::POWER_CLAMPED);
    }
}
