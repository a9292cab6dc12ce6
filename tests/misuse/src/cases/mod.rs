//! The case catalogue, generated from the FMU's model description, and the helpers the cases
//! share: driving an instance into a state, a deterministic run whose outputs are compared bit
//! for bit, and the rule for values the standard gives no answer to.
//!
//! Every case states what FMI 2.0 requires (its `spec`, printed by `--list`) and checks the
//! status **and** the logger: a non-OK status needs a message with that status (Discard: when
//! `loggingOn` was true), and every logger call must carry the instance's environment and
//! exact name, and no text of the importer (instance name, string values, categories) may be
//! used as the printf format ([`crate::harness::logger::check_records`]).

mod api;
mod fmu_state;
mod instances;
mod instantiate;
mod logger;
mod reset;
mod state_machine;
mod stepping;
mod values;

use crate::harness::{Base, Inst, Start, State, Target, ERROR, OK, WARNING};

/// What a case may use: the FMU under test and, when given, another FMU (for foreign
/// components, states and serialised states).
pub struct Ctx<'a> {
    pub t: &'a Target,
    pub other: Option<&'a Target>,
}

pub type Run = Box<dyn Fn(&Ctx) -> Result<(), String>>;

pub struct Case {
    pub name: String,
    /// What the standard (or, where it is silent, the project's rule) requires.
    pub spec: String,
    pub run: Run,
}

fn case(
    name: impl Into<String>,
    spec: impl Into<String>,
    run: impl Fn(&Ctx) -> Result<(), String> + 'static,
) -> Case {
    Case {
        name: name.into(),
        spec: spec.into(),
        run: Box::new(run),
    }
}

/// Every case for `t` (the foreign-FMU cases only when `other` is given). The list depends only
/// on the model descriptions, so a child process rebuilds the same list and finds its case by
/// name.
pub fn all(t: &Target, other: Option<&Target>) -> Vec<Case> {
    let mut v = Vec::new();
    api::cases(t, other.is_some(), &mut v);
    instantiate::cases(t, other.is_some(), &mut v);
    state_machine::cases(t, &mut v);
    values::cases(t, &mut v);
    stepping::cases(t, &mut v);
    fmu_state::cases(t, other.is_some(), &mut v);
    reset::cases(t, &mut v);
    instances::cases(t, &mut v);
    logger::cases(t, &mut v);
    v
}

// ----- shared helpers ----------------------------------------------------------------------------

/// A case that drives a fresh instance into `state` and requires `call` to be refused there:
/// fmi2Error with a message.
fn refused(
    name: impl Into<String>,
    spec: impl Into<String>,
    state: State,
    what: impl Into<String>,
    call: impl Fn(&Inst) -> i32 + 'static,
) -> Case {
    let what = what.into();
    case(name, spec, move |cx| {
        let i = Inst::new(cx.t, "refused")?;
        drive(&i, state)?;
        i.expect(&what, call(&i), &[ERROR])?;
        Ok(())
    })
}

/// A case body that runs only where the FMU declares what it tests (`declared`, e.g. the
/// capability flag); elsewhere there is nothing to check.
fn when(
    declared: fn(&Target) -> bool,
    body: impl Fn(&Ctx) -> Result<(), String> + 'static,
) -> impl Fn(&Ctx) -> Result<(), String> + 'static {
    move |cx| if declared(cx.t) { body(cx) } else { Ok(()) }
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
/// *error* is reached from *stepComplete* by `fmi2DoStep` with a negative step, which must
/// return `fmi2Error`.
pub fn drive(inst: &Inst, state: State) -> Result<f64, String> {
    let h = inst.t.step;
    if state == State::Instantiated {
        return Ok(0.0);
    }
    inst.ok("fmi2SetupExperiment", inst.setup(None, 0.0, None))?;
    inst.ok("fmi2EnterInitializationMode", inst.enter())?;
    if state == State::InitializationMode {
        return Ok(0.0);
    }
    inst.ok("fmi2ExitInitializationMode", inst.exit())?;
    inst.ok("fmi2DoStep", inst.do_step(0.0, h))?;
    match state {
        State::StepComplete => Ok(h),
        State::Terminated => {
            inst.ok("fmi2Terminate", inst.terminate())?;
            Ok(h)
        }
        State::Error => {
            inst.expect("fmi2DoStep(h = -1)", inst.do_step(h, -1.0), &[ERROR])?;
            Ok(h)
        }
        State::Instantiated | State::InitializationMode => unreachable!(),
    }
}

