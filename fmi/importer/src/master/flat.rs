//! The Gauss–Seidel step of a system whose batches are all plain (`InputBatch::plain`),
//! flattened once per plan: per instance in order, the reads of connected outputs it needs,
//! the copies from them into its batch, one `fmi2SetReal` and its `fmi2DoStep`.
//!
//! It makes the same calls in the same order with the same values as the general loop of
//! `System::step_inner` (which batches each instance's inputs and reads a source through its
//! read cache only when the source changed since its last read). Which reads that loop makes
//! depends only on the order of the instances, so it is worked out here once: every read
//! cache is stale at the start of a step (`System::forget_reads`), a read makes its source
//! fresh, and setting and stepping an instance makes it stale. Each read writes its own part
//! of one buffer ([`FlatStep::values`]), and each connected input is a copy from there into
//! the batch.

use super::cache::ReadCache;
use super::plan::{InputBatch, Transfer};
use super::wiring::{InputFn, InputFnBox, Node};
use crate::error::FmiError;

/// One `fmi2GetReal` of a source's connected Real outputs (its read cache's value references)
/// into `values[start..start + vrs.len()]`.
struct FlatRead {
    src: usize,
    vrs: Box<[u32]>,
    start: usize,
}

/// What one instance's part of the step does.
struct FlatNode {
    /// Its instance's index in the system. The nodes are in that order, but the loop's own
    /// count in its place made the Case 1 EMT step 64 instructions dearer (7 079 → 7 143).
    node: usize,
    /// Its input functions: (index in `System::inputs`, slot in `real`); each a Real function
    /// into a Real slot (the batch is plain).
    fns: Box<[(usize, usize)]>,
    /// The reads its connected inputs need, in the order the general loop makes them.
    reads: Box<[FlatRead]>,
    /// Its connected inputs: (position in `values`, slot in `real`), in transfer order.
    copies: Box<[(usize, usize)]>,
    /// The batch: its Real value references (`InputBatch::real_vrs`) and their values.
    vrs: Box<[u32]>,
    real: Box<[f64]>,
}

/// The flattened step (see the module docs).
pub(super) struct FlatStep {
    nodes: Vec<FlatNode>,
    values: Vec<f64>,
}

/// Which instance, which call and why, for `System::fmi`.
pub(super) type FlatError = (usize, &'static str, Box<FmiError>);

impl FlatStep {
    /// The step of the plan's batches, transfers and read caches (every batch plain).
    pub(super) fn build(
        batches: &[InputBatch],
        transfers: &[Transfer],
        read_cache: &[ReadCache],
    ) -> FlatStep {
        // Where each source's outputs were last read in this step, while they are fresh.
        let mut fresh: Vec<Option<usize>> = vec![None; batches.len()];
        let mut values = 0;
        let mut nodes = Vec::with_capacity(batches.len());
        for (k, b) in batches.iter().enumerate() {
            debug_assert!(b.plain);
            let fns = b
                .fn_slots
                .iter()
                .filter_map(|&(i, slot)| slot.map(|s| (i, s)))
                .collect();
            let (mut reads, mut copies) = (Vec::new(), Vec::new());
            for &(i, slot) in &b.transfer_slots {
                let t = &transfers[i];
                let start = *fresh[t.src].get_or_insert_with(|| {
                    let vrs: Box<[u32]> = read_cache[t.src].vrs.clone().into();
                    let start = values;
                    values += vrs.len();
                    reads.push(FlatRead {
                        src: t.src,
                        vrs,
                        start,
                    });
                    start
                });
                copies.extend(t.at.iter().enumerate().map(|(j, &p)| (start + p, slot + j)));
            }
            // Set and stepped: what was read of it is stale.
            fresh[k] = None;
            nodes.push(FlatNode {
                node: k,
                fns,
                reads: reads.into(),
                copies: copies.into(),
                vrs: b.real_vrs.clone().into(),
                real: vec![0.0; b.real_vrs.len()].into(),
            });
        }
        FlatStep {
            nodes,
            values: vec![0.0; values],
        }
    }

    /// One Gauss–Seidel step `t → t + h`: per instance in order, its input functions at `t`,
    /// its reads, its copies, its `fmi2SetReal` (if it has Real inputs) and its `fmi2DoStep`.
    /// The first instance that asked to terminate, if any; an error names the instance and
    /// the call.
    pub(super) fn step(
        &mut self,
        nodes: &[Node],
        inputs: &mut [InputFn],
        t: f64,
        h: f64,
    ) -> Result<Option<usize>, FlatError> {
        let mut stop = None;
        let values = &mut self.values[..];
        for f in self.nodes.iter_mut() {
            // The node's slices as locals: stores into `real` cannot then be taken for
            // changes of the node's own fields, which would be loaded again after each.
            let (real, copies) = (&mut f.real[..], &f.copies[..]);
            for &(i, s) in f.fns.iter() {
                if let InputFnBox::Real(func) = &mut inputs[i].f {
                    real[s] = func(t);
                }
            }
            for r in f.reads.iter() {
                let out = &mut values[r.start..r.start + r.vrs.len()];
                nodes[r.src]
                    .instance
                    .get_real_boxed(&r.vrs, out)
                    .map_err(|e| (r.src, "reading connected outputs", e))?;
            }
            for &(from, s) in copies {
                real[s] = values[from];
            }
            let inst = &nodes[f.node].instance;
            if !f.vrs.is_empty() {
                inst.set_real_boxed(&f.vrs, real)
                    .map_err(|e| (f.node, "setting inputs", e))?;
            }
            inst.do_step_boxed(t, h, true)
                .map_err(|e| (f.node, "fmi2DoStep", e))?;
            if stop.is_none()
                && inst
                    .last_step_outcome()
                    .is_some_and(|o| o.terminate_simulation)
            {
                stop = Some(f.node);
            }
        }
        Ok(stop)
    }
}
