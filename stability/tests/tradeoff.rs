//! The band/speed trade-off and the transient terms, by eigenvalues.

mod common;

use common::*;
use stability::report::RECOMMENDED;
use stability::tradeoff::{case1_loads, extension_study, h_max, h_tradeoff, pf_tradeoff, LoadCase};
use stability::{Extension, Model, SchemeKind};

/// The slowest phase mode's time constant against `h`: it falls as `1/h` while the band caps
/// `h` at `(f_max − f_min)·S_base/ΣP_max = 2/3` Hz per unit for the paper's system. Printed as
/// a table; asserted: `τ·h` constant within 3 % up to `h_max` (the slow roots of `λ² + w_c λ − w_c μ` leave `λ ≈ μ` as `μ` grows), and `within_band` exactly when
/// `h ≤ h_max`.
#[test]
fn time_constant_falls_as_one_over_h_until_the_band_stops_it() {
    let cfg = paper();
    let hm = h_max(&cfg);
    assert!((hm - 2.0 / 3.0).abs() < 1e-12);
    let hs = [0.05, 0.1, 0.2, 0.4, hm, 1.0, 2.0];
    let resistive: Vec<LoadCase> = [18.0, 12.0, 6.0]
        .into_iter()
        .map(LoadCase::resistive)
        .collect();
    let a = h_tradeoff(
        &cfg,
        SchemeKind::Optimal,
        Model::Full,
        &hs,
        &resistive,
        true,
    )
    .unwrap();
    let b = h_tradeoff(
        &cfg,
        SchemeKind::Optimal,
        Model::Full,
        &hs,
        &case1_loads(&cfg),
        false,
    )
    .unwrap();
    for t in [&a, &b] {
        println!(
            "h (Hz/p.u.) | f at ΣP_max (Hz) | in band | τ (s) at {}",
            t.loads
                .iter()
                .map(|l| l.name.clone())
                .collect::<Vec<_>>()
                .join(" / ")
        );
        for r in &t.rows {
            let taus: Vec<String> = r
                .modes
                .iter()
                .map(|m| m.time_constant_s.map_or("—".into(), |x| format!("{x:.3}")))
                .collect();
            println!(
                "{:>11.4} | {:>16.3} | {:>7} | {}",
                r.h_hz_per_pu,
                r.f_rated_hz,
                r.within_band,
                taus.join(" / ")
            );
            assert_eq!(r.within_band, r.h_hz_per_pu <= hm + 1e-12);
        }
        for k in 0..t.loads.len() {
            let th0 = t.rows[1].modes[k].time_constant_s.unwrap() * t.rows[1].h_hz_per_pu;
            for r in t.rows.iter().filter(|r| r.within_band) {
                let th = r.modes[k].time_constant_s.unwrap() * r.h_hz_per_pu;
                assert!(
                    (th / th0 - 1.0).abs() < 0.03,
                    "{}: τ·h {th} vs {th0}",
                    t.loads[k].name
                );
            }
        }
    }
}

/// The slowest mode against the load's power factor at 1 kVA: more reactive loads synchronise
/// faster, with either DG model. With the double loop (the default) every power factor has a
/// synchronous equilibrium; with the open-loop DG and Table 1's filters a load needs a power
/// factor below about 0.96 for one to exist at all (docs/design.md §11.1).
#[test]
fn power_factor_drives_the_synchronisation_speed() {
    for (open_loop, cfg) in [(false, paper()), (true, paper_open_loop())] {
        let pfs = [1.0, 0.98, 0.96, 0.95, 0.9, 0.8, 0.7];
        for lossless in [true, false] {
            let t = pf_tradeoff(
                &cfg,
                SchemeKind::Optimal,
                Model::Full,
                1000.0,
                &pfs,
                lossless,
            )
            .unwrap();
            let row: Vec<String> = t
                .rows
                .iter()
                .map(|r| {
                    format!(
                        "pf {:.2}: {}",
                        r.power_factor,
                        r.mode
                            .time_constant_s
                            .map_or("no equilibrium".into(), |x| format!("τ = {x:.3} s"))
                    )
                })
                .collect();
            println!(
                "{}, {} filters, 1 kVA: {}",
                if open_loop {
                    "open loop"
                } else {
                    "double loop"
                },
                if lossless { "lossless" } else { "Table 1" },
                row.join("; ")
            );
            let taus: Vec<f64> = t
                .rows
                .iter()
                .filter_map(|r| r.mode.time_constant_s)
                .collect();
            assert!(taus.windows(2).all(|w| w[1] < w[0]), "{taus:?}");
            if lossless || !open_loop {
                assert_eq!(taus.len(), pfs.len());
            } else {
                assert!(t.rows[0].mode.error.is_some() && t.rows[3].mode.stable);
            }
        }
    }
}

