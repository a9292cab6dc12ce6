//! Property tests: the dispatch is optimal (KKT) at any feasible load, for every cost kind,
//! and the tables reproduce it.

use design::dispatch::kkt_violation;
use design::{Cost, DispatchTable, Problem, Unit};
use proptest::prelude::*;

fn quad_unit() -> impl Strategy<Value = Unit> {
    (1e-4..1.0f64, 0.0..20.0f64, 0.0..200.0f64, 10.0..2000.0f64).prop_map(|(a, b, lo, span)| Unit {
        name: "q".into(),
        cost: Cost::Quadratic { a, b, c: 0.0 },
        p_min_w: lo,
        p_max_w: lo + span,
    })
}

fn linear_unit() -> impl Strategy<Value = Unit> {
    (0.0..20.0f64, 0.0..100.0f64, 10.0..500.0f64).prop_map(|(b, lo, span)| Unit {
        name: "lin".into(),
        cost: Cost::Quadratic { a: 0.0, b, c: 1.0 },
        p_min_w: lo,
        p_max_w: lo + span,
    })
}

fn pwl_unit() -> impl Strategy<Value = Unit> {
    (
        prop::collection::vec((1.0..300.0f64, 0.0..5.0f64), 1..6),
        0.0..10.0f64,
    )
        .prop_map(|(segs, s0)| {
            // Increasing slopes s0 + cumulative increments: convex.
            let mut pts = vec![(0.0, 0.0)];
            let mut slope = s0;
            for (w, ds) in segs {
                slope += ds;
                let (p, c) = *pts.last().unwrap();
                pts.push((p + w, c + slope * w));
            }
            let hi = pts.last().unwrap().0;
            Unit {
                name: "pwl".into(),
                cost: Cost::PiecewiseLinear { points: pts },
                p_min_w: 0.0,
                p_max_w: hi,
            }
        })
}

fn poly_unit() -> impl Strategy<Value = Unit> {
    (0.0..10.0f64, 1e-4..0.1f64, 1e-7..1e-4f64, 10.0..1000.0f64).prop_map(|(b, a, d, hi)| Unit {
        name: "poly".into(),
        cost: Cost::Polynomial {
            coeffs: vec![5.0, b, a, d],
        },
        p_min_w: 0.0,
        p_max_w: hi,
    })
}

