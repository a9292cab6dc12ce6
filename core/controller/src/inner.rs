//! The DG's inner loops: the double-loop controller of a single-phase voltage-source inverter
//! with an LC filter (the paper's Fig. 4), sampled at the control rate (12.8 kHz in the paper).
//!
//! The paper's law (crate root) sets the voltage reference `v_ref` of each DG; its analysis
//! places that voltage at the DG's output terminals and neglects the fast inner dynamics. A
//! DSP makes it so with two cascaded loops (`docs/design.md` §3.5):
//!
//! ```text
//! e     = v_ref − v_o                                   output-voltage error, V
//! i_ref = kp_v·e + 2·kr_v·x₁ + k_ff_i·i_o               inductor-current reference, A
//!         x₁ = s/(s² + 2·w_r·s + ω²) · e                the resonant term, tuned to ω = ω_i
//! u     = kp_i·(i_ref − i_f) + k_ff_v·v_o               bridge voltage command, V
//! ```
//!
//! * the outer loop is proportional-resonant: its resonance follows the DG's own, varying
//!   frequency `ω_i`, so it tracks `v_ref` with (for `w_r = 0`) zero steady-state error at any
//!   frequency in the band; `w_r > 0` damps the resonance (finite gain `kr_v/w_r` at `ω`);
//! * the inner loop is proportional on the inductor current `i_f`, with feed-forward of the
//!   measured output current `i_o` (the string current, which each DG measures anyway) and of
//!   the output voltage `v_o`;
//! * the DSP's one-sample computation delay: the command computed from the samples at `t_k`
//!   is applied over `[t_{k+1}, t_{k+2})`; the PWM is an average (the bridge voltage is the
//!   command, held over the sample);
//! * the resonator is discretised with the trapezoidal rule, pre-warped so that its
//!   resonance sits exactly at `ω` (`c = tan(ω·T/2)`), like the front end's SOGI.
//!
//! The gains come from the design procedure of crate `design` (`design::inner`), which checks
//! the closed-loop poles; this module only runs them. Like the law it never panics and gives
//! finite outputs for any input.

use crate::frontend::{clean_sample, clean_triple, tan_small};
use crate::real::Real;

/// The double loop's gains. Units in the names.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InnerGains<R> {
    /// Outer (voltage) loop, proportional: A of current reference per V of error.
    pub kp_v_a_per_v: R,
    /// Outer loop, resonant: `2·kr·s/(s² + 2·w_r·s + ω²)`, A per V·s.
    pub kr_v_a_per_vs: R,
    /// Damping of the resonance, rad/s (`0`: an ideal resonator).
    pub w_r_rad_s: R,
    /// Inner (current) loop, proportional: V of bridge command per A of error.
    pub kp_i_v_per_a: R,
    /// Feed-forward of the output current into the current reference, in `[0, 1]`.
    pub k_ff_i: R,
    /// Feed-forward of the output voltage into the bridge command, in `[0, 1]`.
    pub k_ff_v: R,
    /// Bridge voltage limit, V peak (half the DC link of a full bridge): the command is
    /// clamped to `±u_max_v`. `+∞`: no limit.
    pub u_max_v: R,
}

/// Why a double loop could not be made: the named gain is not finite or out of its range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InnerError(pub &'static str);

/// The samples the inner loops take at `t_k`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InnerSamples<R> {
    /// The DG's output (capacitor-branch) voltage `v_o`, V.
    pub v_o_v: R,
    /// The filter inductor current `i_f`, A (from the bridge towards the capacitor).
    pub i_f_a: R,
    /// The output current `i_o`, A: in a cascaded string, the string current.
    pub i_o_a: R,
}

/// The double loop's state: plain data.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InnerState<R> {
    /// The resonator's states, V·s (`x₁`) and V·s (`x₂`, its quadrature).
    pub x1: R,
    pub x2: R,
    /// The command computed at the last sample, V: applied over the present one.
    pub u_next_v: R,
    /// Whether the last command hit `±u_max_v` (the resonator then held its state).
    pub saturated: bool,
}

