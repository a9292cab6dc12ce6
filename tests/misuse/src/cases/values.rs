//! `fmi2Get*`/`fmi2Set*`: NULL arrays, bad value references, wrong types, who may be set when,
//! and values without meaning (NaN, ±Inf, 1e308, out-of-range integers, odd strings).
//!
//! FMI 2.0: arrays hold `nvr` elements (so NULL with `nvr = 0` is legal); a value reference
//! names a variable of the function's base type; §4.2.4's footnotes say which variables may be
//! set in which state (`Var::settable_in`). What the FMU does with a NaN or an absurd value is
//! not defined by the standard; the project's rule ([`super::Tolerant`]) is: accept it and keep
//! every output finite, or refuse it with fmi2Error/fmi2Discard and a message — and NaN for a
//! parameter, or an integer outside its declared `min`/`max`, must be refused.

use std::ffi::{c_char, CString};

use model_description::Causality;

use super::{case, drive, ensure, input_values, refused, Case, Ctx, Flow, Tolerant};
use crate::harness::{Base, Inst, Start, State, Target, Var, ERROR, SUCCESS};

pub fn cases(t: &Target, v: &mut Vec<Case>) {
    null_arrays(t, v);
    value_references(t, v);
    permissions(t, v);
    odd_values(t, v);
}

// ----- NULL arrays -------------------------------------------------------------------------------

/// A value reference of `b` to read (any variable of that type), else one that does not exist.
fn some_vr(t: &Target, b: Base) -> u32 {
    t.vars
        .iter()
        .find(|v| v.base == b)
        .map_or(t.unused_vr(), |v| v.vr)
}

/// A variable of `b` settable in *stepComplete*, else any of `b`.
fn settable_vr(t: &Target, b: Base) -> u32 {
    t.vars
        .iter()
        .find(|v| v.base == b && v.settable_in(State::StepComplete))
        .map_or(some_vr(t, b), |v| v.vr)
}

#[derive(Clone, Copy)]
enum Null {
    Vr,
    Value,
    Both,
    Empty,
    Huge,
}

impl Null {
    const ALL: [Null; 5] = [Null::Vr, Null::Value, Null::Both, Null::Empty, Null::Huge];

    fn name(self) -> &'static str {
        match self {
            Null::Vr => "vr-NULL",
            Null::Value => "value-NULL",
            Null::Both => "vr-and-value-NULL",
            Null::Empty => "nvr-0-with-NULL-arrays",
            Null::Huge => "nvr-SIZE_MAX-with-NULL-arrays",
        }
    }

    /// (vr given, n, value given)
    fn shape(self) -> (bool, usize, bool) {
        match self {
            Null::Vr => (false, 1, true),
            Null::Value => (true, 1, false),
            Null::Both => (false, 1, false),
            Null::Empty => (false, 0, false),
            Null::Huge => (false, usize::MAX, false),
        }
    }

    fn expected(self) -> &'static [i32] {
        match self {
            Null::Empty => SUCCESS,
            _ => &[ERROR],
        }
    }
}

fn null_call(inst: &Inst, get: bool, b: Base, vr: u32, kind: Null) -> i32 {
    let (has_vr, n, has_value) = kind.shape();
    let vrs = [vr];
    let vr_arg = has_vr.then_some(&vrs[..]);
    let mut reals = [0.0f64];
    let mut ints = [0i32];
    let mut strs: [*const c_char; 1] = [std::ptr::null()];
    let empty = CString::default();
    let str_in = [empty.as_ptr()];
    match (get, b) {
        (true, Base::Real) => inst.get_real_raw(vr_arg, n, has_value.then_some(&mut reals[..])),
        (true, Base::Integer) => {
            inst.get_integer_raw(vr_arg, n, has_value.then_some(&mut ints[..]))
        }
        (true, Base::Boolean) => {
            inst.get_boolean_raw(vr_arg, n, has_value.then_some(&mut ints[..]))
        }
        (true, Base::String) => inst.get_string_raw(vr_arg, n, has_value.then_some(&mut strs[..])),
        (false, Base::Real) => inst.set_real_raw(vr_arg, n, has_value.then_some(&reals[..])),
        (false, Base::Integer) => inst.set_integer_raw(vr_arg, n, has_value.then_some(&ints[..])),
        (false, Base::Boolean) => inst.set_boolean_raw(vr_arg, n, has_value.then_some(&ints[..])),
        (false, Base::String) => inst.set_string_raw(vr_arg, n, has_value.then_some(&str_in[..])),
    }
}

