//! `<ModelVariables>` of FMI 3.0: one element per variable, named by its type (`<Float64>`,
//! `<Int32>`, …), with the common attributes, the type's own and `<Dimension>`s for arrays.
//!
//! The element is read and written through one raw struct that holds every attribute as text
//! (no `#[serde(flatten)]`: quick-xml hands flattened attributes over as strings), so that a
//! number is parsed by its element's type (`start="1e39"` is a `xs:double` but no `xs:float`)
//! and an attribute of another type (`unit` on `<Int32>`) is refused by name.

use serde::{Deserialize, Serialize};

use super::rules;
use super::values::{format_list, parse_list, parse_one, XmlValue};
use super::{Initial, Variability};

/// `causality` of FMI 3.0 (absent means `local`): FMI 2.0's and `structuralParameter`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    /// `structuralParameter`: may be changed in Configuration Mode only (tunable ones also in
    /// Reconfiguration Mode); sizes arrays when it is a `UInt64` named by a `<Dimension>`.
    StructuralParameter,
    /// `parameter`.
    Parameter,
    /// `calculatedParameter`.
    CalculatedParameter,
    /// `input`.
    Input,
    /// `output`.
    Output,
    /// `local`.
    #[default]
    Local,
    /// `independent`: the one independent variable (time).
    Independent,
}

impl Causality {
    /// Every value, in schema order.
    pub const ALL: [Causality; 7] = [
        Causality::StructuralParameter,
        Causality::Parameter,
        Causality::CalculatedParameter,
        Causality::Input,
        Causality::Output,
        Causality::Local,
        Causality::Independent,
    ];

    /// The name as in `modelDescription.xml`.
    pub const fn as_str(self) -> &'static str {
        match self {
            Causality::StructuralParameter => "structuralParameter",
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }

    /// The FMI 3.0 causality of the same name.
    pub const fn from_fmi2(c: fmi2::Causality) -> Self {
        match c {
            fmi2::Causality::Parameter => Causality::Parameter,
            fmi2::Causality::CalculatedParameter => Causality::CalculatedParameter,
            fmi2::Causality::Input => Causality::Input,
            fmi2::Causality::Output => Causality::Output,
            fmi2::Causality::Local => Causality::Local,
            fmi2::Causality::Independent => Causality::Independent,
        }
    }
}

impl std::fmt::Display for Causality {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The variable elements this model reads and writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TypeKind {
    Float32,
    Float64,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
}

impl TypeKind {
    /// The element name.
    pub const fn as_str(self) -> &'static str {
        match self {
            TypeKind::Float32 => "Float32",
            TypeKind::Float64 => "Float64",
            TypeKind::Int8 => "Int8",
            TypeKind::UInt8 => "UInt8",
            TypeKind::Int16 => "Int16",
            TypeKind::UInt16 => "UInt16",
            TypeKind::Int32 => "Int32",
            TypeKind::UInt32 => "UInt32",
            TypeKind::Int64 => "Int64",
            TypeKind::UInt64 => "UInt64",
            TypeKind::Boolean => "Boolean",
            TypeKind::String => "String",
        }
    }

    /// `Float32` or `Float64`.
    pub const fn is_float(self) -> bool {
        matches!(self, TypeKind::Float32 | TypeKind::Float64)
    }
}

impl std::fmt::Display for TypeKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// `<Dimension>`: one size of an array variable, either a constant (`start`) or the value of
/// a `UInt64` constant or structural parameter (`valueReference`); exactly one of the two.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Dimension {
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<u64>,
    #[serde(
        rename = "@valueReference",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub value_reference: Option<u32>,
}

impl Dimension {
    /// A constant size.
    pub const fn fixed(size: u64) -> Self {
        Dimension {
            start: Some(size),
            value_reference: None,
        }
    }
    /// The size is the value of the variable `vr` (a `UInt64` structural parameter or
    /// constant).
    pub const fn sized_by(vr: u32) -> Self {
        Dimension {
            start: None,
            value_reference: Some(vr),
        }
    }
}

