//! The discrete-time control law of one DG.

use crate::curves::Curves;
use crate::frontend::{clean_sample, FrontEndState, LibmSqrt, SquareRoot};
use crate::real::Real;

/// Finite power measurements beyond this magnitude (W or var) are clamped to it, so that the
/// filter states stay finite in `f32` whatever the input.
pub const MEAS_LIMIT_W: f64 = 1.0e12;

/// How `φ_i` is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scheme<R> {
    /// The paper's scheme: `φ_i = g_i(I) / Σ_j g_j(I)` from the dispatch curves.
    Optimal,
    /// The baseline the paper compares against: a fixed share, normally
    /// `P_max,i / Σ_j P_max,j` (sharing in proportion to the ratings).
    Proportional { phi: R },
}

/// The optional phase-rate term; [`PhaseRate::off`] (the default everywhere) is the paper's law.
///
/// ```text
/// f_i += k_ψ · w_ψ/(2π) · wrap(ψ_i − ψ_i,f)       Hz, wrap to (−π, π]
/// dψ_i,f/dt = w_ψ · wrap(ψ_i − ψ_i,f)             ψ_i = atan2(Q_i, P_i), rad
/// ```
///
/// `ψ_i` is the angle of the DG's own complex power: the phase of its terminal voltage against
/// the string current, which all DGs share. `w_ψ·wrap(ψ − ψ_f)` is a filtered `dψ_i/dt`, the
/// slip of DG `i` against the current's frequency; feeding back the fraction `k_ψ` of it
/// divides every phase-difference rate by `1 − k_ψ` (for modes slower than `w_ψ(1 − k_ψ)`)
/// and leaves the common mode alone. The term is exactly zero in any steady state
/// (`ψ = ψ_f`), so shares, frequency and phases at equilibrium are the paper's. It costs an
/// `atan2` per step, and is skipped entirely when `k_psi = 0`. Below an apparent power of
/// `1e-6·S_base` the angle is undefined: the term is zero and the filter restarts from the
/// next valid angle. See the `stability` crate for its effect on the eigenvalues.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseRate<R> {
    /// Gain `k_ψ`, dimensionless, in `[0, 1)`; `0` switches the term off.
    pub k_psi: R,
    /// Corner of the angle filter `w_ψ`, rad/s, `> 0` (default 10).
    pub w_psi_rad_s: R,
}

impl<R: Real> PhaseRate<R> {
    /// No phase-rate term: the paper's law (`k_psi = 0`, `w_psi_rad_s = 10`).
    pub fn off() -> Self {
        PhaseRate {
            k_psi: R::ZERO,
            w_psi_rad_s: R::from_f64(10.0),
        }
    }

    pub fn is_on(&self) -> bool {
        self.k_psi != R::ZERO
    }
}

impl<R: Real> Default for PhaseRate<R> {
    fn default() -> Self {
        Self::off()
    }
}

/// Apparent power below which the power angle is undefined, per unit of `S_base`.
pub const PSI_MIN_POWER_PU: f64 = 1.0e-6;

/// The parameters of one DG's law. Units are in the names.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params<R> {
    /// Position of this DG in the string, 0-based: its row of the dispatch curves.
    pub index: usize,
    /// Rated PCC voltage, V RMS.
    pub v_pcc_v: R,
    /// Lowest and highest allowed frequency, Hz.
    pub f_min_hz: R,
    pub f_max_hz: R,
    /// Frequency gain `h`, Hz per unit of `s_base_va` (the paper's 0.1).
    pub h_hz_per_pu: R,
    /// Base power of the per-unit frequency law, VA (the paper's 1000).
    pub s_base_va: R,
    /// Cut-off of the power filters `w_c`, rad/s.
    pub w_c_rad_s: R,
    /// Minimum-current guard: below it, `φ` is evaluated at this current, A RMS.
    pub i_min_a: R,
    /// Floor of `φ` in the frequency law's `h/φ`, dimensionless, in `(0, 1]`.
    pub phi_min: R,
    pub scheme: Scheme<R>,
    /// The optional phase-rate term ([`PhaseRate::off`]: the paper's law).
    pub phase_rate: PhaseRate<R>,
}

/// Why a law could not be made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LawError {
    /// The named parameter is not finite or outside its range.
    BadParam(&'static str),
    /// `index` is not a row of the curves.
    IndexOutOfRange,
}

/// What happened in the last step beyond the paper's law (bit set).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Flags(pub u32);

