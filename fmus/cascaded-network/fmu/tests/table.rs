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

/// The paper's CascadedNetwork in a fresh folder, its rows and the loaded FMU.
fn paper() -> (
    agreement::Folder,
    Vec<model_description::builder::VarDef>,
    importer::Fmu,
) {
    let cfg =
        design::Config::from_toml_str(include_str!("../../../../examples/paper.toml")).unwrap();
    let d = NetworkDefaults::from_config(&cfg).unwrap();
    let rows = cascaded_network::variables(&d);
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
    (dir, rows, fmu)
}

// Found in an FMI 2.0.4 review: the InitialUnknowns carried no `dependencies`, and the
// outputs read 0.0 in Initialization Mode (so no Known changed them).
#[test]
fn initial_outputs_depend_on_what_they_declare() {
    let (_dir, rows, fmu) = paper();
    let measured = agreement::initial_dependencies_are_measured(
        &fmu,
        &rows,
        &[
            &[("fidelity", 1)],
            &[("fidelity", 2)],
            &[
                ("fidelity", 1),
                ("source_1", 2),
                ("source_2", 2),
                ("source_3", 2),
            ],
        ],
    );
    let effective: Vec<_> = measured.iter().filter(|(_, c)| !c.is_empty()).collect();
    let none: Vec<_> = measured
        .iter()
        .filter(|(_, c)| c.is_empty())
        .map(|(k, _)| k)
        .collect();
    eprintln!(
        "CascadedNetwork: {} of {} Knowns change some initial output; none: {none:?}",
        effective.len(),
        measured.len()
    );
    // The string's current: every DG's command and the load.
    for k in ["R_load", "V_ref_1", "V_ref_3", "theta_2", "L_line_1"] {
        assert!(
            effective
                .iter()
                .any(|(n, c)| n == k && c.iter().any(|o| o == "I")),
            "{k}"
        );
    }
}

// Found in an FMI 2.0.4 review: `fmi2SetReal(L_load = -0.1)` was refused but L_load declared
// no `min`.
#[test]
fn declared_ranges_are_the_accepted_ranges() {
    let (_dir, rows, fmu) = paper();
    let tried = agreement::declared_ranges_are_accepted(
        &fmu,
        &rows,
        // A filter capacitor needs a filter inductor: L_f_k = 0 with C_f_k = 0; and a double
        // loop (source_k = 2, the default) needs both: the source is then the command
        // (source_k = 1).
        |inst, r| {
            let k = r
                .name
                .strip_prefix("L_f_")
                .or_else(|| r.name.strip_prefix("C_f_"));
            if let Some(k) = k {
                let source = fmu.integer_vr(&format!("source_{k}")).unwrap();
                inst.set_integer(&[source], &[1]).unwrap();
            }
            if let Some(k) = r.name.strip_prefix("L_f_") {
                let c_f = fmu.real_vr(&format!("C_f_{k}")).unwrap();
                inst.set_real(&[c_f], &[0.0]).unwrap();
            }
        },
        &["V_ref_", "theta_", "omega_", "v_ref_"],
    );
    eprintln!("CascadedNetwork: {tried} values at and outside the declared ranges");
}

/// The units a tool may show the values in (FMI 2.0 `<DisplayUnit>`), under the units the rows
/// use.
#[test]
fn units_offer_display_units() {
    let (_dir, _rows, fmu) = paper();
    let units = &fmu.model_description().unit_definitions.units;
    let display = |unit: &str, name: &str| {
        units
            .iter()
            .find(|u| u.name == unit)
            .and_then(|u| u.display_units.iter().find(|d| d.name == name))
            .map(|d| d.factor)
    };
    assert_eq!(display("rad", "deg"), Some(180.0 / std::f64::consts::PI));
    assert_eq!(display("H", "mH"), Some(1e3));
    assert_eq!(display("F", "uF"), Some(1e6));
    assert_eq!(display("W", "kW"), Some(1e-3));
}
