//! The `DgController.fmu` binary: every FMI 2.0 Co-Simulation function, exported over the
//! `dg-controller` model by the FMI layer. Nothing else lives here, so that the model crate
//! can be linked into other programs without exporting `fmi2*` symbols.

fmi_export::export_fmi2!(dg_controller::DgControllerFmu);
