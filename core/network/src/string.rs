//! The string as a co-simulation unit sees it: inputs held over a step, outputs at its end,
//! in either fidelity. The network FMU and the native simulation both run this code, so they
//! give the same numbers.

use crate::emt::{self, Emt};
use crate::phasor::Solution;
use crate::{Circuit, CircuitError, Load};
use controller::FrontEndState;
use num_complex::Complex64;
use std::f64::consts::SQRT_2;

/// Network fidelity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fidelity {
    /// Quasi-static phasors at the mean of the DGs' frequencies.
    Phasor,
    /// Instantaneous values (trapezoidal integration in substeps).
    Emt,
}

impl Fidelity {
    pub fn name(self) -> &'static str {
        match self {
            Fidelity::Phasor => "phasor",
            Fidelity::Emt => "emt",
        }
    }
}

/// What the DGs and the master give the string (all slices of length n).
#[derive(Clone, Copy, Debug)]
pub struct NetInputs<'a> {
    /// Phasor fidelity: RMS amplitude, V, and phase, rad, of each DG's reference.
    pub v_rms: &'a [f64],
    pub theta_rad: &'a [f64],
    /// Each DG's angular frequency, rad/s: the reactances (phasor) and the meters (EMT) use
    /// their mean.
    pub omega_rad_s: &'a [f64],
    /// EMT fidelity: each DG's instantaneous reference, V.
    pub v_inst: &'a [f64],
    pub load: Load,
}

/// What the string gives back.
#[derive(Debug, Default, PartialEq)]
pub struct NetOutputs {
    /// String current, A RMS (EMT: from a SOGI meter tuned to the mean frequency).
    pub i_rms_a: f64,
    /// Instantaneous string current, A.
    pub i_inst_a: f64,
    /// Each DG's active and reactive power at its terminals, W and var (EMT: meters).
    pub p_w: Vec<f64>,
    pub q_var: Vec<f64>,
    /// Each DG's instantaneous terminal voltage, V.
    pub v_out_inst_v: Vec<f64>,
    /// Each DG's instantaneous filter inductor current, A (what a double loop's inner loop
    /// measures; the string current for a DG without a capacitor).
    pub i_f_inst_a: Vec<f64>,
    /// PCC (load) voltage, RMS and instantaneous, V.
    pub v_pcc_rms_v: f64,
    pub v_pcc_inst_v: f64,
    /// Load power, W and var.
    pub p_load_w: f64,
    pub q_load_var: f64,
}

impl Clone for NetOutputs {
    fn clone(&self) -> Self {
        NetOutputs {
            p_w: self.p_w.clone(),
            q_var: self.q_var.clone(),
            v_out_inst_v: self.v_out_inst_v.clone(),
            i_f_inst_a: self.i_f_inst_a.clone(),
            ..*self
        }
    }

    /// Field by field, reusing the vectors' allocations (a network FMU copies its outputs
    /// every step).
    fn clone_from(&mut self, o: &Self) {
        self.i_rms_a = o.i_rms_a;
        self.i_inst_a = o.i_inst_a;
        self.p_w.clone_from(&o.p_w);
        self.q_var.clone_from(&o.q_var);
        self.v_out_inst_v.clone_from(&o.v_out_inst_v);
        self.i_f_inst_a.clone_from(&o.i_f_inst_a);
        self.v_pcc_rms_v = o.v_pcc_rms_v;
        self.v_pcc_inst_v = o.v_pcc_inst_v;
        self.p_load_w = o.p_load_w;
        self.q_load_var = o.q_load_var;
    }
}

/// The string in one fidelity, with its state.
#[derive(Clone, Debug)]
pub struct StringModel {
    circuit: Circuit,
    fidelity: Fidelity,
    emt: Option<Emt>,
    meters: Vec<FrontEndState<f64>>,
    load_meter: FrontEndState<f64>,
    pcc_meter: FrontEndState<f64>,
    out: NetOutputs,
    /// Scratch of the last step in each fidelity (kept so that a step allocates nothing).
    sol: Solution,
    emt_out: emt::Outputs,
    /// Angular frequency used when the DGs' mean is not a positive number (rad/s).
    omega_nom: f64,
    /// Whether the last evaluation had to fall back to `omega_nom`.
    used_nominal_omega: bool,
}

