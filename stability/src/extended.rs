//! The control law with transient terms that vanish in steady state, for the analysis and the
//! simulations of this crate:
//!
//! ```text
//! f_i = f_min + h/(max(φ_i, φ_min)·S_base) · (P_i,f + k_p·(P_i − P_i,f))      (washout on P)
//!             + k_ψ · w_ψ/(2π) · wrap(ψ_i − ψ_i,f)                            (phase rate)
//! dψ_i,f/dt = w_ψ · wrap(ψ_i − ψ_i,f),   ψ_i = atan2(Q_i, P_i)
//! ```
//!
//! The phase-rate term is an option of the controller core itself ([`controller::PhaseRate`],
//! off by default; FMU parameters `k_psi`, `w_psi_rad_s`; config keys `grid.k_psi`,
//! `grid.w_psi_rad_s`): [`ExtendedLaw`] only sets it in the core law's parameters. The washout
//! on `P` (the design's first idea, which does not help) exists only here, as a frequency
//! term added through the core's [`DgLaw::step_with_bias`].
//!
//! `ψ_i` is the angle of the DG's own complex power: its terminal voltage's phase against the
//! string current, which is common to all DGs. `w_ψ·wrap(ψ − ψ_f)` is a filtered `dψ_i/dt =
//! 2π(f_i − f_I)`, the slip of DG i against the current's frequency `f_I` (a weighted mean of
//! all DGs' frequencies). Feeding back the fraction `k_ψ ∈ [0, 1)` of that slip divides every
//! phase-difference rate by `1 − k_ψ` (for modes slower than `w_ψ(1 − k_ψ)`) and leaves the
//! common mode alone: the synchronising modes speed up by `1/(1 − k_ψ)` at every load, with
//! no knowledge of the network. Both terms are exactly zero in any steady state
//! (`P = P_f`, `ψ = ψ_f`), so the equilibria — shares, frequency `f_min + h·P/S_base`,
//! phases — are those of the paper's law. With `k_p = k_ψ = 0` this is the core law, bit for
//! bit.
//!
//! Measured (full model, `tests/tradeoff.rs`, `tests/time_domain.rs`): `k_ψ = 0.6`,
//! `w_ψ = 10 rad/s` speeds the slowest phase mode 2.7–4.2× at Case 1's loads with the default
//! double loop (3.4–6.4× with the open-loop DG), stable at all of them; after a load step the
//! spread settles in 4.3 s instead of 13.2 s (`stability/tests/time_domain.rs`). Larger `k_ψ` or
//! `w_ψ` go further at light load and, with the open-loop DG, lose damping at heavy load
//! (`k_ψ = 0.8`, `w_ψ = 20` is unstable at 2 kW; stable with the double loop). The washout on `P`
//! barely helps: `k_p > 0` slows the phase modes, `k_p = −100` speeds them by under 25 %, and
//! `k_p = −1000` is unstable at the Case 1 loads (`stability/tests/tradeoff.rs`).

use controller::{Curves, DgLaw, DgState, Measurement, Output, Params, PhaseRate};
use serde::{Deserialize, Serialize};

use crate::Error;

/// Gains of the transient terms. [`Extension::OFF`] is the paper's law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Extension {
    /// Washout gain on the active power, dimensionless: adds `(h/φ)·k_p·(P − P_f)/S_base`.
    pub k_p: f64,
    /// Phase-rate gain, dimensionless, in `[0, 1)`: adds `k_ψ·w_ψ/(2π)·wrap(ψ − ψ_f)` Hz.
    pub k_psi: f64,
    /// Corner of the angle filter `ψ_f`, rad/s.
    pub w_psi_rad_s: f64,
}

impl Default for Extension {
    fn default() -> Self {
        Extension::OFF
    }
}

impl Extension {
    /// No transient terms: the core law.
    pub const OFF: Extension = Extension {
        k_p: 0.0,
        k_psi: 0.0,
        w_psi_rad_s: 20.0,
    };

    /// A phase-rate term alone.
    pub fn phase_rate(k_psi: f64, w_psi_rad_s: f64) -> Extension {
        Extension {
            k_p: 0.0,
            k_psi,
            w_psi_rad_s,
        }
    }

    /// A washout on the active power alone (the design's first idea).
    pub fn washout(k_p: f64) -> Extension {
        Extension {
            k_p,
            ..Extension::OFF
        }
    }

    pub fn is_off(&self) -> bool {
        self.k_p == 0.0 && self.k_psi == 0.0
    }

    /// Whether the angle filter is a state (`k_ψ ≠ 0`).
    pub fn has_psi(&self) -> bool {
        self.k_psi != 0.0
    }

    pub fn validate(&self) -> Result<(), Error> {
        if !self.k_p.is_finite() {
            return Err(Error::Config(format!(
                "extension k_p = {} is not finite",
                self.k_p
            )));
        }
        if !(self.k_psi.is_finite() && self.k_psi < 1.0) {
            return Err(Error::Config(format!(
                "extension k_psi = {} must be finite and below 1 (the phase-difference \
                 rates scale with 1/(1 − k_psi))",
                self.k_psi
            )));
        }
        if !(self.w_psi_rad_s.is_finite() && self.w_psi_rad_s > 0.0) {
            return Err(Error::Config(format!(
                "extension w_psi_rad_s = {} must be > 0",
                self.w_psi_rad_s
            )));
        }
        Ok(())
    }
}

