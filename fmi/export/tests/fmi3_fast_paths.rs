//! The FMI 3.0 fast paths (`fmi3DoStep`, `fmi3GetFloat64`, `fmi3SetFloat64`) against the
//! checked path: the same random call sequence on two instances of a model with FMI 3.0
//! arrays, one as usual and one with `logCalls` on (which sends every call down the checked
//! path), must give the same statuses, the same values and outputs, the same messages (the
//! per-call trace aside) and end in the same state. The sequences mix ordinary calls with bad
//! ones: arrays' hidden elements, unknown and `time` value references, `nValues` off by one,
//! non-finite values, NULL and overlapping step outputs, communication points off the FMU's
//! time, injected discards, terminations, errors and panics, Terminate and Reset.

#![warn(clippy::undocumented_unsafe_blocks)]

use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr;
use std::sync::Mutex;

use fmi_export::{
    BaseType as B, Causality as C, Fmi2Model, InstantiateArgs, Logger, StepOutcome,
    Variability as V, VariableInfo,
};
use proptest::prelude::*;

const GUID: &str = "{fmi3-fast-paths}";
const VR_X: u32 = 1;
const VR_K: u32 = 2;
const VR_U: u32 = 3;
const VR_FAULT: u32 = 4;
/// The array `a` (inputs): its elements are 10, 11 and 12; FMI 3.0 knows only 10.
const VR_A: u32 = 10;
/// The array `y = k·a + u` (outputs): 20, 21, 22.
const VR_Y: u32 = 20;
const TIME: u32 = fmi3::TIME_VALUE_REFERENCE;

/// `x' = u − x` (explicit Euler), `y = k·a + u`; `fault` 1 discards half way, 2 asks to
/// terminate half way, 3 fails, 4 panics.
#[derive(Clone)]
struct Arr {
    x: f64,
    k: f64,
    u: f64,
    fault: f64,
    a: [f64; 3],
}

fn array_row(name: &'static str, vr: u32, c: C, array: u32) -> VariableInfo {
    let mut v = VariableInfo::new(name, vr, B::Real, c, V::Continuous);
    v.fmi3_array = Some(array);
    v
}

impl Fmi2Model for Arr {
    const MODEL_IDENTIFIER: &'static str = "arr";
    const GUID: &'static str = GUID;

    fn instantiate(_: &InstantiateArgs<'_>, _: &Logger) -> Result<Self, String> {
        Ok(Arr {
            x: 1.0,
            k: 2.0,
            u: 0.0,
            fault: 0.0,
            a: [0.0; 3],
        })
    }

    fn variables(&self) -> &[VariableInfo] {
        static VARS: std::sync::OnceLock<Vec<VariableInfo>> = std::sync::OnceLock::new();
        VARS.get_or_init(|| {
            let mut v = vec![
                VariableInfo::new("x", VR_X, B::Real, C::Output, V::Continuous),
                VariableInfo::new("k", VR_K, B::Real, C::Parameter, V::Fixed),
                VariableInfo::new("u", VR_U, B::Real, C::Input, V::Continuous),
                VariableInfo::new("fault", VR_FAULT, B::Real, C::Input, V::Continuous),
            ];
            let arrays = [
                (["a1", "a2", "a3"], VR_A, C::Input),
                (["y1", "y2", "y3"], VR_Y, C::Output),
            ];
            for (names, array, causality) in arrays {
                for (i, name) in names.into_iter().enumerate() {
                    v.push(array_row(name, array + i as u32, causality, array));
                }
            }
            v
        })
    }

    fn get_real(&mut self, vr: u32, _: &Logger) -> Result<f64, String> {
        Ok(match vr {
            VR_X => self.x,
            VR_K => self.k,
            VR_U => self.u,
            VR_FAULT => self.fault,
            10..=12 => self.a[(vr - VR_A) as usize],
            20..=22 => self.k * self.a[(vr - VR_Y) as usize] + self.u,
            _ => return Err("no such variable".into()),
        })
    }