/// `dst` := the values of `src` (same length afterwards), reusing `dst`'s allocation.
fn set_all(dst: &mut Vec<f64>, src: impl ExactSizeIterator<Item = f64>) {
    dst.clear();
    dst.extend(src);
}

impl NetOutputs {
    /// The first output that is not a finite number, as `"name = value"` (the FMU's names,
    /// DGs 1-based).
    ///
    /// Every network step asks this, so the common answer (all finite) is one branch-free
    /// pass ([`NetOutputs::all_finite`]); the names are looked for only when one is not.
    #[inline]
    pub fn first_non_finite(&self) -> Option<String> {
        if self.all_finite() {
            None
        } else {
            self.name_non_finite()
        }
    }

    /// Whether every output is a finite number. `x · 0` is ±0 for every finite `x` and NaN
    /// for ±∞ and NaN, so the sum over all outputs is 0 exactly when all are finite: one
    /// multiplication and one addition per value, no branch per value.
    #[inline]
    pub fn all_finite(&self) -> bool {
        let o = self;
        let mut z = 0.0;
        for x in [
            o.i_rms_a,
            o.i_inst_a,
            o.v_pcc_rms_v,
            o.v_pcc_inst_v,
            o.p_load_w,
            o.q_load_var,
        ] {
            z += x * 0.0;
        }
        for v in [&o.p_w, &o.q_var, &o.v_out_inst_v, &o.i_f_inst_a] {
            for &x in v.iter() {
                z += x * 0.0;
            }
        }
        z == 0.0
    }

    #[cold]
    #[inline(never)]
    fn name_non_finite(&self) -> Option<String> {
        let o = self;
        let scalars = [
            ("I", o.i_rms_a),
            ("i", o.i_inst_a),
            ("V_pcc", o.v_pcc_rms_v),
            ("v_pcc", o.v_pcc_inst_v),
            ("P_load", o.p_load_w),
            ("Q_load", o.q_load_var),
        ];
        if let Some((name, x)) = scalars.iter().find(|(_, x)| !x.is_finite()) {
            return Some(format!("{name} = {x}"));
        }
        for (name, v) in [
            ("P", &o.p_w),
            ("Q", &o.q_var),
            ("v", &o.v_out_inst_v),
            ("i_f", &o.i_f_inst_a),
        ] {
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Some(format!("{name}_{} = {}", k + 1, v[k]));
            }
        }
        None
    }
}

/// Refuses outputs that are not finite (inputs far beyond the circuit's range overflow).
fn check_finite(o: &NetOutputs) -> Result<(), CircuitError> {
    match o.first_non_finite() {
        None => Ok(()),
        Some(what) => Err(CircuitError(format!(
            "the network's solution is not finite ({what}): the inputs are beyond what the \
             circuit can represent"
        ))),
    }
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len().max(1) as f64
}

/// The angular frequency the network uses (rad/s): the mean of the DGs' `omega_rad_s`, or
/// `omega_nom` when that mean is not a positive number (a master that starts every input at
/// 0); and whether it fell back to `omega_nom`. The phasor reactances, the EMT meters and their
/// Model Exchange form (`network::ode`) all take it from here.
pub fn network_omega(omega_rad_s: &[f64], omega_nom: f64) -> (f64, bool) {
    let w = mean(omega_rad_s);
    if w.is_finite() && w > 0.0 {
        (w, false)
    } else {
        (omega_nom, true)
    }
}