/// The attributes of `<Float32>` and `<Float64>` besides the common ones.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FloatVariable<T> {
    pub quantity: Option<String>,
    pub unit: Option<String>,
    pub display_unit: Option<String>,
    pub relative_quantity: Option<bool>,
    pub unbounded: Option<bool>,
    pub min: Option<T>,
    pub max: Option<T>,
    pub nominal: Option<T>,
    /// The start values (one for a scalar; one or every element of an array, row-major);
    /// empty: no `start` attribute.
    pub start: Vec<T>,
    /// The value reference of the variable this one is the derivative of.
    pub derivative: Option<u32>,
    pub reinit: Option<bool>,
}

/// The attributes of `<Int8>` … `<UInt64>` besides the common ones.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct IntVariable<T> {
    pub quantity: Option<String>,
    pub min: Option<T>,
    pub max: Option<T>,
    /// As [`FloatVariable::start`].
    pub start: Vec<T>,
}

/// The attributes of `<Boolean>` besides the common ones.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct BooleanVariable {
    /// As [`FloatVariable::start`].
    pub start: Vec<bool>,
}

/// The start values of `<String>`, written as `<Start value=".."/>` elements.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct StringVariable {
    /// As [`FloatVariable::start`].
    pub start: Vec<String>,
}

/// A variable's element and its type-specific attributes.
#[derive(Debug, Clone, PartialEq)]
pub enum VariableType {
    Float32(FloatVariable<f32>),
    Float64(FloatVariable<f64>),
    Int8(IntVariable<i8>),
    UInt8(IntVariable<u8>),
    Int16(IntVariable<i16>),
    UInt16(IntVariable<u16>),
    Int32(IntVariable<i32>),
    UInt32(IntVariable<u32>),
    Int64(IntVariable<i64>),
    UInt64(IntVariable<u64>),
    Boolean(BooleanVariable),
    String(StringVariable),
}

/// `each_int!(t, x => e, other => o)`: `e` with `x` bound to the attributes of an integer
/// variant of the `VariableType` `t`, `o` for the other variants.
macro_rules! each_int {
    ($t:expr, $x:ident => $e:expr, $other:pat => $o:expr) => {
        match $t {
            VariableType::Int8($x) => $e,
            VariableType::UInt8($x) => $e,
            VariableType::Int16($x) => $e,
            VariableType::UInt16($x) => $e,
            VariableType::Int32($x) => $e,
            VariableType::UInt32($x) => $e,
            VariableType::Int64($x) => $e,
            VariableType::UInt64($x) => $e,
            $other => $o,
        }
    };
}
pub(crate) use each_int;

impl VariableType {
    pub fn type_kind(&self) -> TypeKind {
        match self {
            VariableType::Float32(_) => TypeKind::Float32,
            VariableType::Float64(_) => TypeKind::Float64,
            VariableType::Int8(_) => TypeKind::Int8,
            VariableType::UInt8(_) => TypeKind::UInt8,
            VariableType::Int16(_) => TypeKind::Int16,
            VariableType::UInt16(_) => TypeKind::UInt16,
            VariableType::Int32(_) => TypeKind::Int32,
            VariableType::UInt32(_) => TypeKind::UInt32,
            VariableType::Int64(_) => TypeKind::Int64,
            VariableType::UInt64(_) => TypeKind::UInt64,
            VariableType::Boolean(_) => TypeKind::Boolean,
            VariableType::String(_) => TypeKind::String,
        }
    }

    /// The number of start values (0: no start).
    pub fn start_len(&self) -> usize {
        match self {
            VariableType::Float32(x) => x.start.len(),
            VariableType::Float64(x) => x.start.len(),
            VariableType::Boolean(x) => x.start.len(),
            VariableType::String(x) => x.start.len(),
            t => each_int!(t, x => x.start.len(), _ => unreachable!()),
        }
    }

    /// `unit` of a float.
    pub fn unit(&self) -> Option<&str> {
        match self {
            VariableType::Float32(x) => x.unit.as_deref(),
            VariableType::Float64(x) => x.unit.as_deref(),
            _ => None,
        }
    }

    /// `displayUnit` of a float.
    pub fn display_unit(&self) -> Option<&str> {
        match self {
            VariableType::Float32(x) => x.display_unit.as_deref(),
            VariableType::Float64(x) => x.display_unit.as_deref(),
            _ => None,
        }
    }

