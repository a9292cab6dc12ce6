//! The model of `DgController.fmu` (the binary is the crate in `fmu/`): the control law of one DG (crate `controller`) as an FMI 2.0
//! Co-Simulation FMU. One binary serves every DG of a string: the parameter `dg_index` picks
//! the DG, and the dispatch curves of all DGs come from `resources/dispatch_table.json`.
//!
//! Fidelity (parameter `fidelity`): 1 = phasor, the FMU is fed the string current `I` (RMS)
//! and its own `P`, `Q`; 2 = EMT, it is fed its own instantaneous output voltage `v` and the
//! instantaneous string current `i` and measures `P`, `Q`, `I` itself (SOGI front end).
//!
//! Outputs depend on the state only: an output read after `fmi2DoStep(t, h)` is the law's
//! output at `t + h`, computed from the inputs set before that step (held over it).
//!
//! The variable table ([`variables`]) is the single source of truth: the runtime checks of
//! the FMI layer, `modelDescription.xml` and its GUID, and the HTML documentation are all
//! generated from it. Start values of the parameters come from `resources/controller.json`,
//! which `cascade-fmu build` writes from the microgrid configuration; so the GUID, a hash of
//! the interface including start values, changes with the configuration.

use controller::{
    Curves, DgLaw, DgState, Flags, FrontEndState, Measurement, Output, Params, Scheme,
};
use design::{Config, DispatchTable};
use fmu_src::model::{Fmi2Model, InstantiateArgs, LogCategory, StepOutcome, VariableInfo};
use fmu_src::state_io::{Reader, Writer};
use fmu_src::Logger;
use model_description::builder::{ModelInfo, VarDef, VarType};
use model_description::FmiModelDescription;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// File names inside `resources/`.
pub const TABLE_FILE: &str = "dispatch_table.json";
pub const DEFAULTS_FILE: &str = "controller.json";

/// The parameter defaults of a string, written to `resources/controller.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerDefaults {
    pub format: String,
    /// DG names in string order.
    pub names: Vec<String>,
    /// Ratings, W (proportional sharing uses `P_max,i / Σ P_max`).
    pub p_max_w: Vec<f64>,
    pub v_pcc_v: f64,
    pub f_min_hz: f64,
    pub f_max_hz: f64,
    pub h_hz_per_pu: f64,
    pub s_base_va: f64,
    pub w_c_rad_s: f64,
    pub i_min_a: f64,
    pub phi_min: f64,
    /// Phase-rate term (`controller::PhaseRate`): gain, 0 = off (absent in older files).
    #[serde(default)]
    pub k_psi: f64,
    /// Phase-rate term: corner of the angle filter, rad/s.
    #[serde(default = "default_w_psi")]
    pub w_psi_rad_s: f64,
}

fn default_w_psi() -> f64 {
    controller::PhaseRate::<f64>::off().w_psi_rad_s
}

impl ControllerDefaults {
    pub const FORMAT: &'static str = "cascade-fmu controller defaults v1";

    pub fn from_config(cfg: &Config) -> ControllerDefaults {
        let g = &cfg.grid;
        ControllerDefaults {
            format: Self::FORMAT.into(),
            names: cfg.dg.iter().map(|d| d.name.clone()).collect(),
            p_max_w: cfg.dg.iter().map(|d| d.p_max_w).collect(),
            v_pcc_v: g.v_pcc_v,
            f_min_hz: g.f_min_hz,
            f_max_hz: g.f_max_hz,
            h_hz_per_pu: g.h_hz_per_pu,
            s_base_va: g.s_base_va,
            w_c_rad_s: g.w_c_rad_s,
            i_min_a: cfg.i_min_a(),
            phi_min: g.phi_min,
            k_psi: g.k_psi,
            w_psi_rad_s: g.w_psi_rad_s,
        }
    }

    pub fn from_json(text: &str) -> Result<ControllerDefaults, String> {
        let d: ControllerDefaults = serde_json::from_str(text).map_err(|e| e.to_string())?;
        if d.format != Self::FORMAT {
            return Err(format!(
                "format `{}` is not `{}`",
                design::config::one_line(&d.format),
                Self::FORMAT
            ));
        }
        if d.names.is_empty() || d.names.len() != d.p_max_w.len() {
            return Err("names and p_max_w must list the same DGs (at least one)".into());
        }
        Ok(d)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("serialisable")
    }
}

