//! Measurement front end for instantaneous signals (EMT fidelity, firmware): the DG measures
//! its own output voltage `v` and the string current `i` and derives `P`, `Q` and `I_rms`.
//!
//! Each signal goes through a second-order generalised integrator (SOGI) tuned to the DG's
//! own frequency, which yields the signal `x_α` and its 90°-lagging copy `x_β`. Then
//! `P = (v_α i_α + v_β i_β)/2`, `Q = (v_β i_α − v_α i_β)/2`, `I = √((i_α² + i_β²)/2)`:
//! free of the double-frequency ripple that `p = v·i` carries, so the law's power filter
//! sees clean values. The SOGI is discretised with the trapezoidal rule, pre-warped so
//! that its resonance sits exactly at the tuned frequency.

use crate::law::Measurement;
use crate::real::Real;

/// SOGI damping gain `k` (√2: a well-damped band-pass, settling within about two cycles).
pub const SOGI_K: f64 = core::f64::consts::SQRT_2;

/// Instantaneous samples beyond this magnitude (V or A) are clamped to it.
pub const SAMPLE_LIMIT: f64 = 1.0e6;

/// The square root the front end takes for the current `I = √((i_α² + i_β²)/2)`, A: the only
/// square root of the firmware's step. The default, [`LibmSqrt`], is [`Real::sqrt`] (libm's,
/// a software routine on the Cortex-M4F); a firmware or C-ABI crate may supply its FPU's
/// instruction instead (`VSQRT.F32`: `embedded/firmware`, `embedded/controller-ffi`), which
/// keeps this crate free of `unsafe` (docs/design.md §9).
///
/// Contract: `sqrt(x)` is IEEE 754's squareRoot of `x`, correctly rounded to nearest, for
/// every `x ≥ +0` and `x = +∞` (the only values the front end passes: a sum of squares of
/// finite states, which may overflow to `+∞`), so that every choice gives the same bits.
pub trait SquareRoot<R> {
    fn sqrt(x: R) -> R;
}

/// [`Real::sqrt`] (libm's correctly rounded square root): the default everywhere, the `f64`
/// path's.
#[derive(Clone, Copy, Debug, Default)]
pub struct LibmSqrt;

impl<R: Real> SquareRoot<R> for LibmSqrt {
    #[inline(always)]
    fn sqrt(x: R) -> R {
        x.sqrt()
    }
}

/// The two SOGIs' states: plain data.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrontEndState<R> {
    pub v_alpha: R,
    pub v_beta: R,
    pub i_alpha: R,
    pub i_beta: R,
}

/// The constants of one trapezoidal SOGI step, shared by the voltage and the current SOGI
/// (same tuning): `c = tan(ω dt / 2)`, `ck = c·k` and `1/det` with `det = 1 + ck + c²` (one
/// division per sample instead of four).
#[derive(Clone, Copy)]
struct SogiStep<R> {
    c: R,
    ck: R,
    inv_det: R,
}

impl<R: Real> SogiStep<R> {
    #[inline]
    fn new(c: R, k: R) -> Self {
        let ck = c * k;
        SogiStep {
            c,
            ck,
            inv_det: R::ONE / (R::ONE + ck + c * c),
        }
    }

    /// One step for input `u` held over the step.
    #[inline]
    fn advance(self, alpha: &mut R, beta: &mut R, u: R) {
        let SogiStep { c, ck, inv_det } = self;
        let two = R::ONE + R::ONE;
        let r1 = *alpha * (R::ONE - ck) - c * *beta + two * ck * u;
        let r2 = c * *alpha + *beta;
        *alpha = (r1 - c * r2) * inv_det;
        *beta = (c * r1 + (R::ONE + ck) * r2) * inv_det;
    }
}

