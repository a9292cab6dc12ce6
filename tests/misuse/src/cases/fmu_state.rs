//! FMU state: get/set/free round trips (bit for bit), serialisation round trips, and buffers that
//! are random, truncated, corrupted or another FMU's.
//!
//! FMI 2.0 §2.1.8: `fmi2SetFMUstate` "copies the content of the previously copied FMUstate back
//! and uses it as actual new FMU state" — so the run continues exactly as from the point where
//! the state was taken; `fmi2FreeFMUstate` with `*FMUstate == NULL` "is ignored" and "returns a
//! null pointer in argument FMUstate"; `fmi2DeSerializeFMUstate` builds a state from bytes that
//! `fmi2SerializeFMUstate` wrote. Bytes that are not such a record cannot be a state: fmi2Error
//! with a message (the project's rule; the standard leaves them undefined).

use std::ptr;

use importer::ffi::FmuStatePtr;

use super::{
    case, drive, ensure, refused, run, same_trace, steps, when, Case, Ctx, Scenario, Trace,
};
use crate::harness::{Inst, State, Target, ERROR, OK};

const N: usize = 40;

fn supported(t: &Target) -> bool {
    t.cs.can_get_and_set_fmu_state
}

fn serialisable(t: &Target) -> bool {
    t.cs.can_get_and_set_fmu_state && t.cs.can_serialize_fmu_state
}

/// A state taken after `k` steps of scenario 3, the run's time, and the reference continuation
/// (outputs of steps k..N, final serialised state) of the same instance.
struct Reference<'t> {
    inst: Inst<'t>,
    sc: Scenario,
    state: FmuStatePtr,
    t_k: f64,
    continuation: Trace,
}

const K: usize = 15;

fn reference<'t>(t: &'t Target) -> Result<Reference<'t>, String> {
    let inst = Inst::new(t, "reference")?;
    let sc = Scenario::new(t, 3, N);
    let first = Scenario {
        steps: K,
        ..sc.clone()
    };
    run(&inst, &first)?;
    let t_k = accumulated(sc.h, K);
    let mut state = ptr::null_mut();
    inst.ok("fmi2GetFMUstate", inst.get_state(&mut state))?;
    let continuation = continue_from(&inst, &sc, t_k)?;
    Ok(Reference {
        inst,
        sc,
        state,
        t_k,
        continuation,
    })
}

/// A case body on the [`Reference`] run; the reference state is freed after it.
fn on_reference(
    body: impl Fn(&Ctx, &Reference) -> Result<(), String> + 'static,
) -> impl Fn(&Ctx) -> Result<(), String> + 'static {
    move |cx| {
        let r = reference(cx.t)?;
        body(cx, &r)?;
        free(&r.inst, r.state)
    }
}

/// A case body on a fresh instance and a real serialised state (after 3 steps), where the FMU
/// can serialise.
fn on_serialised(
    body: impl Fn(&Inst, &[u8]) -> Result<(), String> + 'static,
) -> impl Fn(&Ctx) -> Result<(), String> + 'static {
    when(serialisable, move |cx| {
        let real = serialised_after(cx.t, 3)?;
        let i = Inst::new(cx.t, "x")?;
        body(&i, &real)
    })
}

/// The time after `k` steps of `h`, accumulated as the runs do.
fn accumulated(h: f64, k: usize) -> f64 {
    let mut t = 0.0;
    for _ in 0..k {
        t += h;
    }
    t
}

/// Steps K..N from `t_k` and the final serialised state.
fn continue_from(inst: &Inst, sc: &Scenario, t_k: f64) -> Result<Trace, String> {
    let mut bits = Vec::new();
    steps(inst, sc, t_k, K, &mut bits)?;
    Ok(Trace {
        bits,
        state: super::final_state(inst)?,
    })
}

fn free(inst: &Inst, mut s: FmuStatePtr) -> Result<(), String> {
    inst.ok("fmi2FreeFMUstate", inst.free_state(&mut s))?;
    ensure!(
        s.is_null(),
        "fmi2FreeFMUstate did not set *FMUstate to NULL"
    );
    Ok(())
}

/// A serialised state of instance `i` after `k` steps (scenario 3).
fn serialised_after(t: &Target, k: usize) -> Result<Vec<u8>, String> {
    let inst = Inst::new(t, "bytes")?;
    run(&inst, &Scenario::new(t, 3, k)).map(|tr| tr.state)
}

