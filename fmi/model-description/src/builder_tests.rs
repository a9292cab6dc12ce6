use super::*;
use crate::model::Unknown;
use crate::validate::ProblemKind;
use crate::{from_xml, interface_guid, to_xml, validate};

/// The example table: a battery inverter controller. Value references are unique across types,
/// so `depends_on` is never ambiguous.
pub static VARIABLES: &[VarDef] = &[
    VarDef::input("v_bus", 0, VarType::real(Some("V"), Some(400.0))).describe("Bus voltage"),
    VarDef::input(
        "f_grid",
        1,
        VarType::Real {
            unit: Some("Hz"),
            start: Some(50.0),
            min: Some(45.0),
            max: Some(55.0),
            nominal: None,
        },
    ),
    VarDef::input("enable", 2, VarType::boolean(Some(true))),
    VarDef::tunable_parameter("droop", 3, VarType::real(Some("1"), Some(0.05))),
    VarDef::parameter("p_rated", 4, VarType::real(Some("W"), Some(10e3))),
    VarDef::calculated_parameter("i_rated", 5, VarType::real(Some("A"), None))
        .init_depends_on(&[4]),
    VarDef::output("p_set", 6, VarType::real(Some("W"), None))
        .depends_on(&[2, 1])
        .init_depends_on(&[1, 2, 3, 4])
        .describe("Active power set-point"),
    VarDef::output("q_set", 7, VarType::real(Some("var"), None)).depends_on(&[0]),
    VarDef::output("soc", 8, VarType::real(Some("1"), Some(0.5)))
        .with_initial(Initial::Exact)
        .depends_on(&[]),
    VarDef::output("mode", 9, VarType::integer(None)),
    VarDef::local("omega", 10, VarType::real(Some("rad/s"), None)),
    VarDef::parameter("label", 11, VarType::string(Some("bess-1"))),
];

pub static INFO: ModelInfo = ModelInfo {
    description: Some("Battery inverter controller"),
    author: Some("cascade-fmu"),
    version: Some("0.1.0"),
    generation_tool: Some("model-description"),
    capabilities: Capabilities {
        can_handle_variable_communication_step_size: true,
        can_get_and_set_fmu_state: true,
        can_serialize_fmu_state: true,
        ..Capabilities::NONE
    },
    log_categories: &[
        LogCategoryDef {
            name: "logEvents",
            description: "Events",
        },
        LogCategoryDef {
            name: "logStatusError",
            description: "",
        },
    ],
    default_experiment: Some(DefaultExperiment {
        start_time: Some(0.0),
        stop_time: Some(10.0),
        tolerance: None,
        step_size: Some(1e-3),
    }),
    units: units::ALL,
    ..ModelInfo::new("BatteryController", "BatteryController")
};

fn u(index: u32, deps: Option<&[u32]>) -> Unknown {
    Unknown {
        index,
        dependencies: deps.map(<[u32]>::to_vec),
        dependencies_kind: None,
    }
}

#[test]
fn example_table_builds_with_the_expected_model_structure() {
    let md = build(&INFO, VARIABLES).unwrap();
    validate(&md).unwrap();
    let ms = &md.model_structure;
    assert_eq!(
        ms.outputs.unknowns,
        vec![
            u(7, Some(&[2, 3])),
            u(8, Some(&[1])),
            u(9, Some(&[])),
            u(10, None)
        ]
    );
    assert!(ms.derivatives.unknowns.is_empty());
    assert_eq!(
        ms.initial_unknowns.unknowns,
        vec![
            u(6, Some(&[5])),
            u(7, Some(&[2, 3, 4, 5])),
            u(8, None),
            u(10, None)
        ]
    );
    // ModelVariables in table order, with explicit causality and variability
    let names: Vec<&str> = md.variables().iter().map(|v| v.name.as_str()).collect();
    let table: Vec<&str> = VARIABLES.iter().map(|v| v.name).collect();
    assert_eq!(names, table);
    let enable = md.variable(3).unwrap();
    assert_eq!(enable.variability, Some(Variability::Discrete));
    assert_eq!(enable.causality, Some(Causality::Input));
    assert_eq!(
        md.variable(1).unwrap().description.as_deref(),
        Some("Bus voltage")
    );
    assert_eq!(md.variable(2).unwrap().description, None);
    assert_eq!(md.guid, interface_guid(&md));
    assert_eq!(
        md.variable_naming_convention,
        Some(VariableNamingConvention::Flat)
    );
    assert_eq!(md.generation_date_and_time, None);
    let cs = md.co_simulation.as_ref().unwrap();
    assert!(cs.can_handle_variable_communication_step_size && cs.can_serialize_fmu_state);
    assert!(!cs.can_interpolate_inputs);
    assert_eq!(md.log_categories.categories[1].description, None);
}