/// Drives a fresh instance into *stepComplete* and takes `n` more steps of the FMU's step size;
/// returns the FMU time reached.
pub fn stepped(inst: &Inst, n: usize) -> Result<f64, String> {
    let h = inst.t.step;
    let mut t = drive(inst, State::StepComplete)?;
    for _ in 0..n {
        inst.ok("fmi2DoStep", inst.do_step(t, h))?;
        t += h;
    }
    Ok(t)
}

/// Reads every Real output and fails on a non-finite value: after a successful call a NaN or
/// infinite output is a silently wrong number.
pub fn outputs_finite(inst: &Inst, after: &str) -> Result<(), String> {
    let outs = inst.t.vars_where(|v| {
        v.base == Base::Real && v.causality == model_description::Causality::Output
    });
    let vrs: Vec<u32> = outs.iter().map(|v| v.vr).collect();
    let (s, x) = inst.get_real(&vrs);
    inst.ok("fmi2GetReal(outputs)", s)?;
    for (v, x) in outs.iter().zip(&x) {
        ensure!(
            x.is_finite(),
            "output {} = {x} after {after} returned success: a non-finite result must be refused with fmi2Error/fmi2Discard and a message",
            v.name
        );
    }
    Ok(())
}

/// The outcome of a sequence of calls of which any may refuse.
#[derive(Debug, PartialEq, Eq)]
pub enum Flow {
    /// Every call succeeded (and outputs stayed finite).
    Accepted,
    /// A call returned fmi2Error or fmi2Discard with a message.
    Refused(String),
}

/// The rule where the standard defines no answer (NaN parameters, absurd step sizes, …): each
/// call either succeeds (`fmi2OK`, or `fmi2Warning` with a message) or refuses (`fmi2Error`, or
/// `fmi2Discard` where the standard defines it, with a message) — never `fmi2Fatal`, never a
/// crash — and after every successful `fmi2DoStep` every Real output is finite. The first
/// refusal ends the sequence.
pub struct Tolerant<'a, 'i> {
    pub inst: &'a Inst<'i>,
    refused: Option<String>,
}

impl<'a, 'i> Tolerant<'a, 'i> {
    pub fn new(inst: &'a Inst<'i>) -> Self {
        Tolerant {
            inst,
            refused: None,
        }
    }

    /// Runs `call` unless an earlier call refused.
    pub fn call(&mut self, what: &str, call: impl FnOnce(&Inst) -> i32) -> Result<(), String> {
        if self.refused.is_some() {
            return Ok(());
        }
        let s = call(self.inst);
        // fmi2Discard "is only possible if explicitly defined for the corresponding function"
        // (§2.1.3): for Co-Simulation fmi2Set*, fmi2DoStep and the status inquiries.
        let discard_defined = what.starts_with("fmi2Set") && !what.starts_with("fmi2Setup")
            || what.starts_with("fmi2DoStep");
        let allowed: &[i32] = if discard_defined {
            &[OK, WARNING, crate::harness::DISCARD, ERROR]
        } else {
            &[OK, WARNING, ERROR]
        };
        let s = self.inst.expect(what, s, allowed)?;
        if s == ERROR || s == crate::harness::DISCARD {
            self.refused = Some(format!("{what}: {}", crate::harness::status_name(s)));
        }
        Ok(())
    }

    /// A step; after success the outputs must be finite.
    pub fn step(&mut self, t: f64, h: f64) -> Result<(), String> {
        let what = format!("fmi2DoStep({t}, {h})");
        self.call(&what, |i| i.do_step(t, h))?;
        if self.refused.is_none() {
            outputs_finite(self.inst, &what)?;
        }
        Ok(())
    }

    /// `n` steps of `h` from `t0` ([`Tolerant::step`] each).
    pub fn steps(&mut self, t0: f64, h: f64, n: usize) -> Result<(), String> {
        let mut t = t0;
        for _ in 0..n {
            self.step(t, h)?;
            t += h;
        }
        Ok(())
    }

