//! One accepted and one rejected example (at least) per rule of `validate`.

use super::*;
use crate::model::*;
use crate::xml::from_xml;

const BASE: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Base" guid="{00000000-0000-0000-0000-000000000000}"
    variableNamingConvention="structured">
  <CoSimulation modelIdentifier="Base"/>
  <UnitDefinitions>
    <Unit name="V"><BaseUnit kg="1" m="2" s="-3" A="-1"/><DisplayUnit name="kV" factor="0.001"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Voltage"><Real unit="V" min="-1000" max="1000"/></SimpleType>
    <SimpleType name="Mode"><Enumeration><Item name="off" value="0"/><Item name="on" value="1"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <LogCategories><Category name="logAll"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.01" tolerance="1e-6"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous"><Real declaredType="Voltage" start="0"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="2" causality="parameter" variability="fixed"><Real start="2" min="0" max="10"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="3" causality="output" variability="continuous"><Real unit="V" displayUnit="kV"/></ScalarVariable>
    <ScalarVariable name="k2" valueReference="4" causality="calculatedParameter" variability="fixed"><Real/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="0" causality="input" variability="discrete"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="1" causality="output" variability="discrete" initial="exact"><Integer start="3" min="0" max="5"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="5" causality="local" variability="continuous" initial="exact"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="6" causality="local" variability="continuous"><Real derivative="8"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="0" causality="output" variability="discrete"><Boolean/></ScalarVariable>
    <ScalarVariable name="label" valueReference="0" causality="parameter" variability="fixed"><String start="hi"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies="2 8" dependenciesKind="constant dependent"/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="10"/>
    </Outputs>
    <Derivatives>
      <Unknown index="9" dependencies="1 2 8"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="4" dependencies="2 3"/>
      <Unknown index="5" dependencies="3" dependenciesKind="constant"/>
      <Unknown index="9" dependencies="2 8"/>
      <Unknown index="10"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"#;

fn base() -> FmiModelDescription {
    from_xml(BASE).expect("BASE parses")
}

fn var<'m>(md: &'m mut FmiModelDescription, name: &str) -> &'m mut ScalarVariable {
    md.model_variables
        .variables
        .iter_mut()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

fn real<'m>(md: &'m mut FmiModelDescription, name: &str) -> &'m mut RealVariable {
    match &mut var(md, name).ty {
        VariableType::Real(r) => r,
        _ => panic!("{name} is not Real"),
    }
}

fn problems(md: &FmiModelDescription) -> Vec<Problem> {
    validate(md).err().unwrap_or_default()
}

fn count(md: &FmiModelDescription, kind: ProblemKind) -> usize {
    problems(md).iter().filter(|p| p.kind == kind).count()
}

/// Asserts a problem of `kind` whose message contains `needle`.
#[track_caller]
fn rejects(md: &FmiModelDescription, kind: ProblemKind, needle: &str) {
    let ps = problems(md);
    assert!(
        ps.iter()
            .any(|p| p.kind == kind && p.message.contains(needle)),
        "expected a {kind:?} problem mentioning {needle:?}, got {ps:#?}"
    );
}

#[track_caller]
fn accepts(md: &FmiModelDescription) {
    if let Err(ps) = validate(md) {
        panic!("expected no problem, got {ps:#?}");
    }
}

#[track_caller]
fn no(md: &FmiModelDescription, kind: ProblemKind) {
    let ps: Vec<_> = problems(md)
        .into_iter()
        .filter(|p| p.kind == kind)
        .collect();
    assert!(ps.is_empty(), "expected no {kind:?} problem, got {ps:#?}");
}

fn unknowns(list: &[(u32, Option<&[u32]>)]) -> UnknownList {
    list.iter()
        .map(|&(index, deps)| Unknown {
            index,
            dependencies: deps.map(|d| d.to_vec()),
            dependencies_kind: None,
        })
        .collect::<Vec<_>>()
        .into()
}

#[test]
fn base_is_valid() {
    accepts(&base());
}

