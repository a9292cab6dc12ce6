//! The adapter between the FMI layer and the control law: the model's fields (where the
//! variable table's rows keep their values), building the law from the parameters, the step,
//! and the warnings a step reports.

use crate::defaults::{read_table, TABLE_FILE};
use crate::table::{check_fidelity, check_scheme};
use crate::{ControllerDefaults, DEFAULTS_FILE};
use controller::{
    Command, Curves, DgLaw, DgState, DgUnit, Flags, FrontEndState, InnerError, InnerGains,
    InnerLoop, InnerSamples, InnerState, LineDrop, Measurement, Output, Params, PhaseRate, Scheme,
    SAMPLE_PERIOD_S,
};
use design::DispatchTable;
use fmi_export::model::{Fmi2Model, InstantiateArgs, LogCategory, StepOutcome, VariableInfo};
use fmi_export::Logger;
use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// The parameters that belong to the FMU rather than to the law.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Settings {
    /// `dg_index`, 1-based.
    pub dg_index: i32,
    /// `scheme` code.
    pub scheme: i32,
    /// `fidelity` code.
    pub fidelity: i32,
    pub theta0_rad: f64,
    pub table_file: String,
}

/// The inputs as set.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Inputs {
    /// Phasor: string current, A RMS.
    pub i_rms_a: f64,
    /// Phasor: own active power, W.
    pub p_w: f64,
    /// Phasor: own reactive power, var.
    pub q_var: f64,
    /// EMT: own instantaneous output voltage, V.
    pub v_v: f64,
    /// EMT: instantaneous string current, A.
    pub i_a: f64,
    /// EMT with the double loop: own filter inductor current, A.
    pub i_f_a: f64,
}

/// The DG controller FMU.
#[derive(Clone, Debug)]
pub struct DgControllerFmu {
    vars: Vec<VariableInfo>,
    resource_dir: PathBuf,
    defaults: ControllerDefaults,
    pub(crate) table: DispatchTable,
    flat: (Vec<f64>, Vec<f64>, Vec<f64>),
    /// The law's parameters as set (`index` and `scheme` are filled in from `dg_index` and
    /// `scheme` when the law is built).
    pub(crate) params: Params<f64>,
    pub(crate) settings: Settings,
    pub(crate) inputs: Inputs,
    pub(crate) law: Option<DgLaw<f64>>,
    pub(crate) state: DgState<f64>,
    pub(crate) front: FrontEndState<f64>,
    pub(crate) out: Output<f64>,
    /// The double loop's gains and the line-drop compensation as set.
    pub(crate) gains: InnerGains<f64>,
    pub(crate) line_drop: LineDrop<f64>,
    /// The unit built from them with the law (`controller::DgUnit`, as the native loop runs
    /// it), its double loop's state, the phasor compensation's lead, and its last command.
    pub(crate) unit: DgUnit<f64>,
    pub(crate) inner_st: InnerState<f64>,
    pub(crate) lead_rad: f64,
    pub(crate) cmd: Command<f64>,
    /// Flags already reported with a warning (reported again only when they newly appear).
    pub(crate) reported_flags: u32,
}

/// Flags worth a warning when they appear.
const WARN_FLAGS: u32 = Flags::ABOVE_TABLE
    | Flags::BAD_CURRENT
    | Flags::BAD_POWER
    | Flags::POWER_CLAMPED
    | Flags::FREQ_HIGH
    | Flags::FREQ_LOW;

/// The first output of a step (by its variable name) that is not finite. Every step asks,
/// so the common answer is one branch-free sum (`x · 0` is ±0 for a finite `x`, NaN for ±∞
/// and NaN); the names are looked for only when the sum is not 0.
#[inline]
fn first_non_finite(o: &Output<f64>, c: &Command<f64>) -> Option<String> {
    let values = step_values(o, c);
    if values.iter().fold(0.0, |z, (_, x)| z + x * 0.0) == 0.0 {
        None
    } else {
        name_non_finite(&values)
    }
}

#[cold]
#[inline(never)]
fn name_non_finite(values: &[(&str, f64)]) -> Option<String> {
    values
        .iter()
        .find(|(_, x)| !x.is_finite())
        .map(|(name, x)| format!("{name} = {x}"))
}

