//! What `cascade-fmu stability` calls: the JSON contract, the files, the errors.

mod common;

use common::*;
use stability::{stability_command, write_sweep_json, Error, Microgrid, Model, SchemeKind};

/// `{"points": [{"value": X, "eigenvalues": [[re, im], ..]}, ..]}` (the root-locus figures
/// drawn from it: `cli/tests/stability_figures.rs`).
#[test]
fn sweep_json() {
    let dir = std::env::temp_dir().join(format!("stability-cli-{}", std::process::id()));
    for (sweep, from, to) in [
        ("load", 18.0, 6.0),
        (
            "wc",
            80.0 * std::f64::consts::PI,
            120.0 * std::f64::consts::PI,
        ),
    ] {
        let res =
            stability_command(&paper(), sweep, None, None, 5, "full", "optimal", true).unwrap();
        let file = write_sweep_json(&res, &dir).unwrap();
        assert_eq!(file, dir.join(format!("stability_{sweep}.json")));
        assert!(
            std::fs::metadata(&file).unwrap().len() > 500,
            "{}",
            file.display()
        );
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
        assert_eq!(v["sweep"], sweep);
        assert_eq!(v["model"], "full");
        let pts = v["points"].as_array().unwrap();
        assert_eq!(pts.len(), 5);
        assert!((pts[0]["value"].as_f64().unwrap() - from).abs() < 1e-9);
        assert!((pts[4]["value"].as_f64().unwrap() - to).abs() < 1e-9);
        for p in pts {
            let e = p["eigenvalues"].as_array().unwrap();
            assert_eq!(e.len(), 9);
            assert_eq!(e[0].as_array().unwrap().len(), 2);
            assert!(p["slowest"]["time_constant_s"].as_f64().unwrap() > 0.0);
            assert_eq!(p["stable"], true);
        }
    }
    // Points without an equilibrium (the open-loop DG under a resistive load, docs/design.md
    // §11.1) stay in the output, with the reason.
    let mut open_loop = paper();
    open_loop.set_dg_model(design::DgModel::OpenLoop);
    let res = stability_command(
        &open_loop,
        "load",
        Some(12.0),
        Some(12.0),
        1,
        "paper",
        "optimal",
        false,
    )
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(&res.to_json()).unwrap();
    assert_eq!(v["points"][0]["eigenvalues"].as_array().unwrap().len(), 0);
    assert!(v["points"][0]["error"].as_str().unwrap().contains("fold"));
    write_sweep_json(&res, &dir).unwrap();
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_requests_say_what_is_wrong() {
    let cfg = paper();
    let msg = |r: Result<stability::SweepResult, Error>| r.unwrap_err().to_string();
    assert!(msg(stability_command(
        &cfg, "speed", None, None, 3, "paper", "optimal", false
    ))
    .contains("unknown sweep `speed`"));
    assert!(msg(stability_command(
        &cfg, "load", None, None, 3, "exact", "optimal", false
    ))
    .contains("unknown model `exact`"));
    assert!(msg(stability_command(
        &cfg, "load", None, None, 3, "paper", "greedy", false
    ))
    .contains("unknown scheme `greedy`"));
    assert!(msg(stability_command(
        &cfg, "load", None, None, 0, "paper", "optimal", false
    ))
    .contains("steps = 0"));
    assert!(msg(stability_command(
        &cfg,
        "load",
        Some(-1.0),
        None,
        3,
        "paper",
        "optimal",
        false
    ))
    .contains("positive"));
    // A load the network refuses.
    let sys = Microgrid::new(&cfg, SchemeKind::Optimal).unwrap();
    let e = stability::analyse(
        &sys,
        &network::Load {
            r_ohm: -1.0,
            l_h: 0.0,
        },
        Model::Paper,
        &Default::default(),
    )
    .unwrap_err();
    assert!(matches!(e, Error::Network(_)), "{e}");
    // A frequency beyond the band: no equilibrium the law can hold.
    let mut hot = paper_lossless();
    hot.grid.h_hz_per_pu = 3.0;
    let sys = Microgrid::unchecked(&hot, SchemeKind::Optimal, Default::default()).unwrap();
    let e =
        stability::analyse(&sys, &resistive(6.0), Model::Paper, &Default::default()).unwrap_err();
    assert!(e.to_string().contains("outside [49, 51] Hz"), "{e}");
}
