//! The FMI 3.0 description of an FMI 2.0 one, and so of a variable table: one table, two
//! descriptions.

use super::error::{Error, Result};
use super::interface::{CoSimulation, ModelExchange};
use super::structure::{ModelStructure, Unknown};
use super::units::{Unit, UnitDefinitions};
use super::validate::validate;
use super::variables::{
    BooleanVariable, Causality, FloatVariable, IntVariable, ModelVariables, StringVariable,
    Variable, VariableType,
};
use super::{
    DependencyKind, ModelDescription, Variability, FMI_VERSION, TIME_NAME, TIME_VALUE_REFERENCE,
};
use crate::builder::{ModelInfo, VarDef};
use crate::model::{self as fmi2md, FmiModelDescription, ScalarVariable, UnknownList};

/// The FMI 3.0 description of the table `vars` with `info`, the table and
/// information [`crate::build`] takes for FMI 2.0: [`from_fmi2`] of [`crate::build`]'s
/// result, every row a scalar (a row's [`VarDef::template`] is ignored). So a table that FMI
/// 2.0 refuses is refused here too ([`Error::Fmi2`]), and the instantiation token is the FMI
/// 2.0 GUID.
pub fn build(info: &ModelInfo, vars: &[VarDef]) -> Result<ModelDescription> {
    let md = crate::build(info, vars).map_err(Error::Fmi2)?;
    from_fmi2(&md)
}

/// [`build`] with the copies of each row template as one array ([`super::arrays`]); the
/// instantiation token is then the hash of the FMI 2.0 GUID and the arrays
/// ([`super::arrays::token`]), and a table without templates gives [`build`]'s description.
pub fn build_arrays(info: &ModelInfo, vars: &[VarDef]) -> Result<ModelDescription> {
    let groups = super::arrays::groups(vars)?;
    super::arrays::apply(build(info, vars)?, &groups)
}