/// Value references (unique over all types).
pub mod vr {
    pub const DG_INDEX: u32 = 0;
    pub const V_PCC: u32 = 1;
    pub const F_MIN: u32 = 2;
    pub const F_MAX: u32 = 3;
    pub const H: u32 = 4;
    pub const S_BASE: u32 = 5;
    pub const W_C: u32 = 6;
    pub const I_MIN: u32 = 7;
    pub const PHI_MIN: u32 = 8;
    pub const SCHEME: u32 = 9;
    pub const FIDELITY: u32 = 10;
    pub const THETA0: u32 = 11;
    pub const TABLE_FILE: u32 = 12;
    pub const K_PSI: u32 = 13;
    pub const W_PSI: u32 = 14;
    pub const I: u32 = 20;
    pub const P: u32 = 21;
    pub const Q: u32 = 22;
    pub const V_INST: u32 = 23;
    pub const I_INST: u32 = 24;
    pub const F: u32 = 30;
    pub const OMEGA: u32 = 31;
    pub const THETA: u32 = 32;
    pub const V_REF: u32 = 33;
    pub const V_REF_INST: u32 = 34;
    pub const PHI: u32 = 35;
    pub const P_F: u32 = 36;
    pub const Q_F: u32 = 37;
    pub const FLAGS: u32 = 38;
    pub const I_USED: u32 = 39;
}

const NO_INPUTS: &[u32] = &[];

fn real(unit: &'static str, start: Option<f64>) -> VarType {
    VarType::real(Some(unit), start)
}

fn bounded_int(start: i32, min: i32, max: i32) -> VarType {
    VarType::Integer {
        start: Some(start),
        min: Some(min),
        max: Some(max),
    }
}

