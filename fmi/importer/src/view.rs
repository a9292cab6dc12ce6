//! The FMI 2.0 view of an FMI 3.0 model description: the one description type
//! ([`FmiModelDescription`]) that [`crate::Fmu::model_description`] returns for both versions,
//! so that name lookups, the master's wiring and recording do not care which version an FMU
//! speaks. The FMI 3.0 description as read stays available
//! ([`crate::Fmu::model_description_fmi3`]).
//!
//! The view is exact for what this importer accesses, and refuses what it cannot express:
//! - `<Float64>`, `<Int32>`, `<Boolean>`, `<String>` scalars become `<Real>`, `<Integer>`,
//!   `<Boolean>`, `<String>` with the same name, value reference, description, causality,
//!   *effective* variability (FMI 3.0's defaults differ from FMI 2.0's, so it is always
//!   written), `initial` (dropped on inputs, where FMI 2.0 allows none), start, unit, display
//!   unit, range and nominal; the independent variable `time` is the independent `<Real>`;
//! - a 1-D array `X` of n elements (`<Dimension start>`, or `valueReference` naming a `UInt64`
//!   constant) is n scalars `X[1]` … `X[n]`, each with the array's attributes and its own start
//!   value; `X[1]` keeps the array's value reference, the others get value references from
//!   [`ELEMENT_VR_BASE`] = 2³¹ up, in order, which the [`Elements`] map back to (array, index):
//!   the instance gathers them into whole arrays, one FMI 3.0 call with `nValues` the sum of
//!   the sizes (`crate::Instance::get_real` …, `get_directional_derivative`, whose seeds and
//!   sensitivities FMI 3.0 counts per element). The `UInt64` constant that sizes arrays is not
//!   in the view. `crate::Fmu::vr` also finds `X[k]` as `X_k` (the FMI 2.0 form of the copies
//!   that connection files such as `system.json` name) unless a variable has that name;
//! - every other type (Float32, Int8 … UInt64), arrays of more dimensions or sized by a
//!   structural parameter, and structural parameters are refused
//!   ([`ImportError::UnsupportedVariable`]): the safe API reads and writes Float64, Int32,
//!   Boolean and String values only;
//! - `instantiationToken` is the view's `guid` (what the importer passes to
//!   `fmi3InstantiateCoSimulation`), `fmiVersion` stays `"3.0"`;
//! - the `<CoSimulation>` flags under their FMI 2.0 names (`canGetAndSetFMUState` →
//!   `canGetAndSetFMUstate`, …); `canNotUseMemoryManagementFunctions` is true (FMI 3.0 passes
//!   no memory functions), `canInterpolateInputs` and `canRunAsynchronuously` false; no
//!   `<ModelExchange>` (the importer runs Co-Simulation);
//! - units with their display units (an `inverse` display unit has no FMI 2.0 form and is left
//!   out), log categories and the default experiment as they are;
//! - `<ModelStructure>` by 1-based index: outputs, derivatives and initial unknowns in their
//!   order (an array's unknown once per element), dependencies from value references to
//!   indices (on an array: on each of its elements); the outputs' and derivatives' lists
//!   without the parameters, which FMI 3.0 counts among their Knowns and FMI 2.0 does not.

use std::collections::HashMap;

use model_description::fmi3;
use model_description::{
    Causality, CoSimulation, FmiModelDescription, ModelStructure, ModelVariables, ScalarVariable,
    UnitDefinitions, VariableType,
};

use crate::error::ImportError;

/// The elements of the FMI 3.0 arrays in the view: each element's view value reference with its
/// array's value reference and its 0-based index, and each array's size. Empty without arrays.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Elements {
    /// View value reference -> (the array's value reference, 0-based index).
    pub of: HashMap<u32, (u32, usize)>,
    /// The array's value reference -> its number of elements.
    pub len: HashMap<u32, usize>,
}

/// The first value reference the view gives to array elements after the first (which keeps
/// the array's): 2³¹, above every value reference of this project's FMI 3.0 descriptions;
/// the view refuses a description that uses one from here on.
pub const ELEMENT_VR_BASE: u32 = 0x8000_0000;