#[test]
fn example_xml_validates_and_reads_back() {
    let md = build(&INFO, VARIABLES).unwrap();
    let xml = to_xml(&md).unwrap();
    let back = from_xml(&xml).unwrap();
    validate(&back).unwrap();
    assert_eq!(back, md);
    assert_eq!(interface_guid(&back), md.guid);
    assert_eq!(
        to_xml(&build(&INFO, VARIABLES).unwrap()).unwrap(),
        xml,
        "reproducible bytes"
    );
    for expected in [
        r#"<Unknown index="7" dependencies="2 3"/>"#,
        r#"<Unknown index="9" dependencies=""/>"#,
        r#"<Unknown index="10"/>"#,
        r#"<Unknown index="6" dependencies="5"/>"#,
        r#"<ScalarVariable name="soc" valueReference="8" causality="output" variability="continuous" initial="exact">"#,
        r#"<Real unit="Hz" min="45" max="55" start="50"/>"#,
        r#"<Real unit="W" start="10000"/>"#,
        r#"<String start="bess-1"/>"#,
        r#"<DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>"#,
    ] {
        assert!(xml.contains(expected), "{expected} not in\n{xml}");
    }
}

#[test]
fn only_used_units_are_written_in_catalogue_order() {
    let md = build(&INFO, VARIABLES).unwrap();
    let names: Vec<&str> = md
        .unit_definitions
        .units
        .iter()
        .map(|u| u.name.as_str())
        .collect();
    assert_eq!(names, ["V", "A", "W", "var", "Hz", "rad/s", "1"]);
    let xml = to_xml(&md).unwrap();
    assert!(xml.contains("<Unit name=\"V\">\n      <BaseUnit kg=\"1\" m=\"2\" s=\"-3\" A=\"-1\"/>"));
    assert!(xml.contains("<Unit name=\"rad/s\">\n      <BaseUnit s=\"-1\" rad=\"1\"/>"));
}

#[test]
fn ready_made_units() {
    let b = |name: &str| units::lookup(name).unwrap().base;
    let exps = |x: BaseUnit| [x.kg, x.m, x.s, x.a, x.k, x.mol, x.cd, x.rad];
    assert_eq!(exps(b("V")), [1, 2, -3, -1, 0, 0, 0, 0]);
    assert_eq!(exps(b("A")), [0, 0, 0, 1, 0, 0, 0, 0]);
    assert_eq!(exps(b("W")), [1, 2, -3, 0, 0, 0, 0, 0]);
    assert_eq!(exps(b("var")), exps(b("W")));
    assert_eq!(exps(b("VA")), exps(b("W")));
    assert_eq!(exps(b("Hz")), [0, 0, -1, 0, 0, 0, 0, 0]);
    assert_eq!(exps(b("rad")), [0, 0, 0, 0, 0, 0, 0, 1]);
    assert_eq!(exps(b("rad/s")), [0, 0, -1, 0, 0, 0, 0, 1]);
    assert_eq!(exps(b("s")), [0, 0, 1, 0, 0, 0, 0, 0]);
    assert_eq!(exps(b("Ohm")), [1, 2, -3, -2, 0, 0, 0, 0]);
    assert_eq!(exps(b("H")), [1, 2, -2, -2, 0, 0, 0, 0]);
    assert_eq!(exps(b("F")), [-1, -2, 4, 2, 0, 0, 0, 0]);
    assert_eq!(b("1"), BaseUnit::ONE);
    // V = W / A, Ohm = V / A, H = Ohm s, F = s / Ohm
    let sub = |x: [i32; 8], y: [i32; 8]| std::array::from_fn::<i32, 8, _>(|i| x[i] - y[i]);
    let add = |x: [i32; 8], y: [i32; 8]| std::array::from_fn::<i32, 8, _>(|i| x[i] + y[i]);
    assert_eq!(exps(b("V")), sub(exps(b("W")), exps(b("A"))));
    assert_eq!(exps(b("Ohm")), sub(exps(b("V")), exps(b("A"))));
    assert_eq!(exps(b("H")), add(exps(b("Ohm")), exps(b("s"))));
    assert_eq!(exps(b("F")), sub(exps(b("s")), exps(b("Ohm"))));
    assert_eq!(exps(b("A/V")), sub(exps(b("A")), exps(b("V"))));
    assert_eq!(exps(b("A/(V.s)")), sub(exps(b("A/V")), exps(b("s"))));
    for u in units::ALL {
        assert_eq!((u.base.factor, u.base.offset), (1.0, 0.0), "{}", u.name);
    }
    assert!(units::lookup("kV").is_none());
}

#[test]
fn find_by_base_type_and_vr() {
    assert_eq!(find(VARIABLES, TypeKind::Real, 4).unwrap().name, "p_rated");
    assert_eq!(
        find(VARIABLES, TypeKind::Boolean, 2).unwrap().name,
        "enable"
    );
    assert!(find(VARIABLES, TypeKind::Real, 2).is_none());
    assert_eq!(find(VARIABLES, TypeKind::Integer, 9).unwrap().name, "mode");
    assert_eq!(VARIABLES[4].real_start(), Some(10e3));
    assert_eq!(VARIABLES[6].effective_initial(), Some(Initial::Calculated));
    assert_eq!(VARIABLES[0].effective_initial(), None);
}

