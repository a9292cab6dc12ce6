//! `cargo bench -p network --bench emt`: one held EMT step (`Emt::step_into` of 1/12800 s) by
//! substeps and by the composite map, for strings of n DGs (Table 1's filters: all with a
//! capacitor; and without capacitors) and m = 1, 16, 64 substeps. The cost model of
//! `network::emt` (`composite_pays`) is fitted to these: the substep terms from the
//! difference between m = 64 and m = 16, the map's from the composite times less the parts
//! both share (the m = 1 substep time less one substep).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use network::emt::{Emt, Outputs, StepMethod};
use network::Load;
use std::hint::black_box;
use std::time::Duration;

const DT: f64 = controller::SAMPLE_PERIOD_S;

#[path = "../tests/common/table1.rs"]
mod table1;
use table1::circuit;

fn held_step(c: &mut Criterion) {
    let load = Load {
        r_ohm: 12.0,
        l_h: 5e-3,
    };
    for cap in [true, false] {
        for m in [1usize, 16, 64] {
            let mut g = c.benchmark_group(format!(
                "emt held step, {m} substeps, {}",
                if cap { "with C_f" } else { "without C_f" }
            ));
            g.warm_up_time(Duration::from_millis(300))
                .measurement_time(Duration::from_secs(1));
            for n in [1usize, 3, 10, 32, 64, 100] {
                for method in [StepMethod::Substeps, StepMethod::Composite] {
                    // h_max just above dt/m: m substeps.
                    let mut e = Emt::new(circuit(n, cap), DT / m as f64 * (1.0 + 1e-9)).unwrap();
                    e.set_method(method);
                    let mut out: Outputs = e.step(DT, &load, &vec![0.0; n]).unwrap();
                    assert_eq!(e.used_composite(), method == StepMethod::Composite);
                    let mut u = vec![0.0; n];
                    let mut k = 0u32;
                    g.bench_with_input(BenchmarkId::new(format!("{method:?}"), n), &n, |b, _| {
                        b.iter(|| {
                            k = k.wrapping_add(1);
                            u.fill(f64::from(k % 256));
                            e.step_into(DT, &load, black_box(&u), &mut out).unwrap();
                        })
                    });
                }
            }
            g.finish();
        }
    }
}

criterion_group!(benches, held_step);
criterion_main!(benches);
