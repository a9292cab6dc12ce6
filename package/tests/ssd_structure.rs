//! The structure of `SystemStructure.ssd` that OMSimulator's SSP import needs (OMSimulator
//! 3.0.0.post114, commit acb56d9, `src/OMSimulatorLib`). CI cannot build OMSimulator, so this
//! test encodes what its importer reads, each check citing the file and function that reads
//! it; `.ci/omsimulator_case1.py` runs the SSP in OMSimulator itself, by hand.
//!
//! OMSimulator parses the SSD with pugixml and compares *qualified* element names with the
//! literal tags of `ssd/Tags.cpp` (`"ssd:System"`, `"ssc:Annotation"`, `"oms:Annotations"`, …):
//! the prefixes themselves are part of what it reads, not only the namespaces.

use cascade_package::ssp;
use model_description::{Causality, FmiModelDescription, VariableType};
use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};
use std::collections::{HashMap, HashSet};

/// An element: its qualified name, attributes in order, child elements.
#[derive(Debug)]
struct Node {
    name: String,
    attrs: Vec<(String, String)>,
    children: Vec<Node>,
}

impl Node {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    fn children(&self, name: &str) -> Vec<&Node> {
        self.children.iter().filter(|c| c.name == name).collect()
    }

    /// The first child of that name (pugixml's `child()`).
    fn child(&self, name: &str) -> Option<&Node> {
        self.children.iter().find(|c| c.name == name)
    }
}

fn node(e: &BytesStart) -> Node {
    Node {
        name: e.name().as_ref().to_string(),
        attrs: e
            .attributes()
            .map(|a| {
                let a = a.unwrap();
                (
                    a.key.as_ref().to_string(),
                    a.normalized_value(XmlVersion::Implicit1_0)
                        .unwrap()
                        .into_owned(),
                )
            })
            .collect(),
        children: Vec::new(),
    }
}

fn parse(xml: &str) -> Node {
    let mut reader = Reader::from_str(xml);
    let mut stack: Vec<Node> = Vec::new();
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) => stack.push(node(&e)),
            Event::Empty(e) => {
                let n = node(&e);
                match stack.last_mut() {
                    Some(parent) => parent.children.push(n),
                    None => return n,
                }
            }
            Event::End(_) => {
                let n = stack.pop().unwrap();
                match stack.last_mut() {
                    Some(parent) => parent.children.push(n),
                    None => return n,
                }
            }
            Event::Eof => panic!("no root element"),
            _ => {}
        }
    }
}

/// OMSimulator's identifier (`ComRef.cpp`, `re_ident`), required of every system and
/// component name (`System::NewSystem`, `ComRef::isValidIdent`).
fn is_ident(s: &str) -> bool {
    let mut c = s.chars();
    c.next().is_some_and(|x| x.is_ascii_alphabetic())
        && c.all(|x| x.is_ascii_alphanumeric() || x == '_')
}

struct Paper {
    ssd: Node,
    ctrl: FmiModelDescription,
    net: FmiModelDescription,
}

fn paper() -> Paper {
    let cfg = design::Config::from_toml_str(include_str!("../../examples/paper.toml")).unwrap();
    let ctrl = dg_controller::model_description(
        &dg_controller::ControllerDefaults::from_config(&cfg).unwrap(),
    )
    .unwrap();
    let net = cascaded_network::model_description(
        &cascaded_network::NetworkDefaults::from_config(&cfg).unwrap(),
    )
    .unwrap();
    // What `cascade-fmu build` writes into microgrid.ssp.
    let ssd = parse(&ssp::system_structure_of(&cfg).unwrap());
    Paper { ssd, ctrl, net }
}

fn system(p: &Paper) -> &Node {
    let systems = p.ssd.children("ssd:System");
    assert_eq!(systems.len(), 1, "one root system");
    systems[0]
}