/// The variable table, with parameter start values from `d`.
pub fn variables(d: &ControllerDefaults) -> Vec<VarDef> {
    let n = d.names.len() as i32;
    vec![
        VarDef::parameter("dg_index", vr::DG_INDEX, bounded_int(1, 1, n.max(1)))
            .describe("Position of this DG in the string, 1-based (row of the dispatch table)"),
        VarDef::parameter("V_pcc", vr::V_PCC, real("V", Some(d.v_pcc_v)))
            .describe("Rated PCC voltage (RMS): V_ref = phi * V_pcc"),
        VarDef::parameter("f_min", vr::F_MIN, real("Hz", Some(d.f_min_hz)))
            .describe("Lowest frequency; the frequency at no load"),
        VarDef::parameter("f_max", vr::F_MAX, real("Hz", Some(d.f_max_hz)))
            .describe("Highest frequency (the law is clamped to it)"),
        VarDef::parameter("h", vr::H, real("Hz", Some(d.h_hz_per_pu)))
            .describe("Frequency gain h in Hz per unit of S_base: f = f_min + (h/phi) P_f / S_base"),
        VarDef::parameter("S_base", vr::S_BASE, real("VA", Some(d.s_base_va)))
            .describe("Base power of the per-unit frequency law"),
        VarDef::parameter("w_c", vr::W_C, real("rad/s", Some(d.w_c_rad_s)))
            .describe("Cut-off of the first-order P and Q filters"),
        VarDef::parameter("I_min", vr::I_MIN, real("A", Some(d.i_min_a)))
            .describe("Minimum-current guard: below it phi is evaluated at I_min (start-up, no load)"),
        VarDef::parameter("phi_min", vr::PHI_MIN, real("1", Some(d.phi_min)))
            .describe("Floor of phi in the frequency law h/phi"),
        VarDef::parameter("k_psi", vr::K_PSI, real("1", Some(d.k_psi)))
            .describe("Phase-rate term (option, 0 = off, the paper's law): adds k_psi w_psi/(2 pi) wrap(psi - psi_f) Hz to f, psi = atan2(Q, P); in [0, 1); zero in steady state, speeds up synchronisation (0.6 suggested)"),
        VarDef::parameter("w_psi", vr::W_PSI, real("rad/s", Some(d.w_psi_rad_s)))
            .describe("Phase-rate term: cut-off of the first-order filter of the power angle psi"),
        VarDef::parameter("scheme", vr::SCHEME, bounded_int(1, 1, 2))
            .describe("1 = optimal economic sharing (the paper's scheme), 2 = proportional sharing by ratings"),
        VarDef::parameter("fidelity", vr::FIDELITY, bounded_int(1, 1, 2))
            .describe("1 = phasor (inputs I, P, Q), 2 = EMT (inputs v, i; P, Q, I measured by the FMU)"),
        VarDef::parameter("theta0", vr::THETA0, real("rad", Some(0.0)))
            .describe("Initial phase of the voltage reference"),
        VarDef::parameter("table_file", vr::TABLE_FILE, VarType::string(Some("")))
            .describe("Dispatch table JSON overriding resources/dispatch_table.json (empty: use resources; relative paths are relative to resources/)"),
        VarDef::input("I", vr::I, real("A", Some(0.0)))
            .describe("Phasor fidelity: measured string current, RMS"),
        VarDef::input("P", vr::P, real("W", Some(0.0)))
            .describe("Phasor fidelity: own active power at the output terminals"),
        VarDef::input("Q", vr::Q, real("var", Some(0.0)))
            .describe("Phasor fidelity: own reactive power at the output terminals"),
        VarDef::input("v", vr::V_INST, real("V", Some(0.0)))
            .describe("EMT fidelity: own instantaneous output voltage"),
        VarDef::input("i", vr::I_INST, real("A", Some(0.0)))
            .describe("EMT fidelity: instantaneous string current (out of the positive terminal)"),
        VarDef::output("f", vr::F, real("Hz", None))
            .depends_on(NO_INPUTS)
            .describe("Frequency of the voltage reference"),
        VarDef::output("omega", vr::OMEGA, real("rad/s", None))
            .depends_on(NO_INPUTS)
            .describe("2 pi f"),
        VarDef::output("theta", vr::THETA, real("rad", None))
            .depends_on(NO_INPUTS)
            .describe("Phase of the voltage reference, in [0, 2 pi)"),
        VarDef::output("V_ref", vr::V_REF, real("V", None))
            .depends_on(NO_INPUTS)
            .describe("RMS amplitude of the voltage reference, phi * V_pcc"),
        VarDef::output("v_ref", vr::V_REF_INST, real("V", None))
            .depends_on(NO_INPUTS)
            .describe("Instantaneous voltage reference sqrt(2) V_ref sin(theta)"),
        VarDef::output("phi", vr::PHI, real("1", None))
            .depends_on(NO_INPUTS)
            .describe("Share phi = g_i(I) / sum_j g_j(I)"),
        VarDef::output("P_f", vr::P_F, real("W", None))
            .depends_on(NO_INPUTS)
            .describe("Filtered active power"),
        VarDef::output("Q_f", vr::Q_F, real("var", None))
            .depends_on(NO_INPUTS)
            .describe("Filtered reactive power"),
        VarDef::output("flags", vr::FLAGS, VarType::integer(None))
            .depends_on(NO_INPUTS)
            .describe("Guards active in the last step (bit set): 1 low current, 2 load beyond the table, 4 bad current, 8 bad power, 16 power clamped, 32 phi floor, 64 f clamped at f_max, 128 f clamped at f_min"),
        VarDef::output("I_used", vr::I_USED, real("A", None))
            .depends_on(NO_INPUTS)
            .describe("The string current the law used in the last step (last valid measurement)"),
    ]
}

/// Everything in the model description besides the variables.
pub fn model_info() -> ModelInfo {
    fmu_common::project_model_info::<DgControllerFmu>(
        "One DG controller of the optimal decentralised economic sharing scheme for cascaded inverters",
    )
}

/// The model description for a string's defaults.
pub fn model_description(d: &ControllerDefaults) -> Result<FmiModelDescription, String> {
    fmu_common::describe::<DgControllerFmu>(model_info(), &variables(d))
}

/// A resource file as text: only a regular file of at most `fmu_common::MAX_RESOURCE_BYTES`
/// (a `table_file` naming `/dev/zero` or a FIFO must fail, not exhaust memory or block the
/// importer).
fn read_file(dir: &Path, name: &str) -> Result<String, String> {
    fmu_common::read_resource(dir, name)
}

fn read_defaults(resource_dir: Option<&Path>) -> Result<(PathBuf, ControllerDefaults), String> {
    let dir = resource_dir.ok_or("no fmuResourceLocation given: resources/ is needed")?;
    let d = ControllerDefaults::from_json(&read_file(dir, DEFAULTS_FILE)?)
        .map_err(|e| format!("resources/{DEFAULTS_FILE}: {e}"))?;
    Ok((dir.to_path_buf(), d))
}

