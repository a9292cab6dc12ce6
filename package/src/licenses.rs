//! `documentation/licenses/` of an FMU: the licence notices of everything its binary links
//! statically, generated from `cargo metadata` (no list kept by hand):
//!
//! - every crate in the binary's normal dependency graph for the host platform (build
//!   dependencies and proc-macros run at build time only and are left out), with the licence
//!   files its package ships (`LICENSE*`, `LICENCE*`, `COPYING*`, `NOTICE*`, `COPYRIGHT*`,
//!   its `license-file`), read from cargo's registry sources; a package that ships none gets
//!   the SPDX texts of its `license` expression from the toolchain;
//! - the Rust standard library: the toolchain's `share/doc/rust/COPYRIGHT-library.html` (std and
//!   its own dependencies) with the licence texts it names (`share/doc/rust/licenses/`);
//! - our own workspace crates: their `license` expression, with its SPDX texts (the holder
//!   filled in from the workspace's `authors`) in one folder, `cascade-fmu/`.
//!
//! `README.txt` lists them all (name, version, licence, files). Everything is sorted and read
//! from files fixed by `Cargo.lock` and the toolchain, so the archive stays byte-reproducible,
//! and no path of the build machine is written.

use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

/// A package linked into the binary.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct Linked {
    pub name: String,
    pub version: String,
    /// The SPDX expression (`license`), or `license-file`'s name, or "unknown".
    pub license: String,
    /// A workspace member (ours), not a registry package.
    pub ours: bool,
    /// The package's folder (its `Cargo.toml`'s).
    pub dir: PathBuf,
    pub license_file: Option<String>,
}

/// The packages a cargo package's binary links, from `cargo metadata --format-version 1`
/// output (`json`) for one platform: the normal-dependency closure of `package`, itself
/// included, without proc-macro crates; sorted by name and version.
pub fn linked_packages(json: &str, package: &str) -> Result<Vec<Linked>, String> {
    let v: Value = serde_json::from_str(json).map_err(|e| format!("cargo metadata: {e}"))?;
    let packages = v["packages"]
        .as_array()
        .ok_or("cargo metadata: no packages")?;
    let by_id: BTreeMap<&str, &Value> = packages
        .iter()
        .filter_map(|p| Some((p["id"].as_str()?, p)))
        .collect();
    let members: BTreeSet<&str> = v["workspace_members"]
        .as_array()
        .map(|m| m.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    let nodes: BTreeMap<&str, &Value> = v["resolve"]["nodes"]
        .as_array()
        .ok_or("cargo metadata: no resolve graph")?
        .iter()
        .filter_map(|n| Some((n["id"].as_str()?, n)))
        .collect();
    let root = packages
        .iter()
        .find(|p| p["name"] == package && members.contains(p["id"].as_str().unwrap_or("")))
        .and_then(|p| p["id"].as_str())
        .ok_or_else(|| format!("cargo metadata: no workspace package {package}"))?;
    let is_proc_macro = |p: &Value| {
        p["targets"].as_array().is_some_and(|ts| {
            ts.iter().any(|t| {
                t["kind"]
                    .as_array()
                    .is_some_and(|k| k.iter().any(|k| k == "proc-macro"))
            })
        })
    };
    let mut seen: BTreeSet<&str> = BTreeSet::new();
    let mut todo = vec![root];
    while let Some(id) = todo.pop() {
        if !seen.insert(id) {
            continue;
        }
        let Some(node) = nodes.get(id) else { continue };
        for d in node["deps"].as_array().into_iter().flatten() {
            let normal = d["dep_kinds"]
                .as_array()
                .is_some_and(|ks| ks.iter().any(|k| k["kind"].is_null()));
            let Some(pkg) = d["pkg"].as_str() else {
                continue;
            };
            if normal && by_id.get(pkg).is_some_and(|p| !is_proc_macro(p)) {
                todo.push(pkg);
            }
        }
    }
    let mut out = Vec::new();
    for id in seen {
        let p = by_id[id];
        let manifest = PathBuf::from(p["manifest_path"].as_str().unwrap_or(""));
        let license_file = p["license_file"].as_str().map(str::to_string);
        out.push(Linked {
            name: p["name"].as_str().unwrap_or("").to_string(),
            version: p["version"].as_str().unwrap_or("").to_string(),
            license: p["license"]
                .as_str()
                .map(str::to_string)
                .or_else(|| license_file.clone())
                .unwrap_or_else(|| "unknown".into()),
            ours: members.contains(id),
            dir: manifest.parent().map(Path::to_path_buf).unwrap_or_default(),
            license_file,
        });
    }
    out.sort();
    Ok(out)
}

/// Whether a file in a package's folder is a licence notice.
fn is_notice(name: &str) -> bool {
    let u = name.to_ascii_uppercase();
    [
        "LICENSE",
        "LICENCE",
        "COPYING",
        "NOTICE",
        "COPYRIGHT",
        "UNLICENSE",
    ]
    .iter()
    .any(|p| u.starts_with(p))
}

/// The SPDX identifiers of a licence expression ("MIT OR Apache-2.0" -> MIT, Apache-2.0).
fn spdx_ids(expr: &str) -> Vec<&str> {
    expr.split(|c: char| c.is_whitespace() || c == '(' || c == ')' || c == '/')
        .filter(|w| !w.is_empty() && !["OR", "AND", "WITH"].contains(w))
        .collect()
}

/// The toolchain's licence documents: `share/doc/rust/` of `sysroot`.
pub struct Toolchain {
    /// `COPYRIGHT-library.html`, if the toolchain has it.
    pub copyright_library: Option<Vec<u8>>,
    /// `licenses/<SPDX id>.txt`, by id.
    pub texts: BTreeMap<String, Vec<u8>>,
}

impl Toolchain {
    pub fn read(sysroot: &Path) -> Toolchain {
        let doc = sysroot.join("share").join("doc").join("rust");
        let mut texts = BTreeMap::new();
        if let Ok(rd) = std::fs::read_dir(doc.join("licenses")) {
            for e in rd.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                if let (Some(id), Ok(bytes)) = (name.strip_suffix(".txt"), std::fs::read(e.path()))
                {
                    texts.insert(id.to_string(), bytes);
                }
            }
        }
        Toolchain {
            copyright_library: std::fs::read(doc.join("COPYRIGHT-library.html")).ok(),
            texts,
        }
    }
}

