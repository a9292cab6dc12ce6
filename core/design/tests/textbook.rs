//! Economic dispatch against published textbook examples.

use design::{Cost, Problem, Unit};

fn unit(name: &str, c: f64, b: f64, a: f64, lo: f64, hi: f64) -> Unit {
    Unit {
        name: name.into(),
        cost: Cost::Quadratic { a, b, c },
        p_min_w: lo,
        p_max_w: hi,
    }
}

fn close(got: f64, want: f64, tol: f64) {
    assert!((got - want).abs() <= tol, "{got} vs {want} (±{tol})");
}

/// A. J. Wood, B. F. Wollenberg, G. B. Sheblé, *Power Generation, Operation, and Control*,
/// Example 3A (2nd ed. 1996, also 3rd ed. 2014): fuel cost
/// F1 = 1.1·(510 + 7.2P + 0.00142P²) = 561 + 7.92P + 0.001562P², 150 ≤ P1 ≤ 600;
/// F2 = 310 + 7.85P + 0.00194P², 100 ≤ P2 ≤ 400; F3 = 78 + 7.97P + 0.00482P², 50 ≤ P3 ≤ 200
/// (MW, $/h). Load 850 MW: λ = 9.148 $/MWh, P = 393.2, 334.6, 122.2 MW. No limit binds.
#[test]
fn wood_wollenberg_example_3a() {
    let pb = Problem::new(vec![
        unit("1", 561.0, 7.92, 0.001562, 150.0, 600.0),
        unit("2", 310.0, 7.85, 0.00194, 100.0, 400.0),
        unit("3", 78.0, 7.97, 0.00482, 50.0, 200.0),
    ])
    .unwrap();
    let d = pb.solve(850.0).unwrap();
    close(d.lambda, 9.148, 5e-4);
    close(d.p_w[0], 393.2, 0.05);
    close(d.p_w[1], 334.6, 0.05);
    close(d.p_w[2], 122.2, 0.05);
}

/// The same book, Example 3B: unit 1's fuel at 0.9 $/MBtu,
/// F1 = 0.9·(510 + 7.2P + 0.00142P²) = 459 + 6.48P + 0.00128P². Without limits unit 1
/// would take 704.6 MW; it is held at its 600 MW limit and the others share the rest:
/// P2 = 187.1 MW, P3 = 62.9 MW, λ = 8.576 $/MWh (unit 1's incremental cost 8.016 < λ).
#[test]
fn wood_wollenberg_example_3b_unit_at_limit() {
    let pb = Problem::new(vec![
        unit("1", 459.0, 6.48, 0.00128, 150.0, 600.0),
        unit("2", 310.0, 7.85, 0.00194, 100.0, 400.0),
        unit("3", 78.0, 7.97, 0.00482, 50.0, 200.0),
    ])
    .unwrap();
    let d = pb.solve(850.0).unwrap();
    assert_eq!(d.p_w[0], 600.0);
    close(d.p_w[1], 187.1, 0.05);
    close(d.p_w[2], 62.9, 0.05);
    close(d.lambda, 8.576, 5e-4);
}

/// H. Saadat, *Power System Analysis* (McGraw-Hill, 1999), Examples 7.4 and 7.6:
/// C1 = 500 + 5.3P + 0.004P², C2 = 400 + 5.5P + 0.006P², C3 = 200 + 5.8P + 0.009P² ($/h, MW).
/// 7.4: P_D = 800 MW → λ = 8.5 $/MWh, P = 400, 250, 150 MW.
/// 7.6: limits 200 ≤ P1 ≤ 450, 150 ≤ P2 ≤ 350, 100 ≤ P3 ≤ 225, P_D = 975 MW → unit 1 at its
/// 450 MW limit, λ = 9.4 $/MWh, P2 = 325 MW, P3 = 200 MW.
#[test]
fn saadat_examples_7_4_and_7_6() {
    let free = Problem::new(vec![
        unit("1", 500.0, 5.3, 0.004, 0.0, 1e4),
        unit("2", 400.0, 5.5, 0.006, 0.0, 1e4),
        unit("3", 200.0, 5.8, 0.009, 0.0, 1e4),
    ])
    .unwrap();
    let d = free.solve(800.0).unwrap();
    close(d.lambda, 8.5, 1e-9);
    close(d.p_w[0], 400.0, 1e-9);
    close(d.p_w[1], 250.0, 1e-9);
    close(d.p_w[2], 150.0, 1e-9);
    let limited = Problem::new(vec![
        unit("1", 500.0, 5.3, 0.004, 200.0, 450.0),
        unit("2", 400.0, 5.5, 0.006, 150.0, 350.0),
        unit("3", 200.0, 5.8, 0.009, 100.0, 225.0),
    ])
    .unwrap();
    let d = limited.solve(975.0).unwrap();
    assert_eq!(d.p_w[0], 450.0);
    close(d.lambda, 9.4, 1e-9);
    close(d.p_w[1], 325.0, 1e-9);
    close(d.p_w[2], 200.0, 1e-9);
}
