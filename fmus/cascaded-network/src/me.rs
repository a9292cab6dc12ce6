//! Model Exchange of the network (`docs/design.md` §6.14): the EMT fidelity's ODE
//! (`network::ode`) as the FMU's continuous states, its right-hand side as their derivatives,
//! its analytic Jacobian as the directional derivatives; the phasor fidelity as algebraic
//! outputs (the states then stand still).
//!
//! The variables of a Model Exchange instance are the Co-Simulation table's, plus one state
//! `x_<name>` at [`STATE_VR`]` + j` and its derivative `der(x_<name>)` at
//! [`DERIVATIVE_VR`]` + j` per state `j` of [`network::ode::Ode::states`] (17 for three DGs
//! with capacitors). Which DGs have a capacitor fixes the states, so a Model Exchange instance
//! refuses parameters that add or remove one.

use crate::{vr, BranchSpec, CascadedNetworkFmu, NetworkDefaults};
use fmi_export::model::Causality;
use model_description::builder::{VarDef, VarType};
use network::ode::{Input, Known, Ode, OdeError, Output, Unknown, Workspace};
use network::{Branch, Circuit, Source};
use std::f64::consts::TAU;

/// The value reference of state `j`: `STATE_VR + j`.
pub const STATE_VR: u32 = 1_000_000;
/// The value reference of the derivative of state `j`: `DERIVATIVE_VR + j`.
pub const DERIVATIVE_VR: u32 = 2_000_000;

/// The circuit of the defaults' branches, every DG driven by its command (the sources do not
/// change the ODE: in EMT fidelity `v_ref_k` is the bridge voltage).
fn circuit_of(branches: &[BranchSpec]) -> Result<Circuit, String> {
    let b: Vec<Branch> = branches.iter().map(Branch::from).collect();
    let n = b.len();
    Circuit::with_sources(b, vec![Source::Reference; n]).map_err(|e| e.to_string())
}

/// The ODE the Model Exchange description of `d` declares.
pub fn ode_of(d: &NetworkDefaults) -> Result<Ode, String> {
    Ode::new(circuit_of(&d.branches)?, TAU * d.f_nom_hz).map_err(|e| e.to_string())
}

/// One state of the Model Exchange description: its variable and its derivative's.
#[derive(Clone, Debug, PartialEq)]
pub struct StateRow {
    /// `x_i_f_1`, `x_i_s`, `x_v_alpha_1`, …
    pub name: String,
    /// `der(x_i_f_1)`, …
    pub derivative: String,
    pub vr: u32,
    pub derivative_vr: u32,
    pub unit: &'static str,
    /// The derivative's unit (`A/s`, `V/s`).
    pub derivative_unit: &'static str,
    pub description: String,
}

/// The states of `ode`, in its order, as variables.
pub fn state_rows(ode: &Ode) -> Vec<StateRow> {
    ode.states()
        .into_iter()
        .enumerate()
        .map(|(j, s)| StateRow {
            name: format!("x_{}", s.name),
            derivative: format!("der(x_{})", s.name),
            vr: STATE_VR + j as u32,
            derivative_vr: DERIVATIVE_VR + j as u32,
            unit: s.unit,
            derivative_unit: match s.unit {
                "A" => "A/s",
                _ => "V/s",
            },
            description: format!("Model Exchange state: {}", s.description),
        })
        .collect()
}

/// The variable table of the Model Exchange description: the Co-Simulation table's rows (with
/// `fidelity` starting at 2, the ODE), each output's dependencies (the ODE's exact sparsity,
/// with the phasor inputs added, on which the phasor fidelity's outputs depend), then per
/// state its variable (local, continuous, calculated at initialisation: the state where the
/// Co-Simulation network starts) and its derivative (`derivative_of` the state, its
/// dependencies the ODE's exact sparsity).
pub fn variables_me(d: &NetworkDefaults) -> Result<Vec<VarDef>, String> {
    let mut rows = crate::variables(d);
    let ode = ode_of(d)?;
    let n = ode.n();
    let sparsity = ode.sparsity();
    let phasor = crate::dd::phasor_inputs(n);
    let vrs_of = |known: &[Known], extra: &[u32]| -> &'static [u32] {
        let mut v: Vec<u32> = known.iter().map(|k| known_vr(&ode, *k)).collect();
        v.extend_from_slice(extra);
        v.sort_unstable();
        v.dedup();
        fmu_common::intern_vrs(v)
    };
    for r in rows.iter_mut() {
        if r.vr == vr::FIDELITY {
            if let VarType::Integer { start, .. } = &mut r.ty {
                *start = Some(crate::ME_FIDELITY_START);
            }
        }
        if r.causality == Causality::Output {
            if let Some(o) = output_of(n, r.vr) {
                r.depends_on = Some(vrs_of(&sparsity.outputs[o.index()], &phasor));
            }
        }
    }
    for (j, s) in state_rows(&ode).into_iter().enumerate() {
        let state = VarDef::local(
            fmu_common::intern(s.name),
            s.vr,
            VarType::real(Some(s.unit), None),
        )
        .describe(fmu_common::intern(s.description.clone()));
        let derivative = VarDef::local(
            fmu_common::intern(s.derivative),
            s.derivative_vr,
            VarType::real(Some(s.derivative_unit), None),
        )
        .describe(fmu_common::intern(format!(
            "time derivative of the {}",
            s.description.trim_start_matches("Model Exchange state: ")
        )))
        .derivative_of(s.vr)
        .depends_on(vrs_of(&sparsity.derivatives[j], &[]));
        rows.push(state);
        rows.push(derivative);
    }
    Ok(rows)
}

