//! From the FMI 2.0 table and description to FMI 3.0.

use super::*;
use crate::builder::{units, Capabilities, LogCategoryDef, VarType};
use crate::fmi3::{to_xml, DependencyKind, Initial, ProblemKind, TypeKind};
use crate::model::{DefaultExperiment, RealVariable, ScalarVariable, VariableNamingConvention};

static VARS: &[VarDef] = &[
    VarDef::parameter("mode", 0, VarType::integer(Some(1))),
    VarDef::parameter(
        "k",
        1,
        VarType::Real {
            unit: Some("A/V"),
            start: Some(0.25),
            min: Some(0.0),
            max: Some(f64::INFINITY),
            nominal: Some(1.0),
        },
    )
    .describe("a gain"),
    VarDef::tunable_parameter("file", 2, VarType::string(Some("t.json"))),
    VarDef::input("v", 10, VarType::real(Some("V"), Some(0.0))),
    VarDef::input("on", 11, VarType::boolean(Some(false))),
    VarDef::output("i", 21, VarType::real(Some("A"), None)).depends_on(&[11, 10]),
    VarDef::output("flags", 20, VarType::integer(None)).depends_on(&[]),
    VarDef::calculated_parameter("r", 30, VarType::real(Some("Ohm"), None)).init_depends_on(&[1]),
];

fn info() -> ModelInfo {
    static LOG: &[LogCategoryDef] = &[LogCategoryDef {
        name: "logStatusError",
        description: "errors",
    }];
    ModelInfo {
        description: Some("a test model"),
        author: Some("tests"),
        version: Some("1.2"),
        generation_tool: Some("cascade-fmu tests"),
        units: units::ALL,
        log_categories: LOG,
        capabilities: Capabilities {
            can_handle_variable_communication_step_size: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            can_interpolate_inputs: true,
            can_run_asynchronuously: true,
            can_not_use_memory_management_functions: true,
            max_output_derivative_order: 1,
            ..Capabilities::NONE
        },
        default_experiment: Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(3.0),
            tolerance: None,
            step_size: Some(1e-4),
        }),
        ..ModelInfo::new("Test", "Test")
    }
}

#[test]
fn the_token_is_the_fmi2_guid() {
    let md2 = crate::build(&info(), VARS).unwrap();
    let md3 = build(&info(), VARS).unwrap();
    assert_eq!(md3.instantiation_token, md2.guid);
    assert_eq!(md3.instantiation_token.len(), 38);
    // another interface, another token; the same interface written twice, the same bytes
    let mut other = VARS.to_vec();
    other[1] = other[1].describe("another gain");
    assert_ne!(
        build(&info(), &other).unwrap().instantiation_token,
        md3.instantiation_token
    );
    assert_eq!(
        to_xml(&build(&info(), VARS).unwrap()).unwrap(),
        to_xml(&md3).unwrap()
    );
    // what the FMI 2.0 GUID does not cover does not change the token either
    let mut i = info();
    i.description = Some("another text");
    i.default_experiment = None;
    assert_eq!(
        build(&i, VARS).unwrap().instantiation_token,
        md3.instantiation_token
    );
}

#[test]
fn time_is_added_first_at_its_reserved_value_reference() {
    let md = build(&info(), VARS).unwrap();
    let t = &md.variables()[0];
    assert_eq!(t.name, TIME_NAME);
    assert_eq!(t.value_reference, TIME_VALUE_REFERENCE);
    assert_eq!(TIME_VALUE_REFERENCE, i32::MAX as u32);
    assert_eq!(t.effective_causality(), Causality::Independent);
    assert_eq!(t.effective_variability(), Variability::Continuous);
    assert_eq!(t.type_kind(), TypeKind::Float64);
    assert_eq!(t.ty.start_len(), 0);
    assert_eq!(md.independent().map(|v| v.name.as_str()), Some(TIME_NAME));
    // the table's variables follow in table order, with their value references
    let rows: Vec<(&str, u32)> = md.variables()[1..]
        .iter()
        .map(|v| (v.name.as_str(), v.value_reference))
        .collect();
    let table: Vec<(&str, u32)> = VARS.iter().map(|v| (v.name, v.vr)).collect();
    assert_eq!(rows, table);
}