fn table_error(vars: &[VarDef]) -> String {
    match build(&INFO, vars) {
        Err(Error::Table(m)) => m,
        other => panic!("expected Error::Table, got {other:?}"),
    }
}

#[test]
fn dependency_errors_in_the_table() {
    let m = table_error(&[
        VarDef::input("a", 0, VarType::real(None, Some(0.0))),
        VarDef::output("y", 1, VarType::real(None, None)).depends_on(&[5]),
    ]);
    assert!(m.contains("\"y\": depends_on names vr 5"), "{m}");
    let m = table_error(&[
        VarDef::parameter("p", 0, VarType::real(None, Some(0.0))),
        VarDef::output("y", 1, VarType::real(None, None)).depends_on(&[0]),
    ]);
    assert!(m.contains("not the value reference of an input"), "{m}");
    let m = table_error(&[
        VarDef::input("a", 0, VarType::real(None, Some(0.0))),
        VarDef::input("b", 0, VarType::boolean(Some(false))),
        VarDef::output("y", 1, VarType::real(None, None)).depends_on(&[0]),
    ]);
    assert!(m.contains("ambiguous (a, b)"), "{m}");
    let m = table_error(&[
        VarDef::input("a", 0, VarType::real(None, Some(0.0))),
        VarDef::local("l", 1, VarType::real(None, None)).depends_on(&[0]),
    ]);
    assert!(
        m.contains("\"l\": depends_on is only meaningful for outputs"),
        "{m}"
    );
    let m = table_error(&[
        VarDef::input("a", 0, VarType::real(None, Some(0.0))),
        VarDef::output("y", 1, VarType::real(None, Some(1.0)))
            .with_initial(Initial::Exact)
            .init_depends_on(&[0]),
    ]);
    assert!(
        m.contains("init_depends_on is only meaningful for initial unknowns"),
        "{m}"
    );
    let m = table_error(&[
        VarDef::calculated_parameter("c", 0, VarType::real(None, None)),
        VarDef::output("y", 1, VarType::real(None, None)).init_depends_on(&[0]),
    ]);
    assert!(m.contains("initial exact/approx"), "{m}");
}

#[test]
fn invalid_tables_are_refused_with_the_variable_named() {
    let problems = |vars: &[VarDef]| match build(&INFO, vars) {
        Err(Error::Invalid(ps)) => ps,
        other => panic!("expected Error::Invalid, got {other:?}"),
    };
    let ps = problems(&[VarDef::input("a", 0, VarType::real(None, None))]);
    assert!(ps
        .iter()
        .any(|p| p.kind == ProblemKind::MissingStart && p.message.contains("\"a\"")));
    let ps = problems(&[VarDef::output("y", 0, VarType::real(Some("kV"), None))]);
    assert!(ps
        .iter()
        .any(|p| p.kind == ProblemKind::UndefinedUnit && p.message.contains("\"kV\"")));
    let ps = problems(&[
        VarDef::output("y", 0, VarType::real(None, None)),
        VarDef::output("z", 0, VarType::real(None, None)),
    ]);
    assert!(ps
        .iter()
        .any(|p| p.kind == ProblemKind::DuplicateValueReference));
    let ps = problems(&[VarDef::new(
        "c",
        0,
        VarType::real(None, Some(1.0)),
        Causality::Input,
        Variability::Constant,
    )]);
    assert!(ps
        .iter()
        .any(|p| p.kind == ProblemKind::CausalityVariability));
    let bad_id = ModelInfo::new("Bad", "bad-id");
    assert!(matches!(
        build(
            &bad_id,
            &[VarDef::output("y", 0, VarType::real(None, None))]
        ),
        Err(Error::Invalid(_))
    ));
}

#[test]
fn structured_naming_and_no_units() {
    let info = ModelInfo {
        naming_convention: VariableNamingConvention::Structured,
        ..ModelInfo::new("S", "S")
    };
    let vars = [
        VarDef::input("bus[1].v", 0, VarType::real(None, Some(1.0))),
        VarDef::output("bus[1].p", 1, VarType::real(None, None)).depends_on(&[0]),
    ];
    let md = build(&info, &vars).unwrap();
    assert!(md.unit_definitions.units.is_empty());
    let xml = to_xml(&md).unwrap();
    assert!(xml.contains(r#"variableNamingConvention="structured""#));
    assert!(!xml.contains("UnitDefinitions"));
    let bad = [VarDef::output("bus 1", 0, VarType::real(None, None))];
    assert!(matches!(build(&info, &bad), Err(Error::Invalid(_))));
}

#[test]
fn dependency_kinds_are_left_to_the_description() {
    // the builder never writes dependenciesKind
    let md = build(&INFO, VARIABLES).unwrap();
    let all = md
        .model_structure
        .outputs
        .unknowns
        .iter()
        .chain(&md.model_structure.initial_unknowns.unknowns);
    assert!(all.into_iter().all(|u| u.dependencies_kind.is_none()));
}