fn null_arrays(t: &Target, v: &mut Vec<Case>) {
    for b in Base::ALL {
        for get in [true, false] {
            let func = format!("fmi2{}{}", if get { "Get" } else { "Set" }, b.name());
            let vr = if get {
                some_vr(t, b)
            } else {
                settable_vr(t, b)
            };
            for kind in Null::ALL {
                let what = format!("{func}({})", kind.name());
                v.push(case(
                    format!("args/{func}/{}", kind.name()),
                    match kind {
                        Null::Empty => "legal (no values): fmi2OK".to_string(),
                        _ => "an array of nvr > 0 elements that is NULL: fmi2Error with a message"
                            .to_string(),
                    },
                    move |cx| {
                        let inst = Inst::new(cx.t, "args")?;
                        drive(&inst, State::StepComplete)?;
                        let s = null_call(&inst, get, b, vr, kind);
                        inst.expect(&what, s, kind.expected())?;
                        Ok(())
                    },
                ));
            }
        }
    }
    if let Some(sv) = t
        .vars
        .iter()
        .find(|v| v.base == Base::String && v.settable_in(State::Instantiated))
    {
        let vr = sv.vr;
        v.push(case(
            "args/fmi2SetString/NULL-string",
            "a NULL entry in value[]: fmi2Error with a message",
            move |cx| {
                let inst = Inst::new(cx.t, "args")?;
                let s = inst.set_string_raw(Some(&[vr]), 1, Some(&[std::ptr::null()]));
                inst.expect("fmi2SetString(value[0] = NULL)", s, &[ERROR])?;
                Ok(())
            },
        ));
        v.push(case(
            "args/fmi2SetString/invalid-UTF-8",
            "refused with a message, or accepted with a run that keeps its outputs finite",
            move |cx| {
                let inst = Inst::new(cx.t, "args")?;
                let bad = CString::new(vec![0xffu8, 0xfe, b'x']).expect("no NUL");
                let mut flow = Tolerant::new(&inst);
                flow.call("fmi2SetupExperiment", |i| i.setup(None, 0.0, None))?;
                flow.call("fmi2SetString(invalid UTF-8)", |i| {
                    i.set_string(&[vr], &[&bad])
                })?;
                tolerant_rest(&mut flow, cx.t)?;
                Ok(())
            },
        ));
    }
    v.push(case(
        "args/fmi2GetReal/duplicate-vr",
        "the same value reference twice: fmi2OK, the same value twice",
        |cx| {
            let vr = some_vr(cx.t, Base::Real);
            let inst = Inst::new(cx.t, "args")?;
            drive(&inst, State::StepComplete)?;
            let (s, x) = inst.get_real(&[vr, vr]);
            inst.ok("fmi2GetReal([vr, vr])", s)?;
            ensure!(
                x[0].to_bits() == x[1].to_bits(),
                "{} and {} for one variable",
                x[0],
                x[1]
            );
            Ok(())
        },
    ));
}

// ----- value references --------------------------------------------------------------------------

fn get_set_one(inst: &Inst, get: bool, b: Base, vr: u32) -> i32 {
    match (get, b) {
        (true, Base::Real) => inst.get_real(&[vr]).0,
        (true, Base::Integer) => inst.get_integer(&[vr]).0,
        (true, Base::Boolean) => inst.get_boolean(&[vr]).0,
        (true, Base::String) => inst.get_string(&[vr]).0,
        (false, Base::Real) => inst.set_real(&[vr], &[1.0]),
        (false, Base::Integer) => inst.set_integer(&[vr], &[1]),
        (false, Base::Boolean) => inst.set_boolean(&[vr], &[1]),
        (false, Base::String) => {
            let s = CString::new("x").expect("no NUL");
            inst.set_string(&[vr], &[&s])
        }
    }
}

