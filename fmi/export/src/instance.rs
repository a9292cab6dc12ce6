//! `Instance<M>`: one FMU instance with its explicit state, on top of the model.
//!
//! Everything here is safe Rust over slices; the pointer checks live in [`crate::raw`]. Every
//! operation returns `Ok(status)` or `Err(message)`; the caller ([`crate::raw`]) logs an `Err`
//! as `"<fmi2Function>: <message>"` with status `fmi2Error`, and moves the instance to *error*.

use std::borrow::Cow;
use std::ffi::{c_char, CString};
use std::path::PathBuf;

use crate::logger::{Logger, LOG_EVENTS, LOG_STATUS_DISCARD, LOG_STATUS_FATAL};
use crate::model::{
    validate_variables, BaseType, Causality, EventUpdate, Fmi2Model, InstantiateArgs, Status,
    StepOutcome, VariableInfo,
};
use crate::snapshot::{self, LayerState};
use crate::state::{may_set, Api, Call, Kind, State, FAST_READY_GATE};
use fmi2::rules::positive_and_finite;

/// Relative tolerance for `currentCommunicationPoint` against the FMU's time, and for the end of a
/// step against `stopTime`: `1e-9 · max(|t|, h)`.
pub const TIME_RELATIVE_TOLERANCE: f64 = 1e-9;

/// The tolerance used when comparing a time `t` reached by steps of size `h`.
pub fn time_tolerance(t: f64, h: f64) -> f64 {
    TIME_RELATIVE_TOLERANCE * t.abs().max(h.abs())
}

/// `x.is_finite()` as one comparison (`is_finite` compiles to integer tests of the bits).
#[inline(always)]
fn is_finite(x: f64) -> bool {
    x.abs() < f64::INFINITY
}

/// [`time_tolerance`] for an `h > 0` that is a number (the step's checks have made sure):
/// `max` then needs no NaN handling, and a plain select gives the same value for every `t`
/// (a NaN `t` gives `h`, as `f64::max` does).
#[inline(always)]
fn finite_time_tolerance(t: f64, h: f64) -> f64 {
    let a = t.abs();
    TIME_RELATIVE_TOLERANCE * if a > h { a } else { h }
}

/// Where a step from `t` of size `h` ends, if an FMU at time `now` (with `stop`, if defined)
/// may take it: `h` finite and positive, `t` finite and within the tolerance of `now`, the end
/// finite and not after `stop` beyond the tolerance. `None`: [`step_refusal`] says why. The
/// one predicate of both `fmi2DoStep` paths (the fast one of `raw::do_step` and the checked
/// [`Instance::do_step`]).
#[inline(always)]
pub(crate) fn step_end(now: f64, stop: Option<f64>, t: f64, h: f64) -> Option<f64> {
    if !positive_and_finite(h) {
        return None;
    }
    // `t` finite is implied: the FMU's time `now` is always finite (startTime, a restored
    // state's time and every step's end are checked), so `|t − now|` is +∞ or NaN for a
    // non-finite `t`, and neither is `≤` the (finite) tolerance.
    // `t == now` first: the common case (a master that adds the step it took) in one
    // comparison, and the same answer, since the tolerance is never negative.
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN must fail: `!(x <= tol)`, not `x > tol`
    if t != now && !((t - now).abs() <= finite_time_tolerance(now, h)) {
        return None;
    }
    let end = t + h;
    // `t` finite and `h` finite and positive: `end` is finite or +inf.
    if end == f64::INFINITY {
        return None;
    }
    match stop {
        Some(stop) if end > stop + finite_time_tolerance(stop, h) => None,
        _ => Some(end),
    }
}

/// Why [`step_end`] refuses a step (`None`: it does not), condition by condition in its
/// order (out of line).
#[cold]
#[inline(never)]
pub(crate) fn step_refusal(now: f64, stop: Option<f64>, t: f64, h: f64) -> Option<String> {
    if !positive_and_finite(h) {
        return Some(format!(
            "communicationStepSize must be finite and > 0, got {h}"
        ));
    }
    if !is_finite(t) {
        return Some(format!("currentCommunicationPoint must be finite, got {t}"));
    }
    let tol = finite_time_tolerance(now, h);
    if (t - now).abs() > tol {
        return Some(format!(
            "currentCommunicationPoint = {t:?} does not match the FMU's time {now:?} (difference {:e}, tolerance {tol:e}); the step from {now:?} has not been taken or was already taken",
            t - now
        ));
    }
    let end = t + h;
    if end == f64::INFINITY {
        return Some(format!("the step would end at {end}"));
    }
    match stop {
        Some(stop) if end > stop + finite_time_tolerance(stop, h) => Some(format!(
            "the step [{t:?}, {end:?}] ends after stopTime = {stop:?}"
        )),
        _ => None,
    }
}

impl Api {
    /// The interface's name of a base type (FMI 3.0: `Float64`, `Int32`, `Boolean`, `String`).
    pub(crate) const fn type_name(self, ty: BaseType) -> &'static str {
        match (self, ty) {
            (Api::Fmi2, ty) => ty.as_str(),
            (Api::Fmi3, BaseType::Real) => "Float64",
            (Api::Fmi3, BaseType::Integer) => "Int32",
            (Api::Fmi3, BaseType::Boolean) => "Boolean",
            (Api::Fmi3, BaseType::String) => "String",
        }
    }

    const fn do_step(self) -> &'static str {
        match self {
            Api::Fmi2 => "fmi2DoStep",
            Api::Fmi3 => "fmi3DoStep",
        }
    }
}

/// What `fmi2Instantiate` received; kept so that `fmi2Reset` can re-create the model.
#[derive(Clone, Debug)]
pub(crate) struct CtorArgs {
    pub api: Api,
    pub kind: Kind,
    pub name: String,
    pub resource_location: Option<String>,
    pub resource_dir: Option<PathBuf>,
    pub guid: String,
    /// The FMI 2.0 GUID, which the FMU states carry in both interfaces (FMI 3.0's token may
    /// differ from it: [`Fmi2Model::expected_token_for`]).
    pub state_guid: String,
    pub visible: bool,
    pub logging_on: bool,
}

impl CtorArgs {
    pub(crate) fn as_args(&self) -> InstantiateArgs<'_> {
        InstantiateArgs {
            instance_name: &self.name,
            resource_dir: self.resource_dir.as_deref(),
            resource_location: self.resource_location.as_deref(),
            guid: &self.guid,
            visible: self.visible,
            logging_on: self.logging_on,
            kind: self.kind,
        }
    }
}

