//! Writing `.fmu` archives: `modelDescription.xml`, `binaries/linux64/<id>.so` (stripped, the
//! build machine's paths remapped), `resources/`, `documentation/index.html` and
//! `documentation/licenses/` ([`crate::licenses`]), zipped deterministically (sorted entries, fixed times and
//! permissions) so that the same inputs give the same bytes.

use design::Config;
use dg_controller::{ControllerDefaults, DEFAULTS_FILE, TABLE_FILE};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The cdylib of each FMU: (cargo package, library file stem, modelIdentifier).
pub const DG_CONTROLLER: (&str, &str, &str) =
    ("dg-controller-fmu", "dg_controller_fmu", "DgController");
pub const CASCADED_NETWORK: (&str, &str, &str) = (
    "cascaded-network-fmu",
    "cascaded_network_fmu",
    "CascadedNetwork",
);

/// Where the workspace that built this binary is, if it is still there.
fn workspace_root() -> Option<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    root.join("Cargo.toml").is_file().then_some(root)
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

/// The toolchain's sysroot (`rustc --print sysroot`), if rustc answers.
fn sysroot() -> Option<PathBuf> {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let out = Command::new(rustc)
        .args(["--print", "sysroot"])
        .output()
        .ok()?;
    let s = String::from_utf8(out.stdout).ok()?;
    out.status
        .success()
        .then(|| PathBuf::from(s.trim()))
        .filter(|p| p.is_absolute())
}

/// The rustflags of an FMU binary's build: the caller's (`CARGO_ENCODED_RUSTFLAGS` or
/// `RUSTFLAGS`) followed by [`remap_flags`], as `CARGO_ENCODED_RUSTFLAGS` encodes them.
fn fmu_rustflags(root: &Path) -> String {
    let mut flags: Vec<String> = match std::env::var("CARGO_ENCODED_RUSTFLAGS") {
        Ok(e) if !e.is_empty() => e.split('\x1f').map(str::to_string).collect(),
        _ => std::env::var("RUSTFLAGS")
            .map(|f| f.split_whitespace().map(str::to_string).collect())
            .unwrap_or_default(),
    };
    let root = root.canonicalize().unwrap_or_else(|_| root.to_path_buf());
    if let Some(home) = cargo_home() {
        flags.extend(remap_flags(&home, sysroot().as_deref(), &root));
    }
    flags.join("\x1f")
}

/// The release cdylib of `package`: rebuilt with cargo when the source tree is at hand (so it
/// is never stale; with the build machine's paths remapped, [`remap_flags`], and stripped by
/// the release profile), otherwise taken from beside this executable.
pub fn cdylib(package: &str, stem: &str) -> Result<PathBuf, String> {
    let file = format!("lib{stem}.so");
    if let Some(root) = workspace_root() {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let status = Command::new(&cargo)
            .args([
                "build",
                "--release",
                "--quiet",
                "-p",
                package,
                "--manifest-path",
            ])
            .arg(root.join("Cargo.toml"))
            .env_remove("RUSTFLAGS")
            .env("CARGO_ENCODED_RUSTFLAGS", fmu_rustflags(&root))
            .status();
        if let Ok(s) = status {
            if !s.success() {
                return Err(format!("`cargo build --release -p {package}` failed"));
            }
            let target = std::env::var_os("CARGO_TARGET_DIR")
                .map(PathBuf::from)
                .unwrap_or_else(|| root.join("target"));
            let p = target.join("release").join(&file);
            if p.is_file() {
                return Ok(p);
            }
            return Err(format!(
                "cargo built {package} but {} is missing",
                p.display()
            ));
        }
    }
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let p = exe.parent().map(|d| d.join(&file)).unwrap_or_default();
    if p.is_file() {
        Ok(p)
    } else {
        Err(format!(
            "the FMU binary {file} is neither buildable here nor beside {}: run `cargo build --release` in the cascade-fmu source tree",
            exe.display()
        ))
    }
}

/// `documentation/licenses/` of the binary of `package` ([`crate::licenses`]): needs the
/// source tree and cargo, as [`cdylib`] does to build it.
pub fn licenses(package: &str) -> Result<Vec<(String, Vec<u8>)>, String> {
    let root = workspace_root().ok_or_else(|| {
        format!(
            "documentation/licenses of {package} is made from `cargo metadata` of the cascade-fmu source tree, which is not at hand"
        )
    })?;
    crate::licenses::for_package(&root, package)
}

