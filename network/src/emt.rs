//! Instantaneous (EMT) fidelity: the string's differential equations, integrated with the
//! trapezoidal rule (A-stable: stable at any step) in internal substeps of at most `h_max_s`.
//!
//! States: per DG with a filter capacitor, the inverter-side inductor current `i_f` and the
//! capacitor voltage `v_c`; and the string current `i_s`.
//!
//! ```text
//! L_f di_f/dt = u − R_f i_f − v_o,          v_o = v_c + R_d (i_f − i_s)
//! C_f dv_c/dt = i_f − i_s
//! L_tot di_s/dt = Σ v_o − R_tot i_s         (L_tot, R_tot: lines + load [+ L_f, R_f of DGs without C_f])
//! ```
//!
//! Each DG's two implicit equations are solved for `(i_f, v_c)` as an affine function of the
//! new string current, which then follows from one scalar equation: one step costs O(n).

use crate::phasor::Solution;
use crate::{check_load, Circuit, CircuitError, Load};

/// The shortest internal step accepted, s: far below any time constant of a filter or line,
/// and a bound on the work of one step (found by fuzzing: with `h_max = 1.3e-12 s` one
/// `fmi2DoStep` of 1/12800 s took 6e7 substeps, and four of them more than 10 s).
pub const MIN_H_MAX_S: f64 = 1e-9;

/// Most internal steps in one step: bounds the work of one step of the master; a step that
/// needs more is an error.
pub const MAX_SUBSTEPS: f64 = 1e7;

/// The EMT state: plain data.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Inverter-side filter current of each DG, A (equals `i_s` for DGs without `C_f`).
    pub i_f_a: Vec<f64>,
    /// Filter capacitor voltage of each DG, V (0 for DGs without `C_f`).
    pub v_c_v: Vec<f64>,
    /// String current, A.
    pub i_s_a: f64,
}

/// Instantaneous outputs after a step.
#[derive(Clone, Debug, PartialEq)]
pub struct Outputs {
    /// String current, A.
    pub i_s_a: f64,
    /// Each DG's output-terminal voltage, V.
    pub v_out_v: Vec<f64>,
    /// Each DG's instantaneous power `v_o · i_s`, W.
    pub p_w: Vec<f64>,
    /// Load voltage, V.
    pub v_pcc_v: f64,
}

/// Constants of one substep length and load.
#[derive(Clone, Debug, PartialEq)]
struct Discretisation {
    h: f64,
    load: Load,
    l_tot: f64,
    r_tot: f64,
    /// Per DG: its constants for the substep.
    dg: Vec<DgCoef>,
    /// `Σ (β_v + R_d β_i) − Σ R_d − R_tot`: d g(x⁺) / d i_s⁺.
    g1: f64,
}

/// One DG's constants for a substep (the circuit's values and those derived from them).
#[derive(Clone, Debug, PartialEq)]
struct DgCoef {
    /// Whether the DG has a filter capacitor (else its filter is part of the string).
    cap: bool,
    l_f: f64,
    /// `R_f + R_d`.
    r_fd: f64,
    r_d: f64,
    c_f: f64,
    /// `M⁻¹` (row-major 2×2) and `β = M⁻¹·[a R_d, −a]` (zero without a capacitor).
    minv: [f64; 4],
    beta: [f64; 2],
}

/// The EMT model of a string.
#[derive(Clone, Debug, PartialEq)]
pub struct Emt {
    circuit: Circuit,
    h_max_s: f64,
    state: State,
    disc: Option<Discretisation>,
}

impl Emt {
    /// A string at rest, integrated in substeps of at most `h_max_s` (at least
    /// [`MIN_H_MAX_S`]).
    pub fn new(circuit: Circuit, h_max_s: f64) -> Result<Emt, CircuitError> {
        if !(h_max_s.is_finite() && h_max_s >= MIN_H_MAX_S) {
            return Err(CircuitError(format!(
                "internal step {h_max_s:e} s must be at least {MIN_H_MAX_S:e} s"
            )));
        }
        let n = circuit.n();
        Ok(Emt {
            circuit,
            h_max_s,
            state: State {
                i_f_a: vec![0.0; n],
                v_c_v: vec![0.0; n],
                i_s_a: 0.0,
            },
            disc: None,
        })
    }

