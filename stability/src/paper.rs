//! The paper's small-signal model, eqs. (21)–(26), as corrected in `docs/design.md` §5.2 (the paper's errors: §11.3).
//!
//! State `X = [ΔP_f(n), ΔQ_f(n), Δδ(n)]` (W, var, rad):
//!
//! ```text
//!     ⎡ −w_c·I     0       w_c·T_Pδ ⎤
//! A = ⎢   0      −w_c·I    w_c·T_Qδ ⎥      T_δ = (2π·h/S_base)·T_φ,  T_φ = diag(1/φ_i)
//!     ⎣  T_δ       0          0     ⎦
//! ```
//!
//! Corrections to the printed eq. (26): the lower-left block is `h·T_φ` as eq. (23) says (the
//! paper writes an undefined `T_δ`), with the `2π/S_base` of our units (`f` in Hz, `h` in Hz
//! per unit of `S_base`, `dδ/dt = 2π f`, so `Δδ̇_i = 2π·h/(φ_i·S_base)·ΔP_i,f`); and the upper
//! blocks carry the factor `w_c` of eqs. (21)–(22), which eq. (26) drops.
//!
//! Like the paper, the model holds `φ_i` (hence `V_i = φ_i·V_PCC` and the gains `h/φ_i`) and
//! the network frequency at their operating-point values; only the phases move the powers.
//! `T_Pδ = ∂P_i/∂δ_j` and `T_Qδ = ∂Q_i/∂δ_j` are analytic derivatives of the phasor network
//! (eqs. 3–7 generalised: each DG's filter as its Thevenin equivalent `k_i`, `Z_th,i`
//! ([`network::Circuit::thevenin`]), line `R + jωL`, load `R + jωL`):
//!
//! ```text
//! E_j = k_j V_j e^{jδ_j},  Z = Z_load + Σ (Z_th,k + Z_line,k),  I = Σ E_j / Z
//! V_o,i = E_i − Z_th,i I,  S_i = V_o,i · conj(I)
//! ∂I/∂δ_j = j E_j / Z
//! ∂S_i/∂δ_j = (δ_ij · j E_i − Z_th,i ∂I/∂δ_j) · conj(I) + V_o,i · conj(∂I/∂δ_j)
//! ```
//!
//! (checked against central differences of `solve_phasor` in the tests).

use nalgebra::DMatrix;
use num_complex::Complex64;
use std::f64::consts::TAU;

use crate::equilibrium::OperatingPoint;
use crate::system::Microgrid;

/// `(T_Pδ, T_Qδ)` at an operating point: `∂P_i/∂δ_j` (W/rad) and `∂Q_i/∂δ_j` (var/rad).
pub fn power_sensitivities(sys: &Microgrid, op: &OperatingPoint) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = sys.n();
    let c = sys.circuit();
    let w = op.omega_rad_s;
    let j = Complex64::new(0.0, 1.0);
    let mut z = Complex64::new(op.load_r_ohm, w * op.load_l_h);
    let mut e = Vec::with_capacity(n);
    let mut z_th = Vec::with_capacity(n);
    for k in 0..n {
        let th = sys.thevenin(k, w);
        let b = &c.branches[k];
        e.push(th.k * Complex64::from_polar(op.v_rms[k], op.delta_rad[k]));
        z_th.push(th.z_th);
        z += th.z_th + Complex64::new(b.r_line_ohm, w * b.l_line_h);
    }
    let i: Complex64 = e.iter().sum::<Complex64>() / z;
    let ic = i.conj();
    let di: Vec<Complex64> = e.iter().map(|ek| j * ek / z).collect();
    let mut tp = DMatrix::zeros(n, n);
    let mut tq = DMatrix::zeros(n, n);
    for a in 0..n {
        let vo = e[a] - z_th[a] * i;
        for b in 0..n {
            let mut dv = -z_th[a] * di[b];
            if a == b {
                dv += j * e[a];
            }
            let ds = dv * ic + vo * di[b].conj();
            tp[(a, b)] = ds.re;
            tq[(a, b)] = ds.im;
        }
    }
    (tp, tq)
}

/// The gains `2π·h/(max(φ_i, φ_min)·S_base)` of the phase equation, rad/s per W.
pub fn phase_gains(sys: &Microgrid, op: &OperatingPoint) -> Vec<f64> {
    sys.laws()
        .iter()
        .zip(&op.phi)
        .map(|(l, &phi)| TAU * l.gain(phi))
        .collect()
}

/// The paper's state matrix `A` (3n × 3n) at an operating point.
pub fn paper_matrix(sys: &Microgrid, op: &OperatingPoint) -> DMatrix<f64> {
    let n = sys.n();
    let w_c = sys.cfg().grid.w_c_rad_s;
    let (tp, tq) = power_sensitivities(sys, op);
    let g = phase_gains(sys, op);
    let mut a = DMatrix::zeros(3 * n, 3 * n);
    for i in 0..n {
        a[(i, i)] = -w_c;
        a[(n + i, n + i)] = -w_c;
        a[(2 * n + i, i)] = g[i];
        for k in 0..n {
            a[(i, 2 * n + k)] = w_c * tp[(i, k)];
            a[(n + i, 2 * n + k)] = w_c * tq[(i, k)];
        }
    }
    a
}

/// The `n × n` matrix `M = diag(2π h/(φ_i S_base)) · T_Pδ` whose eigenvalues `μ` give the
/// paper model's spectrum: the `ΔQ_f` block contributes `−w_c` n times (nothing depends on
/// `ΔQ_f`), and each `μ` the two roots of `λ² + w_c λ − w_c μ = 0` (eliminate `ΔP_f =
/// w_c/(λ + w_c)·T_Pδ Δδ` from `λΔδ = T_δ ΔP_f`). That is `n × n` instead of `3n × 3n`.
pub fn reduced_matrix(sys: &Microgrid, op: &OperatingPoint) -> DMatrix<f64> {
    let (tp, _) = power_sensitivities(sys, op);
    let g = phase_gains(sys, op);
    let mut m = tp;
    for (i, gi) in g.iter().enumerate() {
        m.row_mut(i).scale_mut(*gi);
    }
    m
}

/// The two roots of `λ² + w_c λ − w_c μ = 0`, computed without cancellation: the fast one
/// `(−w_c − √(w_c² + 4 w_c μ))/2` and the slow one from the product of the roots `−w_c μ`.
pub fn lift_mu(w_c: f64, mu: Complex64) -> [Complex64; 2] {
    let d = (Complex64::new(w_c * w_c, 0.0) + 4.0 * w_c * mu).sqrt();
    // Choose the sign that adds magnitudes: Re(d) ≥ 0 for the principal root.
    let fast = -(Complex64::new(w_c, 0.0) + d) / 2.0;
    let slow = if fast.norm() > 0.0 {
        -w_c * mu / fast
    } else {
        Complex64::new(0.0, 0.0)
    };
    [fast, slow]
}
