//! DgController's variable table, its `modelDescription.xml` and the binary's `fmi2Get*` /
//! `fmi2Set*` agree for every row (the binary is this crate's cdylib, loaded by our importer).

mod agreement;

use dg_controller::{ControllerDefaults, DEFAULTS_FILE, TABLE_FILE};

/// The paper's DgController in a fresh folder, its rows and the loaded FMU.
fn paper() -> (
    agreement::Folder,
    Vec<model_description::builder::VarDef>,
    importer::Fmu,
) {
    let cfg =
        design::Config::from_toml_str(include_str!("../../../../examples/paper.toml")).unwrap();
    let d = ControllerDefaults::from_config(&cfg).unwrap();
    let rows = dg_controller::variables(&d);
    let xml = model_description::to_xml(&dg_controller::model_description(&d).unwrap()).unwrap();
    let files = [
        (TABLE_FILE, cfg.table().unwrap().to_json()),
        (DEFAULTS_FILE, d.to_json()),
    ];
    let dir = agreement::folder(
        "DgController",
        "dg-controller-fmu",
        "dg_controller_fmu",
        &xml,
        &files,
    );
    let fmu = importer::Fmu::open(&dir.0).unwrap();
    (dir, rows, fmu)
}

// Found in an FMI 2.0.4 review: the InitialUnknowns carried no `dependencies` (= every
// Known, the inputs included), though the law's initial outputs follow the parameters only.
#[test]
fn initial_outputs_depend_on_the_parameters_only() {
    let (_dir, rows, fmu) = paper();
    let measured = agreement::initial_dependencies_are_measured(
        &fmu,
        &rows,
        &[&[("fidelity", 1)], &[("fidelity", 2)], &[("fidelity", 3)]],
    );
    for (known, changed) in &measured {
        let r = rows.iter().find(|r| r.name == known).unwrap();
        if r.causality == model_description::Causality::Input {
            assert!(changed.is_empty(), "input {known} changes {changed:?}");
        }
    }
    let effective: Vec<_> = measured.iter().filter(|(_, c)| !c.is_empty()).collect();
    eprintln!(
        "DgController: {} of {} Knowns change some initial output: {effective:?}",
        effective.len(),
        measured.len()
    );
    assert!(!effective.is_empty());
}

// Found in an FMI 2.0.4 review: ranges the FMU enforced were not declared.
#[test]
fn declared_ranges_are_the_accepted_ranges() {
    let (_dir, rows, fmu) = paper();
    let f_min = fmu.real_vr("f_min").unwrap();
    let tried = agreement::declared_ranges_are_accepted(
        &fmu,
        &rows,
        // f_max > f_min: its smallest value with f_min at its own.
        |inst, r| {
            if r.name == "f_max" {
                inst.set_real(&[f_min], &[f64::from_bits(1)]).unwrap();
            }
        },
        &["theta0", "I", "P", "Q", "v", "i", "i_f"],
    );
    eprintln!("DgController: {tried} values at and outside the declared ranges");
}

#[test]
fn every_row_is_in_the_xml_and_reads_back_what_was_set() {
    let cfg =
        design::Config::from_toml_str(include_str!("../../../../examples/paper.toml")).unwrap();
    let d = ControllerDefaults::from_config(&cfg).unwrap();
    let rows = dg_controller::variables(&d);
    let xml = model_description::to_xml(&dg_controller::model_description(&d).unwrap()).unwrap();
    let files = [
        (TABLE_FILE, cfg.table().unwrap().to_json()),
        (DEFAULTS_FILE, d.to_json()),
    ];
    let dir = agreement::folder(
        "DgController",
        "dg-controller-fmu",
        "dg_controller_fmu",
        &xml,
        &files,
    );
    let fmu = importer::Fmu::open(&dir.0).unwrap();
    agreement::rows_are_the_xml(&fmu, &rows);
    // Distinct values that still make a valid law (restoring a state rebuilds it): all in
    // (0, 1) and increasing, so f_min < f_max and phi_min, k_psi < 1.
    agreement::settable_values_round_trip(&fmu, &rows, |j| (j + 1) as f64 / 32.0);
    let inst = fmu.instantiate("s", false, false).unwrap();
    let table_file = fmu.string_vr("table_file").unwrap();
    inst.set_string(&[table_file], &[TABLE_FILE]).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    assert_eq!(inst.get_string(&[table_file]).unwrap(), [TABLE_FILE]);
}

// Found in an FMI 2.0.4 review: editing resources/controller.json gave a GUID mismatch that
// named neither the file nor what was wrong.
#[test]
fn an_edited_resource_is_named() {
    let cfg =
        design::Config::from_toml_str(include_str!("../../../../examples/paper.toml")).unwrap();
    let d = ControllerDefaults::from_config(&cfg).unwrap();
    let xml = model_description::to_xml(&dg_controller::model_description(&d).unwrap()).unwrap();
    let edited = ControllerDefaults {
        v_pcc_v: d.v_pcc_v + 10.0,
        ..d.clone()
    };
    let files = [
        (TABLE_FILE, cfg.table().unwrap().to_json()),
        (DEFAULTS_FILE, edited.to_json()),
    ];
    let dir = agreement::folder(
        "DgController",
        "dg-controller-fmu",
        "dg_controller_fmu",
        &xml,
        &files,
    );
    let fmu = importer::Fmu::open(&dir.0).unwrap();
    let e = fmu
        .instantiate("edited", false, false)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("resources/controller.json does not belong to modelDescription.xml"),
        "{e}"
    );
    assert!(e.contains("edited after the FMU was built"), "{e}");
}