    /// `derivative` of a float.
    pub fn derivative(&self) -> Option<u32> {
        match self {
            VariableType::Float32(x) => x.derivative,
            VariableType::Float64(x) => x.derivative,
            _ => None,
        }
    }
}

/// One variable element of `<ModelVariables>`. Its `<Annotations>` and `<Alias>`es, and
/// unknown attributes, are ignored when reading.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawVariable", into = "RawVariable")]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub description: Option<String>,
    pub causality: Option<Causality>,
    pub variability: Option<Variability>,
    pub can_handle_multiple_set_per_time_instant: Option<bool>,
    pub intermediate_update: Option<bool>,
    pub initial: Option<Initial>,
    /// Empty for a scalar; one per array dimension, outermost first.
    pub dimensions: Vec<Dimension>,
    pub ty: VariableType,
}

impl Variable {
    /// A scalar with no causality, variability or initial attribute (so local, and
    /// continuous if a float, discrete otherwise).
    pub fn new(name: impl Into<String>, value_reference: u32, ty: VariableType) -> Self {
        Variable {
            name: name.into(),
            value_reference,
            description: None,
            causality: None,
            variability: None,
            can_handle_multiple_set_per_time_instant: None,
            intermediate_update: None,
            initial: None,
            dimensions: Vec::new(),
            ty,
        }
    }
    pub fn type_kind(&self) -> TypeKind {
        self.ty.type_kind()
    }
    /// `causality`, `local` when absent.
    pub fn effective_causality(&self) -> Causality {
        self.causality.unwrap_or_default()
    }
    /// `variability`, or its default ([`rules::default_variability`]) when absent.
    pub fn effective_variability(&self) -> Variability {
        self.variability.unwrap_or_else(|| {
            rules::default_variability(self.effective_causality(), self.type_kind())
        })
    }
    /// `initial`, or its default for causality × variability; `None` for the independent
    /// variable and illegal combinations.
    pub fn effective_initial(&self) -> Option<Initial> {
        rules::effective_initial(
            self.effective_causality(),
            self.effective_variability(),
            self.initial,
        )
    }
    /// Whether this is an array (has a `<Dimension>`).
    pub fn is_array(&self) -> bool {
        !self.dimensions.is_empty()
    }
}

/// `<ModelVariables>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelVariables {
    #[serde(rename = "$value", default)]
    pub variables: Vec<Variable>,
}

/// `<Start value=".."/>` of a `<String>`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
struct StartElement {
    #[serde(rename = "@value", default)]
    value: String,
}

/// Every attribute of every variable element, numbers as text.
#[derive(Debug, Default, Serialize, Deserialize)]
struct RawAttributes {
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
    #[serde(
        rename = "@canHandleMultipleSetPerTimeInstant",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    can_handle_multiple_set_per_time_instant: Option<bool>,
    #[serde(
        rename = "@intermediateUpdate",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    intermediate_update: Option<bool>,
    #[serde(rename = "@initial", default, skip_serializing_if = "Option::is_none")]
    initial: Option<Initial>,
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    quantity: Option<String>,
    #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
    unit: Option<String>,
    #[serde(
        rename = "@displayUnit",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    display_unit: Option<String>,
    #[serde(
        rename = "@relativeQuantity",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    relative_quantity: Option<bool>,
    #[serde(
        rename = "@unbounded",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    unbounded: Option<bool>,
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    min: Option<String>,
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    max: Option<String>,
    #[serde(rename = "@nominal", default, skip_serializing_if = "Option::is_none")]
    nominal: Option<String>,
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    start: Option<String>,
    #[serde(
        rename = "@derivative",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    derivative: Option<u32>,
    #[serde(rename = "@reinit", default, skip_serializing_if = "Option::is_none")]
    reinit: Option<bool>,
    #[serde(rename = "Dimension", default, skip_serializing_if = "Vec::is_empty")]
    dimensions: Vec<Dimension>,
    #[serde(rename = "Start", default, skip_serializing_if = "Vec::is_empty")]
    string_start: Vec<StartElement>,
}

/// A variable element: the element name is the type.
#[derive(Debug, Serialize, Deserialize)]
enum RawVariable {
    Float32(RawAttributes),
    Float64(RawAttributes),
    Int8(RawAttributes),
    UInt8(RawAttributes),
    Int16(RawAttributes),
    UInt16(RawAttributes),
    Int32(RawAttributes),
    UInt32(RawAttributes),
    Int64(RawAttributes),
    UInt64(RawAttributes),
    Boolean(RawAttributes),
    String(RawAttributes),
}