fn read_table(dir: &Path, name: &str) -> Result<DispatchTable, String> {
    DispatchTable::from_json(&read_file(dir, name)?).map_err(|e| format!("{name}: {e}"))
}

/// The parameters as set.
#[derive(Clone, Debug, PartialEq)]
struct Parameters {
    dg_index: i32,
    v_pcc_v: f64,
    f_min_hz: f64,
    f_max_hz: f64,
    h: f64,
    s_base_va: f64,
    w_c: f64,
    i_min_a: f64,
    phi_min: f64,
    k_psi: f64,
    w_psi: f64,
    scheme: i32,
    fidelity: i32,
    theta0_rad: f64,
    table_file: String,
}

/// The DG controller FMU.
#[derive(Clone, Debug)]
pub struct DgControllerFmu {
    vars: Vec<VariableInfo>,
    resource_dir: PathBuf,
    defaults: ControllerDefaults,
    table: DispatchTable,
    flat: (Vec<f64>, Vec<f64>, Vec<f64>),
    par: Parameters,
    /// I, P, Q, v, i.
    inputs: [f64; 5],
    law: Option<DgLaw<f64>>,
    state: DgState<f64>,
    front: FrontEndState<f64>,
    out: Output<f64>,
    /// Flags already reported with a warning (reported again only when they newly appear).
    reported_flags: u32,
}

/// Flags worth a warning when they appear.
const WARN_FLAGS: u32 = Flags::ABOVE_TABLE
    | Flags::BAD_CURRENT
    | Flags::BAD_POWER
    | Flags::POWER_CLAMPED
    | Flags::FREQ_HIGH
    | Flags::FREQ_LOW;

fn flag_names(bits: u32) -> String {
    let names = [
        (Flags::LOW_CURRENT, "current below I_min"),
        (
            Flags::ABOVE_TABLE,
            "load beyond the dispatch table (units at their limits)",
        ),
        (
            Flags::BAD_CURRENT,
            "current input negative or not finite (last valid value held)",
        ),
        (Flags::BAD_POWER, "power input not finite (filter held)"),
        (Flags::POWER_CLAMPED, "power input beyond 1e12 (clamped)"),
        (Flags::PHI_FLOOR, "phi below phi_min"),
        (Flags::FREQ_HIGH, "frequency clamped at f_max"),
        (Flags::FREQ_LOW, "frequency clamped at f_min"),
    ];
    names
        .iter()
        .filter(|(b, _)| bits & b != 0)
        .map(|(_, n)| *n)
        .collect::<Vec<_>>()
        .join(", ")
}

impl DgControllerFmu {
    fn law_params(&self) -> Result<Params<f64>, String> {
        let p = &self.par;
        let n = self.table.n();
        if p.dg_index < 1 || p.dg_index as usize > n {
            return Err(format!(
                "dg_index = {} is not a DG of the dispatch table (1..={n})",
                p.dg_index
            ));
        }
        let index = (p.dg_index - 1) as usize;
        let scheme = match p.scheme {
            1 => Scheme::Optimal,
            2 => {
                let total: f64 = self.defaults.p_max_w.iter().sum();
                let rating = self.defaults.p_max_w.get(index).copied().unwrap_or(0.0);
                Scheme::Proportional {
                    phi: rating / total,
                }
            }
            s => return Err(format!("scheme = {s}: 1 (optimal) or 2 (proportional)")),
        };
        if !(p.fidelity == 1 || p.fidelity == 2) {
            return Err(format!("fidelity = {}: 1 (phasor) or 2 (EMT)", p.fidelity));
        }
        let params = Params {
            index,
            v_pcc_v: p.v_pcc_v,
            f_min_hz: p.f_min_hz,
            f_max_hz: p.f_max_hz,
            h_hz_per_pu: p.h,
            s_base_va: p.s_base_va,
            w_c_rad_s: p.w_c,
            i_min_a: p.i_min_a,
            phi_min: p.phi_min,
            scheme,
            phase_rate: controller::PhaseRate {
                k_psi: p.k_psi,
                w_psi_rad_s: p.w_psi,
            },
        };
        params.validate().map_err(|e| match e {
            controller::LawError::BadParam(name) => {
                format!("parameter {}: out of range", fmi_name(name))
            }
            controller::LawError::IndexOutOfRange => "dg_index out of range".into(),
        })?;
        Ok(params)
    }

