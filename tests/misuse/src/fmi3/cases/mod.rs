//! The FMI 3.0 case catalogue, generated from the FMU's FMI 3.0 model description, and the
//! helpers the cases share: driving an instance into a state, a deterministic run compared bit
//! for bit, and the rule where the standard gives no answer.
//!
//! Every case states what FMI 3.0 requires (its `spec`, printed by `--list`) and checks the
//! status **and** `logMessage`: a non-OK status needs a message with that status (Discard: when
//! `loggingOn` was true), every message carries the instance's environment, a category, a
//! status that is an `fmi3Status`, and FMI 3.0's escapes (a literal `#` as `##`; an importer
//! text with `#` quoted unescaped is a failure): [`super::harness::check_records`]. Every case
//! name starts with `fmi3/`.

mod api;
mod cross;
mod fmu_state;
mod instantiate;
mod robustness;
mod state_machine;
mod stepping;
mod values;

use model_description::fmi3::Causality;

use super::harness::{Base3, Inst3, Start3, State3, Target3, ERROR};

/// What a case may use: the FMU under test and, when given, another FMI 3.0 FMU (for foreign
/// instances, states and serialised states).
pub struct Ctx3<'a> {
    pub t: &'a Target3,
    pub other: Option<&'a Target3>,
}

pub type Run3 = Box<dyn Fn(&Ctx3) -> Result<(), String>>;

pub struct Case3 {
    pub name: String,
    pub spec: String,
    pub run: Run3,
}

fn case(
    name: impl Into<String>,
    spec: impl Into<String>,
    run: impl Fn(&Ctx3) -> Result<(), String> + 'static,
) -> Case3 {
    Case3 {
        name: format!("fmi3/{}", name.into()),
        spec: spec.into(),
        run: Box::new(run),
    }
}

/// Every FMI 3.0 case for `t` (the foreign-FMU cases only when `other` is given). The list
/// depends only on the model descriptions, so a child process rebuilds the same list.
pub fn all(t: &Target3, other: Option<&Target3>) -> Vec<Case3> {
    let mut v = Vec::new();
    api::cases(t, other.is_some(), &mut v);
    instantiate::cases(t, other.is_some(), &mut v);
    state_machine::cases(t, &mut v);
    values::cases(t, &mut v);
    stepping::cases(t, &mut v);
    fmu_state::cases(t, other.is_some(), &mut v);
    robustness::cases(t, &mut v);
    cross::cases(t, &mut v);
    v
}

/// A `Result` check with a message.
macro_rules! ensure {
    ($cond:expr, $($fmt:tt)*) => {
        if !$cond {
            return Err(format!($($fmt)*));
        }
    };
}
pub(crate) use ensure;

/// Drives a fresh instance into `state` with correct calls; returns the FMU time reached.
/// Terminated-after-error is reached from Step Mode by `fmi3DoStep` with a negative step,
/// which must return `fmi3Error`.
pub fn drive(inst: &Inst3, state: State3) -> Result<f64, String> {
    let h = inst.t.step;
    if state == State3::Instantiated {
        return Ok(0.0);
    }
    inst.ok("fmi3EnterInitializationMode", inst.enter(None, 0.0, None))?;
    if state == State3::InitializationMode {
        return Ok(0.0);
    }
    inst.ok("fmi3ExitInitializationMode", inst.exit())?;
    let (s, out) = inst.do_step(0.0, h);
    inst.ok("fmi3DoStep", s)?;
    out.check("fmi3DoStep")?;
    match state {
        State3::StepMode => Ok(h),
        State3::Terminated => {
            inst.ok("fmi3Terminate", inst.terminate())?;
            Ok(h)
        }
        State3::TerminatedAfterError => {
            inst.expect("fmi3DoStep(h = -1)", inst.step(h, -1.0), &[ERROR])?;
            Ok(h)
        }
        State3::Instantiated | State3::InitializationMode => unreachable!(),
    }
}

/// Reads every Float64 output and fails on a non-finite value: after a successful call a NaN
/// or infinite output is a silently wrong number.
pub fn outputs_finite(inst: &Inst3, after: &str) -> Result<(), String> {
    let outs = inst
        .t
        .vars_where(|v| v.base == Base3::Float64 && v.causality == Causality::Output);
    let vrs: Vec<u32> = outs.iter().map(|v| v.vr).collect();
    let (s, x) = inst.get_f64(&vrs);
    inst.ok("fmi3GetFloat64(outputs)", s)?;
    // every element (an array output has n)
    ensure!(
        x.iter().all(|x| x.is_finite()),
        "an output element is not finite after {after} returned success: {x:?}"
    );
    for (v, x) in outs.iter().zip(&x) {
        ensure!(
            x.is_finite(),
            "output {} = {x} after {after} returned success: a non-finite result must be refused with fmi3Error/fmi3Discard and a message",
            v.name
        );
    }
    Ok(())
}

