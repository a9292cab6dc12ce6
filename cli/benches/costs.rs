//! `cargo bench -p cascade-fmu`: criterion's statistics for the costs `cascade-fmu bench --json`
//! reports in one run (the same code: `cascade_fmu::bench`): the controller step in f32 and f64,
//! the network step per fidelity for n = 3, 10, 100, 1000, `fmi2DoStep` + `fmi2GetReal` of each
//! FMU and of the C reference FMU through our importer, and 50 ms of Case 1 by co-simulation
//! and natively. Eigenvalues: `cargo bench -p stability` (and the 1000-DG string in
//! `cascade-fmu bench`, seconds per run).

use cascade_fmu::bench::{call_loops, case1, string_model, STRING_LENGTHS};
use controller::{Curves, DgLaw, FrontEndState, Measurement, Real};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use network::{Fidelity, NetInputs};
use sim::{Loop, Plant, SchemeKind};
use std::hint::black_box;

fn paper() -> design::Config {
    design::Config::from_toml_str(cascade_fmu::simulate::PAPER_CONFIG).unwrap()
}

fn law<R: Real>(c: &mut Criterion, name: &str) {
    let cfg = paper();
    let table = cfg.table().unwrap();
    let (x, g, s) = table.flat::<R>();
    let curves = Curves::new(&x, &g, &s).unwrap();
    let law = DgLaw::new(
        cfg.params(1, false).convert::<R>(),
        R::from_f64(controller::SAMPLE_PERIOD_S),
    )
    .unwrap();
    let mut st = law.initial_state(&curves, R::ZERO);
    let mut fe = FrontEndState::<R>::default();
    let m = Measurement {
        i_rms_a: R::from_f64(6.0),
        p_w: R::from_f64(177.0),
        q_var: R::from_f64(60.0),
    };
    c.bench_function(&format!("controller step {name}"), |b| {
        b.iter(|| law.step(&curves, &mut st, black_box(&m)))
    });
    let (v, i) = (R::from_f64(50.0), R::from_f64(8.0));
    c.bench_function(&format!("controller step_instantaneous {name}"), |b| {
        b.iter(|| law.step_instantaneous(&curves, &mut st, &mut fe, black_box(v), black_box(i)))
    });
}

fn controller(c: &mut Criterion) {
    law::<f32>(c, "f32");
    law::<f64>(c, "f64");
}

fn network_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("network step");
    for fid in [Fidelity::Phasor, Fidelity::Emt] {
        for n in STRING_LENGTHS {
            let (mut m, load) = string_model(n, fid).unwrap();
            let w = std::f64::consts::TAU * 50.0;
            let (v, th, om) = (vec![110.0 / n as f64; n], vec![0.0; n], vec![w; n]);
            let vi = vec![50.0 / n as f64; n];
            let inp = NetInputs {
                v_rms: &v,
                theta_rad: &th,
                omega_rad_s: &om,
                v_inst: &vi,
                load,
            };
            g.bench_with_input(BenchmarkId::new(fid.name(), n), &n, |b, _| {
                b.iter(|| {
                    m.step(controller::SAMPLE_PERIOD_S, black_box(&inp))
                        .unwrap();
                })
            });
        }
    }
    g.finish();
}

fn fmu_calls(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let fmus = dir.path().join("fmus");
    cascade_package::fmu::build_all(&paper(), &fmus).unwrap();
    let (loops, reference) = call_loops(&fmus, dir.path()).unwrap();
    let mut g = c.benchmark_group("fmi2DoStep + fmi2GetReal");
    for (name, mut l) in loops {
        g.bench_function(name, |b| b.iter(|| l.call().unwrap()));
    }
    match reference {
        Ok(mut r) => {
            g.bench_function("Dahlquist_c_reference", |b| b.iter(|| r.call().unwrap()));
        }
        Err(e) => eprintln!("no C reference FMU: {e}"),
    }
    g.finish();
    // 50 ms of Case 1 (640 communication steps) per iteration.
    let plant = Plant::new(paper()).unwrap();
    let mut g = c.benchmark_group("Case 1, 50 ms");
    g.sample_size(10);
    for fid in [Fidelity::Phasor, Fidelity::Emt] {
        let sc = case1(controller::SAMPLE_PERIOD_S, 0.05).unwrap();
        let steps = 640;
        g.bench_function(format!("co-simulation {}", fid.name()), |b| {
            b.iter_batched(
                || {
                    let mut sys =
                        cascade_fmu::cosim::system(&fmus, &plant, &sc, fid, SchemeKind::Optimal)
                            .unwrap();
                    sys.initialize(0.0, sc.run.t_end_s).unwrap();
                    sys
                },
                |mut sys| {
                    for _ in 0..steps {
                        sys.step(sc.run.dt_s).unwrap();
                    }
                    sys
                },
                criterion::BatchSize::PerIteration,
            )
        });
        let flat = plant.table.flat::<f64>();
        g.bench_function(format!("native {}", fid.name()), |b| {
            b.iter_batched(
                || Loop::new(&plant, &sc, &flat, SchemeKind::Optimal, fid).unwrap(),
                |mut lp| {
                    for _ in 0..steps {
                        lp.advance().unwrap();
                    }
                    lp.snapshot().i_rms_a
                },
                criterion::BatchSize::PerIteration,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, controller, network_step, fmu_calls);
criterion_main!(benches);