/// The type element of a connector as `Connector::getTypeString` reads it (SSP 1.0: the
/// first child that is one of these).
fn connector_type(c: &Node) -> Option<&'static str> {
    c.children.iter().find_map(|t| match t.name.as_str() {
        "ssc:Real" => Some("Real"),
        "ssc:Integer" => Some("Integer"),
        "ssc:Boolean" => Some("Boolean"),
        "ssc:Enumeration" => Some("Enumeration"),
        "ssc:String" => Some("String"),
        "ssc:Binary" => Some("Binary"),
        _ => None,
    })
}

#[test]
fn the_root_is_ssp_1_0_with_the_prefixes_omsimulator_reads() {
    let p = paper();
    assert_eq!(p.ssd.name, "ssd:SystemStructureDescription");
    // Model::importFromSnapshot reads `version`; "1.0" (or "2.0") is what selects the
    // vendor-annotation path of Model::getSystemType and System::importFromSnapshot.
    assert_eq!(p.ssd.attr("version"), Some("1.0"));
    // The literal prefixes of ssd/Tags.cpp, bound to their namespaces; `oms:` as Snapshot.cpp
    // declares it.
    for (prefix, ns) in [
        (
            "ssd",
            "http://ssp-standard.org/SSP1/SystemStructureDescription",
        ),
        ("ssc", "http://ssp-standard.org/SSP1/SystemStructureCommon"),
        (
            "ssv",
            "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
        ),
        ("oms", ssp::OMS_NAMESPACE),
    ] {
        assert_eq!(
            p.ssd.attr(&format!("xmlns:{prefix}")),
            Some(ns),
            "xmlns:{prefix}"
        );
    }
    // Model::importFromSnapshot: any other child of the root is "wrong xml schema detected".
    for c in &p.ssd.children {
        assert!(
            [
                "ssd:System",
                "ssd:Units",
                "ssd:Enumerations",
                "ssd:DefaultExperiment"
            ]
            .contains(&c.name.as_str()),
            "root child {}",
            c.name
        );
    }
}

#[test]
fn the_system_is_a_weakly_coupled_one_with_the_fixed_step_master_at_the_fmus_step() {
    let p = paper();
    let sys = system(&p);
    // System::NewSystem refuses an invalid identifier.
    assert!(is_ident(sys.attr("name").unwrap()));
    // System::importFromSnapshot: any other child is logError_WrongSchema.
    for c in &sys.children {
        assert!(
            [
                "ssd:Connectors",
                "ssd:ElementGeometry",
                "ssd:ParameterBindings",
                "ssd:Elements",
                "ssd:Connections",
                "ssd:Annotations"
            ]
            .contains(&c.name.as_str()),
            "system child {}",
            c.name
        );
    }
    // Model::getSystemType: the type comes from the *first* ssc:Annotation of the system's
    // ssd:Annotations, of type "org.openmodelica", through oms:Annotations and
    // oms:SimulationInformation. Without it the type is oms_system_none and System::NewSystem
    // fails ("[NewSystem] internal error", then "Unable to add System").
    let annotation = sys
        .child("ssd:Annotations")
        .and_then(|a| a.child("ssc:Annotation"))
        .expect("the system's ssd:Annotations/ssc:Annotation");
    assert_eq!(annotation.attr("type"), Some("org.openmodelica"));
    let info = annotation
        .child("oms:Annotations")
        .and_then(|a| a.child("oms:SimulationInformation"))
        .expect("oms:Annotations/oms:SimulationInformation");
    // Model::getSystemTypeHelper: a FixedStepMaster with a description is a weakly coupled
    // (co-simulation) system, oms_system_wc, whose components are FMI 2.0 CS FMUs
    // (System::importFromSnapshot → ComponentFMUCS::NewComponent). No solver of a strongly
    // coupled system (oms:VariableStepSolver, oms:FixedStepSolver) may come first.
    assert!(info.child("oms:VariableStepSolver").is_none());
    assert!(info.child("oms:FixedStepSolver").is_none());
    let master = info
        .child("oms:FixedStepMaster")
        .expect("oms:FixedStepMaster");
    // SystemWC::importFromSSD_SimulationInformation → SystemWC::setSolverMethod knows
    // "oms-ma" (fixed step), "oms-mav" and "oms-mav2"; anything else is an error.
    assert_eq!(master.attr("description"), Some("oms-ma"));
    // ... and sets the step (initial = minimum = maximum) from stepSize: the FMUs' step.
    let step: f64 = master.attr("stepSize").unwrap().parse().unwrap();
    let de = p.ctrl.default_experiment.unwrap();
    assert_eq!(Some(step), de.step_size);
    assert_eq!(step, controller::SAMPLE_PERIOD_S);
    assert_eq!(p.net.default_experiment.unwrap().step_size, Some(step));
    // ... and relativeTolerance (0 when absent), which ComponentFMUCS::instantiate passes to
    // fmi2SetupExperiment with toleranceDefined = fmi2True; our FMI layer refuses a
    // tolerance that is not > 0, so the instantiation would fail.
    let tol: f64 = master.attr("relativeTolerance").unwrap().parse().unwrap();
    assert!(tol > 0.0 && tol.is_finite(), "{tol}");
    assert_eq!(tol, ssp::OMS_RELATIVE_TOLERANCE);
}

