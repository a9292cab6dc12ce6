//! The composite map of a held EMT step against the substeps it composes: the same
//! discretisation, so results equal to rounding; the exact invariants (open circuit, DGs
//! without a filter capacitor) exactly; and the rule that chooses between them.

use network::emt::{Emt, Outputs, State, StepMethod};
use network::{Branch, Circuit, Load};
use proptest::prelude::*;

mod common;

/// Relative tolerance: every state entry and output of the composite run within `TOL` times
/// the scale of the substep run (see `run_both`), at every step of a run of up to 60 steps.
const TOL: f64 = 1e-12;

/// The tolerance of a run of `steps` steps. The trapezoidal rule does not dissipate (a
/// lossless LC filter keeps its energy), so in a weakly damped circuit two roundings drift
/// apart linearly in time: `TOL` per 60 steps. (The largest deviation seen in 260,000 random
/// runs: 5.6e-13 per 60 steps.)
fn tol(steps: usize) -> f64 {
    TOL * (steps as f64 / 60.0).max(1.0)
}

fn branch(no_inductance: bool) -> impl Strategy<Value = Branch> {
    (
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
        1e-4..5e-3f64,
        0.0..1.0f64,
        1e-6..1e-4f64,
        0.1..10.0f64,
        1e-4..3e-3f64,
        0.0..0.5f64,
    )
        .prop_map(
            move |(cap, damped, line, l_f, r_f, c_f, r_d, l_line, r_line)| {
                if cap {
                    Branch {
                        l_f_h: l_f,
                        r_f_ohm: r_f,
                        c_f_f: c_f,
                        r_d_ohm: if damped { r_d } else { 0.0 },
                        l_line_h: if line && !no_inductance { l_line } else { 0.0 },
                        r_line_ohm: if line { r_line } else { 0.0 },
                    }
                } else {
                    Branch {
                        l_f_h: if no_inductance { 0.0 } else { l_f },
                        r_f_ohm: r_f,
                        c_f_f: 0.0,
                        r_d_ohm: 0.0,
                        l_line_h: if line && !no_inductance { l_line } else { 0.0 },
                        r_line_ohm: if line { r_line } else { 0.0 },
                    }
                }
            },
        )
}

/// A circuit and a load; with `no_inductance`, L_tot = 0 (only the DGs' capacitors store
/// energy, the string current is algebraic).
fn circuit_and_load() -> impl Strategy<Value = (Circuit, Load)> {
    (any::<bool>(), 1usize..=8).prop_flat_map(|(no_l, n)| {
        (
            prop::collection::vec(branch(no_l), n),
            0u8..4,
            0.5..100.0f64,
            1e-4..2e-2f64,
        )
            .prop_map(move |(b, kind, r, l)| {
                let load = match kind {
                    0 => Load::OPEN,
                    1 => Load {
                        r_ohm: 0.0,
                        l_h: 0.0,
                    },
                    2 => Load { r_ohm: r, l_h: 0.0 },
                    _ => Load {
                        r_ohm: r,
                        l_h: if no_l { 0.0 } else { l },
                    },
                };
                (Circuit::new(b).unwrap(), load)
            })
    })
}

fn state(n: usize) -> impl Strategy<Value = State> {
    (
        prop::collection::vec(-50.0..50.0f64, n),
        prop::collection::vec(-400.0..400.0f64, n),
        -50.0..50.0f64,
    )
        .prop_map(|(i_f_a, v_c_v, i_s_a)| State {
            i_f_a,
            v_c_v,
            i_s_a,
        })
}

fn empty_outputs() -> Outputs {
    Outputs {
        i_s_a: 0.0,
        v_out_v: Vec::new(),
        p_w: Vec::new(),
        v_pcc_v: 0.0,
    }
}

/// The largest deviation of `b` from `a` relative to `scale`.
fn rel(a: &[f64], b: &[f64], scale: f64) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / scale)
        .fold(0.0, f64::max)
}

