//! What the network's integration tests share: a resource folder with the paper's network
//! description, and an instance of the model made as the FMI layer makes it.

use cascaded_network::{CascadedNetworkFmu, NetworkDefaults, NETWORK_FILE};
use fmi_export::model::{Fmi2Model, InstantiateArgs};
use fmi_export::{Kind, Logger};

/// A fresh folder (per test binary and `tag`) holding `examples/paper.toml`'s network file,
/// and the defaults written to it.
pub fn resources(tag: &str) -> (std::path::PathBuf, NetworkDefaults) {
    let cfg =
        design::Config::from_toml_str(include_str!("../../../../examples/paper.toml")).unwrap();
    let dir = std::env::temp_dir().join(format!("cn-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let d = NetworkDefaults::from_config(&cfg).unwrap();
    std::fs::write(dir.join(NETWORK_FILE), d.to_json()).unwrap();
    (dir, d)
}

/// The model instantiated from `dir` as `kind`, logging nowhere.
pub fn instance(dir: &std::path::Path, kind: Kind) -> CascadedNetworkFmu {
    let args = InstantiateArgs {
        instance_name: "t",
        resource_dir: Some(dir),
        resource_location: None,
        guid: "",
        visible: false,
        logging_on: false,
        kind,
    };
    CascadedNetworkFmu::instantiate(&args, &Logger::silent("t")).unwrap()
}
