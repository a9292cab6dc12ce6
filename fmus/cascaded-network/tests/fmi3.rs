//! The FMI 3.0 description of `CascadedNetwork.fmu` from the same table as the FMI 2.0 one
//! (one table, two descriptions): each per-DG row template is one array `X` at copy 1's value
//! reference `100 + offset`, sized by the `UInt64` constant `n` (FMI 2.0: scalars `X_k` at
//! `100·k + offset`). With `MD_EXPORT_DIR` set, the test also writes both descriptions of the
//! paper's string there (`CascadedNetwork.fmi2.xml`, `CascadedNetwork.fmi3.xml`) for xmllint
//! and fmpy (`.ci/fmi3_check.sh`).

use cascaded_network::{model_description, model_description_fmi3, variables, vr, NetworkDefaults};
use model_description::fmi3;

fn defaults(toml: &str) -> NetworkDefaults {
    NetworkDefaults::from_config(&design::Config::from_toml_str(toml).unwrap()).unwrap()
}

#[test]
fn the_fmi3_description_holds_the_table() {
    for (toml, n) in [
        (include_str!("../../../examples/paper.toml"), 3),
        (include_str!("../../../examples/paper-experiment.toml"), 2),
    ] {
        let d = defaults(toml);
        assert_eq!(d.n(), n);
        let vars = variables(&d);
        let md2 = model_description(&d).unwrap();
        let md3 = model_description_fmi3(&d).unwrap();
        fmu_common::fmi3_matches_table(&vars, &md2, &md3).unwrap();
        // every value reference of the table is below 100·(n + 1), far from time's
        assert!(vars.iter().all(|v| v.vr < vr::dg(n + 1, 0)));
        // one array per template, at copy 1's value reference, none at the other copies'
        let v_ref = md3.variable(vr::dg(1, vr::V_REF)).unwrap();
        assert_eq!(v_ref.name, "V_ref");
        assert_eq!(
            v_ref.description.as_deref(),
            Some("phasor: RMS amplitude of the inverter voltage")
        );
        assert_eq!(
            v_ref.dimensions,
            [fmi3::Dimension::sized_by(
                fmi3::arrays::SIZE_VALUE_REFERENCE
            )]
        );
        assert_eq!(v_ref.ty.start_len(), n);
        assert!(md3.variable(vr::dg(n, vr::V_REF)).is_none());
        assert!(md3.variable_named(&format!("V_ref_{n}")).is_none());
        let size = md3.variable_named("n").unwrap();
        assert_eq!(
            size.ty,
            fmi3::VariableType::UInt64(fmi3::IntVariable {
                start: vec![n as u64],
                ..Default::default()
            })
        );
        // 22 templates (18 parameters and inputs, 4 outputs), no description names a DG
        let arrays: Vec<_> = md3.variables().iter().filter(|v| v.is_array()).collect();
        assert_eq!(arrays.len(), 22);
        assert!(arrays
            .iter()
            .all(|v| !v.description.as_deref().unwrap_or("").contains("DG ")));
        assert_eq!(md3.variables().len(), 2 + 11 + 22);
        assert_ne!(md3.instantiation_token, md2.guid);
        let xml = fmi3::to_xml(&md3).unwrap();
        assert_eq!(fmi3::from_xml(&xml).unwrap(), md3);
        assert_eq!(
            fmi3::to_xml(&model_description_fmi3(&d).unwrap()).unwrap(),
            xml
        );
        let cs = md3.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, "CascadedNetwork");
        assert!(cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state);
        // every output is an initial unknown depending on the parameters and inputs
        let ms = &md3.model_structure;
        assert_eq!(ms.outputs.len(), ms.initial_unknowns.len());
        assert!(ms
            .initial_unknowns
            .iter()
            .all(|u| u.dependencies.as_ref().is_some_and(|d| !d.is_empty())));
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
        format!("{dir}/CascadedNetwork.fmi2.xml"),
        model_description::to_xml(&md2).unwrap(),
    )
    .unwrap();
    std::fs::write(
        format!("{dir}/CascadedNetwork.fmi3.xml"),
        fmi3::to_xml(&md3).unwrap(),
    )
    .unwrap();
    for (name, xml) in [
        (
            "CascadedNetwork.me.fmi2.xml",
            model_description::to_xml(&cascaded_network::model_description_me(&d).unwrap())
                .unwrap(),
        ),
        (
            "CascadedNetwork.me.fmi3.xml",
            fmi3::to_xml(&cascaded_network::model_description_me_fmi3(&d).unwrap()).unwrap(),
        ),
    ] {
        std::fs::write(format!("{dir}/{name}"), xml).unwrap();
    }
}

/// The Model Exchange description: `<ModelExchange>` only, the Co-Simulation table plus 17
/// states and their derivatives (three DGs with capacitors), another GUID; the FMI 3.0 one
/// from it with the states' derivatives as `<ContinuousStateDerivative>`.
#[test]
fn the_model_exchange_description() {
    let d = defaults(include_str!("../../../examples/paper.toml"));
    let cs = model_description(&d).unwrap();
    let me = cascaded_network::model_description_me(&d).unwrap();
    assert_ne!(cs.guid, me.guid);
    assert!(me.co_simulation.is_none() && me.model_exchange.is_some());
    assert!(
        me.model_exchange
            .as_ref()
            .unwrap()
            .provides_directional_derivative
    );
    let states = me
        .variables()
        .iter()
        .filter(|v| v.name.starts_with("x_"))
        .count();
    assert_eq!(states, 17);
    assert_eq!(me.model_structure.derivatives.unknowns.len(), 17);
    assert_eq!(me.variables().len(), cs.variables().len() + 34);
    let xml = model_description::to_xml(&me).unwrap();
    assert_eq!(model_description::from_xml(&xml).unwrap(), me);
    let me3 = cascaded_network::model_description_me_fmi3(&d).unwrap();
    let vars = cascaded_network::me::variables_me(&d).unwrap();
    fmu_common::fmi3_matches_table(&vars, &me, &me3).unwrap();
    assert_ne!(me3.instantiation_token, me.guid);
    assert_eq!(me3.model_structure.continuous_state_derivatives.len(), 17);
    // the derivatives depend on whole arrays: v_ref (vr 113) and omega (112), not on copies
    let deps: Vec<u32> = me3
        .model_structure
        .continuous_state_derivatives
        .iter()
        .flat_map(|u| u.dependencies.clone().unwrap_or_default())
        .collect();
    assert!(deps.contains(&vr::dg(1, vr::V_REF_INST)));
    assert!(!deps.iter().any(|&k| (200..400).contains(&k)));
    assert_eq!(me3.variables().iter().filter(|v| v.is_array()).count(), 22);
    fmi3::to_xml(&me3).unwrap();
}
