//! Many instances at once, and instances in several threads: each bit for bit equal to the
//! same run of a single instance alone.
//!
//! FMI 2.0: with `canBeInstantiatedOnlyOncePerProcess = false` any number of instances may
//! exist; instances are independent (no shared state), and different instances may be called
//! from different threads (calls on one instance are never concurrent).

use super::{begin, case, final_state, run, same_trace, step_k, Case, Scenario, Trace};
use crate::harness::{Inst, Target};

pub fn cases(_t: &Target, v: &mut Vec<Case>) {
    v.push(case(
        "instances/50-interleaved",
        "50 live instances with different configurations and inputs, stepped in turn: each equal to the same run alone, bit for bit",
        |cx| {
            let t = cx.t;
            if t.cs.can_be_instantiated_only_once_per_process {
                return Ok(());
            }
            const M: usize = 50;
            let scs: Vec<Scenario> = (0..M).map(|k| Scenario::varied(t, k as u32, 40)).collect();
            let insts = (0..M)
                .map(|k| Inst::new(t, &format!("inst{k}")))
                .collect::<Result<Vec<_>, _>>()?;
            // Initialise in reverse order, step in a rotating order.
            for k in (0..M).rev() {
                begin(&insts[k], &scs[k])?;
            }
            let mut times = vec![0.0; M];
            let mut bits = vec![Vec::new(); M];
            for step in 0..40 {
                for j in 0..M {
                    let k = (j + step * 7) % M;
                    step_k(&insts[k], &scs[k], step, &mut times[k], &mut bits[k])?;
                }
            }
            let mut traces = Vec::new();
            for (k, i) in insts.iter().enumerate() {
                traces.push(Trace {
                    bits: std::mem::take(&mut bits[k]),
                    state: final_state(i)?,
                });
            }
            drop(insts);
            for k in 0..M {
                let alone = run(&Inst::new(t, &format!("inst{k}"))?, &scs[k])?;
                same_trace(&format!("instance {k} of 50"), &alone, &traces[k])?;
            }
            Ok(())
        },
    ));
    for (threads, steps, rounds) in [(4usize, 1500usize, 3usize), (16, 200, 2)] {
        v.push(case(
            format!("threads/{threads}-threads"),
            format!("{threads} threads, each with its own instance ({steps} steps, {rounds} rounds): each equal to the same run in one thread, bit for bit"),
            move |cx| {
                let t = cx.t;
                let scs: Vec<Scenario> =
                    (0..threads).map(|k| Scenario::varied(t, k as u32 + 100, steps)).collect();
                let alone = scs
                    .iter()
                    .enumerate()
                    .map(|(k, sc)| run(&Inst::new(t, &format!("thread{k}"))?, sc))
                    .collect::<Result<Vec<_>, _>>()?;
                for round in 0..rounds {
                    let results: Vec<Result<Trace, String>> = std::thread::scope(|s| {
                        let handles: Vec<_> = scs
                            .iter()
                            .enumerate()
                            .map(|(k, sc)| {
                                s.spawn(move || run(&Inst::new(t, &format!("thread{k}"))?, sc))
                            })
                            .collect();
                        handles
                            .into_iter()
                            .map(|h| h.join().unwrap_or_else(|_| Err("thread panicked".into())))
                            .collect()
                    });
                    for (k, r) in results.into_iter().enumerate() {
                        same_trace(&format!("thread {k}, round {round}"), &alone[k], &r?)?;
                    }
                }
                Ok(())
            },
        ));
    }
    v.push(case(
        "threads/instantiate-free-race",
        "8 threads each creating, running and freeing 25 instances at once: every call succeeds and every run equals the single-threaded one",
        |cx| {
            let t = cx.t;
            let sc = Scenario::new(t, 7, 5);
            let alone = run(&Inst::new(t, "race")?, &sc)?;
            let results: Vec<Result<(), String>> = std::thread::scope(|s| {
                let handles: Vec<_> = (0..8)
                    .map(|_| {
                        let sc = &sc;
                        let alone = &alone;
                        s.spawn(move || {
                            for _ in 0..25 {
                                let r = run(&Inst::new(t, "race")?, sc)?;
                                same_trace("a run in a racing thread", alone, &r)?;
                            }
                            Ok(())
                        })
                    })
                    .collect();
                handles
                    .into_iter()
                    .map(|h| h.join().unwrap_or_else(|_| Err("thread panicked".into())))
                    .collect()
            });
            for r in results {
                r?;
            }
            Ok(())
        },
    ));
}