/// The FMI 3.0 form of an FMI 2.0 description (Model Exchange, Co-Simulation or both),
/// validated:
///
/// | FMI 2.0 | FMI 3.0 |
/// |---|---|
/// | `guid` | `instantiationToken`, the same string |
/// | `<ModelExchange>` flags | [`ModelExchange::from_fmi2`] |
/// | `<CoSimulation>` flags | [`CoSimulation::from_fmi2`] |
/// | `<Unit>`, `<DisplayUnit>` | the same (no display unit inverse) |
/// | `<Real>` | `<Float64>`: quantity, unit, displayUnit, relativeQuantity, unbounded, min, max, nominal, start, reinit as they are; `derivative` from index to value reference |
/// | `<Integer>` | `<Int32>`: quantity, min, max, start |
/// | `<Boolean>`, `<String>` | the same element (a string's start as `<Start value=..>`) |
/// | causality, initial, canHandleMultipleSetPerTimeInstant | the same (`initial` is absent on inputs in both; FMI 3.0 reads it as exact) |
/// | variability | written, the effective FMI 2.0 one (FMI 3.0's default differs) |
/// | `<Outputs>`, `<Derivatives>`, `<InitialUnknowns>` | `<Output>`, `<ContinuousStateDerivative>`, `<InitialUnknown>` in the same order, `dependencies` (and their `dependenciesKind`) from 1-based indices to value references, ascending; a given `dependencies` of an output or derivative gains every parameter (kind `dependent`), see below |
/// | no independent variable | `time`: `<Float64 name="time" valueReference=`[`TIME_VALUE_REFERENCE`]` causality="independent" variability="continuous">`, first |
/// | an independent variable | that one, as a `<Float64>` |
/// | description, author, version, copyright, license, generationTool, generationDateAndTime, variableNamingConvention, `<LogCategories>`, `<DefaultExperiment>` | the same |
///
/// **Parameters among the dependencies.** At communication points FMI 2.0's Knowns are the
/// inputs, the continuous states and the independent variable; FMI 3.0 adds the parameters
/// (§2.4.8). So an FMI 2.0 `dependencies` list says nothing about parameters, while the same
/// list in FMI 3.0 would say that the output depends on none. The FMI 3.0 description lists
/// every parameter in addition (conservatively: a parameter not listed would claim a zero
/// partial derivative); an absent `dependencies` (all Knowns) stays absent. The Knowns of
/// Initialization Mode shrink instead (FMI 3.0: initial exact, not approx), so an FMI 2.0
/// initial dependency on an approx variable fails validation ([`Error::Invalid`]).
///
/// Fails with [`Error::Convert`] for what has no FMI 3.0 form here: `<TypeDefinitions>`,
/// `declaredType`, `<Enumeration>` variables, a variable other than `time` at
/// [`TIME_VALUE_REFERENCE`] or named `time` (when `time` is to be added), neither
/// `<ModelExchange>` nor `<CoSimulation>`, a `<ModelExchange>` with event indicators (FMI
/// 3.0 lists each as an `<EventIndicator>` variable, which FMI 2.0 does not name); and with
/// [`Error::Invalid`] if the result breaks an FMI 3.0 rule (value references that FMI 2.0
/// allowed to repeat across types, say). `numberOfEventIndicators` of a Co-Simulation-only
/// description (where it means nothing) is dropped.
pub fn from_fmi2(md: &FmiModelDescription) -> Result<ModelDescription> {
    if md.model_exchange.is_none() && md.co_simulation.is_none() {
        return Err(Error::Convert(
            "the FMI 2.0 description has neither <ModelExchange> nor <CoSimulation>".into(),
        ));
    }
    if let Some(n) = md
        .number_of_event_indicators
        .filter(|&n| n > 0 && md.model_exchange.is_some())
    {
        return Err(Error::Convert(format!(
            "numberOfEventIndicators=\"{n}\" with <ModelExchange>: FMI 3.0 lists each event \
             indicator as an <EventIndicator> variable, which the FMI 2.0 description does \
             not name"
        )));
    }
    if let Some(t) = md.type_definitions.types.first() {
        return Err(Error::Convert(format!(
            "<TypeDefinitions> (SimpleType \"{}\") are not carried over to FMI 3.0",
            t.name
        )));
    }
    let vars = md.variables();
    let has_independent = vars
        .iter()
        .any(|v| v.effective_causality() == fmi2::Causality::Independent);
    if !has_independent {
        if let Some(v) = vars
            .iter()
            .find(|v| v.value_reference == TIME_VALUE_REFERENCE || v.name == TIME_NAME)
        {
            return Err(Error::Convert(format!(
                "variable \"{}\" (value reference {}): the name \"{TIME_NAME}\" and value \
                 reference {TIME_VALUE_REFERENCE} are reserved for the independent variable \
                 that FMI 3.0 requires",
                v.name, v.value_reference
            )));
        }
    }
    let vr_of = |index: u32| -> Result<u32> {
        md.variable(index)
            .map(|v| v.value_reference)
            .ok_or_else(|| {
                Error::Convert(format!(
                    "index {index} names no variable of the FMI 2.0 description"
                ))
            })
    };
    let mut variables = Vec::with_capacity(vars.len() + 1);
    if !has_independent {
        variables.push(time());
    }
    for v in vars {
        variables.push(variable(v, &vr_of)?);
    }
    // FMI 2.0's Knowns of <Outputs> and <Derivatives> are the inputs, the continuous states and
    // the independent variable; FMI 3.0 counts the parameters among them too. The FMI 2.0
    // description says nothing of the parameters, so its unknowns may depend on each one.
    let parameters: Vec<u32> = vars
        .iter()
        .filter(|v| v.effective_causality() == fmi2::Causality::Parameter)
        .map(|v| v.value_reference)
        .collect();
    let unknowns = |list: &UnknownList, add: &[u32]| -> Result<Vec<Unknown>> {
        list.unknowns
            .iter()
            .map(|u| {
                let (dependencies, dependencies_kind) = match &u.dependencies {
                    None => (None, u.dependencies_kind.clone()),
                    Some(deps) => {
                        let mut pairs = deps
                            .iter()
                            .enumerate()
                            .map(|(i, &d)| {
                                Ok((
                                    vr_of(d)?,
                                    u.dependencies_kind.as_ref().and_then(|k| k.get(i).copied()),
                                ))
                            })
                            .collect::<Result<Vec<_>>>()?;
                        for &p in add {
                            if pairs.iter().all(|(d, _)| *d != p) {
                                pairs.push((p, Some(DependencyKind::Dependent)));
                            }
                        }
                        pairs.sort_by_key(|p| p.0);
                        let kinds = u
                            .dependencies_kind
                            .as_ref()
                            .map(|_| pairs.iter().filter_map(|p| p.1).collect());
                        (Some(pairs.iter().map(|p| p.0).collect()), kinds)
                    }
                };
                Ok(Unknown {
                    value_reference: vr_of(u.index)?,
                    dependencies,
                    dependencies_kind,
                })
            })
            .collect()
    };
    let ms = &md.model_structure;
    let out = ModelDescription {
        fmi_version: FMI_VERSION.to_string(),
        model_name: md.model_name.clone(),
        instantiation_token: md.guid.clone(),
        description: md.description.clone(),
        author: md.author.clone(),
        version: md.version.clone(),
        copyright: md.copyright.clone(),
        license: md.license.clone(),
        generation_tool: md.generation_tool.clone(),
        generation_date_and_time: md.generation_date_and_time.clone(),
        variable_naming_convention: md.variable_naming_convention,
        model_exchange: md
            .model_exchange
            .as_ref()
            .map(|me| ModelExchange::from_fmi2(me.model_identifier.clone(), &me.capabilities)),
        co_simulation: md
            .co_simulation
            .as_ref()
            .map(|cs| CoSimulation::from_fmi2(cs.model_identifier.clone(), &cs.capabilities)),
        unit_definitions: UnitDefinitions {
            units: md
                .unit_definitions
                .units
                .iter()
                .map(Unit::from_fmi2)
                .collect(),
        },
        log_categories: md.log_categories.clone(),
        default_experiment: md.default_experiment,
        model_variables: ModelVariables { variables },
        model_structure: ModelStructure {
            outputs: unknowns(&ms.outputs, &parameters)?,
            continuous_state_derivatives: unknowns(&ms.derivatives, &parameters)?,
            initial_unknowns: unknowns(&ms.initial_unknowns, &[])?,
            event_indicators: Vec::new(),
        },
    };
    validate(&out).map_err(Error::Invalid)?;
    Ok(out)
}

