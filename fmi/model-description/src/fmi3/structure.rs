//! `<ModelStructure>` of FMI 3.0: the unknowns by value reference, each with the Knowns it
//! depends on (also by value reference).

use serde::{Deserialize, Serialize};

use super::DependencyKind;

/// `<ModelStructure>` (`<ClockedState>` is not modelled).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ModelStructure {
    /// `<Output>`: every output once.
    #[serde(rename = "Output", default, skip_serializing_if = "Vec::is_empty")]
    pub outputs: Vec<Unknown>,
    /// `<ContinuousStateDerivative>`: the derivatives of the continuous states.
    #[serde(
        rename = "ContinuousStateDerivative",
        default,
        skip_serializing_if = "Vec::is_empty"
    )]
    pub continuous_state_derivatives: Vec<Unknown>,
    /// `<InitialUnknown>`: the unknowns of Initialization Mode.
    #[serde(
        rename = "InitialUnknown",
        default,
        skip_serializing_if = "Vec::is_empty"
    )]
    pub initial_unknowns: Vec<Unknown>,
    /// `<EventIndicator>` (Model Exchange; ignored by Co-Simulation).
    #[serde(
        rename = "EventIndicator",
        default,
        skip_serializing_if = "Vec::is_empty"
    )]
    pub event_indicators: Vec<Unknown>,
}

/// `<Output>`, `<ContinuousStateDerivative>`, `<InitialUnknown>`, `<EventIndicator>`.
///
/// `dependencies: None` (attribute absent) means "depends on all Knowns"; `Some(vec![])`
/// (written `dependencies=""`) means "depends on no Known".
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Unknown {
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    /// Value references of Knowns.
    #[serde(
        rename = "@dependencies",
        default,
        skip_serializing_if = "Option::is_none",
        with = "vr_list"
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
    /// An unknown that depends on all Knowns.
    pub fn new(value_reference: u32) -> Self {
        Unknown {
            value_reference,
            dependencies: None,
            dependencies_kind: None,
        }
    }
    /// An unknown that depends on exactly `dependencies` (may be empty).
    pub fn with_dependencies(value_reference: u32, dependencies: Vec<u32>) -> Self {
        Unknown {
            value_reference,
            dependencies: Some(dependencies),
            dependencies_kind: None,
        }
    }
}

/// `#[serde(with)]` for `dependencies`: absent = `None`, `""` = `Some(vec![])`.
mod vr_list {
    use serde::{de::Error, Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &Option<Vec<u32>>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(list) => {
                let words: Vec<String> = list.iter().map(|i| i.to_string()).collect();
                s.serialize_str(&words.join(" "))
            }
            None => s.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<u32>>, D::Error> {
        let s = String::deserialize(d)?;
        s.split_whitespace()
            .map(|w| {
                w.parse::<u32>().map_err(|_| {
                    D::Error::custom(format!(
                        "invalid value reference \"{w}\" in dependencies=\"{s}\""
                    ))
                })
            })
            .collect::<Result<Vec<_>, _>>()
            .map(Some)
    }
}
