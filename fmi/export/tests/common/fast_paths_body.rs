// The body of `fast_paths.rs` and `fast_paths_refusing.rs` (included by both, after each
// exports its model as `Model`): the random sequences and the idle-word test.
fn api() -> Api {
    api_from!(crate)
}

/// One call of a sequence.
#[derive(Clone, Debug)]
enum Op {
    /// `fmi2DoStep` from the FMU's time plus `dt`, of size `h`.
    Step {
        dt: f64,
        h: f64,
    },
    /// `fmi2GetReal` of these value references.
    Get(Vec<u32>),
    /// `fmi2SetReal` of these pairs.
    Set(Vec<(u32, f64)>),
    /// `fmi2GetReal` of these value references from the instance's kept arrays: the same
    /// addresses at every such call, other contents and lengths (the layer remembers the
    /// arrays it accepted last, `PlainSeen`).
    GetKept(Vec<u32>),
    /// `fmi2SetReal` of these pairs from the kept arrays.
    SetKept(Vec<(u32, f64)>),
    /// `fmi2GetReal` / `fmi2SetReal` with bad arrays (`kind` picks which).
    BadArrays(u8),
    /// `fmi2SetInteger(fault, f)`: the test model's injected faults.
    Fault(i32),
    Terminate,
    Reset,
    /// After a Reset: set up (with a stop time if `Some`), enter and exit.
    Init(Option<f64>),
}

const H: f64 = 1.0 / 12800.0;

/// The length of an instance's kept arrays ([`Op::GetKept`]).
const KEPT: usize = 5;

/// The arrays of one instance's [`Op::GetKept`] and [`Op::SetKept`], at fixed addresses
/// (and some of [`Op::BadArrays`]': `vrs` 8-aligned, so that a `value[]` inside it can be
/// aligned).
#[derive(Default)]
#[repr(C, align(8))]
struct Kept {
    vrs: [u32; KEPT],
    values: [f64; KEPT],
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -10.0..10.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(5e-324),
        1 => Just(f64::MAX),
    ]
}

fn any_vr() -> impl Strategy<Value = u32> {
    // 0..=7 are the Real variables (x, k, x0, u, gain, y, c, der_x); 8 and 1000 are not.
    prop_oneof![8 => 0u32..8, 1 => Just(8u32), 1 => Just(1000u32)]
}

fn any_op() -> impl Strategy<Value = Op> {
    prop_oneof![
        6 => (
            prop_oneof![6 => Just(0.0), 1 => Just(1e-12), 1 => Just(1e-3), 1 => Just(-H), 1 => any_f64()],
            prop_oneof![6 => Just(H), 1 => Just(1.0), 2 => any_f64()],
        )
            .prop_map(|(dt, h)| Op::Step { dt, h }),
        4 => prop::collection::vec(any_vr(), 0..5).prop_map(Op::Get),
        4 => prop::collection::vec((any_vr(), any_f64()), 0..4).prop_map(Op::Set),
        3 => prop::collection::vec(any_vr(), 0..KEPT).prop_map(Op::GetKept),
        3 => prop::collection::vec((any_vr(), any_f64()), 0..KEPT).prop_map(Op::SetKept),
        2 => (0u8..9).prop_map(Op::BadArrays),
        1 => prop_oneof![Just(0), Just(2), Just(3), Just(4), Just(5), Just(7), Just(8), Just(1)]
            .prop_map(Op::Fault),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        1 => prop_oneof![Just(None), Just(Some(0.01)), Just(Some(H))].prop_map(Op::Init),
    ]
}

/// What a call gave: its status, the values it wrote (only when it succeeded) and the
/// messages it logged, the per-call trace left out.
#[derive(Debug, PartialEq)]
struct Seen {
    status: fmi2Status,
    values: Vec<u64>,
    log: Vec<(i32, Option<String>, Option<String>)>,
}

/// The FMU's time: `fmi2GetRealStatus(fmi2LastSuccessfulTime)` (NaN when refused).
fn time_of(f: &Fmu) -> f64 {
    let (s, t) = f.real_status(2);
    if s == fmi2OK {
        t
    } else {
        f64::NAN
    }
}