    fn set_real(&mut self, vr: u32, value: f64, _: &Logger) -> Result<(), String> {
        if !value.is_finite() {
            return Err(format!("{value} is not finite"));
        }
        match vr {
            VR_K => self.k = value,
            VR_U => self.u = value,
            VR_FAULT => self.fault = value,
            10..=12 => self.a[(vr - VR_A) as usize] = value,
            _ => return Err("cannot be set".into()),
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _: &Logger) -> StepOutcome {
        match self.fault as i32 {
            1 => StepOutcome::Discard {
                reached: t + h / 2.0,
                message: "injected discard".into(),
            },
            2 => StepOutcome::Terminate {
                reached: t + h / 2.0,
                message: "injected terminate".into(),
            },
            3 => StepOutcome::Error("injected error".into()),
            4 => panic!("injected panic at t = {t}"),
            _ => {
                self.x += h * (self.u - self.x);
                StepOutcome::Completed
            }
        }
    }

    fn serialize_state(&self, _: &mut Vec<u8>) {}
    fn deserialize_state(&mut self, _: &[u8]) -> Result<(), String> {
        Ok(())
    }
}

mod f3 {
    fmi_export::export_fmi3!(super::Arr, mangled);
}

/// The messages an instance logged (category, message), through its instance environment.
type Log = Mutex<Vec<(String, String)>>;

unsafe extern "C" fn log3(
    env: *mut c_void,
    _status: i32,
    category: *const c_char,
    m: *const c_char,
) {
    // SAFETY: the environment is the instance's `Log` (boxed, alive while the instance is); the
    // FMU passes NUL-terminated strings.
    let (log, category, m) = unsafe {
        (
            &*(env as *const Log),
            CStr::from_ptr(category),
            CStr::from_ptr(m),
        )
    };
    log.lock().unwrap().push((
        category.to_string_lossy().into_owned(),
        m.to_string_lossy().into_owned(),
    ));
}

struct Inst {
    c: *mut c_void,
    log: Box<Log>,
}

impl Inst {
    fn new(trace_calls: bool, stop: Option<f64>) -> Inst {
        let log: Box<Log> = Box::default();
        let (name, guid) = (CString::new("i").unwrap(), CString::new(GUID).unwrap());
        // SAFETY: valid strings and callback; the environment outlives the instance.
        let c = unsafe {
            f3::fmi3InstantiateCoSimulation(
                name.as_ptr(),
                guid.as_ptr(),
                ptr::null(),
                0,
                0,
                0,
                0,
                ptr::null(),
                0,
                &*log as *const Log as *mut c_void,
                Some(log3),
                None,
            )
        };
        assert!(!c.is_null());
        let i = Inst { c, log };
        // The same categories for both, and `logCalls` for the traced one (not `logAll`,
        // which stands for every category).
        let names: Vec<CString> = fmi_export::log_categories::<Arr>()
            .iter()
            .filter(|c| c.name != "logAll" && (trace_calls || c.name != "logCalls"))
            .map(|c| CString::new(c.name).unwrap())
            .collect();
        let cats: Vec<*const c_char> = names.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: a live instance, valid categories.
        let status = unsafe { f3::fmi3SetDebugLogging(c, 1, cats.len(), cats.as_ptr()) };
        assert_eq!(status, 0);
        assert_eq!(i.init(stop), 0);
        i
    }

    fn init(&self, stop: Option<f64>) -> i32 {
        // SAFETY: a live instance.
        unsafe {
            let s = f3::fmi3EnterInitializationMode(
                self.c,
                0,
                0.0,
                0.0,
                stop.is_some() as u8,
                stop.unwrap_or(0.0),
            );
            if s != 0 {
                return s;
            }
            f3::fmi3ExitInitializationMode(self.c)
        }
    }

    /// The messages since the last call, without the call trace.
    fn messages(&self) -> Vec<(String, String)> {
        let mut log = self.log.lock().unwrap();
        let m = log
            .iter()
            .filter(|(c, _)| c != "logCalls")
            .cloned()
            .collect();
        log.clear();
        m
    }