#[test]
fn a_table_that_uses_the_reserved_value_reference_or_name_is_refused() {
    let mut vars = VARS.to_vec();
    vars[2].vr = TIME_VALUE_REFERENCE;
    // the FMI 2.0 side is fine with it; FMI 3.0's time needs it
    crate::build(&info(), &vars).unwrap();
    match build(&info(), &vars) {
        Err(Error::Convert(m)) => {
            assert!(m.contains("\"file\"") && m.contains("2147483647"), "{m}")
        }
        other => panic!("{other:?}"),
    }
    let mut vars = VARS.to_vec();
    vars[2].name = "time";
    match build(&info(), &vars) {
        Err(Error::Convert(m)) => assert!(m.contains("\"time\""), "{m}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn types_attributes_and_units_are_mapped() {
    let md = build(&info(), VARS).unwrap();
    let get = |name: &str| md.variable_named(name).unwrap();
    let VariableType::Float64(k) = &get("k").ty else {
        panic!()
    };
    assert_eq!(
        (
            k.unit.as_deref(),
            k.start.as_slice(),
            k.min,
            k.max,
            k.nominal
        ),
        (
            Some("A/V"),
            &[0.25][..],
            Some(0.0),
            Some(f64::INFINITY),
            Some(1.0)
        )
    );
    assert_eq!(get("k").description.as_deref(), Some("a gain"));
    assert_eq!(get("k").effective_initial(), Some(Initial::Exact));
    assert!(matches!(&get("mode").ty, VariableType::Int32(x) if x.start == [1]));
    assert!(matches!(&get("on").ty, VariableType::Boolean(x) if x.start == [false]));
    assert!(matches!(&get("file").ty, VariableType::String(x) if x.start == ["t.json"]));
    assert_eq!(get("file").effective_variability(), Variability::Tunable);
    assert_eq!(get("flags").type_kind(), TypeKind::Int32);
    assert_eq!(get("flags").effective_variability(), Variability::Discrete);
    // every variable states its variability (FMI 3.0's defaults differ from FMI 2.0's)
    assert!(md.variables().iter().all(|v| v.variability.is_some()));
    // inputs: no initial attribute (exact in FMI 3.0)
    assert_eq!(get("v").initial, None);
    assert_eq!(get("v").effective_initial(), Some(Initial::Exact));
    // the units the table uses, with their display units
    let names: Vec<&str> = md
        .unit_definitions
        .units
        .iter()
        .map(|u| u.name.as_str())
        .collect();
    assert_eq!(names, ["V", "A", "Ohm", "A/V"]);
    let v = md.unit_definitions.get("V").unwrap();
    assert_eq!(v.display_units[0].name, "kV");
    assert!(!v.display_units[0].inverse);
    assert_eq!(v.base_unit.unwrap().kg, 1);
    // header, log categories, default experiment
    assert_eq!(md.description.as_deref(), Some("a test model"));
    assert_eq!(
        md.variable_naming_convention,
        Some(VariableNamingConvention::Flat)
    );
    assert_eq!(md.log_categories.categories[0].name, "logStatusError");
    assert_eq!(md.default_experiment.unwrap().step_size, Some(1e-4));
}

#[test]
fn capability_flags_are_renamed_and_the_fmi2_only_ones_dropped() {
    let md = build(&info(), VARS).unwrap();
    assert!(md.model_exchange.is_none());
    let cs = md.co_simulation.unwrap();
    let expected = CoSimulation {
        can_handle_variable_communication_step_size: true,
        can_get_and_set_fmu_state: true,
        can_serialize_fmu_state: true,
        max_output_derivative_order: 1,
        ..CoSimulation::new("Test")
    };
    assert_eq!(cs, expected);
}

#[test]
fn dependencies_become_value_references() {
    let md = build(&info(), VARS).unwrap();
    let ms = &md.model_structure;
    let outputs: Vec<(u32, Option<Vec<u32>>)> = ms
        .outputs
        .iter()
        .map(|u| (u.value_reference, u.dependencies.clone()))
        .collect();
    // i depends on v and on (ascending by value reference), and in FMI 3.0, where parameters
    // are Knowns of outputs too, on every parameter (mode, k, file; not the calculated r)
    assert_eq!(
        outputs,
        [(21, Some(vec![0, 1, 2, 10, 11])), (20, Some(vec![0, 1, 2]))]
    );
    let init: Vec<(u32, Option<Vec<u32>>)> = ms
        .initial_unknowns
        .iter()
        .map(|u| (u.value_reference, u.dependencies.clone()))
        .collect();
    assert_eq!(init, [(21, None), (20, None), (30, Some(vec![1]))]);
    assert!(ms.continuous_state_derivatives.is_empty() && ms.event_indicators.is_empty());
}

/// An FMI 2.0 description with an independent variable, a state and its derivative, and a
/// dependenciesKind (as a third-party FMI 2.0 file has them), by hand.
fn with_states() -> FmiModelDescription {
    use crate::model::{Causality as C2, Unknown as U2, Variability as V2};
    let real = |start: Option<f64>, derivative: Option<u32>| {
        crate::model::VariableType::Real(RealVariable {
            start,
            derivative,
            ..RealVariable::default()
        })
    };
    let sv = |name: &str, vr: u32, c: C2, v: V2, ty| ScalarVariable {
        causality: Some(c),
        variability: Some(v),
        ..ScalarVariable::new(name, vr, ty)
    };
    let mut md = FmiModelDescription::new("States", "States");
    md.model_variables.variables = vec![
        sv("x", 7, C2::Output, V2::Continuous, real(Some(1.0), None)),
        sv("t", 3, C2::Independent, V2::Continuous, real(None, None)),
        sv("der(x)", 5, C2::Local, V2::Continuous, real(None, Some(1))),
        sv("u", 9, C2::Input, V2::Continuous, real(Some(0.0), None)),
        sv("p", 8, C2::Parameter, V2::Fixed, real(Some(2.0), None)),
    ];
    md.model_variables.variables[0].initial = Some(fmi2::Initial::Exact);
    md.model_structure.outputs = vec![U2 {
        index: 1,
        dependencies: Some(vec![2]),
        dependencies_kind: Some(vec![DependencyKind::Constant]),
    }]
    .into();
    md.model_structure.derivatives = vec![U2 {
        index: 3,
        dependencies: Some(vec![1, 2, 4]),
        dependencies_kind: Some(vec![
            DependencyKind::Constant,
            DependencyKind::Dependent,
            DependencyKind::Fixed,
        ]),
    }]
    .into();
    md.model_structure.initial_unknowns = vec![U2::with_dependencies(3, vec![1, 4])].into();
    let md = crate::finalize(md);
    crate::validate(&md).unwrap();
    md
}

#[test]
fn an_fmi2_independent_variable_is_kept_and_derivatives_map_to_value_references() {
    let md = from_fmi2(&with_states()).unwrap();
    assert!(md.variable_named(TIME_NAME).is_none(), "no time added");
    assert_eq!(md.independent().unwrap().name, "t");
    assert_eq!(md.variables().len(), 5);
    assert_eq!(
        md.variable_named("der(x)").unwrap().ty.derivative(),
        Some(7)
    );
    let ms = &md.model_structure;
    assert_eq!(ms.outputs[0].value_reference, 7);
    // t, and the parameter p (a Known of outputs in FMI 3.0 only), with no structure known
    assert_eq!(ms.outputs[0].dependencies, Some(vec![3, 8]));
    assert_eq!(
        ms.outputs[0].dependencies_kind,
        Some(vec![DependencyKind::Constant, DependencyKind::Dependent])
    );
    let d = &ms.continuous_state_derivatives[0];
    assert_eq!(d.value_reference, 5);
    // indices 1, 2, 4 (constant, dependent, fixed) are value references 7, 3, 9: sorted,
    // with their kinds along, and p (8, dependent) among them
    assert_eq!(d.dependencies, Some(vec![3, 7, 8, 9]));
    assert_eq!(
        d.dependencies_kind,
        Some(vec![
            DependencyKind::Dependent,
            DependencyKind::Constant,
            DependencyKind::Dependent,
            DependencyKind::Fixed
        ])
    );
    assert_eq!(ms.initial_unknowns[0].dependencies, Some(vec![7, 9]));
}

#[test]
fn fmi2_descriptions_without_an_fmi3_form_are_refused() {
    // value references FMI 2.0 allows to repeat across base types
    let mut vars = VARS.to_vec();
    vars[4].vr = 10; // Boolean "on" at the Real input's value reference
    vars[5].depends_on = Some(&[10]);
    crate::build(&info(), &vars).unwrap_err(); // ambiguous for the FMI 2.0 builder too
    let mut md2 = crate::build(&info(), VARS).unwrap();
    md2.model_variables.variables[4].value_reference = 10;
    md2.model_structure.outputs.unknowns[0].dependencies = Some(vec![4]);
    let md2 = crate::finalize(md2);
    crate::validate(&md2).unwrap();
    match from_fmi2(&md2) {
        Err(Error::Invalid(p)) => {
            assert!(
                p.iter()
                    .any(|p| p.kind == ProblemKind::DuplicateValueReference),
                "{p:#?}"
            )
        }
        other => panic!("{other:?}"),
    }
    // type definitions and enumerations are not carried over
    let md2 = crate::from_xml(
        r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g">
  <CoSimulation modelIdentifier="m"/>
  <TypeDefinitions><SimpleType name="E"><Enumeration><Item name="a" value="1"/></Enumeration></SimpleType></TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="e" valueReference="0" causality="parameter" variability="fixed"><Enumeration declaredType="E" start="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#,
    )
    .unwrap();
    assert!(matches!(from_fmi2(&md2), Err(Error::Convert(m)) if m.contains("TypeDefinitions")));
    let mut md2 = md2;
    md2.type_definitions.types.clear();
    assert!(matches!(from_fmi2(&md2), Err(Error::Convert(m)) if m.contains("declaredType")));
    // no <CoSimulation>
    let mut md2 = crate::build(&info(), VARS).unwrap();
    md2.co_simulation = None;
    assert!(matches!(from_fmi2(&md2), Err(Error::Convert(m)) if m.contains("CoSimulation")));
}

#[test]
fn a_table_fmi2_refuses_is_refused_with_the_fmi2_reason() {
    let mut vars = VARS.to_vec();
    vars[5].depends_on = Some(&[99]);
    match build(&info(), &vars) {
        Err(Error::Fmi2(crate::Error::Table(m))) => assert!(m.contains("vr 99"), "{m}"),
        other => panic!("{other:?}"),
    }
}
