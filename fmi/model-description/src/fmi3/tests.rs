//! The FMI 3.0 writer and reader.

use super::*;
use crate::model::DefaultExperiment;

fn float64(start: &[f64]) -> VariableType {
    VariableType::Float64(FloatVariable {
        start: start.to_vec(),
        ..FloatVariable::default()
    })
}

fn var(name: &str, vr: u32, c: Causality, v: Variability, ty: VariableType) -> Variable {
    Variable {
        causality: Some(c),
        variability: Some(v),
        ..Variable::new(name, vr, ty)
    }
}

fn deps(vr: u32, d: &[u32]) -> Unknown {
    Unknown::with_dependencies(vr, d.to_vec())
}

/// Every element and attribute this model has, arrays and all twelve variable types among
/// them (in the spirit of the Reference FMUs' StateSpace and Feedthrough).
pub(crate) fn sample() -> ModelDescription {
    use Causality as C;
    use Variability as V;
    let mut md = ModelDescription::new("Sample", "Sample");
    md.instantiation_token = "{00000000-0000-8000-8000-000000000000}".into();
    md.description = Some("every element of the model: \"quotes\" & <angles>".into());
    md.author = Some("tests".into());
    md.version = Some("1.0".into());
    md.copyright = Some("(c) nobody".into());
    md.license = Some("MIT".into());
    md.generation_tool = Some("hand".into());
    md.generation_date_and_time = Some("2024-01-01T00:00:00Z".into());
    md.variable_naming_convention = Some(VariableNamingConvention::Structured);
    md.model_exchange = Some(ModelExchange {
        can_get_and_set_fmu_state: true,
        can_serialize_fmu_state: true,
        needs_completed_integrator_step: true,
        ..ModelExchange::new("Sample")
    });
    md.co_simulation = Some(CoSimulation {
        can_get_and_set_fmu_state: true,
        can_serialize_fmu_state: true,
        can_handle_variable_communication_step_size: true,
        fixed_internal_step_size: Some(1e-3),
        max_output_derivative_order: 1,
        recommended_intermediate_input_smoothness: 2,
        provides_intermediate_update: true,
        can_return_early_after_intermediate_update: true,
        has_event_mode: true,
        ..CoSimulation::new("Sample")
    });
    md.unit_definitions.units = vec![
        Unit {
            name: "m".into(),
            base_unit: Some(BaseUnit {
                m: 1,
                ..BaseUnit::ONE
            }),
            display_units: vec![DisplayUnit {
                name: "ft".into(),
                factor: 3.280839895,
                offset: 0.0,
                inverse: false,
            }],
        },
        Unit {
            name: "s".into(),
            base_unit: Some(BaseUnit {
                s: 1,
                ..BaseUnit::ONE
            }),
            display_units: vec![DisplayUnit {
                name: "Hz".into(),
                factor: 1.0,
                offset: 0.0,
                inverse: true,
            }],
        },
    ];
    md.log_categories.categories = vec![
        Category {
            name: "logEvents".into(),
            description: Some("Log events".into()),
        },
        Category {
            name: "logStatusError".into(),
            description: None,
        },
    ];
    md.default_experiment = Some(DefaultExperiment {
        start_time: Some(0.0),
        stop_time: Some(10.0),
        tolerance: Some(1e-6),
        step_size: Some(0.01),
    });
    let mut time = var("time", 0, C::Independent, V::Continuous, float64(&[]));
    if let VariableType::Float64(x) = &mut time.ty {
        x.unit = Some("s".into());
        x.display_unit = Some("Hz".into());
    }
    let n = Variable {
        description: Some("number of states".into()),
        ..var(
            "n",
            1,
            C::StructuralParameter,
            V::Tunable,
            VariableType::UInt64(IntVariable {
                min: Some(1),
                max: Some(10),
                start: vec![3],
                ..IntVariable::default()
            }),
        )
    };
    let x = Variable {
        initial: Some(Initial::Exact),
        dimensions: vec![Dimension::sized_by(1)],
        ty: VariableType::Float64(FloatVariable {
            quantity: Some("Length".into()),
            unit: Some("m".into()),
            display_unit: Some("ft".into()),
            relative_quantity: Some(false),
            unbounded: Some(true),
            min: Some(f64::NEG_INFINITY),
            max: Some(1e300),
            nominal: Some(0.5),
            start: vec![1.0, -2.5, 5e-324],
            derivative: None,
            reinit: Some(true),
        }),
        ..var("x", 2, C::Local, V::Continuous, float64(&[]))
    };
    let der_x = Variable {
        dimensions: vec![Dimension::sized_by(1)],
        ty: VariableType::Float64(FloatVariable {
            derivative: Some(2),
            ..FloatVariable::default()
        }),
        ..var("der(x)", 3, C::Local, V::Continuous, float64(&[]))
    };
    let k = var(
        "k",
        4,
        C::Parameter,
        V::Tunable,
        VariableType::Float32(FloatVariable {
            min: Some(0.0),
            max: Some(1.0),
            nominal: Some(0.5),
            start: vec![0.1],
            ..FloatVariable::default()
        }),
    );
    let u = Variable {
        can_handle_multiple_set_per_time_instant: Some(false),
        intermediate_update: Some(true),
        ..var("u", 5, C::Input, V::Continuous, float64(&[0.0]))
    };
    let m = Variable {
        dimensions: vec![Dimension::fixed(2), Dimension::fixed(2)],
        ..var(
            "m",
            6,
            C::Parameter,
            V::Fixed,
            float64(&[1.0, 0.0, 0.0, 1.0]),
        )
    };
    let y = Variable {
        dimensions: vec![Dimension::sized_by(1)],
        initial: Some(Initial::Calculated),
        ..var("y", 7, C::Output, V::Continuous, float64(&[]))
    };
    let variables = vec![
        time,
        n,
        x,
        der_x,
        k,
        u,
        m,
        y,
        var(
            "count",
            8,
            C::Output,
            V::Discrete,
            VariableType::Int8(IntVariable {
                min: Some(-5),
                max: Some(5),
                ..IntVariable::default()
            }),
        ),
        var(
            "u8",
            9,
            C::Parameter,
            V::Fixed,
            VariableType::UInt8(IntVariable {
                start: vec![255],
                ..IntVariable::default()
            }),
        ),
        var(
            "i16",
            10,
            C::Parameter,
            V::Fixed,
            VariableType::Int16(IntVariable {
                start: vec![-3],
                ..IntVariable::default()
            }),
        ),
        var(
            "u16",
            11,
            C::Parameter,
            V::Fixed,
            VariableType::UInt16(IntVariable {
                start: vec![65535],
                ..IntVariable::default()
            }),
        ),
        var(
            "i32",
            12,
            C::Parameter,
            V::Fixed,
            VariableType::Int32(IntVariable {
                quantity: Some("Count".into()),
                start: vec![-1],
                ..IntVariable::default()
            }),
        ),
        var(
            "u32",
            13,
            C::Parameter,
            V::Fixed,
            VariableType::UInt32(IntVariable {
                start: vec![7],
                ..IntVariable::default()
            }),
        ),
        var(
            "i64",
            14,
            C::Parameter,
            V::Fixed,
            VariableType::Int64(IntVariable {
                start: vec![i64::MIN],
                ..IntVariable::default()
            }),
        ),
        var(
            "big",
            15,
            C::Output,
            V::Constant,
            VariableType::UInt64(IntVariable {
                start: vec![u64::MAX],
                ..IntVariable::default()
            }),
        ),
        var(
            "flag",
            16,
            C::Input,
            V::Discrete,
            VariableType::Boolean(BooleanVariable { start: vec![true] }),
        ),
        Variable {
            dimensions: vec![Dimension::fixed(2)],
            ..var(
                "flags",
                17,
                C::Parameter,
                V::Fixed,
                VariableType::Boolean(BooleanVariable {
                    start: vec![true, false],
                }),
            )
        },
        var(
            "label",
            18,
            C::Parameter,
            V::Fixed,
            VariableType::String(StringVariable {
                start: vec!["a & <b> \"c\"".into()],
            }),
        ),
        Variable {
            dimensions: vec![Dimension::fixed(2)],
            ..var(
                "names",
                19,
                C::Parameter,
                V::Fixed,
                VariableType::String(StringVariable {
                    start: vec!["x".into(), String::new()],
                }),
            )
        },
        var("limit", 20, C::CalculatedParameter, V::Fixed, float64(&[])),
        var("z", 21, C::Local, V::Continuous, float64(&[])),
    ];
    md.model_variables.variables = variables;
    md.model_structure = ModelStructure {
        outputs: vec![
            Unknown {
                dependencies_kind: Some(vec![
                    DependencyKind::Dependent,
                    DependencyKind::Constant,
                    DependencyKind::Tunable,
                    DependencyKind::Dependent,
                ]),
                ..deps(7, &[0, 2, 4, 5])
            },
            deps(8, &[]),
            Unknown::new(15),
        ],
        continuous_state_derivatives: vec![deps(3, &[2, 5])],
        initial_unknowns: vec![
            deps(3, &[2]),
            Unknown {
                dependencies_kind: Some(vec![DependencyKind::Constant, DependencyKind::Dependent]),
                ..deps(7, &[2, 5])
            },
            deps(8, &[]),
            deps(20, &[4]),
        ],
        event_indicators: vec![deps(21, &[2])],
    };
    md
}