fn currents(s: &State) -> Vec<f64> {
    let mut v = s.i_f_a.clone();
    v.push(s.i_s_a);
    v
}

/// One held step: its length, load and source voltages.
type Step = (f64, Load, Vec<f64>);

/// Runs `steps` on `a` (the reference: substeps) and `b` from state `x0`; checks the exact
/// invariants (a DG without a capacitor: `i_f = i_s`, `v_c` untouched; open circuit:
/// `i_s = 0`) on both and returns the largest deviation of `b` from `a` (states and outputs)
/// relative to the scale of `a`'s run, or `None` when the circuit has no defined current (both
/// refuse it alike).
fn run_both(mut a: Emt, mut b: Emt, x0: &State, steps: &[Step]) -> Option<f64> {
    a.set_state(x0.clone()).unwrap();
    b.set_state(x0.clone()).unwrap();
    let c = a.circuit().clone();
    let (mut oa, mut ob) = (empty_outputs(), empty_outputs());
    let mut traj = Vec::new();
    for (dt, load, u) in steps {
        match (
            a.step_into(*dt, load, u, &mut oa),
            b.step_into(*dt, load, u, &mut ob),
        ) {
            (Ok(()), Ok(())) => {}
            (Err(x), Err(y)) => {
                assert_eq!(x, y);
                assert!(x.0.contains("neither inductance nor resistance"), "{x}");
                return None;
            }
            (x, y) => panic!("{x:?} vs {y:?}"),
        }
        assert!(!a.used_composite());
        for s in [a.state(), b.state()] {
            for (k, br) in c.branches.iter().enumerate() {
                if br.c_f_f == 0.0 {
                    assert_eq!(s.i_f_a[k].to_bits(), s.i_s_a.to_bits(), "DG {k}: i_f = i_s");
                    assert_eq!(s.v_c_v[k].to_bits(), x0.v_c_v[k].to_bits(), "DG {k}: v_c");
                }
            }
            if load.is_open() {
                assert_eq!(s.i_s_a, 0.0);
            }
        }
        traj.push((a.state().clone(), b.state().clone(), oa.clone(), ob.clone()));
    }
    // The scale: the largest state entry, source voltage or output of the reference run (SI
    // units, currents and voltages alike: a current that is the small remainder of a decayed
    // transient is computed from the transient's larger values, and rounds like them).
    let entries = |s: &State, o: &Outputs| {
        let mut v = currents(s);
        v.extend(&s.v_c_v);
        v.extend(&o.v_out_v);
        v.push(o.v_pcc_v);
        v
    };
    let scale = traj
        .iter()
        .flat_map(|t| entries(&t.0, &t.2))
        .chain(steps.iter().flat_map(|s| s.2.iter().copied()))
        .fold(1e-300, |m: f64, x| m.max(x.abs()));
    let mut err: f64 = 0.0;
    for (s, t, os, ot) in &traj {
        err = err.max(rel(&entries(s, os), &entries(t, ot), scale));
        err = err.max(rel(&os.p_w, &ot.p_w, scale * scale));
    }
    Some(err)
}

fn with_method(c: &Circuit, h_max: f64, m: StepMethod) -> Emt {
    let mut e = Emt::new(c.clone(), h_max).unwrap();
    e.set_method(m);
    e
}

/// Source voltages of step k (a few hundred volts, different for each DG and step).
fn sources(n: usize, k: usize, seed: f64) -> Vec<f64> {
    (0..n)
        .map(|j| 300.0 * (0.37 * k as f64 + 1.3 * j as f64 + seed).sin())
        .collect()
}

