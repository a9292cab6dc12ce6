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
    /// Per DG with a capacitor: `M⁻¹` (row-major 2×2) and `β = M⁻¹·[a R_d, −a]`.
    minv: Vec<[f64; 4]>,
    beta: Vec<[f64; 2]>,
    /// `Σ (β_v + R_d β_i) − Σ R_d − R_tot`: d g(x⁺) / d i_s⁺.
    g1: f64,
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
        let mut minv = Vec::with_capacity(self.circuit.n());
        let mut beta = Vec::with_capacity(self.circuit.n());
        let mut g1 = 0.0;
        for b in &self.circuit.branches {
            l_tot += b.l_line_h;
            r_tot += b.r_line_ohm;
            if b.c_f_f > 0.0 {
                let m11 = b.l_f_h + a * (b.r_f_ohm + b.r_d_ohm);
                let det = m11 * b.c_f_f + a * a;
                let mi = [b.c_f_f / det, -a / det, a / det, m11 / det];
                let bi = [
                    mi[0] * a * b.r_d_ohm - mi[1] * a,
                    mi[2] * a * b.r_d_ohm - mi[3] * a,
                ];
                g1 += bi[1] + b.r_d_ohm * bi[0] - b.r_d_ohm;
                minv.push(mi);
                beta.push(bi);
            } else {
                l_tot += b.l_f_h;
                r_tot += b.r_f_ohm;
                minv.push([0.0; 4]);
                beta.push([0.0; 2]);
            }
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
            minv,
            beta,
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

    fn substep(&mut self, d: &Discretisation, u0: &[f64], u1: &[f64]) {
        let a = 0.5 * d.h;
        let open = d.load.is_open();
        if open {
            // An open circuit interrupts the string current at once (an ideal switch).
            self.state.i_s_a = 0.0;
        }
        let g0 = if open { 0.0 } else { self.g(d, u0) };
        let s = &mut self.state;
        let i_s = s.i_s_a;
        let mut g_plus0 = 0.0;
        // α per DG, kept in place: (i_f, v_c) ← α, then + β·i_s⁺ below.
        for (k, b) in self.circuit.branches.iter().enumerate() {
            if b.c_f_f > 0.0 {
                let (i_f, v_c) = (s.i_f_a[k], s.v_c_v[k]);
                let rhs1 = b.l_f_h * i_f
                    + a * (u0[k] - (b.r_f_ohm + b.r_d_ohm) * i_f - v_c + b.r_d_ohm * i_s)
                    + a * u1[k];
                let rhs2 = b.c_f_f * v_c + a * (i_f - i_s);
                let m = &d.minv[k];
                let al_i = m[0] * rhs1 + m[1] * rhs2;
                let al_v = m[2] * rhs1 + m[3] * rhs2;
                s.i_f_a[k] = al_i;
                s.v_c_v[k] = al_v;
                g_plus0 += al_v + b.r_d_ohm * al_i;
            } else {
                g_plus0 += u1[k];
            }
        }
        let i_new = if open {
            0.0
        } else if d.l_tot > 0.0 {
            (d.l_tot * i_s + a * g0 + a * g_plus0) / (d.l_tot - a * d.g1)
        } else {
            -g_plus0 / d.g1
        };
        for (k, b) in self.circuit.branches.iter().enumerate() {
            if b.c_f_f > 0.0 {
                s.i_f_a[k] += d.beta[k][0] * i_new;
                s.v_c_v[k] += d.beta[k][1] * i_new;
            } else {
                s.i_f_a[k] = i_new;
            }
        }
        s.i_s_a = i_new;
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
        let d = self.disc.take().expect("set above");
        let n = self.circuit.n();
        let mut u0: Vec<f64> = (0..n).map(|k| source(k, 0.0)).collect();
        let mut u1 = vec![0.0; n];
        for j in 1..=m {
            let t = if j == m { dt_s } else { j as f64 * h };
            for (k, u) in u1.iter_mut().enumerate() {
                *u = source(k, t);
            }
            self.substep(&d, &u0, &u1);
            std::mem::swap(&mut u0, &mut u1);
        }
        let out = self.outputs(&d, &u0);
        self.disc = Some(d);
        Ok(out)
    }

    /// Advances by `dt_s` with the inverter voltages `u` held over the step.
    pub fn step(&mut self, dt_s: f64, load: &Load, u: &[f64]) -> Result<Outputs, CircuitError> {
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
        self.step_with(dt_s, load, |k, _| u[k])
    }

    fn outputs(&self, d: &Discretisation, u: &[f64]) -> Outputs {
        let s = &self.state;
        let open = d.load.is_open();
        let di_dt = if d.l_tot > 0.0 && !open {
            self.g(d, u) / d.l_tot
        } else {
            0.0
        };
        let v_out_v: Vec<f64> = self
            .circuit
            .branches
            .iter()
            .enumerate()
            .map(|(k, b)| {
                if b.c_f_f > 0.0 {
                    s.v_c_v[k] + b.r_d_ohm * (s.i_f_a[k] - s.i_s_a)
                } else {
                    u[k] - b.r_f_ohm * s.i_s_a - b.l_f_h * di_dt
                }
            })
            .collect();
        // Open circuit: no current, so no drop on the lines; the PCC sees the sum.
        let v_pcc_v = if open {
            v_out_v.iter().sum()
        } else {
            d.load.r_ohm * s.i_s_a + d.load.l_h * di_dt
        };
        Outputs {
            i_s_a: s.i_s_a,
            p_w: v_out_v.iter().map(|v| v * s.i_s_a).collect(),
            v_out_v,
            v_pcc_v,
        }
    }
}
