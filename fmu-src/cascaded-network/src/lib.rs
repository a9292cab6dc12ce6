//! The model of `CascadedNetwork.fmu` (the binary is the crate in `fmu/`): the series string
//! of `n` DGs — each an averaged inverter behind its LC filter and line — feeding one R–L
//! load, in phasor or EMT fidelity (parameter `fidelity`). The physics is
//! `network::StringModel`, the same code the native simulation runs.
//!
//! Inputs per DG `k` (1-based): `V_ref_k` (RMS), `theta_k`, `omega_k` (phasor) or `v_ref_k`
//! (EMT, instantaneous), plus the load `R_load`, `L_load` (the master steps the load). Outputs:
//! `I` (RMS), `i` (instantaneous), per DG `P_k`, `Q_k` and the instantaneous terminal voltage
//! `v_k`, and `V_pcc`, `v_pcc`, `P_load`, `Q_load`. In phasor fidelity the outputs follow the
//! inputs at the same instant (feed-through): after `fmi2DoStep(t, h)` they are the solution for
//! the inputs set before the step. In EMT fidelity they are the state at `t + h` after
//! integrating over the step with the inputs held.
//!
//! The number of DGs and the default circuit come from `resources/network.json` (written by
//! `cascade-fmu build`); the variable table, and so the interface GUID, depends on them.

use fmu_common::intern;
use fmu_src::model::{Fmi2Model, InstantiateArgs, StepOutcome, VariableInfo};
use fmu_src::state_io::{Reader, Writer};
use fmu_src::Logger;
use model_description::builder::{ModelInfo, VarDef, VarType};
use model_description::FmiModelDescription;
use network::emt::{Schedule, State as EmtState};
use network::{Branch, Circuit, Fidelity, Load, NetInputs, NetOutputs, StringModel};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::f64::consts::TAU;
use std::path::Path;

pub const NETWORK_FILE: &str = "network.json";

/// The string's defaults, written to `resources/network.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkDefaults {
    pub format: String,
    pub names: Vec<String>,
    pub branches: Vec<BranchSpec>,
    /// Rated PCC voltage, V (for the documentation and start values).
    pub v_pcc_v: f64,
    /// Nominal frequency, Hz (start value of the `omega_k` inputs).
    pub f_nom_hz: f64,
    /// Start values of the load inputs.
    pub r_load_ohm: f64,
    pub l_load_h: f64,
}

/// One DG's filter and line (SI units).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BranchSpec {
    pub l_line_h: f64,
    pub r_line_ohm: f64,
    pub l_f_h: f64,
    pub r_f_ohm: f64,
    pub c_f_f: f64,
    pub r_d_ohm: f64,
}

impl NetworkDefaults {
    pub const FORMAT: &'static str = "cascade-fmu network defaults v1";

    /// From a configuration; every DG needs its filter values.
    pub fn from_config(cfg: &design::Config) -> Result<NetworkDefaults, String> {
        let mut branches = Vec::with_capacity(cfg.dg.len());
        for (i, d) in cfg.dg.iter().enumerate() {
            let f = cfg.network_filter(i).map_err(|e| e.to_string())?;
            branches.push(BranchSpec {
                l_line_h: d.l_line_h,
                r_line_ohm: d.r_line_ohm,
                l_f_h: f.l_f_h,
                r_f_ohm: f.r_f_ohm,
                c_f_f: f.c_f_f,
                r_d_ohm: f.r_d_ohm,
            });
        }
        // Start load: half the rated power, resistive, at the rated voltage.
        let rated = cfg.rated_load_w();
        Ok(NetworkDefaults {
            format: Self::FORMAT.into(),
            names: cfg.dg.iter().map(|d| d.name.clone()).collect(),
            branches,
            v_pcc_v: cfg.grid.v_pcc_v,
            f_nom_hz: cfg.f_nom_hz(),
            r_load_ohm: cfg.grid.v_pcc_v * cfg.grid.v_pcc_v / (0.5 * rated),
            l_load_h: 0.0,
        })
    }

    pub fn from_json(text: &str) -> Result<NetworkDefaults, String> {
        let d: NetworkDefaults = serde_json::from_str(text).map_err(|e| e.to_string())?;
        if d.format != Self::FORMAT {
            return Err(format!(
                "format `{}` is not `{}`",
                design::config::one_line(&d.format),
                Self::FORMAT
            ));
        }
        if d.branches.is_empty() || d.branches.len() != d.names.len() {
            return Err("names and branches must list the same DGs (at least one)".into());
        }
        Ok(d)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("serialisable")
    }

