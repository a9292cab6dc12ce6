//! Functions without an instance, and every function with a NULL or foreign component.
//!
//! FMI 2.0: the component must be one this FMU returned. A NULL component cannot be logged to;
//! the FMU must return `fmi2Error` without touching anything (and `fmi2FreeInstance(NULL)` "is
//! ignored"). Pointers to other memory are a contract violation an FMU cannot always detect;
//! the suite passes only pointers to readable memory (zeroed, all-ones, misaligned, the inside
//! of a live instance, another FMU's live instance) and requires `fmi2Error`, no crash, and the
//! memory and the other instance left intact.

use std::ffi::CStr;
use std::ptr;

use importer::ffi::Component;

use super::{case, drive, ensure, Case};
use crate::calls::{invoke, Args, F};
use crate::harness::{status_name, Inst, State, Target, ERROR};

pub fn cases(_t: &Target, have_other: bool, v: &mut Vec<Case>) {
    v.push(case(
        "api/fmi2GetTypesPlatform-and-fmi2GetVersion",
        "\"default\" and \"2.0\" (fmi2TypesPlatform.h, fmi2Functions.h)",
        |cx| {
            let api = &cx.t.api;
            // SAFETY: functions without arguments returning static strings.
            let (p, v) = unsafe { ((api.fmi2GetTypesPlatform)(), (api.fmi2GetVersion)()) };
            ensure!(!p.is_null() && !v.is_null(), "NULL string returned");
            // SAFETY: non-NULL, NUL-terminated static strings of the FMU.
            let (p, v) = unsafe { (CStr::from_ptr(p), CStr::from_ptr(v)) };
            ensure!(p.to_bytes() == b"default", "fmi2GetTypesPlatform() = {p:?}");
            ensure!(v.to_bytes() == b"2.0", "fmi2GetVersion() = {v:?}");
            Ok(())
        },
    ));
    for f in F::ALL {
        v.push(case(
            format!("null-component/{}", f.name()),
            "fmi2Error, no crash (no logger to call)",
            move |cx| {
                let mut a = valid_args(cx.t);
                // SAFETY: a NULL component is allowed to be passed; the FMU must refuse it.
                let s = unsafe { invoke(&cx.t.api, ptr::null_mut(), f, &mut a) };
                ensure!(
                    s == ERROR,
                    "{}(NULL, ...) returned {}",
                    f.name(),
                    status_name(s)
                );
                Ok(())
            },
        ));
    }
    v.push(case(
        "null-component/fmi2FreeInstance",
        "ignored (FMI 2.0: \"If a null pointer is provided for c, the function call is ignored\")",
        |cx| {
            // SAFETY: NULL is explicitly allowed.
            unsafe { (cx.t.api.fmi2FreeInstance)(ptr::null_mut()) };
            Ok(())
        },
    ));
    for kind in [
        Foreign::Zeroed,
        Foreign::Ones,
        Foreign::Misaligned,
        Foreign::InsideInstance,
    ] {
        v.push(foreign_case(kind));
    }
    if have_other {
        v.push(foreign_case(Foreign::OtherFmu));
    }
}

#[derive(Clone, Copy, Debug)]
enum Foreign {
    Zeroed,
    Ones,
    Misaligned,
    InsideInstance,
    OtherFmu,
}

impl Foreign {
    fn name(self) -> &'static str {
        match self {
            Foreign::Zeroed => "zeroed-memory",
            Foreign::Ones => "all-ones-memory",
            Foreign::Misaligned => "misaligned-pointer",
            Foreign::InsideInstance => "inside-a-live-instance",
            Foreign::OtherFmu => "other-fmus-instance",
        }
    }
}

/// Arguments that would be valid for a live instance of `t`.
fn valid_args(t: &Target) -> Args {
    use crate::harness::Base;
    let mut a = Args {
        h: t.step,
        ..Args::default()
    };
    for (i, b) in Base::ALL.iter().enumerate() {
        a.get[i] = t.vars.iter().find(|v| v.base == *b).map(|v| v.vr);
    }
    a
}

fn foreign_case(kind: Foreign) -> Case {
    case(
        format!("foreign-component/{}", kind.name()),
        "every function: fmi2Error, no crash, the memory unchanged; fmi2FreeInstance: ignored",
        move |cx| {
            // A live instance of this FMU meanwhile, which must not be disturbed.
            let bystander = Inst::new(cx.t, "bystander")?;
            let t_by = drive(&bystander, State::StepComplete)?;
            let mut other_inst: Option<Inst> = None;
            let mut zeros = vec![0u64; 64];
            let mut ones = vec![u64::MAX; 64];
            let c: Component = match kind {
                Foreign::Zeroed => zeros.as_mut_ptr().cast(),
                Foreign::Ones => ones.as_mut_ptr().cast(),
                Foreign::Misaligned => zeros.as_mut_ptr().cast::<u8>().wrapping_add(1).cast(),
                Foreign::InsideInstance => bystander.c.cast::<u8>().wrapping_add(8).cast(),
                Foreign::OtherFmu => {
                    let other = cx.other.ok_or("no other FMU given")?;
                    let o = Inst::new(other, "other")?;
                    drive(&o, State::StepComplete)?;
                    other_inst.insert(o).c
                }
            };
            for f in F::ALL {
                let mut a = valid_args(cx.t);
                // SAFETY: `c` points to at least 64 readable bytes (a local buffer, the inside
                // of a live instance, or another FMU's live instance); the FMU must refuse it.
                let s = unsafe { invoke(&cx.t.api, c, f, &mut a) };
                ensure!(
                    s == ERROR,
                    "{}({}) returned {}",
                    f.name(),
                    kind.name(),
                    status_name(s)
                );
            }
            // SAFETY: as above; the FMU must not free memory it did not allocate.
            unsafe { (cx.t.api.fmi2FreeInstance)(c) };
            ensure!(
                zeros.iter().all(|w| *w == 0),
                "the zeroed buffer was written to"
            );
            ensure!(
                ones.iter().all(|w| *w == u64::MAX),
                "the all-ones buffer was written to"
            );
            bystander.ok("fmi2DoStep(bystander)", bystander.do_step(t_by, cx.t.step))?;
            if let Some(o) = &other_inst {
                // The other FMU's instance is intact and still steps.
                o.ok("fmi2DoStep(other FMU)", o.do_step(o.t.step, o.t.step))?;
            }
            Ok(())
        },
    )
}
