//! The floating-point abstraction the control law is generic over.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// A floating-point type the law can run in: `f32` (the microcontroller's single-precision
/// FPU) or `f64` (simulation). Only what the law needs, with `libm` behind the
/// transcendental functions so that results do not depend on the platform's C library.
pub trait Real:
    Copy
    + Default
    + Debug
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
{
    const ZERO: Self;
    const ONE: Self;
    const TWO_PI: Self;
    const SQRT_2: Self;

    /// Converts from `f64`, rounding to nearest.
    fn from_f64(x: f64) -> Self;
    fn to_f64(self) -> f64;
    fn is_finite(self) -> bool;
    fn abs(self) -> Self;
    fn floor(self) -> Self;
    fn sqrt(self) -> Self;
    /// `e^x − 1`, accurate for small `x` (used for the exact filter discretisation).
    fn exp_m1(self) -> Self;
    /// `(sin 2πx, cos 2πx)` for `x` in turns. `f32` uses a polynomial on an octant (no libm
    /// call, absolute error below 3e-7, a few dozen instructions); `f64` uses libm.
    fn sin_cos_turns(self) -> (Self, Self);
    /// [`sin_cos_turns`](Self::sin_cos_turns) for `x` in `[0, 1]` (the law's phase after a
    /// step) without the range reduction: the same values there for `f32`, within 4e-16 for
    /// `f64` (an octant polynomial instead of libm's `sincos`); for other `x` the result is
    /// finite (for finite `x`) but not accurate.
    #[inline]
    fn sin_cos_turns_reduced(self) -> (Self, Self) {
        self.sin_cos_turns()
    }
    /// `self` with the sign bit of `x` (IEEE 754 copySign: bit operations, no comparison).
    fn copysign(self, x: Self) -> Self;
    /// The angle of the point `(x, self)` in rad, in `[−π, π]` (libm; used only by the optional
    /// phase-rate term).
    fn atan2(self, x: Self) -> Self;

    /// `self` for a finite `self` (+0 for −0), NaN for ±Inf and NaN: `x + (x − x)`, as `x − x`
    /// is 0 for every finite `x` and NaN otherwise. One comparison of it with a finite bound
    /// tests the bound and finiteness together (the law's current, docs/design.md §9).
    #[inline]
    #[allow(clippy::eq_op)] // x − x is the point
    fn finite_or_nan(self) -> Self {
        self + (self - self)
    }

    /// The larger of two numbers; `other` when `self` is NaN.
    #[inline]
    fn max(self, other: Self) -> Self {
        if self > other {
            self
        } else {
            other
        }
    }

    /// The smaller of two numbers; `other` when `self` is NaN.
    #[inline]
    fn min(self, other: Self) -> Self {
        if self < other {
            self
        } else {
            other
        }
    }

    /// `self` limited to `[lo, hi]` (`lo` for NaN); needs `lo <= hi`.
    #[inline]
    fn clamp_to(self, lo: Self, hi: Self) -> Self {
        if self > hi {
            hi
        } else if self >= lo {
            self
        } else {
            lo
        }
    }
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const TWO_PI: Self = core::f64::consts::TAU;
    const SQRT_2: Self = core::f64::consts::SQRT_2;

    #[inline]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline]
    fn abs(self) -> Self {
        libm::fabs(self)
    }
    #[inline]
    fn floor(self) -> Self {
        libm::floor(self)
    }
    #[inline]
    fn sqrt(self) -> Self {
        libm::sqrt(self)
    }
    #[inline]
    fn exp_m1(self) -> Self {
        libm::expm1(self)
    }
    #[inline]
    fn sin_cos_turns(self) -> (Self, Self) {
        // Reduce first so that large arguments keep their accuracy.
        let r = self - libm::round(self);
        libm::sincos(Self::TWO_PI * r)
    }
    #[inline]
    fn sin_cos_turns_reduced(self) -> (Self, Self) {
        sin_cos_octant_f64(self)
    }
    #[inline]
    fn copysign(self, x: Self) -> Self {
        const SIGN: u64 = 1 << 63;
        f64::from_bits((self.to_bits() & !SIGN) | (x.to_bits() & SIGN))
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        libm::atan2(self, x)
    }
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const TWO_PI: Self = core::f32::consts::TAU;
    const SQRT_2: Self = core::f32::consts::SQRT_2;

    #[inline]
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline]
    #[allow(clippy::eq_op)] // x − x is the point: 0 for finite x, NaN otherwise
    fn is_finite(self) -> bool {
        // x − x is +0 for every finite x and NaN for ±Inf and NaN: one subtraction and one
        // compare on the FPU, where `f32::is_finite` moves the bits to an integer register.
        self - self == 0.0
    }
    #[inline]
    fn abs(self) -> Self {
        libm::fabsf(self)
    }
    #[inline]
    fn floor(self) -> Self {
        floor_f32(self)
    }
    #[inline]
    fn sqrt(self) -> Self {
        libm::sqrtf(self)
    }
    #[inline]
    fn exp_m1(self) -> Self {
        libm::expm1f(self)
    }
    #[inline]
    fn sin_cos_turns(self) -> (Self, Self) {
        if (0.0..1.0).contains(&self) {
            sin_cos_octant_f32(self)
        } else {
            sin_cos_turns_f32(self)
        }
    }
    #[inline]
    fn sin_cos_turns_reduced(self) -> (Self, Self) {
        sin_cos_octant_f32(self)
    }
    #[inline]
    fn copysign(self, x: Self) -> Self {
        const SIGN: u32 = 1 << 31;
        f32::from_bits((self.to_bits() & !SIGN) | (x.to_bits() & SIGN))
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        libm::atan2f(self, x)
    }
}