    pub fn finish(self) -> Flow {
        match self.refused {
            None => Flow::Accepted,
            Some(r) => Flow::Refused(r),
        }
    }
}

/// A deterministic run: parameters set before initialisation, then `steps` steps of `h` with
/// inputs that vary smoothly with the step index and `seed`.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub params: Vec<(u32, Start)>,
    pub seed: u32,
    pub steps: usize,
    pub h: f64,
}

/// What a run produced: every output after every step, as bits, and the serialised FMU state at
/// the end (empty if the FMU cannot serialise).
#[derive(Debug, PartialEq, Eq)]
pub struct Trace {
    pub bits: Vec<u64>,
    pub state: Vec<u8>,
}

impl Scenario {
    pub fn new(t: &Target, seed: u32, steps: usize) -> Scenario {
        Scenario {
            params: Vec::new(),
            seed,
            steps,
            h: t.step,
        }
    }

    /// A scenario that also varies the Integer parameters with a declared range of at most 8
    /// values (the instance's configuration) with `seed`.
    pub fn varied(t: &Target, seed: u32, steps: usize) -> Scenario {
        let mut s = Scenario::new(t, seed, steps);
        for v in t.vars_where(|v| {
            v.base == Base::Integer
                && v.causality == model_description::Causality::Parameter
                && v.settable_in(State::Instantiated)
        }) {
            if let (Some(lo), Some(hi)) = v.int_range {
                let span = i64::from(hi) - i64::from(lo) + 1;
                if (1..=8).contains(&span) {
                    let k = i64::from(seed) % span;
                    s.params
                        .push((v.vr, Start::Integer((i64::from(lo) + k) as i32)));
                }
            }
        }
        s
    }
}

/// The input values of step `k`: start value (or 1 where it is 0 or absent) times
/// `1 + 0.05 sin(…)`, different per input and per seed.
pub fn input_values(t: &Target, seed: u32, k: usize) -> (Vec<u32>, Vec<f64>) {
    let inputs = t
        .vars_where(|v| v.base == Base::Real && v.causality == model_description::Causality::Input);
    let mut vrs = Vec::new();
    let mut xs = Vec::new();
    for (j, v) in inputs.iter().enumerate() {
        let base = match v.start {
            Some(Start::Real(x)) if x != 0.0 && x.is_finite() => x,
            _ => 1.0,
        };
        let phase = 0.013 * (k as f64) * (j as f64 + 1.0) + f64::from(seed) * 0.7;
        vrs.push(v.vr);
        xs.push(base * (1.0 + 0.05 * phase.sin() + 0.01 * f64::from(seed % 7)));
    }
    (vrs, xs)
}

/// Every output, of every type, as bits.
fn output_bits(inst: &Inst, out: &mut Vec<u64>) -> Result<(), String> {
    use model_description::Causality;
    let t = inst.t;
    let reals = t.vrs(Base::Real, Causality::Output);
    let (s, x) = inst.get_real(&reals);
    inst.ok("fmi2GetReal(outputs)", s)?;
    out.extend(x.iter().map(|x| x.to_bits()));
    let ints = t.vrs(Base::Integer, Causality::Output);
    let (s, x) = inst.get_integer(&ints);
    inst.ok("fmi2GetInteger(outputs)", s)?;
    out.extend(x.iter().map(|x| u64::from(*x as u32)));
    let bools = t.vrs(Base::Boolean, Causality::Output);
    let (s, x) = inst.get_boolean(&bools);
    inst.ok("fmi2GetBoolean(outputs)", s)?;
    out.extend(x.iter().map(|x| u64::from(*x as u32)));
    let strings = t.vrs(Base::String, Causality::Output);
    let (s, x) = inst.get_string(&strings);
    inst.ok("fmi2GetString(outputs)", s)?;
    for v in x {
        out.extend(v.unwrap_or_default().iter().map(|b| u64::from(*b)));
    }
    Ok(())
}

/// Runs `sc` on an instance in *instantiated*: [`begin`], every step, the final state.
pub fn run(inst: &Inst, sc: &Scenario) -> Result<Trace, String> {
    begin(inst, sc)?;
    let mut bits = Vec::new();
    steps(inst, sc, 0.0, 0, &mut bits)?;
    Ok(Trace {
        bits,
        state: final_state(inst)?,
    })
}