/// The independent variable [`from_fmi2`] adds.
fn time() -> Variable {
    Variable {
        description: Some("Simulation time".into()),
        causality: Some(Causality::Independent),
        variability: Some(Variability::Continuous),
        ..Variable::new(
            TIME_NAME,
            TIME_VALUE_REFERENCE,
            VariableType::Float64(FloatVariable::default()),
        )
    }
}

fn variable(v: &ScalarVariable, vr_of: &dyn Fn(u32) -> Result<u32>) -> Result<Variable> {
    let refuse = |what: &str| {
        Error::Convert(format!(
            "variable \"{}\": {what} has no FMI 3.0 form here",
            v.name
        ))
    };
    if let Some(t) = v.declared_type() {
        return Err(refuse(&format!("declaredType=\"{t}\"")));
    }
    let ty = match &v.ty {
        fmi2md::VariableType::Real(r) => VariableType::Float64(FloatVariable {
            quantity: r.quantity.clone(),
            unit: r.unit.clone(),
            display_unit: r.display_unit.clone(),
            relative_quantity: r.relative_quantity,
            unbounded: r.unbounded,
            min: r.min,
            max: r.max,
            nominal: r.nominal,
            start: r.start.into_iter().collect(),
            derivative: r.derivative.map(vr_of).transpose()?,
            reinit: r.reinit,
        }),
        fmi2md::VariableType::Integer(x) => VariableType::Int32(IntVariable {
            quantity: x.quantity.clone(),
            min: x.min,
            max: x.max,
            start: x.start.into_iter().collect(),
        }),
        fmi2md::VariableType::Boolean(x) => VariableType::Boolean(BooleanVariable {
            start: x.start.into_iter().collect(),
        }),
        fmi2md::VariableType::String(x) => VariableType::String(StringVariable {
            start: x.start.iter().cloned().collect(),
        }),
        fmi2md::VariableType::Enumeration(_) => return Err(refuse("an <Enumeration>")),
    };
    Ok(Variable {
        name: v.name.clone(),
        value_reference: v.value_reference,
        description: v.description.clone(),
        causality: v.causality.map(Causality::from_fmi2),
        variability: Some(v.effective_variability()),
        can_handle_multiple_set_per_time_instant: v.can_handle_multiple_set_per_time_instant,
        intermediate_update: None,
        initial: v.initial,
        dimensions: Vec::new(),
        ty,
    })
}

#[cfg(test)]
#[path = "convert_tests.rs"]
mod tests;

#[cfg(test)]
#[path = "convert_me_tests.rs"]
mod me_tests;
