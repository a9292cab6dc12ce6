//! The model of `DgController.fmu` (the binary is the crate in `fmu/`): the control law of one
//! DG (crate `controller`) as an FMI 2.0 Co-Simulation FMU. One binary serves every DG of a
//! string: the parameter `dg_index` picks the DG, and the dispatch curves of all DGs come from
//! `resources/dispatch_table.json`.
//!
//! Fidelity (parameter `fidelity`): 1 = phasor, the FMU is fed the string current `I` (RMS)
//! and its own `P`, `Q`; 2 = EMT, it is fed its own instantaneous output voltage `v` and the
//! instantaneous string current `i` and measures `P`, `Q`, `I` itself (SOGI front end).
//!
//! Outputs depend on the state only: an output read after `fmi2DoStep(t, h)` is the law's
//! output at `t + h`, computed from the inputs set before that step (held over it).
//!
//! The variable table ([`variables`], module `table`) is the single source of truth: value
//! references ([`vr`]), the runtime checks of the FMI layer, `modelDescription.xml` and its
//! GUID, the HTML documentation, the get/set dispatch and the state's parameter blocks are
//! all generated from its rows. Start values of the parameters come from
//! `resources/controller.json`, which `cascade-fmu build` writes from the microgrid
//! configuration; so the GUID, a hash of the interface including start values, changes with
//! the configuration.
//!
//! | module | what |
//! |---|---|
//! | `table` | the variable table, one row per variable, and the checks its rows name |
//! | `defaults` | `resources/`: the parameter defaults and the dispatch table |
//! | `model` | the model's fields, building the law, the step: the adapter to `controller` |
//! | `state` | the model's part of a serialized FMU state |

#![forbid(unsafe_code)]

mod defaults;
mod model;
mod state;
mod table;

pub use defaults::{ControllerDefaults, DEFAULTS_FILE, TABLE_FILE};
pub use model::DgControllerFmu;
pub use table::{variables, vr};

use model_description::builder::ModelInfo;
use model_description::FmiModelDescription;

/// Everything in the model description besides the variables.
pub fn model_info() -> ModelInfo {
    fmu_common::project_model_info::<DgControllerFmu>(
        "One DG controller of the optimal decentralised economic sharing scheme for cascaded inverters",
    )
}

/// The model description for a string's defaults.
pub fn model_description(d: &ControllerDefaults) -> Result<FmiModelDescription, String> {
    fmu_common::describe::<DgControllerFmu>(model_info(), &variables(d))
}

#[cfg(test)]
mod tests {
    use super::*;
    use design::Config;
    use fmi_export::model::{Fmi2Model, InstantiateArgs};
    use fmi_export::Logger;
    use model_description::builder::VarType;
    use std::path::{Path, PathBuf};

    fn resources(tag: &str) -> PathBuf {
        let cfg = Config::from_toml_str(include_str!("../../../examples/paper.toml")).unwrap();
        let dir =
            std::env::temp_dir().join(format!("dg-controller-test-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(TABLE_FILE), cfg.table().unwrap().to_json()).unwrap();
        std::fs::write(
            dir.join(DEFAULTS_FILE),
            ControllerDefaults::from_config(&cfg).to_json(),
        )
        .unwrap();
        dir
    }

    fn model(dir: &Path) -> DgControllerFmu {
        let args = InstantiateArgs {
            instance_name: "test",
            resource_dir: Some(dir),
            resource_location: None,
            guid: "",
            visible: false,
            logging_on: false,
        };
        DgControllerFmu::instantiate(&args, &Logger::silent("test")).unwrap()
    }

    #[test]
    fn table_file_must_be_a_small_regular_file() {
        let dir = resources("table-file");
        let log = Logger::silent("test");
        // A device would be read without end (found by the misuse suite: /dev/zero made the FMU
        // allocate until the address space was exhausted); a folder is no file either.
        std::fs::create_dir_all(dir.join("folder")).unwrap();
        for bad in ["/dev/zero", "/dev/null", "folder"] {
            let mut m = model(&dir);
            m.set_string(vr::TABLE_FILE, bad, &log).unwrap();
            let e = m.exit_initialization_mode(&log).unwrap_err();
            assert!(e.contains("not a regular file"), "{bad}: {e}");
        }
        let big = dir.join("big.json");
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(fmu_common::MAX_RESOURCE_BYTES + 1).unwrap();
        let mut m = model(&dir);
        m.set_string(vr::TABLE_FILE, "big.json", &log).unwrap();
        let e = m.exit_initialization_mode(&log).unwrap_err();
        assert!(e.contains("more than the"), "{e}");
        // The shipped table by its name still works.
        let mut m = model(&dir);
        m.set_string(vr::TABLE_FILE, TABLE_FILE, &log).unwrap();
        m.exit_initialization_mode(&log).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn start_values_and_names_come_from_the_rows() {
        let dir = resources("rows");
        let log = Logger::silent("test");
        let d = ControllerDefaults::from_json(
            &std::fs::read_to_string(dir.join(DEFAULTS_FILE)).unwrap(),
        )
        .unwrap();
        let rows = variables(&d);
        let m = model(&dir);
        // Start values are where the rows read them.
        for r in &rows {
            match r.ty {
                VarType::Real { start: Some(s), .. } => {
                    assert_eq!(m.table_get_real(r.vr), Some(s), "{}", r.name)
                }
                VarType::Integer { start: Some(s), .. } => {
                    assert_eq!(m.table_get_integer(r.vr), Some(s), "{}", r.name)
                }
                VarType::String { start: Some(s) } => {
                    assert_eq!(m.table_get_string(r.vr), Some(s), "{}", r.name)
                }
                _ => {}
            }
        }
        // A law parameter the law refuses is named by its FMI name.
        let mut m = model(&dir);
        m.set_real(vr::W_PSI, -1.0, &log).unwrap();
        let e = m.exit_initialization_mode(&log).unwrap_err();
        assert_eq!(e, "parameter w_psi: out of range");
        // Outputs and the other types have no setter.
        assert!(m.set_real(vr::F, 1.0, &log).is_err());
        assert!(m.set_integer(vr::FLAGS, 1, &log).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