impl Flags {
    /// `I < i_min_a`: `φ` evaluated at the guard current.
    pub const LOW_CURRENT: u32 = 1;
    /// `I` above the last tabulated current: load beyond the dispatch range, units at limits.
    pub const ABOVE_TABLE: u32 = 1 << 1;
    /// The current measurement was negative or not finite; the last valid one was held.
    pub const BAD_CURRENT: u32 = 1 << 2;
    /// A power measurement was not finite; the filter held its value.
    pub const BAD_POWER: u32 = 1 << 3;
    /// A power measurement exceeded `MEAS_LIMIT_W` and was clamped.
    pub const POWER_CLAMPED: u32 = 1 << 4;
    /// `φ < phi_min`: the frequency law used `phi_min`.
    pub const PHI_FLOOR: u32 = 1 << 5;
    /// The frequency law asked for more than `f_max_hz`; clamped.
    pub const FREQ_HIGH: u32 = 1 << 6;
    /// The frequency law asked for less than `f_min_hz` (negative power); clamped.
    pub const FREQ_LOW: u32 = 1 << 7;

    pub fn contains(self, bit: u32) -> bool {
        self.0 & bit != 0
    }
}

/// What the DG measures, held constant over one step (zero-order hold).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Measurement<R> {
    /// String current, A RMS.
    pub i_rms_a: R,
    /// Own active power, W.
    pub p_w: R,
    /// Own reactive power, var.
    pub q_var: R,
}

/// The law's state: plain data, so saving and restoring it is a copy.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DgState<R> {
    /// Phase of the voltage reference in turns, kept in `[0, 1)` so that it stays accurate
    /// for any length of run.
    pub theta_turns: R,
    /// Rounding error of `theta_turns` carried to the next step (compensated summation:
    /// without it, `f32` would drift by a fixed fraction of an ulp every step).
    pub theta_lo_turns: R,
    /// Filtered active power `P_i,f`, W.
    pub p_f_w: R,
    /// Filtered reactive power `Q_i,f`, var.
    pub q_f_w: R,
    /// Last valid current measurement, A RMS.
    pub i_a: R,
    /// Share `φ_i` in force.
    pub phi: R,
    /// Measurement flags of the last step (see [`Flags`]).
    pub flags: u32,
    /// Phase-rate term only (zero otherwise): the filtered power angle `ψ_f`, rad in
    /// `(−π, π]`.
    pub psi_f_rad: R,
    /// Phase-rate term only: `wrap(ψ − ψ_f)` after the last step, rad (zero without an angle).
    pub psi_err_rad: R,
    /// Phase-rate term only: whether `ψ_f` holds an angle (false at start and after the
    /// apparent power fell below `PSI_MIN_POWER_PU`).
    pub psi_valid: bool,
    /// The angular frequency of this state's output, rad/s (`DgLaw::output(st).omega_rad_s`:
    /// `2π f` after the clamp, without a bias term), which the front end of the next sample is
    /// tuned to in [`DgUnit::step_emt`](crate::DgUnit::step_emt): carried from the step that
    /// made the state instead of recomputed (docs/design.md §9). Derived from the other
    /// fields: every step and [`DgLaw::initial_state`] set it, and a state written from
    /// outside gets it from [`DgLaw::retune`] (the C ABI's restore does so; the other paths,
    /// [`DgLaw::step_instantaneous`] among them, recompute the frequency and do not read it).
    pub omega_rad_s: R,
}

impl<R: Real> DgState<R> {
    /// Replaces non-finite filter values, compensation or current (and a negative current) by
    /// zero; the phase is checked at every step anyway. For states restored from outside.
    pub fn sanitize(&mut self) {
        for x in [&mut self.p_f_w, &mut self.q_f_w, &mut self.theta_lo_turns] {
            if !x.is_finite() {
                *x = R::ZERO;
            }
        }
        if !(self.psi_f_rad + self.psi_err_rad).is_finite() {
            self.psi_f_rad = R::ZERO;
            self.psi_err_rad = R::ZERO;
            self.psi_valid = false;
        }
        if !(self.i_a.is_finite() && self.i_a >= R::ZERO) {
            self.i_a = R::ZERO;
        }
    }
}

/// The law's outputs, all functions of the state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Output<R> {
    /// Frequency `f_i`, Hz, within `[f_min, f_max]`.
    pub f_hz: R,
    /// `2π f_i`, rad/s.
    pub omega_rad_s: R,
    /// Phase, turns in `[0, 1)`.
    pub theta_turns: R,
    /// Phase, rad in `[0, 2π)`.
    pub theta_rad: R,
    /// RMS amplitude of the voltage reference `V_i = φ_i V_PCC`, V.
    pub v_ref_rms_v: R,
    /// Instantaneous reference `√2 V_i sin θ_i`, V.
    pub v_ref_v: R,
    /// `sin θ_i` and `cos θ_i` of the reference (for measurement in EMT fidelity).
    pub sin_theta: R,
    pub cos_theta: R,
    /// Share `φ_i`.
    pub phi: R,
    /// Filtered powers, W and var.
    pub p_f_w: R,
    pub q_f_w: R,
    /// Everything the guards did (see [`Flags`]).
    pub flags: Flags,
}

