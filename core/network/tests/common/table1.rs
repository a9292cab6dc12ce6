//! The string of the EMT tests and benchmark (`core/network/tests/composite.rs`,
//! `core/network/benches/emt.rs`, which includes this file by path).

use network::{Branch, Circuit};

/// `n` DGs with Table 1's filters (or, `cap = false`, the same without capacitors), lines
/// cycling 1.5/1.6/1.2 mH with 0.05 Ω.
pub fn circuit(n: usize, cap: bool) -> Circuit {
    let lines = [1.5e-3, 1.6e-3, 1.2e-3];
    Circuit::new(
        (0..n)
            .map(|k| Branch {
                l_f_h: 1.5e-3,
                r_f_ohm: 0.4,
                c_f_f: if cap { 20e-6 } else { 0.0 },
                r_d_ohm: if cap { 3.3 } else { 0.0 },
                l_line_h: lines[k % 3],
                r_line_ohm: 0.05,
            })
            .collect(),
    )
    .unwrap()
}
