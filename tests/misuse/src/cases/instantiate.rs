//! `fmi2Instantiate` with every argument wrong in turn.
//!
//! FMI 2.0 §2.1.5: "If a null pointer is returned, then instantiation failed. In that case,
//! `functions->logger` was called with detailed information about the reason." `instanceName`
//! must not be NULL and "must be non-empty (in other words must have at least one character
//! that is no white space)"; `fmuGUID` must match the model description; `fmuType` is
//! `fmi2ModelExchange` or `fmi2CoSimulation` (a CS-only FMU refuses the former); the resource
//! location is a URI of which "file" with an absolute path, with or without the authority
//! component, must be understood. A location the FMU cannot use may be refused (NULL with a
//! message) — or ignored if the FMU needs no resources.

use std::ffi::CString;

use super::{case, run, Case, Scenario};
use crate::harness::{
    explained, Callbacks, Inst, InstantiateArgs, Instantiated, Target, ERROR, FATAL, SUCCESS,
};

/// The instantiation must fail with a logged reason.
fn must_fail(t: &Target, what: &str, args: InstantiateArgs) -> Result<(), String> {
    match Inst::instantiate(t, args) {
        Instantiated::Ok(_) => Err(format!("fmi2Instantiate({what}) returned an instance")),
        Instantiated::Null { records, hygiene } => {
            hygiene?;
            let fatal = explained("fmi2Instantiate", FATAL, &records, false);
            explained("fmi2Instantiate", ERROR, &records, false).or(fatal)
        }
    }
}

/// The instantiation must fail with a logged reason, or give an instance that works.
fn fail_or_work(t: &Target, what: &str, args: InstantiateArgs) -> Result<(), String> {
    match Inst::instantiate(t, args) {
        Instantiated::Ok(i) => {
            run(&i, &Scenario::new(t, 0, 5)).map_err(|e| format!("{what}: {e}"))?;
            Ok(())
        }
        Instantiated::Null { records, hygiene } => {
            hygiene?;
            explained("fmi2Instantiate", ERROR, &records, false)
        }
    }
}

/// The instantiation must succeed and the instance must run.
fn must_work(t: &Target, what: &str, args: InstantiateArgs) -> Result<(), String> {
    match Inst::instantiate(t, args) {
        Instantiated::Ok(i) => {
            let _ = i.take_log();
            run(&i, &Scenario::new(t, 0, 5)).map_err(|e| format!("{what}: {e}"))?;
            Ok(())
        }
        Instantiated::Null { records, .. } => Err(format!(
            "fmi2Instantiate({what}) returned NULL: {}",
            records
                .iter()
                .filter_map(|r| r.message.clone())
                .collect::<Vec<_>>()
                .join(" | ")
        )),
    }
}

fn c(s: &str) -> Option<CString> {
    Some(CString::new(s).expect("no NUL"))
}

type Tweak = fn(&Target, &mut InstantiateArgs);

type Check = fn(&Target, &str, InstantiateArgs) -> Result<(), String>;

