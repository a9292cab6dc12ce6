//! The packages of the system for a configuration: `DgController.fmu` and
//! `CascadedNetwork.fmu` ([`fmu`]: FMI 2.0 archives zipped deterministically, the same inputs
//! giving the same bytes), `system.json` (the instances and connections our master runs) and
//! `microgrid.ssp` ([`ssp`]: SSP 1.0, for libcosim, `fmpy.ssp` and OMSimulator). [`fmu::build_for`] writes
//! them all with binaries for the platforms of [`platforms`] (`cascade-fmu build --platforms`),
//! [`fmu::build_all`] with this machine's only (`demo`, `simulate`, `bench`). [`licenses`]: each
//! FMU's `documentation/licenses/`, from `cargo metadata`.

#![forbid(unsafe_code)]

pub mod fmu;
pub mod licenses;
pub mod platforms;
pub mod ssp;
