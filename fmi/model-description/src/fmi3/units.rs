//! `<UnitDefinitions>` of FMI 3.0: FMI 2.0's, with `inverse` on `<DisplayUnit>`.

use serde::{Deserialize, Serialize};

use crate::model::BaseUnit;
use crate::num::attr_f64;

fn is_one_f64(v: &f64) -> bool {
    v.to_bits() == 1.0f64.to_bits()
}
fn is_zero_f64(v: &f64) -> bool {
    v.to_bits() == 0.0f64.to_bits()
}
fn is_false(v: &bool) -> bool {
    !*v
}
fn one() -> f64 {
    1.0
}

/// `<UnitDefinitions>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct UnitDefinitions {
    #[serde(rename = "Unit", default)]
    pub units: Vec<Unit>,
}

impl UnitDefinitions {
    pub fn is_empty(&self) -> bool {
        self.units.is_empty()
    }
    pub fn get(&self, name: &str) -> Option<&Unit> {
        self.units.iter().find(|u| u.name == name)
    }
}

/// `<Unit>` with its optional SI `<BaseUnit>` (the FMI 2.0 element, unchanged) and its
/// `<DisplayUnit>`s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "BaseUnit", default, skip_serializing_if = "Option::is_none")]
    pub base_unit: Option<BaseUnit>,
    #[serde(rename = "DisplayUnit", default, skip_serializing_if = "Vec::is_empty")]
    pub display_units: Vec<DisplayUnit>,
}

impl Unit {
    /// The FMI 3.0 form of an FMI 2.0 unit (no display unit is inverse).
    pub fn from_fmi2(u: &crate::model::Unit) -> Self {
        Unit {
            name: u.name.clone(),
            base_unit: u.base_unit,
            display_units: u
                .display_units
                .iter()
                .map(|d| DisplayUnit {
                    name: d.name.clone(),
                    factor: d.factor,
                    offset: d.offset,
                    inverse: false,
                })
                .collect(),
        }
    }
}

/// `<DisplayUnit>`: `display = factor · value + offset`, or `display = factor / value` when
/// `inverse` (then `offset` must be 0). Defaults (`factor = 1`, `offset = 0`, `inverse =
/// false`) are not written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DisplayUnit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(
        rename = "@factor",
        default = "one",
        skip_serializing_if = "is_one_f64",
        with = "attr_f64"
    )]
    pub factor: f64,
    #[serde(
        rename = "@offset",
        default,
        skip_serializing_if = "is_zero_f64",
        with = "attr_f64"
    )]
    pub offset: f64,
    #[serde(rename = "@inverse", default, skip_serializing_if = "is_false")]
    pub inverse: bool,
}