/// The ODE's input of a table value reference, if it is one.
fn input_of(n: usize, v: u32) -> Option<Input> {
    match v {
        vr::R_LOAD => Some(Input::RLoad),
        vr::L_LOAD => Some(Input::LLoad),
        _ => {
            let (k, off) = (v / vr::DG_STRIDE, v % vr::DG_STRIDE);
            let k = k as usize;
            if k == 0 || k > n {
                return None;
            }
            match off {
                vr::V_REF_INST => Some(Input::VRef(k - 1)),
                vr::OMEGA => Some(Input::Omega(k - 1)),
                _ => None,
            }
        }
    }
}

/// The ODE's output of a table value reference, if it is one.
pub(crate) fn output_of(n: usize, v: u32) -> Option<Output> {
    match v {
        vr::I => Some(Output::CurrentRms),
        vr::I_INST => Some(Output::Current),
        vr::V_PCC => Some(Output::PccVoltageRms),
        vr::V_PCC_INST => Some(Output::PccVoltage),
        vr::P_LOAD => Some(Output::LoadActivePower),
        vr::Q_LOAD => Some(Output::LoadReactivePower),
        _ => {
            let (k, off) = ((v / vr::DG_STRIDE) as usize, v % vr::DG_STRIDE);
            if k == 0 || k > n {
                return None;
            }
            match off {
                vr::P => Some(Output::ActivePower(k - 1)),
                vr::Q => Some(Output::ReactivePower(k - 1)),
                vr::V_OUT => Some(Output::TerminalVoltage(k - 1)),
                vr::I_F => Some(Output::FilterCurrent(k - 1)),
                _ => None,
            }
        }
    }
}

/// The table value reference of an ODE input.
pub fn input_vr(i: Input) -> u32 {
    match i {
        Input::VRef(k) => vr::dg(k + 1, vr::V_REF_INST),
        Input::Omega(k) => vr::dg(k + 1, vr::OMEGA),
        Input::RLoad => vr::R_LOAD,
        Input::LLoad => vr::L_LOAD,
    }
}

/// The table value reference of an ODE output.
pub fn output_vr(o: Output) -> u32 {
    match o {
        Output::CurrentRms => vr::I,
        Output::Current => vr::I_INST,
        Output::PccVoltageRms => vr::V_PCC,
        Output::PccVoltage => vr::V_PCC_INST,
        Output::LoadActivePower => vr::P_LOAD,
        Output::LoadReactivePower => vr::Q_LOAD,
        Output::ActivePower(k) => vr::dg(k + 1, vr::P),
        Output::ReactivePower(k) => vr::dg(k + 1, vr::Q),
        Output::TerminalVoltage(k) => vr::dg(k + 1, vr::V_OUT),
        Output::FilterCurrent(k) => vr::dg(k + 1, vr::I_F),
    }
}

/// The value reference of a known of the ODE.
pub fn known_vr(ode: &Ode, k: Known) -> u32 {
    match k {
        Known::State(j) => STATE_VR + j as u32,
        Known::Input(i) => input_vr(Input::all(ode.n())[i]),
    }
}