fn any_unit() -> impl Strategy<Value = Unit> {
    prop_oneof![quad_unit(), linear_unit(), pwl_unit(), poly_unit()]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// Units inside their limits share one incremental cost; units at a limit have theirs on
    /// the correct side; Σ P_i = P_L.
    #[test]
    fn kkt_holds_for_quadratic_units(units in prop::collection::vec(quad_unit(), 1..8), x in 0.0..=1.0f64) {
        let pb = Problem::new(units.clone()).unwrap();
        let (lo, hi) = pb.range_w();
        let d = pb.solve(lo + x * (hi - lo)).unwrap();
        prop_assert!(kkt_violation(&units, &d) < 1e-9, "violation {}", kkt_violation(&units, &d));
        let sum: f64 = d.p_w.iter().sum();
        prop_assert!((sum - d.p_load_w).abs() <= 1e-9 * d.p_load_w.max(1.0));
        for (u, p) in units.iter().zip(&d.p_w) {
            let inside = *p > u.p_min_w && *p < u.p_max_w;
            if inside {
                let m = u.cost.marginal(*p).0;
                prop_assert!((m - d.lambda).abs() <= 1e-9 * d.lambda.abs().max(1.0));
            } else if *p <= u.p_min_w {
                prop_assert!(u.cost.marginal(*p).1 >= d.lambda - 1e-9 * d.lambda.abs().max(1.0));
            } else {
                prop_assert!(u.cost.marginal(*p).0 <= d.lambda + 1e-9 * d.lambda.abs().max(1.0));
            }
        }
    }

    #[test]
    fn kkt_holds_for_mixed_units(units in prop::collection::vec(any_unit(), 1..6), x in 0.0..=1.0f64) {
        let pb = Problem::new(units.clone()).unwrap();
        let (lo, hi) = pb.range_w();
        let d = pb.solve(lo + x * (hi - lo)).unwrap();
        prop_assert!(kkt_violation(&units, &d) < 1e-7, "violation {}", kkt_violation(&units, &d));
    }

    /// The solution is no worse than any other feasible split (random perturbations that keep
    /// the sum and the limits).
    #[test]
    fn no_feasible_perturbation_is_cheaper(units in prop::collection::vec(any_unit(), 2..6), x in 0.0..=1.0f64, i in 0usize..6, j in 0usize..6, t in -1.0..1.0f64) {
        let pb = Problem::new(units.clone()).unwrap();
        let (lo, hi) = pb.range_w();
        let d = pb.solve(lo + x * (hi - lo)).unwrap();
        let (i, j) = (i % units.len(), j % units.len());
        prop_assume!(i != j);
        let room_up = (units[i].p_max_w - d.p_w[i]).min(d.p_w[j] - units[j].p_min_w);
        let room_down = (d.p_w[i] - units[i].p_min_w).min(units[j].p_max_w - d.p_w[j]);
        let delta = if t >= 0.0 { t * room_up } else { t * room_down };
        let mut p = d.p_w.clone();
        p[i] += delta;
        p[j] -= delta;
        let cost: f64 = units.iter().zip(&p).map(|(u, p)| u.cost.eval(*p)).sum();
        prop_assert!(cost >= d.total_cost - 1e-9 * d.total_cost.abs().max(1.0), "{cost} < {}", d.total_cost);
    }

    /// Exact tables (quadratic, linear, piecewise-linear costs) reproduce the solver anywhere
    /// in their range; polynomial tables stay within their tolerance.
    #[test]
    fn tables_reproduce_the_dispatch(units in prop::collection::vec(any_unit(), 1..5), x in 0.0..=1.0f64) {
        let v = 230.0;
        let pb = Problem::new(units.clone()).unwrap();
        let (lo, hi) = pb.range_w();
        let i_min = (0.01 * hi / v).max(1e-3);
        let t = DispatchTable::build(&pb, v, i_min, 1e-3).unwrap();
        let p_lo = lo.max(v * i_min);
        let p = p_lo + x * (hi - p_lo);
        let d = pb.solve(p).unwrap();
        let tol = if t.exact { 1e-7 * hi.max(1.0) } else { t.tolerance_w * 1.5 + 1e-9 * hi };
        let mut sum = 0.0;
        for (j, want) in d.p_w.iter().enumerate() {
            let got = t.xi(j, p);
            sum += got;
            // Where several units share a flat cost segment, any split is optimal; compare
            // only the total for them.
            let flat = matches!(units[j].cost, Cost::Quadratic { a, .. } if a == 0.0)
                || matches!(units[j].cost, Cost::PiecewiseLinear { .. });
            if !flat {
                prop_assert!((got - want).abs() <= tol, "unit {j}: {got} vs {want}");
            }
        }
        prop_assert!((sum - p).abs() <= tol * units.len() as f64);
    }
}

#[test]
fn polynomial_table_stays_within_its_bound() {
    let units = vec![
        Unit {
            name: "cubic".into(),
            cost: Cost::Polynomial {
                coeffs: vec![0.0, 1.0, 1e-3, 2e-6],
            },
            p_min_w: 0.0,
            p_max_w: 1000.0,
        },
        Unit {
            name: "quad".into(),
            cost: Cost::Quadratic {
                a: 0.002,
                b: 2.0,
                c: 0.0,
            },
            p_min_w: 0.0,
            p_max_w: 800.0,
        },
    ];
    let pb = Problem::new(units).unwrap();
    let t = DispatchTable::build(&pb, 100.0, 0.1, 0.01).unwrap();
    assert!(!t.exact);
    assert!(t.max_error_w <= 0.01);
    // Check densely between the breakpoints, not only where the builder looked.
    let mut worst: f64 = 0.0;
    for k in 0..=20_000 {
        let p = 10.0 + (1800.0 - 10.0) * k as f64 / 20_000.0;
        let d = pb.solve(p).unwrap();
        for (j, want) in d.p_w.iter().enumerate() {
            worst = worst.max((t.xi(j, p) - want).abs());
        }
    }
    assert!(worst <= 0.01, "dense check found {worst} W");
    assert!(t.i_a.len() > 4, "needs refinement: {} points", t.i_a.len());
}
