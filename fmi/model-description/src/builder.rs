//! A model description built from a static variable table, the single source of truth that the
//! FMU code reads too.
//!
//! `depends_on` / `init_depends_on` name value references; a value reference used there must
//! belong to exactly one candidate variable (an input or a continuous-time state, or for
//! `init_depends_on` also a variable with initial exact/approx), so number the variables
//! uniquely across types (as below) or at least give inputs of different types different
//! value references.
//!
//! **Model Exchange.** [`ModelInfo::model_exchange`] asks for a `<ModelExchange>` element
//! (and [`ModelInfo::co_simulation`] `= false` leaves out `<CoSimulation>`). A row with
//! [`VarDef::derivative_of`] is the time derivative of the Real state with that value
//! reference: it gets `derivative="<index of the state>"` and is listed in
//! `<ModelStructure><Derivatives>`, in table order; its `depends_on` (inputs and states) gives
//! the entry's `dependencies`. The states and derivatives with initial approx or calculated
//! join `<InitialUnknowns>`, with their `init_depends_on`.
//!
//! ```
//! use model_description::builder::{build, ModelInfo, VarDef, VarType, MeCapabilities};
//!
//! static VARIABLES: &[VarDef] = &[
//!     VarDef::input("u", 0, VarType::real(None, Some(0.0))),
//!     VarDef::state("x", 1, VarType::real(None, Some(1.0))),
//!     // dx/dt = -x + u
//!     VarDef::local("der(x)", 2, VarType::real(None, None))
//!         .derivative_of(1)
//!         .depends_on(&[0, 1]),
//!     VarDef::output("y", 3, VarType::real(None, None)).depends_on(&[1]),
//! ];
//! static INFO: ModelInfo = ModelInfo {
//!     model_exchange: Some(MeCapabilities::NONE),
//!     co_simulation: false,
//!     ..ModelInfo::new("Lag", "Lag")
//! };
//! let md = build(&INFO, VARIABLES).unwrap();
//! let xml = model_description::to_xml(&md).unwrap();
//! assert!(xml.contains(r#"<ModelExchange modelIdentifier="Lag""#));
//! assert!(!xml.contains("<CoSimulation"));
//! assert!(xml.contains(r#"<Real derivative="2"/>"#));
//! assert!(xml.contains(r#"<Derivatives>
//!       <Unknown index="3" dependencies="1 2"/>"#));
//! ```
//!
//! A Co-Simulation FMU:
//!
//! ```
//! use model_description::builder::{units, ModelInfo, VarDef, VarType};
//! use model_description::{build, to_xml};
//!
//! pub static VARIABLES: &[VarDef] = &[
//!     VarDef::input("u", 0, VarType::real(Some("V"), Some(0.0))),
//!     VarDef::parameter("k", 1, VarType::real(None, Some(2.0))),
//!     VarDef::output("y", 2, VarType::real(Some("V"), None)).depends_on(&[0]),
//! ];
//! pub static INFO: ModelInfo = ModelInfo {
//!     units: units::ALL,
//!     ..ModelInfo::new("Gain", "Gain")
//! };
//!
//! let md = build(&INFO, VARIABLES).unwrap();
//! let xml = to_xml(&md).unwrap();
//! assert!(xml.contains(r#"<Unknown index="3" dependencies="1"/>"#));
//! ```

use std::collections::BTreeSet;

use crate::error::{Error, Result};
use crate::guid::finalize;
use crate::model::{
    BaseUnit, BooleanVariable, Category, Causality, CoSimulation, DefaultExperiment, DisplayUnit,
    FmiModelDescription, Initial, IntegerVariable, LogCategories, ModelExchange, ModelStructure,
    ModelVariables, RealVariable, ScalarVariable, StringVariable, TypeKind, Unit, UnitDefinitions,
    Unknown, Variability, VariableNamingConvention, VariableType,
};
use crate::validate::validate;

/// The type element of a table entry, with the attributes our FMUs use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VarType {
    Real {
        unit: Option<&'static str>,
        start: Option<f64>,
        min: Option<f64>,
        max: Option<f64>,
        nominal: Option<f64>,
    },
    Integer {
        start: Option<i32>,
        min: Option<i32>,
        max: Option<i32>,
    },
    Boolean {
        start: Option<bool>,
    },
    String {
        start: Option<&'static str>,
    },
}