#[test]
fn fmi_version() {
    let mut md = base();
    md.fmi_version = "3.0".into();
    rejects(&md, ProblemKind::FmiVersion, "3.0");
}

#[test]
fn header() {
    let mut md = base();
    md.model_name = " ".into();
    rejects(&md, ProblemKind::Header, "modelName");
    let mut md = base();
    md.guid.clear();
    rejects(&md, ProblemKind::Header, "guid");
}

#[test]
fn co_simulation_required() {
    let mut md = base();
    md.co_simulation = None;
    rejects(&md, ProblemKind::MissingCoSimulation, "CoSimulation");
}

#[test]
fn model_identifier_is_c_identifier() {
    for ok in ["Base", "_x", "My_Model2", "integrator"] {
        let mut md = base();
        md.co_simulation.as_mut().unwrap().model_identifier = ok.into();
        no(&md, ProblemKind::ModelIdentifier);
    }
    for bad in ["", "2abc", "my-model", "a b", "int", "static", "Modèle"] {
        let mut md = base();
        md.co_simulation.as_mut().unwrap().model_identifier = bad.into();
        rejects(&md, ProblemKind::ModelIdentifier, &format!("\"{bad}\""));
    }
}

#[test]
fn at_least_one_variable() {
    let mut md = base();
    md.model_variables.variables.clear();
    md.model_structure = ModelStructure::default();
    rejects(&md, ProblemKind::NoVariables, "ModelVariables");
}

#[test]
fn flat_names() {
    for ok in ["a b.c[1]", "der(x", "1abc", "Ünïcode", "a-b"] {
        assert!(is_flat_name(ok), "{ok:?}");
    }
    for bad in ["", "a\nb", "tab\there", "cr\r"] {
        assert!(!is_flat_name(bad), "{bad:?}");
    }
    let mut md = base();
    md.variable_naming_convention = None; // flat
    var(&mut md, "y").name = "y value [V]".into();
    accepts(&md);
    var(&mut md, "k").name = "k\nfactor".into();
    rejects(&md, ProblemKind::VariableName, "\"k\nfactor\"");
}

#[test]
fn structured_names() {
    for ok in [
        "a",
        "_x1",
        "a.b",
        "a.b[1]",
        "a[1,2].b",
        "a[10].b[2].c",
        "der(x)",
        "der(a.b[3])",
        "der(x,2)",
        "'quoted name'",
        "'a\\'b'",
        "'x+y'.z",
        "der('q x')",
    ] {
        assert!(is_structured_name(ok), "{ok:?} should be legal");
    }
    for bad in [
        "",
        "1a",
        "a..b",
        "a.",
        ".a",
        "a[]",
        "a[1",
        "a[x]",
        "a[1, 2]",
        "a b",
        "a-b",
        "der(x",
        "der()",
        "der(x,)",
        "der(x,y)",
        "der(x))",
        "'unterminated",
        "''",
        "'bad\\q'",
        "é",
    ] {
        assert!(!is_structured_name(bad), "{bad:?} should be illegal");
    }
    let mut md = base();
    var(&mut md, "y").name = "bus.v[1]".into();
    accepts(&md);
    var(&mut md, "bus.v[1]").name = "bus v".into();
    rejects(&md, ProblemKind::VariableName, "\"bus v\"");
}

#[test]
fn unique_names() {
    let mut md = base();
    var(&mut md, "k").name = "u".into();
    rejects(&md, ProblemKind::DuplicateName, "\"u\"");
}

#[test]
fn value_references_unique_per_base_type() {
    // base: Real 0..6, Integer/Enumeration 0 and 1, Boolean 0, String 0 — accepted
    no(&base(), ProblemKind::DuplicateValueReference);
    let mut md = base();
    var(&mut md, "k").value_reference = 1;
    rejects(&md, ProblemKind::DuplicateValueReference, "\"u\"");
    // Enumeration shares the Integer space
    let mut md = base();
    var(&mut md, "mode").value_reference = 1;
    rejects(&md, ProblemKind::DuplicateValueReference, "\"mode\"");
}

