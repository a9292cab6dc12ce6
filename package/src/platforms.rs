//! The platforms an FMU carries binaries for, and how each one's cdylibs are built.
//!
//! A platform is named by its `binaries/` folder (`linux64`, `win64`, `aarch64-linux`) or by a
//! Rust target triple; the folder is always derived from the triple
//! ([`fmi2::Platform::of_triple`]), never spelled here. [`TRIPLES`] are the ones this crate
//! knows how to build; [`Target::route`] finds the toolchain for one, and a missing piece is an
//! error that names the platform and what to install:
//!
//! | target | toolchain, in the order tried |
//! |---|---|
//! | the host (`cargo build`'s own target) | `cargo zigbuild --target <triple>.2.17` when `cargo-zigbuild` and zig are found (a `.so` that needs glibc 2.17, for a Linux GNU host); else plain `cargo build`, for this machine's C library, with a note |
//! | another target | the normal toolchain if it has that target's standard library (`rustup target add T`); else the toolchain in `CASCADE_FMU_CROSS_TOOLCHAIN` (a Rust toolchain with `rust-src`, e.g. Debian's `rustc-web` unpacked), with `-Zbuild-std` |
//!
//! A cross target also needs its linker: `x86_64-w64-mingw32-gcc` (Debian
//! `gcc-mingw-w64-x86-64`) for `x86_64-pc-windows-gnu`; for `aarch64-unknown-linux-gnu`, zig
//! through cargo-zigbuild (glibc 2.17, as for the host) when found, else
//! `aarch64-linux-gnu-gcc` (Debian `gcc-aarch64-linux-gnu`; the glibc of its sysroot). `.ci/platforms.sh` installs all of
//! them on Debian 12.

use fmi2::Platform;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The targets `cascade-fmu build` builds for by default, if their toolchains are found:
/// x86-64 Linux, x86-64 Windows (MinGW, a self-contained DLL), ARM64 Linux.
pub const TRIPLES: [&str; 3] = [
    "x86_64-unknown-linux-gnu",
    "x86_64-pc-windows-gnu",
    "aarch64-unknown-linux-gnu",
];

/// The glibc version a Linux GNU binary is linked against when cargo-zigbuild builds it.
pub const GLIBC_FLOOR: &str = "2.17";

/// The environment variable naming a Rust toolchain with `rust-src` for cross targets whose
/// standard library the normal toolchain lacks.
pub const CROSS_TOOLCHAIN_VAR: &str = "CASCADE_FMU_CROSS_TOOLCHAIN";

/// One platform to build for: a target triple and its FMI platform (folder, extension).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Target {
    pub triple: &'static str,
    pub platform: Platform,
}

/// How a target's cdylibs are built.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Route {
    /// `cargo build --release`, the normal toolchain's own target (this machine's C library).
    HostCargo,
    /// `cargo zigbuild --release --target <triple>.<glibc>` (the host, or a Linux GNU target
    /// whose std the normal toolchain has).
    Zigbuild,
    /// `cargo build --release --target <triple>`: the normal toolchain has the target's std.
    TargetStd,
    /// `<toolchain>/bin/cargo build --release -Zbuild-std=std,panic_unwind --target <triple>`
    /// with `RUSTC_BOOTSTRAP=1`; with `zig`, `cargo zigbuild` instead, linked by zig against
    /// glibc [`GLIBC_FLOOR`] (Linux GNU targets when cargo-zigbuild is found).
    BuildStd { toolchain: PathBuf, zig: bool },
}

/// A target with the toolchain found for it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Plan {
    pub target: Target,
    pub route: Route,
    /// The linker for a cross target (`CARGO_TARGET_<T>_LINKER`), if one is needed.
    pub linker: Option<&'static str>,
    /// What the user should know about this build (e.g. no glibc floor without zig).
    pub note: Option<String>,
}

impl Target {
    /// The target of a triple, if FMI has a folder for it.
    pub fn of_triple(triple: &'static str) -> Result<Target, String> {
        let platform = Platform::of_triple(triple)
            .ok_or_else(|| format!("target {triple}: FMI names no binaries/ folder for it"))?;
        Ok(Target { triple, platform })
    }

    /// Every target of [`TRIPLES`].
    pub fn all() -> Vec<Target> {
        TRIPLES
            .iter()
            .map(|t| Target::of_triple(t).expect("TRIPLES have FMI folders"))
            .collect()
    }