impl VarType {
    /// A Real without min/max/nominal.
    pub const fn real(unit: Option<&'static str>, start: Option<f64>) -> Self {
        VarType::Real {
            unit,
            start,
            min: None,
            max: None,
            nominal: None,
        }
    }
    /// An Integer without min/max.
    pub const fn integer(start: Option<i32>) -> Self {
        VarType::Integer {
            start,
            min: None,
            max: None,
        }
    }
    pub const fn boolean(start: Option<bool>) -> Self {
        VarType::Boolean { start }
    }
    pub const fn string(start: Option<&'static str>) -> Self {
        VarType::String { start }
    }
    /// The value-reference space (`fmi2GetReal`, `fmi2GetInteger`, ...).
    pub const fn base_type(&self) -> TypeKind {
        match self {
            VarType::Real { .. } => TypeKind::Real,
            VarType::Integer { .. } => TypeKind::Integer,
            VarType::Boolean { .. } => TypeKind::Boolean,
            VarType::String { .. } => TypeKind::String,
        }
    }
    const fn default_variability(&self) -> Variability {
        match self {
            VarType::Real { .. } => Variability::Continuous,
            _ => Variability::Discrete,
        }
    }
}

/// One row of the variable table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VarDef {
    pub name: &'static str,
    /// Value reference, unique within the base type of `ty`.
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    /// `None` = the standard's default for causality × variability.
    pub initial: Option<Initial>,
    /// `""` = none.
    pub description: &'static str,
    /// For outputs and state derivatives ([`derivative_of`](Self::derivative_of)): the value
    /// references of the Knowns this row depends on at communication points and in
    /// Continuous-Time and Event Mode (FMI 2.0: inputs and continuous-time states, i.e. rows
    /// that some row is the `derivative_of`; `Some(&[])` = none); `None` = not given (the
    /// FMU then declares that the row depends on every Known).
    pub depends_on: Option<&'static [u32]>,
    /// For entries of `<InitialUnknowns>` (outputs with initial approx/calculated, calculated
    /// parameters, states and state derivatives with initial approx/calculated): the value
    /// references of the Knowns in Initialization Mode it depends on (inputs and variables
    /// with initial exact/approx); `None` = not given (depends on all).
    pub init_depends_on: Option<&'static [u32]>,
    /// For a Real row that is the time derivative of a continuous-time state: the value
    /// reference of that state (a Real row). The row gets `derivative="<index of the
    /// state>"` and is listed in `<ModelStructure><Derivatives>`; `None` = no state
    /// derivative.
    pub derivative_of: Option<u32>,
    /// For a copy of a row template (a `for k in C` section of a variable table, one per DG):
    /// the template and the copy. FMI 2.0 ignores it (the copies are scalars `X_k`); FMI 3.0
    /// ([`crate::fmi3::build`]) writes the copies of one template as one 1-D array.
    pub template: Option<Template>,
}

/// The template a row is a copy of ([`VarDef::template`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Template {
    /// The template's name (`V_ref` for `V_ref_1`, `V_ref_2`, …): the FMI 3.0 array's.
    pub name: &'static str,
    /// The template's description, naming no copy: the FMI 3.0 array's.
    pub description: &'static str,
    /// The value reference of copy 1, which identifies the template (and is the FMI 3.0
    /// array's value reference).
    pub first_vr: u32,
    /// This row's copy, `1..=count`.
    pub copy: usize,
}

