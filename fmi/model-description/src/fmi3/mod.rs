//! # FMI 3.0 model description
//!
//! The FMI 3.0 `modelDescription.xml` of a Co-Simulation or Model Exchange FMU (or both), from
//! the **same variable table** as the FMI 2.0 one ([`build`]: one table, two descriptions): a
//! serde data model, a deterministic writer and a reader ([`to_xml`], [`from_xml`]), the FMI
//! 3.0 rules ([`validate()`], [`rules`]) and the mapping from FMI 2.0 ([`from_fmi2`]).
//!
//! ## What of FMI 3.0 is covered
//! - **Data model**: `<fmiModelDescription>` with all its attributes (`instantiationToken`
//!   instead of FMI 2.0's `guid`), `<ModelExchange>` and `<CoSimulation>` with every
//!   capability flag of the standard, `<UnitDefinitions>` (`<BaseUnit>`, `<DisplayUnit>` with
//!   `inverse`), `<LogCategories>`, `<DefaultExperiment>`, `<ModelVariables>` with the
//!   variable elements `<Float32>`, `<Float64>`, `<Int8>` … `<UInt64>`, `<Boolean>` and
//!   `<String>` (every attribute but `declaredType`, `clocks` and `previous`; start values as
//!   lists, `<Start value=..>` for strings; `<Dimension start|valueReference>` for arrays),
//!   and `<ModelStructure>` (`<Output>`, `<ContinuousStateDerivative>`, `<InitialUnknown>`,
//!   `<EventIndicator>`, each with `valueReference`, `dependencies` by value reference and
//!   `dependenciesKind`; an absent `dependencies` is kept apart from an empty one, as in FMI
//!   2.0). Not modelled: `<ScheduledExecution>`, `<TypeDefinitions>`, `<Annotations>`,
//!   `<Alias>` and `<ClockedState>`, which the reader ignores like any unknown attribute or
//!   element; a variable element it does not model (`<Enumeration>`, `<Binary>`, `<Clock>`)
//!   is refused with [`Error::Schema`], since ignoring it would drop a variable.
//! - **Writer/reader**: the FMI 2.0 writer's rules (UTF-8 with the declaration, two-space
//!   indent, byte-for-byte deterministic, floats in the shortest form that reads back bit for
//!   bit: `xs:double` for Float64, `xs:float` for Float32), every capability flag written.
//! - **Validation** ([`validate()`], called by [`to_xml`]), each rule a [`Problem`] naming the
//!   variable: see [`validate`](mod@validate) for the list. Where FMI 3.0 differs from FMI
//!   2.0: value references unique over *all* variables; exactly one `independent` variable, a
//!   float without start; the causality × variability × initial table of FMI 3.0
//!   ([`rules`]: `structuralParameter`; inputs take `initial="exact"`; the default
//!   variability depends on causality and type); `<Dimension>` rules (a size is `start` or a
//!   `UInt64` constant or structural parameter, positive at start; the number of start values
//!   is 1 or the product of the sizes); `<ModelStructure>` by value reference (outputs and
//!   initial unknowns as sets, parameters among the Knowns of outputs, only `initial="exact"`
//!   among those of initial unknowns); the capability flags that imply others.
//! - **From FMI 2.0** ([`from_fmi2`], [`build`]): Real → `<Float64>`, Integer → `<Int32>`,
//!   Boolean, String; units, display units, ranges, start values and descriptions as they
//!   are; dependencies from 1-based indices to value references (an output's given list
//!   gains every parameter: FMI 3.0 counts parameters among the Knowns of outputs, FMI 2.0
//!   does not, so the FMI 2.0 list says nothing about them; the same for a state
//!   derivative's); the capability flags of `<CoSimulation>` and `<ModelExchange>` renamed
//!   (`canGetAndSetFMUstate` → `canGetAndSetFMUState`, `providesDirectionalDerivative` →
//!   `providesDirectionalDerivatives`, …; `needsCompletedIntegratorStep` = not FMI 2.0's
//!   `completedIntegratorStepNotNeeded`; FMI 2.0's `canInterpolateInputs`,
//!   `canRunAsynchronuously` and `canNotUseMemoryManagementFunctions` have no FMI 3.0
//!   counterpart and are dropped, the FMI 3.0-only flags are `false`); `derivative` from the
//!   state's index to its value reference and `<Derivatives>` as
//!   `<ContinuousStateDerivative>`; the
//!   independent variable `time` added at [`TIME_VALUE_REFERENCE`] when the table has none;
//!   and `instantiationToken` = the FMI 2.0 GUID ([`crate::interface_guid`]), the same
//!   string. That is sound because the FMI 3.0 description is a function of the FMI 2.0
//!   description alone (of the parts the GUID covers, for the parts an importer relies on):
//!   the same interface gives the same token in both versions, another interface another.
//!
//! ```
//! use model_description::builder::{units, ModelInfo, VarDef, VarType};
//! use model_description::fmi3;
//!
//! static VARS: &[VarDef] = &[
//!     VarDef::input("p_set", 0, VarType::real(Some("W"), Some(0.0))),
//!     VarDef::output("p", 1, VarType::real(Some("W"), None)).depends_on(&[0]),
//! ];
//! let info = ModelInfo { units: units::ALL, ..ModelInfo::new("Battery", "Battery") };
//! let md = fmi3::build(&info, VARS).unwrap();
//! let fmi2 = model_description::build(&info, VARS).unwrap();
//! assert_eq!(md.instantiation_token, fmi2.guid);
//! let xml = fmi3::to_xml(&md).unwrap();
//! assert!(xml.contains(r#"<Output valueReference="1" dependencies="0"/>"#));
//! assert_eq!(fmi3::from_xml(&xml).unwrap(), md);
//! ```

