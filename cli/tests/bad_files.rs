//! Bad files given to the command line: configurations it must refuse, and corrupt `.fmu`
//! archives for the importer (`simulate --engine fmu --fmus DIR`). Each gives one error line
//! naming the problem and a non-zero exit, and writes nothing: no output folder or file, no
//! extraction folder left in the temporary directory, nothing outside it.

mod common;

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn cli(args: &[&std::ffi::OsStr], tmp: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cascade-fmu"))
        .args(args)
        .env("TMPDIR", tmp)
        .output()
        .unwrap()
}

/// Checks a refusal: non-zero exit, one line on stderr containing every `needle`, nothing on
/// stdout, and `tmp` left empty.
fn refused(o: &Output, needles: &[&str], tmp: &Path) -> String {
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "accepted: {e}");
    assert_eq!(e.lines().count(), 1, "one line: {e}");
    for n in needles {
        assert!(e.contains(n), "`{e}` does not name {n}");
    }
    assert!(
        o.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let left: Vec<_> = std::fs::read_dir(tmp).unwrap().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
    e
}

fn os(s: &str) -> &std::ffi::OsStr {
    s.as_ref()
}

#[test]
fn bad_configurations_write_nothing() {
    let good = std::fs::read_to_string(common::example("paper.toml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let cases = [
        (good.replace("[grid]", "[grid"), "line 4"),
        (
            good.replacen("p_max_w = 1000.0", "p_max_w = [1000.0]", 1),
            "dg[0].p_max_w",
        ),
        (good.replace("v_pcc_v = 110.0\n", ""), "v_pcc_v"),
        (good.replacen("p_max_w = 1000.0\n", "", 1), "p_max_w"),
        // A DG without a cost has no dispatch table.
        (
            good.replacen("cost = { a = 0.15, b = 0.0, c = 0.0 }\n", "", 1),
            "dg[1]",
        ),
        (good.replacen("a = 0.25", "a = -0.25", 1), "dg[0].cost"),
        (
            good.replacen("p_min_w = 0.0", "p_min_w = 1500.0", 1),
            "dg[0].p_min_w",
        ),
        (
            good.replace("h_hz_per_pu = 0.1", "h_hz_per_pu = nan"),
            "grid.h_hz_per_pu",
        ),
        (
            good.replace("r_d_ohm = 3.3", "r_d_ohm = -inf"),
            "grid.r_d_ohm",
        ),
        // The frequency range cannot hold the rated load: 49 + 0.1·3 = 49.3 Hz > 49.2 Hz.
        (
            good.replace("f_max_hz = 51.0", "f_max_hz = 49.2"),
            "grid.h_hz_per_pu",
        ),
        // The DG model and its inner loops (docs/design.md §3.5): an unknown model, gains
        // whose closed loop is unstable, gains that are not finite, the older key with the
        // new one.
        (
            good.replacen("[[dg]]", "dg_model = \"pr\"\n\n[[dg]]", 1),
            "grid.dg_model",
        ),
        (
            good.replacen(
                "[[dg]]",
                "dg_model = \"double-loop\"\n[grid.inner]\nkp_v_a_per_v = 0.045\nkr_v_a_per_vs = 11.9\nkp_i_v_per_a = 40.0\n\n[[dg]]",
                1,
            ),
            "grid.inner: dg[0] (DG1): kp_i_v_per_a = 40",
        ),
        (
            good.replacen(
                "[[dg]]",
                "dg_model = \"double-loop\"\n[grid.inner]\nkp_v_a_per_v = 0.045\nkr_v_a_per_vs = nan\nkp_i_v_per_a = 7.4\n\n[[dg]]",
                1,
            ),
            "kr_v_a_per_vs",
        ),
        (
            good.replacen(
                "[[dg]]",
                "dg_model = \"double-loop\"\n[grid.inner]\nk_ff_v = 1.5\n\n[[dg]]",
                1,
            ),
            "k_ff_v",
        ),
        (
            good.replacen(
                "[[dg]]",
                "dg_model = \"ideal\"\ninner_voltage_loop = true\n\n[[dg]]",
                1,
            ),
            "grid.inner_voltage_loop",
        ),
    ];
    for (k, (text, key)) in cases.iter().enumerate() {
        let cfg = dir.path().join(format!("bad{k}.toml"));
        std::fs::write(&cfg, text).unwrap();
        let out = dir.path().join(format!("out{k}"));
        let table = dir.path().join(format!("table{k}.json"));
        let scenario = common::example("paper-case1.toml");
        let runs: [Vec<&std::ffi::OsStr>; 4] = [
            vec![
                os("build"),
                os("--config"),
                cfg.as_os_str(),
                os("--out"),
                out.as_os_str(),
            ],
            vec![
                os("table"),
                os("--config"),
                cfg.as_os_str(),
                os("--out"),
                table.as_os_str(),
            ],
            vec![
                os("simulate"),
                os("--config"),
                cfg.as_os_str(),
                os("--scenario"),
                scenario.as_os_str(),
                os("--out"),
                out.as_os_str(),
            ],
            vec![
                os("docs"),
                os("--config"),
                cfg.as_os_str(),
                os("--out"),
                out.as_os_str(),
            ],
        ];
        for args in runs {
            let e = refused(&cli(&args, tmp.path()), &[key], tmp.path());
            assert!(e.contains(&format!("bad{k}.toml")), "names the file: {e}");
            assert!(
                !out.exists() && !table.exists(),
                "{k}: something was written"
            );
        }
    }
}

/// The entries of a built `.fmu`.
fn entries(fmu: &Path) -> Vec<(String, Vec<u8>)> {
    let mut z = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    (0..z.len())
        .map(|i| {
            let mut f = z.by_index(i).unwrap();
            let mut b = Vec::new();
            f.read_to_end(&mut b).unwrap();
            (f.name().unwrap().into_owned(), b)
        })
        .collect()
}

fn rezip(e: Vec<(String, Vec<u8>)>) -> Vec<u8> {
    cascade_package::fmu::zip_bytes(e).unwrap()
}

/// A folder with the paper's CascadedNetwork.fmu and the given DgController.fmu bytes.
fn fmus_with_controller(root: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let d = root.join(name);
    std::fs::create_dir_all(&d).unwrap();
    let src = common::paper_fmus();
    std::fs::copy(
        src.join("CascadedNetwork.fmu"),
        d.join("CascadedNetwork.fmu"),
    )
    .unwrap();
    std::fs::write(d.join("DgController.fmu"), bytes).unwrap();
    d
}

/// Whether the normal toolchain has the standard library of `triple` (then a cross build
/// needs no extra toolchain, and the refusal below cannot be provoked).
fn has_std(triple: &str) -> bool {
    let o = Command::new(std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into()))
        .args(["--print", "target-libdir", "--target", triple])
        .output()
        .unwrap();
    let dir = String::from_utf8_lossy(&o.stdout).trim().to_string();
    std::fs::read_dir(dir).is_ok_and(|rd| {
        rd.flatten()
            .any(|e| e.file_name().to_string_lossy().starts_with("libstd-"))
    })
}