/// `floor` by a float→int conversion (one `VCVT` on the Cortex-M4F, whose FPU has no
/// rounding instruction; `libm::floorf` is a software routine there). Exact: values of at least
/// 2^23 in magnitude are integers already and are returned as they are.
#[inline]
fn floor_f32(x: f32) -> f32 {
    // NaN, ±Inf and |x| ≥ 2^23 (integers already) pass through.
    if x.is_nan() || x.abs() >= 8_388_608.0 {
        return x;
    }
    let t = x as i32 as f32;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

/// `(sin 2πx, cos 2πx)` in single precision without a libm call, for any `x`: reduced to
/// `r = x − round(x) ∈ [−1/2, 1/2]`, then [`sin_cos_octant_f32`].
fn sin_cos_turns_f32(x: f32) -> (f32, f32) {
    if !x.is_finite() {
        return (f32::NAN, f32::NAN);
    }
    // x − floor(x) in [0, 1]: exact for |x| < 2^23 (x is an integer beyond).
    sin_cos_octant_f32(x - floor_f32(x))
}

/// `(sin 2πx, cos 2πx)` for `x ∈ [−1/8, 9/8)`: split `x` into a quadrant `q` and
/// `y ∈ [−1/8, 1/8]` turns, evaluate minimax polynomials of `sin` (degree 7) and `cos`
/// (degree 8) in `a = 2πy ∈ [−π/4, π/4]` (the classic single-precision coefficients of
/// Cephes' `sinf`/`cosf`, truncation error below 1e-8 there), then rotate by `q·π/2`. Finite
/// but inaccurate for finite `x` outside that range.
#[inline]
fn sin_cos_octant_f32(x: f32) -> (f32, f32) {
    // For x ≥ −1/8, 4x + 1/2 ≥ 0 and the float→int conversion (one VCVT on the Cortex-M4F,
    // whose FPU has no rounding instruction) truncates, i.e. rounds 4x to the nearest
    // quadrant q. (It saturates for huge x and gives 0 for NaN: never undefined.)
    let q = (4.0 * x + 0.5) as i32;
    let y = x - 0.25 * q as f32;
    let a = core::f32::consts::TAU * y;
    let a2 = a * a;
    let s = a + a * a2 * (-1.666_665_5e-1 + a2 * (8.332_161e-3 + a2 * (-1.951_529_6e-4)));
    let c =
        1.0 - 0.5 * a2 + a2 * a2 * (4.166_664_6e-2 + a2 * (-1.388_731_6e-3 + a2 * 2.443_315_7e-5));
    // Rotate by the quadrant: sin(a + qπ/2), cos(a + qπ/2).
    match q & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// `(sin 2πx, cos 2πx)` in double precision for `x ∈ [−1/8, 9/8)` (the law's phase after its
/// reduction to `[0, 1)`), the f64 twin of [`sin_cos_octant_f32`]: the quadrant `q` and
/// `y = x − q/4 ∈ [−1/8, 1/8]` are exact, `a = 2πy ∈ [−π/4, π/4]`, and the polynomials are
/// those of fdlibm's kernels (`sin`: odd, degree 13; `cos`: even, degree 14, with its
/// `1 − a²/2` split for accuracy near `|a| = π/4`); error within a few units in the last place
/// of libm's `sincos`, without its general argument reduction (`rem_pio2`) and `round`.
/// Finite but inaccurate for finite `x` outside that range.
#[inline]
fn sin_cos_octant_f64(x: f64) -> (f64, f64) {
    const S: [f64; 6] = [
        -0.16666666666666632,
        0.00833333333332249,
        -0.0001984126982985795,
        2.7557313707070068e-06,
        -2.5050760253406863e-08,
        1.58969099521155e-10,
    ];
    const C: [f64; 6] = [
        0.0416666666666666,
        -0.001388888888887411,
        2.480158728947673e-05,
        -2.7557314351390663e-07,
        2.087572321298175e-09,
        -1.1359647557788195e-11,
    ];
    // As in the f32 twin: for x ≥ −1/8 the conversion truncates 4x + 1/2, i.e. rounds 4x to
    // the nearest quadrant (saturating for huge x, 0 for NaN: never undefined).
    let q = (4.0 * x + 0.5) as i64;
    let y = x - 0.25 * q as f64;
    let a = core::f64::consts::TAU * y;
    let z = a * a;
    let w = z * z;
    let rs = S[1] + z * (S[2] + z * S[3]) + z * w * (S[4] + z * S[5]);
    let s = a + a * z * (S[0] + z * rs);
    let rc = z * (C[0] + z * (C[1] + z * C[2])) + w * w * (C[3] + z * (C[4] + z * C[5]));
    let hz = 0.5 * z;
    let one_minus_hz = 1.0 - hz;
    let c = one_minus_hz + (((1.0 - one_minus_hz) - hz) + z * rc);
    match q & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    #[test]
    fn f32_sine_matches_f64_libm() {
        let mut worst = 0.0f64;
        let n = 200_000;
        for k in 0..=n {
            let x = -3.0 + 6.0 * (k as f64) / (n as f64);
            let (s, c) = (x as f32).sin_cos_turns();
            let xr = (x as f32) as f64;
            let (se, ce) = libm::sincos(core::f64::consts::TAU * (xr - libm::round(xr)));
            worst = worst.max((s as f64 - se).abs()).max((c as f64 - ce).abs());
        }
        std::eprintln!("f32 sin/cos: worst absolute error {worst:e}");
        assert!(worst < 3e-7, "worst error {worst}");
    }

    /// `finite_or_nan`: the value for finite inputs (+0 for −0), NaN for ±Inf and NaN.
    #[test]
    fn finite_or_nan_keeps_finite_values_only() {
        for x in [0.0, 1.5, -2.0, 1e300, -f64::MAX, f64::MIN_POSITIVE] {
            assert_eq!(x.finite_or_nan(), x);
        }
        for x in [0.0, 1.5, -2.0, 3e38, -f32::MAX, f32::MIN_POSITIVE] {
            assert_eq!(x.finite_or_nan(), x);
        }
        assert_eq!((-0.0f64).finite_or_nan().to_bits(), 0);
        assert_eq!((-0.0f32).finite_or_nan().to_bits(), 0);
        for x in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            assert!(x.finite_or_nan().is_nan());
            assert!((x as f32).finite_or_nan().is_nan());
        }
    }

    /// `copysign` is IEEE 754's copySign: the magnitude of `self`, the sign bit of `x` (also of
    /// ±0, ±Inf and NaN), in both precisions.
    #[test]
    fn copysign_takes_the_sign_bit_only() {
        for x in [
            2.0,
            -2.0,
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e300,
            -1e-300,
        ] {
            let want = if x.is_sign_negative() { -1e12 } else { 1e12 };
            assert_eq!(1e12f64.copysign(x).to_bits(), f64::to_bits(want), "{x}");
            assert_eq!(
                Real::copysign(-1e12f64, x).to_bits(),
                f64::to_bits(want),
                "{x}"
            );
            let (x32, w32) = (x as f32, want as f32);
            assert_eq!(Real::copysign(1e12f32, x32).to_bits(), w32.to_bits(), "{x}");
            assert_eq!(
                Real::copysign(-1e12f32, x32).to_bits(),
                w32.to_bits(),
                "{x}"
            );
        }
        let neg_nan = f32::from_bits(f32::NAN.to_bits() | 1 << 31);
        assert_eq!(Real::copysign(3.0f32, neg_nan), -3.0);
        assert_eq!(Real::copysign(3.0f32, f32::NAN.abs()), 3.0);
    }

    #[test]
    fn f32_sine_exact_points_and_non_finite() {
        assert_eq!(0.0f32.sin_cos_turns(), (0.0, 1.0));
        let (s, c) = 0.25f32.sin_cos_turns();
        assert_eq!((s, c.abs() < 1e-7), (1.0, true));
        let (s, c) = f32::NAN.sin_cos_turns();
        assert!(s.is_nan() && c.is_nan());
    }

    #[test]
    fn f64_sine_reduces_large_arguments() {
        let (s, c) = (1.0e6f64 + 0.125).sin_cos_turns();
        let h = core::f64::consts::FRAC_1_SQRT_2;
        assert!((s - h).abs() < 1e-9 && (c - h).abs() < 1e-9);
    }

    #[test]
    fn fast_floor_equals_libm() {
        for &x in &[
            0.0f32,
            -0.0,
            0.5,
            -0.5,
            0.999_999_9,
            -1.0,
            -1.000_001,
            3.0,
            -3.5,
            8_388_607.5,
            1e9,
            -1e9,
            123.456,
            -0.25,
        ] {
            // Equal as numbers (floor(-0) may come out as +0, which changes nothing here).
            assert_eq!(floor_f32(x), libm::floorf(x), "{x}");
        }
        let mut x = -70.0f32;
        while x < 70.0 {
            assert_eq!(floor_f32(x), libm::floorf(x), "{x}");
            x += 0.013;
        }
        assert!(floor_f32(f32::NAN).is_nan());
        assert_eq!(floor_f32(f32::INFINITY), f32::INFINITY);
    }

    #[test]
    fn clamp_and_nan() {
        assert_eq!(f64::NAN.clamp_to(1.0, 2.0), 1.0);
        assert_eq!(5.0f64.clamp_to(1.0, 2.0), 2.0);
        assert_eq!(f64::NAN.max(3.0), 3.0);
    }

    #[test]
    fn f64_reduced_sine_matches_libm() {
        // The law's phase range [0, 1) plus a margin, densely, and the quadrant boundaries.
        let mut worst = 0.0f64;
        let n = 400_000;
        let probe = |x: f64, worst: &mut f64| {
            let (s, c) = x.sin_cos_turns_reduced();
            let (se, ce) = libm::sincos(core::f64::consts::TAU * (x - libm::round(x)));
            *worst = worst.max((s - se).abs()).max((c - ce).abs());
        };
        for k in 0..n {
            probe(-0.125 + 1.25 * (k as f64) / (n as f64), &mut worst);
        }
        for q in 0..=4 {
            let b = 0.25 * q as f64 - 0.125;
            for d in [-1e-12, -f64::EPSILON, 0.0, f64::EPSILON, 1e-12] {
                probe(b + d, &mut worst);
            }
        }
        std::eprintln!("f64 reduced sin/cos: worst absolute error vs libm {worst:e}");
        assert!(worst < 1e-15, "worst error {worst}");
        assert_eq!(0.0f64.sin_cos_turns_reduced(), (0.0, 1.0));
        let (s, c) = f64::NAN.sin_cos_turns_reduced();
        assert!(s.is_nan() && c.is_nan());
    }
}
