//! The string as a co-simulation unit sees it: inputs held over a step, outputs at its end,
//! in either fidelity. The network FMU and the native simulation both run this code, so they
//! give the same numbers.

use crate::emt::Emt;
use crate::{Circuit, CircuitError, Load};
use controller::FrontEndState;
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
#[derive(Clone, Debug, Default, PartialEq)]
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
    /// PCC (load) voltage, RMS and instantaneous, V.
    pub v_pcc_rms_v: f64,
    pub v_pcc_inst_v: f64,
    /// Load power, W and var.
    pub p_load_w: f64,
    pub q_load_var: f64,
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
    /// Angular frequency used when the DGs' mean is not a positive number (rad/s).
    omega_nom: f64,
    /// Whether the last evaluation had to fall back to `omega_nom`.
    used_nominal_omega: bool,
}

/// The first output that is not a finite number, by name.
fn first_non_finite(o: &NetOutputs) -> Option<String> {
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
    for (name, v) in [("P", &o.p_w), ("Q", &o.q_var), ("v", &o.v_out_inst_v)] {
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            return Some(format!("{name}_{} = {}", k + 1, v[k]));
        }
    }
    None
}

/// Refuses outputs that are not finite (inputs far beyond the circuit's range overflow).
fn finite_or_err(o: NetOutputs) -> Result<NetOutputs, CircuitError> {
    match first_non_finite(&o) {
        None => Ok(o),
        Some(what) => Err(CircuitError(format!(
            "the network's solution is not finite ({what}): the inputs are beyond what the \
             circuit can represent"
        ))),
    }
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len().max(1) as f64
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
                ..NetOutputs::default()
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
        let w = mean(inputs);
        self.used_nominal_omega = !(w.is_finite() && w > 0.0);
        if self.used_nominal_omega {
            self.omega_nom
        } else {
            w
        }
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
        let s = self
            .circuit
            .solve_phasor(inp.v_rms, inp.theta_rad, omega, &inp.load)?;
        self.out = finite_or_err(NetOutputs {
            i_rms_a: s.i_rms_a,
            i_inst_a: SQRT_2 * s.i.im,
            v_out_inst_v: s.v_out.iter().map(|v| SQRT_2 * v.im).collect(),
            p_w: s.p_w,
            q_var: s.q_var,
            v_pcc_rms_v: s.v_pcc.norm(),
            v_pcc_inst_v: SQRT_2 * s.v_pcc.im,
            p_load_w: s.p_load_w,
            q_load_var: s.q_load_var,
        })?;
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
                let o = emt.step(dt, &inp.load, inp.v_inst)?;
                let n = self.circuit.n();
                let mut p = vec![0.0; n];
                let mut q = vec![0.0; n];
                let mut i_rms = 0.0;
                for k in 0..n {
                    let m = self.meters[k].measure(o.v_out_v[k], o.i_s_a, omega, dt);
                    p[k] = m.p_w;
                    q[k] = m.q_var;
                    i_rms = m.i_rms_a;
                }
                let ml = self.load_meter.measure(o.v_pcc_v, o.i_s_a, omega, dt);
                let v_pcc_rms = {
                    let mv = self.pcc_meter.measure(o.v_pcc_v, o.v_pcc_v, omega, dt);
                    mv.i_rms_a
                };
                self.out = finite_or_err(NetOutputs {
                    i_rms_a: i_rms,
                    i_inst_a: o.i_s_a,
                    p_w: p,
                    q_var: q,
                    v_out_inst_v: o.v_out_v,
                    v_pcc_rms_v: v_pcc_rms,
                    v_pcc_inst_v: o.v_pcc_v,
                    p_load_w: ml.p_w,
                    q_load_var: ml.q_var,
                })?;
            }
        }
        Ok(&self.out)
    }
}