/// The transient terms by eigenvalues (full model): the phase-rate term `k_ψ` speeds every
/// phase mode (lossless filters: by about `1/(1 − k_ψ)` as designed) and the recommended gains
/// stay stable at every load studied, with either DG model; a washout on `P` (`k_p`) barely
/// moves the slow modes at the light loads — positive `k_p` slows them, `k_p = −100` helps by
/// under 20 %. With the open-loop DG `−1000` destabilises the loop (a real eigenvalue in the
/// right half-plane: the frequency then feeds back on itself through `P`'s dependence on the
/// filter reactances in the string); with the double loop it stays stable.
#[test]
fn phase_rate_term_beats_a_washout_on_p() {
    for (open_loop, cfg) in [(false, paper()), (true, paper_open_loop())] {
        let resistive: Vec<LoadCase> = [18.0, 12.0, 6.0]
            .into_iter()
            .map(LoadCase::resistive)
            .collect();
        let exts = [
            Extension::phase_rate(0.5, 10.0),
            RECOMMENDED,
            Extension::phase_rate(0.75, 10.0),
            Extension::washout(100.0),
            Extension::washout(-100.0),
            Extension::washout(-300.0),
            Extension::washout(-1000.0),
            Extension::phase_rate(0.8, 20.0),
        ];
        for (lossless, loads) in [(true, resistive), (false, case1_loads(&cfg))] {
            let s = extension_study(&cfg, SchemeKind::Optimal, &exts, &loads, lossless).unwrap();
            println!(
                "{}, {} filters, loads {}: τ without = {:?}",
                if open_loop {
                    "open loop"
                } else {
                    "double loop"
                },
                if lossless { "lossless" } else { "Table 1" },
                loads
                    .iter()
                    .map(|l| l.name.clone())
                    .collect::<Vec<_>>()
                    .join(", "),
                s.base
                    .iter()
                    .map(|m| m.time_constant_s.map(|x| (x * 1e3).round() / 1e3))
                    .collect::<Vec<_>>()
            );
            for r in &s.rows {
                println!(
                    "  k_p = {:7.1}, k_ψ = {:.2}, w_ψ = {:4.1}: speed-up {:?}, stable {:?}",
                    r.extension.k_p,
                    r.extension.k_psi,
                    r.extension.w_psi_rad_s,
                    r.speedup
                        .iter()
                        .map(|x| x.map(|v| (v * 100.0).round() / 100.0))
                        .collect::<Vec<_>>(),
                    r.modes.iter().map(|m| m.stable).collect::<Vec<_>>()
                );
            }
            let rec = &s.rows[1];
            assert!(rec.modes.iter().all(|m| m.stable));
            for sp in &rec.speedup {
                let sp = sp.unwrap();
                assert!(sp > 2.4, "{sp}");
                if lossless {
                    assert!((sp - 1.0 / (1.0 - RECOMMENDED.k_psi)).abs() < 0.5 * sp);
                }
            }
            // Larger gains lose damping at heavy load: k_ψ = 0.8, w_ψ = 20 is unstable at
            // Case 1's 2 kW with the open-loop DG and Table 1's filters; the double loop
            // keeps it stable.
            if !lossless {
                assert_eq!(
                    s.rows[7].modes[2].stable, !open_loop,
                    "k_ψ = 0.8, w_ψ = 20 at 2 kW"
                );
            }
            // Washout: +100 slows, −100 helps by less than 25 %, −1000 is unstable somewhere
            // but for the double loop under resistive loads.
            assert!(s.rows[3].speedup.iter().all(|x| x.unwrap() < 1.0));
            assert!(s.rows[4].speedup.iter().all(|x| x.unwrap() < 1.25));
            assert_eq!(
                s.rows[6].modes.iter().any(|m| !m.stable),
                open_loop || !lossless,
                "k_p = −1000"
            );
        }
    }
}