/// The FMI 2.0 view of `md` (see the module docs), and its array elements.
pub fn fmi2_view(
    md: &fmi3::ModelDescription,
) -> Result<(FmiModelDescription, Elements), ImportError> {
    let cs = md
        .co_simulation
        .as_ref()
        .ok_or_else(|| ImportError::NotCoSimulation {
            model_name: md.model_name.clone(),
        })?;
    // The UInt64 constants that size arrays: read for the sizes, not in the view.
    let sizes: Vec<u32> = md
        .variables()
        .iter()
        .flat_map(|v| v.dimensions.iter().filter_map(|d| d.value_reference))
        .collect();
    let size_of = |v: &fmi3::Variable| -> Result<usize, ImportError> {
        let refuse = |reason: String| ImportError::UnsupportedVariable {
            name: v.name.clone(),
            reason,
        };
        let [d] = v.dimensions.as_slice() else {
            return Err(refuse(format!(
                "an array of {} dimensions; this importer reads 1-D arrays only",
                v.dimensions.len()
            )));
        };
        let n = match (d.start, d.value_reference) {
            (Some(n), _) => n,
            (None, Some(vr)) => match md.variable(vr) {
                Some(s)
                    if s.effective_variability() == fmi3::Variability::Constant
                        && matches!(&s.ty, fmi3::VariableType::UInt64(x) if x.start.len() == 1) =>
                {
                    let fmi3::VariableType::UInt64(x) = &s.ty else {
                        unreachable!()
                    };
                    x.start[0]
                }
                _ => {
                    return Err(refuse(
                        "sized by a structural parameter; this importer has no Configuration \
                         Mode"
                            .into(),
                    ))
                }
            },
            (None, None) => return Err(refuse("a <Dimension> without size".into())),
        };
        usize::try_from(n).map_err(|_| refuse(format!("{n} elements")))
    };
    let mut variables = Vec::with_capacity(md.variables().len());
    let mut elements = Elements::default();
    // view indices (1-based) of each FMI 3.0 value reference: one for a scalar, every
    // element's for an array
    let mut indices: HashMap<u32, Vec<u32>> = HashMap::new();
    let mut next_vr = ELEMENT_VR_BASE;
    for v in md.variables() {
        if v.value_reference >= ELEMENT_VR_BASE {
            return Err(ImportError::UnsupportedVariable {
                name: v.name.clone(),
                reason: format!(
                    "value reference {} is at or above {ELEMENT_VR_BASE}, which this importer \
                     gives to array elements",
                    v.value_reference
                ),
            });
        }
        if !v.is_array() {
            if sizes.contains(&v.value_reference)
                && matches!(v.ty, fmi3::VariableType::UInt64(_))
                && v.effective_variability() == fmi3::Variability::Constant
            {
                continue;
            }
            variables.push(variable(v)?);
            indices.insert(v.value_reference, vec![variables.len() as u32]);
            continue;
        }
        let n = size_of(v)?;
        let starts = v.ty.start_len();
        if starts > 1 && starts != n {
            return Err(ImportError::UnsupportedVariable {
                name: v.name.clone(),
                reason: format!("{starts} start values for {n} elements"),
            });
        }
        elements.len.insert(v.value_reference, n);
        let mut at = Vec::with_capacity(n);
        for i in 0..n {
            let vr = if i == 0 { v.value_reference } else { next_vr };
            if i > 0 {
                next_vr =
                    next_vr
                        .checked_add(1)
                        .ok_or_else(|| ImportError::UnsupportedVariable {
                            name: v.name.clone(),
                            reason: "too many array elements".into(),
                        })?;
            }
            let e = fmi3::Variable {
                name: format!("{}[{}]", v.name, i + 1),
                value_reference: vr,
                dimensions: Vec::new(),
                ty: element_start(&v.ty, if starts == 1 { 0 } else { i }),
                ..v.clone()
            };
            variables.push(variable(&e)?);
            elements.of.insert(vr, (v.value_reference, i));
            at.push(variables.len() as u32);
        }
        indices.insert(v.value_reference, at);
    }
    let parameter = |vr: &u32| {
        md.variable(*vr).is_some_and(|v| {
            matches!(
                v.effective_causality(),
                fmi3::Causality::Parameter | fmi3::Causality::CalculatedParameter
            )
        })
    };
    let unknowns = |list: &[fmi3::Unknown], drop_parameters: bool| {
        list.iter()
            .flat_map(|u| {
                let at = indices.get(&u.value_reference).cloned().unwrap_or_default();
                let lists = match &u.dependencies {
                    None => Some((None, None)),
                    Some(d) => {
                        let keep: Vec<usize> = (0..d.len())
                            .filter(|&i| !(drop_parameters && parameter(&d[i])))
                            .collect();
                        let mut deps = Vec::new();
                        let mut kinds = Vec::new();
                        let mut known = true;
                        for &i in &keep {
                            match indices.get(&d[i]) {
                                Some(ix) => {
                                    deps.extend(ix);
                                    if let Some(k) =
                                        u.dependencies_kind.as_ref().and_then(|k| k.get(i))
                                    {
                                        kinds.extend(std::iter::repeat_n(*k, ix.len()));
                                    }
                                }
                                None => known = false,
                            }
                        }
                        known.then(|| {
                            let kinds = (u.dependencies_kind.is_some()
                                && kinds.len() == deps.len())
                            .then_some(kinds);
                            (Some(deps), kinds)
                        })
                    }
                };
                at.into_iter().filter_map(move |index| {
                    let (deps, kinds) = lists.clone()?;
                    Some(model_description::Unknown {
                        index,
                        dependencies: deps,
                        dependencies_kind: kinds,
                    })
                })
            })
            .collect::<Vec<_>>()
            .into()
    };
    let ms = &md.model_structure;
    let mut capabilities = fmi2::Capabilities::NONE;
    capabilities.needs_execution_tool = cs.needs_execution_tool;
    capabilities.can_handle_variable_communication_step_size =
        cs.can_handle_variable_communication_step_size;
    capabilities.max_output_derivative_order = cs.max_output_derivative_order;
    capabilities.can_be_instantiated_only_once_per_process =
        cs.can_be_instantiated_only_once_per_process;
    capabilities.can_not_use_memory_management_functions = true;
    capabilities.can_get_and_set_fmu_state = cs.can_get_and_set_fmu_state;
    capabilities.can_serialize_fmu_state = cs.can_serialize_fmu_state;
    capabilities.provides_directional_derivative = cs.provides_directional_derivatives;
    Ok((
        FmiModelDescription {
            fmi_version: md.fmi_version.clone(),
            model_name: md.model_name.clone(),
            guid: md.instantiation_token.clone(),
            description: md.description.clone(),
            author: md.author.clone(),
            version: md.version.clone(),
            copyright: md.copyright.clone(),
            license: md.license.clone(),
            generation_tool: md.generation_tool.clone(),
            generation_date_and_time: md.generation_date_and_time.clone(),
            variable_naming_convention: md.variable_naming_convention,
            number_of_event_indicators: None,
            // The view is of the Co-Simulation interface, the one this importer runs.
            model_exchange: None,
            co_simulation: Some(CoSimulation {
                model_identifier: cs.model_identifier.clone(),
                capabilities,
            }),
            unit_definitions: UnitDefinitions {
                units: md
                    .unit_definitions
                    .units
                    .iter()
                    .map(|u| model_description::Unit {
                        name: u.name.clone(),
                        base_unit: u.base_unit,
                        display_units: u
                            .display_units
                            .iter()
                            .filter(|d| !d.inverse)
                            .map(|d| model_description::DisplayUnit {
                                name: d.name.clone(),
                                factor: d.factor,
                                offset: d.offset,
                            })
                            .collect(),
                    })
                    .collect(),
            },
            type_definitions: Default::default(),
            log_categories: md.log_categories.clone(),
            default_experiment: md.default_experiment,
            model_variables: ModelVariables { variables },
            model_structure: ModelStructure {
                outputs: unknowns(&ms.outputs, true),
                derivatives: unknowns(&ms.continuous_state_derivatives, true),
                initial_unknowns: unknowns(&ms.initial_unknowns, false),
            },
        },
        elements,
    ))
}