fn value_references(t: &Target, v: &mut Vec<Case>) {
    for b in Base::ALL {
        for get in [true, false] {
            let func = format!("fmi2{}{}", if get { "Get" } else { "Set" }, b.name());
            let mut bad: Vec<(String, u32)> = vec![("unused-vr".into(), t.unused_vr())];
            if !t.has(b, u32::MAX) {
                bad.push(("vr-4294967295".into(), u32::MAX));
            }
            for (label, vr) in bad {
                let what = format!("{func}(vr = {vr})");
                v.push(refused(
                    format!("vr/{func}/{label}"),
                    "a value reference of no variable of this type: fmi2Error with a message",
                    State::StepComplete,
                    what,
                    move |i| get_set_one(i, get, b, vr),
                ));
            }
            for other in Base::ALL {
                let wrong: Vec<(String, u32)> = t
                    .vars
                    .iter()
                    .filter(|x| x.base == other && other != b && !t.has(b, x.vr))
                    .map(|x| (x.name.clone(), x.vr))
                    .collect();
                if wrong.is_empty() {
                    continue;
                }
                let func = func.clone();
                v.push(case(
                    format!("vr/{func}/on-every-{}-variable", other.name()),
                    format!(
                        "{func} on a {} variable's value reference: fmi2Error with a message",
                        other.name()
                    ),
                    move |cx| {
                        for (name, vr) in &wrong {
                            let inst = Inst::new(cx.t, "vr")?;
                            drive(&inst, State::StepComplete)?;
                            let s = get_set_one(&inst, get, b, *vr);
                            inst.expect(&format!("{func}({name}, vr {vr})"), s, &[ERROR])?;
                        }
                        Ok(())
                    },
                ));
            }
        }
    }
    v.push(case(
        "vr/fmi2GetReal/one-bad-among-good",
        "one unknown value reference among valid ones: fmi2Error with a message",
        |cx| {
            let mut vrs = cx.t.vrs(Base::Real, Causality::Output);
            vrs.push(cx.t.unused_vr());
            let inst = Inst::new(cx.t, "vr")?;
            drive(&inst, State::StepComplete)?;
            inst.expect(
                "fmi2GetReal(outputs + unknown)",
                inst.get_real(&vrs).0,
                &[ERROR],
            )?;
            Ok(())
        },
    ));
}

// ----- who may be set when -----------------------------------------------------------------------

fn permissions(t: &Target, v: &mut Vec<Case>) {
    for var in &t.vars {
        for s in [
            State::Instantiated,
            State::InitializationMode,
            State::StepComplete,
        ] {
            let allowed = var.settable_in(s);
            let var = var.clone();
            v.push(case(
                format!("set/{}/in-{}", var.name, s.name()),
                format!(
                    "{} {} ({}{}) in {}: {}",
                    var.causality,
                    var.base.name(),
                    var.variability,
                    var.initial
                        .map_or(String::new(), |i| format!(", initial {i}")),
                    s.name(),
                    if allowed {
                        "settable (§4.2.4 footnotes): fmi2OK, and the value reads back"
                    } else {
                        "not settable (§4.2.4 footnotes): fmi2Error with a message"
                    }
                ),
                move |cx| set_in_state(cx, &var, s, allowed),
            ));
        }
    }
}

fn same_value(inst: &Inst, v: &Var, value: &Start) -> Result<(), String> {
    let (s, got) = inst.get_value(v);
    inst.ok(&format!("fmi2Get{}({})", v.base.name(), v.name), s)?;
    let want = match value {
        Start::Real(x) => format!("{x:?}"),
        Start::Integer(x) => x.to_string(),
        Start::Boolean(x) => i32::from(*x).to_string(),
        Start::String(x) => x.clone(),
    };
    ensure!(got == want, "{} reads back {got}, set {want}", v.name);
    Ok(())
}

fn set_in_state(cx: &Ctx, var: &Var, s: State, allowed: bool) -> Result<(), String> {
    let inst = Inst::new(cx.t, "set")?;
    drive(&inst, s)?;
    let value = var.sample();
    let what = format!("fmi2Set{}({}) in {}", var.base.name(), var.name, s.name());
    let got = inst.set_value(var, &value);
    if allowed {
        inst.ok(&what, got)?;
        if s != State::Instantiated {
            same_value(&inst, var, &value)?;
        }
    } else {
        inst.expect(&what, got, &[ERROR])?;
    }
    Ok(())
}

// ----- values without meaning --------------------------------------------------------------------

const REALS: [(&str, f64); 10] = [
    ("NaN", f64::NAN),
    ("+Inf", f64::INFINITY),
    ("-Inf", f64::NEG_INFINITY),
    ("1e308", 1e308),
    ("-1e308", -1e308),
    ("max", f64::MAX),
    ("0", 0.0),
    ("-0", -0.0),
    ("-1", -1.0),
    ("5e-324", 5e-324),
];

/// After the interesting call: the remaining lifecycle under the tolerant rule.
fn tolerant_rest(flow: &mut Tolerant, t: &Target) -> Result<(), String> {
    let (vrs, xs) = input_values(t, 0, 0);
    flow.call("fmi2SetReal(inputs)", |i| i.set_real(&vrs, &xs))?;
    flow.call("fmi2EnterInitializationMode", |i| i.enter())?;
    flow.call("fmi2ExitInitializationMode", |i| i.exit())?;
    let mut time = 0.0;
    for _ in 0..5 {
        flow.step(time, t.step)?;
        time += t.step;
    }
    Ok(())
}