#[test]
fn the_default_experiment_is_the_fmus() {
    let p = paper();
    // Model::importFromSnapshot reads startTime and stopTime (0 and 1 when absent).
    let de = p
        .ssd
        .child("ssd:DefaultExperiment")
        .expect("ssd:DefaultExperiment");
    let fmu = p.ctrl.default_experiment.unwrap();
    let get = |k: &str| de.attr(k).map(|v| v.parse::<f64>().unwrap());
    assert_eq!(get("startTime"), fmu.start_time);
    assert_eq!(get("stopTime"), fmu.stop_time);
    // libcosim's step (the OSP annotation) is the same step.
    let osp = de
        .child("ssd:Annotations")
        .unwrap()
        .children("ssc:Annotation")
        .into_iter()
        .find(|a| a.attr("type") == Some("com.opensimulationplatform"))
        .expect("the OSP annotation");
    let base = osp
        .child("osp:Algorithm")
        .and_then(|a| a.child("osp:FixedStepAlgorithm"))
        .and_then(|a| a.attr("baseStepSize"))
        .unwrap();
    assert_eq!(base.parse::<f64>().ok(), fmu.step_size);
}

#[test]
fn components_connectors_and_connections_import() {
    let p = paper();
    let sys = system(&p);
    let elements = sys.child("ssd:Elements").expect("ssd:Elements");
    let mut connectors: HashMap<(String, String), &'static str> = HashMap::new();
    let mut names = HashSet::new();
    for comp in &elements.children {
        // System::importFromSnapshot: an element is an ssd:System or an ssd:Component, else
        // "wrong xml schema detected".
        assert_eq!(comp.name, "ssd:Component");
        let name = comp.attr("name").unwrap();
        assert!(is_ident(name), "{name}");
        assert!(names.insert(name.to_string()), "{name} twice");
        // System::importFromSnapshot / ComponentFMUCS::NewComponent: an FMU component's type
        // is application/x-fmu-sharedlibrary (or absent); its source is the FMU in the SSP.
        assert_eq!(comp.attr("type"), Some("application/x-fmu-sharedlibrary"));
        let source = comp.attr("source").unwrap();
        let md = match source {
            "resources/DgController.fmu" => &p.ctrl,
            "resources/CascadedNetwork.fmu" => &p.net,
            other => panic!("{name}: source {other}"),
        };
        // ComponentFMUCS::NewComponent: any other child is logError_WrongSchema.
        for c in &comp.children {
            assert!(
                [
                    "ssd:Connectors",
                    "ssd:ElementGeometry",
                    "ssd:ParameterBindings"
                ]
                .contains(&c.name.as_str()),
                "{name}: child {}",
                c.name
            );
        }
        let vars: HashMap<&str, _> = md
            .model_variables
            .variables
            .iter()
            .map(|v| (v.name.as_str(), v))
            .collect();
        for c in comp.child("ssd:Connectors").unwrap().children.iter() {
            assert_eq!(c.name, "ssd:Connector");
            let cname = c.attr("name").unwrap();
            // Connector::NewConnector: kind input, output, parameter or calculatedParameter;
            // type Real, Integer, Boolean or Enumeration (a String connector is "Failed to
            // import connector … with type String", and leaves a NULL in the component's
            // connector list).
            let kind = c.attr("kind").unwrap();
            assert!(
                ["input", "output", "parameter", "calculatedParameter"].contains(&kind),
                "{name}.{cname}: kind {kind}"
            );
            let ty = connector_type(c).unwrap_or_else(|| panic!("{name}.{cname}: no type"));
            assert!(
                ["Real", "Integer", "Boolean", "Enumeration"].contains(&ty),
                "{name}.{cname}: type {ty}"
            );
            // The connector is a variable of the FMU with that causality and type.
            let v = vars
                .get(cname)
                .unwrap_or_else(|| panic!("{name}.{cname}: not a variable of {source}"));
            let causality = match v.effective_causality() {
                Causality::Input => "input",
                Causality::Output => "output",
                Causality::Parameter => "parameter",
                Causality::CalculatedParameter => "calculatedParameter",
                other => panic!("{name}.{cname}: causality {other:?}"),
            };
            assert_eq!(kind, causality, "{name}.{cname}");
            let fmi_ty = match v.ty {
                VariableType::Real(_) => "Real",
                VariableType::Integer(_) | VariableType::Enumeration(_) => "Integer",
                VariableType::Boolean(_) => "Boolean",
                VariableType::String(_) => "String",
            };
            assert_eq!(ty, fmi_ty, "{name}.{cname}");
            connectors.insert((name.to_string(), cname.to_string()), ty);
        }
        // Values::importFromSnapshot, inline bindings: ssd:ParameterBinding (no source) /
        // ssd:ParameterValues / ssv:ParameterSet / ssv:Parameters / ssv:Parameter; the
        // component sets each by name on the FMU's variables (ComponentFMUCS::setReal etc.).
        if let Some(b) = comp.child("ssd:ParameterBindings") {
            for binding in b.children("ssd:ParameterBinding") {
                assert!(binding.attr("source").is_none(), "{name}: inline");
                let params = binding
                    .child("ssd:ParameterValues")
                    .and_then(|v| v.child("ssv:ParameterSet"))
                    .and_then(|s| s.child("ssv:Parameters"))
                    .unwrap_or_else(|| panic!("{name}: the inline parameter set"));
                for prm in params.children("ssv:Parameter") {
                    let pname = prm.attr("name").unwrap();
                    let v = vars
                        .get(pname)
                        .unwrap_or_else(|| panic!("{name}: binding of unknown {pname}"));
                    let value = &prm.children[0];
                    let ok = matches!(
                        (&v.ty, value.name.as_str()),
                        (VariableType::Real(_), "ssv:Real")
                            | (VariableType::Integer(_), "ssv:Integer")
                            | (VariableType::Boolean(_), "ssv:Boolean")
                    );
                    assert!(ok, "{name}.{pname}: {} for {:?}", value.name, v.ty);
                    assert!(value.attr("value").is_some(), "{name}.{pname}");
                }
            }
        }
    }
    // System::importFromSnapshot → System::addConnection: both ends are connectors of the
    // system's elements ("… not in system"), of the same type ("Type mismatch in
    // connection"), and no connection twice.
    let mut seen = HashSet::new();
    let conns = sys.child("ssd:Connections").expect("ssd:Connections");
    assert!(!conns.children.is_empty());
    for c in &conns.children {
        assert_eq!(c.name, "ssd:Connection");
        let end = |e: &str, k: &str| {
            let key = (
                c.attr(e).unwrap().to_string(),
                c.attr(k).unwrap().to_string(),
            );
            let ty = *connectors
                .get(&key)
                .unwrap_or_else(|| panic!("{key:?}: not a connector of the system"));
            (key, ty)
        };
        let (a, ta) = end("startElement", "startConnector");
        let (b, tb) = end("endElement", "endConnector");
        assert_eq!(ta, tb, "{a:?} -> {b:?}");
        assert!(seen.insert((a, b)), "a connection twice");
    }
}