/// A description with the single Real variable `v`.
fn single(c: Option<Causality>, v: Option<Variability>, start: Option<f64>) -> FmiModelDescription {
    let mut md = FmiModelDescription::new("One", "One");
    md.guid = "{x}".into();
    let mut sv = ScalarVariable::new(
        "v",
        0,
        VariableType::Real(RealVariable {
            start,
            ..Default::default()
        }),
    );
    sv.causality = c;
    sv.variability = v;
    md.model_variables.variables.push(sv);
    md
}

#[test]
fn causality_variability_table() {
    use Causality as C;
    use Variability as V;
    let legal = [
        (C::Parameter, V::Fixed),
        (C::Parameter, V::Tunable),
        (C::CalculatedParameter, V::Fixed),
        (C::CalculatedParameter, V::Tunable),
        (C::Input, V::Discrete),
        (C::Input, V::Continuous),
        (C::Output, V::Constant),
        (C::Output, V::Discrete),
        (C::Output, V::Continuous),
        (C::Local, V::Constant),
        (C::Local, V::Fixed),
        (C::Local, V::Tunable),
        (C::Local, V::Discrete),
        (C::Local, V::Continuous),
        (C::Independent, V::Continuous),
    ];
    for c in Causality::ALL {
        for v in Variability::ALL {
            let md = single(Some(c), Some(v), None);
            let is_legal = legal.contains(&(c, v));
            assert_eq!(check_combination(c, v).is_ok(), is_legal, "{c} {v}");
            if is_legal {
                no(&md, ProblemKind::CausalityVariability);
            } else {
                rejects(
                    &md,
                    ProblemKind::CausalityVariability,
                    &format!("variable \"v\": causality=\"{c}\" with variability=\"{v}\""),
                );
            }
        }
    }
    // defaults: absent causality = local, absent variability = continuous: legal
    no(&single(None, None, None), ProblemKind::CausalityVariability);
    // absent variability with a parameter: continuous parameter, illegal
    rejects(
        &single(Some(C::Parameter), None, Some(1.0)),
        ProblemKind::CausalityVariability,
        "fixed or tunable",
    );
}

#[test]
fn continuous_only_for_real() {
    let mut md = base();
    var(&mut md, "n").variability = None;
    rejects(
        &md,
        ProblemKind::ContinuousNonReal,
        "variability defaults to continuous",
    );
    let mut md = base();
    var(&mut md, "on").variability = Some(Variability::Continuous);
    rejects(&md, ProblemKind::ContinuousNonReal, "\"on\"");
    no(&base(), ProblemKind::ContinuousNonReal);
}

#[test]
fn at_most_one_independent() {
    let mut md = base();
    var(&mut md, "x").causality = Some(Causality::Independent);
    rejects(&md, ProblemKind::CausalityVariability, "independent");
}

#[test]
fn initial_allowed_values() {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    let cases: &[(C, V, &[I])] = &[
        (C::Parameter, V::Fixed, &[I::Exact]),
        (C::Parameter, V::Tunable, &[I::Exact]),
        (
            C::CalculatedParameter,
            V::Fixed,
            &[I::Calculated, I::Approx],
        ),
        (
            C::CalculatedParameter,
            V::Tunable,
            &[I::Calculated, I::Approx],
        ),
        (C::Input, V::Discrete, &[]),
        (C::Input, V::Continuous, &[]),
        (C::Output, V::Constant, &[I::Exact]),
        (
            C::Output,
            V::Discrete,
            &[I::Calculated, I::Exact, I::Approx],
        ),
        (
            C::Output,
            V::Continuous,
            &[I::Calculated, I::Exact, I::Approx],
        ),
        (C::Local, V::Constant, &[I::Exact]),
        (C::Local, V::Fixed, &[I::Calculated, I::Approx]),
        (C::Local, V::Tunable, &[I::Calculated, I::Approx]),
        (C::Local, V::Discrete, &[I::Calculated, I::Exact, I::Approx]),
        (
            C::Local,
            V::Continuous,
            &[I::Calculated, I::Exact, I::Approx],
        ),
        (C::Independent, V::Continuous, &[]),
    ];
    for &(c, v, allowed) in cases {
        for i in Initial::ALL {
            let mut md = single(Some(c), Some(v), None);
            md.model_variables.variables[0].initial = Some(i);
            if allowed.contains(&i) {
                no(&md, ProblemKind::Initial);
            } else {
                rejects(&md, ProblemKind::Initial, &format!("initial=\"{i}\""));
            }
        }
        // absent initial is always fine
        no(&single(Some(c), Some(v), None), ProblemKind::Initial);
    }
}