/// The derivative of the phasor fidelity's outputs (what [`StringModel::step`] gives in
/// phasor fidelity) along `seed`, at the inputs `inp`: every field of the result is the
/// derivative of that output, in its unit per unit of the direction. `seed` moves
/// `v_rms`, `theta_rad`, `omega_rad_s` and the load (`seed.load.r_ohm` in Ω, `seed.load.l_h`
/// in H; any sign); `v_inst`, which the phasor fidelity does not read, has no effect. The
/// network's frequency is the DGs' mean and moves with the mean of `seed.omega_rad_s`, unless
/// it fell back to `omega_nom` (then it stands still). RMS values have no derivative at zero,
/// where it is taken as 0. Analytic ([`Circuit::solve_phasor_tangent`]).
pub fn phasor_tangent(
    circuit: &Circuit,
    omega_nom: f64,
    inp: &NetInputs<'_>,
    seed: &NetInputs<'_>,
) -> Result<NetOutputs, CircuitError> {
    let n = circuit.n();
    for (name, s) in [
        ("V_ref", inp.v_rms.len()),
        ("theta", inp.theta_rad.len()),
        ("omega", inp.omega_rad_s.len()),
        ("V_ref seed", seed.v_rms.len()),
        ("theta seed", seed.theta_rad.len()),
        ("omega seed", seed.omega_rad_s.len()),
    ] {
        if s != n {
            return Err(CircuitError(format!("{s} {name} values for {n} DGs")));
        }
    }
    let (omega, nominal) = network_omega(inp.omega_rad_s, omega_nom);
    let d_omega = if nominal { 0.0 } else { mean(seed.omega_rad_s) };
    let ps = crate::phasor::PhasorSeed {
        v_rms: seed.v_rms,
        theta_rad: seed.theta_rad,
        omega_rad_s: d_omega,
        omega_dg: Some(seed.omega_rad_s),
        r_load_ohm: seed.load.r_ohm,
        l_load_h: seed.load.l_h,
    };
    let (s, t) = circuit.solve_phasor_tangent(
        inp.v_rms,
        inp.theta_rad,
        omega,
        Some(inp.omega_rad_s),
        &inp.load,
        &ps,
    )?;
    let mut o = NetOutputs {
        i_rms_a: t.i_rms_a,
        i_inst_a: SQRT_2 * t.i.im,
        p_w: t.p_w.clone(),
        q_var: t.q_var.clone(),
        v_out_inst_v: t.v_out.iter().map(|v| SQRT_2 * v.im).collect(),
        i_f_inst_a: Vec::with_capacity(n),
        v_pcc_rms_v: crate::tangent::Jet {
            v: s.v_pcc,
            d: t.v_pcc,
        }
        .abs()
        .1,
        v_pcc_inst_v: SQRT_2 * t.v_pcc.im,
        p_load_w: t.p_load_w,
        q_load_var: t.q_load_var,
    };
    // The inductor current, as `StringModel::phasor`: i + v_o/Z_C, Z_C = R_d − j/(ωC_f).
    for (k, b) in circuit.branches.iter().enumerate() {
        let i_c = if b.c_f_f > 0.0 {
            let z_c = crate::tangent::Jet {
                v: Complex64::new(b.r_d_ohm, -1.0 / (omega * b.c_f_f)),
                d: Complex64::new(0.0, d_omega / (omega * omega * b.c_f_f)),
            };
            let v = crate::tangent::Jet {
                v: s.v_out[k],
                d: t.v_out[k],
            };
            (v / z_c).d
        } else {
            Complex64::new(0.0, 0.0)
        };
        o.i_f_inst_a.push(SQRT_2 * (t.i + i_c).im);
    }
    Ok(o)
}

impl StringModel {
    /// A string at rest. `omega_nom` (rad/s) stands in for the DGs' mean angular frequency
    /// while that is not a positive number (e.g. a master that starts every input at 0).
    pub fn new(
        circuit: Circuit,
        fidelity: Fidelity,
        h_max_s: f64,
        omega_nom: f64,
    ) -> Result<Self, CircuitError> {
        if !(omega_nom.is_finite() && omega_nom > 0.0) {
            return Err(CircuitError(format!(
                "nominal angular frequency {omega_nom} rad/s must be positive"
            )));
        }
        let n = circuit.n();
        let emt = match fidelity {
            Fidelity::Emt => Some(Emt::new(circuit.clone(), h_max_s)?),
            Fidelity::Phasor => None,
        };
        Ok(StringModel {
            circuit,
            fidelity,
            emt,
            meters: vec![FrontEndState::default(); n],
            load_meter: FrontEndState::default(),
            pcc_meter: FrontEndState::default(),
            out: NetOutputs {
                p_w: vec![0.0; n],
                q_var: vec![0.0; n],
                v_out_inst_v: vec![0.0; n],
                i_f_inst_a: vec![0.0; n],
                ..NetOutputs::default()
            },
            sol: Solution {
                i: Complex64::new(0.0, 0.0),
                i_rms_a: 0.0,
                v_out: vec![Complex64::new(0.0, 0.0); n],
                p_w: vec![0.0; n],
                q_var: vec![0.0; n],
                v_pcc: Complex64::new(0.0, 0.0),
                p_load_w: 0.0,
                q_load_var: 0.0,
            },
            emt_out: emt::Outputs {
                i_s_a: 0.0,
                v_out_v: vec![0.0; n],
                p_w: vec![0.0; n],
                v_pcc_v: 0.0,
            },
            omega_nom,
            used_nominal_omega: false,
        })
    }