/// The continuous-time right-hand side of the law ([`DgLaw::rates`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rates<R> {
    /// `dθ/dt = f`, turns/s (Hz), without the output clamp.
    pub f_hz: R,
    /// `dP_f/dt`, W/s.
    pub dp_f_w_per_s: R,
    /// `dQ_f/dt`, var/s.
    pub dq_f_var_per_s: R,
    /// `dψ_f/dt`, rad/s (zero without the phase-rate term).
    pub dpsi_f_rad_per_s: R,
}

/// One DG's law, discretised for a step `dt_s`: parameters plus the step's constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DgLaw<R> {
    params: Params<R>,
    dt_s: R,
    /// `1 − e^{−w_c dt}`: exact step response of the first-order filter.
    alpha: R,
    /// `alpha / (w_c dt)`: weight of the initial filter value in the step's mean.
    beta: R,
    /// Phase-rate term: `k_ψ·w_ψ/(2π)`, Hz per rad (zero when off).
    psi_gain_hz_per_rad: R,
    /// `1 − e^{−w_ψ dt}` and `alpha_psi / (w_ψ dt)`, as `alpha` and `beta`.
    alpha_psi: R,
    beta_psi: R,
    /// `(PSI_MIN_POWER_PU · S_base)²`, VA².
    psi_s2_min: R,
}

/// The exact step constants of a first-order filter with corner `w` (rad/s) over `dt` (s):
/// `(1 − e^{−w dt}, (1 − e^{−w dt})/(w dt))`.
fn filter_constants<R: Real>(w: R, dt: R) -> (R, R) {
    let x = w * dt;
    let alpha = -(-x).exp_m1();
    // For tiny w·dt, alpha/x → 1; the quotient stays accurate because expm1 is.
    (alpha, alpha / x)
}

/// `x` (rad) wrapped to `(−π, π]`.
#[inline]
pub fn wrap_pi<R: Real>(x: R) -> R {
    let pi = R::from_f64(core::f64::consts::PI);
    let y = x - R::TWO_PI * (x / R::TWO_PI + R::from_f64(0.5)).floor();
    if y > -pi {
        y
    } else {
        y + R::TWO_PI
    }
}

/// One step of the law's phase: `θ + y` (turns; `y` = the step's advance plus the carried
/// rounding error) by an error-free sum, wrapped to `[0, 1]`. Returns the new phase and its
/// rounding error, which the next step adds back (compensated summation).
///
/// The wrap is `t − floor(t)`, with `(0, 0)` for a non-finite `t` or error term. A running
/// DG's phase sum lies in `[0, 2)` (`|f·dt|` is far below a turn), where it is one conditional
/// subtraction of 1, exact by Sterbenz's lemma on `[1, 2)`; the same number of instructions
/// whether the phase wraps or not (the law's worst step used to be the wrap: docs/design.md
/// §9). There the error term needs no check: for a finite `t` with `|t| < 2`, `θ` and `y`
/// are finite and every intermediate of the two-sum is bounded by `|θ| + |y|` plus a few
/// units, so it is finite too. The other cases go through [`advance_turns_rare`], whose
/// arithmetic is the general line's. Bit for bit the same as the plain
/// `if !(0 ≤ t < 1) { if finite { t −= floor(t) } else { (0, 0) } }` for every input
/// (property test in `testkit/tests/law_props.rs`).
#[inline(always)]
pub fn advance_turns<R: Real>(theta: R, y: R) -> (R, R) {
    let t = theta + y;
    let bb = t - theta;
    let lo = (theta - (t - bb)) + (y - bb);
    let t1 = if t >= R::ONE { t - R::ONE } else { t };
    // t1 ∈ [0, 1) exactly when t ∈ [0, 2) (NaN fails both comparisons).
    if t1 >= R::ZERO && t1 < R::ONE {
        (t1, lo)
    } else {
        advance_turns_rare(t, lo)
    }
}

/// [`advance_turns`] for a phase sum outside `[0, 2)`: `t − floor(t)` (`t + 1`, the same
/// subtraction `t − (−1)`, on `[−1, 0)` without the floor call), `(0, 0)` when `t` or `lo`
/// is not finite.
#[inline(never)]
#[cold]
fn advance_turns_rare<R: Real>(t: R, lo: R) -> (R, R) {
    if !(t.is_finite() && lo.is_finite()) {
        (R::ZERO, R::ZERO)
    } else if t >= R::ZERO - R::ONE && t < R::ZERO {
        (t + R::ONE, lo)
    } else {
        (t - t.floor(), lo) // exact for t ≥ 0
    }
}