pub use controller::wrap_pi;

/// The state of the extended law: the core state (with the angle filter of the phase-rate
/// term) plus the washout's memory.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExtState {
    pub base: DgState<f64>,
    /// The last measured active power, W (the output's washout term).
    pub p_last_w: f64,
}

/// Rates of the extended law's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExtRates {
    /// `dθ/dt = f`, turns/s (Hz), without the output clamp.
    pub f_hz: f64,
    pub dp_f: f64,
    pub dq_f: f64,
    /// `dψ_f/dt`, rad/s.
    pub dpsi_f: f64,
}

/// The core law with the transient terms of [`Extension`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExtendedLaw {
    /// The core law, with `ext`'s phase-rate term in its parameters.
    pub law: DgLaw<f64>,
    pub ext: Extension,
}

impl ExtendedLaw {
    /// `law` with the transient terms of `ext` (its phase-rate term replaces the law's own).
    pub fn new(law: DgLaw<f64>, ext: Extension) -> Result<Self, Error> {
        ext.validate()?;
        let params = Params {
            phase_rate: PhaseRate {
                k_psi: ext.k_psi,
                w_psi_rad_s: ext.w_psi_rad_s,
            },
            ..*law.params()
        };
        let law = DgLaw::new(params, law.dt_s()).map_err(|e| Error::Config(format!("{e:?}")))?;
        Ok(ExtendedLaw { law, ext })
    }

    /// `h / (max(φ, φ_min)·S_base)`, Hz per W (as the core computes it).
    pub fn gain(&self, phi: f64) -> f64 {
        let p = self.law.params();
        p.h_hz_per_pu / (phi.max(p.phi_min) * p.s_base_va)
    }

    /// The power angle of a measurement as the core law takes it
    /// ([`DgLaw::power_angle`]); `None` below its threshold or for non-finite powers.
    pub fn psi(&self, m: &Measurement<f64>) -> Option<f64> {
        if !(m.p_w.is_finite() && m.q_var.is_finite()) {
            return None;
        }
        self.law.power_angle(m.p_w, m.q_var)
    }

    pub fn initial_state(&self, curves: &Curves<'_, f64>, theta0_turns: f64) -> ExtState {
        ExtState {
            base: self.law.initial_state(curves, theta0_turns),
            ..ExtState::default()
        }
    }

    /// The continuous right-hand side at a state and measurement: the core's
    /// [`DgLaw::rates`] (with the phase-rate term) plus the washout.
    pub fn rates(&self, curves: &Curves<'_, f64>, st: &ExtState, m: &Measurement<f64>) -> ExtRates {
        let c = self.law.rates(curves, &st.base, m);
        let mut r = ExtRates {
            f_hz: c.f_hz,
            dp_f: c.dp_f_w_per_s,
            dq_f: c.dq_f_var_per_s,
            dpsi_f: c.dpsi_f_rad_per_s,
        };
        if self.ext.k_p != 0.0 {
            let (phi, _) = self.law.share(curves, m.i_rms_a);
            r.f_hz += self.gain(phi) * self.ext.k_p * (m.p_w - st.base.p_f_w);
        }
        r
    }

    /// The outputs of a state.
    pub fn output(&self, st: &ExtState) -> Output<f64> {
        if self.ext.k_p == 0.0 {
            return self.law.output(&st.base);
        }
        let b = &st.base;
        let washout = self.gain(b.phi) * self.ext.k_p * (st.p_last_w - b.p_f_w);
        self.law.output_with_bias(b, washout)
    }

    /// One step of `dt` (the core law's), measurement held. Without the washout this is the
    /// core's [`DgLaw::step`] exactly; with it, the washout's exact mean over the step (the
    /// filter is discretised exactly, as the core does) is added to the frequency before the
    /// clamp.
    pub fn step(
        &self,
        curves: &Curves<'_, f64>,
        st: &mut ExtState,
        m: &Measurement<f64>,
    ) -> Output<f64> {
        if self.ext.k_p == 0.0 {
            return self.law.step(curves, &mut st.base, m);
        }
        let p = *self.law.params();
        let dt = self.law.dt_s();
        let p_f0 = st.base.p_f_w;
        let pw = if m.p_w.is_finite() { m.p_w } else { p_f0 };
        let i_a = if m.i_rms_a.is_finite() && m.i_rms_a >= 0.0 {
            m.i_rms_a
        } else {
            st.base.i_a
        };
        let (phi, _) = self.law.share(curves, i_a);
        // Mean over the step of the filter's error (P − P_f)(t) = (P − P_f0)·e^{−w_c t}.
        let x = p.w_c_rad_s * dt;
        let b_c = -(-x).exp_m1() / x;
        let washout = self.gain(phi) * self.ext.k_p * (pw - p_f0) * b_c;
        self.law.step_with_bias(curves, &mut st.base, m, washout);
        st.p_last_w = pw;
        self.output(st)
    }
}