    /// Whether the last step used the nominal frequency because the DGs' mean was not a
    /// positive number.
    pub fn used_nominal_omega(&self) -> bool {
        self.used_nominal_omega
    }

    /// The DGs' mean angular frequency, or the nominal one when that is not positive.
    fn omega(&mut self, inputs: &[f64]) -> f64 {
        let (w, nominal) = network_omega(inputs, self.omega_nom);
        self.used_nominal_omega = nominal;
        w
    }

    pub fn circuit(&self) -> &Circuit {
        &self.circuit
    }

    pub fn fidelity(&self) -> Fidelity {
        self.fidelity
    }

    pub fn outputs(&self) -> &NetOutputs {
        &self.out
    }

    pub fn emt(&self) -> Option<&Emt> {
        self.emt.as_ref()
    }

    pub fn emt_mut(&mut self) -> Option<&mut Emt> {
        self.emt.as_mut()
    }

    /// The meters' states (EMT): per DG, then the load's current and voltage meters.
    pub fn meters(
        &self,
    ) -> (
        &[FrontEndState<f64>],
        FrontEndState<f64>,
        FrontEndState<f64>,
    ) {
        (&self.meters, self.load_meter, self.pcc_meter)
    }

    pub fn set_meters(
        &mut self,
        dg: Vec<FrontEndState<f64>>,
        load: FrontEndState<f64>,
        pcc: FrontEndState<f64>,
    ) -> Result<(), CircuitError> {
        if dg.len() != self.circuit.n() {
            return Err(CircuitError("meter states do not match the circuit".into()));
        }
        self.meters = dg;
        self.load_meter = load;
        self.pcc_meter = pcc;
        Ok(())
    }

    fn check(&self, inp: &NetInputs<'_>) -> Result<(), CircuitError> {
        let n = self.circuit.n();
        for (name, s) in [
            ("V_ref", inp.v_rms),
            ("theta", inp.theta_rad),
            ("omega", inp.omega_rad_s),
            ("v_ref", inp.v_inst),
        ] {
            if s.len() != n {
                return Err(CircuitError(format!(
                    "{} {name} values for {n} DGs",
                    s.len()
                )));
            }
        }
        Ok(())
    }

    fn phasor(&mut self, inp: &NetInputs<'_>) -> Result<(), CircuitError> {
        let omega = self.omega(inp.omega_rad_s);
        let s = &mut self.sol;
        self.circuit.solve_phasor_dg_into(
            inp.v_rms,
            inp.theta_rad,
            omega,
            Some(inp.omega_rad_s),
            &inp.load,
            s,
        )?;
        let o = &mut self.out;
        o.i_rms_a = s.i_rms_a;
        o.i_inst_a = SQRT_2 * s.i.im;
        set_all(&mut o.v_out_inst_v, s.v_out.iter().map(|v| SQRT_2 * v.im));
        // The inductor current: the string current plus the capacitor branch's.
        let c = &self.circuit;
        set_all(
            &mut o.i_f_inst_a,
            s.v_out.iter().zip(&c.branches).map(|(v, b)| {
                let i_c = if b.c_f_f > 0.0 {
                    *v / Complex64::new(b.r_d_ohm, -1.0 / (omega * b.c_f_f))
                } else {
                    Complex64::new(0.0, 0.0)
                };
                SQRT_2 * (s.i + i_c).im
            }),
        );
        set_all(&mut o.p_w, s.p_w.iter().copied());
        set_all(&mut o.q_var, s.q_var.iter().copied());
        o.v_pcc_rms_v = crate::math::abs(s.v_pcc);
        o.v_pcc_inst_v = SQRT_2 * s.v_pcc.im;
        o.p_load_w = s.p_load_w;
        o.q_load_var = s.q_load_var;
        check_finite(&self.out)?;
        Ok(())
    }

    /// Outputs at the start, before any step (phasor: solved; EMT: from the state at rest).
    pub fn initialize(&mut self, inp: &NetInputs<'_>) -> Result<&NetOutputs, CircuitError> {
        self.check(inp)?;
        if self.fidelity == Fidelity::Phasor {
            self.phasor(inp)?;
        }
        Ok(&self.out)
    }