#[test]
fn bad_platform_lists_and_missing_toolchains_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let out = dir.path().join("fmus");
    let config = common::example("paper.toml");
    let build = |list: &str| {
        Command::new(env!("CARGO_BIN_EXE_cascade-fmu"))
            .args([os("build"), os("--config"), config.as_os_str()])
            .args([os("--out"), out.as_os_str(), os("--platforms"), os(list)])
            .env("TMPDIR", tmp.path())
            .env_remove("CASCADE_FMU_CROSS_TOOLCHAIN")
            .output()
            .unwrap()
    };
    refused(
        &build("linux64,darwin64"),
        &["\"darwin64\"", "linux64, win64, aarch64-linux"],
        tmp.path(),
    );
    refused(&build(""), &["unknown platform \"\""], tmp.path());
    if !has_std("x86_64-pc-windows-gnu") {
        refused(
            &build("linux64,win64"),
            &[
                "platform win64 (x86_64-pc-windows-gnu)",
                "rustup target add x86_64-pc-windows-gnu",
                "CASCADE_FMU_CROSS_TOOLCHAIN",
            ],
            tmp.path(),
        );
    }
    assert!(!out.exists(), "{} was written", out.display());
}

#[test]
fn corrupt_fmus_for_the_importer_write_nothing() {
    let good_path = common::paper_fmus().join("DgController.fmu");
    let good = std::fs::read(&good_path).unwrap();
    let base = entries(&good_path);
    let root = tempfile::tempdir().unwrap();
    let mut cases: Vec<(&str, Vec<u8>, Vec<&str>)> = vec![
        (
            "truncated",
            good[..good.len() / 2].to_vec(),
            vec!["DgController.fmu"],
        ),
        (
            "not-a-zip",
            b"PK\x03\x04 but nothing else".to_vec(),
            vec!["DgController.fmu"],
        ),
        ("empty", Vec::new(), vec!["DgController.fmu"]),
    ];
    let mut slip = base.clone();
    // Sorted after binaries/ and modelDescription.xml: refused once those are extracted.
    slip.push(("resources/../../../evil.txt".into(), b"outside".to_vec()));
    cases.push(("zip-slip", rezip(slip), vec!["resources/../../../evil.txt"]));
    let no_binary = base
        .iter()
        .filter(|(n, _)| !n.starts_with("binaries/"))
        .cloned()
        .collect();
    cases.push((
        "no-binary",
        rezip(no_binary),
        vec!["binaries/linux64/DgController.so"],
    ));
    let other_platform = base
        .iter()
        .map(|(n, b)| (n.replace("binaries/linux64/", "binaries/win64/"), b.clone()))
        .collect();
    cases.push((
        "win64-only",
        rezip(other_platform),
        vec!["binaries/linux64/DgController.so", "win64"],
    ));
    let wrong_guid = base
        .iter()
        .map(|(n, b)| {
            if n == "modelDescription.xml" {
                let xml = String::from_utf8(b.clone()).unwrap();
                let at = xml.find("guid=\"").unwrap() + 6;
                let end = at + xml[at..].find('"').unwrap();
                let xml = format!(
                    "{}{{00000000-0000-0000-0000-000000000000}}{}",
                    &xml[..at],
                    &xml[end..]
                );
                (n.clone(), xml.into_bytes())
            } else {
                (n.clone(), b.clone())
            }
        })
        .collect();
    cases.push((
        "wrong-guid",
        rezip(wrong_guid),
        vec!["fmi2Instantiate failed", "GUID"],
    ));
    let scenario = common::example("paper-case1.toml");
    let cfg = common::example("paper.toml");
    for (name, bytes, needles) in cases {
        let fmus = fmus_with_controller(root.path(), name, &bytes);
        let out = root.path().join(format!("out-{name}"));
        let tmp = tempfile::tempdir().unwrap();
        let args = [
            os("simulate"),
            os("--config"),
            cfg.as_os_str(),
            os("--scenario"),
            scenario.as_os_str(),
            os("--engine"),
            os("fmu"),
            os("--fmus"),
            fmus.as_os_str(),
            os("--out"),
            out.as_os_str(),
        ];
        let e = refused(&cli(&args, tmp.path()), &needles, tmp.path());
        assert!(!out.exists(), "{name}: {} was written ({e})", out.display());
        // The archive is extracted to TMPDIR/fmu-*/: where the entry points.
        for outside in [tmp.path().join("evil.txt"), tmp.path().join("../evil.txt")] {
            assert!(!outside.exists(), "{name}: {}", outside.display());
        }
    }
}
