//! Building the FMUs once per test binary with the CLI, as a user does.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

pub fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
}

/// `cascade-fmu build --config examples/paper.toml --out DIR --platforms linux64`, once.
pub fn paper_fmus() -> &'static Path {
    static DIR: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &DIR.get_or_init(|| build_fmus(&example("paper.toml"))).1
}

/// `cascade-fmu build --config CONFIG --out DIR --platforms linux64` into a fresh temporary
/// directory: the directory (kept while the first is alive) and the FMUs' folder. The tests
/// run the FMUs here, so they need this machine's binaries only.
#[allow(dead_code)]
pub fn build_fmus(config: &Path) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fmus");
    let o = Command::new(env!("CARGO_BIN_EXE_cascade-fmu"))
        .args(["build", "--config"])
        .arg(config)
        .arg("--out")
        .arg(&out)
        .args(["--platforms", importer::host_platform().unwrap().folder])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "build: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    (dir, out)
}

/// `examples/paper.toml` with `lines` added to its `[grid]` table, written to a temporary file.
#[allow(dead_code)]
pub fn paper_config_with(grid_lines: &str) -> tempfile::NamedTempFile {
    let text = std::fs::read_to_string(example("paper.toml")).unwrap();
    let text = text.replacen("[grid]\n", &format!("[grid]\n{grid_lines}\n"), 1);
    assert!(text.contains(grid_lines), "paper.toml has no [grid] line");
    let mut f = tempfile::Builder::new().suffix(".toml").tempfile().unwrap();
    std::io::Write::write_all(&mut f, text.as_bytes()).unwrap();
    f
}

/// Copies a folder tree (an unpacked FMU, to modify a copy).
#[allow(dead_code)]
pub fn copy_dir(from: &std::path::Path, to: &std::path::Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &p);
        } else {
            std::fs::copy(e.path(), p).unwrap();
        }
    }
}

/// Whether an instance's log holds a message containing `needle`.
#[allow(dead_code)]
pub fn logged(inst: &importer::Instance, needle: &str) -> bool {
    inst.log_records()
        .iter()
        .any(|r| r.message.contains(needle))
}
