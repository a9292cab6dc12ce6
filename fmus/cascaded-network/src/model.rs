//! The adapter between the FMI layer and the network physics (`network::StringModel`): the
//! model's fields (where the variable table's rows keep their values), the circuit they
//! describe, initialisation and the step, and the warnings a step reports.

use crate::me::{self, Me};
use crate::{BranchSpec, Dg, NetworkDefaults};
use controller::{InnerError, InnerGains};
use fmi_export::model::{
    BaseType, Causality, EventUpdate, Fmi2Model, InstantiateArgs, StepOutcome, VariableInfo,
};
use fmi_export::{Kind, Logger};
use fmu_common::table::Copies;
use fmu_common::GainsSpec;
use network::inverter::{Inverter, LcFilter};
use network::{Branch, Circuit, Fidelity, Load, NetInputs, NetOutputs, Source, StringModel};
use std::borrow::Cow;
use std::f64::consts::TAU;
use std::path::Path;

/// The network's inputs from the FMU's input fields (a free function, so that the fields can
/// be borrowed while the model, another field, is stepped in place).
fn net_inputs<'a>(
    v_rms: &'a [f64],
    theta_rad: &'a [f64],
    omega_rad_s: &'a [f64],
    v_inst: &'a [f64],
    load: Load,
) -> NetInputs<'a> {
    NetInputs {
        v_rms,
        theta_rad,
        omega_rad_s,
        v_inst,
        load,
    }
}

/// The network FMU.
#[derive(Clone, Debug)]
pub struct CascadedNetworkFmu {
    vars: Vec<VariableInfo>,
    /// The number of DGs.
    pub(crate) n: usize,
    pub(crate) fidelity: i32,
    pub(crate) h_max_s: f64,
    pub(crate) branches: Vec<BranchSpec>,
    /// Per DG: `source_k` and the double loop's gains `kp_v_k` … `u_max_k`; `T_s`.
    pub(crate) sources: Vec<i32>,
    pub(crate) gains: Vec<InnerGains<f64>>,
    pub(crate) t_s: f64,
    pub(crate) r_load: f64,
    pub(crate) l_load: f64,
    /// Per DG: `V_ref_k`, `theta_k`, `omega_k`, `v_ref_k`.
    pub(crate) v_rms: Vec<f64>,
    pub(crate) theta: Vec<f64>,
    pub(crate) omega: Vec<f64>,
    pub(crate) v_inst: Vec<f64>,
    pub(crate) model: Option<StringModel>,
    pub(crate) out: NetOutputs,
    pub(crate) omega_nom: f64,
    /// Whether the nominal-frequency fallback has been reported.
    warned_omega: bool,
    /// The load fault reported with a warning (reported again when it newly appears).
    load_fault: Option<LoadFault>,
    /// Before `fmi2ExitInitializationMode`: a parameter or input was set since `out` was
    /// last solved (the outputs, all InitialUnknowns, are solved again when read).
    pub(crate) stale: bool,
    /// Co-Simulation or Model Exchange (`me`).
    pub(crate) kind: Kind,
    /// Model Exchange: the number of continuous states the description declares, and, after
    /// initialisation, the ODE and its state.
    pub(crate) me_states: usize,
    pub(crate) me: Option<Me>,
}

/// A load at a limit of the circuit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum LoadFault {
    /// `R_load = +∞`.
    Open,
    /// `R_load = L_load = 0`.
    Short,
}

impl CascadedNetworkFmu {
    /// A Real that is not an output, from the whole table (out of line).
    #[cold]
    #[inline(never)]
    fn get_not_output(&self, vr: u32) -> Result<f64, String> {
        self.table_get_real(vr).ok_or_else(|| no_real(vr))
    }

    /// Why the table refuses `vr = value` (`table_set_real`'s message; out of line).
    #[cold]
    #[inline(never)]
    fn set_refusal(&mut self, vr: u32, value: f64) -> String {
        match self.table_set_real(vr, value) {
            Some(Err(e)) => e,
            None => not_settable_real(vr),
            Some(Ok(())) => format!("Real {vr} = {value} refused"),
        }
    }

