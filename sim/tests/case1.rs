//! The paper's Case 1 and 2 natively: frequency range, sharing, TAGC against proportional
//! sharing, and synchronisation given time.

use sim::{run, Fidelity, Plant, Scenario, SchemeKind};
use std::path::PathBuf;

fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

fn plant() -> Plant {
    Plant::new(design::Config::from_file(&examples().join("paper.toml")).unwrap()).unwrap()
}

/// Case 1 as the paper runs it (1 s per load) and Case 2's comparison: every DG inside
/// [49, 51] Hz, and the proposed scheme's TAGC below proportional sharing's at every load.
/// With the default double loop, DGs starting in phase stay synchronised (spread ≤ 1e-4 Hz at
/// every interval's end); with the open-loop DG they are not yet synchronised after 1 s (its
/// equilibrium phases differ and the phase mode is slow, see docs/design.md §11.7): the
/// summary says so rather than hiding it.
#[test]
fn case1_three_seconds_both_fidelities() {
    for open_loop in [false, true] {
        let mut cfg = design::Config::from_file(&examples().join("paper.toml")).unwrap();
        if open_loop {
            cfg.set_dg_model(design::DgModel::OpenLoop);
        }
        let p = Plant::new(cfg).unwrap();
        let sc = Scenario::from_file(&examples().join("paper-case1.toml")).unwrap();
        for fid in [Fidelity::Phasor, Fidelity::Emt] {
            let opt = run(&p, &sc, SchemeKind::Optimal, fid, &mut |_| {}).unwrap();
            let prop = run(&p, &sc, SchemeKind::Proportional, fid, &mut |_| {}).unwrap();
            assert_eq!(opt.summary.len(), 3);
            for (o, q) in opt.summary.iter().zip(&prop.summary) {
                for f in o.f.iter().chain(&q.f) {
                    assert!((49.0..=51.0).contains(f), "{f}");
                }
                assert!(o.tagc < q.tagc, "{}: {} vs {}", fid.name(), o.tagc, q.tagc);
                assert!(o.tagc_gap >= -1e-6 * o.tagc, "gap {}", o.tagc_gap);
                // Proportional sharing is synchronised from the start (equal φ, equal lines do
                // not matter: P_i/φ_i are equal whenever the phases are).
                assert!(
                    q.f_spread_hz < 1e-6,
                    "proportional spread {}",
                    q.f_spread_hz
                );
            }
            if open_loop {
                assert!(
                    opt.summary.iter().all(|s| !s.synchronised),
                    "1 s is too short for the open-loop DG's phase mode with the paper's h"
                );
            } else {
                assert!(
                    opt.summary.iter().all(|s| s.synchronised),
                    "{:?}",
                    opt.summary
                        .iter()
                        .map(|s| s.f_spread_hz)
                        .collect::<Vec<_>>()
                );
            }
        }
    }
}

/// Case 1 with 90 s per load: the steady state the paper's Fig. 5 describes — one frequency
/// (spread ≤ 1e-6 Hz), P_i/ΣP = φ_i within 0.5 %, EMT cycle-averaged P_i within 2 % of phasor.
#[test]
fn case1_reaches_steady_state_given_time() {
    let p = plant();
    let sc = Scenario::from_toml_str(&sim::scenario::case1_toml(90.0, 7.8125e-5, 1.0)).unwrap();
    let ph = run(&p, &sc, SchemeKind::Optimal, Fidelity::Phasor, &mut |_| {}).unwrap();
    let emt = run(&p, &sc, SchemeKind::Optimal, Fidelity::Emt, &mut |_| {}).unwrap();
    for (a, b) in ph.summary.iter().zip(&emt.summary) {
        for s in [a, b] {
            assert!(
                s.synchronised && s.f_spread_hz <= 1e-6,
                "spread {} Hz at {}",
                s.f_spread_hz,
                s.t_end
            );
            let total: f64 = s.p.iter().sum();
            for (pi, phi) in s.p.iter().zip(&s.phi) {
                assert!(
                    ((pi / total) - phi).abs() <= 0.005 * phi,
                    "{pi} / {total} vs {phi}"
                );
            }
            // f = f_min + h·ΣP/S_base (eq. 8 summed): the frequency reports the total power.
            let f_want = 49.0 + 0.1 * total / 1000.0;
            assert!(
                (s.f[0] - f_want).abs() < 1e-3 * 0.1,
                "{} vs {f_want}",
                s.f[0]
            );
        }
        for (pa, pb) in a.p.iter().zip(&b.p) {
            assert!((pa - pb).abs() <= 0.02 * pa, "EMT {pb} vs phasor {pa}");
        }
    }
}

#[test]
fn scenario_errors_name_the_key() {
    let bad = [
        (
            "[run]\nt_end_s = -1\n[[load]]\nt_start_s = 0.0\nr_ohm = 10.0\n",
            "run.t_end_s",
        ),
        (
            "[run]\nt_end_s = 1\n[[load]]\nt_start_s = 0.5\nr_ohm = 10.0\n",
            "load[0].t_start_s",
        ),
        (
            "[run]\nt_end_s = 1\n[[load]]\nt_start_s = 0.0\nr_ohm = 10.0\np_w = 5.0\n",
            "load[0]",
        ),
        (
            "[run]\nt_end_s = 1\n[[load]]\nt_start_s = 0.0\nr_ohm = -10.0\n",
            "load[0].r_ohm",
        ),
        (
            "[run]\nt_end_s = 1\nstep = 2\n[[load]]\nt_start_s = 0.0\nr_ohm = 10.0\n",
            "run",
        ),
    ];
    for (text, key) in bad {
        let e = Scenario::from_toml_str(text).unwrap_err().to_string();
        assert!(e.starts_with(key), "`{e}` should name {key}");
    }
}

/// The double loop in both fidelities: the phasor DG (the closed loop's Thevenin equivalent)
/// and the EMT DG (the sampled loops driving the filter) agree in the steady state of each of
/// Case 1's 1-s intervals — every DG's power within 0.5 % and its frequency within 1 mHz
/// (measured: 0.074 % and 0.13 mHz).
#[test]
fn double_loop_phasor_and_emt_agree() {
    let p = plant();
    assert_eq!(p.cfg.dg_model(0), design::DgModel::DoubleLoop);
    let sc = Scenario::from_file(&examples().join("paper-case1.toml")).unwrap();
    let ph = run(&p, &sc, SchemeKind::Optimal, Fidelity::Phasor, &mut |_| {}).unwrap();
    let emt = run(&p, &sc, SchemeKind::Optimal, Fidelity::Emt, &mut |_| {}).unwrap();
    let (mut dp, mut df) = (0.0f64, 0.0f64);
    for (a, b) in ph.summary.iter().zip(&emt.summary) {
        for k in 0..a.p.len() {
            dp = dp.max((b.p[k] - a.p[k]).abs() / a.p[k]);
            df = df.max((b.f[k] - a.f[k]).abs());
        }
    }
    println!(
        "double loop, EMT against phasor: powers within {dp:.2e}, frequencies within {df:.2e} Hz"
    );
    assert!(dp < 5e-3 && df < 1e-3, "{dp} {df}");
}