fn check(ok: bool, name: &'static str) -> Result<(), LawError> {
    if ok {
        Ok(())
    } else {
        Err(LawError::BadParam(name))
    }
}

fn positive<R: Real>(x: R, name: &'static str) -> Result<(), LawError> {
    check(x.is_finite() && x > R::ZERO, name)
}

impl<R: Real> Params<R> {
    /// The same parameters in another float type (e.g. an `f64` configuration for an `f32`
    /// controller), each value rounded to nearest.
    pub fn convert<S: Real>(&self) -> Params<S> {
        let c = |x: R| S::from_f64(x.to_f64());
        Params {
            index: self.index,
            v_pcc_v: c(self.v_pcc_v),
            f_min_hz: c(self.f_min_hz),
            f_max_hz: c(self.f_max_hz),
            h_hz_per_pu: c(self.h_hz_per_pu),
            s_base_va: c(self.s_base_va),
            w_c_rad_s: c(self.w_c_rad_s),
            i_min_a: c(self.i_min_a),
            phi_min: c(self.phi_min),
            scheme: match self.scheme {
                Scheme::Optimal => Scheme::Optimal,
                Scheme::Proportional { phi } => Scheme::Proportional { phi: c(phi) },
            },
            phase_rate: PhaseRate {
                k_psi: c(self.phase_rate.k_psi),
                w_psi_rad_s: c(self.phase_rate.w_psi_rad_s),
            },
        }
    }

    /// Checks every parameter's range; names the first bad one.
    pub fn validate(&self) -> Result<(), LawError> {
        positive(self.v_pcc_v, "v_pcc_v")?;
        positive(self.f_min_hz, "f_min_hz")?;
        check(
            self.f_max_hz.is_finite() && self.f_max_hz > self.f_min_hz,
            "f_max_hz",
        )?;
        positive(self.h_hz_per_pu, "h_hz_per_pu")?;
        positive(self.s_base_va, "s_base_va")?;
        positive(self.w_c_rad_s, "w_c_rad_s")?;
        check(
            self.i_min_a.is_finite() && self.i_min_a >= R::ZERO,
            "i_min_a",
        )?;
        check(
            self.phi_min.is_finite() && self.phi_min > R::ZERO && self.phi_min <= R::ONE,
            "phi_min",
        )?;
        if let Scheme::Proportional { phi } = self.scheme {
            check(phi.is_finite() && phi > R::ZERO && phi <= R::ONE, "phi")?;
        }
        let pr = &self.phase_rate;
        check(
            pr.k_psi.is_finite() && pr.k_psi >= R::ZERO && pr.k_psi < R::ONE,
            "k_psi",
        )?;
        positive(pr.w_psi_rad_s, "w_psi_rad_s")?;
        Ok(())
    }
}

impl<R: Real> DgLaw<R> {
    /// Discretises the law for a fixed step `dt_s` (s).
    pub fn new(params: Params<R>, dt_s: R) -> Result<Self, LawError> {
        params.validate()?;
        positive(dt_s, "dt_s")?;
        let (alpha, beta) = filter_constants(params.w_c_rad_s, dt_s);
        let pr = &params.phase_rate;
        let (alpha_psi, beta_psi) = filter_constants(pr.w_psi_rad_s, dt_s);
        for (a, b) in [(alpha, beta), (alpha_psi, beta_psi)] {
            check(a.is_finite() && b.is_finite() && a > R::ZERO, "dt_s")?;
        }
        let psi_gain_hz_per_rad = pr.k_psi * pr.w_psi_rad_s / R::TWO_PI;
        let s_min = R::from_f64(PSI_MIN_POWER_PU) * params.s_base_va;
        let psi_s2_min = s_min * s_min;
        check(
            psi_gain_hz_per_rad.is_finite() && psi_s2_min.is_finite(),
            "w_psi_rad_s",
        )?;
        Ok(DgLaw {
            params,
            dt_s,
            alpha,
            beta,
            psi_gain_hz_per_rad,
            alpha_psi,
            beta_psi,
            psi_s2_min,
        })
    }

    pub fn params(&self) -> &Params<R> {
        &self.params
    }

    pub fn dt_s(&self) -> R {
        self.dt_s
    }

    /// The share `φ_i` the law uses at the measured current `i_a` (guards applied), and the
    /// current flags it raised.
    #[inline(always)]
    pub fn share(&self, curves: &Curves<R>, i_a: R) -> (R, u32) {
        let (i_eval, low) = self.current_guard(i_a);
        let (phi, above) = self.share_at(curves, i_eval);
        (phi, low | above)
    }