#[test]
fn initial_defaults() {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    let cases = [
        (C::Parameter, V::Fixed, Some(I::Exact)),
        (C::CalculatedParameter, V::Tunable, Some(I::Calculated)),
        (C::Input, V::Continuous, None),
        (C::Output, V::Constant, Some(I::Exact)),
        (C::Output, V::Continuous, Some(I::Calculated)),
        (C::Local, V::Fixed, Some(I::Calculated)),
        (C::Local, V::Discrete, Some(I::Calculated)),
        (C::Independent, V::Continuous, None),
        (C::Input, V::Constant, None), // illegal combination: no default
    ];
    for (c, v, expected) in cases {
        let md = single(Some(c), Some(v), None);
        assert_eq!(
            md.model_variables.variables[0].effective_initial(),
            expected,
            "{c} {v}"
        );
    }
}

#[test]
fn start_required() {
    use Causality as C;
    use Variability as V;
    // rejected: input, parameter, constant, explicit exact and approx without start
    for (c, v, i, why) in [
        (C::Input, V::Continuous, None, "an input"),
        (
            C::Parameter,
            V::Fixed,
            None,
            "initial=\"exact\" (the default)",
        ),
        (C::Output, V::Constant, None, "initial=\"exact\""),
        (C::Local, V::Constant, None, "initial=\"exact\""),
        (
            C::Output,
            V::Continuous,
            Some(Initial::Exact),
            "initial=\"exact\"",
        ),
        (
            C::Local,
            V::Discrete,
            Some(Initial::Approx),
            "initial=\"approx\"",
        ),
        (
            C::CalculatedParameter,
            V::Fixed,
            Some(Initial::Approx),
            "initial=\"approx\"",
        ),
    ] {
        let mut md = single(Some(c), Some(v), None);
        md.model_variables.variables[0].initial = i;
        rejects(&md, ProblemKind::MissingStart, why);
        // the same with a start value is accepted
        let mut md = single(Some(c), Some(v), Some(1.0));
        md.model_variables.variables[0].initial = i;
        no(&md, ProblemKind::MissingStart);
    }
    // calculated output without start: fine
    no(
        &single(Some(C::Output), Some(V::Continuous), None),
        ProblemKind::MissingStart,
    );
    // other types: Boolean input without start
    let mut md = base();
    var(&mut md, "mode").ty = VariableType::Enumeration(EnumerationVariable {
        declared_type: Some("Mode".into()),
        ..Default::default()
    });
    rejects(&md, ProblemKind::MissingStart, "variable \"mode\"");
    let mut md = base();
    var(&mut md, "label").ty = VariableType::String(StringVariable::default());
    rejects(&md, ProblemKind::MissingStart, "variable \"label\"");
}

#[test]
fn start_not_allowed() {
    use Causality as C;
    use Variability as V;
    for (c, v, i, why) in [
        (
            C::CalculatedParameter,
            V::Fixed,
            None,
            "initial=\"calculated\" (the default",
        ),
        (
            C::Output,
            V::Continuous,
            None,
            "initial=\"calculated\" (the default",
        ),
        (
            C::Local,
            V::Tunable,
            Some(Initial::Calculated),
            "initial=\"calculated\"",
        ),
        (C::Independent, V::Continuous, None, "independent variable"),
    ] {
        let mut md = single(Some(c), Some(v), Some(0.5));
        md.model_variables.variables[0].initial = i;
        rejects(&md, ProblemKind::StartNotAllowed, why);
    }
    let mut md = single(Some(C::Output), Some(V::Continuous), Some(0.5));
    md.model_variables.variables[0].initial = Some(Initial::Approx);
    no(&md, ProblemKind::StartNotAllowed);
    // base: output "on" (Boolean, calculated) given a start
    let mut md = base();
    var(&mut md, "on").ty = VariableType::Boolean(BooleanVariable {
        declared_type: None,
        start: Some(true),
    });
    rejects(&md, ProblemKind::StartNotAllowed, "variable \"on\"");
}

