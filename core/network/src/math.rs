//! The transcendental functions of the network's physics, from the `libm` crate (a Rust port
//! of musl's libm) rather than `f64`'s methods, which call each platform's C library: glibc,
//! MinGW's msvcrt and the aarch64 glibc round some results differently in the last bit, and
//! the phasor solution, which evaluates them every step, then differed by up to 4.3e-15
//! relative between the linux64, win64 and aarch64 binaries of one FMU. With these, the same
//! inputs give the same bits on every platform (docs/design.md §6.10); `sqrt` is exact in
//! IEEE 754 everywhere and stays `f64::sqrt`. The controller does the same
//! (`controller::Real`).

use num_complex::Complex64;

/// `sin x`.
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// `cos x`.
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// `sinh x`.
#[inline]
pub fn sinh(x: f64) -> f64 {
    libm::sinh(x)
}

/// `e^x`.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// `e^x − 1`, accurate near 0.
#[inline]
pub fn exp_m1(x: f64) -> f64 {
    libm::expm1(x)
}

/// `√(x² + y²)` without undue overflow.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}

/// `|z|` (what `Complex64::norm` computes, through [`hypot`]).
#[inline]
pub fn abs(z: Complex64) -> f64 {
    hypot(z.re, z.im)
}

/// `r·e^{jθ}` (what `Complex64::from_polar` computes, through [`sin_cos`]).
#[inline]
pub fn polar(r: f64, theta_rad: f64) -> Complex64 {
    let (s, c) = sin_cos(theta_rad);
    Complex64::new(r * c, r * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agree_with_the_c_library_to_an_ulp_or_two() {
        for k in -2000..2000 {
            let x = k as f64 * 0.0137;
            let ulps =
                |a: f64, b: f64| ((a - b).abs() / b.abs().max(f64::MIN_POSITIVE)) / f64::EPSILON;
            assert!(
                ulps(sin(x), x.sin()) <= 2.0 && ulps(cos(x), x.cos()) <= 2.0,
                "{x}"
            );
            assert!(ulps(exp(x * 0.1), (x * 0.1).exp()) <= 2.0, "{x}");
            assert!(
                ulps(sinh(x * 0.1), (x * 0.1).sinh()) <= 2.0 || x == 0.0,
                "{x}"
            );
            assert!(ulps(hypot(x, 1.0 - x), x.hypot(1.0 - x)) <= 1.0, "{x}");
            let z = polar(2.0, x);
            assert!((abs(z) - 2.0).abs() <= 4.0 * f64::EPSILON, "{x}");
        }
        assert_eq!(exp_m1(1e-20), 1e-20);
    }
}