    /// The circuit the per-DG parameters describe, each DG driven as `source_k` says (a
    /// double loop as `sim::Plant::new` makes it: `Inverter::new(LcFilter::of(branch), gains,
    /// T_s)`).
    pub(crate) fn circuit(&self) -> Result<Circuit, String> {
        let branches: Vec<Branch> = self.branches.iter().map(Branch::from).collect();
        let mut sources = Vec::with_capacity(branches.len());
        for (i, (b, g)) in branches.iter().zip(&self.gains).enumerate() {
            let k = i + 1;
            if let Err(InnerError(f)) = g.validate() {
                return Err(format!(
                    "parameter {}_{k}: out of range ({})",
                    GainsSpec::fmi_name(f),
                    GainsSpec::range(f)
                ));
            }
            sources.push(if self.sources[i] == 2 {
                let inv = Inverter::new(LcFilter::of(b), *g, self.t_s)
                    .map_err(|e| format!("DG {k}: source_{k} = 2 (double loop): {e}"))?;
                Source::DoubleLoop(inv)
            } else {
                Source::Reference
            });
        }
        Circuit::with_sources(branches, sources).map_err(|e| e.to_string())
    }

    pub(crate) fn fidelity(&self) -> Fidelity {
        if self.fidelity == 2 {
            Fidelity::Emt
        } else {
            Fidelity::Phasor
        }
    }

