//! `cascade-fmu sweep` as a user runs it: every row equals a single `simulate` run of the
//! same scenario, threads do not change a bit, bad grids write nothing.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn example(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
        .display()
        .to_string()
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cascade-fmu"))
        .args(args)
        .output()
        .expect("runs")
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The rows of a sweep CSV as column → text maps.
fn read_csv(path: &Path) -> Vec<HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            names
                .iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

fn num(row: &HashMap<String, String>, key: &str) -> f64 {
    row[key]
        .parse()
        .unwrap_or_else(|_| panic!("{key} = {:?}", row[key]))
}

fn sweep(dir: &Path, extra: &[&str]) -> Output {
    sweep_loads(dir, "683:185,1350:366", extra)
}

fn sweep_loads(dir: &Path, loads: &str, extra: &[&str]) -> Output {
    let cfg = example("paper.toml");
    let out = dir.display().to_string();
    let mut args = vec![
        "sweep",
        "--config",
        cfg.as_str(),
        "--load",
        loads,
        "--t-end",
        "2",
        "--dt",
        "1e-3",
        "--out",
        out.as_str(),
    ];
    args.extend_from_slice(extra);
    run(&args)
}

#[test]
fn every_row_equals_a_single_simulate_run() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sweep");
    ok(&sweep(&out, &["--h", "0.1,0.3"]));
    let rows = read_csv(&out.join("sweep.csv"));
    assert_eq!(rows.len(), 4);
    assert!(out.join("sweep_summary.svg").metadata().unwrap().len() > 10_000);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(num(row, "scenario"), k as f64);
        let (p, q) = row["load"].split_once(':').unwrap();
        let h = num(row, "h");
        // The same scenario as a file, and the same configuration with this h.
        let sc = tmp.path().join(format!("sc{k}.toml"));
        std::fs::write(
            &sc,
            format!("[run]\nt_end_s = 2.0\ndt_s = 1e-3\n[[load]]\nt_start_s = 0.0\np_w = {p}\nq_var = {q}\n"),
        )
        .unwrap();
        let base = std::fs::read_to_string(example("paper.toml")).unwrap();
        let cfg = tmp.path().join(format!("cfg{k}.toml"));
        std::fs::write(
            &cfg,
            base.replace("h_hz_per_pu = 0.1 ", &format!("h_hz_per_pu = {h} ")),
        )
        .unwrap();
        let single = tmp.path().join(format!("single{k}"));
        ok(&run(&[
            "simulate",
            "--config",
            cfg.to_str().unwrap(),
            "--scenario",
            sc.to_str().unwrap(),
            "--out",
            single.to_str().unwrap(),
        ]));
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(single.join("summary.json")).unwrap())
                .unwrap();
        let s = &s[0];
        for i in 1..=3 {
            // Exactly: the same code on the same inputs, numbers written round-trip.
            assert_eq!(
                num(row, &format!("p_w_{i}")),
                s["p"][i - 1].as_f64().unwrap()
            );
            assert_eq!(
                num(row, &format!("f_hz_{i}")),
                s["f"][i - 1].as_f64().unwrap()
            );
            assert_eq!(
                num(row, &format!("phi_{i}")),
                s["phi"][i - 1].as_f64().unwrap()
            );
        }
        for (col, key) in [
            ("tagc", "tagc"),
            ("tagc_gap", "tagc_gap"),
            ("f_spread_hz", "f_spread_hz"),
            ("share_error", "share_error"),
            ("p_load_w", "p_load"),
        ] {
            assert_eq!(num(row, col), s[key].as_f64().unwrap(), "{col}");
        }
        assert_eq!(row["synchronised"], s["synchronised"].to_string());
    }
    // A larger h synchronises faster (the slow mode scales as 1/h): shares closer to φ at
    // 2 s, and a shorter slowest time constant.
    for (a, b) in [(0, 1), (2, 3)] {
        assert!(num(&rows[b], "share_error") < num(&rows[a], "share_error"));
        assert!(num(&rows[b], "tau_slowest_s") < num(&rows[a], "tau_slowest_s"));
    }
    // The paper's first load: the slowest mode of about 7.0 s with the default double loop
    // (README, stability; 9.26 s with the open-loop DG, docs/design.md §11.7).
    let tau = num(&rows[0], "tau_slowest_s");
    assert!((tau - 7.02).abs() < 0.05, "{tau}");
}