/// Zips `entries` (path in the archive, bytes) deterministically.
pub fn zip_bytes(mut entries: Vec<(String, Vec<u8>)>) -> Result<Vec<u8>, String> {
    entries.sort_by(|a, b| a.0.cmp(&b.0));
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let mut z = zip::ZipWriter::new(&mut buf);
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .last_modified_time(zip::DateTime::default())
            .unix_permissions(0o644);
        for (name, bytes) in &entries {
            z.start_file(name.as_str(), opts)
                .map_err(|e| e.to_string())?;
            z.write_all(bytes).map_err(|e| e.to_string())?;
        }
        z.finish().map_err(|e| e.to_string())?;
    }
    Ok(buf.into_inner())
}

/// Writes `bytes` to `path` through a temporary file in the same folder: a failure leaves
/// nothing half-written.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        path.file_name().and_then(|s| s.to_str()).unwrap_or("out"),
        std::process::id()
    ));
    std::fs::write(&tmp, bytes).map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("cannot write {}: {e}", path.display())
    })
}

/// `documentation/index.html` of DgController.fmu: every variable of its table.
pub fn dg_controller_doc(cfg: &Config) -> Result<String, String> {
    let defaults = ControllerDefaults::from_config(cfg)?;
    let md = dg_controller::model_description(&defaults)?;
    Ok(fmu_common::documentation_html(
        &md,
        &dg_controller::variables(&defaults),
        &format!(
            "One DG controller of the optimal decentralised economic sharing scheme for a string of {} cascaded DGs ({}). \
             Parameters take their start values from the configuration the FMU was built from; the dispatch table is in resources/{TABLE_FILE}.",
            cfg.dg.len(),
            defaults.names.join(", ")
        ),
    ))
}

/// The entries of `DgController.fmu` for a configuration and a binary.
pub fn dg_controller_entries(cfg: &Config, so: &[u8]) -> Result<Vec<(String, Vec<u8>)>, String> {
    let table = cfg.table().map_err(|e| e.to_string())?;
    let defaults = ControllerDefaults::from_config(cfg)?;
    let md = dg_controller::model_description(&defaults)?;
    let xml = model_description::to_xml(&md).map_err(|e| e.to_string())?;
    let doc = dg_controller_doc(cfg)?;
    Ok(vec![
        ("modelDescription.xml".into(), xml.into_bytes()),
        ("binaries/linux64/DgController.so".into(), so.to_vec()),
        (
            format!("resources/{TABLE_FILE}"),
            (table.to_json() + "\n").into_bytes(),
        ),
        (
            format!("resources/{DEFAULTS_FILE}"),
            (defaults.to_json() + "\n").into_bytes(),
        ),
        ("documentation/index.html".into(), doc.into_bytes()),
    ])
}

/// `documentation/index.html` of CascadedNetwork.fmu.
pub fn cascaded_network_doc(cfg: &Config) -> Result<String, String> {
    let d = cascaded_network::NetworkDefaults::from_config(cfg)?;
    let md = cascaded_network::model_description(&d)?;
    Ok(fmu_common::documentation_html(
        &md,
        &cascaded_network::variables(&d),
        &format!(
            "The cascaded string of {} DG inverters ({}) with their LC filters and lines, feeding one series R-L load; \
             phasor or EMT fidelity. Circuit values take their start values from the configuration the FMU was built from.",
            d.n(),
            d.names.join(", ")
        ),
    ))
}

/// The entries of `CascadedNetwork.fmu` for a configuration and a binary.
pub fn cascaded_network_entries(cfg: &Config, so: &[u8]) -> Result<Vec<(String, Vec<u8>)>, String> {
    let d = cascaded_network::NetworkDefaults::from_config(cfg)?;
    let md = cascaded_network::model_description(&d)?;
    let xml = model_description::to_xml(&md).map_err(|e| e.to_string())?;
    let doc = cascaded_network_doc(cfg)?;
    Ok(vec![
        ("modelDescription.xml".into(), xml.into_bytes()),
        ("binaries/linux64/CascadedNetwork.so".into(), so.to_vec()),
        (
            format!("resources/{}", cascaded_network::NETWORK_FILE),
            (d.to_json() + "\n").into_bytes(),
        ),
        ("documentation/index.html".into(), doc.into_bytes()),
    ])
}

