//! DgController's variable table, its `modelDescription.xml` and the binary's `fmi2Get*` /
//! `fmi2Set*` agree for every row (the binary is this crate's cdylib, loaded by our importer).

mod agreement;

use dg_controller::{ControllerDefaults, DEFAULTS_FILE, TABLE_FILE};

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