    /// The minimum-current guard: the current `φ` is evaluated at, and LOW_CURRENT if it is
    /// the guard current.
    #[inline(always)]
    fn current_guard(&self, i_a: R) -> (R, u32) {
        let p = &self.params;
        if i_a < p.i_min_a {
            (p.i_min_a, Flags::LOW_CURRENT)
        } else {
            (i_a, 0)
        }
    }

    /// The share at the current `i_eval` the guard has already been applied to, and the
    /// ABOVE_TABLE flag.
    #[inline(always)]
    fn share_at(&self, curves: &Curves<R>, i_eval: R) -> (R, u32) {
        let p = &self.params;
        let (phi, above) = match p.scheme {
            Scheme::Optimal => curves.phi_and_above(p.index, i_eval),
            Scheme::Proportional { phi } => (phi, i_eval > curves.i_last_a()),
        };
        (phi, if above { Flags::ABOVE_TABLE } else { 0 })
    }

    /// The state at start-up: filters empty, phase `theta0_turns`, `φ` at the guard current.
    pub fn initial_state(&self, curves: &Curves<R>, theta0_turns: R) -> DgState<R> {
        let (phi, flags) = self.share(curves, R::ZERO);
        let t = if theta0_turns.is_finite() {
            theta0_turns - theta0_turns.floor()
        } else {
            R::ZERO
        };
        let mut st = DgState {
            theta_turns: t,
            theta_lo_turns: R::ZERO,
            p_f_w: R::ZERO,
            q_f_w: R::ZERO,
            i_a: R::ZERO,
            phi,
            flags,
            psi_f_rad: R::ZERO,
            psi_err_rad: R::ZERO,
            psi_valid: false,
            omega_rad_s: R::ZERO,
        };
        self.retune(&mut st);
        st
    }

    /// The angular frequency the front end of the next sample is tuned to, rad/s: that of the
    /// state's output, `2π · clamp(f_min + gain(φ)·P_f + phase-rate term, f_min, f_max)`
    /// (computed from the state; a NaN frequency gives `f_min`).
    #[inline(always)]
    pub fn tuned_omega(&self, st: &DgState<R>) -> R {
        let (gain, _) = self.gain(st.phi);
        let p = &self.params;
        let f = self.raw_frequency(st, gain, None);
        R::TWO_PI * f.clamp_to(p.f_min_hz, p.f_max_hz)
    }

    /// Sets the state's carried frequency [`DgState::omega_rad_s`] from its other fields
    /// ([`tuned_omega`](Self::tuned_omega)): for a state written from outside (a restore).
    pub fn retune(&self, st: &mut DgState<R>) {
        st.omega_rad_s = self.tuned_omega(st);
    }

    /// `h / (max(φ, φ_min) · S_base)`: Hz per W of filtered power.
    fn gain(&self, phi: R) -> (R, u32) {
        let p = &self.params;
        let (phi_eff, flag) = if phi < p.phi_min {
            (p.phi_min, Flags::PHI_FLOOR)
        } else {
            (phi, 0)
        };
        (p.h_hz_per_pu / (phi_eff * p.s_base_va), flag)
    }

    #[inline]
    fn clean_power(x: R, held: R, flags: &mut u32) -> R {
        let lim = R::from_f64(MEAS_LIMIT_W);
        // The common case in one comparison of the square (false for NaN and ±Inf; a square
        // that overflows takes the clamping path).
        if x * x <= lim * lim {
            x
        } else if !x.is_finite() {
            *flags |= Flags::BAD_POWER;
            held
        } else {
            *flags |= Flags::POWER_CLAMPED;
            // `x.clamp_to(-lim, lim)` by the sign alone: x² > lim² implies |x| > lim (rounding
            // is monotone: |x| ≤ lim would give x² ≤ lim²).
            lim.copysign(x)
        }
    }

    /// Advances the state by one step `dt_s` with the measurement held over the step.
    ///
    /// The filters are discretised exactly (`P_f ← P_f + (1 − e^{−w_c dt})(P − P_f)`), and the
    /// phase advances by the exact integral of the frequency over the step, given `φ` and the
    /// measurement constant over it; so the steady state does not depend on the step size.
    /// Never panics; every input, also NaN and ±Inf, gives finite outputs.
    pub fn step(&self, curves: &Curves<R>, st: &mut DgState<R>, m: &Measurement<R>) -> Output<R> {
        self.step_impl(curves, st, m, None, false)
    }