fn apply(f: &Fmu, op: &Op, now: f64, kept: &mut Kept) -> Seen {
    let mut values = Vec::new();
    let status = match op {
        Op::Step { dt, h } => f.step(now + dt, *h),
        Op::Get(vrs) => {
            let (s, v) = f.get_reals(vrs);
            if s <= fmi2Warning {
                values = v.iter().map(|x| x.to_bits()).collect();
            }
            s
        }
        Op::Set(pairs) => {
            let (vrs, vals): (Vec<u32>, Vec<f64>) = pairs.iter().copied().unzip();
            f.set_reals(&vrs, &vals)
        }
        Op::GetKept(vrs) => {
            let n = vrs.len();
            kept.vrs[..n].copy_from_slice(vrs);
            kept.values = [f64::NAN; KEPT];
            // SAFETY: the kept arrays hold `n` elements each and do not overlap.
            let s = unsafe {
                (f.api.get_real)(f.c, kept.vrs.as_ptr(), n, kept.values.as_mut_ptr())
            };
            if s <= fmi2Warning {
                values = kept.values[..n].iter().map(|x| x.to_bits()).collect();
            }
            s
        }
        Op::SetKept(pairs) => {
            let n = pairs.len();
            for (k, &(vr, v)) in pairs.iter().enumerate() {
                (kept.vrs[k], kept.values[k]) = (vr, v);
            }
            // SAFETY: as for `GetKept`.
            unsafe { (f.api.set_real)(f.c, kept.vrs.as_ptr(), n, kept.values.as_ptr()) }
        }
        Op::BadArrays(kind) => bad_arrays(f, *kind, kept),
        Op::Fault(code) => f.set_integer(VR_FAULT, *code),
        Op::Terminate => f.terminate(),
        Op::Reset => f.reset(),
        Op::Init(stop) => {
            let s = f.setup(0.0, *stop);
            if s != fmi2OK {
                s
            } else if f.enter() != fmi2OK {
                fmi2Error
            } else {
                f.exit()
            }
        }
    };
    let log = f
        .log
        .take()
        .into_iter()
        .filter(|r| r.category.as_deref() != Some("logCalls"))
        .map(|r| (r.status, r.category, r.message))
        .collect();
    Seen {
        status,
        values,
        log,
    }
}