    /// Advances over `[t, t + dt]` with the inputs held; returns the outputs at `t + dt`.
    /// Outputs that would not be finite (inputs far beyond the circuit's range) are an error;
    /// the model is then unusable (an FMU in *error*) until its state is set again.
    pub fn step(&mut self, dt: f64, inp: &NetInputs<'_>) -> Result<&NetOutputs, CircuitError> {
        self.check(inp)?;
        match self.fidelity {
            Fidelity::Phasor => self.phasor(inp)?,
            Fidelity::Emt => {
                let omega = self.omega(inp.omega_rad_s);
                let emt = self.emt.as_mut().expect("EMT fidelity has a network");
                let o = &mut self.emt_out;
                emt.step_into(dt, &inp.load, inp.v_inst, o)?;
                let out = &mut self.out;
                let n = self.circuit.n();
                out.p_w.resize(n, 0.0);
                out.q_var.resize(n, 0.0);
                let mut i_rms = 0.0;
                for k in 0..n {
                    let m = self.meters[k].measure(o.v_out_v[k], o.i_s_a, omega, dt);
                    out.p_w[k] = m.p_w;
                    out.q_var[k] = m.q_var;
                    i_rms = m.i_rms_a;
                }
                let ml = self.load_meter.measure(o.v_pcc_v, o.i_s_a, omega, dt);
                let v_pcc_rms = {
                    let mv = self.pcc_meter.measure(o.v_pcc_v, o.v_pcc_v, omega, dt);
                    mv.i_rms_a
                };
                out.i_rms_a = i_rms;
                out.i_inst_a = o.i_s_a;
                set_all(&mut out.v_out_inst_v, o.v_out_v.iter().copied());
                set_all(&mut out.i_f_inst_a, emt.state().i_f_a.iter().copied());
                out.v_pcc_rms_v = v_pcc_rms;
                out.v_pcc_inst_v = o.v_pcc_v;
                out.p_load_w = ml.p_w;
                out.q_load_var = ml.q_var;
                check_finite(out)?;
            }
        }
        Ok(&self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::NetOutputs;

    fn finite_outputs(n: usize) -> NetOutputs {
        let v = |k: f64| (0..n).map(|i| k * (i as f64 + 1.0) - 1e300).collect();
        NetOutputs {
            i_rms_a: 1.0,
            i_inst_a: -1e308,
            p_w: v(1e3),
            q_var: v(-2.0),
            v_out_inst_v: v(0.0),
            i_f_inst_a: v(f64::MIN_POSITIVE),
            v_pcc_rms_v: 5e-324,
            v_pcc_inst_v: -0.0,
            p_load_w: f64::MAX,
            q_load_var: f64::MIN,
        }
    }

    /// The branch-free test finds every non-finite value in every field and names it as the
    /// field-by-field search does; extremes that are finite pass.
    #[test]
    fn every_non_finite_output_is_found_and_named() {
        assert_eq!(finite_outputs(3).first_non_finite(), None);
        assert!(NetOutputs::default().all_finite());
        type Field = (&'static str, fn(&mut NetOutputs, f64));
        let fields: [Field; 10] = [
            ("I = ", |o, x| o.i_rms_a = x),
            ("i = ", |o, x| o.i_inst_a = x),
            ("V_pcc = ", |o, x| o.v_pcc_rms_v = x),
            ("v_pcc = ", |o, x| o.v_pcc_inst_v = x),
            ("P_load = ", |o, x| o.p_load_w = x),
            ("Q_load = ", |o, x| o.q_load_var = x),
            ("P_3 = ", |o, x| o.p_w[2] = x),
            ("Q_1 = ", |o, x| o.q_var[0] = x),
            ("v_2 = ", |o, x| o.v_out_inst_v[1] = x),
            ("i_f_3 = ", |o, x| o.i_f_inst_a[2] = x),
        ];
        for (name, set) in fields {
            for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
                let mut o = finite_outputs(3);
                set(&mut o, bad);
                assert!(!o.all_finite(), "{name}{bad}");
                let found = o.first_non_finite().expect("found");
                assert!(found.starts_with(name), "{found} for {name}{bad}");
            }
        }
    }
}