    pub(crate) fn inputs(&self) -> NetInputs<'_> {
        net_inputs(
            &self.v_rms,
            &self.theta,
            &self.omega,
            &self.v_inst,
            self.load(),
        )
    }

    /// The network of the parameters as set and its initial solution for the inputs as set
    /// (what `fmi2ExitInitializationMode` takes over, and the outputs in Initialization Mode).
    fn initial_solution(&self) -> Result<(StringModel, NetOutputs), String> {
        if !(self.h_max_s.is_finite() && self.h_max_s >= network::emt::MIN_H_MAX_S) {
            return Err(format!(
                "h_max = {:e} s must be at least {:e} s",
                self.h_max_s,
                network::emt::MIN_H_MAX_S
            ));
        }
        let mut m = StringModel::new(
            self.circuit()?,
            self.fidelity(),
            self.h_max_s,
            self.omega_nom,
        )
        .map_err(|e| e.to_string())?;
        let out = m
            .initialize(&self.inputs())
            .map_err(|e| e.to_string())?
            .clone();
        if let Some(bad) = out.first_non_finite() {
            return Err(format!(
                "the network's initial solution is not finite ({bad}): a parameter or input is outside any physical range"
            ));
        }
        Ok((m, out))
    }

    /// Before initialisation ends: solves the outputs again if a value was set since.
    fn refresh_initial_outputs(&mut self) -> Result<(), String> {
        if self.model.is_none() && self.stale {
            let (_, out) = self.initial_solution()?;
            self.out = out;
            self.stale = false;
        }
        Ok(())
    }

    fn is_output(&self, vr: u32, base: BaseType) -> bool {
        self.vars
            .iter()
            .any(|v| v.vr == vr && v.base_type == base && v.causality == Causality::Output)
    }

    fn load(&self) -> Load {
        Load {
            r_ohm: self.r_load,
            l_h: self.l_load,
        }
    }

    /// Model Exchange: the ODE's inputs `u` as set, packed into `me.u` (empty in phasor
    /// fidelity).
    fn pack_me_inputs(&mut self) -> Result<(), String> {
        let load = self.load();
        let Some(me) = self.me.as_mut() else {
            return Ok(());
        };
        match &me.ode {
            Some(ode) => ode
                .pack_inputs_into(&self.v_inst, &self.omega, &load, &mut me.u)
                .map_err(|e| e.to_string()),
            None => {
                me.u.clear();
                Ok(())
            }
        }
    }

    /// Model Exchange: the outputs for the states, inputs and time as set (EMT: the ODE's
    /// output equations; phasor: the solution for the inputs), if something changed since.
    fn refresh_me_outputs(&mut self) -> Result<(), String> {
        if !self.me.as_ref().is_some_and(|m| m.dirty) {
            return Ok(());
        }
        self.pack_me_inputs()?;
        let inputs = net_inputs(
            &self.v_rms,
            &self.theta,
            &self.omega,
            &self.v_inst,
            self.load(),
        );
        let (Some(me), Some(model)) = (self.me.as_mut(), self.model.as_mut()) else {
            return Ok(());
        };
        match &me.ode {
            Some(ode) => ode
                .net_outputs(&me.x, &me.u, &mut self.out)
                .map_err(me::describe)?,
            None => {
                let o = model.initialize(&inputs).map_err(|e| e.to_string())?;
                self.out.clone_from(o);
            }
        }
        me.dirty = false;
        Ok(())
    }

    /// Model Exchange: `dx/dt` at the states and inputs as set (zero in phasor fidelity, where
    /// the states stand still).
    /// Evaluated once per change of states or inputs (`Me::touch`), then taken from `me.dx`.
    fn me_derivatives(&mut self) -> Result<&[f64], String> {
        if !self.me.as_ref().is_some_and(|m| m.dx_fresh) {
            self.pack_me_inputs()?;
            let me = self.me.as_mut().ok_or("the network was not initialised")?;
            match &me.ode {
                Some(ode) => ode
                    .derivatives(&me.x, &me.u, &mut me.dx)
                    .map_err(me::describe)?,
                None => me.dx.fill(0.0),
            }
            me.dx_fresh = true;
        }
        let me = self.me.as_ref().ok_or("the network was not initialised")?;
        Ok(&me.dx)
    }

    /// Whether `vr` is a state or derivative of the running Model Exchange ODE.
    fn is_me_real(&self, vr: u32) -> bool {
        let n = self.me_states as u32;
        self.me.is_some()
            && ((me::STATE_VR..me::STATE_VR + n).contains(&vr)
                || (me::DERIVATIVE_VR..me::DERIVATIVE_VR + n).contains(&vr))
    }

    /// Model Exchange: a state's or derivative's value, or `None` for a table variable (whose
    /// outputs are brought up to date first).
    fn me_value(&mut self, vr: u32) -> Result<Option<f64>, String> {
        let n = self.me_states as u32;
        if (me::STATE_VR..me::STATE_VR + n).contains(&vr) {
            let me = self.me.as_ref().ok_or("not initialised")?;
            return Ok(Some(me.x[(vr - me::STATE_VR) as usize]));
        }
        if (me::DERIVATIVE_VR..me::DERIVATIVE_VR + n).contains(&vr) {
            let dx = self.me_derivatives()?;
            return Ok(Some(dx[(vr - me::DERIVATIVE_VR) as usize]));
        }
        self.refresh_me_outputs()?;
        Ok(None)
    }
}

/// Why `get_real` / `get_reals` found no Real variable at `vr`.
#[cold]
fn no_real(vr: u32) -> String {
    format!("no Real variable with value reference {vr}")
}

/// Why `set_real` / `set_reals` could not set `vr`.
#[cold]
fn not_settable_real(vr: u32) -> String {
    format!("Real variable {vr} cannot be set")
}

