//! `cascade-fmu docs`: the variable pages of both FMUs (their `documentation/index.html`).

use super::{load_config, Failure};
use cascade_fmu::say;
use cascade_package::fmu;

pub use super::ConfigAndOut as Args;

pub fn run(a: Args) -> Result<(), Failure> {
    let cfg = load_config(&a.config)?;
    std::fs::create_dir_all(&a.out)
        .map_err(|e| Failure(format!("cannot create {}: {e}", a.out.display())))?;
    for (name, html) in [
        ("DgController.html", fmu::dg_controller_doc(&cfg)?),
        ("CascadedNetwork.html", fmu::cascaded_network_doc(&cfg)?),
    ] {
        let p = a.out.join(name);
        fmu::write_atomically(&p, html.as_bytes())?;
        say!("{}", p.display());
    }
    Ok(())
}