pub fn cases(_t: &Target, have_other: bool, v: &mut Vec<Case>) {
    v.push(case(
        "fmu-state/get-set-same-instance",
        "fmi2SetFMUstate then the same steps: the outputs and the final state bit for bit as after fmi2GetFMUstate",
        when(supported, on_reference(|_, r| {
            r.inst.ok("fmi2SetFMUstate", r.inst.set_state(r.state))?;
            let again = continue_from(&r.inst, &r.sc, r.t_k)?;
            same_trace("after fmi2SetFMUstate", &r.continuation, &again)?;
            Ok(())
        })),
    ));
    v.push(case(
        "fmu-state/get-set-other-instance",
        "a state of one instance set into another (stepComplete, or just instantiated): it continues bit for bit as the first",
        when(supported, on_reference(|cx, r| {
            for fresh_state in [State::StepComplete, State::Instantiated] {
                let other = Inst::new(cx.t, "other")?;
                drive(&other, fresh_state)?;
                other.ok("fmi2SetFMUstate(state of another instance)", other.set_state(r.state))?;
                let again = continue_from(&other, &r.sc, r.t_k)?;
                same_trace(
                    &format!("another instance (in {}) after fmi2SetFMUstate", fresh_state.name()),
                    &r.continuation,
                    &again,
                )?;
            }
            Ok(())
        })),
    ));
    v.push(case(
        "fmu-state/restore-after-error",
        "§2.1.3: after fmi2Error, fmi2SetFMUstate of a state taken before restores it; the run continues bit for bit",
        when(supported, on_reference(|_, r| {
            let i = &r.inst;
            i.expect("fmi2DoStep(h = -1)", i.do_step(r.t_k, -1.0), &[ERROR])?;
            i.ok("fmi2SetFMUstate in error", i.set_state(r.state))?;
            let again = continue_from(i, &r.sc, r.t_k)?;
            same_trace("after the restore", &r.continuation, &again)?;
            Ok(())
        })),
    ));
    v.push(case(
        "fmu-state/state-of-instantiated",
        "a state taken right after fmi2Instantiate, set after a whole run: the next run equals a fresh instance's, bit for bit",
        when(supported, |cx| {
            let sc = Scenario::new(cx.t, 5, 20);
            let fresh = run(&Inst::new(cx.t, "x")?, &sc)?;
            let i = Inst::new(cx.t, "x")?;
            let mut s0 = ptr::null_mut();
            i.ok("fmi2GetFMUstate in instantiated", i.get_state(&mut s0))?;
            run(&i, &Scenario::varied(cx.t, 2, 30))?;
            i.ok("fmi2Terminate", i.terminate())?;
            i.ok("fmi2SetFMUstate(instantiated)", i.set_state(s0))?;
            let again = run(&i, &sc)?;
            free(&i, s0)?;
            same_trace("run after restoring the instantiated state", &fresh, &again)
        }),
    ));
    v.push(case(
        "fmu-state/get-overwrites-existing",
        "fmi2GetFMUstate with *FMUstate a state of this FMU: fmi2OK, the state now holds the current point",
        when(supported, |cx| {
            let r = reference(cx.t)?;
            let i = &r.inst;
            // r.inst is at step N now; overwrite r.state with step N, then go back and compare.
            let mut s = r.state;
            i.ok("fmi2GetFMUstate(existing)", i.get_state(&mut s))?;
            let after_n = super::final_state(i)?;
            i.ok("fmi2SetFMUstate(overwritten)", i.set_state(s))?;
            let again = super::final_state(i)?;
            ensure!(after_n == again, "the overwritten state is not the current point");
            free(i, s)
        }),
    ));
    v.push(case(
        "fmu-state/free-twice",
        "fmi2FreeFMUstate sets *FMUstate to NULL; the second call with NULL is ignored: fmi2OK",
        when(supported, |cx| {
            let i = Inst::new(cx.t, "x")?;
            drive(&i, State::StepComplete)?;
            let mut s = ptr::null_mut();
            i.ok("fmi2GetFMUstate", i.get_state(&mut s))?;
            i.ok("fmi2FreeFMUstate", i.free_state(&mut s))?;
            ensure!(s.is_null(), "*FMUstate not NULL after fmi2FreeFMUstate");
            i.expect("fmi2FreeFMUstate(&NULL)", i.free_state(&mut s), &[OK])?;
            Ok(())
        }),
    ));
    v.push(case(
        "fmu-state/free-NULL-pointer",
        "fmi2FreeFMUstate(c, NULL): ignored (fmi2OK) or fmi2Error with a message; no crash",
        |cx| {
            let i = Inst::new(cx.t, "x")?;
            drive(&i, State::StepComplete)?;
            i.expect("fmi2FreeFMUstate(NULL)", i.free_state_null(), &[OK, ERROR])?;
            Ok(())
        },
    ));
    v.push(case(
        "fmu-state/200-states",
        "200 states taken, set in random order and freed: every call fmi2OK",
        when(supported, |cx| {
            let i = Inst::new(cx.t, "x")?;
            let mut t = drive(&i, State::StepComplete)?;
            let mut states = Vec::new();
            for _ in 0..200 {
                let mut s = ptr::null_mut();
                i.ok("fmi2GetFMUstate", i.get_state(&mut s))?;
                states.push((s, t));
                i.ok("fmi2DoStep", i.do_step(t, cx.t.step))?;
                t += cx.t.step;
            }
            let mut x = 12345u64;
            for _ in 0..100 {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let (s, ts) = states[(x >> 33) as usize % states.len()];
                i.ok("fmi2SetFMUstate", i.set_state(s))?;
                i.ok("fmi2DoStep after restore", i.do_step(ts, cx.t.step))?;
            }
            for (s, _) in states {
                free(&i, s)?;
            }
            Ok(())
        }),
    ));
    null_and_foreign_pointers(have_other, v);
    serialisation(have_other, v);
}