impl RawAttributes {
    /// Refuses the attributes that `kind` does not have.
    fn only(&self, kind: TypeKind, allowed: &[&str]) -> Result<(), String> {
        let present = [
            ("quantity", self.quantity.is_some()),
            ("unit", self.unit.is_some()),
            ("displayUnit", self.display_unit.is_some()),
            ("relativeQuantity", self.relative_quantity.is_some()),
            ("unbounded", self.unbounded.is_some()),
            ("min", self.min.is_some()),
            ("max", self.max.is_some()),
            ("nominal", self.nominal.is_some()),
            ("start", self.start.is_some()),
            ("derivative", self.derivative.is_some()),
            ("reinit", self.reinit.is_some()),
            ("<Start>", !self.string_start.is_empty()),
        ];
        match present
            .iter()
            .find(|(name, here)| *here && !allowed.contains(name))
        {
            Some((name, _)) if name.starts_with('<') => Err(format!(
                "{name} elements are for <String> start values; a <{kind}> has a start attribute"
            )),
            Some((name, _)) => Err(format!("<{kind}> has no attribute {name}")),
            None => Ok(()),
        }
    }

    fn one<T: XmlValue>(name: &str, s: &Option<String>) -> Result<Option<T>, String> {
        s.as_deref()
            .map(|s| parse_one(s).map_err(|e| format!("{name}: {e}")))
            .transpose()
    }

    fn list<T: XmlValue>(s: &Option<String>) -> Result<Vec<T>, String> {
        match s {
            Some(s) => parse_list(s).map_err(|e| format!("start: {e}")),
            None => Ok(Vec::new()),
        }
    }

    fn float<T: XmlValue>(&mut self, kind: TypeKind) -> Result<FloatVariable<T>, String> {
        self.only(
            kind,
            &[
                "quantity",
                "unit",
                "displayUnit",
                "relativeQuantity",
                "unbounded",
                "min",
                "max",
                "nominal",
                "start",
                "derivative",
                "reinit",
            ],
        )?;
        Ok(FloatVariable {
            quantity: self.quantity.take(),
            unit: self.unit.take(),
            display_unit: self.display_unit.take(),
            relative_quantity: self.relative_quantity,
            unbounded: self.unbounded,
            min: Self::one("min", &self.min)?,
            max: Self::one("max", &self.max)?,
            nominal: Self::one("nominal", &self.nominal)?,
            start: Self::list(&self.start)?,
            derivative: self.derivative,
            reinit: self.reinit,
        })
    }

    fn int<T: XmlValue>(&mut self, kind: TypeKind) -> Result<IntVariable<T>, String> {
        self.only(kind, &["quantity", "min", "max", "start"])?;
        Ok(IntVariable {
            quantity: self.quantity.take(),
            min: Self::one("min", &self.min)?,
            max: Self::one("max", &self.max)?,
            start: Self::list(&self.start)?,
        })
    }

    fn put_float<T: XmlValue>(&mut self, x: FloatVariable<T>) {
        self.quantity = x.quantity;
        self.unit = x.unit;
        self.display_unit = x.display_unit;
        self.relative_quantity = x.relative_quantity;
        self.unbounded = x.unbounded;
        self.min = x.min.map(XmlValue::to_xml);
        self.max = x.max.map(XmlValue::to_xml);
        self.nominal = x.nominal.map(XmlValue::to_xml);
        self.start = (!x.start.is_empty()).then(|| format_list(&x.start));
        self.derivative = x.derivative;
        self.reinit = x.reinit;
    }

    fn put_int<T: XmlValue>(&mut self, x: IntVariable<T>) {
        self.quantity = x.quantity;
        self.min = x.min.map(XmlValue::to_xml);
        self.max = x.max.map(XmlValue::to_xml);
        self.start = (!x.start.is_empty()).then(|| format_list(&x.start));
    }
}

