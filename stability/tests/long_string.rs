//! Synthetic strings of many DGs, up to 1000.

mod common;

use common::*;
use stability::configs::{lossless, synthetic_string};
use stability::report::string_scaling;
use stability::{analyse, AnalysisOptions, Microgrid, Model, SchemeKind};

/// A string of 30 DGs (the paper's three, ten copies each, scaled so that the whole is the
/// paper's system) has the 3-DG string's eigenvalues among its own: the copies of a DG are
/// interchangeable, so the in-phase subspace reproduces the short string.
#[test]
fn long_string_contains_the_short_strings_spectrum() {
    for (cfg, load) in [
        (paper_lossless(), resistive(12.0)),
        (paper(), case1(&paper())[0]),
    ] {
        let short = Microgrid::new(&cfg, SchemeKind::Optimal).unwrap();
        let long =
            Microgrid::new(&synthetic_string(&cfg, 30).unwrap(), SchemeKind::Optimal).unwrap();
        for model in [Model::Paper, Model::Full] {
            let opts = AnalysisOptions {
                participation: Some(false),
                ..AnalysisOptions::default()
            };
            let a = analyse(&short, &load, model, &opts).unwrap();
            let b = analyse(&long, &load, model, &opts).unwrap();
            assert_eq!(b.spectrum.zero_count(1e-9), 1);
            assert!(b.spectrum.stable_but_rotation());
            for m in a.spectrum.modes.iter().filter(|m| !m.rotational) {
                let near = b
                    .spectrum
                    .modes
                    .iter()
                    .map(|x| (x.lambda() - m.lambda()).norm())
                    .fold(f64::MAX, f64::min);
                assert!(
                    near <= 1e-6 * m.lambda().norm(),
                    "{} {:?}: {} missing ({near:e})",
                    model.name(),
                    load,
                    m.lambda()
                );
            }
            println!(
                "{} model, R = {:.3} Ω: 3 DGs slowest {:.6}, 30 DGs slowest {:.6} ({} states)",
                model.name(),
                load.r_ohm,
                a.spectrum.slowest().unwrap().re,
                b.spectrum.slowest().unwrap().re,
                b.a.nrows()
            );
        }
    }
}

/// The synthetic string keeps the total rating and the dispatch.
#[test]
fn synthetic_string_scales_ratings_and_costs() {
    let base = paper();
    let c = synthetic_string(&base, 1000).unwrap();
    assert_eq!(c.dg.len(), 1000);
    assert!((c.rated_load_w() - base.rated_load_w()).abs() < 1e-9);
    // With equal numbers of copies (999 = 3 × 333) the incremental cost is the base one.
    let d = synthetic_string(&base, 999)
        .unwrap()
        .problem()
        .unwrap()
        .solve(1500.0)
        .unwrap();
    let d0 = base.problem().unwrap().solve(1500.0).unwrap();
    assert!((d.lambda - d0.lambda).abs() < 1e-9 * d0.lambda);
    assert!(synthetic_string(&base, 0).is_err());
    let l = lossless(&base);
    assert_eq!(l.grid.filter.r_f_ohm, Some(0.0));
    assert_eq!(l.grid.filter.l_f_h, base.grid.filter.l_f_h);
}

/// 1000 DGs (3000 states): the eigenvalues of both models — one zero, the rest stable. The
/// time is printed, not asserted (`cargo bench -p stability` and
/// `cargo run --release -p stability --example report` time it properly).
#[test]
fn a_thousand_dg_string() {
    for model in [Model::Paper, Model::Full] {
        let r = string_scaling(&paper(), 1000, model, &resistive(12.0), true).unwrap();
        println!(
            "1000 DGs, lossless filters, 12 Ω, {} model: {} states, build {:.3} s, equilibrium {:.3} s, matrix {:.3} s, eigenvalues {:.3} s; slowest {:?}, zero eigenvalues {}",
            model.name(),
            r.states,
            r.t_build_s,
            r.t_equilibrium_s,
            r.t_matrix_s,
            r.t_eigen_s,
            r.slowest,
            r.zero_count
        );
        assert_eq!(r.states, 3000);
        assert_eq!(r.zero_count, 1);
        assert!(r.stable);
        // Near the 3-DG string's slow eigenvalue: the 1000 DGs are 334 + 333 + 333 copies, so
        // only nearly the paper's system.
        let short = analyse(
            &Microgrid::new(&paper_lossless(), SchemeKind::Optimal).unwrap(),
            &resistive(12.0),
            model,
            &AnalysisOptions::default(),
        )
        .unwrap();
        let s0 = short.spectrum.slowest().unwrap().re;
        let s = r.slowest.unwrap();
        assert!(
            (s[0] - s0).abs() < 1e-3 * s0.abs() && s[1].abs() < 1e-9,
            "{s:?} vs {s0}"
        );
    }
}
