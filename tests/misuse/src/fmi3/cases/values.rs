//! Variable access: `nValues` against `nValueReferences`, NULL arrays, unknown and wrongly
//! typed value references, the types without variables, who may set what when, the
//! independent variable `time`, `fmi3Boolean` bytes, and overlapping arrays.
//!
//! FMI 3.0: `nValues` is the number of values in `values[]`, the sum of the sizes of the
//! variables (DgController's are scalars; CascadedNetwork's per-DG variables are arrays of n);
//! anything else is an illegal argument, `fmi3Error`. `fmi3Boolean` is C's `bool`: an importer
//! writing a byte other than 0 or 1 is wrong but common, and the FMU should read it as true
//! (never as undefined behaviour) and write only 0 and 1. The independent variable is read
//! like any other and never set ("the independent variable … cannot be set").

use std::ffi::c_char;
use std::ptr;

use model_description::fmi3::Causality;

use super::super::harness::{Base3, Inst3, State3, Target3, ERROR};
use super::{case, drive, ensure, Case3};

/// A value reference of `base` (a variable of that type if there is one, else any variable's:
/// the call is then a type error too).
fn some_vr(t: &Target3, base: Base3) -> u32 {
    t.vars
        .iter()
        .find(|v| v.base == base && v.causality != Causality::Independent)
        .or_else(|| {
            t.vars
                .iter()
                .find(|v| v.causality != Causality::Independent)
        })
        .map_or(0, |v| v.vr)
}

/// One get or set of `base` with `nvr` value references and `n_values` values, arrays as
/// given (`None`: NULL), every buffer large enough for both counts.
fn raw_call(
    i: &Inst3,
    base: Base3,
    get: bool,
    vrs: Option<&[u32]>,
    nvr: usize,
    n_values: usize,
    values_null: bool,
) -> i32 {
    let api = &i.t.api;
    let len = nvr.max(n_values).max(1);
    let pv = vrs.map_or(ptr::null(), |v| v.as_ptr());
    let mut f = vec![1.0f64; len];
    let mut n = vec![1i32; len];
    let mut b = vec![1u8; len];
    let text = c"x";
    let mut s: Vec<*const c_char> = vec![text.as_ptr(); len];
    macro_rules! p {
        ($v:ident) => {
            if values_null {
                ptr::null_mut()
            } else {
                $v.as_mut_ptr()
            }
        };
    }
    // SAFETY: `pv` is NULL or holds `nvr` value references (the callers pass slices of at
    // least `nvr`); every values buffer holds max(nvr, n_values) elements, or is NULL.
    unsafe {
        match (base, get) {
            (Base3::Float64, true) => (api.fmi3GetFloat64)(i.c, pv, nvr, p!(f), n_values),
            (Base3::Float64, false) => (api.fmi3SetFloat64)(i.c, pv, nvr, p!(f), n_values),
            (Base3::Int32, true) => (api.fmi3GetInt32)(i.c, pv, nvr, p!(n), n_values),
            (Base3::Int32, false) => (api.fmi3SetInt32)(i.c, pv, nvr, p!(n), n_values),
            (Base3::Boolean, true) => (api.fmi3GetBoolean)(i.c, pv, nvr, p!(b), n_values),
            (Base3::Boolean, false) => (api.fmi3SetBoolean)(i.c, pv, nvr, p!(b), n_values),
            (Base3::String, true) => (api.fmi3GetString)(i.c, pv, nvr, p!(s), n_values),
            (Base3::String, false) => (api.fmi3SetString)(i.c, pv, nvr, p!(s), n_values),
        }
    }
}

fn func(base: Base3, get: bool) -> String {
    format!("fmi3{}{}", if get { "Get" } else { "Set" }, base.name())
}