    pub fn circuit(&self) -> &Circuit {
        &self.circuit
    }

    pub fn state(&self) -> &State {
        &self.state
    }

    /// Replaces the state (e.g. a restored FMU state); lengths must match.
    pub fn set_state(&mut self, s: State) -> Result<(), CircuitError> {
        let n = self.circuit.n();
        if s.i_f_a.len() != n || s.v_c_v.len() != n {
            return Err(CircuitError("state does not match the circuit".into()));
        }
        let finite = s.i_s_a.is_finite() && s.i_f_a.iter().chain(&s.v_c_v).all(|x| x.is_finite());
        if !finite {
            return Err(CircuitError("state is not finite".into()));
        }
        self.state = s;
        Ok(())
    }

    /// Sets the state to the instantaneous values at `t = 0` of a phasor steady state (phasor
    /// `X` ↦ `x(t) = √2 |X| sin(ωt + arg X)`), so that a run starts without a transient.
    pub fn set_from_phasor(&mut self, sol: &Solution, omega_rad_s: f64) {
        let inst = |x: num_complex::Complex64| std::f64::consts::SQRT_2 * x.im;
        for (k, b) in self.circuit.branches.iter().enumerate() {
            if b.c_f_f > 0.0 {
                let z_c = num_complex::Complex64::new(b.r_d_ohm, -1.0 / (omega_rad_s * b.c_f_f));
                let i_c = sol.v_out[k] / z_c;
                let v_c = i_c / num_complex::Complex64::new(0.0, omega_rad_s * b.c_f_f);
                self.state.i_f_a[k] = inst(sol.i + i_c);
                self.state.v_c_v[k] = inst(v_c);
            } else {
                self.state.i_f_a[k] = inst(sol.i);
                self.state.v_c_v[k] = 0.0;
            }
        }
        self.state.i_s_a = inst(sol.i);
    }

    fn discretise(&self, h: f64, load: &Load) -> Result<Discretisation, CircuitError> {
        let a = 0.5 * h;
        let mut l_tot = load.l_h;
        let mut r_tot = load.r_ohm;
        let mut dg = Vec::with_capacity(self.circuit.n());
        let mut g1 = 0.0;
        for b in &self.circuit.branches {
            l_tot += b.l_line_h;
            r_tot += b.r_line_ohm;
            let mut c = DgCoef {
                cap: b.c_f_f > 0.0,
                l_f: b.l_f_h,
                r_fd: b.r_f_ohm + b.r_d_ohm,
                r_d: b.r_d_ohm,
                c_f: b.c_f_f,
                minv: [0.0; 4],
                beta: [0.0; 2],
            };
            if c.cap {
                let m11 = b.l_f_h + a * (b.r_f_ohm + b.r_d_ohm);
                let det = m11 * b.c_f_f + a * a;
                let mi = [b.c_f_f / det, -a / det, a / det, m11 / det];
                let bi = [
                    mi[0] * a * b.r_d_ohm - mi[1] * a,
                    mi[2] * a * b.r_d_ohm - mi[3] * a,
                ];
                g1 += bi[1] + b.r_d_ohm * bi[0] - b.r_d_ohm;
                c.minv = mi;
                c.beta = bi;
            } else {
                l_tot += b.l_f_h;
                r_tot += b.r_f_ohm;
            }
            dg.push(c);
        }
        g1 -= r_tot;
        if l_tot == 0.0 && g1 == 0.0 {
            return Err(CircuitError(
                "the string has neither inductance nor resistance: its current is undefined".into(),
            ));
        }
        Ok(Discretisation {
            h,
            load: *load,
            l_tot,
            r_tot,
            dg,
            g1,
        })
    }

    /// `g(x) = Σ v_o − R_tot i_s` for inverter voltages `u` (the string's driving voltage).
    fn g(&self, d: &Discretisation, u: &[f64]) -> f64 {
        let s = &self.state;
        let mut g = -d.r_tot * s.i_s_a;
        for (k, b) in self.circuit.branches.iter().enumerate() {
            g += if b.c_f_f > 0.0 {
                s.v_c_v[k] + b.r_d_ohm * (s.i_f_a[k] - s.i_s_a)
            } else {
                u[k]
            };
        }
        g
    }