    /// The platform's name on the command line and in messages: its `binaries/` folder.
    pub fn name(&self) -> &'static str {
        self.platform.folder
    }

    /// Whether this is the platform the running program was compiled for (so plain
    /// `cargo build` makes binaries for it).
    pub fn is_host(&self) -> bool {
        Platform::host() == Some(self.platform)
    }

    /// The cdylib file of library `stem` as cargo names it on this target.
    pub fn cdylib_file(&self, stem: &str) -> String {
        let ext = self.platform.library_extension();
        if self.platform.os == "windows" {
            format!("{stem}.{ext}")
        } else {
            format!("lib{stem}.{ext}")
        }
    }

    /// The linker a cross build for this target needs, with the Debian package that has it.
    fn cross_linker(&self) -> Option<(&'static str, &'static str)> {
        if self.is_host() {
            return None;
        }
        match self.triple {
            "x86_64-pc-windows-gnu" => Some(("x86_64-w64-mingw32-gcc", "gcc-mingw-w64-x86-64")),
            "aarch64-unknown-linux-gnu" => Some(("aarch64-linux-gnu-gcc", "gcc-aarch64-linux-gnu")),
            _ => None,
        }
    }

    /// The linker flags this target's FMU binaries need: for Windows (MinGW's GNU ld), no link
    /// time in the PE header, so that the same inputs give the same DLL bytes (§6.10 of
    /// docs/design.md).
    pub fn link_flags(&self) -> &'static [&'static str] {
        if self.platform.os == "windows" && self.triple.ends_with("-gnu") {
            &["-C", "link-arg=-Wl,--no-insert-timestamp"]
        } else {
            &[]
        }
    }

    /// Finds the toolchain for this target, or says what to install.
    pub fn route(&self) -> Result<Plan, String> {
        let who = format!("platform {} ({})", self.name(), self.triple);
        if self.is_host() {
            let linux_gnu = self.platform.os == "linux" && self.triple.ends_with("-gnu");
            if linux_gnu && zigbuild_available() {
                return Ok(self.plan(Route::Zigbuild, None, None));
            }
            let note = linux_gnu.then(|| {
                format!(
                    "{}: cargo-zigbuild or zig not found, so the binary needs this machine's glibc \
                     or newer; for glibc {GLIBC_FLOOR}: `pip install ziglang` and \
                     `cargo install cargo-zigbuild`",
                    self.name()
                )
            });
            return Ok(self.plan(Route::HostCargo, None, note));
        }
        let linux_gnu = self.platform.os == "linux" && self.triple.ends_with("-gnu");
        let zig = linux_gnu && zigbuild_available();
        let route = if has_target_std(self.triple) {
            if zig {
                Route::Zigbuild
            } else {
                Route::TargetStd
            }
        } else if let Some(toolchain) = cross_toolchain()? {
            Route::BuildStd { toolchain, zig }
        } else {
            return Err(format!(
                "{who}: no Rust standard library for {t}: run `rustup target add {t}`, or set \
                 {CROSS_TOOLCHAIN_VAR} to a Rust toolchain folder with rust-src (bin/cargo, \
                 bin/rustc, lib/rustlib/src/rust/library; .ci/platforms.sh unpacks Debian's \
                 rustc-web, cargo-web and rust-web-src); or leave the platform out, e.g. \
                 --platforms {host}",
                t = self.triple,
                host = Platform::host().map(|p| p.folder).unwrap_or("linux64"),
            ));
        };
        let linker = match self.cross_linker().filter(|_| !zig) {
            Some((linker, package)) => {
                if !on_path(linker) {
                    return Err(format!(
                        "{who}: the linker {linker} is not on the PATH: install it (Debian: \
                         apt-get install {package})"
                    ));
                }
                Some(linker)
            }
            None => None,
        };
        Ok(self.plan(route, linker, None))
    }

    fn plan(&self, route: Route, linker: Option<&'static str>, note: Option<String>) -> Plan {
        Plan {
            target: self.clone(),
            route,
            linker,
            note,
        }
    }
}

/// The targets of a `--platforms` list: comma-separated folder names (`linux64`, `win64`,
/// `aarch64-linux`) or triples of [`TRIPLES`], or `all`; in the order of [`TRIPLES`], each
/// once.
pub fn parse_list(list: &str) -> Result<Vec<Target>, String> {
    let all = Target::all();
    let mut chosen = vec![false; all.len()];
    for item in list.split(',').map(str::trim) {
        if item == "all" {
            chosen.iter_mut().for_each(|c| *c = true);
            continue;
        }
        match all
            .iter()
            .position(|t| t.name() == item || t.triple == item)
        {
            Some(i) => chosen[i] = true,
            None => {
                return Err(format!(
                    "unknown platform {item:?}: the platforms are {} (or their triples {}), or all",
                    all.iter().map(|t| t.name()).collect::<Vec<_>>().join(", "),
                    TRIPLES.join(", ")
                ))
            }
        }
    }
    Ok(all
        .into_iter()
        .zip(chosen)
        .filter_map(|(t, c)| c.then_some(t))
        .collect())
}

