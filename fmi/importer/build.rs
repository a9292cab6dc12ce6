//! Compiles the C-variadic FMI logger shim (see `csrc/logger_shim.c`).

fn main() {
    println!("cargo:rerun-if-changed=csrc/logger_shim.c");
    cc::Build::new()
        .file("csrc/logger_shim.c")
        .warnings(true)
        .extra_warnings(true)
        .compile("cascade_importer_logger_shim");
}