/// `nValues` on an array value reference (CascadedNetwork's per-DG variables): FMI 3.0
/// counts elements, so the array's size is accepted and anything else (one per value
/// reference, one less, one more) is fmi3Error with a message, a refused set changing nothing.
fn array_cases(t: &Target3, v: &mut Vec<Case3>) {
    for base in [Base3::Float64, Base3::Int32] {
        let Some(arr) = t.vars.iter().find(|x| x.base == base && x.len > 1) else {
            continue;
        };
        let (vr, len, name) = (arr.vr, arr.len, arr.name.clone());
        for get in [true, false] {
            let f = func(base, get);
            // a set needs an array that may be set in Step Mode
            let target = if get {
                Some((vr, name.clone()))
            } else {
                t.vars
                    .iter()
                    .find(|x| x.base == base && x.len > 1 && x.causality == Causality::Input)
                    .map(|x| (x.vr, x.name.clone()))
            };
            let Some((vr, name)) = target else { continue };
            for (label, n_values, ok) in [
                ("its-size", len, true),
                ("one-per-value-reference", 1, false),
                ("one-less", len - 1, false),
                ("one-more", len + 1, false),
            ] {
                let f = f.clone();
                let name = name.clone();
                v.push(case(
                    format!("args/{f}/array-nValues-{label}"),
                    format!(
                        "array {name} of {len} elements, nValues = {n_values}: {}",
                        if ok {
                            "fmi3OK"
                        } else {
                            "fmi3Error with a message; a set changes nothing"
                        }
                    ),
                    move |cx| {
                        let i = Inst3::new(cx.t, "array")?;
                        drive(&i, State3::StepMode)?;
                        // read with the array's own type (another type's get is an fmi3Error)
                        let read = |i: &Inst3| match base {
                            Base3::Int32 => format!("{:?}", i.get_i32(&[vr])),
                            _ => format!("{:?}", i.get_f64(&[vr])),
                        };
                        let before = read(&i);
                        let s = raw_call(&i, base, get, Some(&[vr]), 1, n_values, false);
                        let what = format!("{f}({name}, nValues {n_values})");
                        if ok {
                            i.ok(&what, s)?;
                        } else {
                            i.expect(&what, s, &[ERROR])?;
                            let after = read(&i);
                            ensure!(
                                before == after,
                                "{what} returned fmi3Error but changed the array"
                            );
                        }
                        Ok(())
                    },
                ));
            }
        }
    }
}

