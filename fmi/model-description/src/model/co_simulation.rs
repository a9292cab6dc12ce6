//! `<CoSimulation>`: the `modelIdentifier` and the capability flags ([`fmi2::Capabilities`],
//! declared once there with their attribute names).
//!
//! The element is read and written through that list (no `#[serde(flatten)]`: quick-xml hands
//! flattened attributes over as strings, which booleans and numbers then fail to parse).

use std::fmt;
use std::ops::{Deref, DerefMut};

use fmi2::capabilities::{Flag, FlagMut};
use fmi2::Capabilities;
use serde::de::{self, IgnoredAny, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// `<CoSimulation>` (`<SourceFiles>` is not modelled). The flags read as fields of the element
/// (`cs.can_get_and_set_fmu_state`) through `Deref` to [`Capabilities`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CoSimulation {
    /// `modelIdentifier`: the binary's name without extension.
    pub model_identifier: String,
    /// Every capability attribute.
    pub capabilities: Capabilities,
}

impl CoSimulation {
    /// All flags at their schema defaults (`false`, `0`).
    pub fn new(model_identifier: impl Into<String>) -> Self {
        CoSimulation {
            model_identifier: model_identifier.into(),
            capabilities: Capabilities::NONE,
        }
    }
}

impl Deref for CoSimulation {
    type Target = Capabilities;
    fn deref(&self) -> &Capabilities {
        &self.capabilities
    }
}

impl DerefMut for CoSimulation {
    fn deref_mut(&mut self) -> &mut Capabilities {
        &mut self.capabilities
    }
}

const MODEL_IDENTIFIER: &str = "@modelIdentifier";

impl Serialize for CoSimulation {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let attributes = self.capabilities.attributes();
        let mut map = s.serialize_map(Some(1 + attributes.len()))?;
        map.serialize_entry(MODEL_IDENTIFIER, &self.model_identifier)?;
        for (name, value) in attributes {
            let key = format!("@{name}");
            match value {
                Flag::Bool(b) => map.serialize_entry(&key, &b)?,
                Flag::Count(n) => map.serialize_entry(&key, &n)?,
            }
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for CoSimulation {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_map(CoSimulationVisitor)
    }
}

struct CoSimulationVisitor;

impl<'de> Visitor<'de> for CoSimulationVisitor {
    type Value = CoSimulation;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a <CoSimulation> element")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<CoSimulation, A::Error> {
        let mut model_identifier = None;
        let mut capabilities = Capabilities::NONE;
        while let Some(key) = map.next_key::<String>()? {
            if key == MODEL_IDENTIFIER {
                model_identifier = Some(map.next_value::<String>()?);
                continue;
            }
            let flag = key
                .strip_prefix('@')
                .and_then(|name| capabilities.attribute_mut(name));
            match flag {
                Some(FlagMut::Bool(b)) => *b = map.next_value()?,
                Some(FlagMut::Count(n)) => *n = map.next_value()?,
                // Unknown attributes and child elements (<SourceFiles>) are ignored.
                None => {
                    map.next_value::<IgnoredAny>()?;
                }
            }
        }
        let model_identifier =
            model_identifier.ok_or_else(|| de::Error::missing_field(MODEL_IDENTIFIER))?;
        Ok(CoSimulation {
            model_identifier,
            capabilities,
        })
    }
}