    /// One trapezoidal substep with inverter voltages `u0` at its start and `u1` at its end.
    ///
    /// Each DG's implicit equations give `(i_f, v_c)⁺ = α + β·i_s⁺`. One pass over the DGs does
    /// everything: it completes the previous substep's update (`pending`: the state holds `α`
    /// and the new `i_s`, the `β·i_s` part is still to be added), adds the DG's term of
    /// `g(x)`, and leaves this substep's `α` in place. [`Emt::finish`] completes the last one.
    /// The arithmetic is that of separate passes (g, then α, then β), in the same order.
    fn substep(&mut self, d: &Discretisation, u0: &[f64], u1: &[f64], pending: bool) {
        let a = 0.5 * d.h;
        let open = d.load.is_open();
        if open {
            // An open circuit interrupts the string current at once (an ideal switch). Within
            // a step every substep is open, so a pending update adds β·0 either way.
            self.state.i_s_a = 0.0;
        }
        let s = &mut self.state;
        let i_s = s.i_s_a;
        let mut g0 = -d.r_tot * i_s;
        let mut g_plus0 = 0.0;
        let states = s.i_f_a.iter_mut().zip(s.v_c_v.iter_mut());
        for ((c, (i_f, v_c)), (&u0k, &u1k)) in d.dg.iter().zip(states).zip(u0.iter().zip(u1)) {
            if c.cap {
                if pending {
                    *i_f += c.beta[0] * i_s;
                    *v_c += c.beta[1] * i_s;
                }
                let (i_f0, v_c0) = (*i_f, *v_c);
                g0 += v_c0 + c.r_d * (i_f0 - i_s);
                let rhs1 = c.l_f * i_f0 + a * (u0k - c.r_fd * i_f0 - v_c0 + c.r_d * i_s) + a * u1k;
                let rhs2 = c.c_f * v_c0 + a * (i_f0 - i_s);
                let m = &c.minv;
                let al_i = m[0] * rhs1 + m[1] * rhs2;
                let al_v = m[2] * rhs1 + m[3] * rhs2;
                *i_f = al_i;
                *v_c = al_v;
                g_plus0 += al_v + c.r_d * al_i;
            } else {
                if pending {
                    *i_f = i_s;
                }
                g0 += u0k;
                g_plus0 += u1k;
            }
        }
        s.i_s_a = if open {
            0.0
        } else if d.l_tot > 0.0 {
            (d.l_tot * i_s + a * g0 + a * g_plus0) / (d.l_tot - a * d.g1)
        } else {
            -g_plus0 / d.g1
        };
    }

    /// Completes the last substep's update (see [`Emt::substep`]).
    fn finish(&mut self, d: &Discretisation) {
        let s = &mut self.state;
        let i_s = s.i_s_a;
        let states = s.i_f_a.iter_mut().zip(s.v_c_v.iter_mut());
        for (c, (i_f, v_c)) in d.dg.iter().zip(states) {
            if c.cap {
                *i_f += c.beta[0] * i_s;
                *v_c += c.beta[1] * i_s;
            } else {
                *i_f = i_s;
            }
        }
    }

    /// The number of substeps for a step `dt_s`, their length, and the discretisation for them
    /// (taken out of `self.disc`: the caller puts it back).
    fn prepare(
        &mut self,
        dt_s: f64,
        load: &Load,
    ) -> Result<(usize, f64, Discretisation), CircuitError> {
        check_load(load)?;
        let m = (dt_s / self.h_max_s).ceil().max(1.0);
        if m > MAX_SUBSTEPS {
            return Err(CircuitError(format!(
                "step {dt_s} s would need more than {MAX_SUBSTEPS:e} internal steps of {} s",
                self.h_max_s
            )));
        }
        let m = m as usize;
        let h = dt_s / m as f64;
        let fresh = match &self.disc {
            Some(d) => d.h != h || d.load != *load,
            None => true,
        };
        if fresh {
            self.disc = Some(self.discretise(h, load)?);
        }
        Ok((m, h, self.disc.take().expect("set above")))
    }