pub fn cases(t: &Target3, v: &mut Vec<Case3>) {
    array_cases(t, v);
    for base in Base3::ALL {
        for get in [true, false] {
            let f = func(base, get);
            for (label, nvr, n_values) in [
                ("nValues-one-more", 1usize, 2usize),
                ("nValues-zero", 1, 0),
                ("nValues-one-less-of-two", 2, 1),
            ] {
                let f = f.clone();
                v.push(case(
                    format!("args/{f}/{label}"),
                    format!("nValueReferences = {nvr}, nValues = {n_values}: no variable has that many elements (a scalar one, an array n), so fmi3Error with a message"),
                    move |cx| {
                        let i = Inst3::new(cx.t, "nvalues")?;
                        drive(&i, State3::StepMode)?;
                        let vr = some_vr(cx.t, base);
                        let vrs = vec![vr; nvr];
                        let s = raw_call(&i, base, get, Some(&vrs), nvr, n_values, false);
                        i.expect(&format!("{f}(nvr {nvr}, nValues {n_values})"), s, &[ERROR])?;
                        Ok(())
                    },
                ));
            }
            for (label, vrs_null) in [("valueReferences-NULL", true), ("values-NULL", false)] {
                let f = f.clone();
                v.push(case(
                    format!("args/{f}/{label}"),
                    "a NULL array with a count of 1: fmi3Error with a message, no crash",
                    move |cx| {
                        let i = Inst3::new(cx.t, "null")?;
                        drive(&i, State3::StepMode)?;
                        let vrs = [some_vr(cx.t, base)];
                        let s = raw_call(
                            &i,
                            base,
                            get,
                            (!vrs_null).then_some(&vrs[..]),
                            1,
                            1,
                            !vrs_null,
                        );
                        i.expect(&format!("{f}({label})"), s, &[ERROR])?;
                        Ok(())
                    },
                ));
            }
            let f2 = f.clone();
            v.push(case(
                format!("vr/{f}/unknown"),
                "a value reference no variable has: fmi3Error with a message",
                move |cx| {
                    let i = Inst3::new(cx.t, "unknown")?;
                    drive(&i, State3::StepMode)?;
                    let vrs = [cx.t.unused_vr()];
                    let s = raw_call(&i, base, get, Some(&vrs), 1, 1, false);
                    i.expect(&format!("{f2}(unknown vr {})", vrs[0]), s, &[ERROR])?;
                    Ok(())
                },
            ));
            let f3 = f.clone();
            v.push(case(
                format!("vr/{f}/on-every-other-type"),
                "the value reference of every variable of another type: fmi3Error with a message each",
                move |cx| {
                    let i = Inst3::new(cx.t, "types")?;
                    drive(&i, State3::StepMode)?;
                    for var in cx.t.vars_where(|v| v.base != base) {
                        let vrs = [var.vr];
                        let s = raw_call(&i, base, get, Some(&vrs), 1, 1, false);
                        i.expect(&format!("{f3}({}, a {})", var.name, var.base.name()), s, &[ERROR])?;
                    }
                    Ok(())
                },
            ));
        }
    }
    v.push(case(
        "vr/types-without-variables",
        "Float32, Int8 … UInt64 and Binary have no variable: with the value reference of an existing variable each get and set is fmi3Error with a message",
        |cx| {
            let i = Inst3::new(cx.t, "no-type")?;
            drive(&i, State3::StepMode)?;
            let vr = [some_vr(cx.t, Base3::Float64)];
            let api = &cx.t.api;
            let mut buf = [0u64; 4];
            let mut sizes = [0usize; 2];
            let mut bins: [*const u8; 2] = [ptr::null(); 2];
            let p = vr.as_ptr();
            let names = [
                "fmi3GetFloat32", "fmi3GetInt8", "fmi3GetUInt8", "fmi3GetInt16", "fmi3GetUInt16",
                "fmi3GetUInt32", "fmi3GetInt64", "fmi3GetUInt64", "fmi3SetFloat32", "fmi3SetInt8",
                "fmi3SetUInt8", "fmi3SetInt16", "fmi3SetUInt16", "fmi3SetUInt32", "fmi3SetInt64",
                "fmi3SetUInt64", "fmi3GetBinary", "fmi3SetBinary",
            ];
            for (k, name) in names.iter().enumerate() {
                let b = buf.as_mut_ptr();
                // SAFETY: every buffer holds at least one element of its type (32 bytes); the
                // value reference array holds one.
                let s = unsafe {
                    match k {
                        0 => (api.fmi3GetFloat32)(i.c, p, 1, b.cast(), 1),
                        1 => (api.fmi3GetInt8)(i.c, p, 1, b.cast(), 1),
                        2 => (api.fmi3GetUInt8)(i.c, p, 1, b.cast(), 1),
                        3 => (api.fmi3GetInt16)(i.c, p, 1, b.cast(), 1),
                        4 => (api.fmi3GetUInt16)(i.c, p, 1, b.cast(), 1),
                        5 => (api.fmi3GetUInt32)(i.c, p, 1, b.cast(), 1),
                        6 => (api.fmi3GetInt64)(i.c, p, 1, b.cast(), 1),
                        7 => (api.fmi3GetUInt64)(i.c, p, 1, b.cast(), 1),
                        8 => (api.fmi3SetFloat32)(i.c, p, 1, b.cast(), 1),
                        9 => (api.fmi3SetInt8)(i.c, p, 1, b.cast(), 1),
                        10 => (api.fmi3SetUInt8)(i.c, p, 1, b.cast(), 1),
                        11 => (api.fmi3SetInt16)(i.c, p, 1, b.cast(), 1),
                        12 => (api.fmi3SetUInt16)(i.c, p, 1, b.cast(), 1),
                        13 => (api.fmi3SetUInt32)(i.c, p, 1, b.cast(), 1),
                        14 => (api.fmi3SetInt64)(i.c, p, 1, b.cast(), 1),
                        15 => (api.fmi3SetUInt64)(i.c, p, 1, b.cast(), 1),
                        16 => (api.fmi3GetBinary)(i.c, p, 1, sizes.as_mut_ptr(), bins.as_mut_ptr(), 1),
                        _ => (api.fmi3SetBinary)(i.c, p, 1, sizes.as_ptr(), bins.as_ptr(), 1),
                    }
                };
                i.expect(&format!("{name}(vr {})", vr[0]), s, &[ERROR])?;
            }
            ensure!(buf == [0u64; 4], "a refused get wrote into the values buffer: {buf:x?}");
            Ok(())
        },
    ));
    for var in t.vars.clone() {
        if var.causality == Causality::Independent {
            continue;
        }
        v.push(case(
            format!("set/{}", var.name),
            format!(
                "fmi3Set{} of {} ({}, {}{}) in each state: success where FMI 3.0 allows it (the start value, or 1), fmi3Error with a message elsewhere",
                var.base.name(),
                var.name,
                var.causality,
                var.variability.as_str(),
                var.initial.map_or(String::new(), |i| format!(", initial {}", i.as_str()))
            ),
            move |cx| {
                for s in State3::REACHABLE {
                    let i = Inst3::new(cx.t, "set")?;
                    drive(&i, s)?;
                    let what = format!("fmi3Set{}({}) in {}", var.base.name(), var.name, s.name());
                    let got = i.set_value(&var, &var.sample());
                    if var.settable_in(s) {
                        // A value the model itself may refuse is not a state question: the start
                        // value is accepted in every state that allows setting.
                        i.ok(&what, got)?;
                    } else {
                        i.expect(&what, got, &[ERROR])?;
                    }
                }
                Ok(())
            },
        ));
    }
    for s in State3::REACHABLE {
        v.push(case(
            format!("get/every-variable/in-{}", s.name()),
            format!(
                "every variable read with the function of its type in {}: success",
                s.name()
            ),
            move |cx| {
                let i = Inst3::new(cx.t, "get")?;
                drive(&i, s)?;
                for var in &cx.t.vars {
                    let what = format!("fmi3Get{}({}) in {}", var.base.name(), var.name, s.name());
                    let got = match var.base {
                        Base3::Float64 => i.get_f64(&[var.vr]).0,
                        Base3::Int32 => i.get_i32(&[var.vr]).0,
                        Base3::Boolean => {
                            let (st, b) = i.get_bool(&[var.vr]);
                            ensure!(
                                st != 0 || b[0] <= 1,
                                "{what} wrote the byte {:#04x}, not 0 or 1",
                                b[0]
                            );
                            st
                        }
                        Base3::String => {
                            let (st, x) = i.get_string(&[var.vr]);
                            ensure!(st != 0 || x[0].is_some(), "{what} returned a NULL string");
                            st
                        }
                    };
                    i.ok(&what, got)?;
                }
                Ok(())
            },
        ));
    }
    time_cases(v);
    boolean_cases(v);
    overlap_cases(v);
}