/// Where the rows of one value reference are, and in which states it may be set.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Entry {
    /// First row in [`VarIndex::rows`] of its base type.
    start: u32,
    /// Number of rows (aliases); 0: no such variable.
    len: u32,
    /// Bit `s` (see [`State::bit`]) set when some alias may be set in state `s` ([`may_set`]).
    settable: u16,
}

/// The variable table per base type, sorted by value reference, with one [`Entry`] per value
/// reference: in a direct vr → entry map when the value references are dense enough, else in a
/// sorted list searched by bisection. Every per-call check (known? settable now?) is one entry
/// read.
#[derive(Debug, Default)]
pub(crate) struct VarIndex {
    /// Rows per base type (Real, Integer, Boolean, String), sorted by vr; aliases adjacent.
    rows: [Vec<VariableInfo>; 4],
    /// Per base type: (vr, entry) for every distinct vr, sorted by vr.
    keys: [Vec<(u32, Entry)>; 4],
    /// Per base type: `dense[vr]` = the entry of `vr` (`len == 0`: none), if built.
    dense: [Option<Vec<Entry>>; 4],
    /// Address and length of the table this index was built from: a model whose table is a
    /// `static` hands out the same slice after every clone, so restores need not rebuild.
    source: (usize, usize),
}

const fn type_slot(ty: BaseType) -> usize {
    match ty {
        BaseType::Real => 0,
        BaseType::Integer => 1,
        BaseType::Boolean => 2,
        BaseType::String => 3,
    }
}

impl VarIndex {
    pub(crate) fn build(vars: &[VariableInfo]) -> Result<Self, String> {
        validate_variables(vars)?;
        let mut index = VarIndex {
            source: (vars.as_ptr() as usize, vars.len()),
            ..VarIndex::default()
        };
        for v in vars {
            index.rows[type_slot(v.base_type)].push(v.clone());
        }
        for slot in 0..4 {
            let rows = &mut index.rows[slot];
            rows.sort_by_key(|v| v.vr);
            let keys = &mut index.keys[slot];
            let mut i = 0;
            while i < rows.len() {
                let vr = rows[i].vr;
                let len = rows[i..].iter().take_while(|v| v.vr == vr).count();
                let aliases = &rows[i..i + len];
                let settable = State::ALL
                    .iter()
                    .filter(|&&s| aliases.iter().any(|v| may_set(v, s).is_ok()))
                    .fold(0, |bits, s| bits | s.bit());
                keys.push((
                    vr,
                    Entry {
                        start: i as u32,
                        len: len as u32,
                        settable,
                    },
                ));
                i += len;
            }
            let max = rows.last().map_or(0, |v| v.vr as usize);
            if !rows.is_empty() && max <= 4 * rows.len() + 1024 {
                let mut map = vec![Entry::default(); max + 1];
                for &(vr, e) in keys.iter() {
                    map[vr as usize] = e;
                }
                index.dense[slot] = Some(map);
            }
        }
        Ok(index)
    }

    /// Whether this index was built from exactly this slice.
    pub(crate) fn built_from(&self, vars: &[VariableInfo]) -> bool {
        self.source == (vars.as_ptr() as usize, vars.len())
    }

    #[inline]
    fn entry(&self, ty: BaseType, vr: u32) -> Entry {
        let slot = type_slot(ty);
        match &self.dense[slot] {
            Some(map) => map.get(vr as usize).copied().unwrap_or_default(),
            None => {
                let keys = &self.keys[slot];
                match keys.binary_search_by_key(&vr, |&(k, _)| k) {
                    Ok(i) => keys[i].1,
                    Err(_) => Entry::default(),
                }
            }
        }
    }

    /// Every row (aliases included) of this base type and value reference.
    pub(crate) fn lookup(&self, ty: BaseType, vr: u32) -> &[VariableInfo] {
        let e = self.entry(ty, vr);
        let start = e.start as usize;
        &self.rows[type_slot(ty)][start..start + e.len as usize]
    }

    /// Whether a variable of this base type and value reference exists.
    #[inline]
    pub(crate) fn known(&self, ty: BaseType, vr: u32) -> bool {
        self.entry(ty, vr).len > 0
    }

    /// Whether every one of `vrs` exists with this base type, the map (or the bisection)
    /// chosen once for all of them.
    #[inline(always)]
    pub(crate) fn all_known(&self, ty: BaseType, vrs: &[u32]) -> bool {
        match &self.dense[type_slot(ty)] {
            Some(map) => vrs
                .iter()
                .all(|&vr| map.get(vr as usize).is_some_and(|e| e.len > 0)),
            None => vrs.iter().all(|&vr| self.known(ty, vr)),
        }
    }

    /// Whether every one of `vrs` exists with this base type and may be set in `state` (some
    /// alias may), the map (or the bisection) chosen once for all of them.
    #[inline(always)]
    pub(crate) fn all_settable(&self, ty: BaseType, vrs: &[u32], state: State) -> bool {
        let bit = state.bit();
        match &self.dense[type_slot(ty)] {
            Some(map) => vrs
                .iter()
                .all(|&vr| map.get(vr as usize).is_some_and(|e| e.settable & bit != 0)),
            None => vrs
                .iter()
                .all(|&vr| self.settable(ty, vr, state) == Some(true)),
        }
    }

    /// `Some(true)` if the variable exists and some alias may be set in `state`, `Some(false)`
    /// if it exists and may not, `None` if it does not exist.
    #[inline]
    pub(crate) fn settable(&self, ty: BaseType, vr: u32, state: State) -> Option<bool> {
        let e = self.entry(ty, vr);
        (e.len > 0).then_some(e.settable & state.bit() != 0)
    }
}

/// An FMU state snapshot: the layer's state and a clone of the model.
pub(crate) struct Snapshot<M> {
    pub layer: LayerState,
    pub guid: String,
    pub model: M,
}

/// One FMU instance.
pub(crate) struct Instance<M: Fmi2Model> {
    pub model: M,
    pub logger: Logger,
    pub layer: LayerState,
    ctor: CtorArgs,
    index: VarIndex,
    /// FMI 3.0 arrays ([`VariableInfo::fmi3_array`]); empty for an FMI 2.0 instance.
    arrays: Arrays,
    /// Backing store of the strings returned by the last `fmi2GetString`.
    strings: Vec<CString>,
    /// FMI 3.0: the value-reference lists the fast paths were asked recently, expanded and
    /// checked ([`Instance::fmi3_list`]).
    pub(crate) fmi3_lists: Vec<Fmi3List>,
    /// The arrays of the last fast `fmi2GetReal` and `fmi2SetReal` (`raw::PlainSeen`).
    pub(crate) plain_get: crate::raw::PlainSeen,
    pub(crate) plain_set: crate::raw::PlainSeen,
    /// `state::gate_base(api, kind)`, fixed at instantiation: a call's gate bit is this plus
    /// the state.
    gate_base: u8,
}

