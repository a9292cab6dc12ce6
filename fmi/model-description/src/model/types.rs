//! `<TypeDefinitions>`: the `<SimpleType>`s a variable can name as its `declaredType`.

use serde::{Deserialize, Serialize};

use super::attributes::element;
use super::TypeKind;
use crate::num::opt_f64;

/// `<TypeDefinitions>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TypeDefinitions {
    #[serde(rename = "SimpleType", default)]
    pub types: Vec<SimpleType>,
}

impl TypeDefinitions {
    pub fn is_empty(&self) -> bool {
        self.types.is_empty()
    }
    pub fn get(&self, name: &str) -> Option<&SimpleType> {
        self.types.iter().find(|t| t.name == name)
    }
}

/// `<SimpleType>` with exactly one of its type elements.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawSimpleType", into = "RawSimpleType")]
pub struct SimpleType {
    pub name: String,
    pub description: Option<String>,
    pub kind: SimpleTypeKind,
}

/// The type element of a `<SimpleType>`.
#[derive(Debug, Clone, PartialEq)]
pub enum SimpleTypeKind {
    Real(RealType),
    Integer(IntegerType),
    Boolean,
    String,
    Enumeration(EnumerationType),
}

impl SimpleTypeKind {
    pub fn type_kind(&self) -> TypeKind {
        match self {
            Self::Real(_) => TypeKind::Real,
            Self::Integer(_) => TypeKind::Integer,
            Self::Boolean => TypeKind::Boolean,
            Self::String => TypeKind::String,
            Self::Enumeration(_) => TypeKind::Enumeration,
        }
    }
}

element! {
    /// `<SimpleType><Real>`.
    #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
    pub struct RealType [real] {}
}

element! {
    /// `<SimpleType><Integer>`.
    #[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
    pub struct IntegerType [integer] {}
}

/// `<SimpleType><Enumeration>` with its `<Item>`s.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct EnumerationType {
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    #[serde(rename = "Item", default)]
    pub items: Vec<Item>,
}

/// `<Item>` of an enumeration type.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Item {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@value")]
    pub value: i32,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
}

/// An element without attributes (`<Boolean/>`, `<String/>` in a `<SimpleType>`).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
struct Empty {}

#[derive(Serialize, Deserialize)]
struct RawSimpleType {
    #[serde(rename = "@name")]
    name: String,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    description: Option<String>,
    #[serde(rename = "Real", default, skip_serializing_if = "Option::is_none")]
    real: Option<RealType>,
    #[serde(rename = "Integer", default, skip_serializing_if = "Option::is_none")]
    integer: Option<IntegerType>,
    #[serde(rename = "Boolean", default, skip_serializing_if = "Option::is_none")]
    boolean: Option<Empty>,
    #[serde(rename = "String", default, skip_serializing_if = "Option::is_none")]
    string: Option<Empty>,
    #[serde(
        rename = "Enumeration",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    enumeration: Option<EnumerationType>,
}

impl TryFrom<RawSimpleType> for SimpleType {
    type Error = String;
    fn try_from(r: RawSimpleType) -> Result<Self, String> {
        let mut kinds = Vec::new();
        if let Some(t) = r.real {
            kinds.push(SimpleTypeKind::Real(t));
        }
        if let Some(t) = r.integer {
            kinds.push(SimpleTypeKind::Integer(t));
        }
        if r.boolean.is_some() {
            kinds.push(SimpleTypeKind::Boolean);
        }
        if r.string.is_some() {
            kinds.push(SimpleTypeKind::String);
        }
        if let Some(t) = r.enumeration {
            kinds.push(SimpleTypeKind::Enumeration(t));
        }
        if kinds.len() != 1 {
            return Err(format!(
                "SimpleType \"{}\" must have exactly one of <Real>, <Integer>, <Boolean>, <String>, \
                 <Enumeration>, found {}",
                r.name,
                kinds.len()
            ));
        }
        Ok(SimpleType {
            name: r.name,
            description: r.description,
            kind: kinds.remove(0),
        })
    }
}

impl From<SimpleType> for RawSimpleType {
    fn from(t: SimpleType) -> Self {
        let mut r = RawSimpleType {
            name: t.name,
            description: t.description,
            real: None,
            integer: None,
            boolean: None,
            string: None,
            enumeration: None,
        };
        match t.kind {
            SimpleTypeKind::Real(x) => r.real = Some(x),
            SimpleTypeKind::Integer(x) => r.integer = Some(x),
            SimpleTypeKind::Boolean => r.boolean = Some(Empty {}),
            SimpleTypeKind::String => r.string = Some(Empty {}),
            SimpleTypeKind::Enumeration(x) => r.enumeration = Some(x),
        }
        r
    }
}