/// The plans of `targets`: every one's toolchain, or the first missing one's error.
pub fn plan_all(targets: &[Target]) -> Result<Vec<Plan>, String> {
    targets.iter().map(Target::route).collect()
}

/// The plans of every target in [`TRIPLES`] whose toolchain is found, and the reasons the
/// others are left out (what `cascade-fmu build` does without `--platforms`).
pub fn plan_available() -> (Vec<Plan>, Vec<String>) {
    let mut plans = Vec::new();
    let mut skipped = Vec::new();
    for t in Target::all() {
        match t.route() {
            Ok(p) => plans.push(p),
            Err(e) => skipped.push(e),
        }
    }
    (plans, skipped)
}

/// The plan for the machine this runs on with the normal toolchain only (`demo`, `simulate`,
/// `bench`: FMUs to run here).
pub fn plan_host() -> Result<Plan, String> {
    let host = Platform::host().ok_or_else(|| {
        format!(
            "this machine ({} {}) has no FMI binaries/ folder",
            std::env::consts::ARCH,
            std::env::consts::OS
        )
    })?;
    let target = Target::all()
        .into_iter()
        .find(|t| t.platform == host)
        .ok_or_else(|| format!("no FMU build is defined for {}", host.folder))?;
    Ok(Plan {
        target,
        route: Route::HostCargo,
        linker: None,
        note: None,
    })
}

/// Whether `program` is an executable file in a folder of `PATH` (or a path to one).
fn on_path(program: &str) -> bool {
    let p = Path::new(program);
    if p.components().count() > 1 {
        return p.is_file();
    }
    std::env::var_os("PATH")
        .is_some_and(|path| std::env::split_paths(&path).any(|d| d.join(program).is_file()))
}

/// Whether `cargo zigbuild` can run: the subcommand and a zig (on the PATH, or the `ziglang`
/// Python package, which cargo-zigbuild also finds).
fn zigbuild_available() -> bool {
    let runs = |cmd: &mut Command| {
        cmd.stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
    };
    on_path("cargo-zigbuild")
        && (runs(Command::new("zig").arg("version"))
            || runs(Command::new("python3").args(["-m", "ziglang", "version"])))
}

/// The normal toolchain's `rustc`.
fn rustc() -> String {
    std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into())
}

/// Whether the normal toolchain has the standard library for `triple`.
fn has_target_std(triple: &str) -> bool {
    let Ok(out) = Command::new(rustc())
        .args(["--print", "target-libdir", "--target", triple])
        .output()
    else {
        return false;
    };
    let dir = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    out.status.success()
        && std::fs::read_dir(&dir).is_ok_and(|rd| {
            rd.flatten().any(|e| {
                let n = e.file_name();
                let n = n.to_string_lossy();
                n.starts_with("libstd-") && n.ends_with(".rlib")
            })
        })
}

/// The toolchain of [`CROSS_TOOLCHAIN_VAR`], checked: `None` if the variable is unset.
fn cross_toolchain() -> Result<Option<PathBuf>, String> {
    let Some(dir) = std::env::var_os(CROSS_TOOLCHAIN_VAR).filter(|d| !d.is_empty()) else {
        return Ok(None);
    };
    let dir = PathBuf::from(dir);
    for need in ["bin/cargo", "bin/rustc", "lib/rustlib/src/rust/library/std"] {
        if !dir.join(need).exists() {
            return Err(format!(
                "{CROSS_TOOLCHAIN_VAR}={}: {need} is missing (a Rust toolchain folder with \
                 rust-src is needed)",
                dir.display()
            ));
        }
    }
    Ok(Some(dir))
}

/// The `--remap-path-prefix` flags that keep the build machine's paths out of a binary: the
/// cargo home (registry sources, git checkouts), the toolchain's sysroot (its `rust-src`) and
/// the workspace, each to a fixed name. Absolute paths only; later flags win in rustc.
pub fn remap_flags(cargo_home: &Path, sysroot: Option<&Path>, workspace: &Path) -> Vec<String> {
    let mut flags = Vec::new();
    let mut remap = |from: &Path, to: &str| {
        if from.is_absolute() {
            flags.push(format!("--remap-path-prefix={}={to}", from.display()));
        }
    };
    remap(workspace, "/cascade-fmu");
    if let Some(s) = sysroot {
        remap(s, "/rustc-sysroot");
    }
    remap(
        &cargo_home.join("registry").join("src"),
        "/cargo/registry/src",
    );
    remap(
        &cargo_home.join("git").join("checkouts"),
        "/cargo/git/checkouts",
    );
    flags
}

