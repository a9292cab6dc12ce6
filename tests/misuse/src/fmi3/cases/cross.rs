//! The two interfaces of one binary: an FMU that also exports the FMI 2.0 functions (as both
//! of this project's do) keeps one FMU-state format for both, so a state serialised through
//! `fmi2SerializeFMUstate` deserialises through `fmi3DeserializeFMUState` and continues bit for
//! bit; and an `fmi2Component` handed to an `fmi3*` function is not an FMI 3.0 instance.
//! Where the binary has no `fmi2*` functions there is nothing to check.

use std::ffi::{c_char, c_void, CString};
use std::ptr;

use importer::ffi::{CallbackFunctions, Component, FmuStatePtr};

use super::super::harness::{Inst3, Target3, ERROR};
use super::{case, output_bits, same_bits, serializable, serialized_now, when, Case3};

type Instantiate2 = unsafe extern "C" fn(
    *const c_char,
    i32,
    *const c_char,
    *const c_char,
    *const CallbackFunctions,
    i32,
    i32,
) -> Component;
type Setup2 = unsafe extern "C" fn(Component, i32, f64, f64, i32, f64) -> i32;
type Lifecycle2 = unsafe extern "C" fn(Component) -> i32;
type Step2 = unsafe extern "C" fn(Component, f64, f64, i32) -> i32;
type GetState2 = unsafe extern "C" fn(Component, *mut FmuStatePtr) -> i32;
type StateSize2 = unsafe extern "C" fn(Component, FmuStatePtr, *mut usize) -> i32;
type Serialize2 = unsafe extern "C" fn(Component, FmuStatePtr, *mut c_char, usize) -> i32;
type Free2 = unsafe extern "C" fn(Component);

/// The FMI 2.0 functions the cases use, from the binary the FMI 3.0 target loaded.
struct Fmi2 {
    instantiate: Instantiate2,
    setup: Setup2,
    enter: Lifecycle2,
    exit: Lifecycle2,
    step: Step2,
    get_state: GetState2,
    state_size: StateSize2,
    serialize: Serialize2,
    free_state: GetState2,
    free: Free2,
}

impl Fmi2 {
    /// The FMI 2.0 functions of `t`'s binary (the same loaded copy: `dlopen` of a loaded path
    /// returns its handle), or `None` if it exports none.
    fn of(t: &Target3) -> Option<Fmi2> {
        let path = CString::new(t.binary.to_string_lossy().as_bytes()).ok()?;
        // SAFETY: RTLD_NOLOAD only returns the handle of a library already loaded (the
        // target's), so no initialiser runs; the handle is never closed (the target owns it).
        let h = unsafe { libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_NOLOAD) };
        if h.is_null() {
            return None;
        }
        let sym = |name: &str| -> Option<*mut c_void> {
            let n = CString::new(name).ok()?;
            // SAFETY: a symbol lookup on a live handle.
            let p = unsafe { libc::dlsym(h, n.as_ptr()) };
            (!p.is_null()).then_some(p)
        };
        // SAFETY: each symbol is the FMI 2.0 function of that name, whose C signature the type
        // states (fmi2FunctionTypes.h); all are pointer-sized function pointers.
        unsafe {
            Some(Fmi2 {
                instantiate: std::mem::transmute::<*mut c_void, Instantiate2>(sym(
                    "fmi2Instantiate",
                )?),
                setup: std::mem::transmute::<*mut c_void, Setup2>(sym("fmi2SetupExperiment")?),
                enter: std::mem::transmute::<*mut c_void, Lifecycle2>(sym(
                    "fmi2EnterInitializationMode",
                )?),
                exit: std::mem::transmute::<*mut c_void, Lifecycle2>(sym(
                    "fmi2ExitInitializationMode",
                )?),
                step: std::mem::transmute::<*mut c_void, Step2>(sym("fmi2DoStep")?),
                get_state: std::mem::transmute::<*mut c_void, GetState2>(sym("fmi2GetFMUstate")?),
                state_size: std::mem::transmute::<*mut c_void, StateSize2>(sym(
                    "fmi2SerializedFMUstateSize",
                )?),
                serialize: std::mem::transmute::<*mut c_void, Serialize2>(sym(
                    "fmi2SerializeFMUstate",
                )?),
                free_state: std::mem::transmute::<*mut c_void, GetState2>(sym("fmi2FreeFMUstate")?),
                free: std::mem::transmute::<*mut c_void, Free2>(sym("fmi2FreeInstance")?),
            })
        }
    }
}

/// A live FMI 2.0 component, its serialised state, and the callbacks and log capture it uses
/// (kept alive until after `fmi2FreeInstance`).
type Fmi2Run = (
    Component,
    Vec<u8>,
    Box<CallbackFunctions>,
    Box<fmu_test_support::LogCapture>,
);