    fn time(&self) -> f64 {
        let mut t = f64::NAN;
        // SAFETY: a live instance, one value each.
        unsafe { f3::fmi3GetFloat64(self.c, &TIME, 1, &mut t, 1) };
        self.messages();
        t
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { f3::fmi3FreeInstance(self.c) }
    }
}

#[derive(Clone, Debug)]
enum Op {
    Get(Vec<u32>, i8),
    Set(Vec<(u32, f64)>, i8),
    /// From the FMU's time plus `dt`, of size `h`; `outs` picks plain or bad outputs.
    Step {
        dt: f64,
        h: f64,
        outs: u8,
    },
    Terminate,
    Reset,
    Init(Option<f64>),
    /// Reset, then initialise without a stop time (back to Step Mode after a refusal).
    Recover,
}

/// What a call gave: its status, the values or outputs it wrote, and the messages.
type Answer = (i32, Vec<u64>, Vec<(String, String)>);

fn elements(vrs: &[u32]) -> usize {
    vrs.iter()
        .map(|v| if *v == VR_A || *v == VR_Y { 3 } else { 1 })
        .sum()
}

fn apply(i: &Inst, op: &Op, now: f64) -> Answer {
    let (status, out) = match op {
        Op::Get(vrs, off) => {
            let n = (elements(vrs) as isize + *off as isize).max(0) as usize;
            let mut out = vec![-7.0f64; n.max(1)];
            // SAFETY: `vrs` and `out` have at least the lengths passed.
            let s =
                unsafe { f3::fmi3GetFloat64(i.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), n) };
            (s, out.iter().map(|v| v.to_bits()).collect())
        }
        Op::Set(pairs, off) => {
            let vrs: Vec<u32> = pairs.iter().map(|p| p.0).collect();
            // Each array's value reference stands for its three elements.
            let mut values = Vec::new();
            for (vr, v) in pairs {
                let k = if *vr == VR_A || *vr == VR_Y { 3 } else { 1 };
                values.extend((0..k).map(|j| v + j as f64));
            }
            let n = (values.len() as isize + *off as isize).max(0) as usize;
            values.resize(n.max(values.len()), 0.5);
            // SAFETY: `vrs` and `values` have at least the lengths passed.
            let s = unsafe { f3::fmi3SetFloat64(i.c, vrs.as_ptr(), vrs.len(), values.as_ptr(), n) };
            (s, Vec::new())
        }
        Op::Step { dt, h, outs } => {
            let (mut e, mut t, mut r, mut l) = ([9u8; 2], 9u8, 9u8, [f64::NAN; 2]);
            let (pe, pt, pr, pl): (*mut u8, *mut u8, *mut u8, *mut f64) = match outs {
                0 => (e.as_mut_ptr(), &mut t, &mut r, l.as_mut_ptr()),
                1 => (ptr::null_mut(), &mut t, &mut r, l.as_mut_ptr()),
                2 => (e.as_mut_ptr(), e.as_mut_ptr(), &mut r, l.as_mut_ptr()),
                3 => (
                    l.as_mut_ptr().cast::<u8>().wrapping_add(3),
                    &mut t,
                    &mut r,
                    l.as_mut_ptr(),
                ),
                4 => (e.as_mut_ptr(), &mut t, &mut r, ptr::null_mut()),
                _ => (
                    e.as_mut_ptr(),
                    &mut t,
                    &mut r,
                    e.as_mut_ptr().wrapping_add(1).cast::<f64>(),
                ),
            };
            // SAFETY: every non-NULL pointer points into a live local of at least its size
            // (the misaligned and overlapping ones on purpose: the FMU must refuse them before
            // writing, or write within the locals).
            let s = unsafe { f3::fmi3DoStep(i.c, now + dt, *h, 1, pe, pt, pr, pl) };
            let mut w: Vec<u64> = e.iter().map(|b| *b as u64).collect();
            w.extend([t as u64, r as u64, l[0].to_bits(), l[1].to_bits()]);
            (s, w)
        }
        // SAFETY: a live instance.
        Op::Terminate => (unsafe { f3::fmi3Terminate(i.c) }, Vec::new()),
        // SAFETY: a live instance.
        Op::Reset => (unsafe { f3::fmi3Reset(i.c) }, Vec::new()),
        Op::Init(stop) => (i.init(*stop), Vec::new()),
        Op::Recover => {
            // SAFETY: a live instance.
            let r = unsafe { f3::fmi3Reset(i.c) };
            (r.max(i.init(None)), Vec::new())
        }
    };
    (status, out, i.messages())
}

const H: f64 = 1.0 / 12800.0;

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        24 => -3.0..3.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        3 => (1u8..5).prop_map(f64::from),
    ]
}

fn any_vr() -> impl Strategy<Value = u32> {
    prop_oneof![
        16 => Just(VR_A),
        12 => Just(VR_Y),
        8 => Just(VR_X),
        8 => Just(VR_U),
        1 => Just(VR_K),
        3 => Just(VR_FAULT),
        1 => Just(11u32),
        1 => Just(22u32),
        1 => Just(99u32),
        2 => Just(TIME),
    ]
}

fn any_op() -> impl Strategy<Value = Op> {
    let off = prop_oneof![24 => Just(0i8), 1 => Just(-1i8), 1 => Just(1i8)];
    prop_oneof![
        6 => (
            prop_oneof![24 => Just(0.0), 1 => Just(1e-3), 1 => any_f64()],
            prop_oneof![24 => Just(H), 1 => Just(0.5), 1 => any_f64()],
            prop_oneof![20 => Just(0u8), 1 => 1u8..6],
        )
            .prop_map(|(dt, h, outs)| Op::Step { dt, h, outs }),
        4 => (prop::collection::vec(any_vr(), 0..4), off.clone()).prop_map(|(v, o)| Op::Get(v, o)),
        4 => (prop::collection::vec((any_vr(), any_f64()), 0..3), off)
            .prop_map(|(p, o)| Op::Set(p, o)),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        1 => prop_oneof![Just(None), Just(Some(0.002))].prop_map(Op::Init),
        2 => Just(Op::Recover),
    ]
}

