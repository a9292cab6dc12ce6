//! The output record the firmware, the C drivers and the host exchange: per step and DG the 11
//! floats of `controller::Output` as f32 bits and its flags, [`WORDS`] little-endian words (the
//! EMT record adds the bridge voltage command: [`EMT_NAMES`]); its names and units, reading a
//! file of records and comparing two word for word.

use controller::Output;
use std::fmt::Write as _;
use std::path::Path;

pub const WORDS: usize = 12;
pub const NAMES: [&str; WORDS] = [
    "f",
    "omega",
    "theta",
    "theta_rad",
    "V_ref",
    "v_ref",
    "sin",
    "cos",
    "phi",
    "P_f",
    "Q_f",
    "flags",
];
pub const UNITS: [&str; WORDS] = [
    "Hz", "rad/s", "turns", "rad", "V", "V", "", "", "", "W", "var", "",
];
/// The EMT record (law + front end + line drop + double loop): the law's words, then the
/// bridge voltage command `u` (V) as f32 bits.
pub const EMT_NAMES: [&str; WORDS + 1] = [
    "f",
    "omega",
    "theta",
    "theta_rad",
    "V_ref",
    "v_ref",
    "sin",
    "cos",
    "phi",
    "P_f",
    "Q_f",
    "flags",
    "u",
];

pub fn f32_words(o: &Output<f64>) -> [u32; WORDS] {
    let b = |x: f64| (x as f32).to_bits();
    [
        b(o.f_hz),
        b(o.omega_rad_s),
        b(o.theta_turns),
        b(o.theta_rad),
        b(o.v_ref_rms_v),
        b(o.v_ref_v),
        b(o.sin_theta),
        b(o.cos_theta),
        b(o.phi),
        b(o.p_f_w),
        b(o.q_f_w),
        o.flags.0,
    ]
}

pub fn f64_values(o: &Output<f64>) -> [f64; WORDS - 1] {
    [
        o.f_hz,
        o.omega_rad_s,
        o.theta_turns,
        o.theta_rad,
        o.v_ref_rms_v,
        o.v_ref_v,
        o.sin_theta,
        o.cos_theta,
        o.phi,
        o.p_f_w,
        o.q_f_w,
    ]
}

pub fn read_words(p: &Path) -> Result<Vec<u32>, String> {
    let b = std::fs::read(p).map_err(|e| format!("{}: {e}", p.display()))?;
    if b.len() % 4 != 0 {
        return Err(format!(
            "{}: {} bytes is not whole words",
            p.display(),
            b.len()
        ));
    }
    Ok(b.chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect())
}

/// Compares two output files of records of `names.len()` words word for word; returns
/// (records, mismatching records, report).
pub fn compare_words(a: &[u32], b: &[u32], n_dg: usize, names: &[&str]) -> (usize, usize, String) {
    let mut report = String::new();
    let words = names.len();
    let records = a.len().max(b.len()) / words;
    if a.len() != b.len() {
        writeln!(report, "length differs: {} vs {} words", a.len(), b.len()).unwrap();
    }
    let mut bad = 0;
    for (r, (x, y)) in a.chunks_exact(words).zip(b.chunks_exact(words)).enumerate() {
        if x != y {
            if bad < 5 {
                for (j, (p, q)) in x.iter().zip(y).enumerate() {
                    if p != q {
                        writeln!(
                            report,
                            "step {} DG {}: {} 0x{p:08x} ({}) vs 0x{q:08x} ({})",
                            r / n_dg,
                            r % n_dg + 1,
                            names[j],
                            f32::from_bits(*p),
                            f32::from_bits(*q)
                        )
                        .unwrap();
                    }
                }
            }
            bad += 1;
        }
    }
    if a.len() != b.len() {
        bad = bad.max(1);
    }
    (records, bad, report)
}