/// A sample as the controller takes it: a non-finite value is replaced by zero, a finite one
/// limited to ±[`SAMPLE_LIMIT`].
///
/// A sample within the limits is itself, after one comparison of its square; only the others
/// go through [`clean_sample_rare`]'s clamp and finiteness test. The same value as
/// `if x.is_finite() { x.clamp_to(−lim, lim) } else { 0 }` for every `x` (for `x` in
/// `[−lim, lim]` that is `x`); the plain form compiles to a select chain that every sample
/// paid in full (docs/design.md §9).
#[inline(always)]
pub(crate) fn clean_sample<R: Real>(x: R) -> R {
    let lim = R::from_f64(SAMPLE_LIMIT);
    // `|x| ≤ lim` as one comparison of the square: false for NaN and ±Inf (and for a finite
    // square that overflows), true for every |x| ≤ lim (rounding is monotone), and false
    // already for the floats next to ±lim outside (their squares round above lim²'s: tested
    // in both precisions), hence for all beyond.
    if x * x <= lim * lim {
        x
    } else {
        clean_sample_rare(x)
    }
}

/// [`clean_sample`] of two samples, with one comparison in the common case: the sum of their
/// squares within `lim²` means each square is (the squares are `≥ 0`, and rounding is monotone:
/// `fl(p + q) ≥ p` for `q ≥ 0`), so both are themselves; otherwise (also for NaN and ±Inf)
/// each is cleaned alone. The same values as two [`clean_sample`]s for every input (tested).
#[inline(always)]
pub(crate) fn clean_pair<R: Real>(a: R, b: R) -> (R, R) {
    let lim = R::from_f64(SAMPLE_LIMIT);
    if a * a + b * b <= lim * lim {
        (a, b)
    } else {
        (clean_sample(a), clean_sample(b))
    }
}

/// [`clean_pair`] for three samples.
#[inline(always)]
pub(crate) fn clean_triple<R: Real>(a: R, b: R, c: R) -> (R, R, R) {
    let lim = R::from_f64(SAMPLE_LIMIT);
    if a * a + b * b + c * c <= lim * lim {
        (a, b, c)
    } else {
        (clean_sample(a), clean_sample(b), clean_sample(c))
    }
}

/// [`clean_sample`] for a sample beyond the limits or not finite. Inlined (a call would make
/// its callers save their registers around it) but cold, so that it stays a branch off the
/// common path.
#[cold]
#[inline(always)]
fn clean_sample_rare<R: Real>(x: R) -> R {
    let lim = R::from_f64(SAMPLE_LIMIT);
    if x.is_finite() {
        x.clamp_to(-lim, lim)
    } else {
        R::ZERO
    }
}

/// `tan(x)` for the small `x = ω dt / 2` of a sampled controller (|x| < 0.3: error < 1e-7
/// relative; beyond, the series is still monotone and the SOGI stays stable).
#[inline]
pub(crate) fn tan_small<R: Real>(x: R) -> R {
    let x2 = x * x;
    x * (R::ONE
        + x2 * (R::from_f64(1.0 / 3.0)
            + x2 * (R::from_f64(2.0 / 15.0) + x2 * R::from_f64(17.0 / 315.0))))
}

impl<R: Real> FrontEndState<R> {
    /// Takes one sample of `v` (V) and `i` (A), held over a step of `dt_s`, with the SOGIs
    /// tuned to `omega_rad_s`, and returns the measurement. Non-finite samples are replaced by
    /// zero and finite ones limited to ±[`SAMPLE_LIMIT`], so the measurement stays finite.
    pub fn measure(&mut self, v: R, i: R, omega_rad_s: R, dt_s: R) -> Measurement<R> {
        self.measure_cleaned::<LibmSqrt>(clean_sample(v), clean_sample(i), omega_rad_s, dt_s)
    }

    /// [`measure`](Self::measure) with samples that are [`clean_sample`]'s already (the DG
    /// unit's step cleans the two samples the front end and the double loop share once), and
    /// the current's square root by `S`.
    #[inline(always)]
    pub(crate) fn measure_cleaned<S: SquareRoot<R>>(
        &mut self,
        v: R,
        i: R,
        omega_rad_s: R,
        dt_s: R,
    ) -> Measurement<R> {
        let sum = self.advance_cleaned(v, i, omega_rad_s, dt_s);
        self.check_states(sum);
        self.measurement_with::<S>()
    }

