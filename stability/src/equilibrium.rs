//! The synchronous operating point: all DGs at one frequency with their filters settled.
//!
//! At an equilibrium `P_i,f = P_i`, `Q_i,f = Q_i` and every `f_i = f_min + h/φ_i · P_i/S_base`
//! is the same, i.e. `P_i/φ_i` is equal for all DGs. With the filters' losses (and unequal
//! filters) that does not happen with all phases equal, so the phases are solved for: Newton's
//! method on `δ_2 … δ_n` (`δ_1 = 0`, the rotational freedom) with the residuals `f_k − f_1`,
//! each evaluation being the closed loop's algebra ([`Microgrid::close`]: `φ(I)`, the network at
//! the mean frequency, settled filters). The Jacobian is taken by central differences.

use nalgebra::{DMatrix, DVector};
use network::Load;
use serde::Serialize;

use crate::system::{LoopPoint, LoopState, Microgrid, OmegaMode};
use crate::Error;

/// Newton stops when every `|f_k − f_1|` is below this, Hz.
pub const EQ_TOL_HZ: f64 = 1e-11;

/// A synchronous equilibrium.
#[derive(Clone, Debug, Serialize)]
pub struct OperatingPoint {
    /// The load, series R–L.
    pub load_r_ohm: f64,
    pub load_l_h: f64,
    /// Phase of each DG's voltage reference, rad (`δ_1 = 0`).
    pub delta_rad: Vec<f64>,
    /// Common frequency, Hz, and the network's angular frequency `2π f`, rad/s.
    pub f_hz: f64,
    pub omega_rad_s: f64,
    /// String current, A RMS.
    pub i_a: f64,
    /// Shares `φ_i(I)` and voltage references `φ_i·V_PCC`, V RMS.
    pub phi: Vec<f64>,
    pub v_rms: Vec<f64>,
    /// Each DG's active and reactive power at its terminals, W and var.
    pub p_w: Vec<f64>,
    pub q_var: Vec<f64>,
    /// Each DG's power angle `atan2(Q_i, P_i)`, rad.
    pub psi_rad: Vec<f64>,
    /// `Σ P_i`, W; power drawn by the load, W and var.
    pub p_total_w: f64,
    pub p_load_w: f64,
    pub q_load_var: f64,
    /// Newton iterations and the final `max |f_k − f_1|`, Hz.
    pub newton_iterations: usize,
    pub residual_hz: f64,
}

impl OperatingPoint {
    pub fn load(&self) -> Load {
        Load {
            r_ohm: self.load_r_ohm,
            l_h: self.load_l_h,
        }
    }

    /// The state `[P_f(n), Q_f(n), δ(n)]` (and `ψ_f(n)` when `with_psi`) at this point.
    pub fn state(&self, with_psi: bool) -> Vec<f64> {
        let mut x = Vec::with_capacity(4 * self.p_w.len());
        x.extend(&self.p_w);
        x.extend(&self.q_var);
        x.extend(&self.delta_rad);
        if with_psi {
            x.extend(&self.psi_rad);
        }
        x
    }
}

fn settled<'a>(delta: &'a [f64]) -> LoopState<'a> {
    LoopState {
        p_f: None,
        q_f: None,
        delta_rad: delta,
        psi_f: None,
    }
}

fn residual(pt: &LoopPoint) -> Vec<f64> {
    pt.f_hz[1..].iter().map(|f| f - pt.f_hz[0]).collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Newton's method on the phases `δ_2 … δ_n` from `delta0`: steps limited to 0.3 rad, and
/// given up as soon as the residual stops falling (the caller then shortens its
/// continuation step). Returns the phases, the loop point and the iterations used.
fn newton(
    sys: &Microgrid,
    load: &Load,
    delta0: &[f64],
) -> Result<(Vec<f64>, LoopPoint, usize), Error> {
    let n = sys.n();
    let eval =
        |d: &[f64], guess: (f64, f64)| sys.close(&settled(d), load, OmegaMode::MeanOfDgs, guess);
    let mut delta = delta0.to_vec();
    let mut pt = eval(&delta, (0.0, sys.plant().omega_nom()))?;
    let mut norm = max_abs(&residual(&pt));
    const MAX_IT: usize = 40;
    const H_DELTA: f64 = 1e-6;
    const MAX_STEP_RAD: f64 = 0.3;
    let mut it = 0;
    let mut worse = 0;
    while norm > EQ_TOL_HZ {
        it += 1;
        if it > MAX_IT || worse >= 3 {
            return Err(Error::NoEquilibrium(format!(
                "Newton's method on the phases stalled at max |f_k − f_1| = {norm:.3e} Hz"
            )));
        }
        let guess = (pt.i_a, pt.omega_rad_s);
        let m = n - 1;
        let mut jac = DMatrix::<f64>::zeros(m, m);
        let mut d = delta.clone();
        for j in 0..m {
            d[j + 1] = delta[j + 1] + H_DELTA;
            let rp = residual(&eval(&d, guess)?);
            d[j + 1] = delta[j + 1] - H_DELTA;
            let rm = residual(&eval(&d, guess)?);
            d[j + 1] = delta[j + 1];
            for i in 0..m {
                jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * H_DELTA);
            }
        }
        let rhs = -DVector::from_vec(residual(&pt));
        let mut step = jac.lu().solve(&rhs).ok_or_else(|| {
            Error::NoEquilibrium(
                "singular phase Jacobian: the frequency differences do not depend on the \
                 phases independently"
                    .into(),
            )
        })?;
        let big = step.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        if big > MAX_STEP_RAD {
            step *= MAX_STEP_RAD / big;
        }
        for k in 1..n {
            delta[k] += step[k - 1];
        }
        pt = eval(&delta, guess)?;
        let n_new = max_abs(&residual(&pt));
        if n_new >= norm {
            if norm <= 1e3 * EQ_TOL_HZ {
                // At the rounding floor.
                norm = n_new.min(norm);
                break;
            }
            worse += 1;
        } else {
            worse = 0;
        }
        norm = n_new;
    }
    if norm > 1e3 * EQ_TOL_HZ {
        return Err(Error::NoEquilibrium(format!(
            "the phases could not be settled (max |f_k − f_1| = {norm:.3e} Hz)"
        )));
    }
    Ok((delta, pt, it))
}