/// The GUID for `fmi2Instantiate` of the same binary: the token, unless the FMI 3.0
/// description has arrays, whose grouping the token hashes in (`docs/design.md` §6.11); then
/// the FMI 2.0 GUID that every serialised FMU state carries in both interfaces (one state
/// format, §6.12): after the 8-byte magic, the u32 version and the u64 size, a u32 length
/// and the GUID.
fn fmi2_guid(t: &Target3) -> Result<String, String> {
    if t.vars.iter().all(|v| v.len == 1) {
        return Ok(t.token.clone());
    }
    let i = Inst3::new(t, "guid")?;
    super::drive(&i, super::super::harness::State3::StepMode)?;
    let bytes = serialized_now(&i)?;
    let len = bytes
        .get(20..24)
        .map(|b| u32::from_le_bytes(b.try_into().expect("4 bytes")) as usize)
        .ok_or("a serialised state shorter than its header")?;
    let guid = bytes
        .get(24..24 + len)
        .ok_or("a serialised state shorter than its GUID")?;
    String::from_utf8(guid.to_vec()).map_err(|e| e.to_string())
}

/// An FMI 2.0 instance of the same binary, stepped `n` times from 0 with the start values;
/// its serialised state (and the instance, to be freed with `fmi2FreeInstance`).
fn fmi2_run(t: &Target3, f: &Fmi2, n: usize) -> Result<Fmi2Run, String> {
    let log = fmu_test_support::LogCapture::new();
    let callbacks = Box::new(CallbackFunctions {
        logger: Some(fmu_test_support::logger()),
        allocate_memory: Some(importer::ffi::allocate_memory()),
        free_memory: Some(importer::ffi::free_memory()),
        step_finished: None,
        component_environment: log.env(),
    });
    let name = CString::new("fmi2-side").map_err(|e| e.to_string())?;
    let guid = CString::new(fmi2_guid(t)?).map_err(|e| e.to_string())?;
    let dir = t.resource_path.trim_end_matches('/');
    let uri =
        CString::new(importer::file_uri(std::path::Path::new(dir))).map_err(|e| e.to_string())?;
    // SAFETY: NUL-terminated strings and a boxed callbacks struct that outlive the instance
    // (the caller keeps both boxes until after fmi2FreeInstance).
    let c = unsafe {
        (f.instantiate)(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            uri.as_ptr(),
            &*callbacks,
            0,
            0,
        )
    };
    if c.is_null() {
        return Err(format!(
            "fmi2Instantiate of the same binary returned NULL: {:?}",
            log.messages()
        ));
    }
    let h = t.step;
    // SAFETY: a live FMI 2.0 component and scalar arguments or valid out-pointers throughout.
    unsafe {
        let check = |what: &str, s: i32| -> Result<(), String> {
            if s == 0 {
                Ok(())
            } else {
                Err(format!(
                    "{what} (FMI 2.0 side) returned {s}: {:?}",
                    log.messages()
                ))
            }
        };
        check("fmi2SetupExperiment", (f.setup)(c, 0, 0.0, 0.0, 0, 0.0))?;
        check("fmi2EnterInitializationMode", (f.enter)(c))?;
        check("fmi2ExitInitializationMode", (f.exit)(c))?;
        let mut time = 0.0;
        for _ in 0..n {
            check("fmi2DoStep", (f.step)(c, time, h, 1))?;
            time += h;
        }
        let mut s: FmuStatePtr = ptr::null_mut();
        check("fmi2GetFMUstate", (f.get_state)(c, &mut s))?;
        let mut size = 0usize;
        check(
            "fmi2SerializedFMUstateSize",
            (f.state_size)(c, s, &mut size),
        )?;
        let mut bytes = vec![0u8; size];
        check(
            "fmi2SerializeFMUstate",
            (f.serialize)(c, s, bytes.as_mut_ptr().cast(), size),
        )?;
        check("fmi2FreeFMUstate", (f.free_state)(c, &mut s))?;
        Ok((c, bytes, callbacks, log))
    }
}

/// An FMI 3.0 instance stepped `n` times from 0 with the start values.
fn fmi3_run<'t>(t: &'t Target3, n: usize) -> Result<Inst3<'t>, String> {
    let i = Inst3::new(t, "fmi3-side")?;
    i.ok("fmi3EnterInitializationMode", i.enter(None, 0.0, None))?;
    i.ok("fmi3ExitInitializationMode", i.exit())?;
    let mut time = 0.0;
    for _ in 0..n {
        i.ok("fmi3DoStep", i.step(time, t.step))?;
        time += t.step;
    }
    Ok(i)
}