/// An array's type with only the start value of element `i` (none if the array has none).
fn element_start(ty: &fmi3::VariableType, i: usize) -> fmi3::VariableType {
    use fmi3::VariableType as T;
    let mut t = ty.clone();
    match &mut t {
        T::Float64(x) => x.start = x.start.get(i).copied().into_iter().collect(),
        T::Int32(x) => x.start = x.start.get(i).copied().into_iter().collect(),
        T::Boolean(x) => x.start = x.start.get(i).copied().into_iter().collect(),
        T::String(x) => x.start = x.start.get(i).cloned().into_iter().collect(),
        _ => {}
    }
    t
}

fn variable(v: &fmi3::Variable) -> Result<ScalarVariable, ImportError> {
    let refuse = |reason: String| ImportError::UnsupportedVariable {
        name: v.name.clone(),
        reason,
    };
    if v.is_array() {
        return Err(refuse(
            "an array (<Dimension>); this importer reads and writes scalars only".into(),
        ));
    }
    let causality = match v.effective_causality() {
        fmi3::Causality::StructuralParameter => {
            return Err(refuse(
                "a structural parameter; this importer has no Configuration Mode".into(),
            ))
        }
        fmi3::Causality::Parameter => Causality::Parameter,
        fmi3::Causality::CalculatedParameter => Causality::CalculatedParameter,
        fmi3::Causality::Input => Causality::Input,
        fmi3::Causality::Output => Causality::Output,
        fmi3::Causality::Local => Causality::Local,
        fmi3::Causality::Independent => Causality::Independent,
    };
    let one = |n: usize| -> Result<(), ImportError> {
        if n > 1 {
            Err(refuse(format!("{n} start values for a scalar")))
        } else {
            Ok(())
        }
    };
    use model_description::{BooleanVariable, IntegerVariable, RealVariable, StringVariable};
    let ty = match &v.ty {
        fmi3::VariableType::Float64(x) => {
            one(x.start.len())?;
            VariableType::Real(RealVariable {
                quantity: x.quantity.clone(),
                unit: x.unit.clone(),
                display_unit: x.display_unit.clone(),
                relative_quantity: x.relative_quantity,
                unbounded: x.unbounded,
                min: x.min,
                max: x.max,
                nominal: x.nominal,
                start: x.start.first().copied(),
                derivative: None,
                reinit: x.reinit,
                ..RealVariable::default()
            })
        }
        fmi3::VariableType::Int32(x) => {
            one(x.start.len())?;
            VariableType::Integer(IntegerVariable {
                quantity: x.quantity.clone(),
                min: x.min,
                max: x.max,
                start: x.start.first().copied(),
                ..IntegerVariable::default()
            })
        }
        fmi3::VariableType::Boolean(x) => {
            one(x.start.len())?;
            VariableType::Boolean(BooleanVariable {
                start: x.start.first().copied(),
                ..BooleanVariable::default()
            })
        }
        fmi3::VariableType::String(x) => {
            one(x.start.len())?;
            VariableType::String(StringVariable {
                start: x.start.first().cloned(),
                ..StringVariable::default()
            })
        }
        other => {
            return Err(refuse(format!(
                "a <{}>; this importer reads and writes Float64, Int32, Boolean and String",
                other.type_kind()
            )))
        }
    };
    Ok(ScalarVariable {
        name: v.name.clone(),
        value_reference: v.value_reference,
        description: v.description.clone(),
        causality: Some(causality),
        variability: Some(v.effective_variability()),
        initial: if causality == Causality::Input {
            None
        } else {
            v.initial
        },
        can_handle_multiple_set_per_time_instant: v.can_handle_multiple_set_per_time_instant,
        ty,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::builder::{ModelInfo, VarDef, VarType};
    use model_description::TypeKind;

    static VARS: &[VarDef] = &[
        VarDef::parameter("k", 0, VarType::real(None, Some(2.0))),
        VarDef::input("u", 1, VarType::real(None, Some(0.5))),
        VarDef::output("y", 2, VarType::real(None, None)).depends_on(&[1]),
        VarDef::parameter("n", 3, VarType::integer(Some(3))),
        VarDef::parameter("on", 4, VarType::boolean(Some(true))),
        VarDef::parameter("file", 5, VarType::string(Some("a#b"))),
    ];

    fn pair() -> (FmiModelDescription, FmiModelDescription) {
        let info = ModelInfo::new("M", "M");
        let fmi2 = model_description::build(&info, VARS).unwrap();
        let md3 = fmi3::build(&info, VARS).unwrap();
        (fmi2, fmi2_view(&md3).unwrap().0)
    }

    #[test]
    fn the_view_has_the_variables_of_the_fmi2_description_and_time() {
        let (fmi2, view) = pair();
        assert_eq!(view.fmi_version, "3.0");
        assert_eq!(view.guid, fmi2.guid, "instantiationToken = the GUID");
        let vars = view.variables();
        assert_eq!(vars[0].name, "time");
        assert_eq!(vars[0].value_reference, fmi3::TIME_VALUE_REFERENCE);
        assert_eq!(vars[0].effective_causality(), Causality::Independent);
        assert_eq!(vars.len(), fmi2.variables().len() + 1);
        for (a, b) in fmi2.variables().iter().zip(&vars[1..]) {
            assert_eq!(a.name, b.name);
            assert_eq!(a.value_reference, b.value_reference);
            assert_eq!(a.type_kind(), b.type_kind());
            assert_eq!(a.effective_causality(), b.effective_causality());
            assert_eq!(a.effective_variability(), b.effective_variability());
            assert_eq!(a.effective_initial(), b.effective_initial(), "{}", a.name);
            assert_eq!(a.ty, b.ty, "{}", a.name);
        }
        assert_eq!(vars[6].type_kind(), TypeKind::String);
        let (cs2, cs3) = (
            fmi2.co_simulation.as_ref().unwrap(),
            view.co_simulation.as_ref().unwrap(),
        );
        assert_eq!(cs2.model_identifier, cs3.model_identifier);
        assert_eq!(cs2.can_get_and_set_fmu_state, cs3.can_get_and_set_fmu_state);
    }

    #[test]
    fn outputs_keep_their_dependencies_without_the_parameters() {
        let (fmi2, view) = pair();
        // y depends on u: index 2 of 3 in FMI 2.0, 3 of 4 in the view (after `time`); the
        // FMI 3.0 list adds the four parameters, which the view drops again.
        let y2 = &fmi2.model_structure.outputs.unknowns[0];
        let y3 = &view.model_structure.outputs.unknowns[0];
        assert_eq!((y2.index, y3.index), (3, 4));
        assert_eq!(y2.dependencies, Some(vec![2]));
        assert_eq!(y3.dependencies, Some(vec![3]));
    }

    #[test]
    fn arrays_other_types_and_structural_parameters_are_refused_by_name() {
        let info = ModelInfo::new("M", "M");
        let base = fmi3::build(&info, VARS).unwrap();
        let mut arr = base.clone();
        arr.model_variables.variables[2].dimensions = vec![fmi3::Dimension::fixed(3); 2];
        let mut f32v = base.clone();
        f32v.model_variables.variables[2].ty =
            fmi3::VariableType::Float32(fmi3::FloatVariable::default());
        let mut sp = base.clone();
        sp.model_variables.variables[1].causality = Some(fmi3::Causality::StructuralParameter);
        for (md, name, what) in [
            (arr, "u", "1-D arrays only"),
            (f32v, "u", "Float32"),
            (sp, "k", "structural"),
        ] {
            match fmi2_view(&md) {
                Err(ImportError::UnsupportedVariable { name: n, reason }) => {
                    assert_eq!(n, name);
                    assert!(reason.contains(what), "{reason}");
                }
                other => panic!("{what}: {other:?}"),
            }
        }
    }

    #[test]
    fn array_elements_are_scalars_of_the_view() {
        use model_description::builder::Template;
        const fn t(name: &'static str, first_vr: u32, copy: usize) -> Template {
            Template {
                name,
                description: "x",
                first_vr,
                copy,
            }
        }
        static COPIES: &[VarDef] = &[
            VarDef::input("u_1", 11, VarType::real(None, Some(1.5))).copy_of(t("u", 11, 1)),
            VarDef::output("y_1", 12, VarType::real(None, None))
                .depends_on(&[11])
                .copy_of(t("y", 12, 1)),
            VarDef::input("u_2", 21, VarType::real(None, Some(-3.0))).copy_of(t("u", 11, 2)),
            VarDef::output("y_2", 22, VarType::real(None, None))
                .depends_on(&[21])
                .copy_of(t("y", 12, 2)),
        ];
        let md3 = fmi3::build_arrays(&ModelInfo::new("M", "M"), COPIES).unwrap();
        let (view, el) = fmi2_view(&md3).unwrap();
        let vars: Vec<_> = view
            .variables()
            .iter()
            .map(|v| {
                let start = match &v.ty {
                    VariableType::Real(r) => r.start,
                    _ => None,
                };
                (v.name.as_str(), v.value_reference, start)
            })
            .collect();
        assert_eq!(
            vars,
            [
                ("time", fmi3::TIME_VALUE_REFERENCE, None),
                ("u[1]", 11, Some(1.5)),
                ("u[2]", ELEMENT_VR_BASE, Some(-3.0)),
                ("y[1]", 12, None),
                ("y[2]", ELEMENT_VR_BASE + 1, None),
            ]
        );
        assert_eq!(el.of[&ELEMENT_VR_BASE], (11, 1));
        assert_eq!(el.of[&12], (12, 0));
        assert_eq!(el.len[&11], 2);
        // each element an output, depending on the whole array u (dependencies are on arrays)
        let outs = &view.model_structure.outputs.unknowns;
        assert_eq!(outs.len(), 2);
        assert_eq!((outs[0].index, outs[1].index), (4, 5));
        assert_eq!(outs[1].dependencies, Some(vec![2, 3]));
    }
}