impl VarDef {
    pub const fn new(
        name: &'static str,
        vr: u32,
        ty: VarType,
        causality: Causality,
        variability: Variability,
    ) -> Self {
        VarDef {
            name,
            vr,
            ty,
            causality,
            variability,
            initial: None,
            description: "",
            depends_on: None,
            init_depends_on: None,
            derivative_of: None,
            template: None,
        }
    }
    /// An input: continuous if Real, discrete otherwise (needs a start value).
    pub const fn input(name: &'static str, vr: u32, ty: VarType) -> Self {
        Self::new(name, vr, ty, Causality::Input, ty.default_variability())
    }
    /// An output: continuous if Real, discrete otherwise.
    pub const fn output(name: &'static str, vr: u32, ty: VarType) -> Self {
        Self::new(name, vr, ty, Causality::Output, ty.default_variability())
    }
    /// A fixed parameter (needs a start value).
    pub const fn parameter(name: &'static str, vr: u32, ty: VarType) -> Self {
        Self::new(name, vr, ty, Causality::Parameter, Variability::Fixed)
    }
    /// A tunable parameter (needs a start value).
    pub const fn tunable_parameter(name: &'static str, vr: u32, ty: VarType) -> Self {
        Self::new(name, vr, ty, Causality::Parameter, Variability::Tunable)
    }
    /// A fixed calculated parameter.
    pub const fn calculated_parameter(name: &'static str, vr: u32, ty: VarType) -> Self {
        Self::new(
            name,
            vr,
            ty,
            Causality::CalculatedParameter,
            Variability::Fixed,
        )
    }
    /// A local: continuous if Real, discrete otherwise.
    pub const fn local(name: &'static str, vr: u32, ty: VarType) -> Self {
        Self::new(name, vr, ty, Causality::Local, ty.default_variability())
    }
    /// A continuous-time state of Model Exchange: a continuous local with initial exact (needs
    /// a Real type with a start value, the initial state). Its derivative is the row with
    /// [`derivative_of`](Self::derivative_of) naming it.
    pub const fn state(name: &'static str, vr: u32, ty: VarType) -> Self {
        Self::new(name, vr, ty, Causality::Local, Variability::Continuous)
            .with_initial(Initial::Exact)
    }
    pub const fn describe(self, description: &'static str) -> Self {
        VarDef {
            description,
            ..self
        }
    }
    pub const fn with_initial(self, initial: Initial) -> Self {
        VarDef {
            initial: Some(initial),
            ..self
        }
    }
    pub const fn with_variability(self, variability: Variability) -> Self {
        VarDef {
            variability,
            ..self
        }
    }
    /// `depends_on`: the value references of the inputs and states this output or state
    /// derivative depends on.
    pub const fn depends_on(self, known_vrs: &'static [u32]) -> Self {
        VarDef {
            depends_on: Some(known_vrs),
            ..self
        }
    }
    /// This row is the time derivative of the Real state with value reference `state_vr`.
    pub const fn derivative_of(self, state_vr: u32) -> Self {
        VarDef {
            derivative_of: Some(state_vr),
            ..self
        }
    }
    /// This row is copy `template.copy` of `template` ([`VarDef::template`]).
    pub const fn copy_of(self, template: Template) -> Self {
        VarDef {
            template: Some(template),
            ..self
        }
    }
    pub const fn init_depends_on(self, known_vrs: &'static [u32]) -> Self {
        VarDef {
            init_depends_on: Some(known_vrs),
            ..self
        }
    }
    /// `initial`, or the default of the standard for causality × variability.
    pub fn effective_initial(&self) -> Option<Initial> {
        fmi2::effective_initial(self.causality, self.variability, self.initial)
    }
    /// The Real start value, if this is a Real with one.
    pub const fn real_start(&self) -> Option<f64> {
        match self.ty {
            VarType::Real { start, .. } => start,
            _ => None,
        }
    }
}

/// The entry with value reference `vr` in the value-reference space `base`
/// (`TypeKind::Real`, `Integer`, `Boolean` or `String`).
pub fn find(vars: &[VarDef], base: TypeKind, vr: u32) -> Option<&VarDef> {
    vars.iter()
        .find(|v| v.vr == vr && v.ty.base_type() == base.base_type())
}

/// The `<CoSimulation>` and `<ModelExchange>` capability flags (declared once, in [`fmi2`]).
pub use fmi2::{Capabilities, MeCapabilities};

/// A `<Category>` of `<LogCategories>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LogCategoryDef {
    pub name: &'static str,
    pub description: &'static str,
}

/// A `<DisplayUnit>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisplayUnitDef {
    pub name: &'static str,
    pub factor: f64,
    pub offset: f64,
}

/// A `<Unit>` with its SI base.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitDef {
    pub name: &'static str,
    pub base: BaseUnit,
    pub display_units: &'static [DisplayUnitDef],
}