#[test]
fn threads_do_not_change_a_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let grid = [
        "--w-c",
        "80pi,120pi",
        "--costs",
        &format!("config,{}", example("costs-equal.toml")),
    ];
    let (a, b) = (tmp.path().join("one"), tmp.path().join("four"));
    let mut one = grid.to_vec();
    one.extend(["--jobs", "1"]);
    let mut four = grid.to_vec();
    four.extend(["--jobs", "4"]);
    ok(&sweep(&a, &one));
    ok(&sweep(&b, &four));
    let serial = std::fs::read(a.join("sweep.csv")).unwrap();
    assert_eq!(serial, std::fs::read(b.join("sweep.csv")).unwrap());
    let rows = read_csv(&a.join("sweep.csv"));
    assert_eq!(rows.len(), 2 * 2 * 2);
    for row in &rows {
        let w_c = num(row, "w_c") / std::f64::consts::PI;
        assert!((w_c - 80.0).abs() < 1e-12 || (w_c - 120.0).abs() < 1e-12);
        if row["costs"] == "costs-equal" {
            // Equal costs: equal shares.
            for i in 1..=3 {
                assert!((num(row, &format!("phi_{i}")) - 1.0 / 3.0).abs() < 1e-12);
            }
        } else {
            assert_eq!(row["costs"], "config");
            assert!(num(row, "phi_3") > num(row, "phi_2"));
        }
    }
    // The plan holds the same scenarios as FMU parameters and the cost sets as tables.
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("plan.json")).unwrap()).unwrap();
    let sc = plan["scenarios"].as_array().unwrap();
    assert_eq!(sc.len(), rows.len());
    for (s, row) in sc.iter().zip(&rows) {
        assert_eq!(
            s["parameters"]["DG2.w_c"].as_f64().unwrap(),
            num(row, "w_c")
        );
        assert_eq!(
            s["inputs"]["network.R_load"].as_f64().unwrap(),
            num(row, "r_ohm")
        );
        let table = s["parameters"]["DG1.table_file"].as_str().unwrap();
        assert!(Path::new(table).is_file(), "{table}");
    }
}

#[test]
fn plan_only_runs_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("plan");
    ok(&sweep(&out, &["--plan-only"]));
    assert!(out.join("plan.json").is_file());
    assert!(out.join("tables/config.json").is_file());
    assert!(!out.join("sweep.csv").exists());
}

#[test]
fn bad_grids_fail_in_one_line_and_write_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let costs = tmp.path().join("two.toml");
    std::fs::write(&costs, "cost = [{ a = 0.1 }, { a = 0.2 }]\n").unwrap();
    let bad_key = tmp.path().join("bad.toml");
    std::fs::write(&bad_key, "cost = [{ a = 0.1 }]\nextra = 1\n").unwrap();
    let two = costs.display().to_string();
    let bad = bad_key.display().to_string();
    let cases: [(&[&str], &str); 5] = [
        (&["--h", "0.1,x"], "--h"),
        (&["--w-c=-100pi"], "--w-c"),
        // f_min + h·ΣP_max/S_base = 49 + 0.9·3 > f_max: refused like a configuration.
        (&["--h", "0.1,0.9"], "h_hz_per_pu"),
        (&["--costs", &two], "2 costs for 3 DGs"),
        (&["--costs", &bad], "extra"),
    ];
    for (k, (extra, needle)) in cases.iter().enumerate() {
        let out = tmp.path().join(format!("out{k}"));
        let o = sweep(&out, extra);
        assert!(!o.status.success(), "{extra:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{extra:?}: {err}");
        assert!(!out.exists(), "{extra:?} wrote {}", out.display());
    }
    for load in ["683:abc", "12ohms", ""] {
        let out = tmp.path().join("out-load");
        let o = sweep_loads(&out, load, &[]);
        assert!(!o.status.success(), "{load:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains("--load"), "{load:?}: {err}");
        assert!(!out.exists());
    }
}