    /// [`step`](Self::step) with a further frequency term, for analysing transient terms that
    /// are not part of the law: `bias_hz` is that term's mean over the step, added before the
    /// frequency clamp (the output's term is passed to [`output_with_bias`](Self::output_with_bias)).
    pub fn step_with_bias(
        &self,
        curves: &Curves<R>,
        st: &mut DgState<R>,
        m: &Measurement<R>,
        bias_hz: R,
    ) -> Output<R> {
        self.step_impl(curves, st, m, Some(bias_hz), false)
    }

    #[inline(always)]
    fn step_impl(
        &self,
        curves: &Curves<R>,
        st: &mut DgState<R>,
        m: &Measurement<R>,
        bias_hz: Option<R>,
        checked: bool,
    ) -> Output<R> {
        let p = &self.params;
        // A restored state might hold garbage; never let it propagate. One test on the sum
        // covers the common case (any NaN or ±Inf makes it non-finite); a negative held
        // current only matters when it is not replaced below, a non-finite phase or phase
        // compensation is reset where the phase advances, and the phase-rate term's filtered
        // angle is checked where it is used. `checked`: the caller has made that test
        // (`state_sum`, with the front end's in one comparison).
        if !checked {
            let sum = Self::state_sum(st);
            if !sum.is_finite() {
                st.sanitize();
            }
        }
        // The common case, a valid current at or above the guard current, in one comparison
        // (docs/design.md §9): `finite_or_nan` is NaN for ±Inf and NaN, and `i_min_a ≥ 0`;
        // the guard leaves such a current as it is. Otherwise: hold the last valid current (0
        // if it is not), then the guard, as `share` does.
        let i = m.i_rms_a;
        let (i_eval, mut flags) = if i.finite_or_nan() >= p.i_min_a {
            st.i_a = i;
            (i, 0)
        } else {
            let mut flags = 0;
            if i.finite_or_nan() >= R::ZERO {
                st.i_a = i;
            } else {
                flags |= Flags::BAD_CURRENT;
                let held_ok = st.i_a >= R::ZERO; // false for NaN too
                if !held_ok {
                    st.i_a = R::ZERO;
                }
            }
            let (i_eval, low) = self.current_guard(st.i_a);
            (i_eval, flags | low)
        };
        let (phi, share_flags) = self.share_at(curves, i_eval);
        flags |= share_flags;

        let p_w = Self::clean_power(m.p_w, st.p_f_w, &mut flags);
        let q_var = Self::clean_power(m.q_var, st.q_f_w, &mut flags);
        let p_f0 = st.p_f_w;
        st.p_f_w = p_f0 + self.alpha * (p_w - p_f0);
        st.q_f_w += self.alpha * (q_var - st.q_f_w);

        // Mean of P_f over the step: P + (P_f0 − P)·(1 − e^{−x})/x.
        let (gain, phi_flag) = self.gain(phi);
        let p_mean = p_w + (p_f0 - p_w) * self.beta;
        let mut f_mean = p.f_min_hz + gain * p_mean;
        if self.psi_gain_hz_per_rad != R::ZERO {
            f_mean += self.psi_step(st, p_w, q_var);
        }
        if let Some(b) = bias_hz {
            f_mean += b;
        }
        let f_mean = f_mean.clamp_to(p.f_min_hz, p.f_max_hz);
        // θ + δ by an error-free sum: θ_hi + θ_lo carries the exact phase, θ_lo is fed back.
        let (t, lo) = advance_turns(st.theta_turns, f_mean * self.dt_s + st.theta_lo_turns);
        st.theta_turns = t;
        st.theta_lo_turns = lo;
        st.phi = phi;
        st.flags = flags;
        let o = self.output_with(st, gain, phi_flag, bias_hz, true);
        // The frequency the next sample's front end is tuned to: the output's, unless a bias
        // term is in it (`tuned_omega`'s value either way).
        st.omega_rad_s = match bias_hz {
            None => o.omega_rad_s,
            Some(_) => self.tuned_omega(st),
        };
        o
    }

    /// The angle `ψ = atan2(Q, P)` of a DG's own power, rad, for the phase-rate term; `None`
    /// below an apparent power of `PSI_MIN_POWER_PU·S_base` (and for NaN), where it is undefined.
    pub fn power_angle(&self, p_w: R, q_var: R) -> Option<R> {
        let s2 = p_w * p_w + q_var * q_var;
        if s2 > self.psi_s2_min {
            Some(q_var.atan2(p_w))
        } else {
            None
        }
    }

