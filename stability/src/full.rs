//! The full closed loop, linearised numerically.
//!
//! The right-hand side is built from the code the simulations run, not re-derived: for a state
//! `x = [P_f(n), Q_f(n), δ(n)]` (plus `ψ_f(n)` with a phase-rate term, [`crate::extended`]),
//! [`Microgrid::close`] evaluates every DG's share `φ_i(I)` at the measured string current
//! ([`controller::DgLaw::share`]), sets `V_i = φ_i·V_PCC`, solves the network
//! ([`network::Circuit::solve_phasor`], filters, line resistance and inductance, reactances
//! at the DGs' mean frequency), feeds the measurements to each law's
//! [`controller::DgLaw::rates`] and iterates that algebraic loop to its fixed point. The rates
//! are `[dP_f/dt, dQ_f/dt, 2π·f, dψ_f/dt]`.
//!
//! The Jacobian is taken by central differences around the equilibrium with steps of
//! `1e-5·S_base` for powers and `1e-5` rad for angles (truncation error ~1e-10 relative,
//! rounding ~1e-10), which resolves the slow modes to better than 1e-7 relative.
//! Differences from the paper's model: `φ_i` (so `V_i` and the gain `h/φ_i`) follows `I`, the
//! reactances follow the frequency (so `P_f` moves the powers), and the filter states enter
//! exactly as the core law integrates them. The dispatch curves are piecewise linear in `I`,
//! so at a breakpoint the derivative is the mean of the two one-sided ones.

use nalgebra::DMatrix;
use network::Load;
use std::f64::consts::TAU;

use crate::equilibrium::OperatingPoint;
use crate::system::{LoopState, Microgrid, OmegaMode};
use crate::Error;

/// Which frequency the network's reactances see in the full model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NetworkFrequency {
    /// The DGs' mean frequency, as in the simulations.
    #[default]
    MeanOfDgs,
    /// Held at the operating point's (as the paper's model does).
    Held,
}

/// Options of the numerical linearisation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FullOptions {
    pub frequency: NetworkFrequency,
    /// Central-difference step: this times `S_base` for powers, this in rad for angles.
    pub rel_step: f64,
}

impl Default for FullOptions {
    fn default() -> Self {
        FullOptions {
            frequency: NetworkFrequency::MeanOfDgs,
            rel_step: 1e-5,
        }
    }
}

/// The right-hand side `dx/dt` of the closed loop at `x` (layout: see the module docs).
/// `guess` is a starting point `(I, ω)` for the algebraic loop.
pub fn full_rhs(
    sys: &Microgrid,
    load: &Load,
    x: &[f64],
    omega: OmegaMode,
    guess: (f64, f64),
) -> Result<Vec<f64>, Error> {
    let n = sys.n();
    let spd = sys.states_per_dg();
    if x.len() != spd * n {
        return Err(Error::Request(format!(
            "state has {} entries, {} expected for {n} DGs",
            x.len(),
            spd * n
        )));
    }
    let st = LoopState {
        p_f: Some(&x[..n]),
        q_f: Some(&x[n..2 * n]),
        delta_rad: &x[2 * n..3 * n],
        psi_f: (spd == 4).then(|| &x[3 * n..4 * n]),
    };
    let pt = sys.close(&st, load, omega, guess)?;
    let mut dx = Vec::with_capacity(spd * n);
    dx.extend(&pt.dp_f);
    dx.extend(&pt.dq_f);
    dx.extend(pt.f_hz.iter().map(|f| TAU * f));
    if spd == 4 {
        dx.extend(&pt.dpsi_f);
    }
    Ok(dx)
}

/// A numerical state matrix.
#[derive(Clone, Debug)]
pub struct Linearisation {
    pub a: DMatrix<f64>,
    /// `‖A·r‖ / (‖A‖·‖r‖)` (max norms) for the common phase shift `r = [0, 0, 1, 0]`:
    /// how exactly the numerical Jacobian keeps the rotational symmetry.
    pub rotation_residual: f64,
    /// Largest `|dx/dt|` of the frequency-free part at the equilibrium (`P − P_f`, …): the
    /// equilibrium's accuracy, in the state's units per second.
    pub equilibrium_residual: f64,
}

/// The common-phase-shift direction `[0(2n), 1(n), 0…]` in a state of `dim` entries.
pub fn rotation_vector(n: usize, dim: usize) -> Vec<f64> {
    let mut r = vec![0.0; dim];
    r[2 * n..3 * n].iter_mut().for_each(|x| *x = 1.0);
    r
}

/// `‖A r‖∞ / (‖A‖∞ ‖r‖∞)` for the rotation vector.
pub fn rotation_residual(a: &DMatrix<f64>, n: usize) -> f64 {
    let r = rotation_vector(n, a.nrows());
    let mut worst: f64 = 0.0;
    let mut norm: f64 = 0.0;
    for i in 0..a.nrows() {
        let row = a.row(i);
        let s: f64 = (0..a.ncols()).map(|j| row[j] * r[j]).sum();
        worst = worst.max(s.abs());
        norm = norm.max(row.iter().map(|x| x.abs()).sum());
    }
    if norm > 0.0 {
        worst / norm
    } else {
        0.0
    }
}

/// The full model's state matrix at an operating point, by central differences.
pub fn full_matrix(
    sys: &Microgrid,
    op: &OperatingPoint,
    opts: &FullOptions,
) -> Result<Linearisation, Error> {
    let n = sys.n();
    let spd = sys.states_per_dg();
    let dim = spd * n;
    let load = op.load();
    let omega = match opts.frequency {
        NetworkFrequency::MeanOfDgs => OmegaMode::MeanOfDgs,
        NetworkFrequency::Held => OmegaMode::Fixed(op.omega_rad_s),
    };
    if !(opts.rel_step.is_finite() && opts.rel_step > 0.0 && opts.rel_step < 0.1) {
        return Err(Error::Request(format!(
            "difference step {} must be in (0, 0.1)",
            opts.rel_step
        )));
    }
    let guess = (op.i_a, op.omega_rad_s);
    let x0 = op.state(spd == 4);
    let f0 = full_rhs(sys, &load, &x0, omega, guess)?;
    let s_base = sys.cfg().grid.s_base_va;
    let mut a = DMatrix::zeros(dim, dim);
    let mut x = x0.clone();
    for j in 0..dim {
        let h = if j < 2 * n {
            opts.rel_step * s_base
        } else {
            opts.rel_step
        };
        x[j] = x0[j] + h;
        let fp = full_rhs(sys, &load, &x, omega, guess)?;
        x[j] = x0[j] - h;
        let fm = full_rhs(sys, &load, &x, omega, guess)?;
        x[j] = x0[j];
        for i in 0..dim {
            a[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    let eq_res = f0[..2 * n]
        .iter()
        .chain(f0[3 * n..].iter())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    Ok(Linearisation {
        rotation_residual: rotation_residual(&a, n),
        a,
        equilibrium_residual: eq_res,
    })
}