/// One case per row: the valid arguments with the row's change, judged by `check`.
fn tweaked(v: &mut Vec<Case>, rows: Vec<(&'static str, Tweak)>, spec: &'static str, check: Check) {
    for (name, tweak) in rows {
        v.push(case(format!("instantiate/{name}"), spec, move |cx| {
            let mut a = InstantiateArgs::valid(cx.t, "inst");
            tweak(cx.t, &mut a);
            check(cx.t, name, a)
        }));
    }
}

pub fn cases(_t: &Target, have_other: bool, v: &mut Vec<Case>) {
    const FAIL: &str = "NULL, and the logger called with fmi2Error and the reason";
    let failing: Vec<(&str, Tweak)> = vec![
        ("instanceName-NULL", |_, a| a.name = None),
        ("instanceName-empty", |_, a| a.name = c("")),
        ("instanceName-white-space", |_, a| a.name = c(" \t \n")),
        ("fmuGUID-NULL", |_, a| a.guid = None),
        ("fmuGUID-empty", |_, a| a.guid = c("")),
        ("fmuGUID-wrong", |_, a| {
            a.guid = c("{00000000-0000-0000-0000-000000000000}")
        }),
        ("fmuGUID-truncated", |t, a| {
            a.guid = c(&t.guid[..t.guid.len().saturating_sub(1)])
        }),
        ("fmuGUID-with-format-characters", |_, a| {
            a.guid = c("%s%n%d%x")
        }),
        ("fmuType-ModelExchange", |_, a| a.fmu_type = 0),
        ("fmuType-7", |_, a| a.fmu_type = 7),
        ("fmuType-negative", |_, a| a.fmu_type = -1),
    ];
    tweaked(v, failing, FAIL, must_fail);
    if have_other {
        v.push(case("instantiate/fmuGUID-of-the-other-fmu", FAIL, |cx| {
            let mut a = InstantiateArgs::valid(cx.t, "inst");
            a.guid = Some(cx.other.ok_or("no other FMU")?.guid_c());
            must_fail(cx.t, "the other FMU's GUID", a)
        }));
    }
    v.push(case(
        "instantiate/functions-NULL",
        "NULL (nothing to log to), no crash",
        |cx| {
            let mut a = InstantiateArgs::valid(cx.t, "inst");
            a.callbacks = Callbacks::NullStruct;
            match Inst::instantiate(cx.t, a) {
                Instantiated::Ok(_) => Err("an instance without callbacks".into()),
                Instantiated::Null { .. } => Ok(()),
            }
        },
    ));
    v.push(case(
        "instantiate/logger-NULL",
        "NULL, or an instance that works and survives a refused call (it cannot log)",
        |cx| {
            let mut a = InstantiateArgs::valid(cx.t, "inst");
            a.callbacks = Callbacks::NullLogger;
            match Inst::instantiate(cx.t, a) {
                Instantiated::Null { .. } => Ok(()),
                Instantiated::Ok(i) => {
                    // An illegal call: fmi2Error, and no call of the missing logger.
                    i.expect(
                        "fmi2DoStep in instantiated",
                        i.do_step(0.0, cx.t.step),
                        &[ERROR],
                    )?;
                    i.ok("fmi2Reset", i.reset())?;
                    run(&i, &Scenario::new(cx.t, 0, 5))?;
                    Ok(())
                }
            }
        },
    ));
    v.push(case(
        "instantiate/memory-callbacks-NULL",
        "with canNotUseMemoryManagementFunctions=\"true\": an instance that works",
        |cx| {
            let mut a = InstantiateArgs::valid(cx.t, "inst");
            a.callbacks = Callbacks::NoMemory;
            if cx.t.cs.can_not_use_memory_management_functions {
                must_work(cx.t, "allocateMemory = freeMemory = NULL", a)
            } else {
                fail_or_work(cx.t, "allocateMemory = freeMemory = NULL", a)
            }
        },
    ));
    let odd_locations: Vec<(&str, Tweak)> = vec![
        ("fmuResourceLocation-NULL", |_, a| a.resources = None),
        ("fmuResourceLocation-empty", |_, a| a.resources = c("")),
        ("fmuResourceLocation-not-a-uri", |_, a| {
            a.resources = c("not a URI at all")
        }),
        ("fmuResourceLocation-missing-folder", |_, a| {
            a.resources = c("file:///nonexistent/cascade-fmu-misuse/resources")
        }),
        ("fmuResourceLocation-http", |_, a| {
            a.resources = c("http://example.invalid/resources")
        }),
        ("fmuResourceLocation-bad-percent-escape", |t, a| {
            a.resources = c(&format!("{}%zz%", t.resources_uri))
        }),
        ("fmuResourceLocation-format-characters", |_, a| {
            a.resources = c("file:///tmp/%s%n%d%x/resources")
        }),
    ];
    tweaked(
        v,
        odd_locations,
        "NULL with a logged reason, or (an FMU needing no resources) an instance that works",
        fail_or_work,
    );
    let good_locations: Vec<(&str, Tweak)> = vec![
        ("fmuResourceLocation-file-single-slash", |t, a| {
            a.resources = c(&format!("file:{}", resource_path(t)))
        }),
        ("fmuResourceLocation-file-localhost", |t, a| {
            a.resources = c(&format!("file://localhost{}", resource_path(t)))
        }),
        ("fmuResourceLocation-trailing-slash", |t, a| {
            a.resources = c(&format!("file://{}/", resource_path(t)))
        }),
        ("fmuResourceLocation-percent-encoded", |t, a| {
            let p = resource_path(t);
            // Every path character escaped: the FMU must decode the URI.
            let enc: String = p
                .bytes()
                .map(|b| {
                    if b == b'/' {
                        "/".to_string()
                    } else {
                        format!("%{b:02X}")
                    }
                })
                .collect();
            a.resources = c(&format!("file://{enc}"))
        }),
    ];
    tweaked(v, good_locations, "an instance that works (\"file\" with an absolute path, with or without authority, must be understood)", must_work);
    let working: Vec<(&str, Tweak)> = vec![
        ("visible-true", |_, a| a.visible = 1),
        ("loggingOn-true", |_, a| a.logging_on = 1),
        ("loggingOn-2", |_, a| a.logging_on = 2),
        ("instanceName-64KiB", |_, a| {
            a.name = c(&"n".repeat(1 << 16))
        }),
        ("instanceName-non-ASCII", |_, a| {
            a.name = c("Wechselrichter-Ω-µ-€")
        }),
    ];
    tweaked(v, working, "an instance that works", must_work);
    v.push(case(
        "instantiate/same-name-twice",
        "two instances with one name both work (the name is only for messages)",
        |cx| {
            let a = Inst::new(cx.t, "twin")?;
            let b = Inst::new(cx.t, "twin")?;
            let sc = Scenario::new(cx.t, 0, 5);
            let ta = run(&a, &sc)?;
            let tb = run(&b, &sc)?;
            super::same_trace("twin instances", &ta, &tb)
        },
    ));
    v.push(case(
        "instantiate/200-instantiate-free-cycles",
        "every fmi2Instantiate succeeds",
        |cx| {
            for k in 0..200 {
                let i = Inst::new(cx.t, &format!("cycle{k}"))?;
                if k % 20 == 0 {
                    i.expect("fmi2SetupExperiment", i.setup(None, 0.0, None), SUCCESS)?;
                }
            }
            Ok(())
        },
    ));
}

fn resource_path(t: &Target) -> String {
    t.directory()
        .join("resources")
        .to_string_lossy()
        .into_owned()
}