impl UnitDef {
    fn to_unit(self) -> Unit {
        Unit {
            name: self.name.to_string(),
            base_unit: Some(self.base),
            display_units: self
                .display_units
                .iter()
                .map(|d| DisplayUnit {
                    name: d.name.to_string(),
                    factor: d.factor,
                    offset: d.offset,
                })
                .collect(),
        }
    }
}

/// Ready-made units of this project, with their SI base exponents and the display units a
/// tool may offer for them (deg, mH, uF, kW, ...).
pub mod units {
    use super::{DisplayUnitDef, UnitDef};
    use crate::model::BaseUnit;

    const fn unit(name: &'static str, kg: i32, m: i32, s: i32, a: i32, rad: i32) -> UnitDef {
        UnitDef {
            name,
            base: BaseUnit {
                kg,
                m,
                s,
                a,
                rad,
                ..BaseUnit::ONE
            },
            display_units: &[],
        }
    }

    const fn shown(u: UnitDef, display_units: &'static [DisplayUnitDef]) -> UnitDef {
        UnitDef { display_units, ..u }
    }

    const fn display(name: &'static str, factor: f64) -> DisplayUnitDef {
        DisplayUnitDef {
            name,
            factor,
            offset: 0.0,
        }
    }

    /// Volt, kg·m²·s⁻³·A⁻¹.
    pub const V: UnitDef = shown(unit("V", 1, 2, -3, -1, 0), &[display("kV", 1e-3)]);
    /// Ampere.
    pub const A: UnitDef = shown(unit("A", 0, 0, 0, 1, 0), &[display("mA", 1e3)]);
    /// Watt, kg·m²·s⁻³.
    pub const W: UnitDef = shown(unit("W", 1, 2, -3, 0, 0), &[display("kW", 1e-3)]);
    /// Volt-ampere reactive (reactive power): the base of W.
    pub const VAR: UnitDef = shown(unit("var", 1, 2, -3, 0, 0), &[display("kvar", 1e-3)]);
    /// Volt-ampere (apparent power): the base of W.
    pub const VA: UnitDef = shown(unit("VA", 1, 2, -3, 0, 0), &[display("kVA", 1e-3)]);
    /// Hertz, s⁻¹ with factor 1.
    pub const HZ: UnitDef = unit("Hz", 0, 0, -1, 0, 0);
    /// Radian.
    pub const RAD: UnitDef = shown(
        unit("rad", 0, 0, 0, 0, 1),
        &[display("deg", 180.0 / core::f64::consts::PI)],
    );
    /// Radian per second, rad·s⁻¹.
    pub const RAD_PER_S: UnitDef = unit("rad/s", 0, 0, -1, 0, 1);
    /// Second.
    pub const S: UnitDef = shown(
        unit("s", 0, 0, 1, 0, 0),
        &[display("ms", 1e3), display("us", 1e6)],
    );
    /// Ohm, kg·m²·s⁻³·A⁻².
    pub const OHM: UnitDef = shown(unit("Ohm", 1, 2, -3, -2, 0), &[display("mOhm", 1e3)]);
    /// Henry, kg·m²·s⁻²·A⁻².
    pub const H: UnitDef = shown(
        unit("H", 1, 2, -2, -2, 0),
        &[display("mH", 1e3), display("uH", 1e6)],
    );
    /// Farad, kg⁻¹·m⁻²·s⁴·A².
    pub const F: UnitDef = shown(unit("F", -1, -2, 4, 2, 0), &[display("uF", 1e6)]);
    /// Dimensionless, "1".
    pub const ONE: UnitDef = unit("1", 0, 0, 0, 0, 0);
    /// Ampere per volt (siemens; a transconductance gain), kg⁻¹·m⁻²·s³·A².
    pub const A_PER_V: UnitDef = unit("A/V", -1, -2, 3, 2, 0);
    /// Ampere per volt-second (an integral transconductance gain), kg⁻¹·m⁻²·s²·A².
    pub const A_PER_VS: UnitDef = unit("A/(V.s)", -1, -2, 2, 2, 0);

