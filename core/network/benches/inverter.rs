//! `cargo bench -p network --bench inverter`: one closed-loop frequency response
//! (`Inverter::response`, what the phasor network evaluates per DG and step) and one
//! closed-loop matrix (`Inverter::closed_loop`), Table 1's filter at 12.8 kHz.

use controller::InnerGains;
use criterion::{criterion_group, criterion_main, Criterion};
use network::inverter::{Inverter, LcFilter};
use std::f64::consts::TAU;
use std::hint::black_box;
use std::time::Duration;

fn inverter(c: &mut Criterion) {
    let gains = InnerGains {
        kp_v_a_per_v: 0.045,
        kr_v_a_per_vs: 2.4,
        w_r_rad_s: 0.0,
        kp_i_v_per_a: 7.4,
        k_ff_i: 1.0,
        k_ff_v: 1.0,
        u_max_v: f64::INFINITY,
    };
    let inv = Inverter::new(LcFilter::TABLE_1, gains, controller::SAMPLE_PERIOD_S).unwrap();
    let mut g = c.benchmark_group("inverter");
    g.warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    let mut w = TAU * 50.0;
    g.bench_function("response", |b| {
        b.iter(|| {
            // A slightly different frequency every call, as the phasor network's.
            w += 1e-6;
            black_box(inv.response(black_box(w), black_box(w + 0.1)))
        })
    });
    g.bench_function("closed_loop", |b| {
        b.iter(|| black_box(inv.closed_loop(black_box(w))))
    });
    g.finish();
}

criterion_group!(benches, inverter);
criterion_main!(benches);