#[test]
fn sample_is_valid() {
    validate(&sample()).unwrap();
}

#[test]
fn write_read_round_trip() {
    let md = sample();
    let xml = to_xml(&md).unwrap();
    let back = from_xml(&xml).unwrap();
    assert_eq!(back, md);
    assert_eq!(to_xml(&back).unwrap(), xml, "the bytes too");
}

#[test]
fn output_format_is_deterministic_and_pretty() {
    let a = to_xml(&sample()).unwrap();
    let b = to_xml(&sample()).unwrap();
    assert_eq!(a, b);
    assert!(a.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription "));
    assert!(a.ends_with("</fmiModelDescription>\n"));
    for needle in [
        r#"fmiVersion="3.0" modelName="Sample" instantiationToken="{00000000-0000-8000-8000-000000000000}""#,
        "\n  <ModelExchange modelIdentifier=\"Sample\" needsExecutionTool=\"false\"",
        r#"fixedInternalStepSize="0.001" maxOutputDerivativeOrder="1""#,
        r#"<DisplayUnit name="Hz" inverse="true"/>"#,
        "\n    <UInt64 name=\"n\" valueReference=\"1\" description=\"number of states\" \
         causality=\"structuralParameter\" variability=\"tunable\" min=\"1\" max=\"10\" \
         start=\"3\"/>",
        r#"min="-INF" max="1e300" nominal="0.5" start="1 -2.5 5e-324" reinit="true">"#,
        "\n      <Dimension valueReference=\"1\"/>\n    </Float64>",
        r#"<Float32 name="k" valueReference="4" causality="parameter" variability="tunable" min="0" max="1" nominal="0.5" start="0.1"/>"#,
        "<Dimension start=\"2\"/>\n      <Dimension start=\"2\"/>",
        r#"start="-9223372036854775808""#,
        r#"start="18446744073709551615""#,
        r#"<Boolean name="flags" valueReference="17" causality="parameter" variability="fixed" start="true false">"#,
        "\n      <Start value=\"a &amp; &lt;b&gt; &quot;c&quot;\"/>",
        "<Dimension start=\"2\"/>\n      <Start value=\"x\"/>\n      <Start value=\"\"/>\n    </String>",
        r#"<Output valueReference="7" dependencies="0 2 4 5" dependenciesKind="dependent constant tunable dependent"/>"#,
        r#"<Output valueReference="8" dependencies=""/>"#,
        r#"<Output valueReference="15"/>"#,
        r#"<ContinuousStateDerivative valueReference="3" dependencies="2 5"/>"#,
        r#"<EventIndicator valueReference="21" dependencies="2"/>"#,
    ] {
        assert!(a.contains(needle), "missing {needle:?} in\n{a}");
    }
}

#[test]
fn floats_survive_bit_for_bit() {
    let mut md = sample();
    let values = [
        0.1,
        1.0 / 3.0,
        -0.0,
        f64::MAX,
        f64::MIN_POSITIVE,
        5e-324,
        1e16,
        123.456,
    ];
    if let VariableType::Float64(x) = &mut md.model_variables.variables[6].ty {
        x.start = values.to_vec();
    }
    md.model_variables.variables[6].dimensions = vec![Dimension::fixed(8)];
    let back = from_xml(&to_xml(&md).unwrap()).unwrap();
    let VariableType::Float64(x) = &back.model_variables.variables[6].ty else {
        panic!()
    };
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&x.start), bits(&values));
    // Float32 is written as xs:float: the shortest form of the f32, not of its f64 value
    let xml = to_xml(&sample()).unwrap();
    assert!(xml.contains(r#"start="0.1""#) && !xml.contains("0.10000000149011612"));
}

#[test]
fn dependencies_none_and_empty_are_distinct() {
    let back = from_xml(&to_xml(&sample()).unwrap()).unwrap();
    let outputs = &back.model_structure.outputs;
    assert_eq!(outputs[1].dependencies, Some(vec![]));
    assert_eq!(outputs[2].dependencies, None);
}

#[test]
fn to_xml_refuses_an_invalid_description() {
    let mut md = sample();
    md.model_variables.variables.remove(0); // no independent variable
    match to_xml(&md) {
        Err(Error::Invalid(p)) => assert!(p.iter().any(|p| p.kind == ProblemKind::Independent)),
        other => panic!("{other:?}"),
    }
}

/// A description as another tool may write it: attributes in another order, defaults left
/// out, comments, annotations, aliases, type definitions, a scheduled-execution element and a
/// vendor attribute, all of which the reader ignores.
const THIRD_PARTY: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="BouncingBall" description="a ball"
  generationTool="hand" instantiationToken="{1AE5E10D-9521-4DE3-80B9-D0EAAA7D5AF1}"
  xmlns:v="urn:vendor" v:extra="ignored">
  <!-- a comment -->
  <ModelExchange modelIdentifier="BouncingBall" canGetAndSetFMUState="true"/>
  <CoSimulation modelIdentifier="BouncingBall" canHandleVariableCommunicationStepSize="1"
    fixedInternalStepSize="1e-3" hasEventMode="true"><Annotations><Annotation type="x"/></Annotations></CoSimulation>
  <ScheduledExecution modelIdentifier="BouncingBall"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="ft" factor="3.280839895"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions><Float64Type name="Position" unit="m"/></TypeDefinitions>
  <LogCategories><Category name="logEvents" description="Log events"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="1e-2"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="h" valueReference="1" causality="output" initial="exact" start="1" unit="m" description="Position">
      <Alias name="h_ft" displayUnit="ft"/>
    </Float64>
    <Float64 name="der(h)" valueReference="2" derivative="1"/>
    <!-- between variables -->
    <Float64 name="v" valueReference="3" causality="output" initial="exact" start="0"/>
    <Float64 name="der(v)" valueReference="4" derivative="3"/>
    <Float64 name="g" valueReference="5" causality="parameter" start="-9.81"><Annotations/></Float64>
    <Float64 name="e" valueReference="6" causality="parameter" variability="tunable" start="0.7" min="0.5" max="1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="3"/>
    <ContinuousStateDerivative valueReference="2"/>
    <ContinuousStateDerivative valueReference="4"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="4"/>
    <EventIndicator valueReference="1"/>
  </ModelStructure>
</fmiModelDescription>
"#;

#[test]
fn reads_a_third_party_description() {
    let md = from_xml(THIRD_PARTY).unwrap();
    validate(&md).unwrap();
    assert_eq!(
        md.instantiation_token,
        "{1AE5E10D-9521-4DE3-80B9-D0EAAA7D5AF1}"
    );
    let cs = md.co_simulation.as_ref().unwrap();
    assert!(cs.can_handle_variable_communication_step_size && cs.has_event_mode);
    assert_eq!(cs.fixed_internal_step_size, Some(1e-3));
    assert!(
        md.model_exchange
            .as_ref()
            .unwrap()
            .can_get_and_set_fmu_state
    );
    assert_eq!(md.variables().len(), 7);
    let g = md.variable_named("g").unwrap();
    // FMI 3.0 defaults: a parameter is fixed, a float output or local continuous
    assert_eq!(g.effective_variability(), Variability::Fixed);
    assert_eq!(g.effective_initial(), Some(Initial::Exact));
    let der_h = md.variable(2).unwrap();
    assert_eq!(der_h.effective_causality(), Causality::Local);
    assert_eq!(der_h.effective_variability(), Variability::Continuous);
    assert_eq!(der_h.effective_initial(), Some(Initial::Calculated));
    assert_eq!(der_h.ty.derivative(), Some(1));
    assert_eq!(md.independent().unwrap().name, "time");
    assert_eq!(md.model_structure.event_indicators.len(), 1);
    // written and read again, it stays the same
    assert_eq!(from_xml(&to_xml(&md).unwrap()).unwrap(), md);
}

#[test]
fn variable_elements_not_modelled_are_refused_by_name_and_line() {
    for (element, extra) in [
        ("Enumeration", r#" declaredType="E" start="1""#),
        ("Binary", ""),
        ("Clock", r#" intervalVariability="triggered""#),
    ] {
        let xml = THIRD_PARTY.replace(
            r#"<Float64 name="der(h)" valueReference="2" derivative="1"/>"#,
            &format!(
                r#"<Float64 name="der(h)" valueReference="2" derivative="1"/>
    <{element} name="w" valueReference="9" causality="parameter"{extra}/>"#
            ),
        );
        let at = xml.lines().position(|l| l.contains("name=\"w\"")).unwrap() + 1;
        match from_xml(&xml) {
            Err(Error::Schema { line, message }) => {
                assert_eq!(line, Some(at), "{element}: {message}");
                assert!(message.contains(element), "{element}: {message}");
            }
            other => panic!("{element}: {other:?}"),
        }
    }
}

#[test]
fn bad_attribute_values_name_the_variable_and_line() {
    let cases = [
        (
            r#"<Float64 name="e" valueReference="6" causality="parameter" variability="tunable" start="0.7" min="0.5" max="1"/>"#,
            r#"<Float64 name="e" valueReference="6" causality="parameter" start="seven"/>"#,
            "\"seven\" is no xs:double",
        ),
        (
            r#"<Float64 name="e" valueReference="6" causality="parameter" variability="tunable" start="0.7" min="0.5" max="1"/>"#,
            r#"<Int8 name="e" valueReference="6" causality="parameter" start="128"/>"#,
            "\"128\" is no xs:byte",
        ),
        (
            r#"<Float64 name="e" valueReference="6" causality="parameter" variability="tunable" start="0.7" min="0.5" max="1"/>"#,
            r#"<Int32 name="e" valueReference="6" causality="parameter" start="1" unit="m"/>"#,
            "<Int32> has no attribute unit",
        ),
        (
            r#"<Float64 name="e" valueReference="6" causality="parameter" variability="tunable" start="0.7" min="0.5" max="1"/>"#,
            r#"<String name="e" valueReference="6" causality="parameter" start="x"/>"#,
            "<String> has no attribute start",
        ),
        (
            r#"<Float64 name="e" valueReference="6" causality="parameter" variability="tunable" start="0.7" min="0.5" max="1"/>"#,
            r#"<Float64 name="e" valueReference="6" causality="parameter"><Start value="1"/></Float64>"#,
            "<Start> elements are for <String> start values",
        ),
        (
            r#"<Float64 name="e" valueReference="6" causality="parameter" variability="tunable" start="0.7" min="0.5" max="1"/>"#,
            r#"<Float64 name="e" valueReference="-6" causality="parameter" start="1"/>"#,
            "e",
        ),
        (
            r#"<Float64 name="e" valueReference="6" causality="parameter" variability="tunable" start="0.7" min="0.5" max="1"/>"#,
            r#"<Float64 name="e" valueReference="6" causality="sometimes" start="1"/>"#,
            "sometimes",
        ),
        (
            r#"<Float64 name="e" valueReference="6" causality="parameter" variability="tunable" start="0.7" min="0.5" max="1"/>"#,
            r#"<Float64 name="e" valueReference="6" causality="parameter" start="1"><Dimension start="x"/></Float64>"#,
            "e",
        ),
    ];
    for (from, to, needle) in cases {
        let xml = THIRD_PARTY.replace(from, to);
        assert_ne!(xml, THIRD_PARTY);
        let at = xml.lines().position(|l| l.contains(to)).unwrap() + 1;
        match from_xml(&xml) {
            Err(Error::Schema { line, message }) => {
                assert_eq!(line, Some(at), "{to}: {message}");
                assert!(
                    message.starts_with("<ModelVariables><") && message.contains(needle),
                    "{to}: {message}"
                );
            }
            other => panic!("{to}: {other:?}"),
        }
    }
    let xml = THIRD_PARTY.replace(
        r#"<Output valueReference="3"/>"#,
        r#"<Output valueReference="3" dependencies="1 x"/>"#,
    );
    let at = xml.lines().position(|l| l.contains("1 x")).unwrap() + 1;
    match from_xml(&xml) {
        Err(Error::Schema { line, message }) => {
            assert_eq!(line, Some(at), "{message}");
            assert!(
                message.contains("<ModelStructure><Output valueReference=\"3\">"),
                "{message}"
            );
            assert!(
                message.contains("invalid value reference \"x\""),
                "{message}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn malformed_xml_and_other_versions() {
    match from_xml("<fmiModelDescription fmiVersion=\"3.0\" modelName=\"m\"\n  instantiationToken=\"t\">\n<ModelVariables>") {
        Err(Error::Xml { .. }) => {}
        other => panic!("{other:?}"),
    }
    match from_xml(&THIRD_PARTY.replace("fmiVersion=\"3.0\"", "fmiVersion=\"2.0\"")) {
        Err(Error::UnsupportedVersion(v)) => assert_eq!(v, "2.0"),
        other => panic!("{other:?}"),
    }
    match from_xml("<fmiModelDescription fmiVersion=\"3.0\" modelName=\"m\"/>") {
        Err(Error::Schema { message, .. }) => {
            assert!(message.contains("instantiationToken"), "{message}")
        }
        other => panic!("{other:?}"),
    }
    // the FMI 2.0 reader refuses an FMI 3.0 file, by its version
    assert!(matches!(
        crate::from_xml(THIRD_PARTY),
        Err(crate::Error::UnsupportedVersion(_))
    ));
    // a byte order mark is fine
    assert!(from_xml(&format!("\u{feff}{THIRD_PARTY}")).is_ok());
}

/// With `MD_EXPORT_DIR` set, writes the sample and the re-written third-party description
/// there as `fmi3-sample.xml` and `fmi3-third-party.xml` (for xmllint and fmpy, see
/// `.ci/fmi3_check.sh`); otherwise does nothing.
#[test]
fn export_for_external_check() {
    let Ok(dir) = std::env::var("MD_EXPORT_DIR") else {
        return;
    };
    std::fs::write(format!("{dir}/fmi3-sample.xml"), to_xml(&sample()).unwrap()).unwrap();
    std::fs::write(
        format!("{dir}/fmi3-third-party.xml"),
        to_xml(&from_xml(THIRD_PARTY).unwrap()).unwrap(),
    )
    .unwrap();
}

proptest::proptest! {
    #[test]
    fn any_start_values_round_trip(
        x in proptest::collection::vec(proptest::num::f64::ANY, 4),
        k in proptest::num::f32::ANY,
        i in proptest::num::i64::ANY,
        u in proptest::num::u64::ANY,
    ) {
        proptest::prop_assume!(x.iter().all(|v| !v.is_nan()) && !k.is_nan());
        let mut md = sample();
        for v in &mut md.model_variables.variables {
            match (v.name.as_str(), &mut v.ty) {
                ("m", VariableType::Float64(f)) => f.start = x.clone(),
                ("k", VariableType::Float32(f)) => {
                    f.start = vec![k];
                    f.min = None;
                    f.max = None;
                }
                ("i64", VariableType::Int64(n)) => n.start = vec![i],
                ("u8", VariableType::UInt8(n)) => n.start = vec![u as u8],
                ("big", VariableType::UInt64(n)) => n.start = vec![u],
                _ => {}
            }
        }
        let back = from_xml(&to_xml(&md).unwrap()).unwrap();
        let bits = |md: &ModelDescription| -> Vec<u64> {
            md.variables()
                .iter()
                .flat_map(|v| match &v.ty {
                    VariableType::Float64(f) => f.start.iter().map(|x| x.to_bits()).collect(),
                    VariableType::Float32(f) => f.start.iter().map(|x| u64::from(x.to_bits())).collect(),
                    _ => Vec::new(),
                })
                .collect()
        };
        proptest::prop_assert_eq!(bits(&back), bits(&md));
        proptest::prop_assert_eq!(back.model_variables.variables.len(), md.model_variables.variables.len());
        proptest::prop_assert_eq!(to_xml(&back).unwrap(), to_xml(&md).unwrap());
    }
}