/// Finds the synchronous equilibrium of `sys` at `load`.
///
/// Without resistive losses in the DGs' filters every `P_i` is proportional to `V_i ∝ φ_i`
/// when the phases are equal, so the equilibrium is at (or, with unequal filters, near)
/// `δ = 0`. The filters' resistances (`R_f`, `R_d`) take the same loss from every DG whatever
/// its share, so `P_i/φ_i` differ at equal phases and the equilibrium has phase differences
/// that can be large (tenths of a radian under resistive loads, where the powers depend on
/// the phases only weakly). It is found by continuation: Newton's method at the lossless
/// circuit from `δ = 0`, then with the filter resistances scaled up step by step to their
/// values, each from the last solution. This follows the synchronous branch whether it is
/// stable or not (stability is the eigenvalues' business), and if the branch ends at a fold
/// before the full losses are reached there is no such equilibrium: that is the error then.
pub fn equilibrium(sys: &Microgrid, load: &Load) -> Result<OperatingPoint, Error> {
    network::check_load(load)?;
    let n = sys.n();
    let cfg = sys.cfg();
    let probe = sys.close(
        &settled(&vec![0.0; n]),
        load,
        OmegaMode::MeanOfDgs,
        (0.0, sys.plant().omega_nom()),
    )?;
    if let Some(k) = (0..n).find(|&k| probe.phi[k] <= 1e-12) {
        return Err(Error::NoEquilibrium(format!(
            "DG {} ({}) has a zero share at this load (φ = {}, I = {:.4} A): its voltage is \
             zero, its phase moves no power, and the frequency law cannot settle it",
            k + 1,
            cfg.dg[k].name,
            probe.phi[k],
            probe.i_a
        )));
    }
    let lossy = sys
        .circuit()
        .branches
        .iter()
        .any(|b| b.r_f_ohm > 0.0 || b.r_d_ohm > 0.0);
    let mut delta = vec![0.0; n];
    let mut iterations = 0;
    let mut s: f64 = if lossy { 0.0 } else { 1.0 };
    let mut ds: f64 = 1.0;
    let mut last = None;
    let mut prev: Option<(f64, Vec<f64>)> = None;
    loop {
        let s_try = if last.is_none() { s } else { (s + ds).min(1.0) };
        let scaled = sys.with_filter_loss_scale(s_try);
        // Secant predictor from the last two points of the branch.
        let start: Vec<f64> = match (&prev, &last) {
            (Some((s0, d0)), Some(_)) if s > *s0 => (0..n)
                .map(|k| delta[k] + (delta[k] - d0[k]) * (s_try - s) / (s - s0))
                .collect(),
            _ => delta.clone(),
        };
        match newton(&scaled, load, &start) {
            Ok((d, pt, it)) => {
                iterations += it;
                prev = Some((s, delta.clone()));
                delta = d;
                s = s_try;
                let done = s >= 1.0;
                last = Some(pt);
                if done {
                    break;
                }
                ds = (ds * 2.0).min(1.0);
            }
            Err(e) => {
                if last.is_none() {
                    return Err(Error::NoEquilibrium(format!(
                        "none even without filter losses at R = {} Ω, L = {} H ({e})",
                        load.r_ohm, load.l_h
                    )));
                }
                ds *= 0.25;
                if ds < 1e-3 {
                    return Err(Error::NoEquilibrium(format!(
                        "the synchronous branch ends (a fold) at {:.1} % of the filter \
                         resistances at R = {} Ω, L = {} H: with the full losses the DGs \
                         cannot share in proportion to φ at one frequency",
                        100.0 * s,
                        load.r_ohm,
                        load.l_h
                    )));
                }
            }
        }
    }
    let pt = last.ok_or_else(|| Error::NoEquilibrium("no point found".into()))?;
    let norm = max_abs(&residual(&pt));
    let g = &cfg.grid;
    let f = pt.f_hz.iter().sum::<f64>() / n as f64;
    if !(f >= g.f_min_hz && f <= g.f_max_hz) {
        return Err(Error::NoEquilibrium(format!(
            "the synchronous frequency would be {f:.4} Hz, outside [{}, {}] Hz: the frequency \
             law saturates at this load (Σ P = {:.1} W)",
            g.f_min_hz,
            g.f_max_hz,
            pt.sol.p_w.iter().sum::<f64>()
        )));
    }
    let sol = &pt.sol;
    Ok(OperatingPoint {
        load_r_ohm: load.r_ohm,
        load_l_h: load.l_h,
        delta_rad: delta,
        f_hz: f,
        omega_rad_s: pt.omega_rad_s,
        i_a: pt.i_a,
        phi: pt.phi.clone(),
        v_rms: pt.v_rms.clone(),
        p_w: sol.p_w.clone(),
        q_var: sol.q_var.clone(),
        psi_rad: sol
            .p_w
            .iter()
            .zip(&sol.q_var)
            .map(|(p, q)| q.atan2(*p))
            .collect(),
        p_total_w: sol.p_w.iter().sum(),
        p_load_w: sol.p_load_w,
        q_load_var: sol.q_load_var,
        newton_iterations: iterations,
        residual_hz: norm,
    })
}