/// The double loop, discretised for a sample period `dt_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InnerLoop<R> {
    gains: InnerGains<R>,
    dt_s: R,
    /// `1 + 2·w_r·dt/2` and `1 − 2·w_r·dt/2` of the trapezoidal resonator.
    one_plus_2d: R,
    one_minus_2d: R,
    /// `2·kr`.
    two_kr: R,
}

impl<R: Real> InnerGains<R> {
    /// Converts the gains to another precision.
    pub fn convert<S: Real>(&self) -> InnerGains<S> {
        let c = |x: R| S::from_f64(x.to_f64());
        InnerGains {
            kp_v_a_per_v: c(self.kp_v_a_per_v),
            kr_v_a_per_vs: c(self.kr_v_a_per_vs),
            w_r_rad_s: c(self.w_r_rad_s),
            kp_i_v_per_a: c(self.kp_i_v_per_a),
            k_ff_i: c(self.k_ff_i),
            k_ff_v: c(self.k_ff_v),
            u_max_v: c(self.u_max_v),
        }
    }

    /// Range checks (not stability: that is the design procedure's job). Gains are finite and
    /// `≥ 0`, `kp_i > 0`, feed-forwards in `[0, 1]`, `u_max_v > 0` (may be `+∞`).
    pub fn validate(&self) -> Result<(), InnerError> {
        let g = self;
        let nonneg = |x: R, name: &'static str| {
            if x.is_finite() && x >= R::ZERO {
                Ok(())
            } else {
                Err(InnerError(name))
            }
        };
        nonneg(g.kp_v_a_per_v, "kp_v_a_per_v")?;
        nonneg(g.kr_v_a_per_vs, "kr_v_a_per_vs")?;
        nonneg(g.w_r_rad_s, "w_r_rad_s")?;
        nonneg(g.kp_i_v_per_a, "kp_i_v_per_a")?;
        if g.kp_i_v_per_a == R::ZERO {
            return Err(InnerError("kp_i_v_per_a"));
        }
        for (x, name) in [(g.k_ff_i, "k_ff_i"), (g.k_ff_v, "k_ff_v")] {
            nonneg(x, name)?;
            if x > R::ONE {
                return Err(InnerError(name));
            }
        }
        // +∞ is allowed (no limit); NaN, 0 and negatives are not.
        let positive = g.u_max_v > R::ZERO; // false for NaN
        if !positive {
            return Err(InnerError("u_max_v"));
        }
        Ok(())
    }
}

impl<R: Real> InnerLoop<R> {
    /// The double loop for a sample period `dt_s` (s).
    pub fn new(gains: InnerGains<R>, dt_s: R) -> Result<Self, InnerError> {
        gains.validate()?;
        if !(dt_s.is_finite() && dt_s > R::ZERO) {
            return Err(InnerError("dt_s"));
        }
        let d = gains.w_r_rad_s * dt_s; // 2·(w_r·dt/2)
        let two_kr = gains.kr_v_a_per_vs + gains.kr_v_a_per_vs;
        // Finite gains whose products overflow (f32): named as the gain that does.
        if !d.is_finite() {
            return Err(InnerError("w_r_rad_s"));
        }
        if !two_kr.is_finite() {
            return Err(InnerError("kr_v_a_per_vs"));
        }
        Ok(InnerLoop {
            gains,
            dt_s,
            one_plus_2d: R::ONE + d,
            one_minus_2d: R::ONE - d,
            two_kr,
        })
    }

    pub fn gains(&self) -> &InnerGains<R> {
        &self.gains
    }

    pub fn dt_s(&self) -> R {
        self.dt_s
    }

    /// One sample at `t_k`: the reference `v_ref_v` (V) at the DG's angular frequency
    /// `omega_rad_s` and the samples `s`. Returns the bridge voltage to apply over
    /// `[t_k, t_{k+1})`, which is the command computed at `t_{k−1}` (the one-sample
    /// computation delay); the new command is kept in the state.
    #[inline]
    pub fn step(
        &self,
        st: &mut InnerState<R>,
        v_ref_v: R,
        omega_rad_s: R,
        s: &InnerSamples<R>,
    ) -> R {
        let clean = clean_sample::<R>;
        let cleaned = InnerSamples {
            v_o_v: clean(s.v_o_v),
            i_f_a: s.i_f_a,
            i_o_a: clean(s.i_o_a),
        };
        self.step_cleaned(st, v_ref_v, omega_rad_s, &cleaned)
    }