    pub fn n(&self) -> usize {
        self.branches.len()
    }
}

/// Value references: globals below 100, DG `k` (1-based) at `100·k + offset`.
pub mod vr {
    pub const FIDELITY: u32 = 0;
    pub const H_MAX: u32 = 1;
    pub const R_LOAD: u32 = 2;
    pub const L_LOAD: u32 = 3;
    pub const I: u32 = 4;
    pub const I_INST: u32 = 5;
    pub const V_PCC: u32 = 6;
    pub const V_PCC_INST: u32 = 7;
    pub const P_LOAD: u32 = 8;
    pub const Q_LOAD: u32 = 9;
    /// Per-DG offsets.
    pub const L_LINE: u32 = 0;
    pub const R_LINE: u32 = 1;
    pub const L_F: u32 = 2;
    pub const R_F: u32 = 3;
    pub const C_F: u32 = 4;
    pub const R_D: u32 = 5;
    pub const V_REF: u32 = 10;
    pub const THETA: u32 = 11;
    pub const OMEGA: u32 = 12;
    pub const V_REF_INST: u32 = 13;
    pub const P: u32 = 20;
    pub const Q: u32 = 21;
    pub const V_OUT: u32 = 22;

    /// The value reference of a per-DG variable.
    pub const fn dg(k: usize, offset: u32) -> u32 {
        100 * k as u32 + offset
    }
}

/// Default internal step of the EMT integration, s.
pub const H_MAX_DEFAULT_S: f64 = 5e-6;

fn real(unit: &'static str, start: Option<f64>) -> VarType {
    VarType::real(Some(unit), start)
}

/// The variable table for a string.
pub fn variables(d: &NetworkDefaults) -> Vec<VarDef> {
    let mut v = vec![
        VarDef::parameter(
            "fidelity",
            vr::FIDELITY,
            VarType::Integer {
                start: Some(1),
                min: Some(1),
                max: Some(2),
            },
        )
        .describe("1 = phasor (inputs V_ref_k, theta_k, omega_k), 2 = EMT (inputs v_ref_k)"),
        VarDef::parameter("h_max", vr::H_MAX, real("s", Some(H_MAX_DEFAULT_S)))
            .describe("EMT: longest internal integration step (trapezoidal rule); at least 1e-9 s, at most 1e7 internal steps per communication step"),
        VarDef::input("R_load", vr::R_LOAD, real("Ohm", Some(d.r_load_ohm)))
            .describe("Load resistance (series R-L load at the PCC); inf = open circuit (no load), R_load = L_load = 0 = short circuit (both warned)"),
        VarDef::input("L_load", vr::L_LOAD, real("H", Some(d.l_load_h)))
            .describe("Load inductance"),
    ];
    let n = d.n();
    for (k0, b) in d.branches.iter().enumerate() {
        let k = k0 + 1;
        let name = |s: &str| intern(format!("{s}_{k}"));
        let desc = |s: &str| intern(format!("DG {k} ({}): {s}", d.names[k0]));
        v.extend([
            VarDef::parameter(
                name("L_line"),
                vr::dg(k, vr::L_LINE),
                real("H", Some(b.l_line_h)),
            )
            .describe(desc("line inductance")),
            VarDef::parameter(
                name("R_line"),
                vr::dg(k, vr::R_LINE),
                real("Ohm", Some(b.r_line_ohm)),
            )
            .describe(desc("line resistance")),
            VarDef::parameter(name("L_f"), vr::dg(k, vr::L_F), real("H", Some(b.l_f_h)))
                .describe(desc("filter inductance")),
            VarDef::parameter(
                name("R_f"),
                vr::dg(k, vr::R_F),
                real("Ohm", Some(b.r_f_ohm)),
            )
            .describe(desc("filter inductor resistance")),
            VarDef::parameter(name("C_f"), vr::dg(k, vr::C_F), real("F", Some(b.c_f_f)))
                .describe(desc("filter capacitance (0: no capacitor)")),
            VarDef::parameter(
                name("R_d"),
                vr::dg(k, vr::R_D),
                real("Ohm", Some(b.r_d_ohm)),
            )
            .describe(desc("damping resistance in series with C_f")),
            VarDef::input(
                name("V_ref"),
                vr::dg(k, vr::V_REF),
                real("V", Some(d.v_pcc_v / n as f64)),
            )
            .describe(desc("phasor: RMS amplitude of the inverter voltage")),
            VarDef::input(name("theta"), vr::dg(k, vr::THETA), real("rad", Some(0.0)))
                .describe(desc("phasor: phase of the inverter voltage")),
            VarDef::input(
                name("omega"),
                vr::dg(k, vr::OMEGA),
                real("rad/s", Some(TAU * d.f_nom_hz)),
            )
            .describe(desc(
                "angular frequency (phasor reactances and EMT meters use the mean over the DGs)",
            )),
            VarDef::input(
                name("v_ref"),
                vr::dg(k, vr::V_REF_INST),
                real("V", Some(0.0)),
            )
            .describe(desc("EMT: instantaneous inverter voltage")),
        ]);
    }
    v.extend([
        VarDef::output("I", vr::I, real("A", None)).describe("String current, RMS (EMT: metered)"),
        VarDef::output("i", vr::I_INST, real("A", None)).describe("Instantaneous string current"),
        VarDef::output("V_pcc", vr::V_PCC, real("V", None))
            .describe("Load voltage, RMS (EMT: metered)"),
        VarDef::output("v_pcc", vr::V_PCC_INST, real("V", None))
            .describe("Instantaneous load voltage"),
        VarDef::output("P_load", vr::P_LOAD, real("W", None))
            .describe("Active power drawn by the load"),
        VarDef::output("Q_load", vr::Q_LOAD, real("var", None))
            .describe("Reactive power drawn by the load"),
    ]);
    for k in 1..=n {
        let name = |s: &str| intern(format!("{s}_{k}"));
        let desc = |s: &str| intern(format!("DG {k} ({}): {s}", d.names[k - 1]));
        v.extend([
            VarDef::output(name("P"), vr::dg(k, vr::P), real("W", None))
                .describe(desc("active power at the output terminals (EMT: metered)")),
            VarDef::output(name("Q"), vr::dg(k, vr::Q), real("var", None)).describe(desc(
                "reactive power at the output terminals (EMT: metered)",
            )),
            VarDef::output(name("v"), vr::dg(k, vr::V_OUT), real("V", None))
                .describe(desc("instantaneous terminal voltage")),
        ]);
    }
    v
}