#[test]
fn min_start_max() {
    let mut md = base();
    real(&mut md, "k").start = Some(10.0); // at max: fine
    real(&mut md, "x").min = Some(1.0); // start == min: fine
    no(&md, ProblemKind::Range);
    let mut md = base();
    real(&mut md, "k").start = Some(10.5);
    rejects(
        &md,
        ProblemKind::Range,
        "variable \"k\": start 10.5 > max 10",
    );
    let mut md = base();
    real(&mut md, "k").start = Some(-1.0);
    rejects(&md, ProblemKind::Range, "variable \"k\": start -1 < min 0");
    let mut md = base();
    real(&mut md, "k").min = Some(11.0);
    rejects(&md, ProblemKind::Range, "variable \"k\": min 11 > max 10");
    // inherited from the declared type Voltage (max 1000)
    let mut md = base();
    real(&mut md, "u").start = Some(2000.0);
    rejects(
        &md,
        ProblemKind::Range,
        "variable \"u\": start 2000 > max 1000",
    );
    // Integer
    let mut md = base();
    if let VariableType::Integer(i) = &mut var(&mut md, "n").ty {
        i.start = Some(6);
    }
    rejects(&md, ProblemKind::Range, "variable \"n\": start 6 > max 5");
    // Enumeration start must be an item value
    let mut md = base();
    if let VariableType::Enumeration(e) = &mut var(&mut md, "mode").ty {
        e.start = Some(7);
    }
    rejects(&md, ProblemKind::Range, "variable \"mode\": start 7");
    // SimpleType min > max
    let mut md = base();
    if let SimpleTypeKind::Real(r) = &mut md.type_definitions.types[0].kind {
        r.min = Some(5000.0);
    }
    rejects(&md, ProblemKind::Range, "type \"Voltage\"");
}

#[test]
fn declared_type_defined_and_matching() {
    no(&base(), ProblemKind::DeclaredType);
    let mut md = base();
    real(&mut md, "u").declared_type = Some("Current".into());
    rejects(
        &md,
        ProblemKind::DeclaredType,
        "variable \"u\": declaredType \"Current\"",
    );
    let mut md = base();
    if let VariableType::Integer(i) = &mut var(&mut md, "n").ty {
        i.declared_type = Some("Voltage".into());
    }
    rejects(
        &md,
        ProblemKind::DeclaredType,
        "is a Real type, the variable is Integer",
    );
    let mut md = base();
    if let VariableType::Enumeration(e) = &mut var(&mut md, "mode").ty {
        e.declared_type = None;
    }
    rejects(
        &md,
        ProblemKind::DeclaredType,
        "variable \"mode\": an Enumeration variable requires",
    );
}

#[test]
fn units_defined() {
    // u gets unit V through its declared type; y has unit V, display unit kV: accepted
    no(&base(), ProblemKind::UndefinedUnit);
    no(&base(), ProblemKind::UndefinedDisplayUnit);
    let mut md = base();
    real(&mut md, "k").unit = Some("W".into());
    rejects(
        &md,
        ProblemKind::UndefinedUnit,
        "variable \"k\": unit \"W\"",
    );
    let mut md = base();
    md.unit_definitions.units.clear();
    rejects(
        &md,
        ProblemKind::UndefinedUnit,
        "type \"Voltage\": unit \"V\"",
    );
    let mut md = base();
    real(&mut md, "y").display_unit = Some("MV".into());
    rejects(
        &md,
        ProblemKind::UndefinedDisplayUnit,
        "variable \"y\": display unit \"MV\"",
    );
    let mut md = base();
    real(&mut md, "k").display_unit = Some("kV".into());
    rejects(&md, ProblemKind::UndefinedDisplayUnit, "without a unit");
}