/// A step's outputs and command by their variable names.
#[inline]
fn step_values(o: &Output<f64>, c: &Command<f64>) -> [(&'static str, f64); 11] {
    [
        ("f", o.f_hz),
        ("omega", o.omega_rad_s),
        ("theta", o.theta_rad),
        ("V_ref", o.v_ref_rms_v),
        ("v_ref", o.v_ref_v),
        ("phi", o.phi),
        ("P_f", o.p_f_w),
        ("Q_f", o.q_f_w),
        ("V_cmd", c.v_rms_v),
        ("theta_cmd", c.theta_rad),
        ("v_cmd", c.v_v),
    ]
}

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

/// The view of a table already checked by `DispatchTable::check`.
fn curves_of(flat: &(Vec<f64>, Vec<f64>, Vec<f64>)) -> Result<Curves<'_, f64>, String> {
    Curves::prevalidated(&flat.0, &flat.1, &flat.2).map_err(|e| format!("dispatch table: {e:?}"))
}

impl DgControllerFmu {
    /// Why the table has no Real at `vr` (`get_real`'s message; out of line).
    #[cold]
    #[inline(never)]
    fn unknown(&mut self, vr: u32, log: &Logger) -> String {
        match <Self as Fmi2Model>::get_real(self, vr, log) {
            Err(e) => e,
            Ok(_) => format!("Real {vr} refused"),
        }
    }

    /// Why the table refuses `vr = v` (`set_real`'s message; out of line).
    #[cold]
    #[inline(never)]
    fn refusal(&mut self, vr: u32, v: f64, log: &Logger) -> String {
        match <Self as Fmi2Model>::set_real(self, vr, v, log) {
            Err(e) => e,
            Ok(()) => format!("Real {vr} = {v} refused"),
        }
    }

    fn law_params(&self) -> Result<Params<f64>, String> {
        let s = &self.settings;
        let n = self.table.n();
        if s.dg_index < 1 || s.dg_index as usize > n {
            return Err(format!(
                "dg_index = {} is not a DG of the dispatch table (1..={n})",
                s.dg_index
            ));
        }
        let index = (s.dg_index - 1) as usize;
        check_scheme(s.scheme)?;
        let scheme = if s.scheme == 2 {
            let total: f64 = self.defaults.p_max_w.iter().sum();
            let rating = self.defaults.p_max_w.get(index).copied().unwrap_or(0.0);
            Scheme::Proportional {
                phi: rating / total,
            }
        } else {
            Scheme::Optimal
        };
        check_fidelity(s.fidelity)?;
        let params = Params {
            index,
            scheme,
            ..self.params
        };
        params.validate().map_err(|e| match e {
            controller::LawError::BadParam(name) => {
                format!("parameter {}: out of range", Self::fmi_name(name))
            }
            controller::LawError::IndexOutOfRange => "dg_index out of range".into(),
        })?;
        Ok(params)
    }

    /// The DG's unit for a step `dt`: the line-drop compensation in every fidelity, the
    /// double loop in fidelity 3 (one sample per step). A value out of range is named by its
    /// FMI name.
    fn build_unit(&self, dt: f64) -> Result<DgUnit<f64>, String> {
        let bad = |field: &str| {
            format!(
                "parameter {}: out of range ({})",
                Self::fmi_name(field),
                fmu_common::GainsSpec::range(field)
            )
        };
        self.line_drop.validate().map_err(bad)?;
        self.gains.validate().map_err(|InnerError(f)| bad(f))?;
        let inner = if self.settings.fidelity == 3 {
            Some(
                InnerLoop::new(self.gains, dt).map_err(|InnerError(f)| match f {
                    "dt_s" => format!("step size {dt} s: not a sample period of the double loop"),
                    _ => bad(f),
                })?,
            )
        } else {
            None
        };
        Ok(DgUnit {
            line_drop: self.line_drop,
            inner,
        })
    }

    /// The step of the law built last (the sampling period before any).
    pub(crate) fn dt_s(&self) -> f64 {
        self.law.map_or(SAMPLE_PERIOD_S, |l| l.dt_s())
    }