use serde::{Deserialize, Serialize};

use crate::model::{DefaultExperiment, LogCategories, VariableNamingConvention};

pub mod arrays;
mod convert;
mod error;
mod interface;
pub mod rules;
mod structure;
mod units;
pub mod validate;
mod values;
mod variables;
mod xml;

pub use crate::model::{BaseUnit, Category, DependencyKind, Initial, Variability};
pub use convert::{build, build_arrays, from_fmi2};
pub use error::{Error, Result};
pub use interface::{CoSimulation, ModelExchange};
pub use structure::{ModelStructure, Unknown};
pub use units::{DisplayUnit, Unit, UnitDefinitions};
pub use validate::{validate, Problem, ProblemKind};
pub use values::XmlValue;
pub use variables::{
    BooleanVariable, Causality, Dimension, FloatVariable, IntVariable, ModelVariables,
    StringVariable, TypeKind, Variable, VariableType,
};
pub use xml::{from_xml, to_xml};

/// The `fmiVersion` this module writes and reads.
pub const FMI_VERSION: &str = "3.0";

/// The value reference of the independent variable `time` that [`from_fmi2`] adds (declared in
/// the `fmi3` crate, which the export layer reads too: `fmi3GetFloat64` answers it with the
/// instance's time).
pub use fmi3::TIME_VALUE_REFERENCE;

/// The name of the independent variable that [`from_fmi2`] adds.
pub const TIME_NAME: &str = "time";

/// Root element `<fmiModelDescription>` of FMI 3.0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "fmiModelDescription")]
pub struct ModelDescription {
    /// Always `"3.0"`.
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    #[serde(rename = "@modelName")]
    pub model_name: String,
    /// What the importer passes to `fmi3Instantiate*`; [`from_fmi2`] makes it the FMI 2.0
    /// GUID, the hash of the interface.
    #[serde(rename = "@instantiationToken")]
    pub instantiation_token: String,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
    #[serde(rename = "@author", default, skip_serializing_if = "Option::is_none")]
    pub author: Option<String>,
    #[serde(rename = "@version", default, skip_serializing_if = "Option::is_none")]
    pub version: Option<String>,
    #[serde(
        rename = "@copyright",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub copyright: Option<String>,
    #[serde(rename = "@license", default, skip_serializing_if = "Option::is_none")]
    pub license: Option<String>,
    #[serde(
        rename = "@generationTool",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub generation_tool: Option<String>,
    /// Left out by the builder so that the output bytes are reproducible.
    #[serde(
        rename = "@generationDateAndTime",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub generation_date_and_time: Option<String>,
    /// Absent means `flat`.
    #[serde(
        rename = "@variableNamingConvention",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub variable_naming_convention: Option<VariableNamingConvention>,
    #[serde(
        rename = "ModelExchange",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub model_exchange: Option<ModelExchange>,
    #[serde(
        rename = "CoSimulation",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub co_simulation: Option<CoSimulation>,
    #[serde(
        rename = "UnitDefinitions",
        default,
        skip_serializing_if = "UnitDefinitions::is_empty"
    )]
    pub unit_definitions: UnitDefinitions,
    #[serde(
        rename = "LogCategories",
        default,
        skip_serializing_if = "LogCategories::is_empty"
    )]
    pub log_categories: LogCategories,
    #[serde(
        rename = "DefaultExperiment",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub default_experiment: Option<DefaultExperiment>,
    #[serde(rename = "ModelVariables", default)]
    pub model_variables: ModelVariables,
    #[serde(rename = "ModelStructure", default)]
    pub model_structure: ModelStructure,
}

impl ModelDescription {
    /// An empty description (no variables, empty token) with a `<CoSimulation>` element whose
    /// flags are all `false`.
    pub fn new(model_name: impl Into<String>, model_identifier: impl Into<String>) -> Self {
        ModelDescription {
            fmi_version: FMI_VERSION.to_string(),
            model_name: model_name.into(),
            instantiation_token: String::new(),
            description: None,
            author: None,
            version: None,
            copyright: None,
            license: None,
            generation_tool: None,
            generation_date_and_time: None,
            variable_naming_convention: None,
            model_exchange: None,
            co_simulation: Some(CoSimulation::new(model_identifier)),
            unit_definitions: UnitDefinitions::default(),
            log_categories: LogCategories::default(),
            default_experiment: None,
            model_variables: ModelVariables::default(),
            model_structure: ModelStructure::default(),
        }
    }

    /// The variables in `<ModelVariables>` order.
    pub fn variables(&self) -> &[Variable] {
        &self.model_variables.variables
    }

    /// The variable with value reference `vr` (the first, if a faulty file has several).
    pub fn variable(&self, vr: u32) -> Option<&Variable> {
        self.variables().iter().find(|v| v.value_reference == vr)
    }

    /// The variable called `name`.
    pub fn variable_named(&self, name: &str) -> Option<&Variable> {
        self.variables().iter().find(|v| v.name == name)
    }

    /// The independent variable (the first, if a faulty file has several).
    pub fn independent(&self) -> Option<&Variable> {
        self.variables()
            .iter()
            .find(|v| v.effective_causality() == Causality::Independent)
    }

    /// The effective naming convention (`flat` when the attribute is absent).
    pub fn naming_convention(&self) -> VariableNamingConvention {
        self.variable_naming_convention.unwrap_or_default()
    }

    /// The `modelIdentifier` of the `<CoSimulation>` element, if any.
    pub fn model_identifier(&self) -> Option<&str> {
        self.co_simulation
            .as_ref()
            .map(|c| c.model_identifier.as_str())
    }
}

#[cfg(test)]
mod tests;
