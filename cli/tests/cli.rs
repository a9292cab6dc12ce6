//! The `cascade-fmu` command line as a user runs it.

use std::path::PathBuf;
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cascade-fmu"))
}

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn dispatch_json_matches_the_paper() {
    let cfg = example("paper.toml");
    let o = run(&[
        "dispatch",
        "--config",
        cfg.to_str().unwrap(),
        "--load",
        "1000",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let p: Vec<f64> = v["p"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let want = [
        6000.0 / 31.0 + 3.0 / 310.0,
        10000.0 / 31.0 + 1.0 / 62.0,
        15000.0 / 31.0 - 4.0 / 155.0,
    ];
    for (a, b) in p.iter().zip(want) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
    let lambda = v["lambda"].as_f64().unwrap();
    assert!((lambda - 3.0 * 1000.05 / 31.0).abs() < 1e-9);
    let cost: f64 = 0.25 * p[0] * p[0] + 0.15 * p[1] * p[1] + 0.1 * p[2] * p[2] + 0.01 * p[2];
    assert!((v["total_cost"].as_f64().unwrap() - cost).abs() < 1e-6);
}

#[test]
fn dispatch_human_output_marks_limits() {
    let cfg = example("paper.toml");
    let o = run(&[
        "dispatch",
        "--config",
        cfg.to_str().unwrap(),
        "--load",
        "2800",
    ]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(
        text.contains("DG2") && text.contains("(at p_max)"),
        "{text}"
    );
}

fn write_config(dir: &tempfile::TempDir, text: &str) -> PathBuf {
    let p = dir.path().join("bad.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn bad_config_is_one_line_naming_the_key() {
    let good = std::fs::read_to_string(example("paper.toml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            good.replace("h_hz_per_pu = 0.1", "h_hz_per_pu = -0.1"),
            "grid.h_hz_per_pu",
        ),
        (good.replace("v_pcc_v = 110.0", "v_pcc = 110.0"), "v_pcc"),
        (
            good.replacen(
                "cost = { a = 0.25, b = 0.0, c = 0.0 }",
                "cost = { a = -0.25 }",
                1,
            ),
            "dg[0].cost",
        ),
        (
            good.replacen("p_max_w = 1000.0", "p_max_w = \"lots\"", 1),
            "dg[0].p_max_w",
        ),
        (
            good.replace("h_hz_per_pu = 0.1", "h_hz_per_pu = 1.0"),
            "grid.h_hz_per_pu",
        ),
        (good.replace("[[dg]]", "[[dg]\n"), "line"),
    ];
    for (text, key) in cases {
        let p = write_config(&dir, &text);
        let o = run(&[
            "dispatch",
            "--config",
            p.to_str().unwrap(),
            "--load",
            "1000",
            "--json",
        ]);
        assert!(!o.status.success());
        let e = stderr(&o);
        assert_eq!(e.lines().count(), 1, "one line: {e}");
        assert!(e.contains(key), "`{e}` names {key}");
        assert!(o.stdout.is_empty());
    }
}

#[test]
fn infeasible_load_and_missing_file_fail_cleanly() {
    let cfg = example("paper.toml");
    for load in ["3500", "-1", "nan"] {
        let o = run(&[
            "dispatch",
            "--config",
            cfg.to_str().unwrap(),
            "--load",
            load,
        ]);
        assert!(!o.status.success(), "load {load}");
        let e = stderr(&o);
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains("outside the feasible range"), "{e}");
    }
    let o = run(&["dispatch", "--config", "/nonexistent.toml", "--load", "1"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("cannot read"));
    let o = run(&["dispatch", "--config", cfg.to_str().unwrap()]);
    assert!(!o.status.success());
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
}

#[test]
fn table_subcommand_writes_the_dispatch_table() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.json");
    let cfg = example("paper.toml");
    let o = run(&[
        "table",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = design::DispatchTable::from_json(&std::fs::read_to_string(out).unwrap()).unwrap();
    assert_eq!(t.names, ["DG1", "DG2", "DG3"]);
    assert!(t.exact);
}

#[test]
fn build_is_deterministic_and_complete() {
    let cfg = example("paper.toml");
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    for d in [&a, &b] {
        let o = run(&[
            "build",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            d.path().to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    for f in ["DgController.fmu", "CascadedNetwork.fmu", "system.json"] {
        let x = std::fs::read(a.path().join(f)).unwrap();
        let y = std::fs::read(b.path().join(f)).unwrap();
        assert!(x == y, "{f} differs between two builds");
    }
    // A bad configuration writes nothing.
    let c = tempfile::tempdir().unwrap();
    let bad = c.path().join("bad.toml");
    std::fs::write(
        &bad,
        std::fs::read_to_string(&cfg)
            .unwrap()
            .replace("r_d_ohm = 3.3\n", ""),
    )
    .unwrap();
    let out = c.path().join("out");
    let o = run(&[
        "build",
        "--config",
        bad.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("r_d_ohm"), "{}", stderr(&o));
    assert!(!out.exists() || std::fs::read_dir(&out).unwrap().next().is_none());
}

#[test]
fn committed_fmu_pages_match_the_code() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = example("paper.toml");
    let o = run(&[
        "docs",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let docs = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/fmus");
    for f in ["DgController.html", "CascadedNetwork.html"] {
        let fresh = std::fs::read_to_string(dir.path().join(f)).unwrap();
        let committed = std::fs::read_to_string(docs.join(f)).unwrap();
        assert!(
            fresh == committed,
            "docs/fmus/{f} is stale: run `cascade-fmu docs --config examples/paper.toml --out docs/fmus`"
        );
    }
}

#[test]
fn bench_smoke_run_reports_every_figure() {
    let fmus = tempfile::tempdir().unwrap();
    let cfg = example("paper.toml");
    let o = run(&[
        "build",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        fmus.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let plot = fmus.path().join("scaling.svg");
    let o = run(&[
        "bench",
        "--json",
        "--quick",
        "--fmus",
        fmus.path().to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let positive = |x: &serde_json::Value| x.as_f64().is_some_and(|x| x.is_finite() && x > 0.0);
    for p in ["f32", "f64", "f32_instantaneous", "f64_instantaneous"] {
        assert!(positive(&v["controller"]["ns_per_step"][p]), "{p}: {v}");
    }
    let nets = v["network"]["strings"].as_array().unwrap();
    let labels: Vec<&str> = nets.iter().filter_map(|s| s["fidelity"].as_str()).collect();
    assert_eq!(labels, ["phasor", "emt", "emt_substeps"]);
    for net in nets {
        for n in ["3", "10", "100", "1000"] {
            assert!(positive(&net["ns_per_step"][n]), "{net}");
        }
        assert!(positive(&net["ratio_1000_over_10"]));
    }
    for f in [
        "DgController_phasor",
        "DgController_emt",
        "CascadedNetwork_phasor",
        "CascadedNetwork_emt",
        "Dahlquist_c_reference",
    ] {
        assert!(positive(&v["fmu"]["ns_per_call"][f]), "{f}: {}", v["fmu"]);
    }
    assert!(positive(&v["fmu"]["ratio_dg_controller_over_dahlquist"]));
    let runs = v["cosim"]["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    for r in runs {
        assert!(positive(&r["fmu"]["real_time_factor"]), "{r}");
        assert!(positive(&r["native"]["real_time_factor"]), "{r}");
        // Coarser phasor steps say how far they are from the 1/12800 s run.
        let coarse = r["dt_s"].as_f64().unwrap() > controller::SAMPLE_PERIOD_S;
        let d = &r["deviation_from_fine"];
        if coarse {
            assert!(d["compared_times"].as_u64().unwrap() > 0, "{r}");
            let dp = d["max_rel_dp"].as_f64().unwrap();
            assert!(dp.is_finite() && dp >= 0.0, "{r}");
        } else {
            assert!(d.is_null(), "{r}");
        }
    }
    // Without --python the reference loop is skipped, and says so.
    assert!(v["python_reference"]["skipped"].is_string(), "{v}");
    let eig = v["stability"]["runs"].as_array().unwrap();
    assert!(eig.iter().any(|r| r["n"] == 100 && positive(&r["total_s"])));
    // Every target has a measured figure.
    let targets = v["targets"].as_array().unwrap();
    assert!(targets.len() >= 6, "{targets:?}");
    for t in targets {
        assert!(positive(&t["measured"]) && t["met"].is_boolean(), "{t}");
    }
    assert!(v["machine"]["rustc"].as_str().unwrap().starts_with("rustc"));
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("emt"),
        "{}",
        &svg[..100]
    );
}

#[test]
fn bench_refuses_unknown_parts() {
    let o = run(&["bench", "--json", "--only", "network,warp"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("warp") && e.lines().count() == 1, "{e}");
}