/// The entries of `documentation/licenses/` for the linked packages and the toolchain.
pub fn entries(
    linked: &[Linked],
    toolchain: &Toolchain,
    rustc_version: &str,
) -> Result<Vec<(String, Vec<u8>)>, String> {
    const DIR: &str = "documentation/licenses";
    const OURS: &str = "cascade-fmu";
    let mut files: BTreeMap<String, Vec<u8>> = BTreeMap::new();
    let mut index = String::from(
        "Licence notices of the software this FMU's binary contains (statically linked), \
         generated from `cargo metadata` by cascade-fmu build.\n\
         Each folder holds the licence files the package ships; a package that ships none, \
         and our own code, have the SPDX texts of their licence.\n\n",
    );
    let spdx = |ids: &[&str], folder: &str, files: &mut BTreeMap<String, Vec<u8>>| {
        let mut names = Vec::new();
        for id in ids {
            if let Some(t) = toolchain.texts.get(*id) {
                let name = format!("{folder}/{id}.txt");
                files.insert(format!("{DIR}/{name}"), t.clone());
                names.push(name);
            }
        }
        names
    };
    let std_folder = "rust-std";
    let mut std_files = Vec::new();
    match &toolchain.copyright_library {
        Some(html) => {
            let name = format!("{std_folder}/COPYRIGHT-library.html");
            files.insert(format!("{DIR}/{name}"), html.clone());
            std_files.push(name);
            let text = String::from_utf8_lossy(html);
            let named: Vec<&str> = toolchain
                .texts
                .keys()
                .map(String::as_str)
                .filter(|id| text.contains(id))
                .collect();
            std_files.extend(spdx(&named, std_folder, &mut files));
        }
        None => std_files.extend(spdx(&["MIT", "Apache-2.0"], std_folder, &mut files)),
    }
    index.push_str(&format!(
        "rust-std: the Rust standard library (core, alloc, std and their dependencies), MIT OR \
         Apache-2.0 with the exceptions COPYRIGHT-library.html lists (these files from \
         {rustc_version}; a platform built by another toolchain links that toolchain's \
         standard library, under the same licences)\n    {}\n",
        std_files.join("\n    ")
    ));
    for p in linked {
        let folder = format!("{}-{}", p.name, p.version);
        let mut names = Vec::new();
        if !p.ours {
            let mut found: Vec<(String, PathBuf)> = Vec::new();
            if let Ok(rd) = std::fs::read_dir(&p.dir) {
                for e in rd.flatten() {
                    let name = e.file_name().to_string_lossy().into_owned();
                    if is_notice(&name) && e.path().is_file() {
                        found.push((name, e.path()));
                    }
                }
            }
            if let Some(f) = &p.license_file {
                let path = p.dir.join(f);
                let name = Path::new(f)
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                if path.is_file() && !found.iter().any(|(n, _)| *n == name) {
                    found.push((name, path));
                }
            }
            found.sort();
            for (name, path) in found {
                let bytes = std::fs::read(&path)
                    .map_err(|e| format!("cannot read the licence of {folder}: {e}"))?;
                let name = format!("{folder}/{name}");
                files.insert(format!("{DIR}/{name}"), bytes);
                names.push(name);
            }
        }
        if p.ours {
            // Our crates share one folder: the workspace licence's texts, with the holder.
            names = spdx(&spdx_ids(&p.license), OURS, &mut files);
            for n in &names {
                if let Some(t) = files.get_mut(&format!("{DIR}/{n}")) {
                    let text = String::from_utf8_lossy(t)
                        .replace("<year> <copyright holders>", env!("CARGO_PKG_AUTHORS"));
                    *t = text.into_bytes();
                }
            }
        } else if names.is_empty() {
            names = spdx(&spdx_ids(&p.license), &folder, &mut files);
        }
        if names.is_empty() {
            return Err(format!(
                "{} {}: no licence file and no SPDX text for `{}`",
                p.name, p.version, p.license
            ));
        }
        let whose = if p.ours { ", cascade-fmu" } else { "" };
        index.push_str(&format!(
            "{} {}{whose}: {}\n    {}\n",
            p.name,
            p.version,
            p.license,
            names.join("\n    ")
        ));
    }
    files.insert(format!("{DIR}/README.txt"), index.into_bytes());
    Ok(files.into_iter().collect())
}

