//! `<ModelVariables>`: each `<ScalarVariable>` with its attributes and its one type element.

use serde::{Deserialize, Serialize};

use super::attributes::element;
use super::{Causality, Initial, TypeKind, Variability};
use crate::num::opt_f64;

/// `<ModelVariables>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    pub variables: Vec<ScalarVariable>,
}

/// `<ScalarVariable>` with exactly one type element (`<Real>`, `<Integer>`, ...).
/// Child `<Annotations>` and unknown attributes are ignored when reading.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawScalarVariable", into = "RawScalarVariable")]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub description: Option<String>,
    pub causality: Option<Causality>,
    pub variability: Option<Variability>,
    pub initial: Option<Initial>,
    pub can_handle_multiple_set_per_time_instant: Option<bool>,
    pub ty: VariableType,
}

impl ScalarVariable {
    /// A variable with no causality/variability/initial attributes (i.e. local, continuous).
    pub fn new(name: impl Into<String>, value_reference: u32, ty: VariableType) -> Self {
        ScalarVariable {
            name: name.into(),
            value_reference,
            description: None,
            causality: None,
            variability: None,
            initial: None,
            can_handle_multiple_set_per_time_instant: None,
            ty,
        }
    }
    /// `causality`, `local` when absent.
    pub fn effective_causality(&self) -> Causality {
        self.causality.unwrap_or_default()
    }
    /// `variability`, `continuous` when absent.
    pub fn effective_variability(&self) -> Variability {
        self.variability.unwrap_or_default()
    }
    /// `initial`, or the default of section 2.2.7 when absent; `None` for inputs, the independent
    /// variable and illegal causality × variability combinations.
    pub fn effective_initial(&self) -> Option<Initial> {
        fmi2::effective_initial(
            self.effective_causality(),
            self.effective_variability(),
            self.initial,
        )
    }
    pub fn type_kind(&self) -> TypeKind {
        self.ty.type_kind()
    }
    /// Whether a `start` attribute is present.
    pub fn has_start(&self) -> bool {
        self.ty.has_start()
    }
    /// The `declaredType` attribute.
    pub fn declared_type(&self) -> Option<&str> {
        self.ty.declared_type()
    }
}

/// The type element of a `<ScalarVariable>`.
#[derive(Debug, Clone, PartialEq)]
pub enum VariableType {
    Real(RealVariable),
    Integer(IntegerVariable),
    Boolean(BooleanVariable),
    String(StringVariable),
    Enumeration(EnumerationVariable),
}

impl VariableType {
    pub fn type_kind(&self) -> TypeKind {
        match self {
            Self::Real(_) => TypeKind::Real,
            Self::Integer(_) => TypeKind::Integer,
            Self::Boolean(_) => TypeKind::Boolean,
            Self::String(_) => TypeKind::String,
            Self::Enumeration(_) => TypeKind::Enumeration,
        }
    }
    pub fn has_start(&self) -> bool {
        match self {
            Self::Real(x) => x.start.is_some(),
            Self::Integer(x) => x.start.is_some(),
            Self::Boolean(x) => x.start.is_some(),
            Self::String(x) => x.start.is_some(),
            Self::Enumeration(x) => x.start.is_some(),
        }
    }
    pub fn declared_type(&self) -> Option<&str> {
        match self {
            Self::Real(x) => x.declared_type.as_deref(),
            Self::Integer(x) => x.declared_type.as_deref(),
            Self::Boolean(x) => x.declared_type.as_deref(),
            Self::String(x) => x.declared_type.as_deref(),
            Self::Enumeration(x) => x.declared_type.as_deref(),
        }
    }
}

element! {
    /// `<ScalarVariable><Real>`.
    #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
    pub struct RealVariable [declared_type, real] {
        #[serde(
            rename = "@start",
            default,
            skip_serializing_if = "Option::is_none",
            with = "opt_f64"
        )]
        pub start: Option<f64>,
        /// 1-based index of the variable this one is the derivative of.
        #[serde(
            rename = "@derivative",
            default,
            skip_serializing_if = "Option::is_none"
        )]
        pub derivative: Option<u32>,
        #[serde(rename = "@reinit", default, skip_serializing_if = "Option::is_none")]
        pub reinit: Option<bool>,
    }
}

