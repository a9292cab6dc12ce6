//! The DG unit around the law: what a DG sends to its inverter after each law step, with its
//! line-drop compensation and (in EMT fidelity and firmware) its double loop. The native
//! simulation, DgController.fmu and the firmware all run this code after the law, so that
//! they give the same numbers (`docs/design.md` §3.5, §3.6).

use crate::curves::Curves;
use crate::frontend::{clean_pair, clean_sample, FrontEndState, LibmSqrt, SquareRoot};
use crate::inner::{InnerLoop, InnerSamples, InnerState};
use crate::law::{DgLaw, DgState, Measurement, Output};
use crate::linedrop::LineDrop;
use crate::real::Real;

/// What a DG sends to the network after a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Command<R> {
    /// Phasor fidelity: the amplitude, V RMS, and phase, rad, of the voltage the DG makes.
    pub v_rms_v: R,
    pub theta_rad: R,
    /// EMT fidelity: the instantaneous voltage, V: the reference plus the line-drop
    /// compensation, or with a double loop the bridge voltage command.
    pub v_v: R,
}

/// A DG's unit: its line-drop compensation and its double loop, if any.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DgUnit<R> {
    pub line_drop: LineDrop<R>,
    pub inner: Option<InnerLoop<R>>,
}

impl<R: Real> DgUnit<R> {
    /// The paper's DG: the reference is the command.
    pub fn plain() -> Self {
        DgUnit {
            line_drop: LineDrop::off(),
            inner: None,
        }
    }

    /// The command at rest, before any step (a double loop's bridge starts at zero).
    pub fn initial(&self, o: &Output<R>) -> Command<R> {
        Command {
            v_rms_v: o.v_ref_rms_v,
            theta_rad: o.theta_rad,
            v_v: if self.inner.is_some() {
                R::ZERO
            } else {
                o.v_ref_v
            },
        }
    }

    /// Phasor fidelity, after a law step with the measurement `m`: the reference phasor, plus
    /// its line's drop when compensated. `lead_rad` carries the angle the compensation added
    /// to the last command from step to step ([`LineDrop::phasor`]; start it at 0). (The
    /// double loop is in the network's closed-loop equivalent, not here.)
    #[inline]
    pub fn phasor(&self, lead_rad: &mut R, o: &Output<R>, m: &Measurement<R>) -> Command<R> {
        let (v, th) =
            self.line_drop
                .phasor(o.v_ref_rms_v, o.theta_rad, m, o.omega_rad_s, *lead_rad);
        if self.line_drop.is_on() {
            *lead_rad = th - o.theta_rad;
        }
        Command {
            v_rms_v: v,
            theta_rad: th,
            v_v: o.v_ref_v,
        }
    }

    /// EMT fidelity and firmware, after a law step fed through the front end `fe` with the
    /// samples `s` (`v_o`, `i_f`, `i_o`): the reference plus its line's drop, through the
    /// double loop when there is one.
    #[inline]
    pub fn emt(
        &self,
        inner: &mut InnerState<R>,
        fe: &FrontEndState<R>,
        o: &Output<R>,
        s: &InnerSamples<R>,
    ) -> Command<R> {
        if self.inner.is_none() {
            return self.emt_cleaned(inner, fe, o, s); // no double loop: the samples are unused
        }
        let cleaned = InnerSamples {
            v_o_v: clean_sample(s.v_o_v),
            i_f_a: s.i_f_a,
            i_o_a: clean_sample(s.i_o_a),
        };
        self.emt_cleaned(inner, fe, o, &cleaned)
    }

    /// One whole sample of a DG in EMT fidelity and firmware: the law through its front end
    /// with `v_o` and `i_o` ([`DgLaw::step_instantaneous`]), then [`emt`](Self::emt) with the
    /// samples `s`; the law's outputs and the command. Bit for bit the two calls, with the two
    /// samples both take cleaned once instead of twice, and the front end tuned to the
    /// frequency `st` carries ([`DgState::omega_rad_s`]: a state from a law's step,
    /// `initial_state` or [`DgLaw::retune`]) instead of recomputing it.
    #[inline]
    pub fn step_emt(
        &self,
        law: &DgLaw<R>,
        curves: &Curves<R>,
        st: &mut DgState<R>,
        fe: &mut FrontEndState<R>,
        inner: &mut InnerState<R>,
        s: &InnerSamples<R>,
    ) -> (Output<R>, Command<R>) {
        self.step_emt_with::<LibmSqrt>(law, curves, st, fe, inner, s)
    }

    /// [`step_emt`](Self::step_emt) with the front end's square root `S` (a firmware's FPU
    /// instruction, [`SquareRoot`]); the same bits for every `S` that keeps its contract.
    #[inline(always)]
    pub fn step_emt_with<S: SquareRoot<R>>(
        &self,
        law: &DgLaw<R>,
        curves: &Curves<R>,
        st: &mut DgState<R>,
        fe: &mut FrontEndState<R>,
        inner: &mut InnerState<R>,
        s: &InnerSamples<R>,
    ) -> (Output<R>, Command<R>) {
        let (v_o_v, i_o_a) = clean_pair(s.v_o_v, s.i_o_a);
        let cleaned = InnerSamples {
            v_o_v,
            i_f_a: s.i_f_a,
            i_o_a,
        };
        // The front end tuned to the frequency the state carries from its step (`DgState::
        // omega_rad_s`, `tuned_omega`'s value) instead of recomputed.
        let omega = st.omega_rad_s;
        let o = law.step_instantaneous_cleaned::<S>(
            curves,
            st,
            fe,
            cleaned.v_o_v,
            cleaned.i_o_a,
            omega,
        );
        let c = self.emt_cleaned(inner, fe, &o, &cleaned);
        (o, c)
    }

    /// [`emt`](Self::emt) with `s.v_o_v` and `s.i_o_a` cleaned already.
    #[inline(always)]
    fn emt_cleaned(
        &self,
        inner: &mut InnerState<R>,
        fe: &FrontEndState<R>,
        o: &Output<R>,
        s: &InnerSamples<R>,
    ) -> Command<R> {
        let mut v = o.v_ref_v;
        if self.line_drop.is_on() {
            v += self.line_drop.instantaneous(fe, o.omega_rad_s);
        }
        if let Some(lp) = &self.inner {
            v = lp.step_cleaned(inner, v, o.omega_rad_s, s);
        }
        Command {
            v_rms_v: o.v_ref_rms_v,
            theta_rad: o.theta_rad,
            v_v: v,
        }
    }
}
