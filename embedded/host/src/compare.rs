//! `compare`: the target's outputs against the stored x86_64 f32 run (bit for bit) and against
//! the f64 law (max |f32 − f64| per output), with the instructions per step; prints the
//! summary line.

use std::path::Path;

use crate::case::Case;
use crate::instructions::instructions;
use crate::record::{compare_words, f64_values, read_words, NAMES, UNITS, WORDS};

pub fn compare(
    dir: &Path,
    case: &Case,
    counts: Option<&Path>,
    elf: Option<&Path>,
    tool: &str,
) -> Result<bool, String> {
    let n_dg = case.n_dg();
    let host = read_words(&dir.join("host-f32.bin"))?;
    let target = read_words(&dir.join("target-out.bin"))?;
    // The stored host run must still be what the core computes now.
    if case.host_f32_words() != host {
        return Err("host-f32.bin is stale: run `gen` again".into());
    }
    let (records, bad, report) = compare_words(&target, &host, n_dg);
    let identical = bad == 0 && records == case.n_steps() * n_dg;
    eprint!("{report}");
    eprintln!(
        "embedded: target vs x86_64 f32: {records} records ({} steps x {n_dg} DGs) x {WORDS} words, {bad} records differ",
        records / n_dg.max(1)
    );

    // f32 (target) against the f64 law.
    let f64_run = case.run::<f64>();
    let mut worst = [0.0f64; WORDS - 1];
    for (r, rec) in target.chunks_exact(WORDS).enumerate() {
        let (step, dg) = (r / n_dg, r % n_dg);
        let Some(o) = f64_run.get(dg).and_then(|d| d.get(step)) else {
            break;
        };
        let e = f64_values(o);
        for j in 0..WORDS - 1 {
            let x = f32::from_bits(rec[j]) as f64;
            let mut d = (x - e[j]).abs();
            // Phases wrap: compare on the circle.
            if j == 2 {
                d = (d - d.round()).abs();
            } else if j == 3 {
                let t = std::f64::consts::TAU;
                d = (d - t * (d / t).round()).abs();
            }
            worst[j] = worst[j].max(d);
        }
    }
    eprintln!(
        "embedded: max |f32 - f64| over {} steps x {n_dg} DGs (f64 = the DgController FMU's law):",
        records / n_dg.max(1)
    );
    for j in 0..WORDS - 1 {
        eprintln!("    {:>9}  {:.3e} {}", NAMES[j], worst[j], UNITS[j]);
    }
    // The headline: the largest of the seven reported outputs' differences (each in its own
    // unit), then all seven.
    let shown = [0usize, 2, 4, 5, 8, 9, 10];
    let top = shown
        .iter()
        .copied()
        .max_by(|a, b| worst[*a].total_cmp(&worst[*b]))
        .unwrap_or(0);
    let unit = |j: usize| {
        if UNITS[j].is_empty() {
            String::new()
        } else {
            format!(" {}", UNITS[j])
        }
    };
    let headline = format!(
        "{:.1e}{} ({}; {})",
        worst[top],
        unit(top),
        NAMES[top],
        shown
            .iter()
            .map(|&j| format!("{} {:.1e}{}", NAMES[j], worst[j], unit(j)))
            .collect::<Vec<_>>()
            .join(", ")
    );

    let ipc = match counts {
        Some(p) => {
            let (mean, min, max, rep) = instructions(p, elf, tool, n_dg, records)?;
            eprint!("{rep}");
            format!("{} (mean; min {min}, max {max})", mean.round() as u64)
        }
        None => "not counted".into(),
    };
    println!(
        "embedded: {} steps, bit-identical: {}, max |f32-f64| = {headline}, instructions/step = {ipc}",
        records / n_dg.max(1),
        if identical { "yes" } else { "no" }
    );
    Ok(identical)
}