    fn curves(&self) -> Result<Curves<'_, f64>, String> {
        curves_of(&self.flat)
    }

    /// Builds the law for step `dt` (the initial state too when `reset_state`).
    fn build_law(&mut self, dt: f64, reset_state: bool) -> Result<(), String> {
        let params = self.law_params()?;
        let law = DgLaw::new(params, dt).map_err(|e| format!("step size {dt} s: {e:?}"))?;
        if reset_state {
            let curves = self.curves()?;
            self.state = law.initial_state(&curves, self.par.theta0_rad / std::f64::consts::TAU);
            self.front = FrontEndState::default();
        }
        self.out = law.output(&self.state);
        self.law = Some(law);
        Ok(())
    }

    fn load_override_table(&mut self) -> Result<(), String> {
        let name = self.par.table_file.trim();
        let table = if name.is_empty() {
            read_table(&self.resource_dir, TABLE_FILE)?
        } else {
            let p = Path::new(name);
            let (dir, file) = match (p.parent(), p.file_name()) {
                (Some(d), Some(f)) => (self.resource_dir.join(d), f.to_string_lossy().into_owned()),
                _ => {
                    return Err(format!(
                        "table_file `{}` is not a file name",
                        design::config::one_line(name)
                    ))
                }
            };
            read_table(&dir, &file)?
        };
        self.flat = table.flat::<f64>();
        self.table = table;
        Ok(())
    }
}

/// The view of a table already checked by `DispatchTable::check`.
fn curves_of(flat: &(Vec<f64>, Vec<f64>, Vec<f64>)) -> Result<Curves<'_, f64>, String> {
    Curves::prevalidated(&flat.0, &flat.1, &flat.2).map_err(|e| format!("dispatch table: {e:?}"))
}

/// The FMI name of a law parameter.
fn fmi_name(law_name: &str) -> &str {
    match law_name {
        "v_pcc_v" => "V_pcc",
        "f_min_hz" => "f_min",
        "f_max_hz" => "f_max",
        "h_hz_per_pu" => "h",
        "s_base_va" => "S_base",
        "w_c_rad_s" => "w_c",
        "i_min_a" => "I_min",
        "w_psi_rad_s" => "w_psi",
        other => other,
    }
}

impl Fmi2Model for DgControllerFmu {
    const MODEL_IDENTIFIER: &'static str = "DgController";
    /// Not used: the GUID depends on `resources/controller.json` (see `expected_guid`).
    const GUID: &'static str = "";
    const LOG_CATEGORIES: &'static [LogCategory] = &[];