/// The Model Exchange part of a running instance.
#[derive(Clone, Debug)]
pub(crate) struct Me {
    /// The ODE (EMT fidelity); `None` in phasor fidelity, where the outputs are algebraic and
    /// the states stand still.
    pub ode: Option<Ode>,
    /// The continuous states (zeros in phasor fidelity).
    pub x: Vec<f64>,
    pub ws: Option<Workspace>,
    /// The outputs are to be evaluated again (a state, the time or an input changed).
    pub dirty: bool,
    /// The ODE's inputs `u`, packed from the FMU's inputs at each use into this buffer (an
    /// integrator evaluates the derivatives thousands of times: no allocation per call).
    pub u: Vec<f64>,
    /// `dx/dt` at `x` and the inputs as set, valid while `dx_fresh` (so that derivatives
    /// read one by one with `fmi2GetReal` cost one evaluation, not one each).
    pub dx: Vec<f64>,
    pub dx_fresh: bool,
}

impl Me {
    fn with(ode: Option<Ode>, x: Vec<f64>, ws: Option<Workspace>) -> Me {
        let n = x.len();
        Me {
            ode,
            x,
            ws,
            dirty: true,
            u: Vec::new(),
            dx: vec![0.0; n],
            dx_fresh: false,
        }
    }

    /// A state, an input or a parameter changed: outputs and derivatives are stale.
    #[inline]
    pub(crate) fn touch(&mut self) {
        self.dirty = true;
        self.dx_fresh = false;
    }

    /// The Model Exchange part at the end of initialisation: the ODE of the circuit as set, which
    /// must have the states the description declares (`declared`), started where the CS
    /// network starts (its initial state, `StringModel::initialize`).
    pub(crate) fn start(
        m: &CascadedNetworkFmu,
        model: &network::StringModel,
        declared: usize,
    ) -> Result<Me, String> {
        if model.emt().is_none() {
            return Ok(Me::with(None, vec![0.0; declared], None));
        }
        let ode = Ode::new(model.circuit().clone(), m.omega_nom).map_err(|e| e.to_string())?;
        if ode.n_states() != declared {
            return Err(format!(
                "the parameters give {} continuous states, modelDescription.xml declares {declared}: \
                 in Model Exchange a DG's filter capacitor (C_f_k > 0) cannot be added or removed \
                 (build the FMU from a configuration with the circuit wanted)",
                ode.n_states()
            ));
        }
        let x = ode.state_of(model).map_err(|e| e.to_string())?;
        let ws = Some(ode.workspace());
        Ok(Me::with(Some(ode), x, ws))
    }
}

/// Says why the ODE has no value, for the FMI message.
pub(crate) fn describe(e: OdeError) -> String {
    match e {
        OdeError::NoInductance => format!(
            "{e}: in Model Exchange the string needs a series inductance (L_line, L_f of a DG without C_f, or L_load > 0)"
        ),
        OdeError::OpenWithCurrent { .. } => format!(
            "{e}: set R_load = inf in Event Mode, where the FMU interrupts the current (fmi2NewDiscreteStates)"
        ),
        e => e.to_string(),
    }
}

/// The knowns and unknowns of a directional derivative by value reference: `Err` names one
/// that is not a state, derivative, ODE input or output (a known of no effect on the ODE, such
/// as a phasor input, is `None`: its column is zero).
pub(crate) fn map_directional(
    ode: &Ode,
    unknowns: &[u32],
    knowns: &[u32],
) -> Result<(Vec<Unknown>, Vec<Option<Known>>), String> {
    let n = ode.n();
    let ns = ode.n_states() as u32;
    let inputs = Input::all(n);
    let mut u = Vec::with_capacity(unknowns.len());
    for &v in unknowns {
        u.push(if (DERIVATIVE_VR..DERIVATIVE_VR + ns).contains(&v) {
            Unknown::Derivative((v - DERIVATIVE_VR) as usize)
        } else if let Some(o) = output_of(n, v) {
            Unknown::Output(ode.output_index(o))
        } else {
            return Err(format!(
                "unknown vr {v} is neither a state derivative nor an output"
            ));
        });
    }
    let mut k = Vec::with_capacity(knowns.len());
    for &v in knowns {
        k.push(if (STATE_VR..STATE_VR + ns).contains(&v) {
            Some(Known::State((v - STATE_VR) as usize))
        } else if let Some(i) = input_of(n, v) {
            inputs.iter().position(|x| *x == i).map(Known::Input)
        } else if is_other_input(n, v) {
            None
        } else {
            return Err(format!(
                "known vr {v} is neither a continuous state nor an input"
            ));
        });
    }
    Ok((u, k))
}

/// The phasor inputs (`V_ref_k`, `theta_k`): inputs of the FMU that the ODE does not read.
fn is_other_input(n: usize, v: u32) -> bool {
    let (k, off) = ((v / vr::DG_STRIDE) as usize, v % vr::DG_STRIDE);
    k >= 1 && k <= n && matches!(off, vr::V_REF | vr::THETA)
}
