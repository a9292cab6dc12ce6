//! Writing and reading an FMI 3.0 `modelDescription.xml`, with the FMI 2.0 writer's and
//! reader's machinery (declaration, indentation, well-formedness, located errors).

use super::error::{Error, Result};
use super::interface::{CoSimulation, ModelExchange};
use super::structure::Unknown;
use super::units::Unit;
use super::validate::validate;
use super::variables::Variable;
use super::{ModelDescription, FMI_VERSION};
use crate::model::{Category, DefaultExperiment};
use crate::xml::{attempt, check_well_formed_with, diagnose_with, write_document, Diagnosis};

/// The errors of the shared machinery, as this module's.
fn shared(e: crate::Error) -> Error {
    match e {
        crate::Error::Xml {
            line,
            column,
            message,
        } => Error::Xml {
            line,
            column,
            message,
        },
        crate::Error::Schema { line, message } => Error::Schema { line, message },
        crate::Error::UnsupportedVersion(v) => Error::UnsupportedVersion(v),
        other => Error::Write(other.to_string()),
    }
}

/// Validates `md` ([`validate`]) and writes it as UTF-8 XML: the declaration, the document
/// indented by two spaces, attributes in a fixed order, a final newline. The same description
/// always gives the same bytes.
pub fn to_xml(md: &ModelDescription) -> Result<String> {
    validate(md).map_err(Error::Invalid)?;
    to_xml_unvalidated(md)
}

/// Writes without validating (for tests of the validator and of the reader).
pub(crate) fn to_xml_unvalidated(md: &ModelDescription) -> Result<String> {
    write_document(md).map_err(shared)
}

/// The attributes of the root element alone (for error messages).
#[derive(serde::Deserialize)]
#[allow(dead_code)]
struct RootAttributes {
    #[serde(rename = "@modelName")]
    model_name: String,
    #[serde(rename = "@instantiationToken")]
    instantiation_token: String,
    #[serde(rename = "@variableNamingConvention", default)]
    variable_naming_convention: Option<crate::model::VariableNamingConvention>,
}

/// The variable elements: one of them read on its own.
#[derive(serde::Deserialize)]
#[allow(dead_code)]
struct OneVariable {
    #[serde(rename = "$value")]
    variable: Variable,
}

/// Reads an FMI 3.0 model description.
///
/// Tolerant of what the model leaves out (`<ScheduledExecution>`, `<TypeDefinitions>`,
/// `<Annotations>`, `<Alias>`, `<ClockedState>`, unknown attributes: ignored), except
/// variable elements it does not model (`<Enumeration>`, `<Binary>`, `<Clock>`), which fail
/// with [`Error::Schema`]. Does not validate the FMI rules (call [`validate`] for that). Fails
/// with [`Error::Xml`] for text that is not well-formed XML, [`Error::UnsupportedVersion`] for
/// another `fmiVersion`, and [`Error::Schema`] (naming the element and line where possible)
/// for a document whose structure or attribute values do not fit.
pub fn from_xml(xml: &str) -> Result<ModelDescription> {
    let xml = xml.strip_prefix('\u{feff}').unwrap_or(xml);
    check_well_formed_with(xml, &|v| v == FMI_VERSION).map_err(shared)?;
    quick_xml::de::from_str::<ModelDescription>(xml).map_err(|e| {
        diagnose(xml).unwrap_or(Error::Schema {
            line: None,
            message: e.to_string(),
        })
    })
}

/// After the whole-document deserialisation failed: the first element that does not
/// deserialise on its own, with its line.
fn diagnose(xml: &str) -> Option<Error> {
    let (line, message) = diagnose_with(
        xml,
        &Diagnosis {
            root: attempt::<RootAttributes>,
            pick: |depth, parent, name| match (depth, parent, name) {
                (1, _, "CoSimulation") => Some(attempt::<CoSimulation>),
                (1, _, "ModelExchange") => Some(attempt::<ModelExchange>),
                (1, _, "DefaultExperiment") => Some(attempt::<DefaultExperiment>),
                (2, Some("UnitDefinitions"), "Unit") => Some(attempt::<Unit>),
                (2, Some("LogCategories"), "Category") => Some(attempt::<Category>),
                (2, Some("ModelVariables"), _) => Some(one_variable),
                (
                    2,
                    Some("ModelStructure"),
                    "Output" | "ContinuousStateDerivative" | "InitialUnknown" | "EventIndicator",
                ) => Some(attempt::<Unknown>),
                _ => None,
            },
            labels: &["name", "valueReference"],
        },
    )?;
    Some(Error::Schema {
        line: Some(line),
        message,
    })
}

/// A variable element on its own: wrapped, so that its name picks the type.
fn one_variable(fragment: &str) -> Option<String> {
    attempt::<OneVariable>(&format!("<ModelVariables>{fragment}</ModelVariables>"))
}