/// How `n` DgController instances (`controllers`, in string order) connect to a network
/// instance: `(from, to)` pairs of `instance.variable`, for both fidelities (wired once, the
/// fidelity can then be switched by the `fidelity` parameters alone).
pub fn connections(controllers: &[String], network: &str) -> Vec<(String, String)> {
    wiring(
        controllers,
        network,
        &["V_ref", "theta", "omega", "v_ref"],
        &BACK_ALL,
    )
}

/// The connections that a fidelity uses (code 1 phasor, 2 EMT; any other code gives all
/// of [`connections`]): phasor sends `V_ref`, `theta`, `omega` and returns `I`, `P_k`, `Q_k`;
/// EMT sends `v_ref` and `omega` (the meters' tuning) and returns `v_k`, `i`. The others
/// are read by neither side in that fidelity; a master that transfers only these moves 12
/// (EMT) or 18 (phasor) values per step for 3 DGs instead of 27.
pub fn connections_for(
    controllers: &[String],
    network: &str,
    fidelity: i32,
) -> Vec<(String, String)> {
    match fidelity {
        1 => wiring(
            controllers,
            network,
            &["V_ref", "theta", "omega"],
            &BACK_ALL[..3],
        ),
        2 => wiring(controllers, network, &["omega", "v_ref"], &BACK_ALL[3..]),
        _ => connections(controllers, network),
    }
}

/// Network outputs and the controller inputs they feed (`{k}`: the DG's position): the
/// phasor ones first, then the EMT ones.
const BACK_ALL: [(&str, &str); 5] = [
    ("I", "I"),
    ("P_{k}", "P"),
    ("Q_{k}", "Q"),
    ("v_{k}", "v"),
    ("i", "i"),
];

fn wiring(
    controllers: &[String],
    network: &str,
    forward: &[&str],
    back: &[(&str, &str)],
) -> Vec<(String, String)> {
    let mut c = Vec::with_capacity((forward.len() + back.len()) * controllers.len());
    for (i, dg) in controllers.iter().enumerate() {
        let k = (i + 1).to_string();
        for a in forward {
            c.push((format!("{dg}.{a}"), format!("{network}.{a}_{k}")));
        }
        for (a, b) in back {
            c.push((
                format!("{network}.{}", a.replace("{k}", &k)),
                format!("{dg}.{b}"),
            ));
        }
    }
    c
}