/// An FMI 3.0 value-reference list of one base type as the fast paths of `fmi3GetFloat64` and
/// `fmi3SetFloat64` met it, with its elements ([`Arrays::expand`]): every one known with that
/// base type, none the `time` reference (checked once, when the list is first met; the index
/// and the arrays are fixed at instantiation, so the check holds for the instance's life).
pub(crate) struct Fmi3List {
    ty: BaseType,
    vrs: Box<[u32]>,
    pub(crate) elements: Box<[u32]>,
}

/// How many value-reference lists an instance keeps ([`Instance::fmi3_list`]).
const FMI3_LISTS_KEPT: usize = 16;

/// The FMI 3.0 arrays of a table: each array's value reference with its elements' (the rows'
/// value references, in table order), and the elements FMI 3.0 does not address by their own
/// value reference (all but the first), both sorted.
#[derive(Debug, Default)]
pub(crate) struct Arrays {
    arrays: Vec<(u32, Vec<u32>)>,
    hidden: Vec<u32>,
}

impl Arrays {
    pub(crate) fn of(vars: &[VariableInfo]) -> Self {
        let mut arrays: Vec<(u32, Vec<u32>)> = Vec::new();
        for v in vars {
            let Some(a) = v.fmi3_array else { continue };
            match arrays.iter_mut().find(|(x, _)| *x == a) {
                Some((_, e)) => e.push(v.vr),
                None => arrays.push((a, vec![v.vr])),
            }
        }
        arrays.sort_by_key(|(a, _)| *a);
        let mut hidden: Vec<u32> = arrays
            .iter()
            .flat_map(|(a, e)| e.iter().copied().filter(move |v| v != a))
            .collect();
        hidden.sort_unstable();
        Arrays { arrays, hidden }
    }

    /// The arrays' size (the value of the constant at `fmi3::SIZE_VALUE_REFERENCE`), if there
    /// are arrays.
    pub(crate) fn size(&self) -> Option<usize> {
        self.arrays.first().map(|(_, e)| e.len())
    }

    /// The value references of the elements `vrs` address in FMI 3.0: an array's all, in
    /// order, a scalar's its own. `Err(vr)`: `vr` is an element other than an array's first,
    /// which FMI 3.0 does not know.
    pub(crate) fn expand<'a>(&self, vrs: &'a [u32]) -> Result<Cow<'a, [u32]>, u32> {
        if self.arrays.is_empty() {
            return Ok(Cow::Borrowed(vrs));
        }
        let mut out = Vec::with_capacity(vrs.len());
        for &vr in vrs {
            if self.hidden.binary_search(&vr).is_ok() {
                return Err(vr);
            }
            match self.arrays.binary_search_by_key(&vr, |(a, _)| *a) {
                Ok(i) => out.extend_from_slice(&self.arrays[i].1),
                Err(_) => out.push(vr),
            }
        }
        Ok(Cow::Owned(out))
    }
}

fn unknown_vr(api: Api, ty: BaseType, vr: u32) -> String {
    format!("unknown {} value reference {vr}", api.type_name(ty))
}

impl<M: Fmi2Model> Instance<M> {
    pub(crate) fn new(ctor: CtorArgs, model: M, logger: Logger) -> Result<Self, String> {
        let index = VarIndex::build(model.variables())
            .map_err(|e| format!("the model's variable table is invalid: {e}"))?;
        let arrays = match ctor.api {
            Api::Fmi3 => Arrays::of(model.variables()),
            Api::Fmi2 => Arrays::default(),
        };
        Ok(Instance {
            model,
            logger,
            layer: LayerState::fresh(),
            arrays,
            gate_base: crate::state::gate_base(ctor.api, ctor.kind) as u8,
            ctor,
            index,
            strings: Vec::new(),
            fmi3_lists: Vec::new(),
            plain_get: crate::raw::PlainSeen::none::<u32, f64>(),
            plain_set: crate::raw::PlainSeen::none::<u32, f64>(),
        })
    }

    pub(crate) fn state(&self) -> State {
        self.layer.state
    }

    /// Where this instance, in its present state, sits in a [`Call::gate`](crate::state::Call):
    /// [`Call::gate_bit`](crate::state::Call::gate_bit) of its interface, kind and state.
    #[inline(always)]
    pub(crate) fn gate_bit(&self) -> u32 {
        self.gate_base as u32 + self.layer.state as u32
    }

    /// Whether the fast paths may take this instance's busy flag without asking the gate or
    /// the call trace: its state is in [`FAST_READY_GATE`] and calls are not traced. The busy
    /// word says so while nobody is inside a call (`raw::slot::IDLE_READY`); every call that
    /// may change either sets the word again when it gives the flag back.
    #[inline]
    pub(crate) fn fast_ready(&self) -> bool {
        FAST_READY_GATE >> self.gate_bit() & 1 != 0 && !self.logger.calls_enabled()
    }

    /// Co-Simulation or Model Exchange (from the instantiation).
    #[inline]
    pub(crate) fn kind(&self) -> Kind {
        self.ctor.kind
    }

    /// The interface the instance was made through.
    pub(crate) fn api(&self) -> Api {
        self.ctor.api
    }

    pub(crate) fn guid(&self) -> &str {
        &self.ctor.guid
    }

    fn describe(&self, ty: BaseType, vr: u32) -> String {
        let name = self.ctor.api.type_name(ty);
        match self.index.lookup(ty, vr).first() {
            Some(v) => format!("{name} vr {vr} (\"{}\")", v.name),
            None => format!("{name} vr {vr}"),
        }
    }