fn case() -> impl Strategy<Value = (Circuit, Load, f64, f64, State, Vec<Vec<f64>>)> {
    (circuit_and_load(), 1e-5..1e-3f64, 0.5..64.0f64).prop_flat_map(|((c, load), dt, div)| {
        let n = c.n();
        (
            Just(c),
            Just(load),
            Just(dt),
            Just(dt / div),
            state(n),
            prop::collection::vec(prop::collection::vec(-400.0..400.0f64, n), 60),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// 60 steps of the composite map against the substeps, from a random state, with random
    /// source voltages.
    #[test]
    fn the_composite_step_is_the_substeps_to_rounding(
        (c, load, dt, h_max, x0, u) in case()
    ) {
        let steps: Vec<Step> = u.into_iter().map(|u| (dt, load, u)).collect();
        let sub = with_method(&c, h_max, StepMethod::Substeps);
        let comp = with_method(&c, h_max, StepMethod::Composite);
        if let Some(err) = run_both(sub, comp, &x0, &steps) {
            prop_assert!(err <= TOL, "relative deviation {err:e}");
        }
    }

    /// The automatic choice over runs of keys that change (two loads, the open circuit, and
    /// a doubled step: the same substep length, twice the substeps), long enough for the
    /// map to be built and used, against the substeps.
    #[test]
    fn the_automatic_choice_is_the_substeps_to_rounding(
        ((c, load), dt, div, x0, load_b, blocks) in circuit_and_load().prop_flat_map(|(c, l)| {
            let n = c.n();
            (
                Just((c, l)),
                1e-5..1e-3f64,
                0.5..64.0f64,
                state(n),
                (0.5..100.0f64, 0.0..2e-2f64),
                prop::collection::vec((0usize..4, 1usize..80), 1..8),
            )
        })
    ) {
        let load_b = Load { r_ohm: load_b.0, l_h: if load.l_h == 0.0 { 0.0 } else { load_b.1 } };
        let keys = [(dt, load), (dt, load_b), (2.0 * dt, load), (dt, Load::OPEN)];
        let n = c.n();
        let mut steps = Vec::new();
        for (key, len) in blocks {
            for _ in 0..len {
                let k = steps.len();
                steps.push((keys[key].0, keys[key].1, sources(n, k, 0.0)));
            }
        }
        let sub = with_method(&c, dt / div, StepMethod::Substeps);
        let auto = with_method(&c, dt / div, StepMethod::Auto);
        if let Some(err) = run_both(sub, auto, &x0, &steps) {
            prop_assert!(err <= tol(steps.len()), "relative deviation {err:e} in {} steps", steps.len());
        }
    }
}

/// Table 1's filters, lines cycling 1.5/1.6/1.2 mH.
fn paper(n: usize) -> Circuit {
    common::table1::circuit(n, true)
}

const DT: f64 = controller::SAMPLE_PERIOD_S;
const LOAD: Load = Load {
    r_ohm: 12.0,
    l_h: 5e-3,
};

/// The rule of the module docs: a string of n DGs with capacitors has the reduced state
/// p = 2n + 1 and p + n columns to build; the map is used from the `2 (p + n)`-th step of a
/// key on, when it is cheaper than the substeps.
#[test]
fn the_map_is_built_for_a_key_that_repeats_and_used_where_it_is_cheaper() {
    let n = 3;
    let cols = (2 * n + 1 + n) as u64;
    // Case 1: 16 substeps of 5 µs.
    let mut e = Emt::new(paper(n), 5e-6).unwrap();
    for k in 1..=3 * cols {
        e.step(DT, &LOAD, &sources(n, k as usize, 0.0)).unwrap();
        assert_eq!(e.used_composite(), k >= 2 * cols, "step {k}");
        let s = e.schedule().unwrap();
        assert_eq!(
            (s.h_s, s.substeps, s.load, s.seen),
            (DT / 16.0, 16, LOAD, k)
        );
    }
    // Another load: counted afresh; the first one again: afresh too (its map went with it).
    let other = Load {
        r_ohm: 20.0,
        l_h: 5e-3,
    };
    for load in [other, LOAD] {
        for k in 1..=2 * cols {
            e.step(DT, &load, &sources(n, k as usize, 0.0)).unwrap();
            assert_eq!(e.used_composite(), k == 2 * cols, "step {k}");
        }
    }
    // A load that changes at every step: never built.
    let mut e = Emt::new(paper(n), 5e-6).unwrap();
    for k in 0..10 * cols as usize {
        let load = Load {
            r_ohm: 12.0 + 1e-3 * k as f64,
            l_h: 5e-3,
        };
        e.step(DT, &load, &sources(n, k, 0.0)).unwrap();
        assert!(!e.used_composite(), "step {k}");
        assert_eq!(e.schedule().unwrap().seen, 1);
    }
    // Where the substeps are cheaper: one substep per step (h_max ≥ dt), or 100 DGs at 16
    // substeps (a map of 201 × 301).
    for (n, h_max) in [(3, 1e-3), (100, 5e-6)] {
        let mut e = Emt::new(paper(n), h_max).unwrap();
        let cols = 2 * n + 1 + n;
        for k in 0..3 * cols {
            e.step(DT, &LOAD, &sources(n, k, 0.0)).unwrap();
            assert!(!e.used_composite(), "n = {n}, h_max = {h_max}, step {k}");
        }
    }
}

/// The same substep length with twice the substeps is another key (the map composes m
/// substeps): the composite run of alternating blocks agrees with the substeps.
#[test]
fn the_map_is_keyed_by_the_number_of_substeps_too() {
    let n = 3;
    assert_eq!(DT / 16.0, 2.0 * DT / 32.0);
    let mut steps = Vec::new();
    for block in 0..6 {
        let dt = if block % 2 == 0 { DT } else { 2.0 * DT };
        for _ in 0..40 {
            let k = steps.len();
            steps.push((dt, LOAD, sources(n, k, 0.5)));
        }
    }
    let x0 = State {
        i_f_a: vec![0.0; n],
        v_c_v: vec![0.0; n],
        i_s_a: 0.0,
    };
    for m in [StepMethod::Auto, StepMethod::Composite] {
        let err = run_both(
            with_method(&paper(n), 5e-6, StepMethod::Substeps),
            with_method(&paper(n), 5e-6, m),
            &x0,
            &steps,
        )
        .unwrap();
        assert!(err <= tol(steps.len()), "{m:?}: {err:e}");
    }
}

fn run(e: &mut Emt, from: usize, to: usize) -> Vec<(State, Outputs)> {
    let n = e.circuit().n();
    (from..to)
        .map(|k| {
            let o = e.step(DT, &LOAD, &sources(n, k, 0.0)).unwrap();
            (e.state().clone(), o)
        })
        .collect()
}

fn bits(run: &[(State, Outputs)]) -> Vec<u64> {
    run.iter()
        .flat_map(|(s, o)| {
            let mut v = currents(s);
            v.extend(&s.v_c_v);
            v.extend(&o.v_out_v);
            v.extend(&o.p_w);
            v.push(o.v_pcc_v);
            v
        })
        .map(f64::to_bits)
        .collect()
}

/// A clone (the FMU's state snapshot) continues bit for bit, taken before, during and after
/// the map's build; so does a new model given the state and the schedule. With the state
/// alone it makes other choices for a while: the same results to rounding.
#[test]
fn snapshots_and_restored_states_continue_bit_for_bit() {
    let n = 3;
    let cols = 2 * n + 1 + n;
    for at in [cols / 2, cols + 3, 3 * cols] {
        let mut e = Emt::new(paper(n), 5e-6).unwrap();
        run(&mut e, 0, at);
        let mut snap = e.clone();
        assert_eq!(snap, e);
        let mut restored = Emt::new(paper(n), 5e-6).unwrap();
        restored.set_state(e.state().clone()).unwrap();
        let mut state_only = restored.clone();
        restored.set_schedule(e.schedule());
        let reference = run(&mut e, at, at + 3 * cols);
        assert!(e.used_composite());
        assert_eq!(bits(&run(&mut snap, at, at + 3 * cols)), bits(&reference));
        assert_eq!(snap, e);
        assert_eq!(
            bits(&run(&mut restored, at, at + 3 * cols)),
            bits(&reference)
        );
        let other = run(&mut state_only, at, at + 3 * cols);
        assert!(deviation(&reference, &other) <= TOL);
    }
}

/// The largest deviation of the states of run `b` from those of `a`, relative to the largest
/// state entry of `a`.
fn deviation(a: &[(State, Outputs)], b: &[(State, Outputs)]) -> f64 {
    let entries = |s: &State| {
        let mut v = currents(s);
        v.extend(&s.v_c_v);
        v
    };
    let scale = a
        .iter()
        .flat_map(|(s, _)| entries(s))
        .fold(0.0, |m: f64, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .map(|((s, _), (t, _))| rel(&entries(s), &entries(t), scale))
        .fold(0.0, f64::max)
}

/// A state set into a model whose map is built (`set_state`, `set_from_phasor`) is advanced
/// by the map: the same as the substeps from that state, to rounding.
#[test]
fn a_state_set_into_a_model_with_its_map_built() {
    let n = 3;
    let cols = 2 * n + 1 + n;
    let mut e = Emt::new(paper(n), 5e-6).unwrap();
    run(&mut e, 0, 2 * cols);
    assert!(e.used_composite());
    let ph = paper(n)
        .solve_phasor(&[40.0, 35.0, 38.0], &[0.0, 0.05, -0.03], 314.0, &LOAD)
        .unwrap();
    let mut sub = with_method(&paper(n), 5e-6, StepMethod::Substeps);
    let mut x = e.clone();
    x.set_from_phasor(&ph, 314.0);
    sub.set_from_phasor(&ph, 314.0);
    let random = State {
        i_f_a: vec![3.0, -2.0, 7.5],
        v_c_v: vec![120.0, -80.0, 10.0],
        i_s_a: 4.0,
    };
    let mut y = e.clone();
    y.set_state(random.clone()).unwrap();
    let mut sub_y = sub.clone();
    sub_y.set_state(random).unwrap();
    for (mut a, mut b) in [(x, sub), (y, sub_y)] {
        let (ra, rb) = (run(&mut a, 0, 50), run(&mut b, 0, 50));
        assert!(a.used_composite() && !b.used_composite());
        assert!(deviation(&rb, &ra) <= TOL);
    }
}

/// Errors with the map built (and while it is built): the state, the outputs and the
/// schedule unchanged, the run continues as if the call had not been made.
#[test]
fn errors_leave_the_model_unchanged() {
    let n = 3;
    let cols = 2 * n + 1 + n;
    for at in [cols + 2, 2 * cols + 1] {
        let mut e = Emt::new(paper(n), 5e-6).unwrap();
        run(&mut e, 0, at);
        let before = e.clone();
        let mut out = e.step(DT, &LOAD, &sources(n, at, 0.0)).unwrap();
        let mut reference = before.clone();
        let bad_load = Load {
            r_ohm: -1.0,
            l_h: 0.0,
        };
        let u = sources(n, at + 1, 0.0);
        let nan = vec![f64::NAN; n];
        let calls: [(f64, &Load, &[f64]); 5] = [
            (DT, &LOAD, &nan),
            (0.0, &LOAD, &u),
            (f64::NAN, &LOAD, &u),
            (100.0, &LOAD, &u),
            (DT, &bad_load, &u),
        ];
        let (state, sched, o) = (e.state().clone(), e.schedule(), out.clone());
        for (dt, load, u) in calls {
            assert!(e.step_into(dt, load, u, &mut out).is_err());
            assert_eq!(e.state(), &state);
            assert_eq!(e.schedule(), sched);
            assert_eq!(out, o);
        }
        reference.step(DT, &LOAD, &sources(n, at, 0.0)).unwrap();
        assert_eq!(e, reference);
        assert_eq!(
            bits(&run(&mut e, at + 1, at + 2 * cols)),
            bits(&run(&mut reference, at + 1, at + 2 * cols))
        );
    }
}