    /// Advances the angle filter of the phase-rate term over one step with the (cleaned)
    /// powers held, and returns the term's mean over the step, Hz.
    fn psi_step(&self, st: &mut DgState<R>, p_w: R, q_var: R) -> R {
        if !(st.psi_f_rad + st.psi_err_rad).is_finite() {
            st.sanitize();
        }
        // The powers are cleaned (finite, at most MEAS_LIMIT_W): the square is finite in f32.
        let psi = match self.power_angle(p_w, q_var) {
            Some(psi) => psi,
            None => {
                st.psi_valid = false;
                st.psi_err_rad = R::ZERO;
                return R::ZERO;
            }
        };
        if !st.psi_valid {
            st.psi_f_rad = psi;
            st.psi_valid = true;
        }
        let e0 = wrap_pi(psi - st.psi_f_rad);
        st.psi_f_rad = wrap_pi(st.psi_f_rad + self.alpha_psi * e0);
        st.psi_err_rad = wrap_pi(psi - st.psi_f_rad);
        // The error decays as e0·e^{−w_ψ t} over the step: its mean is e0·beta_psi.
        self.psi_gain_hz_per_rad * e0 * self.beta_psi
    }

    /// One step fed with instantaneous samples (EMT fidelity, firmware): the own output
    /// voltage `v` (V) and the string current `i` (A), held over the step, go through the
    /// front end ([`FrontEndState::measure`]) tuned to this DG's present frequency, then
    /// the law steps with the resulting measurement.
    pub fn step_instantaneous(
        &self,
        curves: &Curves<R>,
        st: &mut DgState<R>,
        fe: &mut FrontEndState<R>,
        v: R,
        i: R,
    ) -> Output<R> {
        // The frequency from the state, not the carried `st.omega_rad_s` (the same value for
        // any state a law made; this path also takes states written from outside).
        let omega = self.tuned_omega(st);
        self.step_instantaneous_cleaned::<LibmSqrt>(
            curves,
            st,
            fe,
            clean_sample(v),
            clean_sample(i),
            omega,
        )
    }

    /// [`step_instantaneous`](Self::step_instantaneous) with samples that are
    /// [`clean_sample`]'s already (see [`DgUnit::step_emt`](crate::DgUnit::step_emt)), the
    /// current's square root by `S` and the front end tuned to `omega` (rad/s), the present
    /// output's ([`tuned_omega`](Self::tuned_omega)).
    #[inline(always)]
    pub(crate) fn step_instantaneous_cleaned<S: SquareRoot<R>>(
        &self,
        curves: &Curves<R>,
        st: &mut DgState<R>,
        fe: &mut FrontEndState<R>,
        v: R,
        i: R,
        omega: R,
    ) -> Output<R> {
        // The front end's states and the law's tested in one comparison: the sum of the two
        // sums is finite if both are (or not, if finite ones overflow: then each test below
        // tells them apart, as each does alone), and not if either is not. The same states as
        // `fe.measure_cleaned` and then `step_impl`'s own test (the law's test does not depend
        // on the measurement, so it may come first).
        let fe_sum = fe.advance_cleaned(v, i, omega, self.dt_s);
        let law_sum = Self::state_sum(st);
        if !(fe_sum + law_sum).is_finite() {
            Self::check_rare(st, fe, fe_sum, law_sum);
        }
        let m = fe.measurement_with::<S>();
        // `step_impl` (always inlined), not `step`: a firmware that runs both paths would
        // otherwise share one out-of-line `step`, and its law-only step would pay a call.
        self.step_impl(curves, st, &m, None, true)
    }

    /// The sum of the state values whose finiteness `step_impl` tests first.
    #[inline(always)]
    fn state_sum(st: &DgState<R>) -> R {
        st.p_f_w + st.q_f_w + st.i_a + st.psi_err_rad
    }

    /// [`step_instantaneous_cleaned`](Self::step_instantaneous_cleaned)'s states when the
    /// joint test fails: each tested and repaired as alone.
    #[cold]
    #[inline(always)]
    fn check_rare(st: &mut DgState<R>, fe: &mut FrontEndState<R>, fe_sum: R, law_sum: R) {
        fe.check_states(fe_sum);
        if !law_sum.is_finite() {
            st.sanitize();
        }
    }

    /// The outputs that belong to a state (they depend on the state only: no feed-through).
    pub fn output(&self, st: &DgState<R>) -> Output<R> {
        let (gain, phi_flag) = self.gain(st.phi);
        self.output_with(st, gain, phi_flag, None, false)
    }

    /// [`output`](Self::output) with a further frequency term `bias_hz` added before the
    /// clamp (see [`step_with_bias`](Self::step_with_bias)).
    pub fn output_with_bias(&self, st: &DgState<R>, bias_hz: R) -> Output<R> {
        let (gain, phi_flag) = self.gain(st.phi);
        self.output_with(st, gain, phi_flag, Some(bias_hz), false)
    }