    /// Ampere per second (the time derivative of a current), A·s⁻¹.
    pub const A_PER_S: UnitDef = unit("A/s", 0, 0, -1, 1, 0);
    /// Volt per second (the time derivative of a voltage), kg·m²·s⁻⁴·A⁻¹.
    pub const V_PER_S: UnitDef = unit("V/s", 1, 2, -4, -1, 0);

    /// All of the above.
    pub const ALL: &[UnitDef] = &[
        V, A, W, VAR, VA, HZ, RAD, RAD_PER_S, S, OHM, H, F, ONE, A_PER_V, A_PER_VS, A_PER_S,
        V_PER_S,
    ];

    /// The ready-made unit called `name`.
    pub fn lookup(name: &str) -> Option<UnitDef> {
        ALL.iter().copied().find(|u| u.name == name)
    }
}

/// Everything about the FMU that is not a variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelInfo {
    pub model_name: &'static str,
    /// Must be a C identifier; names the binary and prefixes the C functions.
    pub model_identifier: &'static str,
    pub description: Option<&'static str>,
    pub author: Option<&'static str>,
    pub version: Option<&'static str>,
    pub copyright: Option<&'static str>,
    pub license: Option<&'static str>,
    pub generation_tool: Option<&'static str>,
    pub naming_convention: VariableNamingConvention,
    /// The `<CoSimulation>` flags (when [`co_simulation`](Self::co_simulation)).
    pub capabilities: Capabilities,
    /// `Some`: a `<ModelExchange>` element with these flags (and `model_identifier`).
    pub model_exchange: Option<MeCapabilities>,
    /// Whether there is a `<CoSimulation>` element (with `capabilities`).
    pub co_simulation: bool,
    pub log_categories: &'static [LogCategoryDef],
    pub default_experiment: Option<DefaultExperiment>,
    /// The units to pick from: those used by some variable are written, in this order.
    pub units: &'static [UnitDef],
}

impl ModelInfo {
    /// Co-Simulation only (no `<ModelExchange>`), flat names, no capabilities, no log
    /// categories, no default experiment, no units.
    pub const fn new(model_name: &'static str, model_identifier: &'static str) -> Self {
        ModelInfo {
            model_name,
            model_identifier,
            description: None,
            author: None,
            version: None,
            copyright: None,
            license: None,
            generation_tool: None,
            naming_convention: VariableNamingConvention::Flat,
            capabilities: Capabilities::NONE,
            model_exchange: None,
            co_simulation: true,
            log_categories: &[],
            default_experiment: None,
            units: &[],
        }
    }
}

fn scalar_variable(d: &VarDef) -> ScalarVariable {
    let ty = match d.ty {
        VarType::Real {
            unit,
            start,
            min,
            max,
            nominal,
        } => VariableType::Real(RealVariable {
            unit: unit.map(str::to_string),
            start,
            min,
            max,
            nominal,
            ..RealVariable::default()
        }),
        VarType::Integer { start, min, max } => VariableType::Integer(IntegerVariable {
            start,
            min,
            max,
            ..IntegerVariable::default()
        }),
        VarType::Boolean { start } => VariableType::Boolean(BooleanVariable {
            declared_type: None,
            start,
        }),
        VarType::String { start } => VariableType::String(StringVariable {
            declared_type: None,
            start: start.map(str::to_string),
        }),
    };
    ScalarVariable {
        name: d.name.to_string(),
        value_reference: d.vr,
        description: (!d.description.is_empty()).then(|| d.description.to_string()),
        causality: Some(d.causality),
        variability: Some(d.variability),
        initial: d.initial,
        can_handle_multiple_set_per_time_instant: None,
        ty,
    }
}