fn null_and_foreign_pointers(have_other: bool, v: &mut Vec<Case>) {
    type C = fn(&Inst, FmuStatePtr) -> i32;
    let calls: [(&str, C); 4] = [
        ("fmi2SetFMUstate", |i, s| i.set_state(s)),
        ("fmi2SerializedFMUstateSize", |i, s| {
            let mut n = 0;
            i.state_size(s, Some(&mut n))
        }),
        ("fmi2SerializeFMUstate", |i, s| {
            let mut buf = vec![0u8; 1 << 16];
            let n = buf.len();
            i.serialize_into(s, Some(&mut buf), n)
        }),
        ("fmi2FreeFMUstate", |i, s| {
            let mut s = s;
            i.free_state(&mut s)
        }),
    ];
    for (name, call) in calls {
        for kind in ["NULL", "zeroed-memory", "other-fmus-state"] {
            if kind == "other-fmus-state" && !have_other {
                continue;
            }
            if kind == "NULL" && name == "fmi2FreeFMUstate" {
                continue; // *FMUstate == NULL is legal, see free-twice
            }
            v.push(case(
                format!("fmu-state/{name}/{kind}"),
                "not a state of this FMU: fmi2Error with a message, no crash, the memory unchanged",
                move |cx| {
                    let i = Inst::new(cx.t, "x")?;
                    drive(&i, State::StepComplete)?;
                    let mut zeros = vec![0u64; 64];
                    let mut keep = None;
                    let s: FmuStatePtr = match kind {
                        "NULL" => ptr::null_mut(),
                        "zeroed-memory" => zeros.as_mut_ptr().cast(),
                        _ => {
                            let other = cx.other.ok_or("no other FMU")?;
                            let o = Inst::new(other, "other")?;
                            drive(&o, State::StepComplete)?;
                            let mut s = ptr::null_mut();
                            o.ok("fmi2GetFMUstate(other FMU)", o.get_state(&mut s))?;
                            keep.insert((o, s)).1
                        }
                    };
                    i.expect(&format!("{name}({kind})"), call(&i, s), &[ERROR])?;
                    ensure!(
                        zeros.iter().all(|w| *w == 0),
                        "the zeroed buffer was written to"
                    );
                    if let Some((o, s)) = keep {
                        // The other FMU's state is intact: its instance can still use and free it.
                        o.ok("fmi2SetFMUstate (other FMU, own state)", o.set_state(s))?;
                        free(&o, s)?;
                    }
                    Ok(())
                },
            ));
        }
    }
    v.push(refused(
        "fmu-state/fmi2GetFMUstate/NULL",
        "FMUstate argument NULL: fmi2Error with a message",
        State::StepComplete,
        "fmi2GetFMUstate(NULL)",
        |i| i.get_state_null(),
    ));
    v.push(case(
        "fmu-state/fmi2GetFMUstate/into-zeroed-memory",
        "*FMUstate not NULL and not a state of this FMU: fmi2Error with a message, the memory unchanged",
        |cx| {
            let i = Inst::new(cx.t, "x")?;
            drive(&i, State::StepComplete)?;
            let mut zeros = vec![0u64; 64];
            let mut s: FmuStatePtr = zeros.as_mut_ptr().cast();
            i.expect("fmi2GetFMUstate(*FMUstate = garbage)", i.get_state(&mut s), &[ERROR])?;
            ensure!(zeros.iter().all(|w| *w == 0), "the buffer was written to");
            Ok(())
        },
    ));
}