fn time_cases(v: &mut Vec<Case3>) {
    v.push(case(
        "time/read",
        "time (the independent variable) is read with fmi3GetFloat64: the start time in Initialization Mode, start + n·h after n steps, the same after fmi3Terminate; finite in Instantiated",
        |cx| {
            let t = cx.t;
            let time = [t.time_vr().ok_or("no independent variable")?];
            let i = Inst3::new(t, "time")?;
            let (s, x) = i.get_f64(&time);
            i.ok("fmi3GetFloat64(time) in Instantiated", s)?;
            ensure!(x[0].is_finite(), "time = {} in Instantiated", x[0]);
            let start = 0.25;
            i.ok("fmi3EnterInitializationMode(start 0.25)", i.enter(None, start, None))?;
            let (s, x) = i.get_f64(&time);
            i.ok("fmi3GetFloat64(time) in InitializationMode", s)?;
            ensure!(x[0] == start, "time = {} in Initialization Mode, start time {start}", x[0]);
            i.ok("fmi3ExitInitializationMode", i.exit())?;
            let mut now = start;
            for _ in 0..7 {
                let (s, out) = i.do_step(now, t.step);
                i.ok("fmi3DoStep", s)?;
                now += t.step;
                ensure!(out.last == now, "lastSuccessfulTime = {}, expected {now}", out.last);
            }
            let (s, x) = i.get_f64(&time);
            i.ok("fmi3GetFloat64(time) in StepMode", s)?;
            ensure!(x[0] == now, "time = {} after 7 steps, expected {now}", x[0]);
            i.ok("fmi3Terminate", i.terminate())?;
            let (s, x) = i.get_f64(&time);
            i.ok("fmi3GetFloat64(time) in Terminated", s)?;
            ensure!(x[0] == now, "time = {} after fmi3Terminate, expected {now}", x[0]);
            Ok(())
        },
    ));
    for s in [
        State3::Instantiated,
        State3::InitializationMode,
        State3::StepMode,
    ] {
        v.push(case(
            format!("time/set-in-{}", s.name()),
            "the independent variable cannot be set: fmi3SetFloat64(time) is fmi3Error with a message, and time is unchanged",
            move |cx| {
                let time = [cx.t.time_vr().ok_or("no independent variable")?];
                let i = Inst3::new(cx.t, "time")?;
                drive(&i, s)?;
                let (st, before) = i.get_f64(&time);
                i.ok("fmi3GetFloat64(time)", st)?;
                i.expect("fmi3SetFloat64(time = 42)", i.set_f64(&time, &[42.0]), &[ERROR])?;
                // After the error the instance may be Terminated; reading stays allowed.
                let (st, after) = i.get_f64(&time);
                i.ok("fmi3GetFloat64(time) after the refusal", st)?;
                ensure!(before[0].to_bits() == after[0].to_bits(), "time changed from {} to {}", before[0], after[0]);
                Ok(())
            },
        ));
    }
    v.push(case(
        "time/set-among-inputs",
        "fmi3SetFloat64 of the inputs with time among them: fmi3Error with a message, and no input changed (the call is all or nothing)",
        |cx| {
            let t = cx.t;
            let time = t.time_vr().ok_or("no independent variable")?;
            let inputs = t.vrs(Base3::Float64, Causality::Input);
            let i = Inst3::new(t, "time")?;
            drive(&i, State3::StepMode)?;
            let (st, before) = i.get_f64(&inputs);
            i.ok("fmi3GetFloat64(inputs)", st)?;
            let mut vrs = inputs.clone();
            vrs.push(time);
            let values: Vec<f64> = before.iter().map(|x| x + 1.0).chain([42.0]).collect();
            i.expect("fmi3SetFloat64(inputs + time)", i.set_f64(&vrs, &values), &[ERROR])?;
            let (st, after) = i.get_f64(&inputs);
            i.ok("fmi3GetFloat64(inputs) after", st)?;
            ensure!(before == after, "inputs changed by a refused fmi3SetFloat64: {before:?} -> {after:?}");
            Ok(())
        },
    ));
}

