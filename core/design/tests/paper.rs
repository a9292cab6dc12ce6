//! The paper's Section 6 dispatch: closed forms of ξ_i and g_i, and the table built from it.

use design::{Config, DispatchTable};

fn paper() -> Config {
    Config::from_file(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/paper.toml"),
    )
    .expect("examples/paper.toml is valid")
}

/// `ξ_1 = 6P_L/31 + 3/310`, `ξ_2 = 10P_L/31 + 1/62`, `ξ_3 = 15P_L/31 − 4/155`.
fn closed_form(p: f64) -> [f64; 3] {
    [
        6.0 * p / 31.0 + 3.0 / 310.0,
        10.0 * p / 31.0 + 1.0 / 62.0,
        15.0 * p / 31.0 - 4.0 / 155.0,
    ]
}

/// The closed forms hold while no unit is at a limit: from ξ_3 > 0 (P_L > 0.8/15 W) to
/// ξ_3 < 1000 W (P_L < 31·(1000 + 4/155)/15 W).
fn no_limit_range() -> (f64, f64) {
    (0.8 / 15.0, 31.0 * (1000.0 + 4.0 / 155.0) / 15.0)
}

#[test]
fn solver_matches_closed_forms_to_1e_9() {
    let pb = paper().problem().unwrap();
    let (lo, hi) = no_limit_range();
    for k in 0..=2000 {
        let p = lo + 1e-6 + (hi - lo - 2e-6) * k as f64 / 2000.0;
        let d = pb.solve(p).unwrap();
        for (got, want) in d.p_w.iter().zip(closed_form(p)) {
            assert!((got - want).abs() <= 1e-9, "P_L = {p}: {got} vs {want}");
        }
        // λ of the unconstrained solution: 3(P_L + 0.05)/31.
        assert!((d.lambda - 3.0 * (p + 0.05) / 31.0).abs() <= 1e-9 * d.lambda.max(1.0));
    }
}

#[test]
fn table_matches_closed_forms_and_sums_to_v_pcc_i() {
    let cfg = paper();
    let t = cfg.table().unwrap();
    assert!(t.exact);
    assert_eq!(t.tolerance_w, 0.0);
    let v = cfg.grid.v_pcc_v;
    let (lo, hi) = no_limit_range();
    let i_lo = t.i_a[0];
    let i_hi = hi / v;
    assert!(lo / v < i_lo, "the table starts at the guard current");
    for k in 0..=3000 {
        let i = i_lo + (i_hi - i_lo) * k as f64 / 3000.0;
        let want = closed_form(v * i);
        let sum: f64 = (0..3).map(|j| t.g(j, i)).sum();
        for (j, w) in want.iter().enumerate() {
            // g_i(I) = ξ_i(V_PCC·I): 660I/31 + 3/310, 1100I/31 + 1/62, 1650I/31 − 4/155.
            assert!(
                (t.g(j, i) - w).abs() <= 1e-9,
                "g_{j}({i}) = {} vs {w}",
                t.g(j, i)
            );
        }
        assert!((sum - v * i).abs() <= 1e-9, "Σ g({i}) = {sum} vs {}", v * i);
    }
}

#[test]
fn table_breakpoints_are_where_units_reach_limits() {
    let cfg = paper();
    let t = cfg.table().unwrap();
    let v = cfg.grid.v_pcc_v;
    let p: Vec<f64> = t.i_a.iter().map(|i| i * v).collect();
    // Guard (1 % of rated current), DG3 at 1000 W, DG2 at 1000 W, everything at 3000 W.
    let want = [30.0, 31.0 * (1000.0 + 4.0 / 155.0) / 15.0, 2600.0, 3000.0];
    assert_eq!(p.len(), want.len(), "{p:?}");
    for (a, b) in p.iter().zip(want) {
        assert!((a - b).abs() < 1e-9, "{p:?}");
    }
    assert_eq!(t.g_w[2][1], 1000.0);
    assert_eq!(t.g_w[1][2], 1000.0);
    // Sum of every column = V_PCC·I.
    for (k, s) in t.g_sum_w.iter().enumerate() {
        assert!((s - v * t.i_a[k]).abs() < 1e-9);
    }
}

#[test]
fn table_round_trips_through_json() {
    let t = paper().table().unwrap();
    let back = DispatchTable::from_json(&t.to_json()).unwrap();
    assert_eq!(t, back);
    let mut bad = t.clone();
    bad.g_w[0][1] = -1.0;
    let e = DispatchTable::from_json(&bad.to_json()).unwrap_err();
    assert!(e.to_string().contains("g_w[0][1]"), "{e}");
    let mut bad = t;
    bad.i_a.swap(1, 2);
    assert!(DispatchTable::from_json(&bad.to_json()).is_err());
    assert!(DispatchTable::from_json("{\"format\": 1}").is_err());
}

#[test]
fn experiment_table_is_exact_too() {
    let cfg = Config::from_file(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples/paper-experiment.toml"),
    )
    .unwrap();
    let t = cfg.table().unwrap();
    assert_eq!(t.n(), 2);
    // DG2 (0.15P²) and DG3 (0.1P² + 0.01P): ξ_2 = 0.4 P_L + 0.02, ξ_3 = 0.6 P_L − 0.02.
    for p in [50.0, 100.0, 300.0] {
        assert!((t.xi(0, p) - (0.4 * p + 0.02)).abs() < 1e-9);
        assert!((t.xi(1, p) - (0.6 * p - 0.02)).abs() < 1e-9);
    }
}
