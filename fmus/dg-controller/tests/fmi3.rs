//! The FMI 3.0 description of `DgController.fmu` from the same table as the FMI 2.0 one (one
//! table, two descriptions). With `MD_EXPORT_DIR` set, the test also writes both descriptions
//! of the paper's string there (`DgController.fmi2.xml`, `DgController.fmi3.xml`) for
//! xmllint and fmpy (`.ci/fmi3_check.sh`).

use dg_controller::{model_description, model_description_fmi3, variables, ControllerDefaults};
use model_description::fmi3;

fn defaults(toml: &str) -> ControllerDefaults {
    ControllerDefaults::from_config(&design::Config::from_toml_str(toml).unwrap()).unwrap()
}

#[test]
fn the_fmi3_description_holds_the_table() {
    for toml in [
        include_str!("../../../examples/paper.toml"),
        include_str!("../../../examples/paper-experiment.toml"),
    ] {
        let d = defaults(toml);
        let vars = variables(&d);
        let md2 = model_description(&d).unwrap();
        let md3 = model_description_fmi3(&d).unwrap();
        fmu_common::fmi3_matches_table(&vars, &md2, &md3).unwrap();
        assert!(vars.iter().all(|v| v.vr != fmi3::TIME_VALUE_REFERENCE));
        let xml = fmi3::to_xml(&md3).unwrap();
        assert_eq!(fmi3::from_xml(&xml).unwrap(), md3);
        assert_eq!(
            fmi3::to_xml(&model_description_fmi3(&d).unwrap()).unwrap(),
            xml
        );
        // what the FMI 2.0 layer implements, under FMI 3.0's names
        let cs = md3.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, "DgController");
        assert!(cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state);
        assert!(cs.can_handle_variable_communication_step_size && !cs.has_event_mode);
        // outputs depend on no input (FMI 2.0: on no Known); FMI 3.0 counts the parameters
        // among the Knowns of outputs, and the outputs depend on them
        let mut parameters: Vec<u32> = vars
            .iter()
            .filter(|v| v.causality == model_description::Causality::Parameter)
            .map(|v| v.vr)
            .collect();
        parameters.sort_unstable();
        assert!(md3
            .model_structure
            .outputs
            .iter()
            .all(|u| u.dependencies.as_ref() == Some(&parameters)));
    }
}

#[test]
fn export_the_paper_descriptions() {
    let Ok(dir) = std::env::var("MD_EXPORT_DIR") else {
        return;
    };
    let d = defaults(include_str!("../../../examples/paper.toml"));
    let md2 = model_description(&d).unwrap();
    let md3 = model_description_fmi3(&d).unwrap();
    std::fs::write(
        format!("{dir}/DgController.fmi2.xml"),
        model_description::to_xml(&md2).unwrap(),
    )
    .unwrap();
    std::fs::write(
        format!("{dir}/DgController.fmi3.xml"),
        fmi3::to_xml(&md3).unwrap(),
    )
    .unwrap();
}