/// Where cargo keeps its registry: `CARGO_HOME`, else `~/.cargo`.
fn cargo_home() -> Option<PathBuf> {
    std::env::var_os("CARGO_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cargo")))
}

/// The normal toolchain's sysroot (`rustc --print sysroot`), if rustc answers.
fn sysroot() -> Option<PathBuf> {
    let out = Command::new(rustc())
        .args(["--print", "sysroot"])
        .output()
        .ok()?;
    let s = String::from_utf8(out.stdout).ok()?;
    out.status
        .success()
        .then(|| PathBuf::from(s.trim()))
        .filter(|p| p.is_absolute())
}

/// The rustflags of an FMU binary's build for `target`: the caller's
/// (`CARGO_ENCODED_RUSTFLAGS` or `RUSTFLAGS`), then [`Target::link_flags`], then
/// [`remap_flags`] for the toolchain at `sysroot`, as `CARGO_ENCODED_RUSTFLAGS` encodes them.
/// (Setting it overrides any `target.<triple>.rustflags` of a cargo configuration: the flags
/// an FMU needs are all here.)
fn fmu_rustflags(target: &Target, root: &Path, sysroot: Option<&Path>) -> String {
    let mut flags: Vec<String> = match std::env::var("CARGO_ENCODED_RUSTFLAGS") {
        Ok(e) if !e.is_empty() => e.split('\x1f').map(str::to_string).collect(),
        _ => std::env::var("RUSTFLAGS")
            .map(|f| f.split_whitespace().map(str::to_string).collect())
            .unwrap_or_default(),
    };
    flags.extend(target.link_flags().iter().map(|f| f.to_string()));
    let root = root.canonicalize().unwrap_or_else(|_| root.to_path_buf());
    if let Some(home) = cargo_home() {
        flags.extend(remap_flags(&home, sysroot, &root));
    }
    flags.join("\x1f")
}