pub fn cases(_t: &Target3, v: &mut Vec<Case3>) {
    v.push(case(
        "cross/state-serialized-by-fmi2",
        "one binary, both interfaces, one FMU-state format: after the same 12 steps the FMI 2.0 and FMI 3.0 serialisations are the same bytes, and the FMI 2.0 one deserialised by fmi3DeserializeFMUState continues as the FMI 3.0 instance, bit for bit",
        when(serializable, |cx| {
            let t = cx.t;
            let Some(f) = Fmi2::of(t) else { return Ok(()) };
            let (c2, bytes2, _cb, _log) = fmi2_run(t, &f, 12)?;
            // SAFETY: the FMI 2.0 component, freed once; its callbacks are still alive.
            unsafe { (f.free)(c2) };
            let a = fmi3_run(t, 12)?;
            let bytes3 = serialized_now(&a)?;
            super::ensure!(bytes2 == bytes3, "the FMI 2.0 serialisation ({} bytes) and the FMI 3.0 one ({} bytes) of the same run differ", bytes2.len(), bytes3.len());
            let b = Inst3::new(t, "from-fmi2")?;
            let mut s = ptr::null_mut();
            b.ok("fmi3DeserializeFMUState(FMI 2.0 bytes)", b.deserialize(&bytes2, &mut s))?;
            b.ok("fmi3SetFMUState", b.set_state(s))?;
            b.ok("fmi3FreeFMUState", b.free_state(&mut s))?;
            let mut time = 12.0 * t.step;
            for _ in 0..12 {
                a.ok("fmi3DoStep(a)", a.step(time, t.step))?;
                b.ok("fmi3DoStep(b)", b.step(time, t.step))?;
                time += t.step;
            }
            let (mut x, mut y) = (Vec::new(), Vec::new());
            output_bits(&a, &mut x)?;
            output_bits(&b, &mut y)?;
            same_bits("the FMI 3.0 continuation of an FMI 2.0 state", &x, &y)
        }),
    ));
    v.push(case(
        "cross/fmi2-component-to-fmi3-functions",
        "an fmi2Component of the same binary passed to fmi3DoStep, fmi3GetFloat64 and fmi3Terminate, and an fmi3Instance to fmi2DoStep: Error (neither is an instance of the other interface), no crash; the FMI 2.0 instance still steps",
        |cx| {
            let t = cx.t;
            let Some(f) = Fmi2::of(t) else { return Ok(()) };
            let (c2, _bytes, _cb, log) = fmi2_run(t, &f, 3)?;
            let api = &t.api;
            let mut flags = [0u8; 3];
            let mut last = 0.0;
            let vr = [t.vars.iter().find(|v| v.base == super::super::harness::Base3::Float64).map_or(0, |v| v.vr)];
            let mut x = [0.0f64];
            // SAFETY: `c2` is a live FMI 2.0 component of this binary (readable memory the
            // FMI 3.0 functions must refuse); every other pointer is to a live local.
            let statuses = unsafe {
                [
                    ("fmi3DoStep", (api.fmi3DoStep)(c2, 3.0 * t.step, t.step, 1, &mut flags[0], &mut flags[1], &mut flags[2], &mut last)),
                    ("fmi3GetFloat64", (api.fmi3GetFloat64)(c2, vr.as_ptr(), 1, x.as_mut_ptr(), 1)),
                    ("fmi3Terminate", (api.fmi3Terminate)(c2)),
                ]
            };
            let mut bad: Vec<String> = statuses
                .iter()
                .filter(|(_, s)| *s != ERROR)
                .map(|(n, s)| format!("{n} returned {}", super::super::harness::status_name(*s)))
                .collect();
            // And the other way: an fmi3Instance handed to fmi2DoStep.
            let i3 = fmi3_run(t, 3)?;
            // SAFETY: `i3.c` is a live FMI 3.0 instance of this binary (readable memory the FMI
            // 2.0 function must refuse).
            let s3 = unsafe { (f.step)(i3.c, 3.0 * t.step, t.step, 1) };
            let _ = i3.take_log();
            if s3 != ERROR {
                bad.push(format!("fmi2DoStep(an fmi3Instance) returned {s3}"));
            }
            // SAFETY: the FMI 2.0 component is still live.
            let s = unsafe { (f.step)(c2, 3.0 * t.step, t.step, 1) };
            // SAFETY: as above.
            let s_alt = unsafe { (f.step)(c2, 4.0 * t.step, t.step, 1) };
            // SAFETY: freed once.
            unsafe { (f.free)(c2) };
            let _ = log.take();
            super::ensure!(bad.is_empty(), "an fmi2Component taken for an FMI 3.0 instance: {}", bad.join(", "));
            super::ensure!(s == 0 || s_alt == 0, "the FMI 2.0 instance no longer steps (fmi2DoStep returned {s}, {s_alt})");
            Ok(())
        },
    ));
}