pub fn model_info() -> ModelInfo {
    fmu_common::project_model_info::<CascadedNetworkFmu>(
        "The cascaded (series) string of DG inverters with LC filters, lines and an R-L load",
    )
}

pub fn model_description(d: &NetworkDefaults) -> Result<FmiModelDescription, String> {
    fmu_common::describe::<CascadedNetworkFmu>(model_info(), &variables(d))
}

fn read_defaults(resource_dir: Option<&Path>) -> Result<NetworkDefaults, String> {
    let dir = resource_dir.ok_or("no fmuResourceLocation given: resources/ is needed")?;
    let text = fmu_common::read_resource(dir, NETWORK_FILE)?;
    NetworkDefaults::from_json(&text).map_err(|e| format!("resources/{NETWORK_FILE}: {e}"))
}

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
    n: usize,
    fidelity: i32,
    h_max_s: f64,
    branches: Vec<BranchSpec>,
    r_load: f64,
    l_load: f64,
    v_rms: Vec<f64>,
    theta: Vec<f64>,
    omega: Vec<f64>,
    v_inst: Vec<f64>,
    model: Option<StringModel>,
    out: NetOutputs,
    omega_nom: f64,
    /// Whether the nominal-frequency fallback has been reported.
    warned_omega: bool,
    /// The load fault reported with a warning (reported again when it newly appears).
    load_fault: Option<LoadFault>,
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
    fn circuit(&self) -> Result<Circuit, String> {
        Circuit::new(
            self.branches
                .iter()
                .map(|b| Branch {
                    l_f_h: b.l_f_h,
                    r_f_ohm: b.r_f_ohm,
                    c_f_f: b.c_f_f,
                    r_d_ohm: b.r_d_ohm,
                    l_line_h: b.l_line_h,
                    r_line_ohm: b.r_line_ohm,
                })
                .collect(),
        )
        .map_err(|e| e.to_string())
    }

    fn fidelity(&self) -> Fidelity {
        if self.fidelity == 2 {
            Fidelity::Emt
        } else {
            Fidelity::Phasor
        }
    }

    fn inputs(&self) -> NetInputs<'_> {
        net_inputs(
            &self.v_rms,
            &self.theta,
            &self.omega,
            &self.v_inst,
            self.load(),
        )
    }

    fn load(&self) -> Load {
        Load {
            r_ohm: self.r_load,
            l_h: self.l_load,
        }
    }

    /// (DG index 1..=n, offset) of a per-DG value reference.
    fn split(&self, vr: u32) -> Option<(usize, u32)> {
        let k = (vr / 100) as usize;
        (k >= 1 && k <= self.n).then_some((k, vr % 100))
    }
}

impl Fmi2Model for CascadedNetworkFmu {
    const MODEL_IDENTIFIER: &'static str = "CascadedNetwork";
    /// Not used: the GUID depends on `resources/network.json`.
    const GUID: &'static str = "";

