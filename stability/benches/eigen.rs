//! `cargo bench -p stability`: analysis cost against the string length. The 1000-DG string is
//! timed by `cargo run --release -p stability --example report` (seconds per run, too long for
//! criterion's repetitions).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use stability::configs::{lossless, synthetic_string};
use stability::{analyse, AnalysisOptions, Microgrid, Model, SchemeKind};
use std::path::PathBuf;

fn bench(c: &mut Criterion) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/paper.toml");
    let base = lossless(&design::Config::from_file(&path).unwrap());
    let load = network::Load {
        r_ohm: 12.0,
        l_h: 0.0,
    };
    let opts = AnalysisOptions {
        participation: Some(false),
        ..AnalysisOptions::default()
    };
    let mut g = c.benchmark_group("analyse");
    g.sample_size(10);
    for n in [3usize, 30, 100, 300] {
        let sys =
            Microgrid::new(&synthetic_string(&base, n).unwrap(), SchemeKind::Optimal).unwrap();
        for model in [Model::Paper, Model::Full] {
            g.bench_with_input(BenchmarkId::new(model.name(), n), &n, |b, _| {
                b.iter(|| analyse(&sys, &load, model, &opts).unwrap())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