    /// [`step`](Self::step) with `v_o` and `i_o` that are [`clean_sample`]'s already (the DG
    /// unit's step cleans the two samples the front end and the double loop share once);
    /// `i_f`, the reference and the frequency are cleaned here.
    #[inline(always)]
    pub(crate) fn step_cleaned(
        &self,
        st: &mut InnerState<R>,
        v_ref_v: R,
        omega_rad_s: R,
        s: &InnerSamples<R>,
    ) -> R {
        let g = &self.gains;
        let (v_ref, i_f, omega) = clean_triple(v_ref_v, s.i_f_a, omega_rad_s);
        let (v_o, i_o) = (s.v_o_v, s.i_o_a);
        // A state restored from outside might hold anything: never apply it unchecked.
        let u_now = if st.u_next_v.abs() <= g.u_max_v {
            st.u_next_v
        } else if st.u_next_v.is_finite() {
            st.u_next_v.clamp_to(-g.u_max_v, g.u_max_v)
        } else {
            R::ZERO
        };

        // The resonator, trapezoidal and pre-warped, input held over the sample.
        let e = v_ref - v_o;
        let c = tan_small(R::from_f64(0.5) * omega * self.dt_s);
        let inv_det = R::ONE / (self.one_plus_2d + c * c);
        let (x1, x2) = (st.x1, st.x2);
        let r1 = self.one_minus_2d * x1 - c * x2 + self.dt_s * e;
        let r2 = c * x1 + x2;
        let x1n = (r1 - c * r2) * inv_det;
        let x2n = (c * r1 + self.one_plus_2d * r2) * inv_det;

        let i_ref = g.kp_v_a_per_v * e + self.two_kr * x1n + g.k_ff_i * i_o;
        let u = g.kp_i_v_per_a * (i_ref - i_f) + g.k_ff_v * v_o;
        // The common case in one comparison: the command within `±u_max` and the new
        // resonator state finite (`sum − sum` is +0 for a finite sum and NaN otherwise, and
        // `|u| + 0 = |u|`), where the plain form tested `|u| ≤ u_max` and then the stored
        // state's sum (the same sum, `x1n + x2n`). Otherwise the plain form: the same values
        // for every input ([`settle_rare`](Self::settle_rare)).
        let sum = x1n + x2n;
        #[allow(clippy::eq_op)] // sum − sum is the point
        let bound = u.abs() + (sum - sum);
        if bound <= g.u_max_v {
            st.x1 = x1n;
            st.x2 = x2n;
            st.saturated = false;
            st.u_next_v = u;
        } else {
            Self::settle_rare(st, g.u_max_v, u, x1n, x2n);
        }
        u_now
    }