/// The Real parameters of controller instance `i` beyond its start values: when the
/// configuration uses the DGs' units (a `"double-loop"` DG, or `line_drop_compensation`), each
/// DG's gains and line-drop compensation (`ControllerDefaults::units`); else none. `u_max` is
/// left out when it is `+∞` (its start value; JSON has no infinity).
pub fn unit_parameters(cfg: &Config, d: &ControllerDefaults, i: usize) -> Vec<(&'static str, f64)> {
    if !(fmu_common::any_double_loop(cfg) || cfg.grid.line_drop_compensation) {
        return Vec::new();
    }
    let u = &d.units[i];
    let g = &u.inner;
    let mut p = vec![
        ("kp_v", g.kp_v_a_per_v),
        ("kr_v", g.kr_v_a_per_vs),
        ("w_r", g.w_r_rad_s),
        ("kp_i", g.kp_i_v_per_a),
        ("k_ff_i", g.k_ff_i),
        ("k_ff_v", g.k_ff_v),
    ];
    if let Some(u_max) = g.u_max_v {
        p.push(("u_max", u_max));
    }
    p.extend([
        ("R_line_comp", u.r_line_comp_ohm),
        ("L_line_comp", u.l_line_comp_h),
    ]);
    p
}

/// `system.json`: n controller instances and one network, their parameters and connections.
pub fn system_json(cfg: &Config) -> Result<String, String> {
    let n = cfg.dg.len();
    let d = ControllerDefaults::from_config(cfg)?;
    let names: Vec<String> = cfg.dg.iter().map(|d| d.name.clone()).collect();
    let mut instances: Vec<serde_json::Value> = names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let mut v = serde_json::json!({
                "name": name, "fmu": "DgController.fmu", "integer_parameters": {"dg_index": i + 1}
            });
            let reals = unit_parameters(cfg, &d, i);
            if !reals.is_empty() {
                let m: serde_json::Map<String, serde_json::Value> = reals
                    .into_iter()
                    .map(|(k, x)| (k.to_string(), serde_json::json!(x)))
                    .collect();
                v["real_parameters"] = serde_json::Value::Object(m);
            }
            v
        })
        .collect();
    let connections: Vec<serde_json::Value> = cascaded_network::connections(&names, "network")
        .into_iter()
        .map(|(from, to)| serde_json::json!({"from": from, "to": to}))
        .collect();
    instances.push(serde_json::json!({"name": "network", "fmu": "CascadedNetwork.fmu"}));
    let v = serde_json::json!({
        "format": "cascade-fmu system v1",
        "description": format!(
            "{n} DgController instances in series through one CascadedNetwork; \
             the master sets network.R_load and network.L_load from the scenario"
        ),
        "instances": instances,
        "connections": connections,
        "algorithm": "gauss-seidel, instances in the order listed",
        "step_size_s": controller::SAMPLE_PERIOD_S,
    });
    Ok(serde_json::to_string_pretty(&v).expect("serialisable") + "\n")
}

/// Builds `DIR/DgController.fmu`, `DIR/CascadedNetwork.fmu`, `DIR/system.json` and
/// `DIR/microgrid.ssp`; returns the paths written. Everything is made in memory first: a
/// failure writes nothing.
pub fn build_all(cfg: &Config, out: &Path) -> Result<Vec<PathBuf>, String> {
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    let mut fmus: Vec<(String, Vec<u8>)> = Vec::new();
    for (pkg, stem, id) in [DG_CONTROLLER, CASCADED_NETWORK] {
        let so_path = cdylib(pkg, stem)?;
        let so = std::fs::read(&so_path)
            .map_err(|e| format!("cannot read {}: {e}", so_path.display()))?;
        let mut entries = if id == DG_CONTROLLER.2 {
            dg_controller_entries(cfg, &so)?
        } else {
            cascaded_network_entries(cfg, &so)?
        };
        entries.extend(licenses(pkg)?);
        let bytes = zip_bytes(entries)?;
        fmus.push((format!("resources/{id}.fmu"), bytes.clone()));
        files.push((out.join(format!("{id}.fmu")), bytes));
    }
    files.push((out.join("system.json"), system_json(cfg)?.into_bytes()));
    let ssd = crate::ssp::system_structure_of(cfg)?;
    fmus.push(("SystemStructure.ssd".into(), ssd.into_bytes()));
    files.push((out.join("microgrid.ssp"), zip_bytes(fmus)?));
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    for (path, bytes) in &files {
        write_atomically(path, bytes)?;
    }
    Ok(files.into_iter().map(|(p, _)| p).collect())
}