fn boolean_cases(v: &mut Vec<Case3>) {
    v.push(case(
        "boolean/bytes-other-than-0-and-1",
        "fmi3Boolean is C's bool: a Boolean input or parameter set to the bytes 2, 0x80, 0xFF reads back as 1 (true); where the FMU has no settable Boolean, such a call on another type's value reference is fmi3Error and the get leaves its buffer alone",
        |cx| {
            let t = cx.t;
            let i = Inst3::new(t, "bools")?;
            let settable = t.vars_where(|v| {
                v.base == Base3::Boolean && v.settable_in(State3::Instantiated)
            });
            if let Some(var) = settable.first() {
                for byte in [2u8, 0x80, 0xFF] {
                    i.ok(&format!("fmi3SetBoolean({} = {byte:#04x})", var.name), i.set_bool(&[var.vr], &[byte]))?;
                    let (s, got) = i.get_bool(&[var.vr]);
                    i.ok("fmi3GetBoolean", s)?;
                    ensure!(got[0] == 1, "{} set to {byte:#04x} reads back as {:#04x}, not 1", var.name, got[0]);
                }
                return Ok(());
            }
            let vr = [some_vr(t, Base3::Float64)];
            for byte in [2u8, 0x80, 0xFF] {
                i.expect(&format!("fmi3SetBoolean(vr {} = {byte:#04x})", vr[0]), i.set_bool(&vr, &[byte]), &[ERROR])?;
            }
            let i = Inst3::new(t, "bools")?;
            drive(&i, State3::StepMode)?;
            let (s, got) = i.get_bool(&vr);
            i.expect("fmi3GetBoolean(a Float64's vr)", s, &[ERROR])?;
            ensure!(got[0] == 0xAA, "a refused fmi3GetBoolean wrote {:#04x}", got[0]);
            Ok(())
        },
    ));
    v.push(case(
        "boolean/outputs-are-0-or-1",
        "after steps every Boolean variable reads as the byte 0 or 1",
        |cx| {
            let bools: Vec<u32> =
                cx.t.vars_where(|v| v.base == Base3::Boolean)
                    .iter()
                    .map(|v| v.vr)
                    .collect();
            let i = Inst3::new(cx.t, "bools")?;
            super::run(&i, 1, 10)?;
            let (s, got) = i.get_bool(&bools);
            i.ok("fmi3GetBoolean(all)", s)?;
            ensure!(got.iter().all(|b| *b <= 1), "bytes {got:?}");
            Ok(())
        },
    ));
    v.push(case(
        "boolean/debug-logging-byte",
        "fmi3SetDebugLogging with loggingOn = 0x02 (true, not 1): success",
        |cx| {
            let i = Inst3::new(cx.t, "bools")?;
            // SAFETY: live instance, no categories (NULL with n = 0).
            let s = unsafe { (cx.t.api.fmi3SetDebugLogging)(i.c, 2, 0, ptr::null()) };
            i.ok("fmi3SetDebugLogging(0x02)", s)?;
            Ok(())
        },
    ));
}