element! {
    /// `<ScalarVariable><Integer>`.
    #[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
    pub struct IntegerVariable [declared_type, integer] {
        #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
        pub start: Option<i32>,
    }
}

element! {
    /// `<ScalarVariable><Boolean>`.
    #[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
    pub struct BooleanVariable [declared_type] {
        #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
        pub start: Option<bool>,
    }
}

element! {
    /// `<ScalarVariable><String>`.
    #[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
    pub struct StringVariable [declared_type] {
        #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
        pub start: Option<String>,
    }
}

element! {
    /// `<ScalarVariable><Enumeration>` (`declaredType` is required by the schema; it is an
    /// `Option` here so that a faulty third-party file can still be read, and
    /// [`crate::validate()`] rejects it).
    #[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
    pub struct EnumerationVariable [declared_type, integer] {
        #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
        pub start: Option<i32>,
    }
}

#[derive(Serialize, Deserialize)]
struct RawScalarVariable {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    description: Option<String>,
    #[serde(
        rename = "@causality",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    causality: Option<Causality>,
    #[serde(
        rename = "@variability",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    variability: Option<Variability>,
    #[serde(rename = "@initial", default, skip_serializing_if = "Option::is_none")]
    initial: Option<Initial>,
    #[serde(
        rename = "@canHandleMultipleSetPerTimeInstant",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    can_handle_multiple_set_per_time_instant: Option<bool>,
    #[serde(rename = "Real", default, skip_serializing_if = "Option::is_none")]
    real: Option<RealVariable>,
    #[serde(rename = "Integer", default, skip_serializing_if = "Option::is_none")]
    integer: Option<IntegerVariable>,
    #[serde(rename = "Boolean", default, skip_serializing_if = "Option::is_none")]
    boolean: Option<BooleanVariable>,
    #[serde(rename = "String", default, skip_serializing_if = "Option::is_none")]
    string: Option<StringVariable>,
    #[serde(
        rename = "Enumeration",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    enumeration: Option<EnumerationVariable>,
}

impl TryFrom<RawScalarVariable> for ScalarVariable {
    type Error = String;
    fn try_from(r: RawScalarVariable) -> Result<Self, String> {
        let mut types = Vec::new();
        if let Some(t) = r.real {
            types.push(VariableType::Real(t));
        }
        if let Some(t) = r.integer {
            types.push(VariableType::Integer(t));
        }
        if let Some(t) = r.boolean {
            types.push(VariableType::Boolean(t));
        }
        if let Some(t) = r.string {
            types.push(VariableType::String(t));
        }
        if let Some(t) = r.enumeration {
            types.push(VariableType::Enumeration(t));
        }
        if types.len() != 1 {
            return Err(format!(
                "ScalarVariable \"{}\" must have exactly one of <Real>, <Integer>, <Boolean>, \
                 <String>, <Enumeration>, found {}",
                r.name,
                types.len()
            ));
        }
        Ok(ScalarVariable {
            name: r.name,
            value_reference: r.value_reference,
            description: r.description,
            causality: r.causality,
            variability: r.variability,
            initial: r.initial,
            can_handle_multiple_set_per_time_instant: r.can_handle_multiple_set_per_time_instant,
            ty: types.remove(0),
        })
    }
}

impl From<ScalarVariable> for RawScalarVariable {
    fn from(v: ScalarVariable) -> Self {
        let mut r = RawScalarVariable {
            name: v.name,
            value_reference: v.value_reference,
            description: v.description,
            causality: v.causality,
            variability: v.variability,
            initial: v.initial,
            can_handle_multiple_set_per_time_instant: v.can_handle_multiple_set_per_time_instant,
            real: None,
            integer: None,
            boolean: None,
            string: None,
            enumeration: None,
        };
        match v.ty {
            VariableType::Real(x) => r.real = Some(x),
            VariableType::Integer(x) => r.integer = Some(x),
            VariableType::Boolean(x) => r.boolean = Some(x),
            VariableType::String(x) => r.string = Some(x),
            VariableType::Enumeration(x) => r.enumeration = Some(x),
        }
        r
    }
}