/// The input values of step `k`: start value (or 1 where it is 0 or absent) times
/// `1 + 0.05 sin(…)`, different per input and per seed (as the FMI 2.0 suite's).
pub fn input_values(t: &Target3, seed: u32, k: usize) -> (Vec<u32>, Vec<f64>) {
    let inputs = t.vars_where(|v| v.base == Base3::Float64 && v.causality == Causality::Input);
    let mut vrs = Vec::new();
    let mut xs = Vec::new();
    for (j, v) in inputs.iter().enumerate() {
        let base = match v.start {
            Some(Start3::Float64(x)) if x != 0.0 && x.is_finite() => x,
            _ => 1.0,
        };
        let phase = 0.013 * (k as f64) * (j as f64 + 1.0) + f64::from(seed) * 0.7;
        vrs.push(v.vr);
        xs.push(base * (1.0 + 0.05 * phase.sin() + 0.01 * f64::from(seed % 7)));
    }
    (vrs, xs)
}

/// Every Float64 and Int32 output, as bits.
pub fn output_bits(inst: &Inst3, out: &mut Vec<u64>) -> Result<(), String> {
    let t = inst.t;
    let (s, x) = inst.get_f64(&t.vrs(Base3::Float64, Causality::Output));
    inst.ok("fmi3GetFloat64(outputs)", s)?;
    out.extend(x.iter().map(|x| x.to_bits()));
    let (s, x) = inst.get_i32(&t.vrs(Base3::Int32, Causality::Output));
    inst.ok("fmi3GetInt32(outputs)", s)?;
    out.extend(x.iter().map(|x| u64::from(*x as u32)));
    Ok(())
}

/// A deterministic run from Instantiated: the inputs of step 0, initialisation at 0, `steps`
/// steps of the FMU's step with the inputs of each; every output after every step as bits.
pub fn run(inst: &Inst3, seed: u32, steps: usize) -> Result<Vec<u64>, String> {
    let t = inst.t;
    let (vrs, xs) = input_values(t, seed, 0);
    inst.ok("fmi3SetFloat64(inputs)", inst.set_f64(&vrs, &xs))?;
    inst.ok("fmi3EnterInitializationMode", inst.enter(None, 0.0, None))?;
    inst.ok("fmi3ExitInitializationMode", inst.exit())?;
    let mut bits = Vec::new();
    let mut time = 0.0;
    for k in 0..steps {
        step_k(inst, seed, k, &mut time, &mut bits)?;
    }
    Ok(bits)
}

/// Step `k` at `*time`: inputs, `fmi3DoStep`, outputs recorded; advances `*time`.
pub fn step_k(
    inst: &Inst3,
    seed: u32,
    k: usize,
    time: &mut f64,
    bits: &mut Vec<u64>,
) -> Result<(), String> {
    let (vrs, xs) = input_values(inst.t, seed, k);
    inst.ok("fmi3SetFloat64(inputs)", inst.set_f64(&vrs, &xs))?;
    let (s, out) = inst.do_step(*time, inst.t.step);
    inst.ok(&format!("fmi3DoStep(t = {time})"), s)?;
    out.check("fmi3DoStep")?;
    *time += inst.t.step;
    output_bits(inst, bits)
}

/// The first difference of two recorded runs.
pub fn same_bits(what: &str, a: &[u64], b: &[u64]) -> Result<(), String> {
    ensure!(
        a.len() == b.len(),
        "{what}: {} recorded values against {}",
        b.len(),
        a.len()
    );
    if let Some(i) = a.iter().zip(b).position(|(x, y)| x != y) {
        return Err(format!(
            "{what}: value #{i} differs: {:?} against {:?}",
            f64::from_bits(b[i]),
            f64::from_bits(a[i])
        ));
    }
    Ok(())
}

/// The FMU's serialised state now (a state got, serialised, freed).
pub fn serialized_now(inst: &Inst3) -> Result<Vec<u8>, String> {
    let mut s = std::ptr::null_mut();
    inst.ok("fmi3GetFMUState", inst.get_state(&mut s))?;
    let bytes = inst.serialize(s);
    inst.ok("fmi3FreeFMUState", inst.free_state(&mut s))?;
    bytes
}

/// A case body that runs only where the FMU declares what it tests.
fn when(
    declared: fn(&Target3) -> bool,
    body: impl Fn(&Ctx3) -> Result<(), String> + 'static,
) -> impl Fn(&Ctx3) -> Result<(), String> + 'static {
    move |cx| if declared(cx.t) { body(cx) } else { Ok(()) }
}

/// FMU states can be got, set and serialised.
fn serializable(t: &Target3) -> bool {
    t.cs.can_get_and_set_fmu_state && t.cs.can_serialize_fmu_state
}
