//! `<ModelStructure>`: outputs, derivatives and initial unknowns with their dependencies.

use serde::{Deserialize, Serialize};

/// `<ModelStructure>`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ModelStructure {
    #[serde(
        rename = "Outputs",
        default,
        skip_serializing_if = "UnknownList::is_empty"
    )]
    pub outputs: Outputs,
    #[serde(
        rename = "Derivatives",
        default,
        skip_serializing_if = "UnknownList::is_empty"
    )]
    pub derivatives: Derivatives,
    #[serde(
        rename = "InitialUnknowns",
        default,
        skip_serializing_if = "UnknownList::is_empty"
    )]
    pub initial_unknowns: InitialUnknowns,
}

/// A list of `<Unknown>` elements (`<Outputs>`, `<Derivatives>`, `<InitialUnknowns>`).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct UnknownList {
    #[serde(rename = "Unknown", default)]
    pub unknowns: Vec<Unknown>,
}

impl UnknownList {
    pub fn is_empty(&self) -> bool {
        self.unknowns.is_empty()
    }
}

impl From<Vec<Unknown>> for UnknownList {
    fn from(unknowns: Vec<Unknown>) -> Self {
        UnknownList { unknowns }
    }
}

/// `<ModelStructure><Outputs>`.
pub type Outputs = UnknownList;
/// `<ModelStructure><Derivatives>`.
pub type Derivatives = UnknownList;
/// `<ModelStructure><InitialUnknowns>`.
pub type InitialUnknowns = UnknownList;

/// `<Unknown>`: `index` and `dependencies` are 1-based ScalarVariable indices.
///
/// `dependencies: None` (attribute absent) means "depends on all Knowns";
/// `Some(vec![])` (written `dependencies=""`) means "depends on no Known".
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Unknown {
    #[serde(rename = "@index")]
    pub index: u32,
    #[serde(
        rename = "@dependencies",
        default,
        skip_serializing_if = "Option::is_none",
        with = "crate::num::opt_index_list"
    )]
    pub dependencies: Option<Vec<u32>>,
    #[serde(
        rename = "@dependenciesKind",
        default,
        skip_serializing_if = "Option::is_none",
        with = "crate::num::opt_kind_list"
    )]
    pub dependencies_kind: Option<Vec<DependencyKind>>,
}

impl Unknown {
    /// An unknown without dependency information (depends on all Knowns).
    pub fn new(index: u32) -> Self {
        Unknown {
            index,
            dependencies: None,
            dependencies_kind: None,
        }
    }
    /// An unknown that depends on exactly `dependencies` (may be empty).
    pub fn with_dependencies(index: u32, dependencies: Vec<u32>) -> Self {
        Unknown {
            index,
            dependencies: Some(dependencies),
            dependencies_kind: None,
        }
    }
}

/// A word of `dependenciesKind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DependencyKind {
    Dependent,
    Constant,
    Fixed,
    Tunable,
    Discrete,
}

impl DependencyKind {
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Dependent => "dependent",
            Self::Constant => "constant",
            Self::Fixed => "fixed",
            Self::Tunable => "tunable",
            Self::Discrete => "discrete",
        }
    }
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "dependent" => Self::Dependent,
            "constant" => Self::Constant,
            "fixed" => Self::Fixed,
            "tunable" => Self::Tunable,
            "discrete" => Self::Discrete,
            _ => return None,
        })
    }
}