/// Builds the cdylibs `packages` for `plan` in the workspace at `root` and returns the
/// folder cargo writes them to. `log` gets one line per build, before it starts.
pub fn build(
    plan: &Plan,
    root: &Path,
    packages: &[&str],
    log: &mut dyn FnMut(String),
) -> Result<PathBuf, String> {
    let target_dir = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let t = &plan.target;
    let normal_cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd;
    let out;
    let how;
    match &plan.route {
        Route::HostCargo => {
            cmd = Command::new(&normal_cargo);
            cmd.args(["build", "--release", "--quiet"]);
            out = target_dir.join("release");
            how = "cargo build".to_string();
        }
        Route::Zigbuild => {
            // The host, or a target whose std the normal toolchain has.
            let zt = format!("{}.{GLIBC_FLOOR}", t.triple);
            cmd = Command::new(&normal_cargo);
            cmd.args(["zigbuild", "--release", "--quiet", "--target", &zt]);
            // zig and cargo-zigbuild keep their caches under XDG_CACHE_HOME: inside the
            // build's target folder, not the user's home.
            cmd.env("XDG_CACHE_HOME", target_dir.join("zig-cache"));
            out = target_dir.join(t.triple).join("release");
            how = format!("cargo zigbuild, glibc {GLIBC_FLOOR}");
        }
        Route::TargetStd => {
            cmd = Command::new(&normal_cargo);
            cmd.args(["build", "--release", "--quiet", "--target", t.triple]);
            out = target_dir.join(t.triple).join("release");
            how = "cargo build --target".to_string();
        }
        Route::BuildStd { toolchain, zig } => {
            cmd = Command::new(toolchain.join("bin/cargo"));
            let zt = format!("{}.{GLIBC_FLOOR}", t.triple);
            if *zig {
                cmd.args(["zigbuild", "--target", &zt]);
                cmd.env("XDG_CACHE_HOME", target_dir.join("zig-cache"));
            } else {
                cmd.args(["build", "--target", t.triple]);
            }
            cmd.args(["--release", "--quiet", "-Zbuild-std=std,panic_unwind"]);
            cmd.env("RUSTC", toolchain.join("bin/rustc"))
                .env("RUSTC_BOOTSTRAP", "1")
                .env_remove("RUSTUP_TOOLCHAIN")
                .env_remove("RUSTDOC");
            // An unpacked toolchain's own libraries (rustup: lib/; Debian: lib/<multiarch>/).
            let mut libs = vec![
                toolchain.join("lib"),
                toolchain.join(format!("lib/{}-linux-gnu", std::env::consts::ARCH)),
            ];
            if let Some(old) = std::env::var_os("LD_LIBRARY_PATH") {
                libs.extend(std::env::split_paths(&old));
            }
            cmd.env(
                "LD_LIBRARY_PATH",
                std::env::join_paths(libs).map_err(|e| e.to_string())?,
            );
            out = target_dir.join(t.triple).join("release");
            how = format!(
                "{} {}, -Zbuild-std{}",
                toolchain.join("bin/cargo").display(),
                if *zig { "zigbuild" } else { "build" },
                if *zig {
                    format!(", glibc {GLIBC_FLOOR}")
                } else {
                    String::new()
                }
            );
        }
    }
    if let Some(linker) = plan.linker {
        let var = format!(
            "CARGO_TARGET_{}_LINKER",
            t.triple.to_uppercase().replace(['-', '.'], "_")
        );
        if std::env::var_os(&var).is_none() {
            cmd.env(var, linker);
        }
    }
    let toolchain_sysroot = match &plan.route {
        Route::BuildStd { toolchain, .. } => Some(toolchain.clone()),
        _ => sysroot(),
    };
    cmd.env_remove("RUSTFLAGS").env(
        "CARGO_ENCODED_RUSTFLAGS",
        fmu_rustflags(t, root, toolchain_sysroot.as_deref()),
    );
    for p in packages {
        cmd.args(["-p", p]);
    }
    cmd.arg("--manifest-path").arg(root.join("Cargo.toml"));
    log(format!("{} ({}): {how}", t.name(), t.triple));
    let status = cmd
        .status()
        .map_err(|e| format!("platform {}: cannot run {how}: {e}", t.name()))?;
    if !status.success() {
        return Err(format!(
            "platform {} ({}): {how} of {} failed",
            t.name(),
            t.triple,
            packages.join(", ")
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_folders_of_the_triples() {
        let names: Vec<_> = Target::all().iter().map(Target::name).collect();
        assert_eq!(names, ["linux64", "win64", "aarch64-linux"]);
        let t = Target::of_triple("x86_64-pc-windows-gnu").unwrap();
        assert_eq!(t.cdylib_file("dg_controller_fmu"), "dg_controller_fmu.dll");
        let t = Target::of_triple("aarch64-unknown-linux-gnu").unwrap();
        assert_eq!(
            t.cdylib_file("dg_controller_fmu"),
            "libdg_controller_fmu.so"
        );
    }

    #[test]
    fn lists_by_folder_or_triple_in_a_fixed_order() {
        let names =
            |l: &str| -> Vec<&str> { parse_list(l).unwrap().iter().map(Target::name).collect() };
        assert_eq!(names("linux64"), ["linux64"]);
        assert_eq!(names("win64,linux64"), ["linux64", "win64"]);
        assert_eq!(
            names("aarch64-unknown-linux-gnu, win64,win64"),
            ["win64", "aarch64-linux"]
        );
        assert_eq!(names("all"), ["linux64", "win64", "aarch64-linux"]);
        let e = parse_list("linux64,darwin64").unwrap_err();
        assert!(e.contains("\"darwin64\"") && e.contains("win64"), "{e}");
        assert!(parse_list("").is_err());
    }

    #[test]
    fn the_host_builds_with_the_normal_toolchain() {
        if Platform::host().is_some_and(|p| p.folder == "linux64") {
            let p = plan_host().unwrap();
            assert_eq!(p.route, Route::HostCargo);
            assert_eq!(p.target.name(), "linux64");
            // linux64 always has a route here: zigbuild, or plain cargo with a note.
            let p = parse_list("linux64").unwrap()[0].route().unwrap();
            assert!(matches!(p.route, Route::Zigbuild | Route::HostCargo));
            assert_eq!(p.note.is_some(), p.route == Route::HostCargo);
        }
    }

    #[test]
    fn a_missing_cross_toolchain_names_the_platform_and_what_to_install() {
        // A target no toolchain here has: riscv is unknown to FMI, so use a known one and
        // point the cross toolchain at nothing.
        let t = Target::of_triple("aarch64-unknown-linux-gnu").unwrap();
        if t.is_host() || has_target_std(t.triple) {
            return;
        }
        let old = std::env::var_os(CROSS_TOOLCHAIN_VAR);
        if old.is_none() {
            let e = t.route().unwrap_err();
            assert!(e.contains("aarch64-linux"), "{e}");
            assert!(
                e.contains("rustup target add aarch64-unknown-linux-gnu"),
                "{e}"
            );
            assert!(e.contains(CROSS_TOOLCHAIN_VAR), "{e}");
        }
    }
}
