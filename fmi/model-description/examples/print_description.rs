//! Prints the modelDescription.xml of a small example FMU (a battery inverter controller)
//! built from a static variable table: `cargo run -p model-description --example
//! print_description > modelDescription.xml`.

use model_description::builder::{units, Capabilities, LogCategoryDef, ModelInfo, VarDef, VarType};
use model_description::{build, to_xml, DefaultExperiment, Initial};

pub static VARIABLES: &[VarDef] = &[
    VarDef::input("v_bus", 0, VarType::real(Some("V"), Some(400.0))).describe("Bus voltage"),
    VarDef::input("f_grid", 1, VarType::real(Some("Hz"), Some(50.0))).describe("Grid frequency"),
    VarDef::input("enable", 2, VarType::boolean(Some(true))),
    VarDef::tunable_parameter("droop", 3, VarType::real(Some("1"), Some(0.05))),
    VarDef::parameter("p_rated", 4, VarType::real(Some("W"), Some(10e3))),
    VarDef::calculated_parameter("i_rated", 5, VarType::real(Some("A"), None))
        .init_depends_on(&[4]),
    VarDef::output("p_set", 6, VarType::real(Some("W"), None))
        .depends_on(&[1, 2])
        .init_depends_on(&[1, 2, 3, 4]),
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
    generation_tool: Some("cascade-fmu model-description"),
    capabilities: Capabilities {
        can_handle_variable_communication_step_size: true,
        ..Capabilities::NONE
    },
    log_categories: &[LogCategoryDef {
        name: "logEvents",
        description: "Events",
    }],
    default_experiment: Some(DefaultExperiment {
        start_time: Some(0.0),
        stop_time: Some(10.0),
        tolerance: None,
        step_size: Some(1e-3),
    }),
    units: units::ALL,
    ..ModelInfo::new("BatteryController", "BatteryController")
};

fn main() {
    match build(&INFO, VARIABLES).and_then(|md| to_xml(&md)) {
        Ok(xml) => print!("{xml}"),
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