/// Setup from 0, parameters, the inputs of step 0, initialisation.
pub fn begin(inst: &Inst, sc: &Scenario) -> Result<(), String> {
    inst.ok("fmi2SetupExperiment", inst.setup(None, 0.0, None))?;
    set_params(inst, sc)?;
    let (vrs, xs) = input_values(inst.t, sc.seed, 0);
    inst.ok("fmi2SetReal(inputs)", inst.set_real(&vrs, &xs))?;
    inst.ok("fmi2EnterInitializationMode", inst.enter())?;
    inst.ok("fmi2ExitInitializationMode", inst.exit())?;
    Ok(())
}

/// Sets the scenario's parameters.
pub fn set_params(inst: &Inst, sc: &Scenario) -> Result<(), String> {
    for (vr, value) in &sc.params {
        let v = inst
            .t
            .vars
            .iter()
            .find(|v| v.vr == *vr && Some(v.base) == base_of(value))
            .ok_or_else(|| format!("scenario parameter vr {vr} not found"))?;
        inst.ok(
            &format!("fmi2Set{}({})", v.base.name(), v.name),
            inst.set_value(v, value),
        )?;
    }
    Ok(())
}

/// Step `k` of `sc` at time `*t`: inputs, `fmi2DoStep`, outputs recorded; advances `*t`.
pub fn step_k(
    inst: &Inst,
    sc: &Scenario,
    k: usize,
    t: &mut f64,
    bits: &mut Vec<u64>,
) -> Result<(), String> {
    let (vrs, xs) = input_values(inst.t, sc.seed, k);
    inst.ok("fmi2SetReal(inputs)", inst.set_real(&vrs, &xs))?;
    inst.ok(&format!("fmi2DoStep(t = {t})"), inst.do_step(*t, sc.h))?;
    *t += sc.h;
    output_bits(inst, bits)
}

/// Steps `k0 .. sc.steps` from time `t0`, recording outputs; returns the time reached.
pub fn steps(
    inst: &Inst,
    sc: &Scenario,
    t0: f64,
    k0: usize,
    bits: &mut Vec<u64>,
) -> Result<f64, String> {
    let mut t = t0;
    for k in k0..sc.steps {
        step_k(inst, sc, k, &mut t, bits)?;
    }
    Ok(t)
}

/// The serialised FMU state (empty if the FMU cannot serialise).
pub fn final_state(inst: &Inst) -> Result<Vec<u8>, String> {
    if !(inst.t.cs.can_get_and_set_fmu_state && inst.t.cs.can_serialize_fmu_state) {
        return Ok(Vec::new());
    }
    let mut s = std::ptr::null_mut();
    inst.ok("fmi2GetFMUstate", inst.get_state(&mut s))?;
    let bytes = inst.serialize(s);
    inst.ok("fmi2FreeFMUstate", inst.free_state(&mut s))?;
    bytes
}

fn base_of(s: &Start) -> Option<Base> {
    Some(match s {
        Start::Real(_) => Base::Real,
        Start::Integer(_) => Base::Integer,
        Start::Boolean(_) => Base::Boolean,
        Start::String(_) => Base::String,
    })
}

/// Compares two traces and names the first difference.
pub fn same_trace(what: &str, a: &Trace, b: &Trace) -> Result<(), String> {
    if a.bits.len() != b.bits.len() {
        return Err(format!(
            "{what}: {} recorded values against {}",
            b.bits.len(),
            a.bits.len()
        ));
    }
    if let Some(i) = a.bits.iter().zip(&b.bits).position(|(x, y)| x != y) {
        return Err(format!(
            "{what}: value #{i} differs: {:?} against {:?} (bits {:#x} / {:#x})",
            f64::from_bits(b.bits[i]),
            f64::from_bits(a.bits[i]),
            b.bits[i],
            a.bits[i]
        ));
    }
    if a.state != b.state {
        return Err(format!(
            "{what}: the serialised FMU states at the end differ ({} and {} bytes)",
            b.state.len(),
            a.state.len()
        ));
    }
    Ok(())
}