fn odd_values(t: &Target, v: &mut Vec<Case>) {
    // Parameters, set before initialisation.
    for var in
        t.vars_where(|x| x.settable_in(State::Instantiated) && x.causality != Causality::Input)
    {
        let values: Vec<(String, Start, bool)> = match var.base {
            Base::Real => REALS
                .iter()
                .map(|(l, x)| (l.to_string(), Start::Real(*x), x.is_nan()))
                .collect(),
            Base::Integer => {
                let (lo, hi) = var.int_range;
                let mut xs: Vec<(String, i32)> = vec![
                    ("i32-min".into(), i32::MIN),
                    ("i32-max".into(), i32::MAX),
                    ("0".into(), 0),
                    ("-1".into(), -1),
                ];
                if let Some(lo) = lo.and_then(|l| l.checked_sub(1)) {
                    xs.push(("min-1".into(), lo));
                }
                if let Some(hi) = hi.and_then(|h| h.checked_add(1)) {
                    xs.push(("max+1".into(), hi));
                }
                xs.into_iter()
                    .map(|(l, x)| {
                        let outside = lo.is_some_and(|lo| x < lo) || hi.is_some_and(|hi| x > hi);
                        (l, Start::Integer(x), outside)
                    })
                    .collect()
            }
            Base::Boolean => vec![("2".into(), Start::Integer(2), false)],
            Base::String => vec![
                ("empty".into(), Start::String(String::new()), false),
                (
                    "missing-file".into(),
                    Start::String("does-not-exist.json".into()),
                    false,
                ),
                ("dev-zero".into(), Start::String("/dev/zero".into()), false),
                ("root-folder".into(), Start::String("/".into()), false),
                ("dot".into(), Start::String(".".into()), false),
                (
                    "parent-escape".into(),
                    Start::String("../../../../../../../../etc/passwd".into()),
                    false,
                ),
                (
                    "format-characters".into(),
                    Start::String("%s%n%d%x.json".into()),
                    false,
                ),
                ("64KiB".into(), Start::String("x".repeat(1 << 16)), false),
            ],
        };
        for (label, value, must_refuse) in values {
            let var = var.clone();
            v.push(case(
                format!("value/parameter/{}={label}", var.name),
                if must_refuse {
                    "must be refused (NaN, or outside min/max) with fmi2Error/fmi2Discard and a message at fmi2Set*, fmi2EnterInitializationMode or fmi2ExitInitializationMode".to_string()
                } else {
                    "refused with a message, or accepted with finite outputs over 5 steps".to_string()
                },
                move |cx| {
                    let inst = Inst::new(cx.t, "value")?;
                    let mut flow = Tolerant::new(&inst);
                    flow.call("fmi2SetupExperiment", |i| i.setup(None, 0.0, None))?;
                    let what = format!("fmi2Set{}({} = {label})", var.base.name(), var.name);
                    flow.call(&what, |i| match (&value, var.base) {
                        (Start::Integer(x), Base::Boolean) => i.set_boolean(&[var.vr], &[*x]),
                        _ => i.set_value(&var, &value),
                    })?;
                    tolerant_rest(&mut flow, cx.t)?;
                    if must_refuse {
                        ensure!(
                            flow.finish() != Flow::Accepted,
                            "{} = {label} was accepted without fmi2Error/fmi2Discard",
                            var.name
                        );
                    }
                    Ok(())
                },
            ));
        }
    }
    // Real inputs, set after initialisation (and before it).
    for var in t.vars_where(|x| x.base == Base::Real && x.causality == Causality::Input) {
        for (label, x) in REALS {
            for before in [false, true] {
                let var = var.clone();
                v.push(case(
                    format!(
                        "value/input/{}={label}{}",
                        var.name,
                        if before { "/before-initialization" } else { "" }
                    ),
                    "refused with a message, or accepted with finite outputs over 5 steps",
                    move |cx| {
                        let t = cx.t;
                        let inst = Inst::new(t, "value")?;
                        let mut flow = Tolerant::new(&inst);
                        flow.call("fmi2SetupExperiment", |i| i.setup(None, 0.0, None))?;
                        let what = format!("fmi2SetReal({} = {label})", var.name);
                        let (vrs, xs) = input_values(t, 0, 0);
                        flow.call("fmi2SetReal(inputs)", |i| i.set_real(&vrs, &xs))?;
                        if before {
                            flow.call(&what, |i| i.set_real(&[var.vr], &[x]))?;
                        }
                        flow.call("fmi2EnterInitializationMode", |i| i.enter())?;
                        flow.call("fmi2ExitInitializationMode", |i| i.exit())?;
                        if !before {
                            flow.step(0.0, t.step)?;
                            flow.call(&what, |i| i.set_real(&[var.vr], &[x]))?;
                        }
                        let mut time = if before { 0.0 } else { t.step };
                        for _ in 0..5 {
                            flow.step(time, t.step)?;
                            time += t.step;
                        }
                        Ok(())
                    },
                ));
            }
        }
    }
}
