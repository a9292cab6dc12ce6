//! The control law a native [`Loop`](crate::Loop) runs in each DG: the core law
//! ([`controller::DgLaw`]) or another one built on it (the stability analysis' extended law,
//! with transient terms), so that every native run shares one loop.

use controller::{Curves, DgLaw, DgState, FrontEndState, Measurement, Output};

/// One DG's law as the native loop steps it.
pub trait Law {
    /// The law's state (the core state, and whatever the law adds).
    type State;

    /// The state at start-up with the phase `theta0_turns`.
    fn initial_state(&self, curves: &Curves<'_, f64>, theta0_turns: f64) -> Self::State;

    /// The outputs of a state.
    fn output(&self, st: &Self::State) -> Output<f64>;

    /// One step with a measurement held over it (phasor fidelity).
    fn step(
        &self,
        curves: &Curves<'_, f64>,
        st: &mut Self::State,
        m: &Measurement<f64>,
    ) -> Output<f64>;

    /// One step fed with the instantaneous own voltage `v_v` (V) and string current `i_a`
    /// (A) through the front end (EMT fidelity).
    fn step_instantaneous(
        &self,
        curves: &Curves<'_, f64>,
        st: &mut Self::State,
        fe: &mut FrontEndState<f64>,
        v_v: f64,
        i_a: f64,
    ) -> Output<f64>;

    /// The core law's part of a state.
    fn core_state(st: &Self::State) -> &DgState<f64>;
}

impl Law for DgLaw<f64> {
    type State = DgState<f64>;

    fn initial_state(&self, curves: &Curves<'_, f64>, theta0_turns: f64) -> DgState<f64> {
        DgLaw::initial_state(self, curves, theta0_turns)
    }

    fn output(&self, st: &DgState<f64>) -> Output<f64> {
        DgLaw::output(self, st)
    }

    #[inline]
    fn step(
        &self,
        curves: &Curves<'_, f64>,
        st: &mut DgState<f64>,
        m: &Measurement<f64>,
    ) -> Output<f64> {
        DgLaw::step(self, curves, st, m)
    }

    #[inline]
    fn step_instantaneous(
        &self,
        curves: &Curves<'_, f64>,
        st: &mut DgState<f64>,
        fe: &mut FrontEndState<f64>,
        v_v: f64,
        i_a: f64,
    ) -> Output<f64> {
        DgLaw::step_instantaneous(self, curves, st, fe, v_v, i_a)
    }

    fn core_state(st: &DgState<f64>) -> &DgState<f64> {
        st
    }
}