/// A getter or setter with arrays the layer must refuse (or, `nvr = 0`, accept) before it
/// touches them; kinds 6 to 8 in the instance's kept arrays, whose addresses recur: a plain
/// pair (`value[]` in `vr[]`'s upper half, one element), the same addresses with a length at
/// which they overlap, and the same `vr[]` with a NULL `value[]`.
fn bad_arrays(f: &Fmu, kind: u8, kept: &mut Kept) -> fmi2Status {
    let mut buf = [0u64; 4];
    let vr = [VR_X, VR_U];
    let base = buf.as_mut_ptr() as *mut u8;
    let kept_vrs = kept.vrs.as_mut_ptr();
    // SAFETY: every pointer below is either valid for the length passed or one the layer
    // refuses before any access (NULL with a length, misaligned, overlapping): that is what
    // is tested. `buf` and `kept` outlive the calls; `kept.vrs` is 8-aligned and holds 20
    // bytes, so one f64 at its byte 8 is inside it.
    unsafe {
        match kind {
            0 => (f.api.get_real)(f.c, ptr::null(), 2, buf.as_mut_ptr() as *mut f64),
            1 => (f.api.get_real)(f.c, vr.as_ptr(), 2, ptr::null_mut()),
            2 => (f.api.get_real)(f.c, vr.as_ptr(), 2, base.add(1) as *mut f64),
            // value[] overlapping vr[]: both in `buf`.
            3 => {
                let vrs = base as *mut u32;
                *vrs = VR_X;
                *vrs.add(1) = VR_U;
                (f.api.get_real)(f.c, vrs, 2, base as *mut f64)
            }
            4 => (f.api.set_real)(
                f.c,
                base.add(2) as *const u32,
                1,
                buf.as_ptr() as *const f64,
            ),
            6 => {
                *kept_vrs = VR_X;
                (f.api.get_real)(f.c, kept_vrs, 1, kept_vrs.add(2) as *mut f64)
            }
            7 => (f.api.get_real)(f.c, kept_vrs, 3, kept_vrs.add(2) as *mut f64),
            8 => (f.api.get_real)(f.c, kept_vrs, 2, ptr::null_mut()),
            _ => (f.api.get_real)(f.c, ptr::null(), 0, ptr::null_mut()),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn the_fast_paths_answer_as_the_checked_path(
        stop in prop_oneof![Just(None), Just(Some(0.002)), Just(Some(H))],
        ops in prop::collection::vec(any_op(), 1..40),
    ) {
        let api = api();
        let fast = Fmu::new(&api);
        let checked = Fmu::new(&api);
        let (mut kept_fast, mut kept_checked) = (Box::<Kept>::default(), Box::<Kept>::default());
        // `logCalls` on: every call takes the checked path.
        prop_assert_eq!(checked.debug_logging(true, &["logCalls"]), fmi2OK);
        for f in [&fast, &checked] {
            prop_assert_eq!(f.setup(0.0, stop), fmi2OK);
            prop_assert_eq!(f.enter(), fmi2OK);
            prop_assert_eq!(f.exit(), fmi2OK);
            f.log.take();
        }
        for (k, op) in ops.iter().enumerate() {
            // The FMU's time, read from both (a state that refuses the inquiry gives NaN);
            // the inquiry's own messages are not the call's.
            let (ta, tb) = (time_of(&fast), time_of(&checked));
            prop_assert_eq!(ta.to_bits(), tb.to_bits(), "time before call {}", k);
            fast.log.take();
            checked.log.take();
            let a = apply(&fast, op, ta, &mut kept_fast);
            let b = apply(&checked, op, ta, &mut kept_checked);
            if panicked_before_the_refusal(op, &a, &b) {
                // The one documented difference of `REFUSES_UNKNOWN_REALS`; both instances
                // are unusable from here (Fatal, Error).
                return Ok(());
            }
            prop_assert_eq!(&a, &b, "call {} ({:?}) of {:?}", k, op, ops);
            // The busy word's idle value agrees with the state and trace after every call.
            for f in [&fast, &checked] {
                let (word, state) = idle_word(f).expect("a live, idle instance");
                prop_assert_eq!(word, state, "idle word after call {} ({:?})", k, op);
            }
        }
        // The states at the end: the same refusal of a call no state allows names it.
        prop_assert_eq!(fast.probe_state(), checked.probe_state());
    }
}

/// The one difference `Fmi2Model::REFUSES_UNKNOWN_REALS` allows: an `fmi2GetReal` whose
/// list holds a value reference the model panics for (the injected fault) before an unknown
/// one is Fatal on the fast path, which leaves the check to the model, where the checked path
/// refuses the unknown one first (Error).
fn panicked_before_the_refusal(op: &Op, fast: &Seen, checked: &Seen) -> bool {
    let said = |s: &Seen, what: &str| {
        s.log
            .iter()
            .any(|(_, _, m)| m.as_deref().is_some_and(|m| m.contains(what)))
    };
    <Model as fmi_export::Fmi2Model>::REFUSES_UNKNOWN_REALS
        && matches!(op, Op::Get(_) | Op::GetKept(_))
        && fast.status == fmi2Fatal
        && said(fast, "injected panic in get_real")
        && checked.status == fmi2Error
        && said(checked, "unknown Real value reference")
}

/// The sequences reach the fast paths at all: with `logCalls` off an ordinary step and value
/// call succeed, and with it on the trace shows they went through the checked path.
#[test]
fn the_two_instances_take_different_paths() {
    let api = api();
    let f = Fmu::ready(&api);
    assert_eq!(f.step(0.0, H), fmi2OK);
    assert_eq!(f.set_reals(&[VR_U], &[0.5]), fmi2OK);
    assert_eq!(f.get_reals(&[VR_X, VR_Y]).0, fmi2OK);
    assert!(!f.log.contains("fmi2DoStep (state"));
    assert_eq!(f.debug_logging(true, &["logCalls"]), fmi2OK);
    assert_eq!(f.step(H, H), fmi2OK);
    assert!(f.log.contains("fmi2DoStep"), "{:?}", f.log.messages());
    // And off again: the fast paths serve the instance once more (the busy word's idle value
    // follows the trace setting both ways).
    assert_eq!(f.debug_logging(false, &[]), fmi2OK);
    f.log.take();
    assert_eq!(f.step(2.0 * H, H), fmi2OK);
    assert_eq!(f.get_reals(&[VR_X]).0, fmi2OK);
    assert!(f.log.take().is_empty());
}

/// `raw::debug_fast_ready` of `f`: (the idle word says ready, the state says ready).
fn idle_word(f: &Fmu) -> Option<(bool, bool)> {
    // SAFETY: a live instance of this model.
    unsafe { fmi_export::raw::debug_fast_ready::<Model>(f.c) }
}

/// The busy word's idle value (`raw::debug_fast_ready`) follows the state and the call trace:
/// ready only in *stepComplete* with calls not traced, and again after every change back.
#[test]
fn the_idle_word_follows_the_state_and_the_trace() {
    let api = api();
    let f = Fmu::new(&api);
    let ready = || {
        let (word, state) = idle_word(&f)?;
        assert_eq!(word, state, "the idle word is stale");
        Some(word)
    };
    assert_eq!(ready(), Some(false), "instantiated");
    assert_eq!(f.setup(0.0, None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(ready(), Some(false), "initialization mode");
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(ready(), Some(true), "step complete");
    assert_eq!(f.step(0.0, H), fmi2OK);
    assert_eq!(ready(), Some(true), "after a fast step");
    assert_eq!(f.debug_logging(true, &["logCalls"]), fmi2OK);
    assert_eq!(ready(), Some(false), "calls traced");
    assert_eq!(f.debug_logging(false, &[]), fmi2OK);
    assert_eq!(ready(), Some(true), "trace off");
    // A step off the FMU's time: refused, the instance in Error.
    assert_eq!(f.step(1.0, H), fmi2Error);
    assert_eq!(ready(), Some(false), "error");
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(ready(), Some(false), "after reset");
    assert_eq!(f.setup(0.0, None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(ready(), Some(true), "initialised again");
    // SAFETY: NULL is refused.
    let null = unsafe {
        fmi_export::raw::debug_fast_ready::<Model>(ptr::null_mut())
    };
    assert_eq!(null, None);
}
