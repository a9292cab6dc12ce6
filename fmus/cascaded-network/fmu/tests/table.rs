//! CascadedNetwork's variable table (its per-DG rows repeated for DG 1..=n), its
//! `modelDescription.xml` and the binary's `fmi2Get*` / `fmi2Set*` agree for every row (the
//! binary is this crate's cdylib, loaded by our importer).

#[path = "../../../dg-controller/fmu/tests/agreement/mod.rs"]
mod agreement;

use cascaded_network::{vr, NetworkDefaults, NETWORK_FILE};

#[test]
fn every_row_is_in_the_xml_and_reads_back_what_was_set() {
    let cfg =
        design::Config::from_toml_str(include_str!("../../../../examples/paper.toml")).unwrap();
    let d = NetworkDefaults::from_config(&cfg).unwrap();
    let rows = cascaded_network::variables(&d);
    // Each per-DG template once per DG, at 100·k + offset, named `<name>_k`.
    let fmu_names: Vec<&str> = rows.iter().map(|r| r.name).collect();
    for k in 1..=d.n() {
        for (name, offset) in [
            ("L_line", vr::L_LINE),
            ("v_ref", vr::V_REF_INST),
            ("v", vr::V_OUT),
        ] {
            let r = rows
                .iter()
                .find(|r| r.name == format!("{name}_{k}"))
                .unwrap();
            assert_eq!(r.vr, vr::dg(k, offset), "{}", r.name);
        }
    }
    assert_eq!(fmu_names.len(), 11 + 22 * d.n());
    let xml = model_description::to_xml(&cascaded_network::model_description(&d).unwrap()).unwrap();
    let files = [(NETWORK_FILE, d.to_json())];
    let dir = agreement::folder(
        "CascadedNetwork",
        "cascaded-network-fmu",
        "cascaded_network_fmu",
        &xml,
        &files,
    );
    let fmu = importer::Fmu::open(&dir.0).unwrap();
    agreement::rows_are_the_xml(&fmu, &rows);
    // Circuit parameters and loads must be >= 0, inputs finite.
    agreement::settable_values_round_trip(&fmu, &rows, |j| 0.5 + j as f64);
}
