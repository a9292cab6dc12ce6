//! The logger: format characters in the instance name and in categories, debug logging on and
//! off, `fmi2SetDebugLogging` arguments.
//!
//! FMI 2.0 §2.1.5: the logger is printf-like (`message` is a format); `instanceName` and
//! `category` are plain strings. An instance name such as `%s%n` must reach the logger
//! unchanged and never be used as a format (every record is checked by
//! [`crate::harness::logger::check_records`]: exact name, and no importer text used as a format). With
//! `loggingOn = fmi2False` "debug logging is disabled": only messages that explain a Warning,
//! Error or Fatal may arrive.

use std::ffi::{c_char, CString};

use super::{case, drive, ensure, run, Case, Scenario};
use crate::harness::{Inst, InstantiateArgs, State, Target, ERROR, FATAL, WARNING};

pub fn cases(t: &Target, v: &mut Vec<Case>) {
    for (label, name) in [
        ("percent-s-n-d", "%s%n%d%x%p%%"),
        ("many-percent-n", "%n%n%n%n%n%n%n%n"),
        ("huge-width", "%999999999s%.999999999f"),
        ("lone-percent", "100%"),
    ] {
        v.push(case(
            format!("logger/instance-name-{label}"),
            "the name reaches every logger call unchanged and is never interpreted; errors and warnings are still explained",
            move |cx| {
                let args = InstantiateArgs::valid(cx.t, name).logging(true);
                let i = Inst::with(cx.t, args)?;
                // An illegal call, a refused value reference, a reset, a run.
                i.expect("fmi2DoStep in instantiated", i.do_step(0.0, cx.t.step), &[ERROR])?;
                i.ok("fmi2Reset", i.reset())?;
                drive(&i, State::StepComplete)?;
                i.expect("fmi2GetReal(unused vr)", i.get_real(&[cx.t.unused_vr()]).0, &[ERROR])?;
                i.ok("fmi2Reset", i.reset())?;
                run(&i, &Scenario::new(cx.t, 0, 5))?;
                Ok(())
            },
        ));
    }
    v.push(case(
        "logger/logging-off-is-quiet",
        "loggingOn = fmi2False: a run, a reset, FMU states and refused calls log only messages with status Warning/Error/Fatal",
        |cx| {
            let i = Inst::new(cx.t, "quiet")?;
            let mut all = Vec::new();
            run(&i, &Scenario::new(cx.t, 1, 20))?;
            all.extend(i.take_log());
            i.ok("fmi2Reset", i.reset())?;
            let t_now = drive(&i, State::StepComplete)?;
            all.extend(i.take_log());
            let mut s = std::ptr::null_mut();
            if cx.t.cs.can_get_and_set_fmu_state {
                i.ok("fmi2GetFMUstate", i.get_state(&mut s))?;
                i.ok("fmi2SetFMUstate", i.set_state(s))?;
                i.ok("fmi2FreeFMUstate", i.free_state(&mut s))?;
            }
            // fmi2Discard (no asynchronous step): with logging off, not to be logged.
            let _ = i.status_inquiry(crate::harness::StatusFunc::Status, 0, false);
            all.extend(i.take_log());
            // fmi2Error (wrong communication point): its message is allowed.
            let _ = i.do_step(t_now + 1.0, cx.t.step);
            all.extend(i.take_log());
            for r in &all {
                ensure!(
                    [WARNING, ERROR, FATAL].contains(&r.status),
                    "with logging off the FMU logged a debug message: [{}] {} {}",
                    crate::harness::status_name(r.status),
                    r.category.as_deref().unwrap_or(""),
                    r.message.as_deref().unwrap_or("")
                );
            }
            Ok(())
        },
    ));
    for cat in &t.log_categories {
        let cat = cat.clone();
        v.push(case(
            format!("logger/fmi2SetDebugLogging/{cat}"),
            "a category of <LogCategories> on, then off: fmi2OK; the run's messages are well formed",
            move |cx| {
                let i = Inst::new(cx.t, "debug")?;
                let c = CString::new(cat.as_str()).expect("no NUL");
                i.ok(&format!("fmi2SetDebugLogging(on, {cat})"), i.set_debug_logging(true, &[&c]))?;
                run(&i, &Scenario::new(cx.t, 0, 5))?;
                i.ok(&format!("fmi2SetDebugLogging(off, {cat})"), i.set_debug_logging(false, &[&c]))?;
                Ok(())
            },
        ));
    }
    v.push(case(
        "logger/fmi2SetDebugLogging/all-categories-and-none",
        "every category of <LogCategories> at once, then (on, 0, NULL) and (off, 0, NULL): fmi2OK; everything logged well formed",
        |cx| {
            let i = Inst::new(cx.t, "debug")?;
            let cats: Vec<CString> = cx
                .t
                .log_categories
                .iter()
                .map(|c| CString::new(c.as_str()).expect("no NUL"))
                .collect();
            let refs: Vec<&std::ffi::CStr> = cats.iter().map(|c| c.as_c_str()).collect();
            i.ok("fmi2SetDebugLogging(on, all)", i.set_debug_logging(true, &refs))?;
            run(&i, &Scenario::new(cx.t, 0, 5))?;
            i.ok("fmi2SetDebugLogging(on, 0, NULL)", i.set_debug_logging_raw(true, 0, None))?;
            i.ok("fmi2SetDebugLogging(off, 0, NULL)", i.set_debug_logging_raw(false, 0, None))?;
            Ok(())
        },
    ));
    type Call = fn(&Inst) -> i32;
    let refused: [(&str, Call); 4] = [
        ("categories-NULL-with-n-2", |i| {
            i.set_debug_logging_raw(true, 2, None)
        }),
        ("NULL-category", |i| {
            let p: [*const c_char; 1] = [std::ptr::null()];
            i.set_debug_logging_raw(true, 1, Some(&p))
        }),
        ("unknown-category", |i| {
            let c = CString::new("noSuchCategory").expect("no NUL");
            i.set_debug_logging(true, &[&c])
        }),
        ("category-with-format-characters", |i| {
            let c = CString::new("%s%n%d%x").expect("no NUL");
            i.set_debug_logging(true, &[&c])
        }),
    ];
    for (label, call) in refused {
        v.push(case(
            format!("logger/fmi2SetDebugLogging/{label}"),
            "not a list of categories of this FMU: fmi2Error (or fmi2Warning) with a message",
            move |cx| {
                let i = Inst::new(cx.t, "debug")?;
                i.expect(
                    &format!("fmi2SetDebugLogging({label})"),
                    call(&i),
                    &[ERROR, WARNING],
                )?;
                Ok(())
            },
        ));
    }
}
