//! Line-drop compensation, an option beyond the paper (`docs/design.md` §3.6).
//!
//! The paper's dispatch assumes `Σ V_i = V_PCC` (eq. 15), which neglects the drop on the lines
//! between the DGs and the load. Each DG knows its own line (`R_line`, `L_line`) and measures
//! the string current, so it can add that line's drop to its own voltage reference without
//! communication: `v_ref + R_line·i + L_line·di/dt`. Then the DGs' terminal voltages minus
//! their lines' drops add up to the paper's `V_PCC` at the load.

use crate::frontend::FrontEndState;
use crate::law::Measurement;
use crate::real::Real;

/// One DG's line as its compensation sees it: zero is off.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LineDrop<R> {
    /// Line resistance, Ω.
    pub r_ohm: R,
    /// Line inductance, H.
    pub l_h: R,
}

impl<R: Real> LineDrop<R> {
    /// No compensation.
    pub fn off() -> Self {
        LineDrop {
            r_ohm: R::ZERO,
            l_h: R::ZERO,
        }
    }

    pub fn is_on(&self) -> bool {
        self.r_ohm != R::ZERO || self.l_h != R::ZERO
    }

    /// Range check: both finite and `≥ 0`.
    pub fn validate(&self) -> Result<(), &'static str> {
        for (x, name) in [(self.r_ohm, "r_line_ohm"), (self.l_h, "l_line_h")] {
            if !(x.is_finite() && x >= R::ZERO) {
                return Err(name);
            }
        }
        Ok(())
    }

    /// The drop to add to an instantaneous reference (EMT fidelity, firmware), V: from the
    /// front end's current SOGI after its last sample, `i_α ≈ i` and its 90°-lagging copy
    /// `i_β`, so that `di/dt ≈ −ω·i_β` at the DG's frequency `omega_rad_s` (no numerical
    /// derivative of a sampled, noisy current).
    #[inline]
    pub fn instantaneous(&self, fe: &FrontEndState<R>, omega_rad_s: R) -> R {
        self.r_ohm * fe.i_alpha - omega_rad_s * self.l_h * fe.i_beta
    }

    /// The compensated reference phasor (phasor fidelity), as `(|V|, ∠V)` in V RMS and rad:
    /// `V∠θ + (R + jωL)·I`. The measured current lags the voltage the DG made by the angle of
    /// its own power, `ψ = atan2(Q, P)`; that voltage led the reference by `lead_rad`, the
    /// angle this compensation added to the previous command (`∠V − θ` of the last result; 0
    /// at the start), as the DG's voltage loop makes the command its output. So the current is
    /// at `θ + lead − ψ`.
    pub fn phasor(
        &self,
        v_rms: R,
        theta_rad: R,
        m: &Measurement<R>,
        omega_rad_s: R,
        lead_rad: R,
    ) -> (R, R) {
        let i = m.i_rms_a;
        if !(self.is_on() && i.is_finite() && i > R::ZERO) {
            return (v_rms, theta_rad);
        }
        let psi = m.q_var.atan2(m.p_w);
        let psi = if psi.is_finite() { psi } else { R::ZERO };
        let lead = if lead_rad.is_finite() {
            lead_rad
        } else {
            R::ZERO
        };
        let (s_t, c_t) = (theta_rad / R::TWO_PI).sin_cos_turns();
        let (s_i, c_i) = ((theta_rad + lead - psi) / R::TWO_PI).sin_cos_turns();
        // (R + jX)·I·(c_i + j s_i)
        let x = omega_rad_s * self.l_h;
        let re = v_rms * c_t + i * (self.r_ohm * c_i - x * s_i);
        let im = v_rms * s_t + i * (self.r_ohm * s_i + x * c_i);
        let v = (re * re + im * im).sqrt();
        let th = im.atan2(re);
        if v.is_finite() && th.is_finite() {
            (v, th)
        } else {
            (v_rms, theta_rad)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phasor_adds_the_lines_drop() {
        // A DG at 60 V ∠0.3 rad delivering P = 600 W, Q = 200 var at I = 10.54 A: its current
        // lags by ψ = atan2(200, 600); a 1.5 mH line at 50 Hz drops j0.471·I.
        let ld = LineDrop {
            r_ohm: 0.1,
            l_h: 1.5e-3,
        };
        let (p, q, i) = (600.0, 200.0, (600.0f64.hypot(200.0)) / 60.0);
        let m = Measurement {
            i_rms_a: i,
            p_w: p,
            q_var: q,
        };
        let w = core::f64::consts::TAU * 50.0;
        let (v, th) = ld.phasor(60.0, 0.3, &m, w, 0.0);
        let psi = libm::atan2(q, p);
        let (re, im) = (
            60.0 * libm::cos(0.3)
                + i * (0.1 * libm::cos(0.3 - psi) - w * 1.5e-3 * libm::sin(0.3 - psi)),
            60.0 * libm::sin(0.3)
                + i * (0.1 * libm::sin(0.3 - psi) + w * 1.5e-3 * libm::cos(0.3 - psi)),
        );
        assert!((v - libm::hypot(re, im)).abs() < 1e-12);
        assert!((th - libm::atan2(im, re)).abs() < 1e-12);
        assert!(v > 60.0, "an inductive load's drop adds to the amplitude");
        // Off, or no current: unchanged.
        assert_eq!(LineDrop::off().phasor(60.0, 0.3, &m, w, 0.0).0, 60.0);
        let none = Measurement::default();
        assert_eq!(ld.phasor(60.0, 0.3, &none, w, 0.0), (60.0, 0.3));
        // A lead of the previous command turns the current with it.
        let (v2, th2) = ld.phasor(60.0, 0.3, &m, w, 0.05);
        let (v3, th3) = ld.phasor(60.0, 0.35, &m, w, 0.0);
        assert!((v2 - v3).abs() > 1e-6 || (th2 - th3).abs() > 1e-6);
    }

    #[test]
    fn instantaneous_drop_of_a_sinusoid() {
        // i = √2·10·sin(ωt): the SOGI's i_α → i and i_β → −√2·10·cos(ωt), so the drop is
        // R·i + L·di/dt.
        let w = core::f64::consts::TAU * 50.0;
        let dt = 1.0 / 12_800.0;
        let ld = LineDrop {
            r_ohm: 0.2,
            l_h: 1.2e-3,
        };
        let mut fe = FrontEndState::<f64>::default();
        let mut worst: f64 = 0.0;
        for k in 0..6_400 {
            let t = k as f64 * dt;
            let i = core::f64::consts::SQRT_2 * 10.0 * libm::sin(w * t);
            fe.measure(100.0, i, w, dt);
            if k > 3_200 {
                let want =
                    0.2 * i + 1.2e-3 * core::f64::consts::SQRT_2 * 10.0 * w * libm::cos(w * t);
                worst = worst.max((ld.instantaneous(&fe, w) - want).abs());
            }
        }
        // The held sample lags by dt/2 (0.7° at 50 Hz): within 2 % of the 5.4 V peak drop.
        assert!(worst < 0.02 * 5.4, "worst {worst} V");
    }
}
