//! The order of the transfers, planned once at initialisation: which outputs feed which
//! instance (grouped per source and type), the layout of each source's read cache and of each
//! instance's input batch, and the recorder's groups.

use super::cache::ReadCache;
use super::flat::FlatStep;
use super::record::Recorder;
use super::value::Kind;
use super::wiring::InputFnBox;
use super::System;

pub(super) enum Buf {
    Real(Vec<f64>),
    Integer(Vec<i32>),
    Boolean(Vec<bool>),
}

impl Buf {
    pub(super) fn new(kind: Kind, n: usize) -> Buf {
        match kind {
            Kind::Real => Buf::Real(vec![0.0; n]),
            Kind::Integer => Buf::Integer(vec![0; n]),
            Kind::Boolean | Kind::String => Buf::Boolean(vec![false; n]),
        }
    }
}

/// The connections from one source instance into one destination instance, of one type.
pub(super) struct Transfer {
    pub(super) src: usize,
    pub(super) dst: usize,
    pub(super) src_vrs: Vec<u32>,
    pub(super) dst_vrs: Vec<u32>,
    pub(super) buf: Buf,
    /// Real transfers: where each of `src_vrs` sits in the source's [`ReadCache`].
    pub(super) at: Vec<usize>,
}

/// Everything set on one instance before its `fmi2DoStep`, one buffer per type: the values of
/// its Real/Integer/Boolean input functions first, then its connected inputs in transfer order.
#[derive(Default)]
pub(super) struct InputBatch {
    pub(super) real_vrs: Vec<u32>,
    pub(super) real: Vec<f64>,
    pub(super) int_vrs: Vec<u32>,
    pub(super) int: Vec<i32>,
    pub(super) bool_vrs: Vec<u32>,
    pub(super) boolean: Vec<bool>,
    /// Per input function of the instance (index in `System::inputs`): its slot in the buffer
    /// of its type (String inputs have none: they are set one by one).
    pub(super) fn_slots: Vec<(usize, Option<usize>)>,
    /// Per transfer into the instance: its first slot in the buffer of its type.
    pub(super) transfer_slots: Vec<(usize, usize)>,
    /// A connection from the instance into itself: then each connection is read and set in
    /// turn (its feedthrough must see the inputs set before), as without batching.
    pub(super) self_fed: bool,
    /// Every input function Real into a Real slot and every transfer Real from another
    /// instance: under Gauss–Seidel the batch fills by `Parts::fill_plain`, and a system of
    /// plain batches steps by its flat step (`master::flat`).
    pub(super) plain: bool,
}

impl System {
    /// Builds the transfer plan, the input-function index and the recorder groups.
    pub(super) fn plan(&mut self) {
        let n = self.nodes.len();
        self.transfers.clear();
        self.transfers_into.clear();
        for dst in 0..n {
            let start = self.transfers.len();
            for c in self.connections.iter().filter(|c| c.to.node == dst) {
                let existing = self.transfers[start..].iter_mut().find(|t| {
                    t.src == c.from.node
                        && matches!(
                            (&t.buf, c.from.kind),
                            (Buf::Real(_), Kind::Real)
                                | (Buf::Integer(_), Kind::Integer)
                                | (Buf::Boolean(_), Kind::Boolean)
                        )
                });
                match existing {
                    Some(t) => {
                        t.src_vrs.push(c.from.vr);
                        t.dst_vrs.push(c.to.vr);
                    }
                    None => self.transfers.push(Transfer {
                        src: c.from.node,
                        dst,
                        src_vrs: vec![c.from.vr],
                        dst_vrs: vec![c.to.vr],
                        buf: Buf::new(c.from.kind, 0),
                        at: Vec::new(),
                    }),
                }
            }
            for t in &mut self.transfers[start..] {
                let kind = match t.buf {
                    Buf::Real(_) => Kind::Real,
                    Buf::Integer(_) => Kind::Integer,
                    Buf::Boolean(_) => Kind::Boolean,
                };
                t.buf = Buf::new(kind, t.src_vrs.len());
            }
            self.transfers_into.push(start..self.transfers.len());
        }
        self.read_cache = (0..n).map(|_| ReadCache::default()).collect();
        for t in &mut self.transfers {
            if let Buf::Real(_) = t.buf {
                let cache = &mut self.read_cache[t.src];
                t.at = t
                    .src_vrs
                    .iter()
                    .map(|vr| match cache.vrs.iter().position(|v| v == vr) {
                        Some(p) => p,
                        None => {
                            cache.vrs.push(*vr);
                            cache.vrs.len() - 1
                        }
                    })
                    .collect();
            }
        }
        for c in &mut self.read_cache {
            c.values = vec![0.0; c.vrs.len()];
        }
        self.inputs_of = vec![Vec::new(); n];
        for (i, f) in self.inputs.iter().enumerate() {
            self.inputs_of[f.to.node].push(i);
        }
        self.batches.clear();
        for k in 0..n {
            let mut b = InputBatch::default();
            for &i in &self.inputs_of[k] {
                let to = self.inputs[i].to;
                let slot = match to.kind {
                    Kind::Real => Some(push_slot(&mut b.real_vrs, &[to.vr])),
                    Kind::Integer => Some(push_slot(&mut b.int_vrs, &[to.vr])),
                    Kind::Boolean => Some(push_slot(&mut b.bool_vrs, &[to.vr])),
                    Kind::String => None,
                };
                b.fn_slots.push((i, slot));
            }
            for i in self.transfers_into[k].clone() {
                let t = &self.transfers[i];
                b.self_fed |= t.src == k;
                let slot = match t.buf {
                    Buf::Real(_) => push_slot(&mut b.real_vrs, &t.dst_vrs),
                    Buf::Integer(_) => push_slot(&mut b.int_vrs, &t.dst_vrs),
                    Buf::Boolean(_) => push_slot(&mut b.bool_vrs, &t.dst_vrs),
                };
                b.transfer_slots.push((i, slot));
            }
            b.plain = !b.self_fed
                && b.fn_slots.iter().all(|&(i, slot)| {
                    slot.is_some()
                        && self.inputs[i].to.kind == Kind::Real
                        && matches!(self.inputs[i].f, InputFnBox::Real(_))
                })
                && b.transfer_slots
                    .iter()
                    .all(|&(i, _)| matches!(self.transfers[i].buf, Buf::Real(_)));
            b.real = vec![0.0; b.real_vrs.len()];
            b.int = vec![0; b.int_vrs.len()];
            b.boolean = vec![false; b.bool_vrs.len()];
            self.batches.push(b);
        }
        self.flat = self
            .batches
            .iter()
            .all(|b| b.plain)
            .then(|| FlatStep::build(&self.batches, &self.transfers, &self.read_cache));
        self.recorder = Recorder::new(&self.recorded, self.recorder.every());
    }
}

/// Appends `vrs` to a batch's value references; the slot of the first.
pub(super) fn push_slot(dst: &mut Vec<u32>, vrs: &[u32]) -> usize {
    let slot = dst.len();
    dst.extend_from_slice(vrs);
    slot
}