fn overlap_cases(v: &mut Vec<Case3>) {
    for base in Base3::ALL {
        v.push(case(
            format!("overlap/fmi3Get{}-values-over-valueReferences", base.name()),
            "values[] overlapping valueReferences[] (the FMU would overwrite what it still reads): fmi3Error with a message, no crash",
            move |cx| {
                let t = cx.t;
                let i = Inst3::new(t, "overlap")?;
                drive(&i, State3::StepMode)?;
                let api = &t.api;
                let vr = some_vr(t, base);
                // Two value references in a buffer of u64s; values[] starts at the second.
                let mut buf = [0u64; 8];
                // SAFETY: buf holds 64 bytes; the two u32 writes stay inside it.
                unsafe {
                    let p = buf.as_mut_ptr().cast::<u32>();
                    *p = vr;
                    *p.add(1) = vr;
                }
                let vrs = buf.as_ptr().cast::<u32>();
                let values = buf.as_mut_ptr().cast::<u8>().wrapping_add(4);
                // SAFETY: both arrays lie within `buf` (64 bytes); they overlap on purpose.
                let s = unsafe {
                    match base {
                        Base3::Float64 => (api.fmi3GetFloat64)(i.c, vrs, 2, values.cast(), 2),
                        Base3::Int32 => (api.fmi3GetInt32)(i.c, vrs, 2, values.cast(), 2),
                        Base3::Boolean => (api.fmi3GetBoolean)(i.c, vrs, 2, values, 2),
                        Base3::String => (api.fmi3GetString)(i.c, vrs, 2, values.cast(), 2),
                    }
                };
                i.expect(&format!("fmi3Get{}(overlapping arrays)", base.name()), s, &[ERROR])?;
                Ok(())
            },
        ));
    }
    v.push(case(
        "overlap/do-step-out-arguments",
        "fmi3DoStep with its out-arguments at one address (eventHandlingNeeded = terminateSimulation = earlyReturn): fmi3Error with a message (the project's rule: outputs that overlap are refused), no crash",
        |cx| {
            let i = Inst3::new(cx.t, "overlap")?;
            let t = drive(&i, State3::StepMode)?;
            let mut flag = 0xAAu8;
            let mut last = 0.0f64;
            // SAFETY: live instance; the three flag pointers alias one byte on purpose, the
            // last one is a separate f64.
            let s = unsafe {
                (cx.t.api.fmi3DoStep)(i.c, t, cx.t.step, 1, &mut flag, &mut flag, &mut flag, &mut last)
            };
            i.expect("fmi3DoStep(aliased out-arguments)", s, &[ERROR])?;
            Ok(())
        },
    ));
    v.push(case(
        "overlap/do-step-time-over-flags",
        "fmi3DoStep with lastSuccessfulTime covering the flags' bytes: fmi3Error with a message, no crash",
        |cx| {
            let i = Inst3::new(cx.t, "overlap")?;
            let t = drive(&i, State3::StepMode)?;
            let mut buf = [0u64; 2];
            let base = buf.as_mut_ptr().cast::<u8>();
            // SAFETY: all four pointers lie within `buf` (16 bytes, 8-aligned for the f64).
            let s = unsafe {
                (cx.t.api.fmi3DoStep)(i.c, t, cx.t.step, 1, base, base.add(1), base.add(2), buf.as_mut_ptr().cast())
            };
            i.expect("fmi3DoStep(lastSuccessfulTime over the flags)", s, &[ERROR])?;
            Ok(())
        },
    ));
    v.push(case(
        "overlap/do-step-null-out-arguments",
        "fmi3DoStep with each out-argument NULL: fmi3Error with a message (FMI 3.0 gives them no NULL meaning), no crash",
        |cx| {
            for k in 0..4 {
                let i = Inst3::new(cx.t, "null-out")?;
                let t = drive(&i, State3::StepMode)?;
                let (mut a, mut b, mut c) = (0u8, 0u8, 0u8);
                let mut last = 0.0f64;
                let pa: *mut u8 = if k == 0 { ptr::null_mut() } else { &mut a };
                let pb: *mut u8 = if k == 1 { ptr::null_mut() } else { &mut b };
                let pc: *mut u8 = if k == 2 { ptr::null_mut() } else { &mut c };
                let pl: *mut f64 = if k == 3 { ptr::null_mut() } else { &mut last };
                // SAFETY: each pointer is NULL (one of them, on purpose) or a distinct local.
                let s = unsafe { (cx.t.api.fmi3DoStep)(i.c, t, cx.t.step, 1, pa, pb, pc, pl) };
                i.expect(&format!("fmi3DoStep(out-argument {k} NULL)"), s, &[ERROR])?;
            }
            Ok(())
        },
    ));
}