#[test]
fn definitions_unique() {
    no(&base(), ProblemKind::DuplicateDefinition);
    let mut md = base();
    let u = md.unit_definitions.units[0].clone();
    md.unit_definitions.units.push(u);
    rejects(
        &md,
        ProblemKind::DuplicateDefinition,
        "unit \"V\" is defined twice",
    );
    let mut md = base();
    let t = md.type_definitions.types[0].clone();
    md.type_definitions.types.push(t);
    rejects(
        &md,
        ProblemKind::DuplicateDefinition,
        "type \"Voltage\" is defined twice",
    );
    let mut md = base();
    let c = md.log_categories.categories[0].clone();
    md.log_categories.categories.push(c);
    rejects(
        &md,
        ProblemKind::DuplicateDefinition,
        "log category \"logAll\"",
    );
    let mut md = base();
    if let SimpleTypeKind::Enumeration(e) = &mut md.type_definitions.types[1].kind {
        e.items[1].value = 0;
    }
    rejects(&md, ProblemKind::DuplicateDefinition, "item value 0");
}

#[test]
fn enumeration_needs_items() {
    let mut md = base();
    if let SimpleTypeKind::Enumeration(e) = &mut md.type_definitions.types[1].kind {
        e.items.clear();
    }
    rejects(&md, ProblemKind::EnumerationItems, "type \"Mode\"");
    no(&base(), ProblemKind::EnumerationItems);
}

#[test]
fn derivative_refers_to_real() {
    no(&base(), ProblemKind::Derivative);
    let mut md = base();
    real(&mut md, "der(x)").derivative = Some(99);
    rejects(
        &md,
        ProblemKind::Derivative,
        "variable \"der(x)\": derivative=\"99\"",
    );
    let mut md = base();
    real(&mut md, "der(x)").derivative = Some(9);
    rejects(&md, ProblemKind::Derivative, "itself");
    let mut md = base();
    real(&mut md, "der(x)").derivative = Some(7);
    rejects(&md, ProblemKind::Derivative, "not Real");
}

#[test]
fn multiple_set_only_for_inputs() {
    let mut md = base();
    var(&mut md, "u").can_handle_multiple_set_per_time_instant = Some(false);
    accepts(&md);
    var(&mut md, "y").can_handle_multiple_set_per_time_instant = Some(false);
    rejects(&md, ProblemKind::MultipleSet, "variable \"y\"");
}

#[test]
fn outputs_exactly_the_outputs_in_order() {
    let mut md = base();
    md.model_structure.outputs = unknowns(&[(4, None), (10, None)]);
    rejects(
        &md,
        ProblemKind::Outputs,
        "must list variable \"n\" (index 7)",
    );
    let mut md = base();
    md.model_structure.outputs = unknowns(&[(4, None), (7, None), (8, None), (10, None)]);
    rejects(
        &md,
        ProblemKind::Outputs,
        "must not list variable \"x\" (index 8)",
    );
    let mut md = base();
    md.model_structure.outputs = unknowns(&[(7, None), (4, None), (10, None)]);
    rejects(&md, ProblemKind::Outputs, "ModelVariables (index) order");
    let mut md = base();
    md.model_structure.outputs = unknowns(&[(4, None), (4, None), (7, None), (10, None)]);
    rejects(&md, ProblemKind::Outputs, "twice");
    let mut md = base();
    md.model_structure.outputs = unknowns(&[(4, None), (7, None), (10, None), (12, None)]);
    rejects(
        &md,
        ProblemKind::Outputs,
        "index 12 is not a ScalarVariable index",
    );
    // a new output variable must be listed
    let mut md = base();
    var(&mut md, "x").causality = Some(Causality::Output);
    rejects(&md, ProblemKind::Outputs, "must list variable \"x\"");
}