    /// The two SOGIs' step of [`measure_cleaned`](Self::measure_cleaned) without the states'
    /// check; returns the sum of the new states that [`check_states`](Self::check_states)
    /// takes (the law's step through the front end tests it with its own state's sum in one
    /// comparison, `DgLaw::step_instantaneous_cleaned`).
    #[inline(always)]
    pub(crate) fn advance_cleaned(&mut self, v: R, i: R, omega_rad_s: R, dt_s: R) -> R {
        let half = R::from_f64(0.5);
        let c = tan_small(half * omega_rad_s * dt_s);
        let k = R::from_f64(SOGI_K);
        let step = SogiStep::new(c, k);
        step.advance(&mut self.v_alpha, &mut self.v_beta, v);
        step.advance(&mut self.i_alpha, &mut self.i_beta, i);
        self.v_alpha + self.v_beta + self.i_alpha + self.i_beta
    }

    /// Resets the states if one is not finite; `sum` is their sum
    /// ([`advance_cleaned`](Self::advance_cleaned)'s). One test on the sum in the common
    /// case (finite, unless a value is not: or the sum of finite values overflows, which the
    /// exact test below then tells apart).
    #[inline(always)]
    pub(crate) fn check_states(&mut self, sum: R) {
        if !sum.is_finite() {
            let each = self.v_alpha.is_finite()
                && self.v_beta.is_finite()
                && self.i_alpha.is_finite()
                && self.i_beta.is_finite();
            if !each {
                *self = FrontEndState::default();
            }
        }
    }

    /// The measurement the SOGIs' states give: `I = √((i_α² + i_β²)/2)` (A),
    /// `P = (v_α i_α + v_β i_β)/2` (W), `Q = (v_β i_α − v_α i_β)/2` (var). `P` and `Q` are
    /// bilinear in the voltage and current states (the network's Model Exchange form
    /// differentiates them through this function, `network::ode`).
    #[inline]
    pub fn measurement(&self) -> Measurement<R> {
        self.measurement_with::<LibmSqrt>()
    }

    /// [`measurement`](Self::measurement) with the square root `S`.
    #[inline(always)]
    pub fn measurement_with<S: SquareRoot<R>>(&self) -> Measurement<R> {
        let half = R::from_f64(0.5);
        let (va, vb, ia, ib) = (self.v_alpha, self.v_beta, self.i_alpha, self.i_beta);
        Measurement {
            i_rms_a: S::sqrt(half * (ia * ia + ib * ib)),
            p_w: half * (va * ia + vb * ib),
            q_var: half * (vb * ia - va * ib),
        }
    }
}