    /// Builds the law for step `dt` (the initial state too when `reset_state`).
    pub(crate) fn build_law(&mut self, dt: f64, reset_state: bool) -> Result<(), String> {
        let params = self.law_params()?;
        let unit = self.build_unit(dt)?;
        let law = DgLaw::new(params, dt).map_err(|e| format!("step size {dt} s: {e:?}"))?;
        if reset_state {
            let curves = curves_of(&self.flat)?;
            self.state =
                law.initial_state(&curves, self.settings.theta0_rad / std::f64::consts::TAU);
            self.front = FrontEndState::default();
            self.inner_st = InnerState::default();
            self.lead_rad = 0.0;
        }
        self.out = law.output(&self.state);
        if reset_state {
            self.cmd = unit.initial(&self.out);
        }
        self.unit = unit;
        self.law = Some(law);
        Ok(())
    }

    /// Reads the dispatch table `table_file` names (empty: the one in `resources/`).
    pub(crate) fn load_override_table(&mut self) -> Result<(), String> {
        let name = self.settings.table_file.trim();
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

impl Fmi2Model for DgControllerFmu {
    const MODEL_IDENTIFIER: &'static str = "DgController";
    /// Not used: the GUID depends on `resources/controller.json` (see `expected_guid`).
    const GUID: &'static str = "";
    const LOG_CATEGORIES: &'static [LogCategory] = &[];
    const GUID_RESOURCES: &'static [&'static str] = &[DEFAULTS_FILE];
    // `get_real` is the variable table's dispatch (`table_accessors!` below): the Real rows
    // answered, anything else refused, nothing changed.
    const REFUSES_UNKNOWN_REALS: bool = true;
    // One fmi2SetReal through `set_reals` below: the table's setter without its message.
    const BATCHED_REALS: bool = true;

    fn expected_guid(resource_dir: Option<&Path>) -> Result<Cow<'static, str>, String> {
        let (_, d) = fmu_common::read_defaults::<ControllerDefaults>(resource_dir)?;
        Ok(Cow::Owned(crate::model_description(&d)?.guid))
    }

    fn instantiate(args: &InstantiateArgs<'_>, _log: &Logger) -> Result<Self, String> {
        let (dir, defaults) = fmu_common::read_defaults::<ControllerDefaults>(args.resource_dir)?;
        let table = read_table(dir, TABLE_FILE).map_err(|e| format!("resources/{e}"))?;
        if table.n() != defaults.n() {
            return Err(format!(
                "resources/{TABLE_FILE} has {} DGs, resources/{DEFAULTS_FILE} {}",
                table.n(),
                defaults.n()
            ));
        }
        let mut m = DgControllerFmu {
            vars: fmu_common::variable_infos(&crate::variables(&defaults)),
            resource_dir: dir.to_path_buf(),
            flat: table.flat::<f64>(),
            table,
            params: Params {
                index: 0,
                v_pcc_v: 0.0,
                f_min_hz: 0.0,
                f_max_hz: 0.0,
                h_hz_per_pu: 0.0,
                s_base_va: 0.0,
                w_c_rad_s: 0.0,
                i_min_a: 0.0,
                phi_min: 0.0,
                scheme: Scheme::Optimal,
                phase_rate: PhaseRate::off(),
            },
            settings: Settings::default(),
            inputs: Inputs::default(),
            law: None,
            state: DgState::default(),
            front: FrontEndState::default(),
            out: Output::default(),
            gains: fmu_common::GainsSpec::PLACEHOLDER.gains(),
            line_drop: LineDrop::off(),
            unit: DgUnit::plain(),
            inner_st: InnerState::default(),
            lead_rad: 0.0,
            cmd: Command::default(),
            reported_flags: 0,
            defaults,
        };
        // Every parameter and input at its start value in the table.
        let defaults = m.defaults.clone();
        m.table_apply_starts(&defaults);
        // Provisional outputs with the default parameters (readable in initialization mode).
        m.build_law(SAMPLE_PERIOD_S, true)?;
        Ok(m)
    }

    fn variables(&self) -> &[VariableInfo] {
        &self.vars
    }

    fn exit_initialization_mode(&mut self, _log: &Logger) -> Result<(), String> {
        if !self.settings.table_file.trim().is_empty() {
            self.load_override_table()?;
        }
        self.build_law(self.dt_s(), true)
    }

    fmu_common::table_accessors!();