    fn expected_guid(resource_dir: Option<&Path>) -> Result<Cow<'static, str>, String> {
        let (_, d) = read_defaults(resource_dir)?;
        Ok(Cow::Owned(model_description(&d)?.guid))
    }

    fn instantiate(args: &InstantiateArgs<'_>, _log: &Logger) -> Result<Self, String> {
        let (dir, defaults) = read_defaults(args.resource_dir)?;
        let table = read_table(&dir, TABLE_FILE).map_err(|e| format!("resources/{e}"))?;
        if table.n() != defaults.names.len() {
            return Err(format!(
                "resources/{TABLE_FILE} has {} DGs, resources/{DEFAULTS_FILE} {}",
                table.n(),
                defaults.names.len()
            ));
        }
        let par = Parameters {
            dg_index: 1,
            v_pcc_v: defaults.v_pcc_v,
            f_min_hz: defaults.f_min_hz,
            f_max_hz: defaults.f_max_hz,
            h: defaults.h_hz_per_pu,
            s_base_va: defaults.s_base_va,
            w_c: defaults.w_c_rad_s,
            i_min_a: defaults.i_min_a,
            phi_min: defaults.phi_min,
            k_psi: defaults.k_psi,
            w_psi: defaults.w_psi_rad_s,
            scheme: 1,
            fidelity: 1,
            theta0_rad: 0.0,
            table_file: String::new(),
        };
        let mut m = DgControllerFmu {
            vars: fmu_common::variable_infos(&variables(&defaults)),
            resource_dir: dir,
            flat: table.flat::<f64>(),
            table,
            defaults,
            par,
            inputs: [0.0; 5],
            law: None,
            state: DgState::default(),
            front: FrontEndState::default(),
            out: Output::default(),
            reported_flags: 0,
        };
        // Provisional outputs with the default parameters (readable in initialization mode).
        m.build_law(1.0 / 12_800.0, true)?;
        Ok(m)
    }

    fn variables(&self) -> &[VariableInfo] {
        &self.vars
    }

    fn exit_initialization_mode(&mut self, _log: &Logger) -> Result<(), String> {
        if !self.par.table_file.trim().is_empty() {
            self.load_override_table()?;
        }
        let dt = self.law.map_or(1.0 / 12_800.0, |l| l.dt_s());
        self.build_law(dt, true)
    }

    fn get_real(&mut self, vr: u32, _log: &Logger) -> Result<f64, String> {
        let p = &self.par;
        let o = &self.out;
        Ok(match vr {
            vr::V_PCC => p.v_pcc_v,
            vr::F_MIN => p.f_min_hz,
            vr::F_MAX => p.f_max_hz,
            vr::H => p.h,
            vr::S_BASE => p.s_base_va,
            vr::W_C => p.w_c,
            vr::I_MIN => p.i_min_a,
            vr::PHI_MIN => p.phi_min,
            vr::K_PSI => p.k_psi,
            vr::W_PSI => p.w_psi,
            vr::THETA0 => p.theta0_rad,
            vr::I => self.inputs[0],
            vr::P => self.inputs[1],
            vr::Q => self.inputs[2],
            vr::V_INST => self.inputs[3],
            vr::I_INST => self.inputs[4],
            vr::F => o.f_hz,
            vr::OMEGA => o.omega_rad_s,
            vr::THETA => o.theta_rad,
            vr::V_REF => o.v_ref_rms_v,
            vr::V_REF_INST => o.v_ref_v,
            vr::PHI => o.phi,
            vr::P_F => o.p_f_w,
            vr::Q_F => o.q_f_w,
            vr::I_USED => self.state.i_a,
            _ => return Err(format!("no Real variable with value reference {vr}")),
        })
    }

    fn set_real(&mut self, vr: u32, value: f64, _log: &Logger) -> Result<(), String> {
        let is_param = matches!(
            vr,
            vr::V_PCC..=vr::PHI_MIN | vr::THETA0 | vr::K_PSI | vr::W_PSI
        );
        if is_param && !value.is_finite() {
            return Err(format!("parameter value {value} is not finite"));
        }
        let p = &mut self.par;
        match vr {
            vr::V_PCC => p.v_pcc_v = value,
            vr::F_MIN => p.f_min_hz = value,
            vr::F_MAX => p.f_max_hz = value,
            vr::H => p.h = value,
            vr::S_BASE => p.s_base_va = value,
            vr::W_C => p.w_c = value,
            vr::I_MIN => p.i_min_a = value,
            vr::PHI_MIN => p.phi_min = value,
            vr::K_PSI => p.k_psi = value,
            vr::W_PSI => p.w_psi = value,
            vr::THETA0 => p.theta0_rad = value,
            // Inputs: any value; the law's guards define what NaN/±Inf/absurd values do.
            vr::I => self.inputs[0] = value,
            vr::P => self.inputs[1] = value,
            vr::Q => self.inputs[2] = value,
            vr::V_INST => self.inputs[3] = value,
            vr::I_INST => self.inputs[4] = value,
            _ => return Err(format!("Real variable {vr} cannot be set")),
        }
        if is_param {
            // Provisional outputs follow the parameters during initialization; a bad value is
            // reported when initialization ends.
            let dt = self.law.map_or(1.0 / 12_800.0, |l| l.dt_s());
            let _ = self.build_law(dt, true);
        }
        Ok(())
    }

    fn get_integer(&mut self, vr: u32, _log: &Logger) -> Result<i32, String> {
        Ok(match vr {
            vr::DG_INDEX => self.par.dg_index,
            vr::SCHEME => self.par.scheme,
            vr::FIDELITY => self.par.fidelity,
            vr::FLAGS => self.out.flags.0 as i32,
            _ => return Err(format!("no Integer variable with value reference {vr}")),
        })
    }

    fn set_integer(&mut self, vr: u32, value: i32, _log: &Logger) -> Result<(), String> {
        match vr {
            vr::DG_INDEX => {
                let n = self.table.n() as i32;
                if !(1..=n).contains(&value) {
                    return Err(format!("dg_index = {value} is not in 1..={n}"));
                }
                self.par.dg_index = value;
            }
            vr::SCHEME if value == 1 || value == 2 => self.par.scheme = value,
            vr::SCHEME => return Err(format!("scheme = {value}: 1 (optimal) or 2 (proportional)")),
            vr::FIDELITY if value == 1 || value == 2 => self.par.fidelity = value,
            vr::FIDELITY => return Err(format!("fidelity = {value}: 1 (phasor) or 2 (EMT)")),
            _ => return Err(format!("Integer variable {vr} cannot be set")),
        }
        let dt = self.law.map_or(1.0 / 12_800.0, |l| l.dt_s());
        let _ = self.build_law(dt, true);
        Ok(())
    }

    fn get_string(&mut self, vr: u32, _log: &Logger) -> Result<Cow<'_, str>, String> {
        match vr {
            vr::TABLE_FILE => Ok(Cow::Borrowed(&self.par.table_file)),
            _ => Err(format!("no String variable with value reference {vr}")),
        }
    }

    fn set_string(&mut self, vr: u32, value: &str, _log: &Logger) -> Result<(), String> {
        match vr {
            vr::TABLE_FILE => {
                self.par.table_file = value.to_string();
                // Provisional outputs (readable in initialization mode, e.g. V_ref, phi)
                // with the table named; one that cannot be read is reported by
                // fmi2ExitInitializationMode.
                if self.load_override_table().is_ok() {
                    let dt = self.law.map_or(1.0 / 12_800.0, |l| l.dt_s());
                    let _ = self.build_law(dt, true);
                }
                Ok(())
            }
            _ => Err(format!("String variable {vr} cannot be set")),
        }
    }

    fn do_step(&mut self, _t: f64, h: f64, log: &Logger) -> StepOutcome {
        let need = self.law.is_none_or(|l| l.dt_s() != h);
        if need {
            if let Err(e) = self.build_law(h, false) {
                return StepOutcome::Error(e);
            }
        }
        let Some(law) = self.law.as_ref() else {
            return StepOutcome::Error("the law was not built".into());
        };
        let curves = match curves_of(&self.flat) {
            Ok(c) => c,
            Err(e) => return StepOutcome::Error(e),
        };
        let [i, p, q, v, i_inst] = self.inputs;
        self.out = if self.par.fidelity == 2 {
            law.step_instantaneous(&curves, &mut self.state, &mut self.front, v, i_inst)
        } else {
            law.step(
                &curves,
                &mut self.state,
                &Measurement {
                    i_rms_a: i,
                    p_w: p,
                    q_var: q,
                },
            )
        };
        let flags = self.out.flags.0;
        let fresh = flags & WARN_FLAGS & !self.reported_flags;
        self.reported_flags = flags & WARN_FLAGS;
        if fresh != 0 {
            let msg = format!("DG {}: {}", self.par.dg_index, flag_names(fresh));
            log.event(format_args!("{msg}"));
            return StepOutcome::Warning(msg);
        }
        StepOutcome::Completed
    }

    fn serialize_state(&self, out: &mut Vec<u8>) {
        let mut w = Writer::new(out);
        let p = &self.par;
        for x in [p.dg_index, p.scheme, p.fidelity] {
            w.i32(x);
        }
        w.f64s(&[
            p.v_pcc_v,
            p.f_min_hz,
            p.f_max_hz,
            p.h,
            p.s_base_va,
            p.w_c,
            p.i_min_a,
            p.phi_min,
            p.theta0_rad,
            p.k_psi,
            p.w_psi,
        ]);
        w.str(&p.table_file);
        w.f64s(&self.inputs);
        w.bool(self.law.is_some());
        w.f64(self.law.map_or(0.0, |l| l.dt_s()));
        let s = &self.state;
        w.f64s(&[
            s.theta_turns,
            s.theta_lo_turns,
            s.p_f_w,
            s.q_f_w,
            s.i_a,
            s.phi,
            s.psi_f_rad,
            s.psi_err_rad,
        ]);
        w.u32(s.flags);
        w.bool(s.psi_valid);
        let f = &self.front;
        w.f64s(&[f.v_alpha, f.v_beta, f.i_alpha, f.i_beta]);
        w.u32(self.reported_flags);
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        let mut r = Reader::new(bytes);
        let mut par = self.par.clone();
        par.dg_index = r.i32()?;
        par.scheme = r.i32()?;
        par.fidelity = r.i32()?;
        let v = r.f64s()?;
        if v.len() != 11 {
            return Err("parameter block has the wrong length".into());
        }
        [
            par.v_pcc_v,
            par.f_min_hz,
            par.f_max_hz,
            par.h,
            par.s_base_va,
            par.w_c,
            par.i_min_a,
            par.phi_min,
            par.theta0_rad,
            par.k_psi,
            par.w_psi,
        ] = [
            v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10],
        ];
        par.table_file = r.str()?.to_string();
        let inputs = r.f64s()?;
        let has_law = r.bool()?;
        let dt = r.f64()?;
        let s = r.f64s()?;
        let flags = r.u32()?;
        let psi_valid = r.bool()?;
        let fe = r.f64s()?;
        let reported = r.u32()?;
        r.finish()?;
        if inputs.len() != 5 || s.len() != 8 || fe.len() != 4 {
            return Err("state block has the wrong length".into());
        }
        if !s.iter().chain(&fe).all(|x| x.is_finite()) {
            return Err("state holds non-finite values".into());
        }
        let old_table_file = std::mem::replace(&mut self.par, par).table_file;
        if self.par.table_file != old_table_file {
            if let Err(e) = self.load_override_table() {
                return Err(format!("restoring table_file: {e}"));
            }
        }
        self.inputs = [inputs[0], inputs[1], inputs[2], inputs[3], inputs[4]];
        self.state = DgState {
            theta_turns: s[0],
            theta_lo_turns: s[1],
            p_f_w: s[2],
            q_f_w: s[3],
            i_a: s[4],
            phi: s[5],
            flags,
            psi_f_rad: s[6],
            psi_err_rad: s[7],
            psi_valid,
        };
        self.front = FrontEndState {
            v_alpha: fe[0],
            v_beta: fe[1],
            i_alpha: fe[2],
            i_beta: fe[3],
        };
        self.reported_flags = reported;
        if has_law {
            self.build_law(dt, false)?;
        } else {
            self.law = None;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn resources(tag: &str) -> PathBuf {
        let cfg = Config::from_toml_str(include_str!("../../../examples/paper.toml")).unwrap();
        let dir =
            std::env::temp_dir().join(format!("dg-controller-test-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(TABLE_FILE), cfg.table().unwrap().to_json()).unwrap();
        std::fs::write(
            dir.join(DEFAULTS_FILE),
            ControllerDefaults::from_config(&cfg).to_json(),
        )
        .unwrap();
        dir
    }

    fn model(dir: &Path) -> DgControllerFmu {
        let args = InstantiateArgs {
            instance_name: "test",
            resource_dir: Some(dir),
            resource_location: None,
            guid: "",
            visible: false,
            logging_on: false,
        };
        DgControllerFmu::instantiate(&args, &Logger::silent("test")).unwrap()
    }

    #[test]
    fn table_file_must_be_a_small_regular_file() {
        let dir = resources("table-file");
        let log = Logger::silent("test");
        // A device would be read without end (found by the misuse suite: /dev/zero made the FMU
        // allocate until the address space was exhausted); a folder is no file either.
        std::fs::create_dir_all(dir.join("folder")).unwrap();
        for bad in ["/dev/zero", "/dev/null", "folder"] {
            let mut m = model(&dir);
            m.set_string(vr::TABLE_FILE, bad, &log).unwrap();
            let e = m.exit_initialization_mode(&log).unwrap_err();
            assert!(e.contains("not a regular file"), "{bad}: {e}");
        }
        let big = dir.join("big.json");
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(fmu_common::MAX_RESOURCE_BYTES + 1).unwrap();
        let mut m = model(&dir);
        m.set_string(vr::TABLE_FILE, "big.json", &log).unwrap();
        let e = m.exit_initialization_mode(&log).unwrap_err();
        assert!(e.contains("more than the"), "{e}");
        // The shipped table by its name still works.
        let mut m = model(&dir);
        m.set_string(vr::TABLE_FILE, TABLE_FILE, &log).unwrap();
        m.exit_initialization_mode(&log).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