/// Archive entries: path in the archive, bytes.
pub type Entries = Vec<(String, Vec<u8>)>;

/// `documentation/licenses/` of the cdylib of each workspace package in `packages` (the
/// workspace at `root`) built for the target triples `triples` (the union of their dependency
/// closures; none: the host's), in the order of `packages`: runs `cargo metadata` and `rustc`
/// once for all of them.
pub fn for_packages(
    root: &Path,
    packages: &[&str],
    triples: &[&str],
) -> Result<Vec<Entries>, String> {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let run = |cmd: &mut Command, what: &str| -> Result<String, String> {
        let out = cmd
            .output()
            .map_err(|e| format!("cannot run {what}: {e}"))?;
        if !out.status.success() {
            return Err(format!(
                "{what} failed: {}",
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
        String::from_utf8(out.stdout).map_err(|e| format!("{what}: {e}"))
    };
    let vv = run(Command::new(&rustc).arg("-vV"), "rustc -vV")?;
    let field = |k: &str| {
        vv.lines()
            .find_map(|l| l.strip_prefix(k))
            .map(|s| s.trim().to_string())
    };
    let host = field("host:").ok_or("rustc -vV: no host")?;
    let version = vv.lines().next().unwrap_or("rustc").trim().to_string();
    let sysroot = run(
        Command::new(&rustc).args(["--print", "sysroot"]),
        "rustc --print sysroot",
    )?;
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut metadata = Command::new(cargo);
    metadata.args(["metadata", "--format-version", "1", "--locked"]);
    if triples.is_empty() {
        metadata.args(["--filter-platform", &host]);
    }
    for t in triples {
        metadata.args(["--filter-platform", t]);
    }
    let json = run(
        metadata.arg("--manifest-path").arg(root.join("Cargo.toml")),
        "cargo metadata",
    )?;
    let toolchain = Toolchain::read(Path::new(sysroot.trim()));
    packages
        .iter()
        .map(|package| entries(&linked_packages(&json, package)?, &toolchain, &version))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const METADATA: &str = r#"{
      "packages": [
        {"id": "a", "name": "fmu", "version": "0.1.0", "license": "MIT OR Apache-2.0",
         "license_file": null, "manifest_path": "/ws/fmu/Cargo.toml", "targets": [{"kind": ["cdylib"]}]},
        {"id": "b", "name": "serde_json", "version": "1.0.0", "license": "MIT OR Apache-2.0",
         "license_file": null, "manifest_path": "/nowhere/serde_json/Cargo.toml", "targets": [{"kind": ["lib"]}]},
        {"id": "c", "name": "serde_derive", "version": "1.0.0", "license": "MIT",
         "license_file": null, "manifest_path": "/x/Cargo.toml", "targets": [{"kind": ["proc-macro"]}]},
        {"id": "d", "name": "cc", "version": "1.0.0", "license": "MIT",
         "license_file": null, "manifest_path": "/x/Cargo.toml", "targets": [{"kind": ["lib"]}]},
        {"id": "e", "name": "tempfile", "version": "3.0.0", "license": "MIT",
         "license_file": null, "manifest_path": "/x/Cargo.toml", "targets": [{"kind": ["lib"]}]}
      ],
      "workspace_members": ["a"],
      "resolve": {"nodes": [
        {"id": "a", "deps": [
          {"pkg": "b", "dep_kinds": [{"kind": null}]},
          {"pkg": "c", "dep_kinds": [{"kind": null}]},
          {"pkg": "d", "dep_kinds": [{"kind": "build"}]},
          {"pkg": "e", "dep_kinds": [{"kind": "dev"}]}]},
        {"id": "b", "deps": []}
      ]}
    }"#;

    #[test]
    fn the_normal_closure_without_proc_macros_build_or_dev_dependencies() {
        let l = linked_packages(METADATA, "fmu").unwrap();
        let names: Vec<&str> = l.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["fmu", "serde_json"]);
        assert!(l[0].ours && !l[1].ours);
        assert_eq!(
            spdx_ids("(MIT OR Apache-2.0) AND Unicode-3.0"),
            ["MIT", "Apache-2.0", "Unicode-3.0"]
        );
    }

    #[test]
    fn a_package_without_licence_files_gets_the_spdx_texts() {
        let l = linked_packages(METADATA, "fmu").unwrap();
        let tc = Toolchain {
            copyright_library: Some(b"<p>Apache-2.0 or MIT</p>".to_vec()),
            texts: [
                ("MIT", "(c) <year> <copyright holders>"),
                ("Apache-2.0", "apache"),
                ("ISC", "isc"),
            ]
            .into_iter()
            .map(|(k, v)| (k.to_string(), v.as_bytes().to_vec()))
            .collect(),
        };
        let e = entries(&l, &tc, "rustc 1.0").unwrap();
        let names: Vec<&str> = e.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "documentation/licenses/README.txt",
                "documentation/licenses/cascade-fmu/Apache-2.0.txt",
                "documentation/licenses/cascade-fmu/MIT.txt",
                "documentation/licenses/rust-std/Apache-2.0.txt",
                "documentation/licenses/rust-std/COPYRIGHT-library.html",
                "documentation/licenses/rust-std/MIT.txt",
                "documentation/licenses/serde_json-1.0.0/Apache-2.0.txt",
                "documentation/licenses/serde_json-1.0.0/MIT.txt",
            ]
        );
        let readme = String::from_utf8(e[0].1.clone()).unwrap();
        assert!(
            readme.contains("serde_json 1.0.0: MIT OR Apache-2.0"),
            "{readme}"
        );
        assert!(!readme.contains("/nowhere"), "{readme}");
        let mit = &e
            .iter()
            .find(|(n, _)| n.ends_with("cascade-fmu/MIT.txt"))
            .unwrap()
            .1;
        assert_eq!(mit, b"(c) The cascade-fmu authors");
    }
}