    // The table's getter for each value; a refusal (an unknown value reference) asks
    // `get_real` for its message.
    #[inline(always)]
    fn get_reals(
        &mut self,
        vrs: &[u32],
        out: &mut [f64],
        log: &Logger,
    ) -> Result<(), (usize, String)> {
        for (k, (&vr, slot)) in vrs.iter().zip(out.iter_mut()).enumerate() {
            match self.table_get_real(vr) {
                Some(v) => *slot = v,
                None => return Err((k, self.unknown(vr, log))),
            }
        }
        Ok(())
    }

    // The table's setter for each value, without building a result per value; a refusal
    // (nothing changed by it) asks the setter again for its message.
    #[inline(always)]
    fn set_reals(
        &mut self,
        vrs: &[u32],
        values: &[f64],
        log: &Logger,
    ) -> Result<(), (usize, String)> {
        for (k, (&vr, &v)) in vrs.iter().zip(values).enumerate() {
            if !self.table_try_set_real(vr, v) {
                return Err((k, self.refusal(vr, v, log)));
            }
        }
        Ok(())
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
        let u = self.inputs;
        let (out_before, cmd_before) = (self.out, self.cmd);
        // The law, then the DG's unit: the native loop's calls (`sim::Loop::advance`).
        if self.settings.fidelity == 1 {
            let m = Measurement {
                i_rms_a: u.i_rms_a,
                p_w: u.p_w,
                q_var: u.q_var,
            };
            self.out = law.step(&curves, &mut self.state, &m);
            self.cmd = self.unit.phasor(&mut self.lead_rad, &self.out, &m);
        } else {
            self.out =
                law.step_instantaneous(&curves, &mut self.state, &mut self.front, u.v_v, u.i_a);
            let samples = InnerSamples {
                v_o_v: u.v_v,
                i_f_a: u.i_f_a,
                i_o_a: u.i_a,
            };
            self.cmd = self
                .unit
                .emt(&mut self.inner_st, &self.front, &self.out, &samples);
        }
        // Found by fuzzing fmi3DeserializeFMUState (fuzz/README.md): a restored state with
        // absurd but finite values (the double loop's integrators, say) stepped to an infinite
        // command with fmi2OK — a silently wrong number. Refused, the outputs as they were.
        if let Some(bad) = first_non_finite(&self.out, &self.cmd) {
            self.out = out_before;
            self.cmd = cmd_before;
            return StepOutcome::Error(format!(
                "DG {}: the step's output {bad} is not finite: a parameter, input or restored state is outside any physical range",
                self.settings.dg_index
            ));
        }
        let flags = self.out.flags.0;
        let fresh = flags & WARN_FLAGS & !self.reported_flags;
        self.reported_flags = flags & WARN_FLAGS;
        if fresh != 0 {
            let msg = format!("DG {}: {}", self.settings.dg_index, flag_names(fresh));
            log.event(format_args!("{msg}"));
            return StepOutcome::Warning(msg);
        }
        StepOutcome::Completed
    }

    fn serialize_state(&self, out: &mut Vec<u8>) {
        crate::state::write(self, out)
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        crate::state::read(self, bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::{first_non_finite, step_values};
    use controller::{Command, Output};

    /// The branch-free test finds a non-finite value in each of the step's outputs and names
    /// it; finite extremes pass.
    #[test]
    fn every_non_finite_step_value_is_found_and_named() {
        let o = Output {
            f_hz: f64::MAX,
            theta_rad: -f64::MAX,
            phi: 5e-324,
            ..Output::default()
        };
        let c = Command::default();
        assert_eq!(first_non_finite(&o, &c), None);
        let names: Vec<&str> = step_values(&o, &c).iter().map(|(n, _)| *n).collect();
        for name in names {
            for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
                let (mut o, mut c) = (o, c);
                match name {
                    "f" => o.f_hz = bad,
                    "omega" => o.omega_rad_s = bad,
                    "theta" => o.theta_rad = bad,
                    "V_ref" => o.v_ref_rms_v = bad,
                    "v_ref" => o.v_ref_v = bad,
                    "phi" => o.phi = bad,
                    "P_f" => o.p_f_w = bad,
                    "Q_f" => o.q_f_w = bad,
                    "V_cmd" => c.v_rms_v = bad,
                    "theta_cmd" => c.theta_rad = bad,
                    "v_cmd" => c.v_v = bad,
                    other => panic!("a step value the test does not know: {other}"),
                }
                let found = first_non_finite(&o, &c).expect("found");
                assert_eq!(found, format!("{name} = {bad}"));
            }
        }
    }
}
