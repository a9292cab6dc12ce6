//! `<UnitDefinitions>`: units with their SI base and display units.

use serde::{Deserialize, Serialize};

use crate::num::attr_f64;

fn is_zero(v: &i32) -> bool {
    *v == 0
}
fn is_one_f64(v: &f64) -> bool {
    v.to_bits() == 1.0f64.to_bits()
}
fn is_zero_f64(v: &f64) -> bool {
    v.to_bits() == 0.0f64.to_bits()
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

/// `<Unit>` with its optional SI `<BaseUnit>` and `<DisplayUnit>`s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "BaseUnit", default, skip_serializing_if = "Option::is_none")]
    pub base_unit: Option<BaseUnit>,
    #[serde(rename = "DisplayUnit", default, skip_serializing_if = "Vec::is_empty")]
    pub display_units: Vec<DisplayUnit>,
}

/// `<BaseUnit>`: `value_in_SI = factor * value + offset`, SI unit `kg^kg * m^m * ... * rad^rad`.
/// Exponents that are 0, `factor = 1` and `offset = 0` (the schema defaults) are not written.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BaseUnit {
    #[serde(rename = "@kg", default, skip_serializing_if = "is_zero")]
    pub kg: i32,
    #[serde(rename = "@m", default, skip_serializing_if = "is_zero")]
    pub m: i32,
    #[serde(rename = "@s", default, skip_serializing_if = "is_zero")]
    pub s: i32,
    #[serde(rename = "@A", default, skip_serializing_if = "is_zero")]
    pub a: i32,
    #[serde(rename = "@K", default, skip_serializing_if = "is_zero")]
    pub k: i32,
    #[serde(rename = "@mol", default, skip_serializing_if = "is_zero")]
    pub mol: i32,
    #[serde(rename = "@cd", default, skip_serializing_if = "is_zero")]
    pub cd: i32,
    #[serde(rename = "@rad", default, skip_serializing_if = "is_zero")]
    pub rad: i32,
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
}

impl BaseUnit {
    /// Dimensionless, factor 1, offset 0.
    pub const ONE: BaseUnit = BaseUnit {
        kg: 0,
        m: 0,
        s: 0,
        a: 0,
        k: 0,
        mol: 0,
        cd: 0,
        rad: 0,
        factor: 1.0,
        offset: 0.0,
    };
}

impl Default for BaseUnit {
    fn default() -> Self {
        BaseUnit::ONE
    }
}

/// `<DisplayUnit>`: `display_value = factor * value + offset`.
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
}
