//! The parent process: opens every FMU, builds each one's case list (with the next FMU as the
//! "other"), lists the cases or runs them through [`crate::runner`], and reports one line per
//! failing case and per FMU the counts.

use std::collections::HashSet;
use std::fs;
use std::time::Instant;

use crate::harness::Target;
use crate::runner::run_children;
use crate::{cases, Options};

pub fn suite(o: &Options) -> Result<bool, String> {
    let started = Instant::now();
    let targets = o
        .fmus
        .iter()
        .map(|p| Target::open(p))
        .collect::<Result<Vec<_>, _>>()?;
    let exe = std::env::current_exe().map_err(|e| format!("own executable: {e}"))?;
    let scratch = std::env::temp_dir().join(format!("fmu-misuse-{}", std::process::id()));
    fs::create_dir_all(&scratch).map_err(|e| format!("{}: {e}", scratch.display()))?;
    let (mut passed_all, mut failed_all) = (0usize, 0usize);
    for (k, t) in targets.iter().enumerate() {
        let other = (targets.len() > 1).then(|| &targets[(k + 1) % targets.len()]);
        let cases = cases::all(t, other);
        let mut seen = HashSet::new();
        for c in &cases {
            if !seen.insert(c.name.as_str()) {
                return Err(format!("duplicate case name {}", c.name));
            }
        }
        let selected: Vec<&cases::Case> = cases
            .iter()
            .filter(|c| o.only.as_ref().is_none_or(|s| c.name.contains(s.as_str())))
            .collect();
        if o.list {
            for c in &selected {
                println!("{} {}: {}", t.name, c.name, c.spec);
            }
            continue;
        }
        let t0 = Instant::now();
        let results = run_children(o, &exe, &scratch, t, other, &selected);
        let mut failed = 0;
        for (c, r) in selected.iter().zip(&results) {
            match r {
                Ok(ms) => {
                    if o.verbose {
                        println!("ok   {} {} ({ms} ms)", t.name, c.name);
                    }
                }
                Err(reason) => {
                    failed += 1;
                    println!("FAIL {} {}: {reason}", t.name, c.name);
                }
            }
        }
        let passed = results.len() - failed;
        println!(
            "misuse {}: {passed} passed, {failed} failed ({:.1} s)",
            t.name,
            t0.elapsed().as_secs_f64()
        );
        passed_all += passed;
        failed_all += failed;
    }
    let _ = fs::remove_dir_all(&scratch);
    if !o.list && targets.len() > 1 {
        println!(
            "misuse total: {passed_all} passed, {failed_all} failed ({:.1} s)",
            started.elapsed().as_secs_f64()
        );
    }
    Ok(failed_all == 0)
}