    /// FMI 3.0: `fmi3GetUInt64`, whose only variable is the arrays' size `n` at
    /// `fmi3::SIZE_VALUE_REFERENCE` (when there are arrays).
    pub(crate) fn get_uint64(&self, vrs: &[u32], out: &mut [u64]) -> Result<Status, String> {
        for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
            match self.arrays.size() {
                Some(n) if *vr == ::fmi3::SIZE_VALUE_REFERENCE => *slot = n as u64,
                Some(_) => {
                    return Err(format!(
                        "unknown UInt64 value reference {vr} (the only UInt64 variable is the \
                         constant n at {})",
                        ::fmi3::SIZE_VALUE_REFERENCE
                    ))
                }
                None => {
                    return Err(format!(
                        "unknown UInt64 value reference {vr} (this FMU has no UInt64 variable)"
                    ))
                }
            }
        }
        Ok(Status::Ok)
    }

    /// FMI 3.0: the element value references that `vrs` address ([`Arrays::expand`]), checked
    /// against `n_values` (FMI 3.0: `nValues` counts elements, the sum of the variables'
    /// sizes); `what` names the count in the message.
    pub(crate) fn expand_fmi3<'a>(
        &self,
        ty: BaseType,
        vrs: &'a [u32],
        n_values: usize,
        what: &str,
    ) -> Result<Cow<'a, [u32]>, String> {
        let e = self
            .arrays
            .expand(vrs)
            .map_err(|vr| unknown_vr(self.ctor.api, ty, vr))?;
        if e.len() != n_values {
            let arrays = vrs
                .iter()
                .filter_map(|vr| {
                    let i = self
                        .arrays
                        .arrays
                        .binary_search_by_key(vr, |(a, _)| *a)
                        .ok()?;
                    Some(format!(
                        "value reference {vr} is an array of {}",
                        self.arrays.arrays[i].1.len()
                    ))
                })
                .collect::<Vec<_>>();
            return Err(format!(
                "{what} = {n_values}, but the {} value references have {} elements{}",
                vrs.len(),
                e.len(),
                if arrays.is_empty() {
                    " (all scalars)".to_string()
                } else {
                    format!(" ({})", arrays.join(", "))
                }
            ));
        }
        Ok(e)
    }

    /// FMI 3.0, for the fast paths: the index in [`Instance::fmi3_lists`] of `vrs` (of base
    /// type `ty`), whose elements number `n_values`, every one known with `ty` and none the
    /// `time` reference; `None` for anything else (the checked path says what). A list met for
    /// the first time is expanded and checked out of line, and kept (the last 16).
    #[inline(always)]
    pub(crate) fn fmi3_list(
        &mut self,
        ty: BaseType,
        vrs: &[u32],
        n_values: usize,
    ) -> Option<usize> {
        match self
            .fmi3_lists
            .iter()
            .position(|l| l.ty == ty && *l.vrs == *vrs)
        {
            Some(k) => (self.fmi3_lists[k].elements.len() == n_values).then_some(k),
            None => self.new_fmi3_list(ty, vrs, n_values),
        }
    }

    /// [`fmi3_list`](Self::fmi3_list) for a list not kept: expanded, checked and kept if it
    /// passes.
    #[cold]
    #[inline(never)]
    fn new_fmi3_list(&mut self, ty: BaseType, vrs: &[u32], n_values: usize) -> Option<usize> {
        let elements = self.arrays.expand(vrs).ok()?;
        if elements.len() != n_values
            || elements.contains(&fmi3::TIME_VALUE_REFERENCE)
            || !self.all_known(ty, &elements)
        {
            return None;
        }
        if self.fmi3_lists.len() == FMI3_LISTS_KEPT {
            self.fmi3_lists.remove(0);
        }
        self.fmi3_lists.push(Fmi3List {
            ty,
            vrs: vrs.into(),
            elements: elements.into_owned().into(),
        });
        Some(self.fmi3_lists.len() - 1)
    }

    /// Checks that every value reference exists with this base type: [`all_known`], the fast
    /// paths' predicate, and the offending value reference found only when it fails.
    ///
    /// [`all_known`]: Self::all_known
    fn check_known(&self, ty: BaseType, vrs: &[u32]) -> Result<(), String> {
        if self.all_known(ty, vrs) {
            return Ok(());
        }
        self.known_refusal(ty, vrs)
    }

    /// [`check_known`](Self::check_known) value by value (out of line).
    #[cold]
    #[inline(never)]
    fn known_refusal(&self, ty: BaseType, vrs: &[u32]) -> Result<(), String> {
        match vrs.iter().find(|vr| !self.index.known(ty, **vr)) {
            Some(vr) => Err(unknown_vr(self.ctor.api, ty, *vr)),
            None => Ok(()),
        }
    }

    /// Whether every value reference exists.
    #[inline(always)]
    pub(crate) fn all_known(&self, ty: BaseType, vrs: &[u32]) -> bool {
        self.index.all_known(ty, vrs)
    }

    /// Whether every value reference exists and may be set now.
    #[inline(always)]
    pub(crate) fn all_settable(&self, ty: BaseType, vrs: &[u32]) -> bool {
        self.index.all_settable(ty, vrs, self.layer.state)
    }

    /// Checks that every value reference exists and may be set now: [`all_settable`], the
    /// fast paths' predicate, and the offending value reference found only when it fails.
    ///
    /// [`all_settable`]: Self::all_settable
    fn check_settable(&self, ty: BaseType, vrs: &[u32]) -> Result<(), String> {
        if self.all_settable(ty, vrs) {
            return Ok(());
        }
        self.settable_refusal(ty, vrs)
    }

    /// [`check_settable`](Self::check_settable) value by value (out of line).
    #[cold]
    #[inline(never)]
    fn settable_refusal(&self, ty: BaseType, vrs: &[u32]) -> Result<(), String> {
        let state = self.layer.state;
        for &vr in vrs {
            // Aliases: the value may be set if any alias may be set.
            match self.index.settable(ty, vr, state) {
                Some(true) => {}
                None => return Err(self.refuse_unknown(ty, vr)),
                Some(false) => self.refuse_set(ty, vr, state)?,
            }
        }
        Ok(())
    }

    /// Why an unknown value reference cannot be set (out of line). FMI 3.0's `time` is known
    /// but not in the table: the independent variable is never settable.
    #[cold]
    #[inline(never)]
    fn refuse_unknown(&self, ty: BaseType, vr: u32) -> String {
        if self.ctor.api == Api::Fmi3 && ty == BaseType::Real && vr == fmi3::TIME_VALUE_REFERENCE {
            format!(
                "Float64 vr {vr} (\"time\") is the independent variable: only fmi3DoStep advances it"
            )
        } else {
            unknown_vr(self.ctor.api, ty, vr)
        }
    }

    /// Why a known variable may not be set in `state` (out of line).
    #[cold]
    #[inline(never)]
    fn refuse_set(&self, ty: BaseType, vr: u32, state: State) -> Result<(), String> {
        let v = &self.index.lookup(ty, vr)[0];
        may_set(v, state).map_err(|reason| {
            format!(
                "{} (causality=\"{}\", variability=\"{}\") cannot be set in state {state}: {reason}",
                self.describe(ty, vr),
                v.causality.as_str(),
                v.variability.as_str()
            )
        })
    }

    // ----- lifecycle ---------------------------------------------------------------------------

    pub(crate) fn set_debug_logging(
        &mut self,
        on: bool,
        categories: &[&[u8]],
    ) -> Result<Status, String> {
        self.logger.set_debug_logging(on, categories)?;
        Ok(Status::Ok)
    }

    pub(crate) fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<Status, String> {
        if !start_time.is_finite() {
            return Err(format!("startTime must be finite, got {start_time}"));
        }
        if let Some(stop) = stop_time {
            if !stop.is_finite() || stop < start_time {
                return Err(format!(
                    "stopTime must be finite and >= startTime ({start_time}), got {stop}"
                ));
            }
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return Err(format!("tolerance must be finite and > 0, got {tol}"));
            }
        }
        self.model
            .setup_experiment(start_time, stop_time, tolerance, &self.logger)?;
        self.layer.start_time = start_time;
        self.layer.time = start_time;
        self.layer.stop_time = stop_time;
        self.layer.tolerance = tolerance;
        self.layer.setup_done = true;
        Ok(Status::Ok)
    }

    pub(crate) fn enter_initialization_mode(&mut self) -> Result<Status, String> {
        let mut status = Status::Ok;
        if !self.layer.setup_done {
            self.logger.warning(format_args!(
                "fmi2EnterInitializationMode: fmi2SetupExperiment was not called; using startTime = 0 and no stopTime"
            ));
            status = Status::Warning;
        }
        self.model.enter_initialization_mode(&self.logger)?;
        self.layer.state = State::InitializationMode;
        self.logger
            .event(format_args!("entered initializationMode"));
        Ok(status)
    }

    pub(crate) fn exit_initialization_mode(&mut self) -> Result<Status, String> {
        self.model.exit_initialization_mode(&self.logger)?;
        self.layer.state = match self.ctor.kind {
            Kind::CoSimulation => State::StepComplete,
            Kind::ModelExchange => State::EventMode,
        };
        self.layer.time = self.layer.start_time;
        self.logger.event(format_args!(
            "initialization done; {} at t = {}",
            self.layer.state, self.layer.time
        ));
        Ok(Status::Ok)
    }

    // ----- Model Exchange ----------------------------------------------------------------------

    fn check_length(&self, what: &str, len: usize, want: usize) -> Result<(), String> {
        if len == want {
            Ok(())
        } else {
            Err(format!(
                "{what} has {len} elements, the model has {want} (see modelDescription.xml)"
            ))
        }
    }

    /// `fmi2EnterEventMode` / `fmi3EnterEventMode`.
    pub(crate) fn enter_event_mode(&mut self) -> Result<Status, String> {
        self.layer.state = State::EventMode;
        self.logger
            .event(format_args!("eventMode at t = {}", self.layer.time));
        Ok(Status::Ok)
    }

    /// `fmi2NewDiscreteStates` / `fmi3UpdateDiscreteStates`.
    pub(crate) fn new_discrete_states(&mut self) -> Result<EventUpdate, String> {
        let update = self.model.new_discrete_states(&self.logger)?;
        if update.terminate_simulation {
            self.layer.terminate_requested = true;
        }
        Ok(update)
    }

    /// `fmi2EnterContinuousTimeMode` / `fmi3EnterContinuousTimeMode`.
    pub(crate) fn enter_continuous_time_mode(&mut self) -> Result<Status, String> {
        self.layer.state = State::ContinuousTimeMode;
        self.logger.event(format_args!(
            "continuousTimeMode at t = {}",
            self.layer.time
        ));
        Ok(Status::Ok)
    }

    /// `fmi2CompletedIntegratorStep`: whether the model asks for Event Mode.
    pub(crate) fn completed_integrator_step(&mut self) -> Result<bool, String> {
        self.model.completed_integrator_step(&self.logger)
    }

    /// `fmi2SetTime`: any finite time. An integrator may step back within its step, and may
    /// evaluate the derivatives past `stopTime` inside its last step before it interpolates
    /// back (fmpy's CVode does, by up to a step): the equations hold there, so this is not
    /// "computing past stopTime", which `fmi2DoStep` refuses in Co-Simulation.
    pub(crate) fn set_time(&mut self, t: f64) -> Result<Status, String> {
        if !t.is_finite() {
            return Err(format!("time must be finite, got {t}"));
        }
        self.model.set_time(t, &self.logger)?;
        self.layer.time = t;
        Ok(Status::Ok)
    }

    /// `fmi2SetContinuousStates`: `x` of the model's length, every value finite.
    pub(crate) fn set_continuous_states(&mut self, x: &[f64]) -> Result<Status, String> {
        self.check_length("x[]", x.len(), self.model.continuous_states())?;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(format!("x[{i}] = {} is not finite", x[i]));
        }
        self.model.set_continuous_states(x, &self.logger)?;
        Ok(Status::Ok)
    }

    /// `fmi2GetContinuousStates`.
    pub(crate) fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<Status, String> {
        self.check_length("x[]", x.len(), self.model.continuous_states())?;
        self.model.get_continuous_states(x, &self.logger)?;
        Ok(Status::Ok)
    }

    /// `fmi2GetDerivatives`.
    pub(crate) fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<Status, String> {
        self.check_length("derivatives[]", dx.len(), self.model.continuous_states())?;
        self.model.get_derivatives(dx, &self.logger)?;
        Ok(Status::Ok)
    }

    /// `fmi2GetNominalsOfContinuousStates`.
    pub(crate) fn get_nominals(&mut self, out: &mut [f64]) -> Result<Status, String> {
        self.check_length("x_nominal[]", out.len(), self.model.continuous_states())?;
        self.model.get_nominals(out, &self.logger)?;
        Ok(Status::Ok)
    }

    /// `fmi2GetEventIndicators`.
    pub(crate) fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<Status, String> {
        self.check_length("eventIndicators[]", z.len(), self.model.event_indicators())?;
        self.model.get_event_indicators(z, &self.logger)?;
        Ok(Status::Ok)
    }

    /// The number of continuous states and of event indicators.
    pub(crate) fn sizes(&self) -> (usize, usize) {
        (
            self.model.continuous_states(),
            self.model.event_indicators(),
        )
    }

    pub(crate) fn terminate(&mut self) -> Result<Status, String> {
        self.model.terminate(&self.logger)?;
        self.layer.state = State::Terminated;
        self.logger
            .event(format_args!("terminated at t = {}", self.layer.time));
        Ok(Status::Ok)
    }

    /// `fmi2Reset`: a model created again from the arguments of `fmi2Instantiate`, the layer's
    /// state as after `fmi2Instantiate`, and the debug-logging setting of `fmi2Instantiate`'s
    /// `loggingOn` (the effect of later `fmi2SetDebugLogging` calls is dropped).
    pub(crate) fn reset(&mut self) -> Result<Status, String> {
        self.logger.reset_categories(self.ctor.logging_on);
        let model = M::instantiate(&self.ctor.as_args(), &self.logger)
            .map_err(|e| format!("the model could not be re-created: {e}"))?;
        let index = VarIndex::build(model.variables())
            .map_err(|e| format!("the model's variable table is invalid: {e}"))?;
        self.model = model;
        self.index = index;
        self.layer = LayerState::fresh();
        self.strings.clear();
        self.logger.event(format_args!("reset to instantiated"));
        Ok(Status::Ok)
    }

    // ----- values ------------------------------------------------------------------------------

    pub(crate) fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<Status, String> {
        self.check_known(BaseType::Real, vrs)?;
        self.get_real_known(vrs, out)
    }

    /// [`get_real`](Self::get_real) once every value reference is known to exist.
    #[inline(always)]
    pub(crate) fn get_real_known(
        &mut self,
        vrs: &[u32],
        out: &mut [f64],
    ) -> Result<Status, String> {
        if !M::BATCHED_REALS {
            // The refusal worded out of line from the index alone (nothing kept for it).
            for (k, (vr, slot)) in vrs.iter().zip(out.iter_mut()).enumerate() {
                match self.model.get_real(*vr, &self.logger) {
                    Ok(v) => *slot = v,
                    Err(e) => return Err(self.value_refused(vrs, k, None, e)),
                }
            }
            return Ok(Status::Ok);
        }
        match self.model.get_reals(vrs, out, &self.logger) {
            Ok(()) => Ok(Status::Ok),
            Err((k, e)) => Err(self.value_refused(vrs, k, None, e)),
        }
    }

    /// The fast path's [`get_real_known`](Self::get_real_known) for a model that
    /// [refuses unknown value references itself](Fmi2Model::REFUSES_UNKNOWN_REALS): `true` if
    /// the model gave every value. A refusal builds no message here: the caller starts the
    /// call over on the checked path, which checks the value references, asks again and words
    /// the refusal.
    #[inline(always)]
    pub(crate) fn get_real_plain(&mut self, vrs: &[u32], out: &mut [f64]) -> bool {
        if !M::BATCHED_REALS {
            for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
                match self.model.get_real(*vr, &self.logger) {
                    Ok(v) => *slot = v,
                    Err(_) => return false,
                }
            }
            return true;
        }
        self.model.get_reals(vrs, out, &self.logger).is_ok()
    }

    /// The message of a value the model refused: `vrs[k]` named, then (a set) its value, then
    /// the model's reason (out of line: the value path stays small).
    #[cold]
    #[inline(never)]
    fn value_refused(&self, vrs: &[u32], k: usize, value: Option<f64>, why: String) -> String {
        match (vrs.get(k), value) {
            (Some(vr), None) => format!("{}: {why}", self.describe(BaseType::Real, *vr)),
            (Some(vr), Some(v)) => format!("{} = {v}: {why}", self.describe(BaseType::Real, *vr)),
            (None, _) => why,
        }
    }

    /// `fmi3GetFloat64`: [`get_real`](Self::get_real), and the independent variable `time` at
    /// [`fmi3::TIME_VALUE_REFERENCE`], which is the layer's (the model never sees it).
    pub(crate) fn get_float64(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<Status, String> {
        const TIME: u32 = fmi3::TIME_VALUE_REFERENCE;
        if !vrs.contains(&TIME) {
            return self.get_real(vrs, out);
        }
        if let Some(vr) = vrs
            .iter()
            .find(|vr| **vr != TIME && !self.index.known(BaseType::Real, **vr))
        {
            return Err(unknown_vr(self.ctor.api, BaseType::Real, *vr));
        }
        for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
            *slot = if *vr == TIME {
                self.layer.time
            } else {
                self.model
                    .get_real(*vr, &self.logger)
                    .map_err(|e| format!("{}: {e}", self.describe(BaseType::Real, *vr)))?
            };
        }
        Ok(Status::Ok)
    }

    pub(crate) fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<Status, String> {
        self.check_known(BaseType::Integer, vrs)?;
        for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
            *slot = self
                .model
                .get_integer(*vr, &self.logger)
                .map_err(|e| format!("{}: {e}", self.describe(BaseType::Integer, *vr)))?;
        }
        Ok(Status::Ok)
    }

    /// Writes 1 for true and 0 for false, into `fmi2Boolean` (`int`) or `fmi3Boolean` (`bool`).
    pub(crate) fn get_boolean<T: From<bool>>(
        &mut self,
        vrs: &[u32],
        out: &mut [T],
    ) -> Result<Status, String> {
        self.check_known(BaseType::Boolean, vrs)?;
        for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
            let b = self
                .model
                .get_boolean(*vr, &self.logger)
                .map_err(|e| format!("{}: {e}", self.describe(BaseType::Boolean, *vr)))?;
            *slot = T::from(b);
        }
        Ok(Status::Ok)
    }

    /// Fills `out` with pointers into the instance's string buffer, which stays valid until the
    /// next `fmi2GetString` on this instance (or `fmi2FreeInstance`).
    pub(crate) fn get_string(
        &mut self,
        vrs: &[u32],
        out: &mut [*const c_char],
    ) -> Result<Status, String> {
        self.check_known(BaseType::String, vrs)?;
        let mut fresh = Vec::with_capacity(vrs.len());
        for vr in vrs {
            let converted = match self.model.get_string(*vr, &self.logger) {
                Ok(value) => CString::new(value.as_bytes())
                    .map_err(|_| "the value contains a NUL byte".to_string()),
                Err(e) => Err(e),
            };
            let c =
                converted.map_err(|e| format!("{}: {e}", self.describe(BaseType::String, *vr)))?;
            fresh.push(c);
        }
        self.strings = fresh;
        for (slot, s) in out.iter_mut().zip(&self.strings) {
            *slot = s.as_ptr();
        }
        Ok(Status::Ok)
    }

    pub(crate) fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<Status, String> {
        self.check_settable(BaseType::Real, vrs)?;
        self.set_real_settable(vrs, values)
    }

    /// [`set_real`](Self::set_real) once every value reference is known to be settable now.
    #[inline(always)]
    pub(crate) fn set_real_settable(
        &mut self,
        vrs: &[u32],
        values: &[f64],
    ) -> Result<Status, String> {
        if !M::BATCHED_REALS {
            for (k, (vr, v)) in vrs.iter().zip(values).enumerate() {
                if let Err(e) = self.model.set_real(*vr, *v, &self.logger) {
                    return Err(self.value_refused(vrs, k, Some(*v), e));
                }
            }
            return Ok(Status::Ok);
        }
        match self.model.set_reals(vrs, values, &self.logger) {
            Ok(()) => Ok(Status::Ok),
            Err((k, e)) => {
                Err(self.value_refused(vrs, k, Some(values.get(k).copied().unwrap_or(f64::NAN)), e))
            }
        }
    }

    pub(crate) fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<Status, String> {
        self.check_settable(BaseType::Integer, vrs)?;
        for (vr, v) in vrs.iter().zip(values) {
            self.model
                .set_integer(*vr, *v, &self.logger)
                .map_err(|e| format!("{} = {v}: {e}", self.describe(BaseType::Integer, *vr)))?;
        }
        Ok(Status::Ok)
    }

    /// Any non-zero value is true (`fmi2Boolean` is an `int`, `fmi3Boolean` a byte).
    pub(crate) fn set_boolean<T: Copy + Default + PartialEq + std::fmt::Display>(
        &mut self,
        vrs: &[u32],
        values: &[T],
    ) -> Result<Status, String> {
        self.check_settable(BaseType::Boolean, vrs)?;
        for (vr, v) in vrs.iter().zip(values) {
            self.model
                .set_boolean(*vr, *v != T::default(), &self.logger)
                .map_err(|e| format!("{} = {v}: {e}", self.describe(BaseType::Boolean, *vr)))?;
        }
        Ok(Status::Ok)
    }

    pub(crate) fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<Status, String> {
        self.check_settable(BaseType::String, vrs)?;
        for (vr, v) in vrs.iter().zip(values) {
            self.model
                .set_string(*vr, v, &self.logger)
                .map_err(|e| format!("{} = {v:?}: {e}", self.describe(BaseType::String, *vr)))?;
        }
        Ok(Status::Ok)
    }

    // ----- stepping ----------------------------------------------------------------------------

    /// [`step_end`] at this instance's time and stop time.
    #[inline(always)]
    pub(crate) fn step_end(&self, t: f64, h: f64) -> Option<f64> {
        step_end(self.layer.time, self.layer.stop_time, t, h)
    }

    pub(crate) fn do_step(&mut self, t: f64, h: f64) -> Result<Status, String> {
        let Some(end) = self.step_end(t, h) else {
            return Err(step_refusal(self.layer.time, self.layer.stop_time, t, h)
                .unwrap_or_else(|| "the step was refused".into()));
        };
        let outcome = self.model.do_step(t, h, &self.logger);
        self.step_taken(t, end, outcome)
    }

    /// What the model's step means for the instance: the time reached, the state, the status.
    /// The completed step inline; any other outcome out of line ([`step_not_completed`]), so
    /// that the fast `fmi2DoStep` stays small.
    ///
    /// [`step_not_completed`]: Self::step_not_completed
    #[inline(always)]
    pub(crate) fn step_taken(
        &mut self,
        t: f64,
        end: f64,
        outcome: StepOutcome,
    ) -> Result<Status, String> {
        match outcome {
            StepOutcome::Completed => {
                self.layer.time = end;
                Ok(Status::Ok)
            }
            other => self.step_not_completed(t, end, other),
        }
    }

    /// [`step_taken`](Self::step_taken) for an outcome other than `Completed`.
    #[cold]
    #[inline(never)]
    fn step_not_completed(
        &mut self,
        t: f64,
        end: f64,
        outcome: StepOutcome,
    ) -> Result<Status, String> {
        match outcome {
            StepOutcome::Completed => {
                self.layer.time = end;
                Ok(Status::Ok)
            }
            StepOutcome::Warning(message) => {
                self.layer.time = end;
                self.logger
                    .warning(format_args!("{}: {message}", self.ctor.api.do_step()));
                Ok(Status::Warning)
            }
            StepOutcome::Discard { reached, message } => {
                self.discard(t, end, reached, false, &message);
                Ok(Status::Discard)
            }
            StepOutcome::Terminate { reached, message } => {
                self.discard(t, end, reached, true, &message);
                Ok(Status::Discard)
            }
            StepOutcome::Error(message) => Err(message),
            StepOutcome::Fatal(message) => {
                self.layer.state = State::Fatal;
                self.logger.emit(
                    Status::Fatal,
                    LOG_STATUS_FATAL,
                    &format!("{}: {message}", self.ctor.api.do_step()),
                );
                Ok(Status::Fatal)
            }
        }
    }

    fn discard(&mut self, t: f64, end: f64, reached: f64, terminate: bool, message: &str) {
        let reached = if reached.is_finite() && reached >= t && reached <= end {
            reached
        } else {
            self.logger.log(
                Status::Discard,
                LOG_STATUS_DISCARD,
                format_args!(
                    "{}: the model reported reaching t = {reached}, outside [{t}, {end}]; using {t}",
                    self.ctor.api.do_step()
                ),
            );
            t
        };
        self.layer.time = reached;
        self.layer.state = State::StepFailed;
        self.layer.terminate_requested = terminate;
        self.logger.log(
            Status::Discard,
            LOG_STATUS_DISCARD,
            format_args!(
                "{}: step [{t}, {end}] computed only up to t = {reached}{}: {message}",
                self.ctor.api.do_step(),
                if terminate {
                    "; the model asks to terminate"
                } else {
                    ""
                }
            ),
        );
        self.logger.log(
            Status::Ok,
            LOG_EVENTS,
            format_args!("stepFailed at t = {reached}"),
        );
    }

    /// `fmi2LastSuccessfulTime`.
    pub(crate) fn last_successful_time(&self) -> f64 {
        self.layer.time
    }

    /// `fmi2Terminated`.
    pub(crate) fn terminate_requested(&self) -> bool {
        self.layer.terminate_requested
    }

    // ----- derivatives -------------------------------------------------------------------------

    /// Whether this instance's interface provides directional derivatives.
    pub(crate) fn provides_directional_derivative(&self) -> bool {
        match self.ctor.kind {
            Kind::CoSimulation => M::PROVIDES_DIRECTIONAL_DERIVATIVE,
            Kind::ModelExchange => M::ME_PROVIDES_DIRECTIONAL_DERIVATIVE,
        }
    }

    pub(crate) fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<Status, String> {
        if !self.provides_directional_derivative() {
            return Err("this FMU does not provide directional derivatives (providesDirectionalDerivative=\"false\")".into());
        }
        self.check_known(BaseType::Real, unknowns)?;
        self.check_known(BaseType::Real, knowns)?;
        self.model
            .directional_derivative(unknowns, knowns, seed, out, &self.logger)?;
        Ok(Status::Ok)
    }

    pub(crate) fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<Status, String> {
        if !M::CAN_INTERPOLATE_INPUTS {
            return Err("this FMU cannot interpolate inputs (canInterpolateInputs=\"false\"); input derivatives are not accepted".into());
        }
        for (vr, order) in vrs.iter().zip(orders) {
            let rows = self.index.lookup(BaseType::Real, *vr);
            if !rows.iter().any(|v| v.causality == Causality::Input) {
                return Err(format!(
                    "{} is not a Real input",
                    self.describe(BaseType::Real, *vr)
                ));
            }
            if *order < 1 {
                return Err(format!(
                    "order {order} for {} must be >= 1",
                    self.describe(BaseType::Real, *vr)
                ));
            }
        }
        for ((vr, order), value) in vrs.iter().zip(orders).zip(values) {
            self.model
                .set_real_input_derivative(*vr, *order, *value, &self.logger)?;
        }
        Ok(Status::Ok)
    }

    pub(crate) fn get_real_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        out: &mut [f64],
    ) -> Result<Status, String> {
        let max = M::MAX_OUTPUT_DERIVATIVE_ORDER;
        if max == 0 {
            return Err(
                "this FMU provides no output derivatives (maxOutputDerivativeOrder=\"0\")".into(),
            );
        }
        for (vr, order) in vrs.iter().zip(orders) {
            let rows = self.index.lookup(BaseType::Real, *vr);
            if !rows.iter().any(|v| v.causality == Causality::Output) {
                return Err(format!(
                    "{} is not a Real output",
                    self.describe(BaseType::Real, *vr)
                ));
            }
            if *order < 1 || i64::from(*order) > i64::from(max) {
                return Err(format!(
                    "order {order} for {} is outside 1..={max} (maxOutputDerivativeOrder)",
                    self.describe(BaseType::Real, *vr)
                ));
            }
        }
        for ((vr, order), slot) in vrs.iter().zip(orders).zip(out.iter_mut()) {
            *slot = self
                .model
                .get_real_output_derivative(*vr, *order, &self.logger)?;
        }
        Ok(Status::Ok)
    }

    // ----- FMU state ---------------------------------------------------------------------------

    pub(crate) fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            layer: self.layer,
            guid: self.ctor.state_guid.clone(),
            model: self.model.clone(),
        }
    }

    pub(crate) fn restore(&mut self, snap: &Snapshot<M>) -> Result<Status, String> {
        if snap.guid != self.ctor.state_guid {
            return Err(format!(
                "the FMU state belongs to an instance with GUID \"{}\", this instance has GUID \"{}\"",
                snap.guid, self.ctor.state_guid
            ));
        }
        let model = snap.model.clone();
        if !self.index.built_from(model.variables()) {
            self.index = VarIndex::build(model.variables())
                .map_err(|e| format!("the restored model's variable table is invalid: {e}"))?;
        }
        self.model = model;
        self.layer = snap.layer;
        self.logger.event(format_args!(
            "FMU state restored: {} at t = {}",
            self.layer.state, self.layer.time
        ));
        Ok(Status::Ok)
    }

    pub(crate) fn serialize(snap: &Snapshot<M>) -> Vec<u8> {
        snapshot::serialize(&snap.guid, &snap.layer, &snap.model)
    }

    pub(crate) fn deserialize(&self, bytes: &[u8]) -> Result<Snapshot<M>, String> {
        let (layer, model) = snapshot::deserialize(bytes, &self.ctor.state_guid, &self.model)?;
        if !self.index.built_from(model.variables()) {
            VarIndex::build(model.variables())
                .map_err(|e| format!("the deserialized model's variable table is invalid: {e}"))?;
        }
        Ok(Snapshot {
            layer,
            guid: self.ctor.state_guid.clone(),
            model,
        })
    }

    pub(crate) fn into_parts(self) -> (M, Logger) {
        (self.model, self.logger)
    }

    /// Debug trace of a call (category `logCalls`), if that category is on: checked inline,
    /// the line itself is formatted out of the hot path.
    #[inline]
    pub(crate) fn trace<C: Call>(&self, func: C) {
        if self.logger.calls_enabled() {
            self.trace_line(func);
        }
    }

    #[cold]
    #[inline(never)]
    fn trace_line<C: Call>(&self, func: C) {
        self.logger.emit(
            Status::Ok,
            crate::logger::LOG_CALLS,
            &format!("{func} (state {})", C::state_name(self.layer.state)),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2::{Causality as C, Variability as V};

    fn row(name: &'static str, vr: u32, array: Option<u32>) -> VariableInfo {
        VariableInfo {
            fmi3_array: array,
            ..VariableInfo::new(name, vr, BaseType::Real, C::Input, V::Continuous)
        }
    }

    /// The fast path's predicate and the checked path's reasons agree: a step is refused
    /// exactly when a reason is given, and an admitted one ends at `t + h`.
    #[test]
    fn step_end_and_step_refusal_agree() {
        let times = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            1e-300,
            1e300,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1.0 + 1e-10,
            1.0 - 1e-10,
            1.0 + 1e-8,
            3.0,
        ];
        let steps = [
            1.0 / 12800.0,
            1.0,
            2.0,
            0.0,
            -1.0,
            5e-324,
            f64::MAX,
            f64::INFINITY,
            f64::NAN,
        ];
        let stops = [None, Some(1.0), Some(2.0), Some(3.0), Some(f64::MAX)];
        let mut admitted = 0;
        for &now in &times[..9] {
            for &t in &times {
                for &h in &steps {
                    for &stop in &stops {
                        let end = step_end(now, stop, t, h);
                        let why = step_refusal(now, stop, t, h);
                        assert_eq!(
                            end.is_none(),
                            why.is_some(),
                            "now {now}, t {t}, h {h}, stop {stop:?}: {why:?}"
                        );
                        if let Some(end) = end {
                            assert_eq!(end, t + h);
                            admitted += 1;
                        }
                    }
                }
            }
        }
        assert!(
            admitted > 20,
            "only {admitted} steps admitted: the grid tests little"
        );
    }

    #[test]
    fn an_array_value_reference_addresses_its_elements_in_table_order() {
        // two copies, copy by copy: u_1, y_1, u_2, y_2, and a scalar
        let vars = [
            row("g", 0, None),
            row("u_1", 11, Some(11)),
            row("y_1", 12, Some(12)),
            row("u_2", 21, Some(11)),
            row("y_2", 22, Some(12)),
        ];
        let a = Arrays::of(&vars);
        assert_eq!(a.size(), Some(2));
        assert_eq!(
            a.expand(&[12, 0, 11]).unwrap().as_ref(),
            [12, 22, 0, 11, 21]
        );
        assert_eq!(a.expand(&[0]).unwrap().as_ref(), [0]);
        // the other copies have no FMI 3.0 value reference of their own
        assert_eq!(a.expand(&[0, 21]), Err(21));
        // no arrays: the value references as they are
        let none = Arrays::of(&vars[..1]);
        assert_eq!(none.size(), None);
        assert!(matches!(none.expand(&[21]), Ok(Cow::Borrowed(&[21]))));
    }
}
