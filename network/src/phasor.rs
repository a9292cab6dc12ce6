//! Quasi-static phasor solution of the string (eqs. 3–7 with filters and line resistance).

use crate::{check_load, Circuit, CircuitError, Load};
use num_complex::Complex64;

/// The steady AC state of the string for given source phasors.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// String current phasor, A RMS.
    pub i: Complex64,
    /// `|I|`, A RMS.
    pub i_rms_a: f64,
    /// Each DG's output-terminal voltage phasor, V RMS.
    pub v_out: Vec<Complex64>,
    /// Each DG's active and reactive power at its terminals, W and var.
    pub p_w: Vec<f64>,
    pub q_var: Vec<f64>,
    /// Load voltage phasor, V RMS.
    pub v_pcc: Complex64,
    /// Power drawn by the load, W and var.
    pub p_load_w: f64,
    pub q_load_var: f64,
}

/// A DG as seen from its output terminals at one frequency: `V_o = k·V_inv − Z_th·I`.
#[derive(Clone, Copy, Debug)]
pub struct Thevenin {
    pub k: Complex64,
    pub z_th: Complex64,
}

impl Circuit {
    /// The Thevenin equivalent of DG `i`'s filter at angular frequency `omega`.
    pub fn thevenin(&self, i: usize, omega: f64) -> Thevenin {
        let b = &self.branches[i];
        let z_l = Complex64::new(b.r_f_ohm, omega * b.l_f_h);
        if b.c_f_f > 0.0 {
            let z_c = Complex64::new(b.r_d_ohm, -1.0 / (omega * b.c_f_f));
            let s = z_l + z_c;
            Thevenin {
                k: z_c / s,
                z_th: z_l * z_c / s,
            }
        } else {
            Thevenin {
                k: Complex64::new(1.0, 0.0),
                z_th: z_l,
            }
        }
    }

    /// Solves the string for inverter voltages `v_rms[i]∠theta_rad[i]` at angular frequency
    /// `omega_rad_s` (reactances at that frequency).
    pub fn solve_phasor(
        &self,
        v_rms: &[f64],
        theta_rad: &[f64],
        omega_rad_s: f64,
        load: &Load,
    ) -> Result<Solution, CircuitError> {
        let n = self.n();
        if v_rms.len() != n || theta_rad.len() != n {
            return Err(CircuitError(format!(
                "{} amplitudes and {} phases for {n} DGs",
                v_rms.len(),
                theta_rad.len()
            )));
        }
        if !(omega_rad_s.is_finite() && omega_rad_s > 0.0) {
            return Err(CircuitError(format!(
                "angular frequency {omega_rad_s} rad/s must be positive"
            )));
        }
        check_load(load)?;
        if let Some(k) = (0..n).find(|&k| !(v_rms[k].is_finite() && theta_rad[k].is_finite())) {
            return Err(CircuitError(format!(
                "DG {k}: source voltage or phase is not finite"
            )));
        }
        let z_load = Complex64::new(load.r_ohm, omega_rad_s * load.l_h);
        let mut z = z_load;
        let mut e = Complex64::new(0.0, 0.0);
        let th: Vec<Thevenin> = (0..n).map(|k| self.thevenin(k, omega_rad_s)).collect();
        let mut src = Vec::with_capacity(n);
        for (k, b) in self.branches.iter().enumerate() {
            let v = Complex64::from_polar(v_rms[k], theta_rad[k]) * th[k].k;
            src.push(v);
            e += v;
            z += th[k].z_th + Complex64::new(b.r_line_ohm, omega_rad_s * b.l_line_h);
        }
        if load.is_open() {
            // No current: every DG shows its open-circuit voltage, the PCC their sum.
            return Ok(Solution {
                i: Complex64::new(0.0, 0.0),
                i_rms_a: 0.0,
                p_w: vec![0.0; n],
                q_var: vec![0.0; n],
                v_out: src,
                v_pcc: e,
                p_load_w: 0.0,
                q_load_var: 0.0,
            });
        }
        if z.norm() == 0.0 {
            return Err(CircuitError(
                "the string has zero impedance (short circuit with no line or filter)".into(),
            ));
        }
        let i = e / z;
        let v_out: Vec<Complex64> = (0..n).map(|k| src[k] - th[k].z_th * i).collect();
        let s: Vec<Complex64> = v_out.iter().map(|v| v * i.conj()).collect();
        let i2 = i.norm_sqr();
        Ok(Solution {
            i,
            i_rms_a: i.norm(),
            p_w: s.iter().map(|s| s.re).collect(),
            q_var: s.iter().map(|s| s.im).collect(),
            v_out,
            v_pcc: z_load * i,
            p_load_w: load.r_ohm * i2,
            q_load_var: omega_rad_s * load.l_h * i2,
        })
    }
}