fn serialisation(have_other: bool, v: &mut Vec<Case>) {
    v.push(case(
        "serialize/round-trip",
        "serialise, deserialise (same and other instance), set: the run continues bit for bit; serialising the copy gives the same bytes",
        when(serialisable, on_reference(|cx, r| {
            let bytes = r.inst.serialize(r.state)?;
            for other in [false, true] {
                let holder;
                let i = if other {
                    holder = Inst::new(cx.t, "other")?;
                    &holder
                } else {
                    &r.inst
                };
                let mut s = ptr::null_mut();
                i.ok("fmi2DeSerializeFMUstate", i.deserialize(Some(&bytes), bytes.len(), &mut s))?;
                let again_bytes = i.serialize(s)?;
                ensure!(again_bytes == bytes, "serialising the deserialised state gives other bytes");
                i.ok("fmi2SetFMUstate(deserialised)", i.set_state(s))?;
                let again = continue_from(i, &r.sc, r.t_k)?;
                same_trace(
                    if other { "another instance after deserialising" } else { "after deserialising" },
                    &r.continuation,
                    &again,
                )?;
                free(i, s)?;
            }
            Ok(())
        })),
    ));
    v.push(case(
        "serialize/into-existing-state",
        "fmi2DeSerializeFMUstate with *FMUstate a state of this FMU: fmi2OK, the state replaced",
        when(
            serialisable,
            on_reference(|cx, r| {
                let bytes = r.inst.serialize(r.state)?;
                let i = Inst::new(cx.t, "x")?;
                drive(&i, State::StepComplete)?;
                let mut s = ptr::null_mut();
                i.ok("fmi2GetFMUstate", i.get_state(&mut s))?;
                i.ok(
                    "fmi2DeSerializeFMUstate(into existing)",
                    i.deserialize(Some(&bytes), bytes.len(), &mut s),
                )?;
                i.ok("fmi2SetFMUstate", i.set_state(s))?;
                let again = continue_from(&i, &r.sc, r.t_k)?;
                same_trace(
                    "after deserialising into an existing state",
                    &r.continuation,
                    &again,
                )?;
                free(&i, s)?;
                Ok(())
            }),
        ),
    ));
    v.push(case(
        "serialize/buffer-too-small",
        "size below fmi2SerializedFMUstateSize (and 0): fmi2Error with a message, nothing written beyond size",
        when(serialisable, |cx| {
            let i = Inst::new(cx.t, "x")?;
            drive(&i, State::StepComplete)?;
            let mut s = ptr::null_mut();
            i.ok("fmi2GetFMUstate", i.get_state(&mut s))?;
            let mut n = 0usize;
            i.ok("fmi2SerializedFMUstateSize", i.state_size(s, Some(&mut n)))?;
            for size in [n - 1, n / 2, 1, 0] {
                let mut buf = vec![0xA5u8; n + 16];
                i.expect(&format!("fmi2SerializeFMUstate(size {size} < {n})"), i.serialize_into(s, Some(&mut buf), size), &[ERROR])?;
                ensure!(buf[size..].iter().all(|b| *b == 0xA5), "bytes beyond size {size} were written");
                // The instance is in error now; a restore of the state brings it back.
                i.ok("fmi2SetFMUstate", i.set_state(s))?;
            }
            free(&i, s)
        }),
    ));
    v.push(case(
        "serialize/size-and-buffer-NULL",
        "fmi2SerializedFMUstateSize(size = NULL), fmi2SerializeFMUstate(buffer = NULL), fmi2DeSerializeFMUstate(buffer = NULL or FMUstate = NULL): fmi2Error with a message",
        when(serialisable, |cx| {
            let i = Inst::new(cx.t, "x")?;
            drive(&i, State::StepComplete)?;
            let mut s = ptr::null_mut();
            i.ok("fmi2GetFMUstate", i.get_state(&mut s))?;
            let bytes = i.serialize(s)?;
            i.expect("fmi2SerializedFMUstateSize(size = NULL)", i.state_size(s, None), &[ERROR])?;
            i.expect("fmi2SerializeFMUstate(NULL, size)", i.serialize_into(s, None, bytes.len()), &[ERROR])?;
            let mut t = ptr::null_mut();
            i.expect("fmi2DeSerializeFMUstate(NULL, size)", i.deserialize(None, bytes.len(), &mut t), &[ERROR])?;
            ensure!(t.is_null(), "a state was created from a NULL buffer");
            i.expect("fmi2DeSerializeFMUstate(FMUstate = NULL)", i.deserialize_null_target(&bytes), &[ERROR])?;
            free(&i, s)
        }),
    ));
    v.push(case(
        "deserialize/random-bytes",
        "random buffers of 0..64 KiB bytes (and of the real size): fmi2Error with a message, no state created",
        on_serialised(|i, real| {
            let mut x = 0x9E37_79B9_7F4A_7C15u64;
            let mut sizes = vec![0, 1, 7, 8, 16, 63, 64, 1000, 1 << 16, real.len(), real.len() + 1];
            sizes.sort_unstable();
            for size in sizes {
                for _ in 0..5 {
                    let buf: Vec<u8> = (0..size.max(1))
                        .map(|_| {
                            x ^= x << 13;
                            x ^= x >> 7;
                            x ^= x << 17;
                            x as u8
                        })
                        .collect();
                    reject(i, &buf[..size.min(buf.len())], &format!("{size} random bytes"))?;
                }
            }
            Ok(())
        }),
    ));
    v.push(case(
        "deserialize/truncated",
        "every proper prefix of a real serialised state: fmi2Error with a message",
        on_serialised(|i, real| {
            for n in 0..real.len() {
                reject(
                    i,
                    &real[..n],
                    &format!("the first {n} of {} bytes", real.len()),
                )?;
            }
            Ok(())
        }),
    ));
    v.push(case(
        "deserialize/one-byte-corrupted",
        "a real serialised state with any one byte changed (xor 0xFF, then xor 0x01): fmi2Error with a message",
        on_serialised(|i, real| {
            for mask in [0xFFu8, 0x01] {
                for k in 0..real.len() {
                    let mut b = real.to_vec();
                    b[k] ^= mask;
                    reject(i, &b, &format!("byte {k} xor {mask:#04x}"))?;
                }
            }
            Ok(())
        }),
    ));
    v.push(case(
        "deserialize/trailing-bytes",
        "a real serialised state followed by extra bytes: fmi2Error with a message, or a state that continues bit for bit",
        when(serialisable, |cx| {
            let r = reference(cx.t)?;
            let mut bytes = r.inst.serialize(r.state)?;
            bytes.extend_from_slice(&[0u8; 8]);
            let mut s = ptr::null_mut();
            let i = &r.inst;
            let got = i.deserialize(Some(&bytes), bytes.len(), &mut s);
            if i.expect("fmi2DeSerializeFMUstate(+8 bytes)", got, &[OK, ERROR])? == OK {
                i.ok("fmi2SetFMUstate", i.set_state(s))?;
                let again = continue_from(i, &r.sc, r.t_k)?;
                same_trace("after deserialising with trailing bytes", &r.continuation, &again)?;
                free(i, s)?;
            } else {
                ensure!(s.is_null(), "a state was created although the call failed");
            }
            Ok(())
        }),
    ));
    if have_other {
        v.push(case(
            "deserialize/other-fmus-state",
            "a serialised state of another FMU: fmi2Error with a message",
            when(serialisable, |cx| {
                let other = cx.other.ok_or("no other FMU")?;
                if !serialisable(other) {
                    return Ok(());
                }
                let foreign = serialised_after(other, 3)?;
                let i = Inst::new(cx.t, "x")?;
                reject(&i, &foreign, &format!("{}'s state", other.name))
            }),
        ));
    }
}

/// `fmi2DeSerializeFMUstate` must refuse `bytes`: fmi2Error with a message, no state created.
fn reject(i: &Inst, bytes: &[u8], what: &str) -> Result<(), String> {
    let mut s: FmuStatePtr = ptr::null_mut();
    let got = i.deserialize(Some(bytes), bytes.len(), &mut s);
    i.expect(&format!("fmi2DeSerializeFMUstate({what})"), got, &[ERROR])?;
    ensure!(
        s.is_null(),
        "fmi2DeSerializeFMUstate({what}) failed but created a state"
    );
    Ok(())
}