static SERIAL: Mutex<()> = Mutex::new(());

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn the_fmi3_fast_paths_answer_as_the_checked_path(
        stop in prop_oneof![Just(None), Just(Some(0.002)), Just(Some(H))],
        ops in prop::collection::vec(any_op(), 1..40),
    ) {
        let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
        let fast = Inst::new(false, stop);
        let checked = Inst::new(true, stop);
        fast.messages();
        checked.messages();
        for (k, op) in ops.iter().enumerate() {
            let (ta, tb) = (fast.time(), checked.time());
            prop_assert_eq!(ta.to_bits(), tb.to_bits(), "time before call {}", k);
            let a = apply(&fast, op, ta);
            let b = apply(&checked, op, ta);
            prop_assert_eq!(&a, &b, "call {} ({:?}) of {:?}", k, op, ops);
        }
        // The states at the end: the same answer to a step and a read.
        let probe = Op::Step { dt: 0.0, h: H, outs: 0 };
        let (ta, tb) = (fast.time(), checked.time());
        prop_assert_eq!(apply(&fast, &probe, ta), apply(&checked, &probe, tb));
        let read = Op::Get(vec![VR_X, VR_Y], 0);
        prop_assert_eq!(apply(&fast, &read, ta), apply(&checked, &read, tb));
    }
}

/// The sequences reach the fast paths: an array read and set and a step succeed with calls not
/// traced, and the values are the model's.
#[test]
fn arrays_go_through_the_fast_paths() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let i = Inst::new(false, None);
    let vrs = [VR_U, VR_A];
    let values = [0.5, 1.0, 2.0, 3.0];
    // SAFETY: the arrays have the lengths passed.
    let status = unsafe { f3::fmi3SetFloat64(i.c, vrs.as_ptr(), 2, values.as_ptr(), 4) };
    assert_eq!(status, 0);
    let mut y = [0.0; 4];
    let get = [VR_Y, VR_X];
    // SAFETY: as above.
    let status = unsafe { f3::fmi3GetFloat64(i.c, get.as_ptr(), 2, y.as_mut_ptr(), 4) };
    assert_eq!(status, 0);
    assert_eq!(y, [2.5, 4.5, 6.5, 1.0]);
    let (mut e, mut t, mut r, mut l) = (9u8, 9u8, 9u8, 0.0);
    // SAFETY: four distinct locals.
    let status = unsafe { f3::fmi3DoStep(i.c, 0.0, H, 1, &mut e, &mut t, &mut r, &mut l) };
    assert_eq!(status, 0);
    assert_eq!((e, t, r, l), (0, 0, 0, H));
    // The same list again (kept), and a list of another length for the same references.
    // SAFETY: as above.
    let status = unsafe { f3::fmi3GetFloat64(i.c, get.as_ptr(), 2, y.as_mut_ptr(), 4) };
    assert_eq!(status, 0);
    assert_eq!(y[3], 1.0 + H * (0.5 - 1.0));
    // SAFETY: as above; nValues 3 for four elements is refused.
    let status = unsafe { f3::fmi3GetFloat64(i.c, get.as_ptr(), 2, y.as_mut_ptr(), 3) };
    assert_eq!(status, 3);
    assert!(i.messages().iter().any(|(_, m)| m.contains("nValues = 3")));
    // Refused: the instance is in Error; Reset and initialise again, then a step the model
    // ends half way asking to terminate: Discard, and the outputs say so.
    // SAFETY: a live instance.
    assert_eq!(unsafe { f3::fmi3Reset(i.c) }, 0);
    assert_eq!(i.init(None), 0);
    // SAFETY: one value reference, one value.
    assert_eq!(unsafe { f3::fmi3SetFloat64(i.c, &VR_FAULT, 1, &2.0, 1) }, 0);
    let (mut e, mut t, mut r, mut l) = (9u8, 9u8, 9u8, 0.0);
    // SAFETY: four distinct locals.
    let status = unsafe { f3::fmi3DoStep(i.c, 0.0, H, 1, &mut e, &mut t, &mut r, &mut l) };
    assert_eq!(status, 2);
    assert_eq!((e, t, r, l), (0, 1, 0, H / 2.0));
}