#[test]
fn derivatives_are_state_derivatives() {
    no(&base(), ProblemKind::Derivatives);
    let mut md = base();
    md.model_structure.derivatives = unknowns(&[(9, None), (8, None)]);
    rejects(
        &md,
        ProblemKind::Derivatives,
        "variable \"x\" (index 8) is not a state derivative",
    );
    let mut md = base();
    md.model_structure.derivatives = unknowns(&[(9, None), (9, None)]);
    rejects(&md, ProblemKind::Derivatives, "twice");
}

#[test]
fn initial_unknowns_exact_set() {
    let mut md = base();
    md.model_structure.initial_unknowns = unknowns(&[(4, None), (9, None), (10, None)]);
    rejects(
        &md,
        ProblemKind::InitialUnknowns,
        "must list variable \"k2\" (index 5)",
    );
    // n is an output with initial="exact": not an initial unknown
    let mut md = base();
    md.model_structure.initial_unknowns =
        unknowns(&[(4, None), (5, None), (7, None), (9, None), (10, None)]);
    rejects(
        &md,
        ProblemKind::InitialUnknowns,
        "must not list variable \"n\" (index 7)",
    );
    let mut md = base();
    md.model_structure.initial_unknowns = unknowns(&[(5, None), (4, None), (9, None), (10, None)]);
    rejects(&md, ProblemKind::InitialUnknowns, "index) order");
    // a state with initial="approx" joins the set when <Derivatives> lists its derivative
    let mut md = base();
    var(&mut md, "x").initial = Some(Initial::Approx);
    rejects(
        &md,
        ProblemKind::InitialUnknowns,
        "must list variable \"x\" (index 8)",
    );
    md.model_structure.initial_unknowns =
        unknowns(&[(4, None), (5, None), (8, None), (9, None), (10, None)]);
    no(&md, ProblemKind::InitialUnknowns);
    // without <Derivatives> (a plain CS FMU) states and derivatives are not in the set
    let mut md = base();
    md.model_structure.derivatives = UnknownList::default();
    rejects(
        &md,
        ProblemKind::InitialUnknowns,
        "must not list variable \"der(x)\"",
    );
    md.model_structure.initial_unknowns = unknowns(&[(4, None), (5, None), (10, None)]);
    no(&md, ProblemKind::InitialUnknowns);
}

#[test]
fn dependencies_exist_sorted_and_known() {
    let set_out = |md: &mut FmiModelDescription, deps: &[u32]| {
        md.model_structure.outputs.unknowns[0].dependencies = Some(deps.to_vec());
        md.model_structure.outputs.unknowns[0].dependencies_kind = None;
    };
    // accepted: input, state, independent variable, nothing
    for ok in [&[2u32, 8][..], &[1][..], &[1, 2, 8][..], &[][..]] {
        let mut md = base();
        set_out(&mut md, ok);
        no(&md, ProblemKind::Dependencies);
    }
    let mut md = base();
    set_out(&mut md, &[8, 2]);
    rejects(&md, ProblemKind::Dependencies, "sorted ascending");
    let mut md = base();
    set_out(&mut md, &[2, 2]);
    rejects(&md, ProblemKind::Dependencies, "without repetition");
    let mut md = base();
    set_out(&mut md, &[2, 40]);
    rejects(
        &md,
        ProblemKind::Dependencies,
        "dependency 40 is not a ScalarVariable index",
    );
    let mut md = base();
    set_out(&mut md, &[3]);
    rejects(
        &md,
        ProblemKind::Dependencies,
        "<Outputs> entry for variable \"y\" (index 4): dependency on variable \"k\" (index 3) is not allowed",
    );
    let mut md = base();
    set_out(&mut md, &[4]);
    rejects(&md, ProblemKind::Dependencies, "itself");
    // a state is not a Known once <Derivatives> no longer lists its derivative
    let mut md = base();
    md.model_structure.derivatives = UnknownList::default();
    md.model_structure.initial_unknowns = unknowns(&[(4, None), (5, None), (10, None)]);
    rejects(
        &md,
        ProblemKind::Dependencies,
        "dependency on variable \"x\" (index 8)",
    );
    // InitialUnknowns: parameters (exact) and approx variables are Knowns, calculated ones not
    let mut md = base();
    var(&mut md, "x").initial = Some(Initial::Approx);
    md.model_structure.initial_unknowns = unknowns(&[
        (4, Some(&[2, 3, 8][..])),
        (5, None),
        (8, None),
        (9, None),
        (10, None),
    ]);
    no(&md, ProblemKind::Dependencies);
    let mut md = base();
    md.model_structure.initial_unknowns.unknowns[0].dependencies = Some(vec![5]);
    rejects(
        &md,
        ProblemKind::Dependencies,
        "<InitialUnknowns> entry for variable \"y\" (index 4): dependency on variable \"k2\" (index 5)",
    );
    // Derivatives entries are checked too
    let mut md = base();
    md.model_structure.derivatives.unknowns[0].dependencies = Some(vec![3]);
    rejects(
        &md,
        ProblemKind::Dependencies,
        "<Derivatives> entry for variable \"der(x)\"",
    );
}