    fn expected_guid(resource_dir: Option<&Path>) -> Result<Cow<'static, str>, String> {
        Ok(Cow::Owned(
            model_description(&read_defaults(resource_dir)?)?.guid,
        ))
    }

    fn instantiate(args: &InstantiateArgs<'_>, _log: &Logger) -> Result<Self, String> {
        let d = read_defaults(args.resource_dir)?;
        let n = d.n();
        let omega = TAU * d.f_nom_hz;
        Ok(CascadedNetworkFmu {
            vars: fmu_common::variable_infos(&variables(&d)),
            n,
            fidelity: 1,
            h_max_s: H_MAX_DEFAULT_S,
            branches: d.branches.clone(),
            r_load: d.r_load_ohm,
            l_load: d.l_load_h,
            v_rms: vec![d.v_pcc_v / n as f64; n],
            theta: vec![0.0; n],
            omega: vec![omega; n],
            v_inst: vec![0.0; n],
            model: None,
            out: NetOutputs {
                p_w: vec![0.0; n],
                q_var: vec![0.0; n],
                v_out_inst_v: vec![0.0; n],
                ..NetOutputs::default()
            },
            omega_nom: omega,
            warned_omega: false,
            load_fault: None,
        })
    }

    fn variables(&self) -> &[VariableInfo] {
        &self.vars
    }

    fn exit_initialization_mode(&mut self, _log: &Logger) -> Result<(), String> {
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
        self.out = out;
        self.model = Some(m);
        Ok(())
    }

    fn get_real(&mut self, vr: u32, _log: &Logger) -> Result<f64, String> {
        let o = &self.out;
        let v = match vr {
            vr::H_MAX => self.h_max_s,
            vr::R_LOAD => self.r_load,
            vr::L_LOAD => self.l_load,
            vr::I => o.i_rms_a,
            vr::I_INST => o.i_inst_a,
            vr::V_PCC => o.v_pcc_rms_v,
            vr::V_PCC_INST => o.v_pcc_inst_v,
            vr::P_LOAD => o.p_load_w,
            vr::Q_LOAD => o.q_load_var,
            _ => {
                let (k, off) = self
                    .split(vr)
                    .ok_or_else(|| format!("no Real variable {vr}"))?;
                let b = &self.branches[k - 1];
                match off {
                    vr::L_LINE => b.l_line_h,
                    vr::R_LINE => b.r_line_ohm,
                    vr::L_F => b.l_f_h,
                    vr::R_F => b.r_f_ohm,
                    vr::C_F => b.c_f_f,
                    vr::R_D => b.r_d_ohm,
                    vr::V_REF => self.v_rms[k - 1],
                    vr::THETA => self.theta[k - 1],
                    vr::OMEGA => self.omega[k - 1],
                    vr::V_REF_INST => self.v_inst[k - 1],
                    vr::P => o.p_w[k - 1],
                    vr::Q => o.q_var[k - 1],
                    vr::V_OUT => o.v_out_inst_v[k - 1],
                    _ => return Err(format!("no Real variable {vr}")),
                }
            }
        };
        Ok(v)
    }

    fn set_real(&mut self, vr: u32, value: f64, _log: &Logger) -> Result<(), String> {
        if vr == vr::R_LOAD && value == f64::INFINITY {
            // An open circuit: no load.
            self.r_load = value;
            return Ok(());
        }
        if !value.is_finite() {
            return Err(format!(
                "value {value} is not finite (the network has no defined answer to it)"
            ));
        }
        match vr {
            vr::H_MAX => self.h_max_s = value,
            vr::R_LOAD | vr::L_LOAD if value < 0.0 => {
                return Err(format!(
                    "load {value} must be >= 0 (R_load = 0 and L_load = 0 is a short circuit)"
                ))
            }
            vr::R_LOAD => self.r_load = value,
            vr::L_LOAD => self.l_load = value,
            _ => {
                let (k, off) = self
                    .split(vr)
                    .ok_or_else(|| format!("no Real variable {vr}"))?;
                let b = &mut self.branches[k - 1];
                let param = matches!(off, vr::L_LINE..=vr::R_D);
                if param && value < 0.0 {
                    return Err(format!("circuit parameter {value} must be >= 0"));
                }
                match off {
                    vr::L_LINE => b.l_line_h = value,
                    vr::R_LINE => b.r_line_ohm = value,
                    vr::L_F => b.l_f_h = value,
                    vr::R_F => b.r_f_ohm = value,
                    vr::C_F => b.c_f_f = value,
                    vr::R_D => b.r_d_ohm = value,
                    vr::V_REF => self.v_rms[k - 1] = value,
                    vr::THETA => self.theta[k - 1] = value,
                    vr::OMEGA => self.omega[k - 1] = value,
                    vr::V_REF_INST => self.v_inst[k - 1] = value,
                    _ => return Err(format!("Real variable {vr} cannot be set")),
                }
            }
        }
        Ok(())
    }

    fn get_integer(&mut self, vr: u32, _log: &Logger) -> Result<i32, String> {
        match vr {
            vr::FIDELITY => Ok(self.fidelity),
            _ => Err(format!("no Integer variable {vr}")),
        }
    }

    fn set_integer(&mut self, vr: u32, value: i32, _log: &Logger) -> Result<(), String> {
        match vr {
            vr::FIDELITY if value == 1 || value == 2 => {
                self.fidelity = value;
                Ok(())
            }
            vr::FIDELITY => Err(format!("fidelity = {value}: 1 (phasor) or 2 (EMT)")),
            _ => Err(format!("Integer variable {vr} cannot be set")),
        }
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
        // is not finite is not taken over: the outputs keep their values before the step.
        let out = &mut self.out;
        let r = m.step(h, &inputs).map(|o| match o.first_non_finite() {
            Some(bad) => Some(bad),
            None => {
                out.clone_from(o);
                None
            }
        });
        let nominal = m.used_nominal_omega();
        match r {
            Ok(Some(bad)) => StepOutcome::Error(format!(
                "the network's solution is not finite ({bad}): an input or parameter is outside any physical range; the outputs keep their values before the step"
            )),
            Ok(None) => {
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
        let mut w = Writer::new(out);
        w.u32(self.n as u32);
        w.i32(self.fidelity);
        w.f64s(&[self.h_max_s, self.r_load, self.l_load]);
        let b: Vec<f64> = self
            .branches
            .iter()
            .flat_map(|b| {
                [
                    b.l_line_h,
                    b.r_line_ohm,
                    b.l_f_h,
                    b.r_f_ohm,
                    b.c_f_f,
                    b.r_d_ohm,
                ]
            })
            .collect();
        w.f64s(&b);
        for x in [&self.v_rms, &self.theta, &self.omega, &self.v_inst] {
            w.f64s(x);
        }
        let o = &self.out;
        w.f64s(&[
            o.i_rms_a,
            o.i_inst_a,
            o.v_pcc_rms_v,
            o.v_pcc_inst_v,
            o.p_load_w,
            o.q_load_var,
        ]);
        w.f64s(&o.p_w);
        w.f64s(&o.q_var);
        w.f64s(&o.v_out_inst_v);
        w.bool(self.model.is_some());
        if let Some(m) = &self.model {
            match m.emt() {
                Some(e) => {
                    w.bool(true);
                    let s = e.state();
                    w.f64s(&s.i_f_a);
                    w.f64s(&s.v_c_v);
                    w.f64(s.i_s_a);
                    // Where the composite step map stands (network::emt): a restored network
                    // then chooses its method as this one would, so it continues bit for bit.
                    match e.schedule() {
                        Some(sc) => {
                            w.bool(true);
                            w.f64s(&[sc.h_s, sc.load.r_ohm, sc.load.l_h]);
                            w.u64(sc.substeps);
                            w.u64(sc.seen);
                        }
                        None => w.bool(false),
                    }
                }
                None => w.bool(false),
            }
            let (dg, load, pcc) = m.meters();
            let mut mv: Vec<f64> = Vec::with_capacity(4 * (dg.len() + 2));
            for f in dg.iter().chain([&load, &pcc]) {
                mv.extend([f.v_alpha, f.v_beta, f.i_alpha, f.i_beta]);
            }
            w.f64s(&mv);
        }
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        let mut r = Reader::new(bytes);
        let n = r.u32()? as usize;
        if n != self.n {
            return Err(format!("state of a {n}-DG string, this FMU has {}", self.n));
        }
        let fidelity = r.i32()?;
        let g = r.f64s()?;
        let b = r.f64s()?;
        let v_rms = r.f64s()?;
        let theta = r.f64s()?;
        let omega = r.f64s()?;
        let v_inst = r.f64s()?;
        let og = r.f64s()?;
        let p = r.f64s()?;
        let q = r.f64s()?;
        let vo = r.f64s()?;
        let has_model = r.bool()?;
        let lens_ok = g.len() == 3
            && b.len() == 6 * n
            && [&v_rms, &theta, &omega, &v_inst, &p, &q, &vo]
                .iter()
                .all(|x| x.len() == n)
            && og.len() == 6;
        if !lens_ok || !(fidelity == 1 || fidelity == 2) {
            return Err("state blocks have the wrong length or fidelity".into());
        }
        let mut next = self.clone();
        next.fidelity = fidelity;
        next.h_max_s = g[0];
        next.r_load = g[1];
        next.l_load = g[2];
        next.branches = b
            .chunks(6)
            .map(|c| BranchSpec {
                l_line_h: c[0],
                r_line_ohm: c[1],
                l_f_h: c[2],
                r_f_ohm: c[3],
                c_f_f: c[4],
                r_d_ohm: c[5],
            })
            .collect();
        next.v_rms = v_rms;
        next.theta = theta;
        next.omega = omega;
        next.v_inst = v_inst;
        next.out = NetOutputs {
            i_rms_a: og[0],
            i_inst_a: og[1],
            v_pcc_rms_v: og[2],
            v_pcc_inst_v: og[3],
            p_load_w: og[4],
            q_load_var: og[5],
            p_w: p,
            q_var: q,
            v_out_inst_v: vo,
        };
        next.model = None;
        if has_model {
            let mut m = StringModel::new(
                next.circuit()?,
                next.fidelity(),
                next.h_max_s,
                next.omega_nom,
            )
            .map_err(|e| e.to_string())?;
            if r.bool()? {
                let i_f_a = r.f64s()?;
                let v_c_v = r.f64s()?;
                let i_s_a = r.f64()?;
                let schedule = if r.bool()? {
                    let g = r.f64s()?;
                    let (substeps, seen) = (r.u64()?, r.u64()?);
                    // A schedule only counts while its key matches the steps taken, so any
                    // well-formed one is harmless; malformed numbers are refused.
                    let ok = g.len() == 3
                        && g[0].is_finite()
                        && g[0] > 0.0
                        && !g[1].is_nan()
                        && g[1] >= 0.0
                        && g[2].is_finite()
                        && g[2] >= 0.0
                        && substeps >= 1;
                    if !ok {
                        return Err("the EMT step schedule is malformed".into());
                    }
                    Some(Schedule {
                        h_s: g[0],
                        substeps,
                        load: Load {
                            r_ohm: g[1],
                            l_h: g[2],
                        },
                        seen,
                    })
                } else {
                    None
                };
                let emt = m.emt_mut().ok_or("EMT state for a phasor network")?;
                emt.set_state(EmtState {
                    i_f_a,
                    v_c_v,
                    i_s_a,
                })
                .map_err(|e| e.to_string())?;
                emt.set_schedule(schedule);
            }
            let mv = r.f64s()?;
            if mv.len() != 4 * (n + 2) || !mv.iter().all(|x| x.is_finite()) {
                return Err("meter states are malformed".into());
            }
            let fe = |c: &[f64]| controller::FrontEndState {
                v_alpha: c[0],
                v_beta: c[1],
                i_alpha: c[2],
                i_beta: c[3],
            };
            let all: Vec<controller::FrontEndState<f64>> = mv.chunks(4).map(fe).collect();
            m.set_meters(all[..n].to_vec(), all[n], all[n + 1])
                .map_err(|e| e.to_string())?;
            next.model = Some(m);
        }
        r.finish()?;
        *self = next;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A model of the paper's string, with its resources in a fresh folder.
    fn model(tag: &str) -> (CascadedNetworkFmu, std::path::PathBuf) {
        let cfg =
            design::Config::from_toml_str(include_str!("../../../examples/paper.toml")).unwrap();
        let dir = std::env::temp_dir().join(format!(
            "cascaded-network-test-{tag}-{}",
            std::process::id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let d = NetworkDefaults::from_config(&cfg).unwrap();
        std::fs::write(dir.join(NETWORK_FILE), d.to_json()).unwrap();
        let args = InstantiateArgs {
            instance_name: "test",
            resource_dir: Some(&dir),
            resource_location: None,
            guid: "",
            visible: false,
            logging_on: false,
        };
        let m = CascadedNetworkFmu::instantiate(&args, &Logger::silent("test")).unwrap();
        (m, dir)
    }

    // Found by the misuse suite (tests/misuse): huge but finite inputs and parameters gave NaN or
    // infinite outputs with fmi2OK — a silently wrong number.
    #[test]
    fn each_fidelity_uses_a_part_of_the_wiring_and_together_all_of_it() {
        let dgs: Vec<String> = (1..=3).map(|k| format!("DG{k}")).collect();
        let all = connections(&dgs, "net");
        assert_eq!(all.len(), 27);
        assert!(all.contains(&("net.P_2".into(), "DG2.P".into())));
        assert!(all.contains(&("DG3.v_ref".into(), "net.v_ref_3".into())));
        let phasor = connections_for(&dgs, "net", 1);
        let emt = connections_for(&dgs, "net", 2);
        assert_eq!((phasor.len(), emt.len()), (18, 12));
        assert!(emt.contains(&("DG1.omega".into(), "net.omega_1".into())));
        assert!(emt.contains(&("net.v_1".into(), "DG1.v".into())));
        assert!(!emt
            .iter()
            .any(|(_, to)| to.ends_with(".P") || to.contains("theta")));
        assert!(!phasor
            .iter()
            .any(|(f, to)| f.contains("v_ref") || to.ends_with(".v")));
        for c in phasor.iter().chain(&emt) {
            assert!(all.contains(c), "{c:?}");
        }
        for c in &all {
            assert!(
                phasor.contains(c) || emt.contains(c),
                "{c:?} is used by no fidelity"
            );
        }
        assert_eq!(connections_for(&dgs, "net", 0), all);
    }

    #[test]
    fn a_serialized_emt_state_continues_bit_for_bit() {
        // Long enough at one load for the composite step map to be built and used (then its
        // schedule is part of the state), then a load change and a restore in between.
        let log = Logger::silent("test");
        let (mut a, dir) = model("serialize-emt");
        a.set_integer(vr::FIDELITY, 2, &log).unwrap();
        a.exit_initialization_mode(&log).unwrap();
        let dt = 1.0 / 12_800.0;
        let mut t = 0.0;
        let drive = |m: &mut CascadedNetworkFmu, t: f64| {
            for k in 1..=m.n {
                let v = 40.0 * (std::f64::consts::TAU * 50.0 * t + k as f64).sin();
                m.set_real(vr::dg(k, vr::V_REF_INST), v, &log).unwrap();
            }
        };
        let step = |m: &mut CascadedNetworkFmu, t: &mut f64| {
            drive(m, *t);
            assert!(matches!(m.do_step(*t, dt, &log), StepOutcome::Completed));
            *t += dt;
        };
        for _ in 0..100 {
            step(&mut a, &mut t);
        }
        let emt = a.model.as_ref().unwrap().emt().unwrap();
        assert!(
            emt.used_composite(),
            "the map is in use after 100 steps at one load"
        );
        let mut bytes = Vec::new();
        a.serialize_state(&mut bytes);
        let (mut b, dir_b) = model("serialize-emt-b");
        b.deserialize_state(&bytes).unwrap();
        let t0 = t;
        let mut tb = t0;
        for j in 0..60 {
            if j == 30 {
                a.set_real(vr::R_LOAD, 9.0, &log).unwrap();
                b.set_real(vr::R_LOAD, 9.0, &log).unwrap();
            }
            step(&mut a, &mut t);
            step(&mut b, &mut tb);
            for v in [
                vr::I_INST,
                vr::V_PCC_INST,
                vr::dg(1, vr::P),
                vr::dg(3, vr::V_OUT),
            ] {
                let (x, y) = (a.get_real(v, &log).unwrap(), b.get_real(v, &log).unwrap());
                assert_eq!(x.to_bits(), y.to_bits(), "step {j}, vr {v}: {x} vs {y}");
            }
        }
        // A malformed schedule is refused.
        let mut bad = bytes.clone();
        // From the end: the meters (length + 4·(n+2) values), seen, substeps, then h_s, R, L.
        let at = bytes.len() - (8 + 32 * (a.n + 2)) - 16 - 24;
        bad[at..at + 8].copy_from_slice(&f64::NAN.to_bits().to_le_bytes());
        assert!(b.deserialize_state(&bad).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
        std::fs::remove_dir_all(&dir_b).unwrap();
    }

    #[test]
    fn a_non_finite_solution_is_refused_not_returned() {
        let log = Logger::silent("test");
        for fidelity in [1, 2] {
            let (mut m, dir) = model(&format!("input-{fidelity}"));
            m.set_integer(vr::FIDELITY, fidelity, &log).unwrap();
            m.exit_initialization_mode(&log).unwrap();
            assert!(matches!(m.do_step(0.0, 1e-4, &log), StepOutcome::Completed));
            let before = m.get_real(vr::I, &log).unwrap();
            let input = if fidelity == 1 {
                vr::V_REF
            } else {
                vr::V_REF_INST
            };
            m.set_real(vr::dg(1, input), 1e308, &log).unwrap();
            match m.do_step(1e-4, 1e-4, &log) {
                StepOutcome::Error(e) => assert!(e.contains("not finite"), "{e}"),
                other => panic!("fidelity {fidelity}: {other:?}"),
            }
            // The outputs keep their values from before the refused step.
            assert_eq!(m.get_real(vr::I, &log).unwrap().to_bits(), before.to_bits());
            std::fs::remove_dir_all(&dir).unwrap();
        }
        let (mut m, dir) = model("parameter");
        m.set_real(vr::dg(1, vr::L_LINE), 1e308, &log).unwrap();
        let refused = match m.exit_initialization_mode(&log) {
            Err(e) => e.contains("not finite"),
            Ok(()) => {
                matches!(m.do_step(0.0, 1e-4, &log), StepOutcome::Error(e) if e.contains("not finite"))
            }
        };
        assert!(refused, "L_line_1 = 1e308 must be refused");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
