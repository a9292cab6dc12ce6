//! Prints and writes every number of the stability study (the JSON; `cascade-fmu stability
//! --out` and `demo` draw the figures):
//! `cargo run --release -p stability --example report -- [OUT_DIR]`.
use stability::root_locus::SweepKind;
use stability::*;
use std::path::PathBuf;

fn main() -> Result<(), Error> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "/tmp/stability-report".into()),
    );
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/paper.toml");
    let cfg = design::Config::from_file(&path)?;
    for lossless in [true, false] {
        for model in [Model::Paper, Model::Full] {
            for kind in [SweepKind::Load, SweepKind::Wc] {
                let mut req = SweepRequest::paper(kind, model, 13);
                req.lossless = lossless;
                let res = run_sweep(&cfg, &req)?;
                let dir = out.join(format!(
                    "{}-{}",
                    if lossless { "lossless" } else { "configured" },
                    model.name()
                ));
                write_sweep_json(&res, &dir)?;
                println!(
                    "sweep {} {} lossless={lossless}: all stable {}",
                    kind.name(),
                    model.name(),
                    res.all_stable()
                );
                for p in &res.points {
                    match (&p.slowest, &p.error) {
                        (Some(s), _) => println!(
                            "  {:9.3} slowest {:+.6} {:+.6}i tau {:.3} s zero {:?}",
                            p.value,
                            s.re,
                            s.im,
                            s.time_constant_s.unwrap_or(f64::NAN),
                            p.zero_eigenvalue
                        ),
                        (_, Some(e)) => println!("  {:9.3} {e}", p.value),
                        _ => {}
                    }
                }
            }
        }
    }
    let t = std::time::Instant::now();
    let rep = tradeoff_report(&cfg, &out, controller::SAMPLE_PERIOD_S)?;
    println!(
        "trade-off report in {:?}: {}",
        t.elapsed(),
        out.join("tradeoff.json").display()
    );
    println!(
        "{}",
        serde_json::to_string_pretty(&rep.extension_run).unwrap()
    );
    let r12 = network::Load {
        r_ohm: 12.0,
        l_h: 0.0,
    };
    let c1 = stability::tradeoff::case1_loads(&cfg)[0].load();
    for n in [3usize, 30, 300, 1000] {
        for model in [Model::Paper, Model::Full] {
            for (lossless, load) in [(true, r12), (false, c1)] {
                let r = string_scaling(&cfg, n, model, &load, lossless)?;
                println!(
                    "n={n} {}: {}",
                    model.name(),
                    serde_json::to_string(&r).unwrap()
                );
            }
        }
    }
    Ok(())
}