/// The continuous SOGI that [`FrontEndState::measure`] discretises: for input `u` and
/// tuning `ω` (rad/s), `dx_α/dt = ω (k (u − x_α) − x_β)` and `dx_β/dt = ω x_α` with
/// `k` = [`SOGI_K`]; returns `(dx_α/dt, dx_β/dt)` in the input's unit per second. At `u =
/// U sin ωt` its steady state is `x_α = U sin ωt`, `x_β = −U cos ωt`. The sampled front end is
/// its trapezoidal rule, pre-warped (`ω dt/2 → tan(ω dt/2)`), with the input held over the
/// step at the sample. Linear in `(x_α, x_β, u)` and in `ω`.
#[inline]
pub fn sogi_rates<R: Real>(alpha: R, beta: R, u: R, omega_rad_s: R) -> (R, R) {
    let k = R::from_f64(SOGI_K);
    (omega_rad_s * (k * (u - alpha) - beta), omega_rad_s * alpha)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measures_p_q_i_of_sinusoids() {
        let f = 49.3;
        let w = core::f64::consts::TAU * f;
        let dt = 1.0 / 12_800.0;
        let (v, i, phi) = (37.0, 12.5, 0.4);
        let mut fe = FrontEndState::<f64>::default();
        let mut m = Measurement::default();
        for k in 0..12_800 {
            let t = k as f64 * dt;
            let sv = core::f64::consts::SQRT_2 * v * libm::sin(w * t);
            let si = core::f64::consts::SQRT_2 * i * libm::sin(w * t - phi);
            m = fe.measure(sv, si, w, dt);
        }
        let p = v * i * libm::cos(phi);
        let q = v * i * libm::sin(phi);
        // A held (zero-order-hold) sample lags by dt/2: the residual is of that order.
        assert!((m.p_w - p).abs() < 2e-3 * v * i, "P {} vs {p}", m.p_w);
        assert!((m.q_var - q).abs() < 2e-3 * v * i, "Q {} vs {q}", m.q_var);
        assert!((m.i_rms_a - i).abs() < 2e-3 * i, "I {} vs {i}", m.i_rms_a);
    }

    /// The sampled SOGI is the trapezoidal rule of [`sogi_rates`] with the step pre-warped
    /// (`h = 2 tan(ω dt/2)/ω`) and the input held: `x⁺ = x + h/2 (f(x) + f(x⁺))`.
    #[test]
    fn the_sampled_sogi_is_the_trapezoidal_rule_of_the_continuous_one() {
        let (w, dt) = (2.0 * core::f64::consts::PI * 50.3, 1.0 / 12_800.0);
        let h = 2.0 * tan_small(0.5 * w * dt) / w;
        let mut fe = FrontEndState::<f64>::default();
        let mut x = (0.3, -1.2);
        fe.v_alpha = x.0;
        fe.v_beta = x.1;
        for k in 0..200 {
            let u = 10.0 * libm::sin(0.37 * k as f64);
            fe.measure(u, 0.0, w, dt);
            let f0 = sogi_rates(x.0, x.1, u, w);
            // x⁺ = x + h/2 (f(x) + f(x⁺)) is linear in x⁺: solve the 2×2 system.
            let (c, kk) = (0.5 * h * w, SOGI_K);
            let r1 = x.0 + 0.5 * h * f0.0 + c * kk * u;
            let r2 = x.1 + 0.5 * h * f0.1;
            // (1 + c k) a⁺ + c b⁺ = r1, −c a⁺ + b⁺ = r2
            let det = 1.0 + c * kk + c * c;
            x = ((r1 - c * r2) / det, (c * r1 + (1.0 + c * kk) * r2) / det);
            let scale = 1.0 + x.0.abs() + x.1.abs();
            assert!(
                (fe.v_alpha - x.0).abs() < 1e-12 * scale,
                "{k}: {} vs {}",
                fe.v_alpha,
                x.0
            );
            assert!(
                (fe.v_beta - x.1).abs() < 1e-12 * scale,
                "{k}: {} vs {}",
                fe.v_beta,
                x.1
            );
        }
    }

    /// xorshift64*: the randomised tests' numbers (the core has no dev-dependencies).
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
        }
        /// Random bit patterns half the time, otherwise values around the sample limit.
        fn f32(&mut self) -> f32 {
            let r = self.next();
            if r & 1 == 0 {
                f32::from_bits((r >> 32) as u32)
            } else {
                let u = (r >> 40) as f32 / (1u64 << 24) as f32; // [0, 1)
                (u - 0.5) * 4.0e6
            }
        }
    }

    const SPECIAL: [f32; 12] = [
        0.0,
        -0.0,
        1.0e6,
        -1.0e6,
        1.000_000_1e6,
        -1.000_000_1e6,
        f32::MAX,
        f32::MIN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        f32::MIN_POSITIVE,
    ];

    /// `clean_sample` (one comparison of the square, the rest out of the common path) equals the
    /// plain `if finite { clamp } else { 0 }` it replaced, bit for bit (issue 19).
    #[test]
    fn clean_sample_equals_the_plain_form() {
        fn plain<R: Real>(x: R) -> R {
            let lim = R::from_f64(SAMPLE_LIMIT);
            if x.is_finite() {
                x.clamp_to(-lim, lim)
            } else {
                R::ZERO
            }
        }
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let xs = SPECIAL
            .iter()
            .copied()
            .chain((0..200_000).map(|_| rng.f32()));
        // The floats next to ±lim on both sides, in both precisions.
        let lim32 = SAMPLE_LIMIT as f32;
        let up32 = f32::from_bits(lim32.to_bits() + 1);
        let down32 = f32::from_bits(lim32.to_bits() - 1);
        for x in [up32, -up32, down32, -down32, lim32, -lim32] {
            assert_eq!(clean_sample(x).to_bits(), plain(x).to_bits(), "{x:e}");
        }
        let up64 = f64::from_bits(SAMPLE_LIMIT.to_bits() + 1);
        let down64 = f64::from_bits(SAMPLE_LIMIT.to_bits() - 1);
        for x in [up64, -up64, down64, -down64, SAMPLE_LIMIT, -SAMPLE_LIMIT] {
            assert_eq!(clean_sample(x).to_bits(), plain(x).to_bits(), "{x:e}");
        }
        assert_eq!(clean_sample(up32), lim32);
        assert_eq!(clean_sample(-up64), -SAMPLE_LIMIT);
        for x in xs {
            assert_eq!(clean_sample(x).to_bits(), plain(x).to_bits(), "{x:e}");
            let y = x as f64 * 1.000_000_1;
            assert_eq!(clean_sample(y).to_bits(), plain(y).to_bits(), "{y:e}");
        }
    }

    /// `clean_pair` and `clean_triple` (one comparison of the sum of squares) equal
    /// `clean_sample` of each, bit for bit, in both precisions: specials, values around the
    /// limit (sums beyond it of samples within it among them), random bit patterns.
    #[test]
    fn clean_pair_and_triple_equal_clean_sample_of_each() {
        let mut rng = Rng(0x94d0_49bb_1331_11eb);
        let pick = |rng: &mut Rng| {
            let r = rng.next();
            match r % 4 {
                0 => SPECIAL[(r >> 8) as usize % SPECIAL.len()],
                1 => 0.6e6 * ((r >> 40) as f32 / (1u64 << 24) as f32 + 0.5), // sums beyond lim²
                _ => rng.f32(),
            }
        };
        for _ in 0..200_000 {
            let (a, b, c) = (pick(&mut rng), pick(&mut rng), pick(&mut rng));
            let each = [a, b, c].map(|x| clean_sample(x).to_bits());
            let (p, q) = clean_pair(a, b);
            assert_eq!(
                [p.to_bits(), q.to_bits()],
                [each[0], each[1]],
                "{a:e} {b:e}"
            );
            let (p, q, r) = clean_triple(a, b, c);
            assert_eq!([p, q, r].map(f32::to_bits), each, "{a:e} {b:e} {c:e}");
            let (a, b, c) = (a as f64 * 1.000_000_1, b as f64, c as f64 * 0.999_999_9);
            let each = [a, b, c].map(|x| clean_sample(x).to_bits());
            let (p, q) = clean_pair(a, b);
            assert_eq!(
                [p.to_bits(), q.to_bits()],
                [each[0], each[1]],
                "{a:e} {b:e}"
            );
            let (p, q, r) = clean_triple(a, b, c);
            assert_eq!([p, q, r].map(f64::to_bits), each, "{a:e} {b:e} {c:e}");
        }
    }

    /// `measure` with the SOGI states' check on their sum first gives the same measurement and
    /// state, bit for bit, as with the four checks it replaced, for any state (also finite
    /// values whose sum overflows) and samples.
    #[test]
    fn the_state_check_resets_exactly_as_before() {
        fn before(
            fe: &mut FrontEndState<f32>,
            v: f32,
            i: f32,
            w: f32,
            dt: f32,
        ) -> Measurement<f32> {
            let half = 0.5f32;
            let c = tan_small(half * w * dt);
            let (v, i) = (clean_sample(v), clean_sample(i));
            let step = SogiStep::new(c, SOGI_K as f32);
            step.advance(&mut fe.v_alpha, &mut fe.v_beta, v);
            step.advance(&mut fe.i_alpha, &mut fe.i_beta, i);
            if !(fe.v_alpha.is_finite()
                && fe.v_beta.is_finite()
                && fe.i_alpha.is_finite()
                && fe.i_beta.is_finite())
            {
                *fe = FrontEndState::default();
            }
            let (va, vb, ia, ib) = (fe.v_alpha, fe.v_beta, fe.i_alpha, fe.i_beta);
            Measurement {
                i_rms_a: (half * (ia * ia + ib * ib)).sqrt(),
                p_w: half * (va * ia + vb * ib),
                q_var: half * (vb * ia - va * ib),
            }
        }
        let bits = |fe: &FrontEndState<f32>, m: &Measurement<f32>| {
            [
                fe.v_alpha, fe.v_beta, fe.i_alpha, fe.i_beta, m.i_rms_a, m.p_w, m.q_var,
            ]
            .map(f32::to_bits)
        };
        let mut rng = Rng(0x2545_f491_4f6c_dd1d);
        let pick = |rng: &mut Rng| {
            let r = rng.next();
            match r % 4 {
                0 => SPECIAL[(r >> 8) as usize % SPECIAL.len()],
                1 => f32::MAX * ((r >> 32) as u16 as f32 / 65_536.0 + 0.5), // sums overflow
                _ => rng.f32(),
            }
        };
        for _ in 0..100_000 {
            let st = FrontEndState {
                v_alpha: pick(&mut rng),
                v_beta: pick(&mut rng),
                i_alpha: pick(&mut rng),
                i_beta: pick(&mut rng),
            };
            let (v, i) = (pick(&mut rng), pick(&mut rng));
            let (mut a, mut b) = (st, st);
            let ma = a.measure(v, i, 314.159_27, 7.8125e-5);
            let mb = before(&mut b, v, i, 314.159_27, 7.8125e-5);
            assert_eq!(bits(&a, &ma), bits(&b, &mb), "{st:?} {v:e} {i:e}");
        }
    }

    /// `LibmSqrt` keeps the `SquareRoot` contract in f32: the correctly rounded root (that of
    /// f64, rounded once more: exact for square roots) of every argument class the front end
    /// passes, random bit patterns of `x ≥ 0` (subnormals included), 0 and +∞.
    #[test]
    fn libm_sqrt_is_correctly_rounded() {
        let mut rng = Rng(0x5851_f42d_4c95_7f2d);
        let xs = [
            0.0f32,
            f32::MIN_POSITIVE,
            1e-45,
            1.0,
            2.0,
            f32::MAX,
            f32::INFINITY,
        ]
        .into_iter()
        .chain((0..200_000).map(|_| f32::from_bits((rng.next() >> 33) as u32)));
        for x in xs {
            let want = libm::sqrt(x as f64) as f32;
            assert_eq!(
                <LibmSqrt as SquareRoot<f32>>::sqrt(x).to_bits(),
                want.to_bits(),
                "{x:e}"
            );
        }
    }

    #[test]
    fn non_finite_samples_do_not_poison_the_state() {
        let mut fe = FrontEndState::<f32>::default();
        let m = fe.measure(f32::NAN, f32::INFINITY, 314.0, 1e-4);
        assert_eq!(m.p_w, 0.0);
        for _ in 0..1000 {
            let m = fe.measure(1e30, -1e30, 314.0, 1e-4);
            assert!(m.p_w.is_finite() && m.q_var.is_finite() && m.i_rms_a.is_finite());
        }
    }
}