#[test]
fn dependencies_kind() {
    let mut md = base();
    md.model_structure.outputs.unknowns[0].dependencies_kind =
        Some(vec![DependencyKind::Fixed, DependencyKind::Discrete]);
    no(&md, ProblemKind::DependenciesKind);
    let mut md = base();
    md.model_structure.outputs.unknowns[0].dependencies = None;
    rejects(&md, ProblemKind::DependenciesKind, "without dependencies");
    let mut md = base();
    md.model_structure.outputs.unknowns[0].dependencies_kind =
        Some(vec![DependencyKind::Dependent]);
    rejects(
        &md,
        ProblemKind::DependenciesKind,
        "1 entries, dependencies 2",
    );
    let mut md = base();
    md.model_structure.initial_unknowns.unknowns[1].dependencies_kind =
        Some(vec![DependencyKind::Tunable]);
    rejects(
        &md,
        ProblemKind::DependenciesKind,
        "\"tunable\" is not allowed in <InitialUnknowns>",
    );
    // non-Real unknown (Boolean "on", index 10) with "constant"
    let mut md = base();
    md.model_structure.outputs.unknowns[2] = Unknown {
        index: 10,
        dependencies: Some(vec![2]),
        dependencies_kind: Some(vec![DependencyKind::Constant]),
    };
    rejects(
        &md,
        ProblemKind::DependenciesKind,
        "only allowed for Real unknowns",
    );
    md.model_structure.outputs.unknowns[2].dependencies_kind =
        Some(vec![DependencyKind::Dependent]);
    no(&md, ProblemKind::DependenciesKind);
}

#[test]
fn default_experiment() {
    no(&base(), ProblemKind::DefaultExperiment);
    let mut md = base();
    md.default_experiment.as_mut().unwrap().stop_time = Some(0.0);
    rejects(
        &md,
        ProblemKind::DefaultExperiment,
        "startTime 0 is not before stopTime 0",
    );
    let mut md = base();
    md.default_experiment.as_mut().unwrap().step_size = Some(0.0);
    rejects(&md, ProblemKind::DefaultExperiment, "stepSize 0");
    let mut md = base();
    md.default_experiment.as_mut().unwrap().tolerance = Some(-1e-6);
    rejects(&md, ProblemKind::DefaultExperiment, "tolerance");
}

#[test]
fn problems_name_the_variable() {
    let mut md = base();
    var(&mut md, "u").ty = VariableType::Real(RealVariable::default());
    let ps = problems(&md);
    assert_eq!(ps.len(), 1, "{ps:#?}");
    assert_eq!(ps[0].variable.as_deref(), Some("u"));
    assert!(ps[0].to_string().contains("variable \"u\""));
    assert_eq!(count(&md, ProblemKind::MissingStart), 1);
}