impl Fmi2Model for CascadedNetworkFmu {
    const MODEL_IDENTIFIER: &'static str = "CascadedNetwork";
    /// Not used: the GUID depends on `resources/network.json`.
    const GUID: &'static str = "";
    const GUID_RESOURCES: &'static [&'static str] = &[crate::NETWORK_FILE];
    const MODEL_EXCHANGE: bool = true;
    const ME_PROVIDES_DIRECTIONAL_DERIVATIVE: bool = true;
    /// Co-Simulation: the outputs' partials along the inputs (module `dd`).
    const PROVIDES_DIRECTIONAL_DERIVATIVE: bool = true;
    /// `get_real` checks the mode for every value: `get_reals` and `set_reals` do it once.
    const BATCHED_REALS: bool = true;
    // `get_real` refuses an unknown value reference first; `get_reals` reads the table alone
    // or goes value by value through `get_real`.
    const REFUSES_UNKNOWN_REALS: bool = true;

    fn expected_guid(resource_dir: Option<&Path>) -> Result<Cow<'static, str>, String> {
        Self::expected_guid_for(Kind::CoSimulation, resource_dir)
    }

    fn expected_guid_for(
        kind: Kind,
        resource_dir: Option<&Path>,
    ) -> Result<Cow<'static, str>, String> {
        let d = fmu_common::read_defaults::<NetworkDefaults>(resource_dir)?.1;
        Ok(Cow::Owned(match kind {
            Kind::CoSimulation => crate::model_description(&d)?.guid,
            Kind::ModelExchange => crate::model_description_me(&d)?.guid,
        }))
    }

    /// The FMI 3.0 descriptions' tokens: the per-DG variables are arrays there, which the
    /// token hashes in (`model_description::fmi3::arrays::token`).
    fn expected_token_for(
        kind: Kind,
        resource_dir: Option<&Path>,
    ) -> Result<Cow<'static, str>, String> {
        let d = fmu_common::read_defaults::<NetworkDefaults>(resource_dir)?.1;
        Ok(Cow::Owned(match kind {
            Kind::CoSimulation => crate::model_description_fmi3(&d)?.instantiation_token,
            Kind::ModelExchange => crate::model_description_me_fmi3(&d)?.instantiation_token,
        }))
    }

    fn instantiate(args: &InstantiateArgs<'_>, _log: &Logger) -> Result<Self, String> {
        let (_, d) = fmu_common::read_defaults::<NetworkDefaults>(args.resource_dir)?;
        let n = Dg::count_in(&d);
        // One table per interface: the Model Exchange one adds the ODE's states.
        let (vars, me_states) = match args.kind {
            Kind::CoSimulation => (fmu_common::variable_infos(&crate::variables(&d)), 0),
            Kind::ModelExchange => (
                fmu_common::variable_infos(&me::variables_me(&d)?),
                me::ode_of(&d)?.n_states(),
            ),
        };
        let mut m = CascadedNetworkFmu {
            vars,
            n,
            fidelity: 0,
            h_max_s: 0.0,
            branches: vec![BranchSpec::default(); n],
            sources: vec![1; n],
            gains: vec![GainsSpec::PLACEHOLDER.gains(); n],
            t_s: 0.0,
            r_load: 0.0,
            l_load: 0.0,
            v_rms: vec![0.0; n],
            theta: vec![0.0; n],
            omega: vec![0.0; n],
            v_inst: vec![0.0; n],
            model: None,
            out: NetOutputs {
                p_w: vec![0.0; n],
                q_var: vec![0.0; n],
                v_out_inst_v: vec![0.0; n],
                i_f_inst_a: vec![0.0; n],
                ..NetOutputs::default()
            },
            omega_nom: TAU * d.f_nom_hz,
            warned_omega: false,
            load_fault: None,
            stale: true,
            kind: args.kind,
            me_states,
            me: None,
        };
        // Every parameter and input at its start value in the table.
        m.table_apply_starts(&d);
        if args.kind == Kind::ModelExchange {
            // The description's start: the ODE (EMT fidelity).
            m.fidelity = crate::ME_FIDELITY_START;
        }
        Ok(m)
    }

    fn variables(&self) -> &[VariableInfo] {
        &self.vars
    }

    fn exit_initialization_mode(&mut self, _log: &Logger) -> Result<(), String> {
        let (m, out) = self.initial_solution()?;
        if self.kind == Kind::ModelExchange {
            let me = Me::start(self, &m, self.me_states)?;
            self.me = Some(me);
        }
        self.out = out;
        self.model = Some(m);
        self.stale = false;
        if self.kind == Kind::ModelExchange {
            self.refresh_me_outputs()?;
        }
        Ok(())
    }

    // The outputs are InitialUnknowns (FMI 2.0 §2.2.8): in Initialization Mode a read solves
    // them for the values set so far. The Real and Integer setters mark them stale.
    fn get_real(&mut self, vr: u32, _log: &Logger) -> Result<f64, String> {
        // An unknown value reference refused before anything is solved
        // (`REFUSES_UNKNOWN_REALS`).
        if !self.is_me_real(vr) && self.table_get_real(vr).is_none() {
            return Err(no_real(vr));
        }
        if self.me.is_some() {
            if let Some(v) = self.me_value(vr)? {
                return Ok(v);
            }
        }
        if let Err(e) = self.refresh_initial_outputs() {
            if self.is_output(vr, BaseType::Real) {
                return Err(format!("no initial value: {e}"));
            }
        }
        self.table_get_real(vr).ok_or_else(|| no_real(vr))
    }

    fn set_real(&mut self, vr: u32, value: f64, _log: &Logger) -> Result<(), String> {
        let r = self
            .table_set_real(vr, value)
            .unwrap_or_else(|| Err(not_settable_real(vr)));
        self.stale |= r.is_ok();
        if let Some(me) = &mut self.me {
            me.touch();
        }
        r
    }

    // One fmi2GetReal while stepping (no ODE, no initial outputs to solve): the table alone,
    // without `get_real`'s checks of the mode for every value. Anything else: value by value.
    fn get_reals(
        &mut self,
        vrs: &[u32],
        out: &mut [f64],
        log: &Logger,
    ) -> Result<(), (usize, String)> {
        let solved = self.me.is_none() && !(self.model.is_none() && self.stale);
        if !solved {
            return fmi_export::model::reals_one_by_one(self, vrs, out, log);
        }
        // The outputs' dispatch first: the outputs are what a master reads while stepping,
        // and a dispatch over them alone loads only their vectors before the loop.
        for (k, (&vr, slot)) in vrs.iter().zip(out.iter_mut()).enumerate() {
            *slot = match self.table_get_real_output(vr) {
                Some(v) => v,
                None => self.get_not_output(vr).map_err(|e| (k, e))?,
            };
        }
        Ok(())
    }

    // One fmi2SetReal: `set_real` for each value, the model marked stale and the ODE's cache
    // invalidated once.
    fn set_reals(
        &mut self,
        vrs: &[u32],
        values: &[f64],
        _log: &Logger,
    ) -> Result<(), (usize, String)> {
        let mut r = Ok(());
        let mut any = false;
        for (k, (&vr, &value)) in vrs.iter().zip(values).enumerate() {
            // The table's setter without its message; a refusal (nothing changed by it) asks
            // the setter again for it.
            if self.table_try_set_real(vr, value) {
                any = true;
            } else {
                r = Err((k, self.set_refusal(vr, value)));
                break;
            }
        }
        self.stale |= any;
        if let (Some(me), false) = (&mut self.me, vrs.is_empty()) {
            me.touch();
        }
        r
    }

    fn get_integer(&mut self, vr: u32, _log: &Logger) -> Result<i32, String> {
        self.table_get_integer(vr)
            .ok_or_else(|| format!("no Integer variable with value reference {vr}"))
    }

    fn set_integer(&mut self, vr: u32, value: i32, _log: &Logger) -> Result<(), String> {
        let r = self
            .table_set_integer(vr, value)
            .unwrap_or_else(|| Err(format!("Integer variable {vr} cannot be set")));
        self.stale |= r.is_ok();
        if let Some(me) = &mut self.me {
            me.touch();
        }
        r
    }

    fn do_step(&mut self, _t: f64, h: f64, _log: &Logger) -> StepOutcome {
        let load = self.load();
        // The model is stepped in place (it is large: moving it out and back cost two copies
        // per step); the inputs borrow the other fields.
        let Some(m) = self.model.as_mut() else {
            return StepOutcome::Error("the network was not initialised".into());
        };
        let inputs = net_inputs(&self.v_rms, &self.theta, &self.omega, &self.v_inst, load);
        // `clone_from` reuses the output vectors: a step allocates nothing. A solution that
        // is not finite is an error of `StringModel::step` itself (its `check_finite`), so
        // it is never taken over: the outputs keep their values before the step.
        let out = &mut self.out;
        let r = m.step(h, &inputs).map(|o| out.clone_from(o));
        let nominal = m.used_nominal_omega();
        match r {
            Ok(()) => {
                if nominal && !self.warned_omega {
                    self.warned_omega = true;
                    return StepOutcome::Warning(format!(
                        "the omega_k inputs average to no positive frequency: using the nominal {} rad/s until they do",
                        self.omega_nom
                    ));
                }
                if !nominal {
                    self.warned_omega = false;
                }
                let fault = if load.is_open() {
                    Some(LoadFault::Open)
                } else if load.is_short() {
                    Some(LoadFault::Short)
                } else {
                    None
                };
                let fresh = fault.is_some() && fault != self.load_fault;
                self.load_fault = fault;
                match fault {
                    Some(LoadFault::Open) if fresh => StepOutcome::Warning(
                        "R_load = inf: open circuit (no load), the string current is 0".into(),
                    ),
                    Some(LoadFault::Short) if fresh => StepOutcome::Warning(format!(
                        "R_load = L_load = 0: short circuit at the PCC, the current ({:.4} A) is limited by the filters and lines only",
                        self.out.i_rms_a
                    )),
                    _ => StepOutcome::Completed,
                }
            }
            // Not finite outputs or an impossible step: the step is not taken.
            Err(e) => StepOutcome::Error(e.to_string()),
        }
    }

    fn serialize_state(&self, out: &mut Vec<u8>) {
        crate::state::write(self, out)
    }

    // ----- Model Exchange (module `me`) ------------------------------------------------------

    fn continuous_states(&self) -> usize {
        self.me_states
    }

    fn set_continuous_states(&mut self, x: &[f64], _log: &Logger) -> Result<(), String> {
        let me = self.me.as_mut().ok_or("the network was not initialised")?;
        me.x.copy_from_slice(x);
        me.touch();
        Ok(())
    }

    fn get_continuous_states(&mut self, x: &mut [f64], _log: &Logger) -> Result<(), String> {
        let me = self.me.as_ref().ok_or("the network was not initialised")?;
        x.copy_from_slice(&me.x);
        Ok(())
    }

    fn get_derivatives(&mut self, dx: &mut [f64], _log: &Logger) -> Result<(), String> {
        dx.copy_from_slice(self.me_derivatives()?);
        Ok(())
    }

    /// An open load while current flows: the ideal switch interrupts it (the jump the CS
    /// network makes), and the integrator must read the states again.
    fn new_discrete_states(&mut self, _log: &Logger) -> Result<EventUpdate, String> {
        let open = self.load().is_open();
        let mut update = EventUpdate::default();
        if let Some(me) = &mut self.me {
            if let Some(ode) = &me.ode {
                if open {
                    let before = me.x.clone();
                    ode.interrupt(&mut me.x);
                    if me.x != before {
                        update.values_changed = true;
                        me.touch();
                    }
                }
            }
        }
        Ok(update)
    }

    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
        _log: &Logger,
    ) -> Result<(), String> {
        // Co-Simulation, and the phasor fidelity of Model Exchange (module `dd`).
        if self.feedthrough_directional(unknowns, knowns, seed, out)? {
            return Ok(());
        }
        self.pack_me_inputs()?;
        let me = self.me.as_mut().ok_or(
            "directional derivatives are provided on a Model Exchange instance after initialisation",
        )?;
        let Some(ode) = &me.ode else {
            return Err("the network has no ODE in phasor fidelity".into());
        };
        let (unk, kn) = me::map_directional(ode, unknowns, knowns)?;
        let (mut ks, mut ss) = (Vec::with_capacity(kn.len()), Vec::with_capacity(kn.len()));
        for (k, s) in kn.iter().zip(seed) {
            if let Some(k) = k {
                ks.push(*k);
                ss.push(*s);
            }
        }
        let ws = me.ws.get_or_insert_with(|| ode.workspace());
        ode.directional(ws, &me.x, &me.u, &ks, &ss, &unk, out)
            .map_err(me::describe)
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        crate::state::read(self, bytes)
    }
}