impl TryFrom<RawVariable> for Variable {
    type Error = String;
    fn try_from(r: RawVariable) -> Result<Self, String> {
        use TypeKind as K;
        let (kind, mut a) = match r {
            RawVariable::Float32(a) => (K::Float32, a),
            RawVariable::Float64(a) => (K::Float64, a),
            RawVariable::Int8(a) => (K::Int8, a),
            RawVariable::UInt8(a) => (K::UInt8, a),
            RawVariable::Int16(a) => (K::Int16, a),
            RawVariable::UInt16(a) => (K::UInt16, a),
            RawVariable::Int32(a) => (K::Int32, a),
            RawVariable::UInt32(a) => (K::UInt32, a),
            RawVariable::Int64(a) => (K::Int64, a),
            RawVariable::UInt64(a) => (K::UInt64, a),
            RawVariable::Boolean(a) => (K::Boolean, a),
            RawVariable::String(a) => (K::String, a),
        };
        let ty = match kind {
            K::Float32 => VariableType::Float32(a.float(kind)?),
            K::Float64 => VariableType::Float64(a.float(kind)?),
            K::Int8 => VariableType::Int8(a.int(kind)?),
            K::UInt8 => VariableType::UInt8(a.int(kind)?),
            K::Int16 => VariableType::Int16(a.int(kind)?),
            K::UInt16 => VariableType::UInt16(a.int(kind)?),
            K::Int32 => VariableType::Int32(a.int(kind)?),
            K::UInt32 => VariableType::UInt32(a.int(kind)?),
            K::Int64 => VariableType::Int64(a.int(kind)?),
            K::UInt64 => VariableType::UInt64(a.int(kind)?),
            K::Boolean => {
                a.only(kind, &["start"])?;
                VariableType::Boolean(BooleanVariable {
                    start: RawAttributes::list(&a.start)?,
                })
            }
            K::String => {
                a.only(kind, &["<Start>"])?;
                VariableType::String(StringVariable {
                    start: a.string_start.drain(..).map(|s| s.value).collect(),
                })
            }
        };
        Ok(Variable {
            name: a.name,
            value_reference: a.value_reference,
            description: a.description,
            causality: a.causality,
            variability: a.variability,
            can_handle_multiple_set_per_time_instant: a.can_handle_multiple_set_per_time_instant,
            intermediate_update: a.intermediate_update,
            initial: a.initial,
            dimensions: a.dimensions,
            ty,
        })
    }
}

impl From<Variable> for RawVariable {
    fn from(v: Variable) -> Self {
        let mut a = RawAttributes {
            name: v.name,
            value_reference: v.value_reference,
            description: v.description,
            causality: v.causality,
            variability: v.variability,
            can_handle_multiple_set_per_time_instant: v.can_handle_multiple_set_per_time_instant,
            intermediate_update: v.intermediate_update,
            initial: v.initial,
            dimensions: v.dimensions,
            ..RawAttributes::default()
        };
        match v.ty {
            VariableType::Float32(x) => {
                a.put_float(x);
                RawVariable::Float32(a)
            }
            VariableType::Float64(x) => {
                a.put_float(x);
                RawVariable::Float64(a)
            }
            VariableType::Int8(x) => {
                a.put_int(x);
                RawVariable::Int8(a)
            }
            VariableType::UInt8(x) => {
                a.put_int(x);
                RawVariable::UInt8(a)
            }
            VariableType::Int16(x) => {
                a.put_int(x);
                RawVariable::Int16(a)
            }
            VariableType::UInt16(x) => {
                a.put_int(x);
                RawVariable::UInt16(a)
            }
            VariableType::Int32(x) => {
                a.put_int(x);
                RawVariable::Int32(a)
            }
            VariableType::UInt32(x) => {
                a.put_int(x);
                RawVariable::UInt32(a)
            }
            VariableType::Int64(x) => {
                a.put_int(x);
                RawVariable::Int64(a)
            }
            VariableType::UInt64(x) => {
                a.put_int(x);
                RawVariable::UInt64(a)
            }
            VariableType::Boolean(x) => {
                a.start = (!x.start.is_empty()).then(|| format_list(&x.start));
                RawVariable::Boolean(a)
            }
            VariableType::String(x) => {
                a.string_start = x
                    .start
                    .into_iter()
                    .map(|value| StartElement { value })
                    .collect();
                RawVariable::String(a)
            }
        }
    }
}