/// Converts value references to sorted 1-based indices of the entries `accept`s (given their
/// 0-based position and row).
fn resolve(
    vars: &[VarDef],
    owner: &VarDef,
    field: &str,
    vrs: &[u32],
    what: &str,
    accept: impl Fn(usize, &VarDef) -> bool,
) -> Result<Vec<u32>> {
    let mut out = Vec::with_capacity(vrs.len());
    for &vr in vrs {
        let hits: Vec<usize> = vars
            .iter()
            .enumerate()
            .filter(|(i, v)| v.vr == vr && !std::ptr::eq(*v, owner) && accept(*i, v))
            .map(|(i, _)| i)
            .collect();
        match hits.as_slice() {
            [i] => out.push(*i as u32 + 1),
            [] => {
                return Err(Error::Table(format!(
                    "\"{}\": {field} names vr {vr}, which is not the value reference of {what}",
                    owner.name
                )))
            }
            _ => {
                let names: Vec<&str> = hits.iter().map(|&i| vars[i].name).collect();
                return Err(Error::Table(format!(
                    "\"{}\": {field} vr {vr} is ambiguous ({})",
                    owner.name,
                    names.join(", ")
                )));
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

/// Builds the description of an FMU from its table: ModelVariables in table order (a row with
/// [`VarDef::derivative_of`] with `derivative` = the index of its state); Outputs (all
/// outputs, in table order, with `dependencies` from `depends_on`); Derivatives (the rows with
/// `derivative_of`, in table order, with `dependencies` from `depends_on`); InitialUnknowns
/// (outputs with initial approx/calculated, calculated parameters, and the states and
/// derivatives with initial approx/calculated, in index order, with `dependencies` from
/// `init_depends_on`); `<ModelExchange>` and `<CoSimulation>` as [`ModelInfo`] asks; the
/// units used; the GUID ([`crate::interface_guid`]). Fails with [`Error::Table`] for
/// `derivative_of` and dependency value references that do not resolve, naming the row, and
/// with [`Error::Invalid`] if the result breaks a rule of [`crate::validate()`].
pub fn build(info: &ModelInfo, vars: &[VarDef]) -> Result<FmiModelDescription> {
    let mut md = FmiModelDescription::new(info.model_name, info.model_identifier);
    md.description = info.description.map(str::to_string);
    md.author = info.author.map(str::to_string);
    md.version = info.version.map(str::to_string);
    md.copyright = info.copyright.map(str::to_string);
    md.license = info.license.map(str::to_string);
    md.generation_tool = info.generation_tool.map(str::to_string);
    md.variable_naming_convention = Some(info.naming_convention);
    md.model_exchange = info.model_exchange.map(|capabilities| ModelExchange {
        model_identifier: info.model_identifier.to_string(),
        capabilities,
    });
    md.co_simulation = info.co_simulation.then(|| CoSimulation {
        model_identifier: info.model_identifier.to_string(),
        capabilities: info.capabilities,
    });
    md.unit_definitions = UnitDefinitions {
        units: info
            .units
            .iter()
            .filter(|u| {
                vars.iter()
                    .any(|v| matches!(v.ty, VarType::Real { unit: Some(n), .. } if n == u.name))
            })
            .map(|u| u.to_unit())
            .collect(),
    };
    md.log_categories = LogCategories {
        categories: info
            .log_categories
            .iter()
            .map(|c| Category {
                name: c.name.to_string(),
                description: (!c.description.is_empty()).then(|| c.description.to_string()),
            })
            .collect(),
    };
    md.default_experiment = info.default_experiment;

    // the state (a 1-based index) of each row, for the rows with derivative_of
    let state_index = vars
        .iter()
        .map(|d| d.derivative_of.map(|vr| state_of(vars, d, vr)).transpose())
        .collect::<Result<Vec<Option<u32>>>>()?;
    md.model_variables = ModelVariables {
        variables: vars
            .iter()
            .zip(&state_index)
            .map(|(d, state)| {
                let mut v = scalar_variable(d);
                if let VariableType::Real(r) = &mut v.ty {
                    r.derivative = *state;
                }
                v
            })
            .collect(),
    };
    md.model_structure = model_structure(vars, &state_index)?;
    let md = finalize(md);
    validate(&md).map_err(Error::Invalid)?;
    Ok(md)
}

/// The 1-based index of the Real row with value reference `vr`, the state that `d` is the
/// derivative of.
fn state_of(vars: &[VarDef], d: &VarDef, vr: u32) -> Result<u32> {
    if d.ty.base_type() != TypeKind::Real {
        return Err(Error::Table(format!(
            "\"{}\": derivative_of is only meaningful for Real rows (a state derivative), this \
             row's type is {}",
            d.name,
            d.ty.base_type()
        )));
    }
    let hits: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, k)| k.vr == vr && k.ty.base_type() == TypeKind::Real)
        .map(|(i, _)| i)
        .collect();
    match hits.as_slice() {
        [i] if std::ptr::eq(&vars[*i], d) => Err(Error::Table(format!(
            "\"{}\": derivative_of names vr {vr}, the row's own value reference (a derivative \
             is another variable than its state)",
            d.name
        ))),
        [i] => Ok(*i as u32 + 1),
        [] => Err(Error::Table(format!(
            "\"{}\": derivative_of names vr {vr}, which is not the value reference of a Real \
             row (the state)",
            d.name
        ))),
        _ => {
            let names: Vec<&str> = hits.iter().map(|&i| vars[i].name).collect();
            Err(Error::Table(format!(
                "\"{}\": derivative_of vr {vr} is ambiguous ({})",
                d.name,
                names.join(", ")
            )))
        }
    }
}

/// `<ModelStructure>` of the table, given the state index of each row (`Some` for the rows
/// with `derivative_of`).
fn model_structure(vars: &[VarDef], state_index: &[Option<u32>]) -> Result<ModelStructure> {
    let states: BTreeSet<usize> = state_index
        .iter()
        .flatten()
        .map(|&i| i as usize - 1)
        .collect();
    let has_states = !states.is_empty();
    let is_input = |k: &VarDef| matches!(k.causality, Causality::Input | Causality::Independent);
    let mut outputs = Vec::new();
    let mut derivatives = Vec::new();
    let mut initial_unknowns = Vec::new();
    for (i, d) in vars.iter().enumerate() {
        let index = i as u32 + 1;
        let is_output = d.causality == Causality::Output;
        let is_derivative = state_index[i].is_some();
        if is_output || is_derivative {
            let dependencies = d
                .depends_on
                .map(|vrs| {
                    let what = if has_states {
                        "an input or a continuous-time state"
                    } else {
                        "an input"
                    };
                    resolve(vars, d, "depends_on", vrs, what, |j, k| {
                        is_input(k) || states.contains(&j)
                    })
                })
                .transpose()?;
            let unknown = Unknown {
                index,
                dependencies,
                dependencies_kind: None,
            };
            if is_derivative {
                derivatives.push(unknown.clone());
            }
            if is_output {
                outputs.push(unknown);
            }
        } else if d.depends_on.is_some() {
            return Err(Error::Table(format!(
                "\"{}\": depends_on is only meaningful for outputs and state derivatives (rows \
                 with derivative_of)",
                d.name
            )));
        }
        let approx_or_calculated = matches!(
            d.effective_initial(),
            Some(Initial::Approx | Initial::Calculated)
        );
        // FMI 2.0 §2.2.8: outputs with initial approx/calculated, calculated parameters, and
        // (<Derivatives> being given) the states and derivatives with initial approx/calculated
        let state_or_derivative = is_derivative || states.contains(&i);
        let initial_unknown = d.causality == Causality::CalculatedParameter
            || (d.causality == Causality::Output || state_or_derivative) && approx_or_calculated;
        if initial_unknown {
            let dependencies = d
                .init_depends_on
                .map(|vrs| {
                    resolve(
                        vars,
                        d,
                        "init_depends_on",
                        vrs,
                        "an input or a variable with initial exact/approx",
                        |_, k| {
                            is_input(k)
                                || matches!(
                                    k.effective_initial(),
                                    Some(Initial::Exact | Initial::Approx)
                                )
                        },
                    )
                })
                .transpose()?;
            initial_unknowns.push(Unknown {
                index,
                dependencies,
                dependencies_kind: None,
            });
        } else if d.init_depends_on.is_some() {
            return Err(Error::Table(format!(
                "\"{}\": init_depends_on is only meaningful for initial unknowns (outputs with \
                 initial approx/calculated, calculated parameters, states and state derivatives \
                 with initial approx/calculated)",
                d.name
            )));
        }
    }
    Ok(ModelStructure {
        outputs: outputs.into(),
        derivatives: derivatives.into(),
        initial_unknowns: initial_unknowns.into(),
    })
}

#[cfg(test)]
#[path = "builder_tests.rs"]
mod tests;

#[cfg(test)]
#[path = "builder_me_tests.rs"]
pub(crate) mod me_tests;