    /// The output frequency of a state before its clamp to `[f_min, f_max]`, Hz;
    /// `gain = gain(st.phi)`.
    #[inline(always)]
    fn raw_frequency(&self, st: &DgState<R>, gain: R, bias_hz: Option<R>) -> R {
        let p = &self.params;
        // Zero without the phase-rate term (psi_err_rad is finite: checked in `step`).
        let f_raw = p.f_min_hz + gain * st.p_f_w + self.psi_gain_hz_per_rad * st.psi_err_rad;
        match bias_hz {
            Some(b) => f_raw + b,
            None => f_raw,
        }
    }

    /// [`output`](Self::output) with `gain(st.phi)` already known; `reduced`: the phase is
    /// known to be in `[0, 1]` (just after a step).
    #[inline(always)]
    fn output_with(
        &self,
        st: &DgState<R>,
        gain: R,
        phi_flag: u32,
        bias_hz: Option<R>,
        reduced: bool,
    ) -> Output<R> {
        let p = &self.params;
        let f_raw = self.raw_frequency(st, gain, bias_hz);
        // The clamp to [f_min, f_max] and its flags from the same two comparisons (the value
        // is `clamp_to`'s; NaN, which no flag reports, gives f_min).
        let (f, f_flag) = if f_raw > p.f_max_hz {
            (p.f_max_hz, Flags::FREQ_HIGH)
        } else if f_raw >= p.f_min_hz {
            (f_raw, 0)
        } else if f_raw < p.f_min_hz {
            (p.f_min_hz, Flags::FREQ_LOW)
        } else {
            (p.f_min_hz, 0)
        };
        let flags = st.flags | phi_flag | f_flag;
        let v = st.phi * p.v_pcc_v;
        let (s, c) = if reduced {
            st.theta_turns.sin_cos_turns_reduced()
        } else {
            st.theta_turns.sin_cos_turns()
        };
        Output {
            f_hz: f,
            omega_rad_s: R::TWO_PI * f,
            theta_turns: st.theta_turns,
            theta_rad: R::TWO_PI * st.theta_turns,
            v_ref_rms_v: v,
            v_ref_v: R::SQRT_2 * v * s,
            sin_theta: s,
            cos_theta: c,
            phi: st.phi,
            p_f_w: st.p_f_w,
            q_f_w: st.q_f_w,
            flags: Flags(flags),
        }
    }

    /// The continuous-time right-hand side of the law at a state and measurement (guards
    /// applied as in [`step`](Self::step), without the frequency clamp): what the
    /// small-signal analysis linearises. The phase-rate term counts when `st.psi_valid` and
    /// the measured apparent power is above `PSI_MIN_POWER_PU·S_base`.
    pub fn rates(&self, curves: &Curves<R>, st: &DgState<R>, m: &Measurement<R>) -> Rates<R> {
        let p = &self.params;
        let (phi, _) = self.share(curves, m.i_rms_a);
        let (gain, _) = self.gain(phi);
        let mut r = Rates {
            f_hz: p.f_min_hz + gain * st.p_f_w,
            dp_f_w_per_s: p.w_c_rad_s * (m.p_w - st.p_f_w),
            dq_f_var_per_s: p.w_c_rad_s * (m.q_var - st.q_f_w),
            dpsi_f_rad_per_s: R::ZERO,
        };
        if self.psi_gain_hz_per_rad != R::ZERO && st.psi_valid {
            if let Some(psi) = self.power_angle(m.p_w, m.q_var) {
                let e = wrap_pi(psi - st.psi_f_rad);
                r.f_hz += self.psi_gain_hz_per_rad * e;
                r.dpsi_f_rad_per_s = p.phase_rate.w_psi_rad_s * e;
            }
        }
        r
    }
}

/// A law, its curves and its state together: what firmware runs at every sample.
#[derive(Clone, Copy, Debug)]
pub struct DgController<'a, R> {
    pub law: DgLaw<R>,
    pub curves: Curves<'a, R>,
    pub state: DgState<R>,
}

impl<'a, R: Real> DgController<'a, R> {
    /// A controller at start-up with phase `theta0_turns`.
    pub fn new(
        params: Params<R>,
        dt_s: R,
        curves: Curves<'a, R>,
        theta0_turns: R,
    ) -> Result<Self, LawError> {
        if params.index >= curves.n() && params.scheme == Scheme::Optimal {
            return Err(LawError::IndexOutOfRange);
        }
        let law = DgLaw::new(params, dt_s)?;
        let state = law.initial_state(&curves, theta0_turns);
        Ok(DgController { law, curves, state })
    }

    /// One sample: measurement in, references out.
    pub fn step(&mut self, m: &Measurement<R>) -> Output<R> {
        self.law.step(&self.curves, &mut self.state, m)
    }

    /// The outputs of the present state.
    pub fn output(&self) -> Output<R> {
        self.law.output(&self.state)
    }
}
