//! Compiles the C-variadic FMI logger shim (see `csrc/logger_shim.c`).

fn main() {
    println!("cargo:rerun-if-changed=csrc/logger_shim.c");
    let mut build = cc::Build::new();
    build
        .file("csrc/logger_shim.c")
        .warnings(true)
        .extra_warnings(true);
    // MinGW: the C99 vsnprintf (the length a message needs), not msvcrt's _vsnprintf, which
    // returns -1 for a message longer than the buffer.
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let env = std::env::var("CARGO_CFG_TARGET_ENV").unwrap_or_default();
    if os == "windows" && env == "gnu" {
        build.define("__USE_MINGW_ANSI_STDIO", "1");
    }
    build.compile("cascade_importer_logger_shim");
}