    /// Advances by `dt_s` with inverter voltages given by `source(k, t)` for `t ∈ [0, dt_s]`
    /// from the start of the step (sampled at the substep ends).
    pub fn step_with(
        &mut self,
        dt_s: f64,
        load: &Load,
        mut source: impl FnMut(usize, f64) -> f64,
    ) -> Result<Outputs, CircuitError> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(CircuitError(format!("step {dt_s} s must be positive")));
        }
        let (m, h, d) = self.prepare(dt_s, load)?;
        let n = self.circuit.n();
        let mut u0: Vec<f64> = (0..n).map(|k| source(k, 0.0)).collect();
        let mut u1 = vec![0.0; n];
        for j in 1..=m {
            let t = if j == m { dt_s } else { j as f64 * h };
            for (k, u) in u1.iter_mut().enumerate() {
                *u = source(k, t);
            }
            self.substep(&d, &u0, &u1, j > 1);
            std::mem::swap(&mut u0, &mut u1);
        }
        self.finish(&d);
        let out = self.outputs(&d, &u0);
        self.disc = Some(d);
        Ok(out)
    }

    /// Advances by `dt_s` with the inverter voltages `u` held over the step.
    pub fn step(&mut self, dt_s: f64, load: &Load, u: &[f64]) -> Result<Outputs, CircuitError> {
        let mut out = Outputs {
            i_s_a: 0.0,
            v_out_v: Vec::new(),
            p_w: Vec::new(),
            v_pcc_v: 0.0,
        };
        self.step_into(dt_s, load, u, &mut out)?;
        Ok(out)
    }

    /// [`Emt::step`] into `out`, reusing its vectors: no allocation once they have the length
    /// n. The same arithmetic as [`Emt::step_with`] with a held source, so the same bits.
    /// After an error, the state and `out` are unchanged.
    pub fn step_into(
        &mut self,
        dt_s: f64,
        load: &Load,
        u: &[f64],
        out: &mut Outputs,
    ) -> Result<(), CircuitError> {
        if u.len() != self.circuit.n() {
            return Err(CircuitError(format!(
                "{} source voltages for {} DGs",
                u.len(),
                self.circuit.n()
            )));
        }
        if let Some(k) = u.iter().position(|x| !x.is_finite()) {
            return Err(CircuitError(format!(
                "DG {k}: source voltage is not finite"
            )));
        }
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(CircuitError(format!("step {dt_s} s must be positive")));
        }
        let (m, _, d) = self.prepare(dt_s, load)?;
        for j in 0..m {
            self.substep(&d, u, u, j > 0);
        }
        self.finish(&d);
        self.outputs_into(&d, u, out);
        self.disc = Some(d);
        Ok(())
    }

    fn outputs(&self, d: &Discretisation, u: &[f64]) -> Outputs {
        let mut out = Outputs {
            i_s_a: 0.0,
            v_out_v: Vec::with_capacity(u.len()),
            p_w: Vec::with_capacity(u.len()),
            v_pcc_v: 0.0,
        };
        self.outputs_into(d, u, &mut out);
        out
    }

    fn outputs_into(&self, d: &Discretisation, u: &[f64], out: &mut Outputs) {
        let s = &self.state;
        let open = d.load.is_open();
        let di_dt = if d.l_tot > 0.0 && !open {
            self.g(d, u) / d.l_tot
        } else {
            0.0
        };
        let n = self.circuit.n();
        out.v_out_v.resize(n, 0.0);
        out.p_w.resize(n, 0.0);
        for (k, b) in self.circuit.branches.iter().enumerate() {
            let v = if b.c_f_f > 0.0 {
                s.v_c_v[k] + b.r_d_ohm * (s.i_f_a[k] - s.i_s_a)
            } else {
                u[k] - b.r_f_ohm * s.i_s_a - b.l_f_h * di_dt
            };
            out.v_out_v[k] = v;
            out.p_w[k] = v * s.i_s_a;
        }
        out.i_s_a = s.i_s_a;
        // Open circuit: no current, so no drop on the lines; the PCC sees the sum.
        out.v_pcc_v = if open {
            out.v_out_v.iter().sum()
        } else {
            d.load.r_ohm * s.i_s_a + d.load.l_h * di_dt
        };
    }
}