    /// The end of [`step_cleaned`](Self::step_cleaned) when the command is beyond `±u_max`
    /// or not finite, or the new resonator state is not finite: the flag, the conditional
    /// integration, the clamp and the state's reset as the plain form does them.
    #[cold]
    #[inline(always)]
    fn settle_rare(st: &mut InnerState<R>, u_max: R, u: R, x1n: R, x2n: R) {
        let within = u.abs() <= u_max; // false for NaN
        let u = if within {
            st.x1 = x1n;
            st.x2 = x2n;
            st.saturated = false;
            u
        } else {
            // Conditional integration: the resonator holds while the bridge is at its limit.
            st.saturated = true;
            if u.is_finite() {
                u.clamp_to(-u_max, u_max)
            } else {
                R::ZERO
            }
        };
        if !(st.x1 + st.x2).is_finite() {
            st.x1 = R::ZERO;
            st.x2 = R::ZERO;
        }
        st.u_next_v = u;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains() -> InnerGains<f64> {
        InnerGains {
            kp_v_a_per_v: 0.05,
            kr_v_a_per_vs: 20.0,
            w_r_rad_s: 0.0,
            kp_i_v_per_a: 6.0,
            k_ff_i: 1.0,
            k_ff_v: 1.0,
            u_max_v: f64::INFINITY,
        }
    }

    /// The step as it was written before the joint test of the command's bound and the new
    /// state's finiteness (`settle_rare`): the reference for
    /// `the_joint_end_test_is_the_plain_form`.
    fn plain_step(
        lp: &InnerLoop<f32>,
        st: &mut InnerState<f32>,
        v_ref_v: f32,
        omega_rad_s: f32,
        s: &InnerSamples<f32>,
    ) -> f32 {
        let g = &lp.gains;
        let (v_ref, i_f, omega) = (
            clean_sample(v_ref_v),
            clean_sample(s.i_f_a),
            clean_sample(omega_rad_s),
        );
        let (v_o, i_o) = (clean_sample(s.v_o_v), clean_sample(s.i_o_a));
        let u_now = if st.u_next_v.abs() <= g.u_max_v {
            st.u_next_v
        } else if st.u_next_v.is_finite() {
            st.u_next_v.clamp_to(-g.u_max_v, g.u_max_v)
        } else {
            0.0
        };
        let e = v_ref - v_o;
        let c = tan_small(0.5 * omega * lp.dt_s);
        let inv_det = 1.0 / (lp.one_plus_2d + c * c);
        let (x1, x2) = (st.x1, st.x2);
        let r1 = lp.one_minus_2d * x1 - c * x2 + lp.dt_s * e;
        let r2 = c * x1 + x2;
        let x1n = (r1 - c * r2) * inv_det;
        let x2n = (c * r1 + lp.one_plus_2d * r2) * inv_det;
        let i_ref = g.kp_v_a_per_v * e + lp.two_kr * x1n + g.k_ff_i * i_o;
        let u = g.kp_i_v_per_a * (i_ref - i_f) + g.k_ff_v * v_o;
        let u = if u.abs() <= g.u_max_v {
            st.x1 = x1n;
            st.x2 = x2n;
            st.saturated = false;
            u
        } else {
            st.saturated = true;
            if u.is_finite() {
                u.clamp_to(-g.u_max_v, g.u_max_v)
            } else {
                0.0
            }
        };
        if !(st.x1 + st.x2).is_finite() {
            st.x1 = 0.0;
            st.x2 = 0.0;
        }
        st.u_next_v = u;
        u_now
    }

    /// Every command and state bit of `step` equals the plain form's, with and without a
    /// bridge limit, for samples and states that are mostly sinusoid-sized and now and then
    /// beyond the limit, overflowing, non-finite or random bit patterns.
    #[test]
    fn the_joint_end_test_is_the_plain_form() {
        let mut r: u64 = 0x2545_f491_4f6c_dd1d;
        let mut next = || {
            r ^= r >> 12;
            r ^= r << 25;
            r ^= r >> 27;
            r.wrapping_mul(0x2545_f491_4f6c_dd1d)
        };
        let mut value = |scale: f32| {
            let x = next();
            match x % 16 {
                0 => [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -0.0][(x >> 8) as usize % 4],
                1 => [3e38, -2e38, 1.5e19, f32::MAX][(x >> 8) as usize % 4],
                2 => f32::from_bits((x >> 32) as u32),
                _ => scale * ((x >> 40) as f32 / (1u64 << 24) as f32 - 0.5),
            }
        };
        for u_max in [f32::INFINITY, 300.0] {
            let mut g = gains().convert::<f32>();
            g.u_max_v = u_max;
            g.kr_v_a_per_vs = 1e30; // big enough for finite samples to overflow the states
            let lp = InnerLoop::new(g, 1.0 / 12_800.0).unwrap();
            let (mut a, mut b) = (InnerState::default(), InnerState::default());
            for k in 0..200_000 {
                if k % 97 == 0 {
                    // A state from outside: anything.
                    a.x1 = value(1e3);
                    a.x2 = value(1e3);
                    a.u_next_v = value(1e3);
                    b = a;
                }
                let (v_ref, w) = (value(600.0), value(700.0));
                let s = InnerSamples {
                    v_o_v: value(600.0),
                    i_f_a: value(80.0),
                    i_o_a: value(80.0),
                };
                let ua = lp.step(&mut a, v_ref, w, &s);
                let ub = plain_step(&lp, &mut b, v_ref, w, &s);
                let bits = |u: f32, st: &InnerState<f32>| {
                    (
                        u.to_bits(),
                        st.x1.to_bits(),
                        st.x2.to_bits(),
                        st.u_next_v.to_bits(),
                    )
                };
                assert_eq!(bits(ua, &a), bits(ub, &b), "u_max {u_max}, sample {k}");
                assert_eq!(a.saturated, b.saturated, "u_max {u_max}, sample {k}");
            }
        }
    }

    #[test]
    fn the_command_is_applied_one_sample_late() {
        let lp = InnerLoop::new(gains(), 1.0 / 12_800.0).unwrap();
        let mut st = InnerState::default();
        let s = InnerSamples {
            v_o_v: 0.0,
            i_f_a: 0.0,
            i_o_a: 0.0,
        };
        let u0 = lp.step(&mut st, 10.0, 314.0, &s);
        assert_eq!(u0, 0.0);
        let first = st.u_next_v;
        assert!(first > 0.0);
        let u1 = lp.step(&mut st, 10.0, 314.0, &s);
        assert_eq!(u1, first);
    }

    #[test]
    fn the_resonator_resonates_at_the_tuned_frequency() {
        // Driven by a sinusoid at its tuned frequency, an ideal resonator's output grows
        // linearly (infinite gain); one tuned 10 % off stays bounded.
        let dt = 1.0 / 12_800.0;
        let w = core::f64::consts::TAU * 50.0;
        let lp = InnerLoop::new(gains(), dt).unwrap();
        let run = |w_tune: f64| {
            let mut st = InnerState::default();
            let mut peak: f64 = 0.0;
            for k in 0..12_800 {
                let e = libm::sin(w * k as f64 * dt);
                // v_o = −e, v_ref = 0: the error is e.
                let s = InnerSamples {
                    v_o_v: -e,
                    i_f_a: 0.0,
                    i_o_a: 0.0,
                };
                lp.step(&mut st, 0.0, w_tune, &s);
                if k >= 6_400 {
                    peak = peak.max(st.x1.abs());
                }
            }
            peak
        };
        let tuned = run(w);
        let off = run(1.1 * w);
        // Continuous: x1 ≈ t/2 · sin at resonance, so ≈ 0.5 after 1 s.
        assert!(tuned > 0.4 && tuned < 0.6, "tuned peak {tuned}");
        assert!(off < 0.05, "detuned peak {off}");
    }

    #[test]
    fn bad_gains_are_refused() {
        let mut g = gains();
        g.kp_i_v_per_a = 0.0;
        assert_eq!(InnerLoop::new(g, 1e-4), Err(InnerError("kp_i_v_per_a")));
        let mut g = gains();
        g.k_ff_v = 1.5;
        assert_eq!(InnerLoop::new(g, 1e-4), Err(InnerError("k_ff_v")));
        let mut g = gains();
        g.u_max_v = f64::NAN;
        assert_eq!(InnerLoop::new(g, 1e-4), Err(InnerError("u_max_v")));
        assert_eq!(InnerLoop::new(gains(), 0.0), Err(InnerError("dt_s")));
        // Finite but overflowing in f32: 2·kr, and w_r·dt.
        let mut g = gains().convert::<f32>();
        g.kr_v_a_per_vs = 3e38;
        assert_eq!(InnerLoop::new(g, 1e-4), Err(InnerError("kr_v_a_per_vs")));
        let mut g = gains().convert::<f32>();
        g.w_r_rad_s = 3e38;
        assert_eq!(InnerLoop::new(g, 10.0), Err(InnerError("w_r_rad_s")));
    }

    #[test]
    fn non_finite_samples_and_saturation_stay_finite() {
        let mut g = gains().convert::<f32>();
        g.u_max_v = 200.0;
        let lp = InnerLoop::new(g, 1.0 / 12_800.0).unwrap();
        let mut st = InnerState::default();
        for k in 0..10_000 {
            let x = if k % 3 == 0 { f32::NAN } else { 1e30 };
            let u = lp.step(
                &mut st,
                x,
                f32::INFINITY,
                &InnerSamples {
                    v_o_v: -x,
                    i_f_a: x,
                    i_o_a: -x,
                },
            );
            assert!(u.is_finite() && u.abs() <= 200.0, "u = {u}");
            assert!(st.x1.is_finite() && st.x2.is_finite());
        }
    }
}
